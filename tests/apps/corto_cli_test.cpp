// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// A CORTO user's scenario folder, unchanged, through every command that reads a scene: render,
// hil run (as --scenes and as the bench's scene), dataset generate and validate --sweep.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_support.h"
#include "tests/support/corto_scenario.h"

namespace {
namespace fs = std::filesystem;

using celestim::cli_test::RunResult;

class CortoCli : public celestim::cli_test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    celestim::testing::WriteCortoScenario(dir_ / "scenario");
  }
  // Pixels above zero in an 8/16-bit image.
  static int BodyPixels(const fs::path& png) {
    const cv::Mat image = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
    return image.empty() ? -1 : cv::countNonZero(image > 0);
  }
};

const std::string kUnit = " --corto-unit-m 100";

TEST_F(CortoCli, EveryCommandThatReadsAScenesTakesTheCortoFolder) {
  RunResult run = Run("render --scene " + Path("scenario/scene/scene.json") + " --geometry " +
                      Path("scenario/geometry/geometry.json") + " --body " +
                      Path("scenario/body/rock.obj") + kUnit + " -o " + Path("render"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("a shape file given as a body"), std::string::npos) << run.output;
  EXPECT_GT(BodyPixels(dir_ / "render" / "img" / "000002.png"), 1000);

  run = Run("hil run --scenes " + Path("scenario") + kUnit + " -o " + Path("hil"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("3 written"), std::string::npos) << run.output;
  EXPECT_GT(BodyPixels(dir_ / "hil" / "samples" / "000002" / "image.png"), 1000);

  // The bench's own scene from the folder, the poses from a trajectory.
  std::ofstream(dir_ / "bench.json") << R"({"scene": {"scene": "scenario/scene/scene.json",
      "bodies": ["scenario/body/rock.obj"], "corto_unit_m": 100}})";
  std::ofstream(dir_ / "trajectory.csv")
      << "camera_x_m,camera_y_m,camera_z_m,camera_qw,camera_qx,camera_qy,camera_qz,"
         "body_x_m,body_y_m,body_z_m,body_qw,body_qx,body_qy,body_qz,sun_dx,sun_dy,sun_dz\n"
         "-1000,0,0,0.5,-0.5,0.5,-0.5,0,0,0,1,0,0,0,-0.8,0.5,0.3\n";
  run = Run("hil run --scenes " + Path("trajectory.csv") + " --bench " + Path("bench.json") +
            " -o " + Path("bench_run"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_GT(BodyPixels(dir_ / "bench_run" / "samples" / "000000" / "image.png"), 1000);

  std::ofstream(dir_ / "ds.json") << R"({
      "samples": 2, "seed": 1,
      "scene": "scenario/scene/scene.json", "body": "scenario/body/rock.obj", "corto_unit_m": 100,
      "viewpoint": {"range_m": 1000, "sun": {"phase_deg": 30}}
    })";
  run = Run("dataset generate " + Path("ds.json") + " -o " + Path("ds"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("a CORTO scene, imported"), std::string::npos) << run.output;
  EXPECT_GT(BodyPixels(dir_ / "ds" / "img" / "000001.png"), 1000);

  std::ofstream(dir_ / "sweep.json")
      << R"({"models": [{"model": "lambert"}], "albedo": [0.1, 0.3], "irradiance_W_m2": [5]})";
  run = Run("validate --real " + Path("render/img/000000.png") + " --sweep " + Path("sweep.json") +
            " --scene " + Path("scenario/scene/scene.json") + " --geometry " +
            Path("scenario/geometry/geometry.json") + " --body " + Path("scenario/body/rock.obj") +
            kUnit + " -o " + Path("report"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir_ / "report" / "templates.csv")) << run.output;
}

// CORTO's point cloud (basics_GenerateCloud_input.py: 5000 poses) with --max-samples 10: ten
// samples and a manifest listing exactly them, in seconds rather than the whole cloud.
TEST_F(CortoCli, MaxSamplesOnAFiveThousandPoseCloudWritesTenAndAValidManifest) {
  nlohmann::json geometry;
  for (int i = 0; i < 5000; ++i) {
    const double azimuth = 3.14159 * i / 5000, range_bu = 10 + 30.0 * (i % 97) / 97;
    const double x = -range_bu * std::cos(azimuth), y = range_bu * std::sin(azimuth), z = 0.3;
    geometry["camera"]["position"].push_back({x, y, z});
    geometry["camera"]["orientation"].push_back(celestim::testing::CortoLookAtOrigin(x, y, z));
    geometry["body"]["position"].push_back({0, 0, 0});
    geometry["body"]["orientation"].push_back({1, 0, 0, 0});
    geometry["sun"]["position"].push_back({0, 4e4, 0});
  }
  std::ofstream(dir_ / "scenario" / "geometry" / "geometry.json") << geometry.dump();
  const RunResult run =
      Run("render --scene " + Path("scenario/scene/scene.json") + " --geometry " +
          Path("scenario/geometry/geometry.json") + " --body " + Path("scenario/body/rock.obj") +
          kUnit + " --max-samples 10 -o " + Path("cloud"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream manifest(dir_ / "cloud" / "manifest.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(manifest, line)) {
    const nlohmann::json entry = nlohmann::json::parse(line);
    EXPECT_EQ(entry["sample"], lines);
    EXPECT_TRUE(fs::exists(dir_ / "cloud" / entry["image_png"].get<std::string>())) << line;
    ++lines;
  }
  EXPECT_EQ(lines, 10);
  EXPECT_FALSE(fs::exists(dir_ / "cloud" / "img" / "000010.png"));
}

}  // namespace
