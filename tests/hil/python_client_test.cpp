// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The Python client (tools/celestim_hil_client.py, standard library only) drives 100 steps of a
// closed-loop approach against the server on the noise-only bench: each pose comes from the
// centroid of the previous image, so the body, off-centre at first, must end up centred.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/json_reader.h"
#include "hil/server.h"
#include "hil_test_scene.h"
#include "killed_run.h"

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
  HilServer server(options, MakeBenchHandler(bench), 1, BenchDescription(bench, job.scene.camera));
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

// The approach demo against `bench` (a server on loopback); returns the client's exit status and
// its standard error.
std::pair<int, std::string> RunApproach(Bench& bench,
                                        const RenderJob& job,
                                        const std::filesystem::path& dir,
                                        int steps,
                                        nlohmann::json* ping = nullptr) {
  ServerOptions options;
  options.max_requests_per_s = 1000;
  const nlohmann::json description = BenchDescription(bench, job.scene.camera);
  if (ping) *ping = description;
  HilServer server(options, MakeBenchHandler(bench), 1, description);
  std::atomic<bool> stop{false};
  std::thread thread([&] { server.Serve(stop); });
  const std::string errors = (dir / "client_stderr.txt").string();
  const std::string command = "python3 " CELESTIM_SOURCE_DIR
                              "/tools/celestim_hil_client.py approach --port " +
                              std::to_string(server.port()) + " --steps " + std::to_string(steps) +
                              " --out " + (dir / "approach.jsonl").string() + " 2>" + errors;
  const int status = std::system(command.c_str());
  stop = true;
  thread.join();
  std::ifstream in(errors);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

// The mock bench (mock display, synthetic optics, mock camera), calibrated: `ping` gives the
// calibrated bench camera (not the render camera) and the marker's region in its images, and the
// loop that uses them centres the body within 2 px at a range within 1 % of its target.
TEST(PythonClient, ClosedLoopApproachConvergesOnTheMockBenchAndFailsOnAMovedOne) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  testing::TempDir dir("python-mock");
  RenderJob job = testing::ApproachJob(testing::kBenchCameraPx, 1);
  job.scene.camera = CameraModel::FromFocalLength(
      testing::kBenchCameraPx, testing::kBenchCameraPx, 50.7e-3, testing::kBenchPixelUm * 1e-6);
  std::ofstream(dir / "optics.json") << testing::DefectiveBenchOptics().dump(2);
  const nlohmann::json bench_json = {
      {"display",
       {{"type", "mock"},
        {"frame_markers", {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 24}}}}},
      {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
      {"calibration", "calibration"}};
  std::ofstream(dir / "bench.json") << bench_json.dump(2);
  testing::CalibrateWithCli(dir.path());
  {
    Bench bench = BuildBench(LoadBenchConfig((dir / "bench.json").string()), job);
    nlohmann::json ping;
    const auto [status, errors] = RunApproach(bench, job, dir.path(), 40, &ping);
    EXPECT_EQ(status, 0) << errors;
    EXPECT_EQ(ping["camera"]["source"], "calibrated bench camera") << ping.dump(2);
    EXPECT_EQ(ping["width"], testing::kBenchCameraPx);
    EXPECT_EQ(ping["camera"]["pixel_format"], "Mono12");  // the synthetic sensor's 12 bits
    // The calibrated focal length through the collimator, not the render camera's.
    EXPECT_NE(ping["fx_px"].get<double>(), job.scene.camera.fx());
    EXPECT_EQ(ping["render_camera"]["fx_px"].get<double>(), job.scene.camera.fx());
    const nlohmann::json& marker = ping["camera"]["marker_region_px"];
    ASSERT_TRUE(marker.is_array()) << ping.dump(2);
    EXPECT_GT(marker[2].get<int>(), 20);  // 84 × 60 screen px seen at about 0.6 camera px each
  }
  // The screen tilted by a further 1.5° since the calibration: no marker is found, every
  // request fails, and the demo says so with a non-zero exit.
  nlohmann::json moved = testing::DefectiveBenchOptics();
  moved["misalignment"]["tilt_x_deg"] = 1.7;
  std::ofstream(dir / "optics.json") << moved.dump(2);
  Bench bench = BuildBench(LoadBenchConfig((dir / "bench.json").string()), job);
  const auto [status, errors] = RunApproach(bench, job, dir.path(), 3);
  EXPECT_EQ(status, 1) << errors;
  EXPECT_NE(errors.find("approach did not converge: 3 steps failed on the server"),
            std::string::npos)
      << errors;
}

TEST(PythonClient, ADeadPortIsAMessageAndExitCodeTwo) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  testing::TempDir dir("python-dead");
  const std::string command = "python3 " CELESTIM_SOURCE_DIR
                              "/tools/celestim_hil_client.py ping --port 1 2>" +
                              (dir / "err.txt").string();
  const int status = std::system(command.c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 2);
  std::ifstream in(dir / "err.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("cannot reach a server at 127.0.0.1:1"), std::string::npos) << text;
  EXPECT_EQ(text.find("Traceback"), std::string::npos) << text;
}

}  // namespace
}  // namespace celestim
