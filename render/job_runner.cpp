// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/job_runner.h"

#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/model_generator.h"
#include "core/progress.h"
#include "render/radiometry.h"

namespace celestim {
namespace {

std::string IndexName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu", index);
  return name;
}

// A body name made safe as a directory name.
std::string PathSafe(const std::string& name) {
  std::string safe = name;
  for (char& c : safe) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  }
  return safe.empty() ? "body" : safe;
}

bool IsIntegerLabel(const std::string& key) {
  return key.starts_with("mask_") || key == "instance" || key == "class_texture" ||
         key == "class_group" || key == "terminator" || key == "boulder_instance" ||
         key == "crater_rim" || key == "class_hierarchy";
}

}  // namespace

std::vector<std::string> LabelOutputKeys(const RenderJob& job) {
  std::vector<std::string> keys;
  for (const std::string& label : job.scene.outputs.labels) {
    if (label == "l1") continue;
    if (label == "mask_lit" || label == "mask_silhouette") {
      for (const BodyDesc& body : job.bodies) keys.push_back(label + "/" + body.name);
    } else if (label == "longitude_latitude") {
      keys.push_back("longitude");
      keys.push_back("latitude");
    } else {
      keys.push_back(label);
    }
  }
  return keys;
}

SampleFiles SampleOutputFiles(const RenderJob& job,
                              const std::string& output_dir,
                              std::size_t index) {
  namespace fs = std::filesystem;
  const fs::path dir(output_dir);
  const std::string name = IndexName(index);
  const SceneDesc& scene = job.scene;
  SampleFiles files;
  if (scene.outputs.image_png) files.image_png = (dir / "img" / (name + ".png")).string();
  if (scene.outputs.radiance_tiff)
    files.radiance_tiff = (dir / "radiance" / (name + ".tiff")).string();
  if (scene.outputs.electrons_tiff) {
    files.electrons_tiff = (dir / "electrons" / (name + ".tiff")).string();
  }
  for (const std::string& key : LabelOutputKeys(job)) {
    std::string folder = key;
    const auto slash = key.find('/');
    if (slash != std::string::npos)
      folder = key.substr(0, slash) + "/" + PathSafe(key.substr(slash + 1));
    files.labels[key] =
        (dir / "labels" / folder / (name + (IsIntegerLabel(key) ? ".png" : ".tiff"))).string();
  }
  if (scene.outputs.labels.count("l1")) files.l1_json = (dir / "l1" / (name + ".json")).string();
  return files;
}

std::vector<std::string> SampleFiles::All() const {
  std::vector<std::string> all;
  for (const std::string* f : {&image_png, &radiance_tiff, &electrons_tiff, &l1_json}) {
    if (!f->empty()) all.push_back(*f);
  }
  for (const auto& [key, path] : labels) all.push_back(path);
  return all;
}

namespace {

void WriteSampleOutputs(const SceneDesc& scene,
                        const RenderedFrame& frame,
                        std::size_t index,
                        const SampleFiles& files) {
  cv::Mat electrons;
  if (scene.sensor) electrons = ElectronsFromRadiance(frame.radiance, scene.camera, *scene.sensor);
  if (!files.image_png.empty()) {
    const cv::Mat dn =
        scene.sensor
            ? QuantizeRadiance(electrons, scene.sensor->full_well_e, scene.image.bit_depth)
            : QuantizeRadiance(frame.radiance, scene.RadianceFullScale(), scene.image.bit_depth);
    WritePng(files.image_png, dn);
  }
  if (!files.radiance_tiff.empty()) WriteFloatTiff(files.radiance_tiff, frame.radiance);
  if (!files.electrons_tiff.empty()) WriteFloatTiff(files.electrons_tiff, electrons);
  for (const auto& [key, path] : files.labels) {
    const cv::Mat& map = frame.labels.at(key);
    if (IsIntegerLabel(key)) {
      WritePng(path, map);
    } else {
      WriteFloatTiff(path, map);
    }
  }
  if (!files.l1_json.empty()) {
    nlohmann::json l1 = frame.l1;
    l1["sample"] = index;
    WriteTextAtomically(files.l1_json, l1.dump(2) + "\n");
  }
}

// One JSON line per sample: its index and every file written for it.
void WriteManifest(const std::string& output_dir, const std::vector<SampleResult>& samples) {
  std::string text;
  for (const SampleResult& s : samples) {
    nlohmann::json line = {{"sample", s.index}};
    if (!s.files.image_png.empty()) line["image_png"] = s.files.image_png;
    if (!s.files.radiance_tiff.empty()) line["radiance_tiff"] = s.files.radiance_tiff;
    if (!s.files.electrons_tiff.empty()) line["electrons_tiff"] = s.files.electrons_tiff;
    if (!s.files.l1_json.empty()) line["l1"] = s.files.l1_json;
    if (!s.files.labels.empty()) line["labels"] = s.files.labels;
    text += line.dump() + "\n";
  }
  WriteTextAtomically((std::filesystem::path(output_dir) / "manifest.jsonl").string(), text);
}

}  // namespace

JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options) {
  CheckRenderJob(job);
  JobRunResult result;
  const auto build_start = std::chrono::steady_clock::now();
  Renderer renderer(options.num_threads);
  // Bodies with the same shape share one mesh and so one BVH (e.g. a swarm of boulders).
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes_by_shape;
  std::map<std::string, std::shared_ptr<const GeneratedBody>> generated_by_shape;
  for (const BodyDesc& body : job.bodies) {
    const std::string shape_key = BodyToJson(body)["shape"].dump();
    auto& mesh = meshes_by_shape[shape_key];
    if (body.shape.kind == ShapeDesc::Kind::kGenerated && body.shape.model) {
      // A generated body brings its boulders and craters (core/model_generator.h).
      auto& generated = generated_by_shape[shape_key];
      if (!generated) {
        generated = std::make_shared<const GeneratedBody>(GenerateBody(*body.shape.model));
        mesh = std::shared_ptr<const TriangleMesh>(generated, &generated->surface);
        result.total_faces += mesh->NumFaces();
        const ModelReport& r = generated->report;
        spdlog::info("body '{}': generated, {} craters, {} boulders, volume change {:.3g} %{}",
                     body.name,
                     r.craters_placed,
                     r.boulders_placed,
                     100.0 * r.volume_change,
                     r.volume_restored ? " (restored)" : "");
      }
      const int id = renderer.AddBody(mesh, body);
      renderer.AddSurfaceFeatures(id, generated->boulders, generated->craters);
      continue;
    }
    if (!mesh) {
      MeshCleanReport report;
      mesh = BuildBodyMesh(body, &report);
      if (report.degenerate_faces_dropped > 0) {
        spdlog::warn(
            "{}: dropped {} degenerate triangles", body.name, report.degenerate_faces_dropped);
      }
      if (report.winding_flipped) {
        spdlog::warn("{}: faces wind clockwise seen from outside (negative volume); turned around",
                     body.name);
      }
      result.total_faces += mesh->NumFaces();
    }
    spdlog::info("body '{}': {} faces, {} vertices, bounding radius {:.6g} m",
                 body.name,
                 mesh->NumFaces(),
                 mesh->NumVertices(),
                 mesh->BoundingRadius());
    renderer.AddBody(mesh, body);
  }
  result.build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();

  const std::size_t n = job.geometry.samples.size();
  ProgressBar progress("render", n, options.progress && n > 1);
  for (std::size_t i = 0; i < n; ++i) {
    SampleResult sample;
    sample.index = i;
    sample.files = SampleOutputFiles(job, options.output_dir, i);
    if (options.resume) {
      bool all_present = true;
      for (const std::string& f : sample.files.All()) all_present &= std::filesystem::exists(f);
      if (all_present) {
        sample.skipped = true;
        result.samples.push_back(std::move(sample));
        progress.Advance();
        continue;
      }
    }
    RenderedFrame frame;
    try {
      frame = renderer.Render(job.scene, job.geometry.samples[i]);
    } catch (const InputError& e) {
      throw InputError(job.geometry.source_file + ": sample " + std::to_string(i) + ": " +
                       e.what());
    }
    double max_value = 0;
    cv::minMaxLoc(frame.radiance, nullptr, &max_value);
    sample.max_radiance = static_cast<float>(max_value);
    sample.stats = frame.stats;
    WriteSampleOutputs(job.scene, frame, i, sample.files);
    spdlog::debug("sample {}: {:.1f} ms, {} body pixels",
                  i,
                  1e3 * frame.stats.seconds,
                  frame.stats.hit_pixels);
    result.samples.push_back(std::move(sample));
    progress.Advance();
  }
  progress.Finish();
  WriteManifest(options.output_dir, result.samples);
  return result;
}

}  // namespace celestim
