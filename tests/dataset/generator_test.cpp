// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/generator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/random.h"
#include "core/render_job.h"
#include "dataset/assemble.h"
#include "dataset_test_names.h"
#include "render/renderer.h"

namespace celestim {
namespace {

class DatasetGenerator : public TempDirTest {
 protected:
  DatasetConfig Config(const SmallDataset& d = {}) {
    WriteText(dir_ / "ds.json", DatasetJson(d));
    return LoadDatasetConfig((dir_ / "ds.json").string());
  }
};

TEST(DatasetShards, CoverEverySampleOnce) {
  for (const std::size_t n : {1u, 7u, 1000u}) {
    for (const int shards : {1, 3, 4, 7}) {
      std::size_t next = 0;
      for (int k = 1; k <= shards; ++k) {
        const auto [first, end] = ShardRange(n, k, shards);
        EXPECT_EQ(first, next);
        EXPECT_LE(end - first, n / shards + 1);
        next = end;
      }
      EXPECT_EQ(next, n);
    }
  }
  EXPECT_EQ(ParseShard("3/4", "--shard"), std::make_pair(3, 4));
  EXPECT_THROW(ParseShard("5/4", "--shard"), InputError);
  EXPECT_THROW(ParseShard("1/4x", "--shard"), InputError);
}

TEST_F(DatasetGenerator, FourShardsMergedAreTheSingleRunByteForByte) {
  const DatasetConfig config = Config();
  const GenerateResult single = GenerateShard(config, dir_ / "single");
  EXPECT_TRUE(single.assembled);
  EXPECT_EQ(single.generated, 12u);
  // Shards in their own directories, merged into the first.
  for (int k = 1; k <= 4; ++k) {
    const GenerateResult r = GenerateShard(config, dir_ / ("shard" + std::to_string(k)), k, 4);
    EXPECT_FALSE(r.assembled);
    EXPECT_EQ(r.end - r.first, 3u);
  }
  const MergeResult merged = AssembleDataset({(dir_ / "shard1").string(),
                                              (dir_ / "shard2").string(),
                                              (dir_ / "shard3").string(),
                                              (dir_ / "shard4").string()});
  EXPECT_EQ(merged.samples, 12u);
  EXPECT_EQ(merged.linked_samples, 9u);
  ExpectSameTrees(dir_ / "single", dir_ / "shard1");
  // Shards sharing one directory, in another order, with tiles in parallel.
  for (const int k : {3, 1, 4, 2})
    GenerateShard(config, dir_ / "shared", k, 4, ParallelMode::kTiles);
  AssembleDataset({(dir_ / "shared").string()});
  ExpectSameTrees(dir_ / "single", dir_ / "shared");
  // The manifest has one line per sample, in order, with the files of the layout.
  const std::string manifest = ReadBytes(dir_ / "single" / "manifest.jsonl");
  EXPECT_EQ(std::count(manifest.begin(), manifest.end(), '\n'), 12);
  const nlohmann::json first = nlohmann::json::parse(manifest.substr(0, manifest.find('\n')));
  EXPECT_EQ(first["sample"], 0);
  EXPECT_EQ(first["image_png"], "img/000000.png");
  EXPECT_EQ(first["labels"]["mask_lit/ball"], "labels/mask_lit/ball/000000.png");
  EXPECT_EQ(first["labels"]["depth_z"], "labels/depth_z/000000.tiff");
  EXPECT_EQ(first["s2"].size(), 2u);
  EXPECT_EQ(first["s2"][1]["transform"], "s2/transform/000001.json");
}

TEST_F(DatasetGenerator, ResumeRedoesOnlyMissingSamplesAndRemovesTemporaries) {
  const DatasetConfig config = Config();
  GenerateShard(config, dir_ / "reference");
  fs::copy(dir_ / "reference", dir_ / "resumed", fs::copy_options::recursive);
  const fs::path out = dir_ / "resumed";
  fs::remove(out / "manifest.d/000002.json");
  fs::remove(out / "manifest.d/000009.json");
  fs::remove(out / "labels/depth_z/000005.tiff");  // its line stays, but the sample is incomplete
  fs::remove(out / "manifest.jsonl");
  WriteText(out / "img/000002.png.tmp-99999", "half a PNG");
  WriteText(out / "s2/img/000019.png.tmp-12345", "half");  // output 19 = sample 9, repeat 1
  const GenerateResult r = GenerateShard(config, out);
  EXPECT_EQ(r.generated, 3u);
  EXPECT_EQ(r.skipped, 9u);
  EXPECT_EQ(r.removed_temporaries, 2u);
  ExpectSameTrees(dir_ / "reference", out);
}

TEST_F(DatasetGenerator, ResumeRefusesAnotherConfig) {
  GenerateShard(Config(), dir_ / "out");
  SmallDataset other;
  other.samples = 13;
  EXPECT_THROW(GenerateShard(Config(other), dir_ / "out"), InputError);
}

TEST_F(DatasetGenerator, RenderingAtUnitAlbedoThenScalingIsTheDirectRender) {
  SmallDataset d;
  d.noise = false;
  d.postproc = false;
  d.extra_scene_outputs = R"(, "radiance_tiff": true)";
  const DatasetConfig config = Config(d);
  SampleGenerator generator(config, 2);
  for (const std::size_t i : {0u, 5u}) {
    generator.Generate(i, (dir_ / "out").string());
    const DatasetSample s = SampleDataset(config, i);
    ASSERT_NE(s.body.material.Parameter("albedo"), 1.0);
    Renderer direct(2);
    direct.AddBody(BuildBodyMesh(s.body), s.body);
    const cv::Mat expected = direct.Render(s.scene, s.geometry).radiance;
    char name[32];
    std::snprintf(name, sizeof(name), "radiance/%06zu.tiff", i);
    const cv::Mat written = ReadImage((dir_ / "out" / name).string());
    double peak = 0, diff = 0;
    cv::minMaxLoc(expected, nullptr, &peak);
    cv::minMaxLoc(cv::abs(written - expected), nullptr, &diff);
    ASSERT_GT(peak, 0);
    EXPECT_LT(diff / peak, 1e-6) << "sample " << i;  // float rounding of one product
  }
}

TEST_F(DatasetGenerator, MergeRefusesGapsAndVerifyFindsChangedBytes) {
  const DatasetConfig config = Config();
  for (const int k : {1, 2, 4}) GenerateShard(config, dir_ / "out", k, 4);
  try {
    AssembleDataset({(dir_ / "out").string()});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("3 of 12 samples missing (samples 6, 7, 8)"));
  }
  GenerateShard(config, dir_ / "out", 3, 4);
  AssembleDataset({(dir_ / "out").string()});
  VerifyOptions verify{(dir_ / "out").string(), 3, 5, 2};
  VerifyResult ok = VerifyDataset(verify);
  EXPECT_TRUE(ok.Ok()) << ok.problems.front();
  EXPECT_EQ(ok.regenerated.size(), 3u);
  // One changed byte in one label map, found when that sample is regenerated.
  const fs::path map = dir_ / "out/labels/depth_z/000004.tiff";
  std::string bytes = ReadBytes(map);
  bytes[bytes.size() / 2] ^= 1;
  WriteText(map, bytes);
  verify.count = 12;
  const VerifyResult bad = VerifyDataset(verify);
  ASSERT_EQ(bad.problems.size(), 1u);
  EXPECT_THAT(bad.problems[0], HasSubstr("sample 4: labels/depth_z/000004.tiff differs"));
}

TEST_F(DatasetGenerator, CardAndCsvDescribeTheDrawnParameters) {
  const DatasetConfig config = Config();
  GenerateShard(config, dir_ / "out");
  const nlohmann::json card = ParseJsonFile((dir_ / "out/card/dataset_card.json").string());
  EXPECT_EQ(card["counts"]["samples"], 12);
  EXPECT_EQ(card["seed"], 1234);
  EXPECT_FALSE(card["software"]["version"].get<std::string>().empty());
  for (const char* p : {"/viewpoint/range_m",
                        "/body/material/albedo",
                        "/scene/sun/irradiance_W_m2",
                        "/noise/generic_noise/variance",
                        "/viewpoint/sun/phase_deg",
                        "view:roll_deg"}) {
    ASSERT_TRUE(card["parameters"].contains(p)) << p;
    EXPECT_EQ(card["parameters"][p]["count"], 12) << p;  // one value per sample
    const cv::Mat plot = ReadImage(
        (dir_ / "out/card" / card["parameters"][p]["histogram"].get<std::string>()).string());
    EXPECT_EQ(plot.cols, 720);
  }
  // labels.csv: a header and one row per sample; the range column is the drawn range.
  const std::string csv = ReadBytes(dir_ / "out/labels.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 13);
  const std::size_t row1 = csv.find('\n') + 1;
  const std::string row = csv.substr(row1, csv.find('\n', row1) - row1);
  const std::string range = row.substr(row.find(',', row.find(',') + 1) + 1);
  EXPECT_NEAR(std::stod(range), SampleDataset(config, 0).range_m, 1e-6);
  EXPECT_THAT(csv.substr(0, row1), HasSubstr("cob_u_px,cob_v_px,cof_u_px"));
}

// SIGKILL at five random moments, then a last run to the end: the dataset is the one of an
// uninterrupted run, every sample once, no temporary file left.
TEST_F(DatasetGenerator, KilledFiveTimesThenCompletedIsTheUninterruptedDataset) {
  SmallDataset d;
  d.samples = 60;
  const DatasetConfig config = Config(d);
  GenerateShard(config, dir_ / "reference");
  const fs::path out = dir_ / "killed";
  const std::string binary = CELESTIM_BINARY;
  auto spawn = [&] {
    const pid_t pid = fork();
    if (pid == 0) {
      execl(binary.c_str(),
            binary.c_str(),
            "-q",
            "--no-progress",
            "-j",
            "2",
            "dataset",
            "generate",
            (dir_ / "ds.json").c_str(),
            "-o",
            out.c_str(),
            static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  SampleStream delays(77, 0, 0);
  int killed_mid_run = 0;
  for (int round = 0; round < 5; ++round) {
    const pid_t pid = spawn();
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(
        std::chrono::milliseconds(40 + static_cast<int>(250 * delays.Next())));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    killed_mid_run += WIFSIGNALED(status);
  }
  EXPECT_GE(killed_mid_run, 3) << "the runs finished before the kills: the test did not test";
  const pid_t pid = spawn();
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ExpectSameTrees(dir_ / "reference", out);
  for (const auto& [name, bytes] : TreeBytes(out))
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name;
  std::set<int> samples;
  const std::string manifest = ReadBytes(out / "manifest.jsonl");
  std::size_t start = 0, lines = 0;
  for (std::size_t end; (end = manifest.find('\n', start)) != std::string::npos;
       start = end + 1, ++lines)
    samples.insert(nlohmann::json::parse(manifest.substr(start, end - start))["sample"].get<int>());
  EXPECT_EQ(lines, 60u);
  EXPECT_EQ(samples.size(), 60u);
}

}  // namespace
}  // namespace celestim
