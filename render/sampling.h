// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Deterministic sampling: every random number depends only on (seed, pixel, sample, dimension),
// never on the thread that draws it, so a render is the same on one thread or many and a single
// pixel can be re-run alone.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include "core/random.h"

namespace celestim {

// Stratified pair in [0, 1)² for one sampling dimension (sun disk, a bounce, ...) of sample
// `index` out of side² samples. Each dimension visits the side × side strata in its own order
// (an affine permutation p = a·index + b mod side², a coprime to side²), so that dimensions do
// not correlate with each other or with the pixel position.
inline Eigen::Vector2d StratifiedPair(int index, int side, int dimension, SampleStream& stream) {
  const double u1 = stream.Next(), u2 = stream.Next();
  if (side <= 1) return {u1, u2};
  const std::uint64_t n = static_cast<std::uint64_t>(side) * side;
  std::uint64_t a = 2 * (MixBits(0x5151u + dimension) % n) + 1;
  while (std::gcd(a, n) != 1) a += 2;
  const std::uint64_t p =
      (a * static_cast<std::uint64_t>(index) + MixBits(0xabcdu + dimension)) % n;
  return {(static_cast<double>(p % side) + u1) / side, (static_cast<double>(p / side) + u2) / side};
}

// Cosine-weighted direction about +Z from two uniforms (pdf cos θ / π).
inline Eigen::Vector3d CosineHemisphere(double u1, double u2) {
  const double r = std::sqrt(u1);
  const double phi = 2.0 * std::numbers::pi * u2;
  return {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u1))};
}

// Two unit vectors completing `n` to a right-handed orthonormal basis (Duff et al. 2017).
inline void OrthonormalBasis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  t1 = {1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x()};
  t2 = {b, sign + n.y() * n.y() * a, -n.y()};
}

// A direction uniformly distributed over the cone of half-angle `radius_rad` about unit `axis`.
inline Eigen::Vector3d UniformCone(const Eigen::Vector3d& axis,
                                   double radius_rad,
                                   double u1,
                                   double u2) {
  const double cos_max = std::cos(radius_rad);
  const double cos_theta = 1.0 - u1 * (1.0 - cos_max);
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double phi = 2.0 * std::numbers::pi * u2;
  Eigen::Vector3d t1, t2;
  OrthonormalBasis(axis, t1, t2);
  return (cos_theta * axis + sin_theta * (std::cos(phi) * t1 + std::sin(phi) * t2)).normalized();
}

}  // namespace celestim
