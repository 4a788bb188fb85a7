// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim hil run` / `celestim hil serve` from the command line: exit codes and messages for
// bad input, a run on the noise-only bench with the demo scene, and a served request from the
// Python client.

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_support.h"

namespace {
namespace fs = std::filesystem;

using HilRun = celestim::cli_test::RunResult;

class HilCli : public celestim::cli_test::CliTest {};

// Two poses of the demo scene (body at the origin, camera 3 km away on −X).
const char* kTrajectory =
    "camera_x_m,camera_y_m,camera_z_m,camera_qw,camera_qx,camera_qy,camera_qz,"
    "body_x_m,body_y_m,body_z_m,body_qw,body_qx,body_qy,body_qz,sun_dx,sun_dy,sun_dz\n"
    "-3000,0,0,0.5,-0.5,0.5,-0.5,0,0,0,1,0,0,0,-0.5,0.8,0.3\n"
    "-2900,0,0,0.5,-0.5,0.5,-0.5,0,0,0,1,0,0,0,-0.5,0.8,0.3\n";

TEST_F(HilCli, BadBenchFieldIsExitCodeTwoNamingTheField) {
  Write("bench.json", R"({"display": {"type": "crt"}})");
  Write("trajectory.csv", kTrajectory);
  const HilRun run = Run("hil run --scenes " + Path("trajectory.csv") + " --bench " +
                         Path("bench.json") + " -o " + Path("out"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/display/type"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("crt"), std::string::npos) << run.output;
}

TEST_F(HilCli, FakeGigeOffLoopbackIsExitCodeTwoNamingTheAddress) {
  Write("bench.json",
        R"({"display": {"type": "mock"},
            "camera": {"type": "fake-gige", "optics": "optics.json", "address": "10.0.0.7"}})");
  Write("trajectory.csv", kTrajectory);
  const HilRun run = Run("hil run --scenes " + Path("trajectory.csv") + " --bench " +
                         Path("bench.json") + " -o " + Path("out"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/camera/address"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("loopback"), std::string::npos) << run.output;
}

TEST_F(HilCli, MissingScenesFileIsExitCodeTwo) {
  const HilRun run = Run("hil run --scenes " + Path("nope.csv") + " -o " + Path("out"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("nope.csv"), std::string::npos) << run.output;
}

TEST_F(HilCli, ServeRefusesNonLoopbackWithoutConsent) {
  const HilRun run = Run("hil serve --listen 0.0.0.0:0");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--allow-remote"), std::string::npos) << run.output;
}

TEST_F(HilCli, RunWritesCompleteSamplesAndTiming) {
  Write("trajectory.csv", kTrajectory);
  const HilRun run = Run("hil run --scenes " + Path("trajectory.csv") + " -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("Hz end to end"), std::string::npos) << run.output;
  for (const char* sample : {"000000", "000001"}) {
    for (const char* file : {"image.png", "l1.json", "transform.json"}) {
      EXPECT_TRUE(fs::exists(dir_ / "out" / "samples" / sample / file)) << sample << "/" << file;
    }
  }
  EXPECT_TRUE(fs::exists(dir_ / "out" / "timing.json"));
  // A rerun finds everything present.
  const HilRun again = Run("hil run --scenes " + Path("trajectory.csv") + " -o " + Path("out"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("0 written, 2 already present"), std::string::npos) << again.output;
}

TEST_F(HilCli, ServeAnswersThePythonClient) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3";
  const std::string port_file = Path("port");
  const std::string serve = std::string(CELESTIM_BINARY) +
                            " --no-progress hil serve --listen 127.0.0.1:0 --max-requests 1 "
                            "--port-file " +
                            port_file + " > " + Path("serve.log") + " 2>&1 &";
  ASSERT_EQ(std::system(serve.c_str()), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(port_file) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(fs::exists(port_file)) << "server did not start";
  std::string port;
  std::ifstream(port_file) >> port;
  // tools/ of the source tree: two folders above this file.
  const fs::path tools = fs::path(__FILE__).parent_path().parent_path().parent_path() / "tools";
  const std::string client = "python3 " + (tools / "celestim_hil_client.py").string() +
                             " ping --port " + port + " > " + Path("ping.json");
  ASSERT_EQ(std::system(client.c_str()), 0);
  std::ifstream in(Path("ping.json"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"width\": 1024"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"protocol_version\": 1"), std::string::npos) << text.str();
}

}  // namespace
