// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Error against run time for the demo body at 1024×1024: samples per pixel (1, 4, 16, 64) ×
// integrator (direct light, one diffuse bounce) → milliseconds per frame, Mrays/s, and the RMSE
// against a high-spp reference of the same integrator (another seed). The reference is rendered
// on a window around the image centre only (the same pixels of the same camera), which keeps
// the run to minutes; the timed frames are full frames.
//
//   celestim_sampling_table [--reference-spp 1024] [--window 256] [--output DIR]
//
// Writes DIR/sampling_mosaic.png: the window at each spp, direct (top) and one bounce (bottom).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/default_scene.h"
#include "core/image_io.h"
#include "core/render_job.h"
#include "render/renderer.h"

namespace celestim {
namespace {

struct Options {
  int reference_spp = 1024;
  int window_px = 256;
  std::string output_dir = ".";
};

Options ParseOptions(int argc, char** argv) {
  Options options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--reference-spp") {
      options.reference_spp = std::atoi(argv[i + 1]);
    } else if (flag == "--window") {
      options.window_px = std::atoi(argv[i + 1]);
    } else if (flag == "--output") {
      options.output_dir = argv[i + 1];
    } else {
      std::fprintf(stderr, "unknown option %s\n", flag.c_str());
      std::exit(2);
    }
  }
  const int side = static_cast<int>(std::lround(std::sqrt(options.reference_spp)));
  if (side * side != options.reference_spp || options.window_px < 16) {
    std::fprintf(stderr, "--reference-spp must be a square number, --window at least 16\n");
    std::exit(2);
  }
  return options;
}

// The same camera cut down to a centred window: the principal point moves, f stays.
CameraModel Window(const CameraModel& camera, int size_px) {
  const double x0 = 0.5 * (camera.width() - size_px), y0 = 0.5 * (camera.height() - size_px);
  return CameraModel(size_px,
                     size_px,
                     camera.fx(),
                     camera.fy(),
                     camera.cx() - x0,
                     camera.cy() - y0,
                     camera.distortion());
}

double Rmse(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference = a - b;
  return std::sqrt(cv::mean(difference.mul(difference))[0]);
}

int Run(const Options& options) {
  RenderJob job = MakeDemoJob();
  const auto mesh = BuildBodyMesh(job.bodies[0]);
  Renderer renderer;
  renderer.AddBody(mesh, job.bodies[0]);
  const GeometrySample& sample = job.geometry.samples[0];
  const CameraModel full = job.scene.camera;
  const int window_x0 = (full.width() - options.window_px) / 2;
  const int window_y0 = (full.height() - options.window_px) / 2;
  const cv::Rect window_rect(window_x0, window_y0, options.window_px, options.window_px);

  std::printf("demo body, %dx%d, shadows on; RMSE over the central %dx%d window against %d spp\n",
              full.width(),
              full.height(),
              options.window_px,
              options.window_px,
              options.reference_spp);
  std::printf("| integrator | spp | ms/frame | Mrays/s | RMSE [W/m2/sr] | RMSE / mean |\n");
  std::printf("|---|---|---|---|---|---|\n");
  std::vector<cv::Mat> mosaic_rows;
  for (const int bounces : {0, 1}) {
    SceneDesc reference_scene = job.scene;
    reference_scene.camera = Window(full, options.window_px);
    reference_scene.render.bounces = bounces;
    reference_scene.render.samples_per_pixel = options.reference_spp;
    reference_scene.render.seed = 987654321;
    const cv::Mat reference = renderer.Render(reference_scene, sample).radiance;
    const double mean = cv::mean(reference)[0];
    std::vector<cv::Mat> crops;
    for (const int spp : {1, 4, 16, 64}) {
      SceneDesc scene = job.scene;
      scene.render.bounces = bounces;
      scene.render.samples_per_pixel = spp;
      // Best of three for the timing: the machine has other work.
      double best_s = 1e30;
      RenderedFrame frame;
      for (int repeat = 0; repeat < (spp >= 16 ? 1 : 3); ++repeat) {
        frame = renderer.Render(scene, sample);
        best_s = std::min(best_s, frame.stats.seconds);
      }
      const cv::Mat crop = frame.radiance(window_rect).clone();
      const double rmse = Rmse(crop, reference);
      std::printf("| %s | %d | %.1f | %.1f | %.4f | %.4f |\n",
                  bounces ? "1 bounce" : "direct",
                  spp,
                  1e3 * best_s,
                  frame.stats.TotalRays() / best_s * 1e-6,
                  rmse,
                  rmse / mean);
      std::fflush(stdout);
      crops.push_back(crop);
    }
    crops.push_back(reference);
    cv::Mat row;
    cv::hconcat(crops, row);
    mosaic_rows.push_back(row);
  }
  cv::Mat mosaic;
  cv::vconcat(mosaic_rows, mosaic);
  const std::string path =
      (std::filesystem::path(options.output_dir) / "sampling_mosaic.png").string();
  WritePng(path, QuantizeRadiance(mosaic, job.scene.RadianceFullScale(), 8));
  std::printf("mosaic (1, 4, 16, 64 spp, reference; direct above, 1 bounce below): %s\n",
              path.c_str());
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) { return celestim::Run(celestim::ParseOptions(argc, argv)); }
