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

// One Poisson draw at mean = arg / 10: the alias tables plus a remainder below 1000, the rounded
// normal of PoissonForSensor above; <false> is the table-free sampler (inversion below 10, PD
// above) at the same means.
template <bool kTables>
void BM_PoissonDraw(benchmark::State& state) {
  const double mean = static_cast<double>(state.range(0)) / 10.0;
  SampleStream stream(1, 2, 3);
  double sum = 0;
  for (auto _ : state) {
    sum += kTables ? PoissonForSensor(stream, mean) : PoissonWithoutTables(stream, mean);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}

void PoissonMeans(benchmark::internal::Benchmark* b) {
  b->ArgName("mean_x10");
  for (const int arg : {5, 30, 80, 99, 120, 500, 3000, 9990, 20000}) b->Arg(arg);
}
BENCHMARK(BM_PoissonDraw<true>)->Apply(PoissonMeans);
BENCHMARK(BM_PoissonDraw<false>)->Apply(PoissonMeans);

// Draws at means that change from one draw to the next, as over an image: a million means spread
// log-uniformly over [0.1, arg] (a cold start for the tables' cache lines, unlike one fixed mean).
template <bool kTables>
void BM_PoissonDrawSpread(benchmark::State& state) {
  std::vector<double> means(1 << 20);
  SampleStream pick(5, 6, 7);
  const double top = static_cast<double>(state.range(0));
  for (double& m : means) m = 0.1 * std::pow(top / 0.1, pick.Next());
  SampleStream stream(1, 2, 3);
  double sum = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const double mean = means[i++ & (means.size() - 1)];
    sum += kTables ? Poisson(stream, mean) : PoissonWithoutTables(stream, mean);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoissonDrawSpread<true>)->ArgName("top")->Arg(30)->Arg(1000);
BENCHMARK(BM_PoissonDrawSpread<false>)->ArgName("top")->Arg(30)->Arg(1000);

// A 1024² disk of `arg` e⁻ at its brightest on a sky of arg/50 (PRNU 1 %, DSNU 2 e⁻): 20000 puts
// the disk's shot noise on the rounded normal, 500 every pixel on the exact draws.
void BM_EmvaSensorFrame(benchmark::State& state) {
  const cv::Mat electrons = BodyIntensity() * static_cast<double>(state.range(0));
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
BENCHMARK(BM_EmvaSensorFrame)
    ->ArgName("peak_e")
    ->Arg(20000)
    ->Arg(500)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace celestim

BENCHMARK_MAIN();
