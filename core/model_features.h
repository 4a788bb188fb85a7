// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The features a generated body is made of, known exactly so that they can be labelled:
// craters (a catalogue) and boulders (instances of a few shared rock meshes). Produced by
// core/model_generator.h, drawn and labelled by render/renderer.h.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/mesh.h"

namespace celestim {

// One crater of the catalogue. The profile is applied along `normal` around `centre_m` on the
// body before craters were added; see docs/model.md for the profile.
struct Crater {
  int id = 0;                   // 1-based, in order of decreasing diameter
  Eigen::Vector3d centre_m;     // body frame, on the pre-crater surface
  Eigen::Vector3d normal;       // unit outward normal of the pre-crater surface at the centre
  double diameter_m = 0;        // rim-crest diameter
  double depth_m = 0;           // rim crest to floor
  double rim_height_m = 0;      // rim crest above the pre-crater surface
  double longitude_rad = 0;     // atan2(y, x) of the centre, east-positive, (−π, π]
  double latitude_rad = 0;      // asin(z / |centre|)
  bool smooth_terrain = false;  // centre in a smooth terrain unit (comet-like bodies)
};

// Class of a boulder in the hierarchical labels (the paper's Figure 6).
enum class BoulderClass { kSmall = 2, kProminent = 3 };

// One boulder: rock mesh `mesh` scaled by `diameter_m` (every rock mesh has a volume-equivalent
// diameter of 1 and its centroid at the origin), rotated by `orientation` (rock frame → body
// frame, scalar first) and moved to `position_m`.
struct Boulder {
  int id = 0;    // 1-based instance id (the boulder_instance label)
  int mesh = 0;  // index into BoulderField::rocks
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double diameter_m = 1.0;
  double embedded_fraction = 0;  // share of the rock's height below the local surface
  BoulderClass boulder_class = BoulderClass::kSmall;

  // Body-frame position of a rock-frame point.
  Eigen::Vector3d BodyFromRock(const Eigen::Vector3f& rock_point) const {
    return position_m + diameter_m * (orientation * rock_point.cast<double>());
  }
};

struct BoulderField {
  std::vector<std::shared_ptr<const TriangleMesh>> rocks;  // shared meshes, unit size
  std::vector<Boulder> boulders;
  bool Empty() const { return boulders.empty(); }
};

}  // namespace celestim
