// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Render time and ray throughput for the embedded demo scene at 1024×1024 (1 spp, shadows),
// on every core and on one, in packets and ray by ray; the optics' PSF on a 1024² frame (Gaussian
// σ, Airy with the first dark ring at 1.22, 3.66 and 12.2 px); a close-range frame of the demo body
// with and without sub-facet detail. Run: build/bench/celestim_bench

#include <benchmark/benchmark.h>

#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "core/config_io.h"
#include "core/default_scene.h"
#include "core/frames.h"
#include "core/procedural_body.h"
#include "core/render_job.h"
#include "core/star_catalog.h"
#include "render/job_runner.h"
#include "render/psf.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

// The demo body's mesh, generated once for all benchmarks.
std::shared_ptr<const TriangleMesh> DemoMesh() {
  static const std::shared_ptr<const TriangleMesh> mesh = BuildBodyMesh(MakeDemoJob().bodies[0]);
  return mesh;
}

void BM_RenderDemo(benchmark::State& state) {
  RenderJob job = MakeDemoJob();
  job.scene.render.shadows = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  Renderer renderer(threads);
  renderer.AddBody(DemoMesh(), job.bodies[0].material, job.bodies[0].pass_index);
  renderer.SetPacketRays(state.range(2) != 0);
  double rays = 0;
  for (auto _ : state) {
    RenderedFrame frame = renderer.Render(job.scene, job.geometry.samples[0]);
    benchmark::DoNotOptimize(frame.radiance.data);
    rays += static_cast<double>(frame.stats.TotalRays());
  }
  state.counters["Mrays/s"] = benchmark::Counter(rays * 1e-6, benchmark::Counter::kIsRate);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// packets 0: every ray on its own (Renderer::SetPacketRays), for comparison.
BENCHMARK(BM_RenderDemo)
    ->ArgNames({"shadows", "threads", "packets"})
    ->Args({1, 0, 1})
    ->Args({0, 0, 1})
    ->Args({1, 1, 1})
    ->Args({1, 0, 0})
    ->Args({0, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The demo job as `celestim render` and the Python module render it: every body of the job
// (boulders included) through BuildRenderer, then the digital image developed. The reference for
// bench/python_bench.py, which times the same work through `celestim.Renderer.render`.
void BM_RenderDemoJob(benchmark::State& state) {
  const RenderJob job = MakeDemoJob();
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    RenderedFrame frame = renderer->Render(job.scene, job.geometry.samples[0]);
    const DevelopedFrame developed = DevelopFrame(job.scene, frame.radiance);
    benchmark::DoNotOptimize(developed.digital.data);
  }
}
BENCHMARK(BM_RenderDemoJob)
    ->ArgName("threads")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Exposure timing on the demo body (1024², 1 spp): the instant; a global shutter while the camera
// turns (the image moves 8 px over the exposure: 33 instants at max_step_px 0.25); rolling
// shutters whose rows share 4 bands, 64 bands, and a band per row (1024). The L1 record's
// "exposure" entry says how many instants and bands each rendered.
void BM_RenderDemoExposure(benchmark::State& state) {
  RenderJob job = MakeDemoJob();
  job.scene.outputs.labels = {"l1"};
  const int mode = static_cast<int>(state.range(0));
  GeometrySample sample = job.geometry.samples[0];
  const double f_px = job.scene.camera.fx();
  ExposureDesc exposure;
  exposure.duration_s = 0.01;
  if (mode == 1) {
    // 8 px over 10 ms, about the camera's y axis (inertial frame: the camera's y in inertial).
    sample.camera.angular_velocity_rad_s =
        sample.camera.orientation * Eigen::Vector3d(0, 8.0 / (f_px * exposure.duration_s), 0);
  } else if (mode >= 2) {
    exposure.duration_s = 1e-4;  // short: one instant per band
    exposure.rolling_shutter = true;
    exposure.row_time_s = 1e-5;
    const double bands = mode == 2 ? 4 : mode == 3 ? 64 : 1024;
    // Rows per band = max_step_px / (speed · row_time): speed for that many bands.
    const double speed_px_s = exposure.max_step_px * bands / (1024 * exposure.row_time_s);
    sample.camera.angular_velocity_rad_s =
        sample.camera.orientation * Eigen::Vector3d(0, 0.98 * speed_px_s / f_px, 0);
  }
  if (mode > 0) job.scene.exposure = exposure;
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 0);
  nlohmann::json record;
  for (auto _ : state) {
    RenderedFrame frame = renderer->Render(job.scene, sample);
    benchmark::DoNotOptimize(frame.radiance.data);
    record = frame.l1;
  }
  if (record.contains("exposure")) {
    state.counters["instants"] = record["exposure"]["time_samples_per_window"].get<double>();
    state.counters["bands"] = record["exposure"]["row_bands"].get<double>();
  }
  static const char* kNames[] = {
      "instant", "global 8 px", "rolling 4 bands", "rolling 64 bands", "rolling 1024 bands"};
  state.SetLabel(kNames[mode]);
}
BENCHMARK(BM_RenderDemoExposure)
    ->ArgName("mode")
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The star-tracker demo (`celestim demo --stars`: 20° field, 1024², the asteroid 100 km away):
// the body alone, with the stars to V 7, and to V 10.5 (the catalogue's end). The catalogue is
// read before the timing (StarCatalog::Shared, once per process; BM_StarCatalogRead times it).
void BM_RenderStarTracker(benchmark::State& state) {
  RenderJob job = MakeStarTrackerDemoJob();
  const int mode = static_cast<int>(state.range(0));
  if (mode == 0) job.scene.stars.reset();
  if (mode == 2) job.scene.stars->magnitude_limit = 10.5;
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 0);
  nlohmann::json record;
  renderer->Render(job.scene, job.geometry.samples[0]);  // reads the catalogue
  for (auto _ : state) {
    RenderedFrame frame = renderer->Render(job.scene, job.geometry.samples[0]);
    benchmark::DoNotOptimize(frame.radiance.data);
    record = frame.l1;
  }
  if (record.contains("stars")) state.counters["stars"] = record["stars"]["in_field"].get<double>();
  static const char* kNames[] = {"body only", "stars to V 7", "stars to V 10.5"};
  state.SetLabel(kNames[mode]);
}
BENCHMARK(BM_RenderStarTracker)
    ->ArgName("mode")
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Reading Stellarium's star files down to V 7 and V 10.5, with the sky index; memory held.
void BM_StarCatalogRead(benchmark::State& state) {
  const double limit = state.range(0) / 10.0;
  std::size_t bytes = 0, stars = 0;
  for (auto _ : state) {
    const StarCatalog catalog = StarCatalog::Read({StarCatalogOptions{}.directory, limit});
    bytes = catalog.memory_bytes();
    stars = catalog.stars().size();
    benchmark::DoNotOptimize(stars);
  }
  state.counters["stars"] = static_cast<double>(stars);
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_StarCatalogRead)
    ->ArgName("limit_x10")
    ->Arg(70)
    ->Arg(105)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The cost of labels: none, L1 only, masks, depth maps, every label.
void BM_RenderDemoLabels(benchmark::State& state) {
  RenderJob job = MakeDemoJob();
  const std::vector<std::set<std::string>> label_sets = {
      {},
      {"l1"},
      {"mask_lit", "mask_silhouette", "instance"},
      {"depth_range", "depth_z"},
      {KnownLabels().begin(), KnownLabels().end()}};
  job.scene.outputs.labels = label_sets[static_cast<std::size_t>(state.range(0))];
  Renderer renderer;
  renderer.AddBody(DemoMesh(), job.bodies[0]);
  for (auto _ : state) {
    RenderedFrame frame = renderer.Render(job.scene, job.geometry.samples[0]);
    benchmark::DoNotOptimize(frame.radiance.data);
  }
  static const char* kNames[] = {"none", "l1", "masks+instance", "depths", "all"};
  state.SetLabel(kNames[state.range(0)]);
}
BENCHMARK(BM_RenderDemoLabels)
    ->ArgName("label_set")
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// What skipping empty tiles saves as the demo body recedes: range = demo range × arg / 4 (the
// body fills the frame at 1, covers a few percent at 16, a few hundred pixels at 64), skipping
// on and off (Renderer::SetSkipEmptyTiles). The image is the same either way.
void BM_RenderDemoEmptyTiles(benchmark::State& state) {
  RenderJob job = MakeDemoJob();
  GeometrySample sample = job.geometry.samples[0];
  const Eigen::Vector3d body_m = sample.bodies[0].position_m;
  sample.camera.position_m =
      body_m + (sample.camera.position_m - body_m) * (static_cast<double>(state.range(0)) / 4.0);
  Renderer renderer;
  renderer.AddBody(DemoMesh(), job.bodies[0]);
  renderer.SetSkipEmptyTiles(state.range(1) != 0);
  double primary = 0;
  std::size_t hit_pixels = 0;
  for (auto _ : state) {
    RenderedFrame frame = renderer.Render(job.scene, sample);
    benchmark::DoNotOptimize(frame.radiance.data);
    primary += static_cast<double>(frame.stats.primary_rays);
    hit_pixels = frame.stats.hit_pixels;
  }
  state.counters["primary_rays"] = primary / static_cast<double>(state.iterations());
  state.counters["hit_pixels"] = static_cast<double>(hit_pixels);
}
BENCHMARK(BM_RenderDemoEmptyTiles)
    ->ArgNames({"range_x4", "skip"})
    ->ArgsProduct({{4, 16, 64}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The sampling table's sphere (327 680 flat facets, 200 px across in the 1024² demo camera, 60°
// phase): uniform sampling at arg spp, or (arg 0) adaptive sampling to error target 0.4, the
// target that reaches uniform 16 spp's error (docs/sampling.md). Shows what adaptive sampling
// costs beyond its rays.
void BM_RenderSphereSampling(benchmark::State& state) {
  RenderJob job = MakeDemoJob();
  Renderer renderer;
  BodyDesc body;
  body.material.parameters = {{"albedo", 0.2}};
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(128, 1000.0)), body);
  GeometrySample sample;
  sample.camera.position_m = {0, 0, -20500.0};
  sample.bodies.push_back(Pose{});
  const double phase = 60.0 * std::numbers::pi / 180.0;
  sample.sun.direction = Eigen::Vector3d(std::sin(phase), 0, -std::cos(phase));
  SceneDesc scene = job.scene;
  if (state.range(0) > 0) {
    scene.render.samples_per_pixel = static_cast<int>(state.range(0));
  } else {
    scene.render.error_target = ErrorTargetDesc{};
    scene.render.error_target->relative = 0.4;
    scene.render.error_target->max_samples_per_pixel = 1024;
  }
  double rays = 0;
  for (auto _ : state) {
    RenderedFrame frame = renderer.Render(scene, sample);
    benchmark::DoNotOptimize(frame.radiance.data);
    rays += static_cast<double>(frame.stats.TotalRays());
  }
  state.counters["rays/frame"] = rays / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderSphereSampling)
    ->ArgName("spp")
    ->Arg(1)
    ->Arg(16)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BuildDemoBvh(benchmark::State& state) {
  const auto mesh = DemoMesh();
  const RenderJob job = MakeDemoJob();
  for (auto _ : state) {
    Renderer renderer;
    renderer.AddBody(mesh, job.bodies[0].material, 1);
    benchmark::ClobberMemory();
  }
  state.counters["faces"] = static_cast<double>(mesh->NumFaces());
}
BENCHMARK(BM_BuildDemoBvh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GenerateDemoAsteroid(benchmark::State& state) {
  const RenderJob job = MakeDemoJob();
  for (auto _ : state) {
    benchmark::DoNotOptimize(MakeProceduralAsteroid(job.bodies[0].shape.procedural));
  }
}
BENCHMARK(BM_GenerateDemoAsteroid)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// A 1024² radiance frame through the optics' PSF. Gaussian: σ in px / 10 (range 0); Airy: λ f / D
// in px / 10 (range 1 = 1).
OpticsDesc BenchOptics(bool airy, double size_px) {
  PsfDesc psf;
  if (airy) {
    psf.kind = PsfDesc::Kind::kAiry;
    psf.wavelength_nm = 550;
    psf.aperture_diameter_m = 550e-9 * 1000.0 / size_px;  // f = 1000 px
  } else {
    psf.kind = PsfDesc::Kind::kGaussian;
    psf.gaussians.emplace_back(1.0, size_px);
  }
  OpticsDesc optics;
  optics.psf.emplace_back(0.0, psf);
  return optics;
}

void BM_Psf(benchmark::State& state) {
  const bool airy = state.range(1) != 0;
  const OpticsDesc optics = BenchOptics(airy, state.range(0) / 10.0);
  const CameraModel camera(1024, 1024, 1000.0, 1000.0, 512.0, 512.0);
  cv::Mat radiance(1024, 1024, CV_32F);
  cv::randu(radiance, 0.0f, 1.0f);
  const PsfOperator op(optics, camera);
  for (auto _ : state) {
    cv::Mat out = op.Apply(radiance);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_Psf)
    ->ArgNames({"size_px_x10", "airy"})
    ->Args({5, 0})
    ->Args({10, 0})
    ->Args({20, 0})
    ->Args({50, 0})
    ->Args({10, 1})
    ->Args({30, 1})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Building the Airy kernel alone (done once per frame by Renderer::Render).
void BM_AiryKernel(benchmark::State& state) {
  const OpticsDesc optics = BenchOptics(true, state.range(0) / 10.0);
  const CameraModel camera(1024, 1024, 1000.0, 1000.0, 512.0, 512.0);
  for (auto _ : state) {
    cv::Mat kernel = PsfKernel(optics.psf[0].psf, camera);
    benchmark::DoNotOptimize(kernel.data);
  }
}
BENCHMARK(BM_AiryKernel)->Arg(10)->Arg(30)->Arg(100)->Unit(benchmark::kMillisecond);

// ---- Sub-facet detail at close range -----------------------------------------------------------

// Relief, and with `features` craters and rocks, below the demo body's ~4 m facets.
SurfaceDetailDesc CloseRangeDetail(bool features) {
  SurfaceDetailDesc detail;
  detail.seed = 1;
  detail.relief.rms_height_m = 0.25;
  detail.relief.wavelength_m = 2.0;
  detail.relief.hurst = 0.8;
  if (!features) return detail;
  detail.craters.density_per_m2 = 0.002;
  detail.craters.depth_to_diameter = 0.12;
  detail.boulders.density_per_m2 = 0.05;
  detail.boulders.slope = 2.7;
  detail.boulders.min_diameter_m = 0.1;
  detail.boulders.height_to_diameter = 0.45;
  return detail;
}

// The demo body 100 m below the camera (a facet spans ~90 px), 1024², shadows; range 0: detail
// off (0), relief only (1), relief, craters and rocks (2); range 1: samples per pixel.
// Counters: the amplified triangles of the frame and the time building them.
void BM_RenderCloseRange(benchmark::State& state) {
  static BodyGeometryCache cache;
  RenderJob job = MakeDemoJob();
  if (state.range(0) != 0) job.bodies[0].detail = CloseRangeDetail(state.range(0) == 2);
  job.scene.render.samples_per_pixel = static_cast<int>(state.range(1));
  GeometrySample& sample = job.geometry.samples[0];
  sample.camera.position_m = {0.0, -520.0, 40.0};
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d(0.0, 0.0, 40.0), Eigen::Vector3d::UnitZ());
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 0, &cache);
  for (auto _ : state) {
    RenderedFrame frame = renderer->Render(job.scene, sample);
    benchmark::DoNotOptimize(frame.radiance.data);
    state.counters["triangles"] = static_cast<double>(frame.stats.amplified_triangles);
    state.counters["amplify_ms"] = 1e3 * frame.stats.amplify_seconds;
  }
}
BENCHMARK(BM_RenderCloseRange)
    ->ArgNames({"detail", "spp"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({0, 4})
    ->Args({1, 4})
    ->Args({2, 4})
    ->Args({0, 16})
    ->Args({1, 16})
    ->Args({2, 16})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace celestim

BENCHMARK_MAIN();
