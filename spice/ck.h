// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// C-kernels (spacecraft and instrument orientation): types 2 (constant angular velocity over
// intervals) and 3 (quaternions interpolated within interpolation intervals), in spacecraft clock
// ticks. A segment gives the rotation from its reference frame to the instrument (or spacecraft)
// frame: v_instrument = C · v_reference.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "spice/daf.h"

namespace celestim::spice {

struct CkSegment {
  std::string file;
  std::string name;
  int frame = 0, reference = 0, type = 0;
  bool has_angular_velocity = false;
  double start_ticks = 0, stop_ticks = 0;
  std::vector<double> data;

  // The rotation reference → frame at encoded SCLK `ticks`, or none where the segment has no data
  // (between interpolation intervals). Throws InputError for a corrupt segment.
  std::optional<Eigen::Matrix3d> Rotation(double ticks) const;
};

std::vector<CkSegment> CkSegments(const DafFile& file);

// SPICE's q2m: the rotation matrix of a (scalar-first) quaternion, divided by its squared norm so
// that stored quaternions a little off unit length give a rotation.
Eigen::Matrix3d RotationFromSpiceQuaternion(const double* q);

}  // namespace celestim::spice
