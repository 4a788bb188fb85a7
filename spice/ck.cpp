// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/ck.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace celestim::spice {
namespace {

[[noreturn]] void Corrupt(const CkSegment& s, const std::string& problem) {
  throw InputError(s.file + ": CK segment '" + s.name + "' (frame " + std::to_string(s.frame) +
                   ", type " + std::to_string(s.type) + "): " + problem);
}

// The rotation taking `from` to `to` as an angle about an axis, then `fraction` of it applied to
// `from` (the shortest-path interpolation of SPICE's CKE03).
Eigen::Matrix3d Interpolate(const Eigen::Matrix3d& from,
                            const Eigen::Matrix3d& to,
                            double fraction) {
  const Eigen::AngleAxisd step(to * from.transpose());
  return Eigen::AngleAxisd(fraction * step.angle(), step.axis()).toRotationMatrix() * from;
}

std::optional<Eigen::Matrix3d> Type3(const CkSegment& s, double ticks) {
  const std::vector<double>& d = s.data;
  if (d.size() < 2) Corrupt(s, "shorter than its trailer");
  const double n_d = d[d.size() - 1], nint_d = d[d.size() - 2];
  if (!(n_d >= 1 && n_d < 1e9 && nint_d >= 1 && nint_d <= n_d))
    Corrupt(s, "record or interval count out of range");
  const auto n = static_cast<std::size_t>(n_d), nint = static_cast<std::size_t>(nint_d);
  const std::size_t record = s.has_angular_velocity ? 7 : 4;
  const std::size_t expected = n * record + n + (n - 1) / 100 + nint + (nint - 1) / 100 + 2;
  if (d.size() != expected)
    Corrupt(s, "its length does not match " + std::to_string(n) + " records");
  const double* epochs = d.data() + n * record;
  const double* starts = epochs + n + (n - 1) / 100;
  // The interpolation interval holding `ticks`: from its start to the epoch before the next start.
  const auto after_start = std::upper_bound(starts, starts + nint, ticks);
  if (after_start == starts) return std::nullopt;
  const std::size_t interval = static_cast<std::size_t>(after_start - starts - 1);
  const auto first =
      static_cast<std::size_t>(std::lower_bound(epochs, epochs + n, starts[interval]) - epochs);
  std::size_t last = n - 1;
  if (interval + 1 < nint) {
    last = static_cast<std::size_t>(std::lower_bound(epochs, epochs + n, starts[interval + 1]) -
                                    epochs) -
           1;
  }
  if (first >= n || ticks > epochs[last] || ticks < epochs[first]) return std::nullopt;
  std::size_t i = static_cast<std::size_t>(
                      std::upper_bound(epochs + first, epochs + last + 1, ticks) - epochs) -
                  1;
  const Eigen::Matrix3d c1 = RotationFromSpiceQuaternion(d.data() + i * record);
  if (epochs[i] == ticks || i == last) return c1;
  const Eigen::Matrix3d c2 = RotationFromSpiceQuaternion(d.data() + (i + 1) * record);
  return Interpolate(c1, c2, (ticks - epochs[i]) / (epochs[i + 1] - epochs[i]));
}

std::optional<Eigen::Matrix3d> Type2(const CkSegment& s, double ticks) {
  const std::vector<double>& d = s.data;
  // N records of 8 (q, av, seconds per tick), N start ticks, N stop ticks, a directory of every
  // 100th start: 10 N + (N − 1) / 100 values.
  std::size_t n = d.size() / 10;
  while (n > 0 && 10 * n + (n - 1) / 100 > d.size()) --n;
  if (n == 0 || 10 * n + (n - 1) / 100 != d.size())
    Corrupt(s, "its length is not that of type-2 records");
  const double* starts = d.data() + 8 * n;
  const double* stops = starts + n;
  const auto after = std::upper_bound(starts, starts + n, ticks);
  if (after == starts) return std::nullopt;
  const std::size_t i = static_cast<std::size_t>(after - starts - 1);
  if (ticks > stops[i]) return std::nullopt;
  const double* r = d.data() + 8 * i;
  const Eigen::Matrix3d c = RotationFromSpiceQuaternion(r);
  const Eigen::Vector3d av(r[4], r[5], r[6]);
  const double angle = av.norm() * (ticks - starts[i]) * r[7];
  if (angle == 0) return c;
  // The frame turns at av (in the reference frame, rad/s) from the record's start: C(t) = C₀ ·
  // R(−θ).
  return Eigen::Matrix3d(c * Eigen::AngleAxisd(-angle, av.normalized()).toRotationMatrix());
}

}  // namespace

Eigen::Matrix3d RotationFromSpiceQuaternion(const double* q) {
  const double norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(norm2 > 0)) throw InputError("a CK quaternion is zero");
  const double s = 1.0 / norm2;
  const double q01 = q[0] * q[1] * s, q02 = q[0] * q[2] * s, q03 = q[0] * q[3] * s;
  const double q11 = q[1] * q[1] * s, q12 = q[1] * q[2] * s, q13 = q[1] * q[3] * s;
  const double q22 = q[2] * q[2] * s, q23 = q[2] * q[3] * s, q33 = q[3] * q[3] * s;
  Eigen::Matrix3d m;
  m << 1 - 2 * (q22 + q33), 2 * (q12 - q03), 2 * (q13 + q02), 2 * (q12 + q03), 1 - 2 * (q11 + q33),
      2 * (q23 - q01), 2 * (q13 - q02), 2 * (q23 + q01), 1 - 2 * (q11 + q22);
  return m;
}

std::optional<Eigen::Matrix3d> CkSegment::Rotation(double ticks) const {
  if (ticks < start_ticks || ticks > stop_ticks) return std::nullopt;
  switch (type) {
    case 2:
      return Type2(*this, ticks);
    case 3:
      return Type3(*this, ticks);
    default:
      Corrupt(*this, "CK type " + std::to_string(type) + " is not supported (types 2 and 3 are)");
  }
}

std::vector<CkSegment> CkSegments(const DafFile& file) {
  if (file.kind != "CK") throw InputError(file.path + ": a DAF/" + file.kind + " file, not a CK");
  if (file.nd != 2 || file.ni != 6) {
    throw InputError(file.path + ": CK summaries have ND = 2, NI = 6; this file has " +
                     std::to_string(file.nd) + ", " + std::to_string(file.ni));
  }
  std::vector<CkSegment> segments;
  for (const DafArray& array : file.arrays) {
    CkSegment s;
    s.file = file.path;
    s.name = array.name;
    s.start_ticks = array.doubles[0];
    s.stop_ticks = array.doubles[1];
    s.frame = array.ints[0];
    s.reference = array.ints[1];
    s.type = array.ints[2];
    s.has_angular_velocity = array.ints[3] != 0;
    s.data = array.data;
    segments.push_back(std::move(s));
  }
  return segments;
}

}  // namespace celestim::spice
