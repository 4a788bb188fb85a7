// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/job_runner.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "render/radiometry.h"

namespace celestim {
namespace {

std::string IndexName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu", index);
  return name;
}

// Writes the files SampleOutputFiles named, in the same order.
void WriteSampleOutputs(const SceneDesc& scene,
                        const cv::Mat& radiance,
                        const std::vector<std::string>& files) {
  cv::Mat electrons;
  if (scene.sensor) electrons = ElectronsFromRadiance(radiance, scene.camera, *scene.sensor);
  std::size_t next_file = 0;
  if (scene.outputs.image_png) {
    const cv::Mat dn =
        scene.sensor ? QuantizeRadiance(electrons, scene.sensor->full_well_e, scene.image.bit_depth)
                     : QuantizeRadiance(radiance, scene.RadianceFullScale(), scene.image.bit_depth);
    WritePng(files[next_file++], dn);
  }
  if (scene.outputs.radiance_tiff) WriteFloatTiff(files[next_file++], radiance);
  if (scene.outputs.electrons_tiff) WriteFloatTiff(files[next_file++], electrons);
}

}  // namespace

std::vector<std::string> SampleOutputFiles(const SceneDesc& scene,
                                           const std::string& output_dir,
                                           std::size_t index) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  const std::string name = IndexName(index);
  if (scene.outputs.image_png)
    files.push_back((fs::path(output_dir) / "img" / (name + ".png")).string());
  if (scene.outputs.radiance_tiff) {
    files.push_back((fs::path(output_dir) / "radiance" / (name + ".tiff")).string());
  }
  if (scene.outputs.electrons_tiff) {
    files.push_back((fs::path(output_dir) / "electrons" / (name + ".tiff")).string());
  }
  return files;
}

JobRunResult RunRenderJob(const RenderJob& job, const JobRunOptions& options) {
  CheckRenderJob(job);
  JobRunResult result;
  const auto build_start = std::chrono::steady_clock::now();
  Renderer renderer(options.num_threads);
  // Bodies with the same shape share one mesh and so one BVH (e.g. a swarm of boulders).
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes_by_shape;
  for (const BodyDesc& body : job.bodies) {
    const std::string shape_key = BodyToJson(body)["shape"].dump();
    auto& mesh = meshes_by_shape[shape_key];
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
    sample.files = SampleOutputFiles(job.scene, options.output_dir, i);
    if (options.resume) {
      bool all_present = true;
      for (const std::string& f : sample.files) all_present &= std::filesystem::exists(f);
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
    WriteSampleOutputs(job.scene, frame.radiance, sample.files);
    spdlog::debug("sample {}: {:.1f} ms, {} body pixels",
                  i,
                  1e3 * frame.stats.seconds,
                  frame.stats.hit_pixels);
    result.samples.push_back(std::move(sample));
    progress.Advance();
  }
  progress.Finish();
  return result;
}

}  // namespace celestim
