// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim dataset generate|merge|verify|slurm` end to end through the command line.
#include <gmock/gmock.h>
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
using ::testing::HasSubstr;

using CliResult = celestim::cli_test::RunResult;

class DatasetCli : public celestim::cli_test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    std::ofstream(dir_ / "ds.json") << R"({
      "samples": 6, "seed": 3,
      "scene": {"camera": {"resolution_px": [32, 32], "fov_deg": 20},
                "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 300}},
      "body": {"shape": {"sphere": {"radius_m": 500, "frequency": 8}},
               "material": {"model": "lambert", "albedo": {"dist": "uniform", "min": 0.1, "max": 0.3}}},
      "viewpoint": {"range_m": 4000, "sun": {"phase_deg": {"dist": "uniform", "min": 10, "max": 90}}},
      "labels": ["mask_lit", "l1"]
    })";
  }
};

TEST_F(DatasetCli, ShardsThenMergeThenVerify) {
  for (const char* shard : {"1/2", "2/2"}) {
    const CliResult r =
        Run("dataset generate " + Path("ds.json") + " -o " + Path("out") + " --shard " + shard);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("3 generated"));
  }
  EXPECT_THAT(
      Run("dataset generate " + Path("ds.json") + " -o " + Path("out") + " --shard 2/2").output,
      HasSubstr("0 generated, 3 already complete"));
  const CliResult merged = Run("dataset merge " + Path("out"));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_THAT(merged.output, HasSubstr("dataset of 6 samples"));
  const CliResult verified = Run("dataset verify " + Path("out") + " --count 2");
  EXPECT_EQ(verified.exit_code, 0) << verified.output;
  EXPECT_THAT(verified.output, HasSubstr("verified (identical bytes)"));
  EXPECT_TRUE(fs::exists(dir_ / "out/card/README.md"));
  // A changed image fails verification (exit 1) when its sample is regenerated.
  std::ofstream(dir_ / "out/img/000001.png", std::ios::app) << "x";
  const CliResult bad = Run("dataset verify " + Path("out") + " --count 6");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("sample 1: img/000001.png differs"));
}

TEST_F(DatasetCli, BadInputIsExitCodeTwoWithTheReason) {
  CliResult r = Run("dataset generate " + Path("ds.json") + " -o " + Path("out") + " --shard 3/2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--shard: expected K/N"));
  r = Run("dataset generate " + Path("ds.json") + " -o " + Path("out") + " --shard 1/3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Run("dataset merge " + Path("out"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("4 of 6 samples missing (samples 2, 3, 4, 5)"));
  // An output "folder" that is a file: exit 2 naming it, not a filesystem exception.
  std::ofstream(dir_ / "a_file") << "x";
  r = Run("dataset generate " + Path("ds.json") + " -o " + Path("a_file"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(Path("a_file") + ": cannot use as the output folder"));
}

TEST_F(DatasetCli, SlurmDryRunWritesTheScriptsAndSubmitsNothing) {
  const CliResult r =
      Run("dataset slurm " + Path("ds.json") + " -o " + Path("out") +
          " --shards 3 --partition gpu --time 01:00:00 --dry-run --sbatch /bin/false");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("would run: '/bin/false' --parsable"));
  std::ifstream script(dir_ / "out/slurm/generate.sbatch");
  std::stringstream text;
  text << script.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("#SBATCH --array=1,2,3"));
  EXPECT_THAT(text.str(), HasSubstr("#SBATCH --time=01:00:00"));
  EXPECT_THAT(text.str(), HasSubstr("#SBATCH --partition=gpu"));
}

}  // namespace
