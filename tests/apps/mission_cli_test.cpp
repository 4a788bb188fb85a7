// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim mission import|reproduce|fit` end to end on the real frames (skipped without them).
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

// --detail puts a detail block on the imported body (the same schema as a Body file's), and a
// bad one is refused naming the file and the field.
TEST_F(MissionCli, ImportAddsSubFacetDetailFromAFile) {
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  {
    std::ofstream detail(Path("detail.json"));
    detail << R"({"seed": 4, "relief": {"rms_height_m": 0.2, "wavelength_m": 2},
                 "boulders": {"density_per_m2": 0.01, "slope": 2.5}})";
  }
  const MissionRun run =
      Run("mission import " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --detail " + Path("detail.json") + " -o " + Path("scene"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(Path("scene/body.json"));
  const nlohmann::json body = nlohmann::json::parse(in);
  EXPECT_EQ(body["detail"]["seed"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(body["detail"]["relief"]["rms_height_m"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(body["detail"]["boulders"]["slope"].get<double>(), 2.5);
  {
    std::ofstream detail(Path("bad.json"));
    detail << R"({"relief": {"hurst": 3}})";
  }
  const MissionRun bad =
      Run("mission import " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --detail " + Path("bad.json") + " -o " + Path("scene2"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.json"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("/relief/hurst"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(Path("scene2/body.json")));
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
  // The statistics that do not depend on boulder positions, with the printed SSIM among them.
  const nlohmann::json& realism = summary["realism"];
  EXPECT_DOUBLE_EQ(realism["ssim"].get<double>(), summary["ssim"].get<double>());
  EXPECT_GT(realism["ssim_matlab"].get<double>(), 0.0);
  EXPECT_GE(realism["shadow_fraction_real"].get<double>(), 0.0);
  EXPECT_NE(run.output.find("realism: SSIM"), std::string::npos) << run.output;
}

TEST_F(MissionCli, RealismTabulatesEveryVariant) {
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  const MissionRun run = Run("mission realism " + cube + " --shape " +
                             Data("bennu/bennu-osiris2019.ply") + " --bins 8 -o " + Path("r"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(Path("r/realism.md"));
  const std::string table((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* variant : {"flat facets", "smooth normals", "auto normals", "auto + PSF 1 px"}) {
    EXPECT_NE(table.find(std::string("| 8 | ") + variant + " |"), std::string::npos) << table;
  }
  EXPECT_TRUE(fs::exists(Path("r/bin8_flat_facets/mosaic.png")));
  // NavCam's facets are 4.3 px wide: "auto" shades them flat, so the two rows agree.
  const auto ssim_of = [&](const std::string& variant) {
    const std::size_t at = table.find("| 8 | " + variant + " | ");
    return table.substr(at + 9 + variant.size(), 5);  // "| 8 | " + name + " | "
  };
  EXPECT_EQ(ssim_of("auto normals"), ssim_of("flat facets")) << table;
  EXPECT_NE(ssim_of("smooth normals"), ssim_of("flat facets")) << table;
}

TEST_F(MissionCli, FitWritesTheFittedFilesAndConverges) {
  const std::string cube = Data("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  if (!fs::exists(cube)) GTEST_SKIP() << cube << " not found (shared data absent)";
  const MissionRun run =
      Run("mission fit " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --bin 4 --supersampling 1 -o " + Path("fit"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("| psf_sigma_px |"), std::string::npos) << run.output;
  for (const char* file : {"fit.json", "body.json", "scene.json", "fit.png"}) {
    EXPECT_TRUE(fs::exists(Path(std::string("fit/") + file))) << file;
  }
  std::ifstream in(Path("fit/fit.json"));
  const nlohmann::json fit = nlohmann::json::parse(in);
  EXPECT_TRUE(fit["converged"].get<bool>());
  EXPECT_LT(fit["rms"].get<double>(), fit["rms_start"].get<double>());
  // The fitted files render as they are (with the fitted PSF).
  const MissionRun render = Run("mission import " + cube + " --shape " +
                                Data("bennu/bennu-osiris2019.ply") + " -o " + Path("scene"));
  ASSERT_EQ(render.exit_code, 0) << render.output;
  const MissionRun again = Run("render --scene " + Path("fit/scene.json") + " --geometry " +
                               Path("scene/geometry.json") + " --body " + Path("fit/body.json") +
                               " -o " + Path("render"));
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(fs::exists(Path("render/img/000000.png"))) << again.output;
  // The reproduction can sweep the fitted model and PSF instead of the five default models.
  const MissionRun from_fit =
      Run("mission reproduce " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --bin 8 --top-m 2 --from-fit " + Path("fit") + " -o " + Path("refit"));
  ASSERT_EQ(from_fit.exit_code, 0) << from_fit.output;
  std::ifstream summary_in(Path("refit/summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(summary_in);
  EXPECT_EQ(summary["model"].get<std::string>(), "lunar_lambert");
  EXPECT_EQ(summary["templates"].get<int>(), 100);  // one model × 10 albedos × 10 intensities
  std::ifstream scene_in(Path("refit/import/scene.json"));
  EXPECT_TRUE(nlohmann::json::parse(scene_in).contains("optics"));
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
  const MissionRun normals =
      Run("mission reproduce " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --normals bumpy -o " + Path("x"));
  EXPECT_EQ(normals.exit_code, 2) << normals.output;
  EXPECT_NE(normals.output.find("--normals: 'bumpy'"), std::string::npos) << normals.output;
  const MissionRun model =
      Run("mission fit " + cube + " --shape " + Data("bennu/bennu-osiris2019.ply") +
          " --model phong -o " + Path("x"));
  EXPECT_EQ(model.exit_code, 2) << model.output;
  EXPECT_NE(model.output.find("phong"), std::string::npos) << model.output;
}

}  // namespace
