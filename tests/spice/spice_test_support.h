// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The SPICE tests' data: the kernel sets of the shared data directory (skipped where it is absent)
// and scratch files.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "spice/ephemeris.h"
#include "spice/kernel_set.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim::spice::testing {

inline std::string KernelSet(const std::string& name) {
  return std::string(CELESTIM_SHARED_DIR) + "/data/spice/" + name;
}

// The instrument state as ALE writes it into an ISD when its driver's reference frame is the
// body-fixed one: ALE asks SPICE for the light-time-corrected state in that frame, which SPICE
// turns with the body's orientation at the light-time epoch et − lt, and turns it back to J2000
// with the body's orientation at et. The written J2000 vector is thus the true one turned by the
// body's spin over the light time (8.5e-9 rad for Bennu seen from 6 km). `j2000` is the true
// state; the result is the ISD's.
inline StateVector StateAsAleWritesIt(const std::string& dir,
                                      const std::string& body_frame,
                                      double et,
                                      double light_time_s,
                                      const StateVector& j2000) {
  celestim::spice::KernelSet kernels;
  for (const std::string& file : KernelFilesIn(dir)) kernels.Load(file);
  const int frame = kernels.FrameId(body_frame, "test");
  const auto body_from_j2000 = [&](double t) { return kernels.FrameFromJ2000(frame, t); };
  // The rotation's rate by central differences over ±1 s (the spin is 4e-4 rad/s: the
  // difference's error is ~1e-14 of the rate).
  const auto rate = [&](double t) {
    return Eigen::Matrix3d((body_from_j2000(t + 1.0) - body_from_j2000(t - 1.0)) / 2.0);
  };
  const double emitted = et - light_time_s;
  const Eigen::Vector3d position_fixed = body_from_j2000(emitted) * j2000.position_km;
  const Eigen::Vector3d velocity_fixed =
      body_from_j2000(emitted) * j2000.velocity_km_s + rate(emitted) * j2000.position_km;
  StateVector written;
  written.position_km = body_from_j2000(et).transpose() * position_fixed;
  written.velocity_km_s =
      body_from_j2000(et).transpose() * velocity_fixed + rate(et).transpose() * position_fixed;
  return written;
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
