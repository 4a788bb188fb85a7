// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Procedural body generation: wall time per stage against face and boulder counts, with what
// the result is worth (fitted SFD exponents against the requested ones, volume change). Prints a
// Markdown table (docs/model.md).
//
//   celestim_model_bench [--quick]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <vector>

#include "core/model_generator.h"
#include "tests/core/power_law_fit.h"

namespace {

using celestim::GeneratedBody;
using celestim::ModelConfig;
using celestim::testing::FitTruncatedPowerLaw;

struct Case {
  std::size_t faces;
  int craters;
  int boulders;
};

ModelConfig Config(const Case& c) {
  ModelConfig config;
  config.seed = 7;
  config.base.semi_axes_m = {500.0, 400.0, 300.0};
  config.target_faces = c.faces;
  config.roughness = celestim::FractalOctaves(300.0, 10.0, 7, 0.9);
  if (c.craters > 0) {
    celestim::CraterModel craters;
    craters.sfd = {c.craters, 8.0, 150.0, 2.0};
    config.craters = craters;
  }
  if (c.boulders > 0) {
    celestim::BoulderModel boulders;
    boulders.sfd = {c.boulders, 2.0, 30.0, 3.0};
    config.boulders = boulders;
  }
  return config;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  std::vector<Case> cases = {{100000, 300, 1000},
                             {300000, 1000, 3000},
                             {1000000, 0, 0},
                             {1000000, 1000, 10000},
                             {1000000, 10000, 10000},
                             {2000000, 3000, 30000}};
  if (quick) cases.resize(2);
  std::printf(
      "| faces | craters | boulders | refine s | relief s | boulders s | total s | CPU s | "
      "crater b (req 2) | boulder b (req 3) | volume change %% | placed c/b |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const ModelConfig config = Config(c);
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    const GeneratedBody body = celestim::GenerateBody(config);
    const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<double> crater_d, boulder_d;
    for (const auto& crater : body.craters) crater_d.push_back(crater.diameter_m);
    for (const auto& boulder : body.boulders.boulders) boulder_d.push_back(boulder.diameter_m);
    const auto& r = body.report;
    std::printf(
        "| %zu | %d | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.3f | %.3f | %.3f | %d/%d |\n",
        body.surface.NumFaces(),
        c.craters,
        c.boulders,
        r.seconds_refine,
        r.seconds_relief,
        r.seconds_boulders,
        total,
        cpu,
        FitTruncatedPowerLaw(crater_d, 8.0, 150.0),
        FitTruncatedPowerLaw(boulder_d, 2.0, 30.0),
        100.0 * r.volume_change,
        r.craters_placed,
        r.boulders_placed);
    std::fflush(stdout);
  }
  return 0;
}
