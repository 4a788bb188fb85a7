// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Post-processing cost: one rendered 2048×2048 16-bit image of a sphere (about 1000 px across, 60°
// phase) to a 128×128 sample, with its labels (two masks, depth, normals and the L1 point labels)
// or without. Detection (Otsu, components, Γ, CoB) runs once per image and is included; the
// image is rendered once, outside the timing. Run: build/bench/celestim_postproc_bench

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "core/frames.h"
#include "core/image_io.h"
#include "core/procedural_body.h"
#include "postproc/labels.h"
#include "postproc/pipeline.h"
#include "render/renderer.h"

namespace celestim {
namespace {

struct BenchInput {
  cv::Mat image;
  std::map<std::string, cv::Mat> maps;
  nlohmann::json l1;
};

const BenchInput& Input() {
  static const BenchInput* input = [] {
    Renderer renderer;
    BodyDesc body;
    body.name = "ball";
    body.shape.kind = ShapeDesc::Kind::kSphere;
    body.material = {"lambert", {{"albedo", 0.3}}};
    renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(100)), body);
    SceneDesc scene;
    scene.camera = CameraModel(2048, 2048, 5000.0, 5000.0, 1024.0, 1024.0);
    scene.sun.irradiance_W_m2 = 1361.0;
    scene.outputs.labels = {"l1", "mask_lit", "mask_silhouette", "depth_range", "normal_camera"};
    GeometrySample sample;
    sample.bodies = {Pose{}};
    sample.camera.position_m = {0, -10, 0};
    sample.camera.orientation = LookAt(sample.camera.position_m, {0.2, 0, 0.1}, {0, 0, 1});
    sample.sun.direction = Eigen::Vector3d(0.87, -0.5, 0.0).normalized();
    RenderedFrame frame = renderer.Render(scene, sample);
    auto* result = new BenchInput;
    result->image = QuantizeRadiance(frame.radiance, scene.RadianceFullScale(), 16);
    result->maps = std::move(frame.labels);
    result->l1 = std::move(frame.l1);
    return result;
  }();
  return *input;
}

void BM_Postproc2048To128(benchmark::State& state) {
  const bool with_labels = state.range(0) != 0;
  const BenchInput& input = Input();
  PipelineOptions options;  // Otsu, N = 1, tight γ, area resampling, M = 128
  PipelineWorkspace ws;
  cv::Mat image_s2, map_s2;
  int repeat = 0;
  for (auto _ : state) {
    const BodyDetection detection = DetectBody(input.image, options, ws);
    const PostprocTransform t = PlanTransform(detection, options, {0, 0, repeat++});
    TransformImage(input.image, t, ws, image_s2);
    benchmark::DoNotOptimize(image_s2.data);
    if (!with_labels) continue;
    const cv::Mat coverage = BodyCoverage(input.maps);
    for (const auto& [key, map] : input.maps) {
      TransformLabelMap(map, coverage, t, MapPolicyFor(key, map, Interpolation::kArea), ws, map_s2);
      benchmark::DoNotOptimize(map_s2.data);
    }
    const PointLabels s2 =
        PointLabelsS0ToS2(ReadL1PointLabels(input.l1, "l1", detection.blobs.cob_px), t);
    benchmark::DoNotOptimize(s2.bodies.data());
  }
  state.counters["gamma_px"] =
      PlanTransform(DetectBody(input.image, options, ws), options, {}).gamma_u_px;
}
BENCHMARK(BM_Postproc2048To128)
    ->ArgName("labels")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace
}  // namespace celestim

BENCHMARK_MAIN();
