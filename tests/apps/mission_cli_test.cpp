// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim mission import|reproduce` end to end on the real frames (skipped without them).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;

using MissionRun = celestim::cli_test::RunResult;

class MissionCli : public celestim::cli_test::CliTest {
 protected:
  MissionRun Run(const std::string& arguments) const { return CliTest::Run("-j 2 " + arguments); }
  static std::string Data(const std::string& relative) {
    return std::string(CELESTIM_SHARED_DIR) + "/data/" + relative;
  }
};

TEST_F(MissionCli, ImportWritesSceneFilesWithTheDerivedGeometry) {
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  const MissionRun run = Run("mission import " + cube + " --shape " +
                             Data("bennu/bennu-osiris2019.ply") + " -o " + Path("scene"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("range 0.4707"), std::string::npos) << run.output;
  std::ifstream in(Path("scene/import.json"));
  const nlohmann::json record = nlohmann::json::parse(in);
  EXPECT_NEAR(record["derived"]["phase_deg"].get<double>(), 56.7, 0.05);
  // The written files render as they are.
  const MissionRun render = Run("render --scene " + Path("scene/scene.json") + " --geometry " +
                                Path("scene/geometry.json") + " --body " + Path("scene/body.json") +
                                " -o " + Path("render"));
  EXPECT_EQ(render.exit_code, 0) << render.output;
  EXPECT_TRUE(fs::exists(Path("render/img/000000.png"))) << render.output;
}

TEST_F(MissionCli, AnEpochOnlyFrameIsRefusedWithWhatIsMissing) {
  const std::string tif = Data("ryugu/onc/hyb2_onc_20180710_060508_tvf_l2a.tif");
  if (!fs::exists(tif)) GTEST_SKIP() << tif << " not found (shared data absent)";
  const MissionRun run = Run("mission import " + tif + " -o " + Path("scene"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("the file gives the epoch only"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("SPK kernel"), std::string::npos) << run.output;
}

TEST_F(MissionCli, ReproduceWritesTheRowAndTheMosaic) {
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  const MissionRun run =
      Run("mission reproduce " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --bin 8 --top-m 2 -o " + Path("out"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("| Bennu |"), std::string::npos) << run.output;
  for (const char* file : {"row.md",
                           "mosaic.png",
                           "real.png",
                           "synthetic.png",
                           "summary.json",
                           "report/best.md",
                           "import/scene.json"}) {
    EXPECT_TRUE(fs::exists(Path(std::string("out/") + file))) << file;
  }
  std::ifstream in(Path("out/summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["templates"].get<int>(), 500);
  EXPECT_GT(summary["ssim"].get<double>(), 0.4);
  // At bin 8 the default margin (0.1) lets the match slide ±3 binned px: ±24 frame px.
  EXPECT_DOUBLE_EQ(summary["ncc_search_limit_px"][0].get<double>(), 24.0);
  EXPECT_FALSE(summary["ncc_offset_at_search_limit"].get<bool>());
}

TEST_F(MissionCli, BadArgumentsExitWithCodeTwo) {
  EXPECT_EQ(Run("mission import " + Path("missing.cub") + " -o " + Path("x")).exit_code, 2);
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  const MissionRun run =
      Run("mission import " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --shape-unit mi -o " + Path("x"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--shape-unit: 'mi'"), std::string::npos) << run.output;
  const MissionRun margin =
      Run("mission reproduce " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --margin 0.6 -o " + Path("x"));
  EXPECT_NE(margin.exit_code, 0) << margin.output;
  EXPECT_NE(margin.output.find("--margin"), std::string::npos) << margin.output;
}

}  // namespace
