// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/job_runner.h"

#include "render/line_scan.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/label_catalog.h"
#include "core/model_generator.h"
#include "core/progress.h"
#include "render/film.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

bool IsIntegerLabel(const std::string& key) {
  const LabelMapSpec* map = FindLabelMap(key);
  return map && map->IsInteger();
}

}  // namespace

std::vector<std::string> LabelOutputKeys(const RenderJob& job) {
  std::vector<std::string> body_names;
  for (const BodyDesc& body : job.bodies) body_names.push_back(body.name);
  const std::set<std::string>& labels = job.scene.outputs.labels;
  return LabelOutputKeys(std::vector<std::string>(labels.begin(), labels.end()), body_names);
}

SampleFiles SampleOutputFiles(const RenderJob& job,
                              const std::string& output_dir,
                              std::size_t index) {
  namespace fs = std::filesystem;
  const fs::path dir(output_dir);
  const std::string name = SampleName(index);
  const SceneDesc& scene = job.scene;
  SampleFiles files;
  if (scene.outputs.image_png) files.image_png = (dir / "img" / (name + ".png")).string();
  if (scene.outputs.radiance_tiff)
    files.radiance_tiff = (dir / "radiance" / (name + ".tiff")).string();
  if (scene.outputs.electrons_tiff) {
    files.electrons_tiff = (dir / "electrons" / (name + ".tiff")).string();
  }
  for (const std::string& key : LabelOutputKeys(job)) {
    files.labels[key] =
        (dir / "labels" / LabelFolder(key) / (name + (IsIntegerLabel(key) ? ".png" : ".tiff")))
            .string();
  }
  if (scene.outputs.labels.count("l1")) files.l1_json = (dir / "l1" / (name + ".json")).string();
  return files;
}

DevelopedFrame DevelopFrame(const SceneDesc& scene, const cv::Mat& radiance, bool with_digital) {
  const Film film(scene);
  DevelopedFrame developed;
  if (scene.line_scan) {
    // Every row was seen by the same detector line: its pixels' solid angles, row by row.
    for (int r = 0; r < radiance.rows; ++r) {
      const cv::Mat row = film.Electrons(radiance.row(r));
      if (row.empty()) break;  // no sensor: radiance straight to DN
      if (developed.electrons.empty()) developed.electrons.create(radiance.size(), row.type());
      row.copyTo(developed.electrons.row(r));
    }
  } else {
    developed.electrons = film.Electrons(radiance);
  }
  if (with_digital) developed.digital = film.Digital(radiance, developed.electrons);
  return developed;
}

nlohmann::json L1RecordOfSample(const nlohmann::json& l1, std::size_t index) {
  nlohmann::json record = l1;
  record["sample"] = index;
  return record;
}

namespace {

void WriteSampleOutputs(const SceneDesc& scene,
                        const RenderedFrame& frame,
                        std::size_t index,
                        const SampleFiles& files) {
  const DevelopedFrame developed = DevelopFrame(scene, frame.radiance, !files.image_png.empty());
  if (!files.image_png.empty()) WritePng(files.image_png, developed.digital);
  if (!files.radiance_tiff.empty()) WriteFloatTiff(files.radiance_tiff, frame.radiance);
  if (!files.electrons_tiff.empty()) WriteFloatTiff(files.electrons_tiff, developed.electrons);
  for (const auto& [key, path] : files.labels) {
    const cv::Mat& map = frame.labels.at(key);
    if (IsIntegerLabel(key)) {
      WritePng(path, map);
    } else {
      WriteFloatTiff(path, map);
    }
  }
  if (!files.l1_json.empty()) {
    WriteTextAtomically(files.l1_json, L1RecordOfSample(frame.l1, index).dump(2) + "\n");
  }
}

// One JSON line per complete sample of the folder (of this run or an earlier one).
void WriteJobManifest(const RenderJob& job, const std::string& output_dir) {
  std::vector<nlohmann::json> lines;
  for (std::size_t i = 0; i < job.geometry.samples.size(); ++i) {
    const SampleFiles files = SampleOutputFiles(job, output_dir, i);
    const std::vector<std::string> all = files.All();
    if (!all.empty() && std::all_of(all.begin(), all.end(), [](const std::string& f) {
          return std::filesystem::exists(f);
        })) {
      lines.push_back(ManifestLine(i, files, output_dir));
    }
  }
  WriteManifest(output_dir, lines);
}

// What the images depend on: the scene (outputs aside: a resumed run may ask for more), the
// geometry and the bodies.
std::string JobFingerprint(const RenderJob& job) {
  SceneDesc scene = job.scene;
  scene.outputs = OutputsDesc{};
  scene.source_file.clear();
  GeometryDesc geometry = job.geometry;
  geometry.source_file.clear();
  nlohmann::json bodies = nlohmann::json::array();
  for (const BodyDesc& body : job.bodies) bodies.push_back(BodyToJson(body));
  const nlohmann::json all = {
      {"scene", SceneToJson(scene)}, {"geometry", GeometryToJson(geometry)}, {"bodies", bodies}};
  return Fingerprint(all.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

// A resumed run must continue the same job; a new run records which job the folder holds.
void CheckOrRecordJob(const RenderJob& job, const JobRunOptions& options) {
  const std::string path = (std::filesystem::path(options.output_dir) / "render_run.json").string();
  const std::string fingerprint = JobFingerprint(job);
  if (options.resume && std::filesystem::exists(path)) {
    const nlohmann::json recorded = ParseJsonFile(path);
    if (!recorded.is_object() || recorded.value("job", "") != fingerprint) {
      throw InputError(path + ": --resume over the output of another scene, geometry or body " +
                       "(recorded " + (recorded.is_object() ? recorded.value("job", "?") : "?") +
                       ", this run " + fingerprint +
                       "); use a new output folder or leave out --resume");
    }
    return;
  }
  WriteTextAtomically(path, nlohmann::json({{"job", fingerprint}}).dump(2) + "\n");
}

// A line-scan job is one frame: every sample is a row of it, written as sample 0.
JobRunResult RunLineScanJob(const RenderJob& job,
                            Renderer& renderer,
                            const JobRunOptions& options,
                            JobRunResult result) {
  SampleResult sample;
  sample.index = 0;
  sample.files = SampleOutputFiles(job, options.output_dir, 0);
  bool all_present = options.resume;
  for (const std::string& f : sample.files.All()) all_present &= std::filesystem::exists(f);
  if (all_present) {
    sample.skipped = true;
  } else {
    RenderedFrame frame;
    try {
      ProgressBar progress("render rows", job.geometry.samples.size(), options.progress);
      frame = RenderLineScan(
          renderer, job.scene, job.geometry.samples, [&](int) { progress.Advance(); });
      progress.Finish();
    } catch (const InputError& e) {
      throw InputError(job.geometry.source_file + ": line-scan frame: " + e.what());
    }
    double max_value = 0;
    cv::minMaxLoc(frame.radiance, nullptr, &max_value);
    sample.max_radiance = static_cast<float>(max_value);
    sample.stats = frame.stats;
    WriteSampleOutputs(job.scene, frame, 0, sample.files);
  }
  result.samples.push_back(std::move(sample));
  WriteManifest(options.output_dir,
                {ManifestLine(0, result.samples.back().files, options.output_dir)});
  return result;
}

}  // namespace

JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options) {
  CheckRenderJob(job);
  JobRunResult result;
  const auto build_start = std::chrono::steady_clock::now();
  BodyGeometryCache meshes;
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, options.num_threads, &meshes);
  result.total_faces = meshes.TotalFaces();
  result.build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();

  CheckOrRecordJob(job, options);
  RemoveStaleTemporaries(options.output_dir);
  const std::size_t n = job.geometry.samples.size();
  const std::size_t end = std::min(options.end_sample, n);
  if (options.first_sample >= end) {
    throw InputError("samples " + std::to_string(options.first_sample) + ":" +
                     std::to_string(options.end_sample) + " select none of the " +
                     std::to_string(n) + " samples of " + job.geometry.source_file);
  }
  if (job.scene.line_scan) return RunLineScanJob(job, *renderer, options, std::move(result));
  const std::size_t count = end - options.first_sample;
  ProgressBar progress("render", count, options.progress && count > 1);
  std::size_t rendered = 0;
  // The manifest lists what is complete however the loop ends (also on an error).
  struct ManifestOnExit {
    const RenderJob& job;
    const std::string& dir;
    ~ManifestOnExit() {
      try {
        WriteJobManifest(job, dir);
      } catch (const std::exception& e) {
        spdlog::error("{}: cannot write the manifest: {}", dir, e.what());
      }
    }
  } manifest_on_exit{job, options.output_dir};
  for (std::size_t i = options.first_sample; i < end; ++i) {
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
        if (options.on_sample) options.on_sample(i + 1 - options.first_sample, count);
        continue;
      }
    }
    if ((options.stop && *options.stop) ||
        (options.max_samples > 0 && rendered == options.max_samples)) {
      result.stopped = true;
      break;
    }
    RenderedFrame frame;
    try {
      frame = renderer->Render(job.scene, job.geometry.samples[i]);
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
    ++rendered;
    progress.Advance();
    if (options.on_sample) options.on_sample(i + 1 - options.first_sample, count);
  }
  progress.Finish();
  return result;
}

}  // namespace celestim
