// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// docs/bench.md ("Running the bench") as printed: its example files are the files of
// docs/examples/mock-bench/, and its commands, run there, calibrate the mock bench and write a
// dataset with no frame dropped.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "cli_support.h"

namespace {
namespace fs = std::filesystem;

using celestim::cli_test::CliTest;
using celestim::cli_test::RunResult;

const fs::path kDocs = fs::path(CELESTIM_SOURCE_DIR) / "docs";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The fenced block that follows `marker` in `page` (its lines, without the fences).
std::string BlockAfter(const std::string& page, const std::string& marker) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) return "<no " + marker + ">";
  const std::size_t fence = page.find("```", at);
  const std::size_t start = page.find('\n', fence) + 1;
  const std::size_t end = page.find("```", start);
  return page.substr(start, end - start);
}

class BenchDocs : public CliTest {};

TEST_F(BenchDocs, ExampleFilesArePrintedAsTheyAre) {
  const std::string page = ReadText(kDocs / "bench.md");
  for (const char* name : {"optics.json", "bench.json", "trajectory.csv"}) {
    const fs::path file = kDocs / "examples" / "mock-bench" / name;
    EXPECT_EQ(BlockAfter(page, "<!-- file: docs/examples/mock-bench/" + std::string(name) + " -->"),
              ReadText(file))
        << file;
  }
}

TEST_F(BenchDocs, TheCommandsCalibrateAndRunTheMockBenchWithNoDrop) {
  const std::string page = ReadText(kDocs / "bench.md");
  std::istringstream block(BlockAfter(page, "<!-- commands: run in docs/examples/mock-bench"));
  fs::copy(kDocs / "examples" / "mock-bench", dir_ / "bench");
  std::string line;
  int commands = 0;
  while (std::getline(block, line)) {
    ASSERT_EQ(line.rfind("celestim ", 0), 0u) << line;
    const RunResult run = Run(line.substr(9), "cd " + (dir_ / "bench").string() + " && ");
    ASSERT_EQ(run.exit_code, 0) << line << "\n" << run.output;
    ++commands;
  }
  EXPECT_EQ(commands, 4);
  const nlohmann::json timing =
      nlohmann::json::parse(ReadText(dir_ / "bench" / "dataset" / "timing.json"));
  EXPECT_EQ(timing["dropped"], 0) << timing.dump(2);
  EXPECT_EQ(timing["mismatched"], 0);
  std::size_t samples = 0;
  for (const auto& entry : fs::directory_iterator(dir_ / "bench" / "dataset" / "samples")) {
    samples += fs::exists(entry.path() / "image.png");
  }
  EXPECT_EQ(samples, 7u);
  for (const char* plot : {"geometric_residuals.png", "photometric_response.png"}) {
    EXPECT_TRUE(fs::exists(dir_ / "bench" / "calibration" / plot)) << plot;
  }
}

}  // namespace
