// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Time of the noise block on a 1024×1024 16-bit image of a body with a saturated core: all eight
// steps chained (plus the brightness gain), each step alone, and the EMVA sensor model on an
// electron image. Run: build/bench/celestim_noise_bench

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "noise/noise_pipeline.h"
#include "noise/random_variates.h"
#include "tests/noise/test_inputs.h"

namespace celestim {
namespace {

constexpr int kSide = 1024;

// Intensities of a lit disk (its core above full scale, clipped) on a faint background.
cv::Mat BodyIntensity() { return testing::BodyIntensity(kSide, 1.2); }

cv::Mat Body16() {
  cv::Mat image;
  BodyIntensity().convertTo(image, CV_16UC1, 65535);
  return image;
}

// The paper's chain with typical strengths (CORTO's demo values, a 9 px motion blur).
NoiseOptions EverySteps() {
  NoiseOptions o = testing::EveryNoiseStep(1.0, 9, 100, 50);
  o.dead_buckets->random = 2;
  return o;  // blooming σ = 10 px: a 41-tap kernel
}

// Argument: TBB threads (0: every core). OpenCV's filters keep their own thread pool.
void BM_AllSteps16Bit(benchmark::State& state) {
  const cv::Mat image = Body16();
  const NoiseOptions options = EverySteps();
  const int threads = static_cast<int>(state.range(0));
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    arena.execute([&] {
      NoiseOutput out = ApplyNoise(image, options, seed++);
      benchmark::DoNotOptimize(out.image.data);
    });
  }
}
BENCHMARK(BM_AllSteps16Bit)
    ->ArgName("threads")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One step at a time (argument: step number 1 … 8; 3 is the Gaussian imnoise).
void BM_OneStep16Bit(benchmark::State& state) {
  const cv::Mat image = Body16();
  const NoiseOptions all = EverySteps();
  NoiseOptions one;
  switch (state.range(0)) {
    case 1:
      one.gaussian_blur = all.gaussian_blur;
      break;
    case 2:
      one.motion_blur = all.motion_blur;
      break;
    case 3:
      one.generic_noise = all.generic_noise;
      break;
    case 4:
      one.gamma = all.gamma;
      break;
    case 5:
      one.dead_pixels = all.dead_pixels;
      break;
    case 6:
      one.dead_buckets = all.dead_buckets;
      break;
    case 7:
      one.blooming = all.blooming;
      break;
    case 8:
      one.radiation_lines = all.radiation_lines;
      break;
  }
  for (auto _ : state) {
    NoiseOutput out = ApplyNoise(image, one, 1);
    benchmark::DoNotOptimize(out.image.data);
  }
}
BENCHMARK(BM_OneStep16Bit)
    ->ArgName("step")
    ->DenseRange(1, 8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PoissonNoise16Bit(benchmark::State& state) {
  const cv::Mat image = Body16();
  NoiseOptions o;
  o.generic_noise = GenericNoiseOptions{};
  o.generic_noise->type = GenericNoiseType::kPoisson;
  for (auto _ : state) {
    NoiseOutput out = ApplyNoise(image, o, 1);
    benchmark::DoNotOptimize(out.image.data);
  }
}
BENCHMARK(BM_PoissonNoise16Bit)->Unit(benchmark::kMillisecond)->UseRealTime();

// One Poisson draw at mean = arg / 10: inversion below 10, PTRS to 1000, the rounded normal of
// PoissonForSensor above.
void BM_PoissonDraw(benchmark::State& state) {
  const double mean = static_cast<double>(state.range(0)) / 10.0;
  SampleStream stream(1, 2, 3);
  double sum = 0;
  for (auto _ : state) sum += PoissonForSensor(stream, mean);
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoissonDraw)
    ->ArgName("mean_x10")
    ->Arg(5)
    ->Arg(30)
    ->Arg(80)
    ->Arg(99)
    ->Arg(120)
    ->Arg(500)
    ->Arg(3000)
    ->Arg(9990)
    ->Arg(20000);

void BM_EmvaSensorFrame(benchmark::State& state) {
  const cv::Mat electrons = BodyIntensity() * 20000;
  EmvaSensorOptions o;
  o.prnu_percent = 1;
  o.dsnu_e = 2;
  const SensorFixedPatterns patterns = MakeSensorFixedPatterns(electrons.size(), o);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    cv::Mat dn = SimulateSensorFrame(electrons, o, patterns, seed++);
    benchmark::DoNotOptimize(dn.data);
  }
}
BENCHMARK(BM_EmvaSensorFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace celestim

BENCHMARK_MAIN();
