// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim calibrate geometric|photometric|check` end to end on a small mock bench.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;

using celestim::cli_test::CliTest;
using celestim::cli_test::RunResult;

// TinyV3RSE's geometry at a third of its resolution.
std::string BenchJson(double tilt_x_deg, int camera_px) {
  return R"({
  "screen": {"width_px": 480, "height_px": 480, "pixel_pitch_um": 132.3},
  "collimator": {"focal_length_mm": 180, "k1": 0.005, "defocus_sigma_px": 0.4},
  "misalignment": {"tilt_x_deg": )" +
         std::to_string(tilt_x_deg) + R"(, "roll_deg": 0.5, "decentre_x_mm": 0.2},
  "camera": {"width_px": )" +
         std::to_string(camera_px) + R"(, "height_px": )" + std::to_string(camera_px) +
         R"(, "focal_length_mm": 50.7, "pixel_size_um": )" +
         std::to_string(54.0 * 341 / camera_px) +
         R"(, "distortion": {"k1": -0.08, "k2": 0.02}},
  "sensor": {"exposure_s": 0.0002, "quantum_efficiency": 0.6, "gain_dn_per_e": 0.25,
             "bit_depth": 12, "dark_offset_dn": 40, "dark_noise_e": 5}
})";
}

class CalibrateCli : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    Write("bench.json", BenchJson(0.3, 341));
  }
  std::string Mock(const std::string& bench = "bench.json") const {
    return " --display mock --camera mock --optics " + Path(bench);
  }
};

TEST_F(CalibrateCli, CalibratesChecksAndRefuses) {
  RunResult run = Run("calibrate geometric" + Mock() + " --views 3 -o " + Path("calib"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("parametric screen->camera: rms"), std::string::npos) << run.output;
  for (const char* name : {"calibration.json",
                           "screen_to_camera_x.tiff",
                           "camera_to_screen_y.tiff",
                           "geometric_residuals.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "calib" / name)) << name;
  }
  run = Run("calibrate photometric" + Mock() + " --levels 9 --frames 1 -o " + Path("calib"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir_ / "calib" / "black_dn.tiff"));
  EXPECT_TRUE(fs::exists(dir_ / "calib" / "photometric_response.png"));
  std::ifstream json(dir_ / "calib" / "calibration.json");
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"geometric\""), std::string::npos);  // kept by the photometric run
  EXPECT_NE(text.find("\"photometric\""), std::string::npos);

  // The bench as it was: the mapping is the same.
  run = Run("calibrate check " + Path("calib") + Mock());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  // The screen tilted by 0.05°: about 1.2 camera pixels.
  Write("moved.json", BenchJson(0.35, 341));
  run = Run("calibrate check " + Path("calib") + Mock("moved.json"));
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("recalibrate"), std::string::npos) << run.output;
  // Another camera resolution: refused before anything is shown.
  Write("other.json", BenchJson(0.3, 170));
  run = Run("calibrate check " + Path("calib") + Mock("other.json"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("camera resolution 341x341"), std::string::npos) << run.output;
}

// A calibration below a quality gate is not written (exit 6) unless --accept-poor keeps it, and
// then the calibration says which gate it failed and a run on it warns.
TEST_F(CalibrateCli, BelowAQualityGateIsExitCodeSixUnlessAccepted) {
  RunResult run = Run("calibrate geometric" + Mock() +
                      " --views 3 --max-parametric-rms-px 1e-6 -o " + Path("calib"));
  EXPECT_EQ(run.exit_code, 6) << run.output;
  EXPECT_NE(run.output.find("FAIL  parametric_rms_px"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("was not written"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("--accept-poor"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "calib" / "calibration.json"));
  run = Run("calibrate geometric" + Mock() +
            " --views 3 --max-parametric-rms-px 1e-6 --accept-poor -o " + Path("calib"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream json(dir_ / "calib" / "calibration.json");
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"below_quality_gates\""), std::string::npos) << text;
  EXPECT_NE(text.find("parametric_rms_px"), std::string::npos) << text;
  // Photometric gates: a contrast no camera reaches.
  run = Run("calibrate photometric" + Mock() + " --levels 5 --frames 1 --min-contrast-dn 1e6 -o " +
            Path("calib"));
  EXPECT_EQ(run.exit_code, 6) << run.output;
  EXPECT_NE(run.output.find("FAIL  contrast_dn"), std::string::npos) << run.output;
}

// A real poor calibration: the example bench's camera in front of a screen two thirds the size of
// its view. The board's corners cover a tenth of the camera image, the corner-coverage gate fails
// and nothing is written.
TEST_F(CalibrateCli, AScreenSmallerThanTheViewFailsTheCoverageGate) {
  std::ifstream in(std::string(CELESTIM_SOURCE_DIR) + "/docs/examples/mock-bench/optics.json");
  std::string optics((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string screen = R"("width_px": 640, "height_px": 640)";
  ASSERT_NE(optics.find(screen), std::string::npos);
  optics.replace(optics.find(screen), screen.size(), R"("width_px": 420, "height_px": 420)");
  Write("small_screen.json", optics);
  const RunResult run =
      Run("calibrate geometric" + Mock("small_screen.json") + " -o " + Path("calib"));
  EXPECT_EQ(run.exit_code, 6) << run.output;
  // About a tenth of the view (the gate is 0.3).
  const std::size_t row = run.output.find("FAIL  corner_coverage ");
  ASSERT_NE(row, std::string::npos) << run.output;
  const double coverage = std::stod(run.output.substr(row + 22));
  EXPECT_GT(coverage, 0.05) << run.output;
  EXPECT_LT(coverage, 0.2) << run.output;
  EXPECT_NE(run.output.find("a screen smaller than the view"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "calib" / "calibration.json"));
}

TEST_F(CalibrateCli, BadInputIsExitCodeTwo) {
  RunResult run = Run("calibrate geometric --display mock --camera mock -o " + Path("c"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--optics"), std::string::npos) << run.output;
  run = Run("calibrate geometric" + Mock() + " --views 2 -o " + Path("c"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  Write("typo.json", R"({"collimator": {"focal_lenght_mm": 180}})");
  run = Run("calibrate photometric" + Mock("typo.json") + " -o " + Path("c"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/collimator/focal_lenght_mm"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "c" / "calibration.json"));
  // --bench names the devices: with --optics it is refused; a bench without a display has none.
  Write("bench.json", R"({"noise": {"gaussian_blur": {"sigma_px": 1}}})");
  run =
      Run("calibrate geometric --bench " + Path("bench.json") + " --optics x.json -o " + Path("c"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("excludes"), std::string::npos) << run.output;
  run = Run("calibrate geometric --bench " + Path("bench.json") + " -o " + Path("c"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no display"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir_ / "c" / "calibration.json"));
}

}  // namespace
