// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The Python client (tools/celestim_hil_client.py, standard library only) drives 100 steps of a
// closed-loop approach against the server on the noise-only bench: each pose comes from the
// centroid of the previous image, so the body, off-centre at first, must end up centred.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "core/json_reader.h"
#include "hil/server.h"
#include "hil_test_scene.h"

namespace celestim {
namespace {

TEST(PythonClient, ClosedLoopApproachCentresTheBody) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  testing::TempDir dir("python");
  RenderJob job = testing::ApproachJob(128, 1);
  BenchConfig config;
  Bench bench = BuildBench(config, job);
  ServerOptions options;  // loopback, any free port
  options.max_requests_per_s = 1000;
  HilServer server(options,
                   MakeBenchHandler(bench),
                   1,
                   {{"width", 128}, {"height", 128}, {"fx_px", job.scene.camera.fx()}});
  std::atomic<bool> stop{false};
  std::thread thread([&] { server.Serve(stop); });
  const std::string out = (dir / "approach.jsonl").string();
  const std::string command = "python3 " CELESTIM_SOURCE_DIR
                              "/tools/celestim_hil_client.py approach --port " +
                              std::to_string(server.port()) + " --steps 100 --out " + out;
  const int status = std::system(command.c_str());
  stop = true;
  thread.join();
  ASSERT_EQ(status, 0) << command;
  std::ifstream in(out);
  std::string line;
  std::vector<nlohmann::json> steps;
  while (std::getline(in, line)) steps.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(steps.size(), 100u);
  const auto offset_px = [](const nlohmann::json& step) {
    const auto& c = step["centroid_px"];
    return std::hypot(c[0].get<double>() - 64.0, c[1].get<double>() - 64.0);
  };
  for (const nlohmann::json& step : steps) ASSERT_FALSE(step["centroid_px"].is_null()) << step;
  // 4° of pointing error at 9 km is ≈ 26 px of this 20° camera; the loop removes it and the
  // range shrinks to 3 km.
  EXPECT_GT(offset_px(steps.front()), 15.0);
  EXPECT_LT(offset_px(steps.back()), 2.0);
  EXPECT_NEAR(steps.back()["range_m"].get<double>(), 3000.0, 300.0);
  EXPECT_TRUE(steps.back()["timings_s"].contains("render"));
  EXPECT_EQ(server.stats().ok, 101u);  // ping + 100 renders
  EXPECT_EQ(server.stats().errors, 0u);
}

}  // namespace
}  // namespace celestim
