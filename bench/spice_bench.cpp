// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// SPICE kernels (spice/): loading a kernel set, states with and without LT+S, and rotations of
// the camera and body frames, on the shared data's kernel sets (Dawn: SPK types 1 and 2, CK 2 and
// 3, text PCK; LRO: SPK 13, CK 3, binary PCK; Kaguya: SPK 9, CK 3, binary PCK).
//   celestim_spice_bench [--benchmark_filter=...]      (needs the shared data directory)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "spice/kernel_set.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim::spice {
namespace {

struct Set {
  const char* folder;
  int spacecraft, body;
  double et;
  int camera_frame, body_frame;
};
const Set kSets[] = {
    {"dawn_fc2_ceres_FC21A0038582", -203, 2000001, 488002614.62294483, -203120, 2000001},
    {"lro_nac_M103595705LE", -85, 301, 302228504.36824864, -85600, 31006},
    {"kaguya_mi_MNA_2B2_01_04192S136E3573", -131, 301, 274867895.6626799, -131000, 31006}};

// Every kernel of the set (the generic PCK first); the LRO set takes the Kaguya set's lunar PCK.
KernelSet Load(const Set& set) {
  KernelSet kernels;
  const std::string root = std::string(CELESTIM_SHARED_DIR) + "/data/spice/";
  for (const std::string& f : KernelFilesIn(root + set.folder)) kernels.Load(f);
  if (std::string(set.folder).rfind("lro", 0) == 0) {
    kernels.Load(root + "kaguya_mi_MNA_2B2_01_04192S136E3573/moon_pa_de421_1900-2050.bpc");
  }
  return kernels;
}

bool HaveData(benchmark::State& state) {
  if (std::filesystem::exists(std::string(CELESTIM_SHARED_DIR) + "/data/spice")) return true;
  state.SkipWithError("shared data absent");
  return false;
}

void BM_LoadKernelSet(benchmark::State& state) {
  if (!HaveData(state)) return;
  const Set& set = kSets[state.range(0)];
  for (auto _ : state) benchmark::DoNotOptimize(Load(set).ephemeris().Empty());
  state.SetLabel(set.folder);
}
BENCHMARK(BM_LoadKernelSet)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// 10 000 states per iteration, 0.1 ms apart; the time per state in the counter.
void BM_State(benchmark::State& state) {
  if (!HaveData(state)) return;
  const Set& set = kSets[state.range(0)];
  const auto correction = static_cast<Aberration>(state.range(1));
  const KernelSet kernels = Load(set);
  double sum = 0;
  for (auto _ : state) {
    for (int i = 0; i < 10000; ++i) {
      sum += kernels.ephemeris()
                 .State(set.spacecraft, set.body, set.et + i * 1e-4, correction)
                 .position_km.x();
    }
  }
  benchmark::DoNotOptimize(sum);
  // Seconds per state (printed as e.g. "1.2u": microseconds).
  state.counters["per_state"] =
      benchmark::Counter(10000.0 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(set.folder) + " " + AberrationName(correction));
}
BENCHMARK(BM_State)
    ->ArgsProduct({{0, 1, 2},
                   {static_cast<int>(Aberration::kNone), static_cast<int>(Aberration::kLtS)}})
    ->Unit(benchmark::kMillisecond);

// 10 000 rotations J2000 → camera frame (CK chains) and J2000 → body frame (text or binary PCK).
void BM_Frame(benchmark::State& state) {
  if (!HaveData(state)) return;
  const Set& set = kSets[state.range(0)];
  const bool body = state.range(1) != 0;
  const KernelSet kernels = Load(set);
  double sum = 0;
  for (auto _ : state) {
    for (int i = 0; i < 10000; ++i) {
      sum +=
          kernels.FrameFromJ2000(body ? set.body_frame : set.camera_frame, set.et + i * 1e-4)(0, 0);
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["per_rotation"] =
      benchmark::Counter(10000.0 * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(set.folder) + (body ? " body frame" : " camera frame"));
}
BENCHMARK(BM_Frame)->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace celestim::spice

BENCHMARK_MAIN();
