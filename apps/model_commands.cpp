// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim model generate`: a procedural body (surface, boulder instances, crater catalogue)
// from a Model JSON or a built-in example, with optional preview renders. docs/model.md.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "apps/command_registry.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/model_config.h"
#include "core/model_generator.h"
#include "core/model_io.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

struct GenerateArgs {
  std::string config;
  std::string example;
  std::string output_dir;
  std::string format = "obj";
  std::string preview;         // PNG of the rendered body
  std::string preview_labels;  // PNG of the hierarchical classes and crater rims
  int preview_size_px = 512;
  long long seed = -1;         // < 0: the config's
  long long target_faces = 0;  // 0: the config's
};

// A camera 30° wide looking at the body from −Y (image up = +Z), the Sun at the upper left
// (57° phase), as in the demo.
struct PreviewView {
  SceneDesc scene;
  GeometrySample sample;
};

PreviewView MakePreviewView(double bounding_radius_m, int size_px) {
  PreviewView view;
  const double fov_rad = 30.0 * std::numbers::pi / 180.0;
  view.scene.camera = CameraModel::FromFieldOfView(size_px, size_px, fov_rad);
  view.scene.sun.irradiance_W_m2 = 1361.0;
  view.scene.render.samples_per_pixel = 4;
  const double distance_m = 1.15 * bounding_radius_m / std::tan(0.5 * fov_rad);
  view.sample.bodies.push_back(Pose{});
  view.sample.camera.position_m = {0.0, -distance_m, 0.0};
  view.sample.camera.orientation =
      LookAt(view.sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  view.sample.sun.direction = Eigen::Vector3d(-0.6, -0.55, 0.58).normalized();
  return view;
}

void WritePreviews(const GeneratedBody& body, const GenerateArgs& args, int threads) {
  if (args.preview.empty() && args.preview_labels.empty()) return;
  Renderer renderer(threads);
  BodyDesc desc;
  desc.name = "generated";
  desc.material.parameters = {{"albedo", 0.15}};
  const BodyGeometry geometry = GeometryOf(std::make_shared<const GeneratedBody>(body));
  AddBody(renderer, geometry, desc);
  PreviewView view = MakePreviewView(geometry.mesh->BoundingRadius(), args.preview_size_px);
  view.scene.outputs.labels = {"class_hierarchy", "crater_rim"};
  const RenderedFrame frame = renderer.Render(view.scene, view.sample);
  // Grey levels: an albedo-0.2 Lambertian surface at normal incidence is full scale, gamma 1/2.2
  // so that the dark side's relief stays visible.
  const double full_scale = 0.2 * 1361.0 / std::numbers::pi;
  cv::Mat grey(frame.radiance.size(), CV_8UC1);
  for (int r = 0; r < grey.rows; ++r) {
    for (int c = 0; c < grey.cols; ++c) {
      const double x = std::clamp(frame.radiance.at<float>(r, c) / full_scale, 0.0, 1.0);
      grey.at<uint8_t>(r, c) = static_cast<uint8_t>(std::lround(255.0 * std::pow(x, 1.0 / 2.2)));
    }
  }
  if (!args.preview.empty()) WritePng(args.preview, grey);
  if (args.preview_labels.empty()) return;
  // Figure 6 of the paper: background black, surface grey (shaded), small boulders blue,
  // prominent boulders orange; crater rims red on top.
  const cv::Mat& classes = frame.labels.at("class_hierarchy");
  const cv::Mat& rims = frame.labels.at("crater_rim");
  cv::Mat colour(grey.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int r = 0; r < grey.rows; ++r) {
    for (int c = 0; c < grey.cols; ++c) {
      const int k = classes.at<uint8_t>(r, c);
      const int g = grey.at<uint8_t>(r, c);
      cv::Vec3b& out = colour.at<cv::Vec3b>(r, c);  // BGR
      if (k == 1)
        out = cv::Vec3b(static_cast<uint8_t>(60 + g / 2),
                        static_cast<uint8_t>(60 + g / 2),
                        static_cast<uint8_t>(60 + g / 2));
      if (k == 2) out = cv::Vec3b(230, 140, 40);
      if (k == 3) out = cv::Vec3b(30, 150, 255);
      if (k == 1 && rims.at<uint16_t>(r, c) > 0) out = cv::Vec3b(40, 40, 230);
    }
  }
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", colour, png)) throw InputError(args.preview_labels + ": cannot encode");
  WriteFileAtomically(args.preview_labels, png);
}

int RunGenerate(const GenerateArgs& args, const CommonOptions& common) {
  if (args.config.empty() == args.example.empty()) {
    throw InputError("model generate: give either --config FILE or --example NAME");
  }
  ModelConfig config =
      args.example.empty() ? ReadModelConfigFile(args.config) : ExampleModel(args.example);
  if (args.seed >= 0) config.seed = static_cast<std::uint64_t>(args.seed);
  if (args.target_faces < 0) throw InputError("--target-faces must be positive");
  if (args.target_faces > 0) config.target_faces = static_cast<std::size_t>(args.target_faces);
  if (args.format != "obj" && args.format != "ply") {
    throw InputError("--format must be obj or ply (value: " + args.format + ")");
  }
  const GeneratedBody body = GenerateBody(config);
  const ModelReport& r = body.report;
  const std::vector<std::string> files =
      WriteGeneratedBody(body, config, args.output_dir, args.format);
  WritePreviews(body, args, common.threads);
  if (!common.quiet) {
    std::printf("celestim: generated body in %s\n", args.output_dir.c_str());
    std::printf("  surface: %zu faces, %zu vertices (%d Loop levels), volume change %.3f %%%s\n",
                body.surface.NumFaces(),
                body.surface.NumVertices(),
                r.loop_levels,
                100.0 * r.volume_change,
                r.volume_restored ? " (restored)" : "");
    std::printf("  craters: %d of %d placed; boulders: %d of %d placed, %zu rock meshes\n",
                r.craters_placed,
                r.craters_requested,
                r.boulders_placed,
                r.boulders_requested,
                body.boulders.rocks.size());
    std::printf("  time: refine %.2f s, relief %.2f s, boulders %.2f s\n",
                r.seconds_refine,
                r.seconds_relief,
                r.seconds_boulders);
    for (const std::string& f : files) spdlog::debug("wrote {}", f);
  }
  return kExitOk;
}

void AddModelCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* model = app.add_subcommand("model", "Procedural bodies: craters, boulders, terrain");
  model->require_subcommand(1);
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* generate = model->add_subcommand(
      "generate", "Generate a body from a Model JSON or an example (docs/model.md)");
  generate->add_option("-c,--config", args->config, "Model JSON file");
  generate->add_option("--example", args->example, "Built-in example")
      ->check(CLI::IsMember(ExampleModelNames()));
  generate->add_option("-o,--output", args->output_dir, "Output directory")->required();
  generate->add_option("--format", args->format, "Surface file format: obj or ply")
      ->capture_default_str();
  generate->add_option("--seed", args->seed, "Override the model's seed");
  generate->add_option("--target-faces", args->target_faces, "Override the target face count");
  generate->add_option("--preview", args->preview, "Write a rendered preview PNG");
  generate->add_option("--preview-labels",
                       args->preview_labels,
                       "Write a PNG of the classes (surface, small/prominent boulders, rims)");
  generate->add_option("--preview-size", args->preview_size_px, "Preview width and height, px")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  table.Add(generate, [args, &common] { return RunGenerate(*args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddModelCommands);

}  // namespace
}  // namespace celestim
