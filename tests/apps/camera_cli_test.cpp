// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim camera grab|info|list` end to end against celestim-fake-gige. Each run happens inside
// a private network namespace holding only loopback (`unshare -n`, as root), so that nothing can
// leave the machine, discovery included; skipped where that is not possible.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/require.h"

namespace {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string output;
};

// The fake camera is built beside the celestim executable (build/mocks, build/apps).
fs::path FakeCamera() {
  return fs::path(CELESTIM_BINARY).parent_path().parent_path() / "mocks" / "celestim-fake-gige";
}

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class CameraCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::geteuid() != 0) {
      CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_GIGE",
                                    "needs root for a private network namespace");
    }
    if (std::system("unshare -n ip link set lo up >/dev/null 2>&1") != 0) {
      CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_GIGE",
                                    "needs unshare (util-linux) and ip (iproute2)");
    }
    if (!fs::exists(FakeCamera())) {
      CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_GIGE", "not built: " << FakeCamera());
    }
    dir_ = fs::temp_directory_path() /
           ("celestim_camera_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Runs `celestim <arguments>` with the fake camera serving on 127.0.0.61 in a fresh
  // network namespace.
  RunResult RunWithCamera(const std::string& arguments) {
    const fs::path script = dir_ / "run.sh";
    std::ofstream(script) << "ip link set lo up && ip addr add 127.0.0.61/32 dev lo || exit 90\n"
                          << FakeCamera().string() << " --address 127.0.0.61 > "
                          << (dir_ / "fake.log").string() << " 2>&1 &\n"
                          << "fake=$!\n"
                          << "for i in $(seq 200); do grep -q ready "
                          << (dir_ / "fake.log").string() << " && break; sleep 0.1; done\n"
                          << CELESTIM_BINARY << " --no-progress " << arguments << "\n"
                          << "code=$?\nkill $fake\nwait $fake 2>/dev/null\nexit $code\n";
    const fs::path log = dir_ / "log.txt";
    const std::string command = "unshare -n sh " + script.string() + " >" + log.string() + " 2>&1";
    const int status = std::system(command.c_str());
    RunResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.output = Read(log);
    return result;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// The fake's test pattern, restated (mocks/fake_gige_camera.h): (x*7 + y*13 + id*101) mod 256
// at sensor pixel (x, y).
cv::Mat Pattern(unsigned long long frame_id, int x0, int y0, int width, int height) {
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(
          (static_cast<unsigned long long>(x0 + x) * 7 +
           static_cast<unsigned long long>(y0 + y) * 13 + frame_id * 101) &
          0xff);
    }
  }
  return image;
}

TEST_F(CameraCli, GrabWritesTheServedFramesAndTheirTable) {
  const RunResult run = RunWithCamera("camera grab --id aravis:127.0.0.61 -n 4 -o " + Path("out") +
                                      " --exposure 2500 --roi 16 8 64 32");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("exposure 2500 us"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("4 of 4 frames saved"), std::string::npos) << run.output;
  std::istringstream table(Read(dir_ / "out" / "frames.csv"));
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "index,frame_id,status,device_timestamp_s,host_timestamp_s,file,detail");
  int rows = 0;
  while (std::getline(table, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_GE(fields.size(), 6u) << line;
    ++rows;
    if (fields[2] != "complete") continue;
    const cv::Mat image = cv::imread((dir_ / "out" / fields[5]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(image.type(), CV_8UC1);
    const cv::Mat expected = Pattern(std::stoull(fields[1]), 16, 8, 64, 32);
    EXPECT_EQ(cv::norm(image, expected, cv::NORM_INF), 0) << fields[5];
  }
  EXPECT_EQ(rows, 4);
}

TEST_F(CameraCli, InfoListsFeaturesWithTheirRanges) {
  const RunResult run = RunWithCamera("camera info --id aravis:127.0.0.61");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("GigE Vision Aravis Fake, serial CELESTIM01"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("ExposureTimeAbs"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("[10, 1e+07]"), std::string::npos) << run.output;
}

TEST_F(CameraCli, ListFindsTheCameraOnThePrivateLoopback) {
  const RunResult run = RunWithCamera("camera list");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("CELESTIM01"), std::string::npos) << run.output;
}

TEST_F(CameraCli, BadValuesAreExitCodeTwoWithTheLimits) {
  RunResult run =
      RunWithCamera("camera grab --id aravis:127.0.0.61 -n 1 -o " + Path("bad") + " --exposure -5");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("[1e-05, 10] s"), std::string::npos) << run.output;
  run = RunWithCamera("camera grab --id aravis:127.0.0.61 -n 1 -o " + Path("bad") +
                      " --roi 2000 0 100 100");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("x + width <= 2048"), std::string::npos) << run.output;
  run = RunWithCamera("camera info --id usb:0");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("usb:0"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad" / "frames.csv"));
}

TEST_F(CameraCli, GrabWithEveryFrameLostIsACameraFault) {
  // A zero timeout: no frame can arrive, so nothing is saved.
  const RunResult run =
      RunWithCamera("camera grab --id aravis:127.0.0.61 -n 3 --timeout 0 -o " + Path("lost"));
  EXPECT_EQ(run.exit_code, 4) << run.output;
  EXPECT_NE(run.output.find("camera fault: no frame arrived in 3 grabs"), std::string::npos)
      << run.output;
  EXPECT_TRUE(fs::exists(dir_ / "lost" / "frames.csv"));
}

}  // namespace
