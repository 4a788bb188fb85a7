// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim model generate` end to end: the examples, the files written, the same bytes from
// the same seed, a generated body rendered by `celestim render` with its labels, bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;

using celestim::cli_test::RunResult;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class ModelCli : public celestim::cli_test::CliTest {};

TEST_F(ModelCli, ExamplesWriteSurfaceBouldersCratersAndPreviews) {
  for (const std::string example : {"rubble", "comet"}) {
    const std::string out = Path(example);
    const RunResult run =
        Run("model generate --example " + example + " --target-faces 20000 -o " + out +
            " --preview " + out + "/preview.png --preview-labels " + out + "/labels.png");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    for (const char* name : {"surface.obj",
                             "boulders.json",
                             "craters.json",
                             "model.json",
                             "body.json",
                             "report.json",
                             "rocks/rock_00.ply",
                             "preview.png",
                             "labels.png"}) {
      EXPECT_TRUE(fs::exists(fs::path(out) / name)) << example << ": " << name;
    }
    const nlohmann::json boulders =
        nlohmann::json::parse(ReadFile(fs::path(out) / "boulders.json"));
    const nlohmann::json craters = nlohmann::json::parse(ReadFile(fs::path(out) / "craters.json"));
    const nlohmann::json report = nlohmann::json::parse(ReadFile(fs::path(out) / "report.json"));
    EXPECT_EQ(boulders["boulders"].size(), report["boulders_placed"].get<std::size_t>());
    EXPECT_EQ(craters["craters"].size(), report["craters_placed"].get<std::size_t>());
    EXPECT_GT(report["boulders_placed"].get<int>(), 1000);
    // Faces in the OBJ: at least the target.
    std::ifstream obj(fs::path(out) / "surface.obj");
    std::size_t faces = 0;
    for (std::string line; std::getline(obj, line);) faces += line.rfind("f ", 0) == 0;
    EXPECT_GE(faces, 20000u);
    const cv::Mat preview = cv::imread(out + "/preview.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(preview.empty());
    EXPECT_EQ(preview.cols, 512);
    EXPECT_GT(cv::countNonZero(preview), 0.1 * preview.total());
  }
  // Comet terrain units are OBJ groups.
  EXPECT_NE(ReadFile(Path("comet") + "/surface.obj").find("g smooth"), std::string::npos);
}

TEST_F(ModelCli, SameSeedSameFilesAndTheSeedOptionChangesThem) {
  const std::string args = "model generate --example rubble --target-faces 5000 --format ply";
  ASSERT_EQ(Run(args + " -o " + Path("a")).exit_code, 0);
  ASSERT_EQ(Run(args + " -o " + Path("b")).exit_code, 0);
  ASSERT_EQ(Run(args + " --seed 99 -o " + Path("c")).exit_code, 0);
  const std::string a = ReadFile(Path("a") + "/surface.ply");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, ReadFile(Path("b") + "/surface.ply"));
  EXPECT_EQ(ReadFile(Path("a") + "/boulders.json"), ReadFile(Path("b") + "/boulders.json"));
  EXPECT_NE(a, ReadFile(Path("c") + "/surface.ply"));
}

TEST_F(ModelCli, GeneratedBodyRendersWithBoulderLabels) {
  ASSERT_EQ(Run("model generate --example rubble --target-faces 20000 -o " + Path("gen")).exit_code,
            0);
  ASSERT_EQ(Run("demo -o " + Path("demo")).exit_code, 0);  // a scene and a geometry
  const RunResult render =
      Run("render --scene " + Path("demo/scene.json") + " --geometry " +
          Path("demo/geometry.json") + " --body " + Path("gen/body.json") +
          " --labels boulder_instance,class_hierarchy,crater_rim -o " + Path("out"));
  ASSERT_EQ(render.exit_code, 0) << render.output;
  const cv::Mat boulders =
      cv::imread(Path("out/labels/boulder_instance/000000.png"), cv::IMREAD_UNCHANGED);
  const cv::Mat classes =
      cv::imread(Path("out/labels/class_hierarchy/000000.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(boulders.empty());
  ASSERT_FALSE(classes.empty());
  EXPECT_EQ(boulders.type(), CV_16UC1);
  double max_id = 0, max_class = 0;
  cv::minMaxLoc(boulders, nullptr, &max_id);
  cv::minMaxLoc(classes, nullptr, &max_class);
  EXPECT_GT(max_id, 0);
  EXPECT_EQ(max_class, 3);  // prominent boulders are in view
  EXPECT_TRUE(fs::exists(Path("out/labels/crater_rim/000000.png")));
}

TEST_F(ModelCli, BadModelIsExitCodeTwoNamingTheField) {
  std::ofstream(Path("bad.json")) << R"({"base": {"ellipsoid": {"semi_axes_m": [1, 1, 1]}},
      "boulders": {"count": 10, "min_diameter_m": 2, "max_diameter_m": 1}})";
  const RunResult run = Run("model generate --config " + Path("bad.json") + " -o " + Path("x"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("/boulders/max_diameter_m"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(Path("x/surface.obj")));
  const RunResult neither = Run("model generate -o " + Path("y"));
  EXPECT_EQ(neither.exit_code, 2) << neither.output;
}

}  // namespace
