// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// A CORTO scenario folder (scene/, geometry/, body/ with an OBJ) runs through `hil run` and a
// bench.json scene unchanged, and gives the images `celestim render` gives of the same folder.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/default_scene.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/render_job.h"
#include "core/sample_layout.h"
#include "hil/bench.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "render/job_runner.h"
#include "tests/support/corto_scenario.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

TEST(CortoScenario, HilRunReadsTheFolderAsRenderDoes) {
  testing::TempDir dir("corto-scenario");
  testing::WriteCortoScenario(dir / "scenario");
  const RenderJob job =
      LoadScenes((dir / "scenario").string(), MakeDemoJob(), testing::kCortoScenarioUnitM);
  ASSERT_EQ(job.geometry.samples.size(), 3u);
  EXPECT_EQ(job.scene.camera.width(), 96);
  // The OBJ as a body: a note says which material it got.
  ASSERT_FALSE(job.warnings.empty());
  EXPECT_NE(job.warnings.back().find("rock.obj: a shape file given as a body"), std::string::npos)
      << job.warnings.back();

  JobRunOptions render_options;
  render_options.output_dir = (dir / "render").string();
  render_options.progress = false;
  RunRenderJob(
      LoadRenderJob(FindScenarioFiles((dir / "scenario").string(), testing::kCortoScenarioUnitM)),
      render_options);
  Bench bench = BuildBench(BenchConfig{}, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "hil").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  EXPECT_EQ(result.written, 3u);
  const std::vector<ManifestSample> rendered = ReadManifest(render_options.output_dir);
  const std::vector<ManifestSample> acquired = ReadManifest(options.output_dir);
  ASSERT_EQ(rendered.size(), 3u);
  ASSERT_EQ(acquired.size(), 3u);
  int previous_pixels = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const cv::Mat image = ReadImage(acquired[i].Image());
    EXPECT_EQ(cv::norm(image, ReadImage(rendered[i].Image()), cv::NORM_INF), 0.0) << i;
    // A body of 100 m radius from 1.2, 1.0 and 0.8 km: it grows.
    const int pixels = cv::countNonZero(image > 0);
    EXPECT_GT(pixels, previous_pixels + 50) << i;
    previous_pixels = pixels;
  }
}

TEST(CortoScenario, BenchJsonTakesACortoSceneAndAShapeFileOrTheFolder) {
  testing::TempDir dir("corto-bench");
  testing::WriteCortoScenario(dir / "scenario");
  const BenchConfig by_files =
      ParseBenchConfig({{"scene",
                         {{"scene", "scenario/scene/scene.json"},
                          {"bodies", {"scenario/body/rock.obj"}},
                          {"corto_unit_m", testing::kCortoScenarioUnitM}}}},
                       (dir / "bench.json").string());
  const RenderJob a = LoadBenchScene(by_files);
  EXPECT_EQ(a.scene.camera.width(), 96);
  ASSERT_EQ(a.bodies.size(), 1u);
  EXPECT_EQ(a.bodies[0].shape.scale_to_m, testing::kCortoScenarioUnitM);
  EXPECT_TRUE(a.geometry.samples.empty());  // the poses come from --scenes or the clients
  const RenderJob b =
      LoadBenchScene(ParseBenchConfig({{"scene", "scenario"}}, (dir / "bench.json").string()));
  EXPECT_EQ(b.scene.camera.width(), 96);
  EXPECT_EQ(b.bodies[0].shape.file, a.bodies[0].shape.file);
  // A folder that is neither layout is refused naming it.
  fs::create_directories(dir / "empty");
  try {
    ParseBenchConfig({{"scene", "empty"}}, (dir / "bench.json").string());
    FAIL() << "an empty folder was taken as a scene";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/scene"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("neither scene.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim
