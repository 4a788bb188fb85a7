// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim spice state | time` on the Dawn kernel set of the shared data, through a meta-kernel,
// and its errors (exit 2 naming the file, the body and the coverage).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/apps/cli_support.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim::cli_test {
namespace {

const std::string kDawn =
    std::string(CELESTIM_SHARED_DIR) + "/data/spice/dawn_fc2_ceres_FC21A0038582";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class SpiceCli : public CliTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kDawn)) GTEST_SKIP() << kDawn << " not found (shared data absent)";
    CliTest::SetUp();
    // A meta-kernel with a path symbol, as missions ship them.
    Write(
        "dawn.tm",
        "\\begindata\nPATH_VALUES = ( '" + kDawn +
            "' )\nPATH_SYMBOLS = ( 'D' )\nKERNELS_TO_LOAD = ( '$D/naif0012.tls'\n"
            "  '$D/FC21A0038582_15170161546F6F_0.xsp'\n"
            "  '$D/FC21A0038582_15170161546F6F_1.xsp'\n"
            "  '$D/dawn_v15.tf' '$D/DAWN_203_SCLKSCET.00091.tsc'\n"
            "  '$D/dawn_sc_150615_150621_0_sliced_-203000.xc' '$D/dawn_fc_v3_0_sliced_-203120.xc'\n"
            "  '$D/pck00009.tpc' '$D/dawn_ceres_v05.tpc' '$D/dawn_ceres_v00.tf' )\n\\begintext\n");
  }
};

TEST_F(SpiceCli, StateMatchesTheIsd) {
  const RunResult run =
      Run("spice state -k " + Path("dawn.tm") +
          " --target DAWN --observer CERES --abcorr LT+S -t 'ET 488002614.62294483' --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json states = nlohmann::json::parse(run.output.substr(run.output.find('[')));
  ASSERT_EQ(states.size(), 1u);
  // dawnfc_isd.json, instrument_position at its centre time.
  const double expected[3] = {-678.145360419934, 2026.1409618562566, -4375.770027129584};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(states[0]["position_km"][i].get<double>(), expected[i], 4869.5 * 1e-9);
  }
}

TEST_F(SpiceCli, FrameMatchesTheIsdsPointingAndStateTurnsIntoTheBodyFrame) {
  RunResult run = Run("spice frame -k " + Path("dawn.tm") +
                      " --from J2000 --to DAWN_FC2 -t 'ET 488002614.62294483' --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json frames = nlohmann::json::parse(run.output.substr(run.output.find('[')));
  // dawnfc_isd.json instrument_pointing (J2000 → DAWN_FC2, −203120), up to the quaternion's sign.
  const double truth[4] = {
      0.5213647259158684, -0.17475033868107043, 0.13616771930072985, -0.8240749322251953};
  double same = 0, opposite = 0;
  for (int i = 0; i < 4; ++i) {
    same = std::max(same, std::abs(frames[0]["quaternion_wxyz"][i].get<double>() - truth[i]));
    opposite =
        std::max(opposite, std::abs(frames[0]["quaternion_wxyz"][i].get<double>() + truth[i]));
  }
  EXPECT_LT(std::min(same, opposite), 1e-11) << run.output;
  // The spacecraft in the Ceres body frame: the same range as in J2000.
  run = Run("spice state -k " + Path("dawn.tm") +
            " --target DAWN --observer CERES --abcorr LT+S --frame CERES_FIXED -t 'ET "
            "488002614.62294483' --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json state = nlohmann::json::parse(run.output.substr(run.output.find('[')));
  const double range = std::hypot(state[0]["position_km"][0].get<double>(),
                                  state[0]["position_km"][1].get<double>(),
                                  state[0]["position_km"][2].get<double>());
  EXPECT_NEAR(range, 4869.547377, 1e-6);
}

TEST_F(SpiceCli, RenderTakesAGeometryThatNamesKernels) {
  Write("kernels.json", R"({"kernels": ["dawn.tm"], "times": ["ET 488002614.62294483"],
    "observer": "DAWN", "camera_frame": "DAWN_FC2", "bodies": [{"body": "CERES", "frame": "CERES_FIXED"}]})");
  // Dawn FC2: 1024 px over 5.47°; Ceres, 4870 km away and 470 km in radius, fills the frame.
  Write("scene.json", R"({"camera": {"fov_deg": 5.47, "resolution_px": [64, 64]},
    "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 30}, "sun": {"irradiance_W_m2": 166}})");
  Write("ceres.json", R"({"name": "ceres", "shape": {"sphere": {"radius_m": 470000}},
    "material": {"model": "lambert", "albedo": 0.09}})");
  RunResult run = Run("spice geometry " + Path("kernels.json") + " -o " + Path("geometry.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("1 samples from the kernels"), std::string::npos) << run.output;
  run = Run("render --scene " + Path("scene.json") + " --geometry " + Path("kernels.json") +
            " --body " + Path("ceres.json") + " -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const cv::Mat image = cv::imread(Path("out/img/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  EXPECT_GT(cv::countNonZero(image), 64 * 64 / 2) << "Ceres fills the field";
}

// A dataset flown along a trajectory from the kernels: the camera where Dawn was relative to
// Ceres, in Ceres' body-fixed frame, over 10 s.
TEST_F(SpiceCli, DatasetTrajectoryFromKernels) {
  Write("orbit.json", R"({"kernels": ["dawn.tm"],
    "span": {"start": "ET 488002610", "stop": "ET 488002620", "step_s": 5},
    "observer": "DAWN", "camera_frame": "DAWN_FC2", "bodies": [{"body": "CERES", "frame": "CERES_FIXED"}]})");
  Write("ds.json", R"({"samples": 2, "seed": 1,
    "scene": {"camera": {"resolution_px": [16, 16], "fov_deg": 20},
              "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 300}},
    "body": {"shape": {"sphere": {"radius_m": 470000, "frequency": 8}},
             "material": {"model": "lambert", "albedo": 0.09}},
    "viewpoint": {"direction": {"mode": "trajectory", "file": "orbit.json"},
                  "sun": {"phase_deg": 30}},
    "labels": ["l1"]})");
  const RunResult run = Run("dataset generate " + Path("ds.json") + " -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::vector<fs::path> fragments;
  for (const auto& entry : fs::directory_iterator(Path("out/manifest.d"))) {
    fragments.push_back(entry.path());
  }
  ASSERT_EQ(fragments.size(), 2u);
  std::sort(fragments.begin(), fragments.end());
  std::ifstream in(fragments[0]);
  const nlohmann::json line = nlohmann::json::parse(in);
  // 4869.5 km from Ceres' centre at the image epoch (the ISD's range), 4.6 s later.
  EXPECT_NEAR(line["viewpoint"]["range_m"].get<double>(), 4869.5e3, 2e3) << line.dump();
}

// `mission import` of the Dawn FC label with the kernels: without the instrument kernel the
// camera model is named missing (exit 2); with it, the scene is written with the ISD's range.
TEST_F(SpiceCli, MissionImportFromALabelAndKernels) {
  const std::string label = ReadFile(kDawn + "/FC21A0038582_15170161546F6F_pds3.lbl");
  ASSERT_LE(label.size(), 25u * 512u);
  Write("fc.img", label + std::string(25 * 512 - label.size(), ' ') + std::string(1 << 21, '\0'));
  RunResult run = Run("mission import " + Path("fc.img") + " --kernels " + Path("dawn.tm") +
                      " -o " + Path("scene"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("camera model"), std::string::npos) << run.output;
  run = Run("mission import " + Path("fc.img") + " --kernels " + Path("dawn.tm") + " --kernels " +
            kDawn + "/dawn_fc_v10.ti --kernels " + kDawn + "/dawnfcAddendum002.ti -o " +
            Path("scene"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("range 4869.547"), std::string::npos) << run.output;
  const nlohmann::json scene = nlohmann::json::parse(ReadFile(Path("scene/scene.json")));
  EXPECT_NEAR(scene["camera"]["pixel_aspect"].get<double>(), 0.014 / 0.0140088, 1e-9);
}

// A push-broom frame flown from the kernels: a detector line (camera.line_scan) and a span of
// times, one per row; `render` writes one frame with a row per time.
TEST_F(SpiceCli, LineScanFrameFromKernels) {
  Write("rows.json", R"({"kernels": ["dawn.tm"],
    "span": {"start": "ET 488002610", "stop": "ET 488002619.9", "step_s": 0.2},
    "observer": "DAWN", "camera_frame": "DAWN_FC2", "bodies": [{"body": "CERES", "frame": "CERES_FIXED"}]})");
  Write("line.json", R"({"camera": {"fov_deg": 5.47, "resolution_px": [64, 1], "line_scan": true},
    "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 30}, "sun": {"irradiance_W_m2": 166}})");
  Write("ceres.json", R"({"name": "ceres", "shape": {"sphere": {"radius_m": 470000}},
    "material": {"model": "lambert", "albedo": 0.09}})");
  RunResult run = Run("render --scene " + Path("line.json") + " --geometry " + Path("rows.json") +
                      " --body " + Path("ceres.json") + " -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const cv::Mat image = cv::imread(Path("out/img/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.rows, 50);
  ASSERT_EQ(image.cols, 64);
  EXPECT_GT(cv::countNonZero(image), 64 * 50 / 2) << "Ceres fills the line at every row";
  EXPECT_FALSE(fs::exists(Path("out/img/000001.png")));
  // A line-scan camera more than one row high is refused, naming the field.
  Write("tall.json", R"({"camera": {"fov_deg": 5.47, "resolution_px": [64, 2], "line_scan": true},
    "sun": {"irradiance_W_m2": 166}})");
  run = Run("render --scene " + Path("tall.json") + " --geometry " + Path("rows.json") +
            " --body " + Path("ceres.json") + " -o " + Path("tall"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/camera/line_scan"), std::string::npos) << run.output;
}

TEST_F(SpiceCli, TimeReadsUtcAndTheLeapSecond) {
  const RunResult run =
      Run("spice time -k " + Path("dawn.tm") + " -t 2016-12-31T23:59:60.5 -t 'ET 0'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("UTC 2016-12-31T23:59:60.500000"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("ET 0.000000000  UTC 2000-01-01T11:58:55.816073"), std::string::npos)
      << run.output;
}

TEST_F(SpiceCli, ErrorsNameTheBodyTheTimeAndTheFile) {
  RunResult run =
      Run("spice state -k " + Path("dawn.tm") + " --target DAWN --observer CERES -t 2020-01-01");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no SPK segment gives body -203 at ET 631108869.18"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("coverage [488001146.576440, 488001877.240439]"), std::string::npos)
      << run.output;
  run =
      Run("spice state -k " + Path("dawn.tm") + " --target NOWHERE --observer CERES -t 2020-01-01");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--target: no body named 'NOWHERE'"), std::string::npos) << run.output;
  Write("cut.xsp", "DAFETF NAIF DAF ENCODED TRANSFER FILE\n'DAF/SPK '\n'2'\n'6'\n");
  run = Run("spice state -k " + Path("cut.xsp") + " --target 1 --observer 0 -t 'ET 0'");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("cut.xsp"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("truncated"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace celestim::cli_test
