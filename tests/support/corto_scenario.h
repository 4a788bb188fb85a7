// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A CORTO scenario folder written as CORTO's own scripts lay it out (input/<scenario>/):
// scene/scene.json, geometry/geometry.json (Blender camera axes, CORTO's look-at, lengths in
// Blender units) and body/rock.obj, a UV sphere of radius 1 BU. With 100 m per Blender unit it is
// a body of 100 m radius seen from 1.2, 1.0 and 0.8 km. Standard library and nlohmann-json only, so
// that the CLI tests (which link no celestim library) write it too.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

namespace celestim::testing {

inline constexpr double kCortoScenarioUnitM = 100.0;
inline constexpr int kCortoScenarioSamples = 3;

// CORTO's look-at (basics_GenerateCloud_input.py) from `eye` towards the origin, as [w, x, y, z]:
// back = eye/|eye|, right = z × back, up = back × right, R = [right up back].
inline nlohmann::json CortoLookAtOrigin(double x, double y, double z) {
  const double n = std::sqrt(x * x + y * y + z * z);
  const double b[3] = {x / n, y / n, z / n};
  double r[3] = {-b[1], b[0], 0};  // ẑ × back
  const double rn = std::hypot(r[0], r[1]);
  r[0] /= rn;
  r[1] /= rn;
  const double u[3] = {
      b[1] * r[2] - b[2] * r[1], b[2] * r[0] - b[0] * r[2], b[0] * r[1] - b[1] * r[0]};
  // Columns right, up, back → quaternion (Shepperd, trace branch: the trace is > −1 here).
  const double m00 = r[0], m11 = u[1], m22 = b[2];
  const double w = 0.5 * std::sqrt(std::max(0.0, 1 + m00 + m11 + m22));
  return {w, (u[2] - b[1]) / (4 * w), (b[0] - r[2]) / (4 * w), (r[1] - u[0]) / (4 * w)};
}

inline std::string UvSphereObj(double radius, int stacks, int slices) {
  std::string obj = "# UV sphere\n";
  for (int i = 1; i < stacks; ++i) {
    const double theta = std::numbers::pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double phi = 2 * std::numbers::pi * j / slices;
      obj += "v " + std::to_string(radius * std::sin(theta) * std::cos(phi)) + " " +
             std::to_string(radius * std::sin(theta) * std::sin(phi)) + " " +
             std::to_string(radius * std::cos(theta)) + "\n";
    }
  }
  const int top = (stacks - 1) * slices + 1, bottom = top + 1;
  obj += "v 0 0 " + std::to_string(radius) + "\nv 0 0 " + std::to_string(-radius) + "\n";
  const auto at = [&](int ring, int j) { return ring * slices + (j % slices) + 1; };
  for (int j = 0; j < slices; ++j) {
    obj += "f " + std::to_string(top) + " " + std::to_string(at(0, j)) + " " +
           std::to_string(at(0, j + 1)) + "\n";
    obj += "f " + std::to_string(bottom) + " " + std::to_string(at(stacks - 2, j + 1)) + " " +
           std::to_string(at(stacks - 2, j)) + "\n";
    for (int i = 0; i + 1 < stacks - 1; ++i) {
      obj += "f " + std::to_string(at(i, j)) + " " + std::to_string(at(i + 1, j)) + " " +
             std::to_string(at(i + 1, j + 1)) + "\n";
      obj += "f " + std::to_string(at(i, j)) + " " + std::to_string(at(i + 1, j + 1)) + " " +
             std::to_string(at(i, j + 1)) + "\n";
    }
  }
  return obj;
}

inline void WriteCortoScenario(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  for (const char* sub : {"scene", "geometry", "body"}) fs::create_directories(dir / sub);
  const nlohmann::json scene = {
      {"camera_settings",
       {{"fov", 20}, {"res_x", 96}, {"res_y", 96}, {"film_exposure", 1}, {"bit_encoding", "8"}}},
      {"sun_settings", {{"energy", 5}}},
      {"body_settings", {{"pass_index", 1}}}};
  std::ofstream(dir / "scene" / "scene.json") << scene.dump(2);
  nlohmann::json geometry;
  for (int i = 0; i < kCortoScenarioSamples; ++i) {
    const double range_bu = 12.0 - 2.0 * i;
    geometry["camera"]["position"].push_back({-range_bu, 0.5, 0.3});
    geometry["camera"]["orientation"].push_back(CortoLookAtOrigin(-range_bu, 0.5, 0.3));
    geometry["body"]["position"].push_back({0, 0, 0});
    geometry["body"]["orientation"].push_back({1, 0, 0, 0});
    geometry["sun"]["position"].push_back({-4e4, 2e4, 1e4});
  }
  std::ofstream(dir / "geometry" / "geometry.json") << geometry.dump(2);
  std::ofstream(dir / "body" / "rock.obj") << UvSphereObj(1.0, 16, 32);
}

}  // namespace celestim::testing
