// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The SPICE tests' data: the kernel sets of the shared data directory (skipped where it is absent)
// and scratch files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim::spice::testing {

inline std::string KernelSet(const std::string& name) {
  return std::string(CELESTIM_SHARED_DIR) + "/data/spice/" + name;
}

#define SKIP_WITHOUT_KERNEL_SET(dir) \
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)"

class ScratchDir {
 public:
  ScratchDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("celestim_spice_" + std::to_string(std::random_device()()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::string file = (path_ / name).string();
    std::ofstream(file, std::ios::binary) << bytes;
    return file;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace celestim::spice::testing
