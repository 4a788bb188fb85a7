// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Running the `celestim` command from tests: one folder per test (ctest runs the tests of a suite
// in parallel processes), the command's exit code and its standard output and error.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace celestim::cli_test {

namespace fs = std::filesystem;

struct RunResult {
  int exit_code = -1;
  std::string output;  // standard output and standard error
};

// Runs `celestim --no-progress ARGUMENTS`, its output going to `log`. `prefix` goes before the
// command (e.g. "env -u DISPLAY ", "unshare -n ...").
inline RunResult RunCelestim(const std::string& arguments,
                             const fs::path& log,
                             const std::string& prefix = "") {
  const std::string command = prefix + std::string(CELESTIM_BINARY) + " --no-progress " +
                              arguments + " >" + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  result.output = text.str();
  return result;
}

// A fresh folder `celestim_<suite>_<test>` in the temporary directory for each test.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("celestim_" + std::string(test->test_suite_name()) + "_" + test->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  RunResult Run(const std::string& arguments, const std::string& prefix = "") const {
    return RunCelestim(arguments, dir_ / "log.txt", prefix);
  }
  fs::path dir_;
};

}  // namespace celestim::cli_test
