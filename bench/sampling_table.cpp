// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Error against run time at 1024×1024, for the demo body and a Lambert sphere: uniform samples
// per pixel (1, 4, 16, 64) and adaptive sampling to error targets (render.error_target, 0.4 to
// 0.02) × integrator (direct light, one diffuse bounce) → milliseconds per frame, Mrays/s, the
// pixels adaptive sampling refined, and the RMSE against a high-spp reference of the same
// integrator (another seed). The reference is rendered
// on a window around the image centre only (the same pixels of the same camera), which keeps
// the run to minutes; the timed frames are full frames.
//
//   celestim_sampling_table [--reference-spp 1024] [--window 256] [--output DIR]
//
// Writes DIR/sampling_mosaic.png: the window at each spp and at error target 0.1, per scene
// direct (top) and one bounce (bottom).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/default_scene.h"
#include "core/image_io.h"
#include "core/procedural_body.h"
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

struct TableScene {
  std::string name;
  std::unique_ptr<Renderer> renderer;
  SceneDesc scene;
  GeometrySample sample;
};

// The demo body, and a Lambert sphere of 327 680 flat facets, 200 px across inside the 256²
// window, at a 60° phase (limb, terminator and facet edges are its only structure).
std::vector<TableScene> Scenes() {
  std::vector<TableScene> scenes;
  RenderJob job = MakeDemoJob();
  TableScene demo{"demo body", std::make_unique<Renderer>(), job.scene, job.geometry.samples[0]};
  demo.renderer->AddBody(BuildBodyMesh(job.bodies[0]), job.bodies[0]);
  scenes.push_back(std::move(demo));
  TableScene sphere{"sphere", std::make_unique<Renderer>(), job.scene, GeometrySample{}};
  BodyDesc body;
  body.material.parameters = {{"albedo", 0.2}};
  sphere.renderer->AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(128, 1000.0)),
                           body);
  sphere.sample.camera.position_m = {0, 0, -20500.0};
  sphere.sample.bodies.push_back(Pose{});
  const double phase = 60.0 * std::numbers::pi / 180.0;
  sphere.sample.sun.direction = Eigen::Vector3d(std::sin(phase), 0, -std::cos(phase));
  scenes.push_back(std::move(sphere));
  return scenes;
}

int Run(const Options& options) {
  std::vector<cv::Mat> mosaic_rows;
  double full_scale = 1.0;
  for (TableScene& table : Scenes()) {
    const CameraModel full = table.scene.camera;
    full_scale = table.scene.RadianceFullScale();
    const int window_x0 = (full.width() - options.window_px) / 2;
    const int window_y0 = (full.height() - options.window_px) / 2;
    const cv::Rect window_rect(window_x0, window_y0, options.window_px, options.window_px);
    std::printf("\n%s, %dx%d, shadows on; RMSE over the central %dx%d window against %d spp\n",
                table.name.c_str(),
                full.width(),
                full.height(),
                options.window_px,
                options.window_px,
                options.reference_spp);
    std::printf(
        "| integrator | sampling | ms/frame | Mrays/s | refined pixels | RMSE [W/m2/sr] | RMSE / "
        "mean |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const int bounces : {0, 1}) {
      SceneDesc reference_scene = table.scene;
      reference_scene.camera = Window(full, options.window_px);
      reference_scene.render.bounces = bounces;
      reference_scene.render.samples_per_pixel = options.reference_spp;
      reference_scene.render.seed = 987654321;
      const cv::Mat reference = table.renderer->Render(reference_scene, table.sample).radiance;
      const double mean = cv::mean(reference)[0];
      std::vector<cv::Mat> crops;
      struct Mode {
        int spp;
        double target;  // 0: uniform
      };
      const Mode modes[] = {
          {1, 0}, {4, 0}, {16, 0}, {64, 0}, {0, 0.4}, {0, 0.2}, {0, 0.1}, {0, 0.05}, {0, 0.02}};
      for (const Mode& mode : modes) {
        SceneDesc scene = table.scene;
        scene.render.bounces = bounces;
        std::string label;
        if (mode.target > 0) {
          scene.render.error_target = ErrorTargetDesc{};
          scene.render.error_target->relative = mode.target;
          scene.render.error_target->max_samples_per_pixel = 1024;
          char text[64];
          std::snprintf(text, sizeof(text), "error target %.3g", mode.target);
          label = text;
        } else {
          scene.render.samples_per_pixel = mode.spp;
          label = std::to_string(mode.spp) + " spp";
        }
        // Best of three for the timing: the machine has other work.
        double best_s = 1e30;
        RenderedFrame frame;
        for (int repeat = 0; repeat < (mode.spp >= 16 ? 1 : 3); ++repeat) {
          frame = table.renderer->Render(scene, table.sample);
          best_s = std::min(best_s, frame.stats.seconds);
        }
        const cv::Mat crop = frame.radiance(window_rect).clone();
        const double rmse = Rmse(crop, reference);
        std::printf("| %s | %s | %.1f | %.1f | %zu | %.4f | %.4f |\n",
                    bounces ? "1 bounce" : "direct",
                    label.c_str(),
                    1e3 * best_s,
                    frame.stats.TotalRays() / best_s * 1e-6,
                    frame.stats.refined_pixels,
                    rmse,
                    rmse / mean);
        std::fflush(stdout);
        if (mode.target == 0 || mode.target == 0.1) crops.push_back(crop);
      }
      crops.push_back(reference);
      cv::Mat row;
      cv::hconcat(crops, row);
      mosaic_rows.push_back(row);
    }
  }
  cv::Mat mosaic;
  cv::vconcat(mosaic_rows, mosaic);
  const std::string path =
      (std::filesystem::path(options.output_dir) / "sampling_mosaic.png").string();
  WritePng(path, QuantizeRadiance(mosaic, full_scale, 8));
  std::printf(
      "mosaic (1, 4, 16, 64 spp, error target 0.1, reference; per scene direct above, 1 bounce "
      "below): %s\n",
      path.c_str());
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) { return celestim::Run(celestim::ParseOptions(argc, argv)); }
