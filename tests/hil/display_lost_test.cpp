// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The X server of a bench's monitor goes away mid-run: `hil run` says "display lost" and ends as a
// device fault (exit 4) instead of Xlib's "X connection broken" exit 1, the samples written are
// complete, and the same command completes the run once a display is back.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/config_io.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "tests/support/require.h"
#include "tests/support/xvfb_server.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

// `celestim hil run` with DISPLAY=`display`, its output in `log`.
pid_t SpawnRun(const fs::path& dir, const std::string& display, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    setenv("DISPLAY", display.c_str(), 1);
    execl(CELESTIM_BINARY,
          CELESTIM_BINARY,
          "--no-progress",
          "hil",
          "run",
          "--scenes",
          (dir / "trajectory.csv").c_str(),
          "--bench",
          (dir / "bench.json").c_str(),
          "-o",
          (dir / "dataset").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int WaitStatus(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::size_t Samples(const fs::path& dataset) {
  std::size_t n = 0;
  if (!fs::is_directory(dataset / "samples")) return 0;
  for (const auto& entry : fs::directory_iterator(dataset / "samples")) {
    n += fs::exists(entry.path() / "image.png");
  }
  return n;
}

std::string Text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(DisplayLost, HilRunEndsAsADeviceFaultAndResumes) {
  testing::XvfbServer xvfb("320x240x24");
  if (xvfb.display().empty()) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_DISPLAY", "Xvfb could not be started");
  }
  testing::TempDir dir("display-lost");
  constexpr std::size_t kPoses = 80;
  RenderJob job = testing::ApproachJob(128, kPoses);
  std::ofstream(dir / "scene.json") << SceneToJson(job.scene).dump(2);
  std::ofstream(dir / "body.json") << BodyToJson(job.bodies[0]).dump(2);
  std::ofstream(dir / "trajectory.csv") << TrajectoryCsv(job.geometry);
  const nlohmann::json bench = {{"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}},
                                {"display",
                                 {{"type", "glfw"},
                                  {"fullscreen", false},
                                  {"window_size_px", {200, 200}},
                                  {"frame_markers", {{"corner", "top_left"}, {"cell_px", 3}}}}},
                                {"camera", {{"type", "screen"}}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);

  const pid_t run = SpawnRun(dir.path(), xvfb.display(), dir / "first.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Samples(dir / "dataset") < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(Samples(dir / "dataset"), 3u) << Text(dir / "first.log");
  xvfb.Stop();
  EXPECT_EQ(WaitStatus(run), 4) << Text(dir / "first.log");
  const std::string first = Text(dir / "first.log");
  EXPECT_NE(first.find("display lost: the X server " + xvfb.display()), std::string::npos) << first;
  EXPECT_EQ(first.find("X connection to"), std::string::npos) << first;  // not Xlib's own exit
  const std::size_t kept = Samples(dir / "dataset");
  ASSERT_LT(kept, kPoses) << "the run ended before the display was stopped";

  testing::XvfbServer again("320x240x24");
  ASSERT_FALSE(again.display().empty());
  const int status = WaitStatus(SpawnRun(dir.path(), again.display(), dir / "second.log"));
  ASSERT_EQ(status, 0) << Text(dir / "second.log");
  EXPECT_EQ(Samples(dir / "dataset"), kPoses);
  EXPECT_NE(Text(dir / "second.log").find(std::to_string(kept) + " already present"),
            std::string::npos)
      << Text(dir / "second.log");
}

}  // namespace
}  // namespace celestim
