// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What the mesh reader tests share: scratch folders, files written and read back, the message
// of an expected InputError, the shared data's real shape models, and checks of a mesh that do
// not depend on the reader (enclosed volume, closed and consistently oriented surface).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/mesh.h"
#include "core/mesh_io.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

// In namespace celestim itself, so that the tests call them by their short names.
namespace celestim {

namespace fs = std::filesystem;

// A fresh directory under the system temp dir, removed with its contents at scope exit. Named
// after the test and its file ("celestim_mesh_io_<test>_<random>" in mesh_io_test.cpp), so that
// a left-over folder says which test wrote it.
class TempDir {
 public:
  TempDir() {
    const ::testing::TestInfo& test = *::testing::UnitTest::GetInstance()->current_test_info();
    std::string file = fs::path(test.file()).stem().string();
    if (file.ends_with("_test")) file.resize(file.size() - 5);
    path_ = fs::temp_directory_path() /
            ("celestim_" + file + "_" + test.name() + "_" + std::to_string(std::random_device()()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

inline void WriteFile(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  ASSERT_TRUE(out.good()) << path;
}

inline std::string InputErrorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// A file of the shared data (the tests using it skip when it is absent).
inline std::string SharedFile(const std::string& relative) {
  return std::string(CELESTIM_SHARED_DIR) + "/data/" + relative;
}

// The shared data's model at `relative`, loaded; nullopt when the shared data lacks it (the
// test skips then).
inline std::optional<LoadedMesh> LoadSharedModel(const std::string& relative) {
  const std::string path = SharedFile(relative);
  if (!fs::exists(path)) return std::nullopt;
  return LoadMesh(path);
}

// Volume enclosed by a closed mesh (divergence theorem: sum of origin-apex tetrahedra).
inline double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices_m[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[f[2]].cast<double>();
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

// True when every edge is used once in each direction: closed, 2-manifold along edges and
// consistently oriented.
inline bool IsClosedAndOriented(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> edges;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) edges.emplace_back(f[k], f[(k + 1) % 3]);
  }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
  return std::all_of(edges.begin(), edges.end(), [&](const std::pair<int, int>& e) {
    return std::binary_search(edges.begin(), edges.end(), std::make_pair(e.second, e.first));
  });
}

}  // namespace celestim
