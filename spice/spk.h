// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// SPK ephemerides: the segments of SPK kernels and the states they give. Types 1 and 21 (modified
// difference arrays), 2 and 3 (Chebyshev, position only or with velocity), 8 and 9 (Lagrange,
// equal and unequal steps), 12 and 13 (Hermite, equal and unequal steps). Units are SPICE's: km,
// km/s, TDB seconds past J2000 (ET).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "spice/daf.h"

namespace celestim::spice {

struct StateVector {
  Eigen::Vector3d position_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_km_s = Eigen::Vector3d::Zero();
};

struct SpkSegment {
  std::string file;
  std::string name;
  int target = 0, center = 0, frame = 0, type = 0;
  double start_et = 0, stop_et = 0;
  std::vector<double> data;

  // The target's state relative to the centre in the segment's frame at `et` (within
  // [start_et, stop_et]). Throws InputError naming the file and segment for a corrupt segment.
  StateVector Evaluate(double et) const;
};

// The segments of one SPK file, checked (known type, consistent sizes) but not evaluated.
std::vector<SpkSegment> SpkSegments(const DafFile& file);

}  // namespace celestim::spice
