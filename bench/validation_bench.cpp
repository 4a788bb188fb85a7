// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Wall time of the validation pipeline: 1 real image × N templates (default 1000) × top-M = 10
// × the 192 noise combinations of Table 1, at 512×512.
//
//   celestim_validation_bench [--templates N]
//
// Templates are gain- and shift-perturbed copies of 8 renders of the demo asteroid, held in
// memory, so the number measures the pipeline and not the renderer.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/default_scene.h"
#include "core/render_job.h"
#include "render/renderer.h"
#include "validation/pipeline.h"

namespace celestim {
namespace {

int Run(int num_templates) {
  RenderJob job = MakeDemoJob();
  job.scene.camera = CameraModel::FromFieldOfView(512, 512, 28.0 * 3.14159265358979 / 180.0);
  const auto mesh = BuildBodyMesh(job.bodies[0]);
  std::vector<cv::Mat> renders;
  for (int k = 0; k < 8; ++k) {
    BodyDesc body = job.bodies[0];
    body.material.parameters["albedo"] = 0.08 + 0.02 * k;
    Renderer renderer;
    renderer.AddBody(mesh, body);
    GeometrySample sample = job.geometry.samples[0];
    sample.bodies[0].orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitZ()));
    cv::Mat unit = renderer.Render(job.scene, sample).radiance / job.scene.RadianceFullScale();
    renders.push_back(cv::min(cv::max(unit, 0.0f), 1.0f));
  }
  std::vector<TemplateSource> templates;
  for (int i = 0; i < num_templates; ++i) {
    const cv::Mat& base = renders[static_cast<std::size_t>(i % 8)];
    const double gain = 0.8 + 0.4 * (i % 97) / 96.0;
    templates.push_back({"t" + std::to_string(i), [&base, gain] { return cv::Mat(base * gain); }});
  }
  const cv::Mat real = renders[3] * 1.05;
  ValidationOptions options;
  options.top_m = 10;
  options.top_l = 5;
  const auto start = std::chrono::steady_clock::now();
  const ValidationReport report = RunValidation(real, templates, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "validation: 1 real × %d templates × top-M %d × %zu noise combinations at 512×512: "
      "%.1f s (%zu SSIM evaluations); best %s SSIM %.4f\n",
      num_templates,
      options.top_m,
      NoiseGrid(options).size(),
      seconds,
      report.candidates.size(),
      report.best[0].id.c_str(),
      report.best[0].ssim);
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  int templates = 1000;
  if (argc == 3 && std::string(argv[1]) == "--templates") templates = std::atoi(argv[2]);
  return celestim::Run(templates);
}
