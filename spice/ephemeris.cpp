// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/ephemeris.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/errors.h"

namespace celestim::spice {
namespace {

// The obliquity of the ecliptic at J2000 used by SPICE for ECLIPJ2000: 84381.448″.
Eigen::Matrix3d J2000FromEclipJ2000() {
  const double obliquity = 84381.448 / 3600.0 * M_PI / 180.0;
  return Eigen::AngleAxisd(obliquity, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

StateVector InJ2000(const SpkSegment& segment, StateVector state) {
  if (segment.frame == 1) return state;
  if (segment.frame == 17) {
    const Eigen::Matrix3d r = J2000FromEclipJ2000();
    return {r * state.position_km, r * state.velocity_km_s};
  }
  throw InputError(segment.file + ": SPK segment '" + segment.name + "' is in frame " +
                   std::to_string(segment.frame) +
                   "; only J2000 (1) and ECLIPJ2000 (17) segments are supported");
}

// Stellar aberration (SPICE's STELAB): the apparent direction of `position` seen by an observer
// moving at `observer_velocity` relative to the barycentre, rotated towards the velocity by
// asin |u × v/c|.
Eigen::Vector3d StellarAberration(const Eigen::Vector3d& position,
                                  const Eigen::Vector3d& observer_velocity) {
  const double range = position.norm();
  if (range == 0) return position;
  const Eigen::Vector3d h = (position / range).cross(observer_velocity / kSpeedOfLight_km_s);
  const double sin_angle = h.norm();
  if (sin_angle == 0) return position;
  return Eigen::AngleAxisd(std::asin(std::min(sin_angle, 1.0)), h / sin_angle) * position;
}

std::string EtText(double et) {
  char text[48];
  std::snprintf(text, sizeof(text), "ET %.6f", et);
  return text;
}

}  // namespace

Aberration ParseAberration(const std::string& text, const std::string& source) {
  std::string t;
  for (const char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      t += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  if (t == "NONE") return Aberration::kNone;
  if (t == "LT") return Aberration::kLt;
  if (t == "LT+S") return Aberration::kLtS;
  if (t == "CN") return Aberration::kCn;
  if (t == "CN+S") return Aberration::kCnS;
  throw InputError(
      source + ": aberration correction '" + text +
      "' is not one of NONE, LT, LT+S, CN, CN+S (transmission corrections X… are not supported)");
}

const char* AberrationName(Aberration a) {
  switch (a) {
    case Aberration::kNone:
      return "NONE";
    case Aberration::kLt:
      return "LT";
    case Aberration::kLtS:
      return "LT+S";
    case Aberration::kCn:
      return "CN";
    case Aberration::kCnS:
      return "CN+S";
  }
  return "?";
}

void Ephemeris::Add(std::vector<SpkSegment> segments) {
  for (SpkSegment& s : segments) segments_.push_back(std::move(s));
}

const SpkSegment& Ephemeris::SegmentFor(int body, double et) const {
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) {
    if (it->target == body && it->start_et <= et && et <= it->stop_et) return *it;
  }
  throw InputError("no SPK segment gives body " + std::to_string(body) + " at " + EtText(et) +
                   ": " + CoverageText(body));
}

std::string Ephemeris::CoverageText(int body) const {
  std::string text;
  for (const SpkSegment& s : segments_) {
    if (s.target != body) continue;
    char range[96];
    std::snprintf(range,
                  sizeof(range),
                  "%s[%.6f, %.6f] (%s)",
                  text.empty() ? "" : ", ",
                  s.start_et,
                  s.stop_et,
                  s.file.substr(s.file.find_last_of('/') + 1).c_str());
    text += range;
  }
  if (!text.empty()) return "coverage " + text;
  std::string files;
  for (const SpkSegment& s : segments_) {
    const std::string name = s.file.substr(s.file.find_last_of('/') + 1);
    if (files.find(name) == std::string::npos) files += (files.empty() ? "" : ", ") + name;
  }
  return files.empty() ? "no SPK kernel is loaded"
                       : "the loaded SPK kernels (" + files + ") have no segment for it";
}

StateVector Ephemeris::SsbState(int body, double et) const {
  StateVector sum;
  int current = body;
  for (int depth = 0; current != 0; ++depth) {
    if (depth > 64)
      throw InputError("SPK segments for body " + std::to_string(body) + " form a loop of centres");
    const SpkSegment& segment = SegmentFor(current, et);
    const StateVector step = InJ2000(segment, segment.Evaluate(et));
    sum.position_km += step.position_km;
    sum.velocity_km_s += step.velocity_km_s;
    current = segment.center;
  }
  return sum;
}

// body − centre at one epoch through their nearest common centre, so that nothing of the larger
// barycentric vectors rounds into a small relative one.
StateVector Ephemeris::Relative(int body, int centre, double et) const {
  const auto chain = [&](int start) {
    std::vector<std::pair<int, StateVector>> steps;  // (node, its state relative to the SSB so far)
    StateVector sum;
    int current = start;
    steps.push_back({current, sum});
    for (int depth = 0; current != 0; ++depth) {
      if (depth > 64)
        throw InputError("SPK segments for body " + std::to_string(start) +
                         " form a loop of centres");
      const SpkSegment& segment = SegmentFor(current, et);
      const StateVector step = InJ2000(segment, segment.Evaluate(et));
      sum.position_km += step.position_km;
      sum.velocity_km_s += step.velocity_km_s;
      current = segment.center;
      steps.push_back({current, sum});  // `sum` = start − current
    }
    return steps;
  };
  const auto a = chain(body), b = chain(centre);
  for (const auto& [node_a, sum_a] : a) {
    for (const auto& [node_b, sum_b] : b) {
      if (node_a == node_b) {
        return {sum_a.position_km - sum_b.position_km, sum_a.velocity_km_s - sum_b.velocity_km_s};
      }
    }
  }
  return {a.back().second.position_km - b.back().second.position_km,
          a.back().second.velocity_km_s - b.back().second.velocity_km_s};
}

StateVector Ephemeris::State(
    int target, int observer, double et, Aberration correction, double* light_time_s) const {
  if (correction == Aberration::kNone) {
    const StateVector geometric = Relative(target, observer, et);
    if (light_time_s) *light_time_s = geometric.position_km.norm() / kSpeedOfLight_km_s;
    return geometric;
  }
  const StateVector observer_ssb = SsbState(observer, et);
  // Light time: one step (LT), or iterated to convergence (CN), as SPICE's SPKLTC.
  StateVector target_ssb = SsbState(target, et);
  double lt = (target_ssb.position_km - observer_ssb.position_km).norm() / kSpeedOfLight_km_s;
  const bool converged = correction == Aberration::kCn || correction == Aberration::kCnS;
  for (int i = 0; i < (converged ? 10 : 1); ++i) {
    target_ssb = SsbState(target, et - lt);
    const double next =
        (target_ssb.position_km - observer_ssb.position_km).norm() / kSpeedOfLight_km_s;
    const bool settled = std::abs(next - lt) <= 1e-16 * std::max(1.0, lt) * 4;
    lt = next;
    if (settled) break;
  }
  StateVector apparent;
  apparent.position_km = target_ssb.position_km - observer_ssb.position_km;
  // d(lt)/dt, so that the velocity is the derivative of the light-time-corrected position.
  const Eigen::Vector3d direction = apparent.position_km.normalized();
  const double dlt =
      (direction.dot(target_ssb.velocity_km_s - observer_ssb.velocity_km_s) / kSpeedOfLight_km_s) /
      (1.0 + direction.dot(target_ssb.velocity_km_s) / kSpeedOfLight_km_s);
  apparent.velocity_km_s = target_ssb.velocity_km_s * (1.0 - dlt) - observer_ssb.velocity_km_s;
  if (correction == Aberration::kLtS || correction == Aberration::kCnS) {
    // The correction and its rate: central differences of the (small) correction over ±1 s,
    // with the position and the observer's velocity moved linearly (acceleration from ±1 s).
    const StateVector after = SsbState(observer, et + 1.0), before = SsbState(observer, et - 1.0);
    const Eigen::Vector3d acceleration = 0.5 * (after.velocity_km_s - before.velocity_km_s);
    const auto correction_at = [&](double dt) {
      const Eigen::Vector3d p = apparent.position_km + dt * apparent.velocity_km_s;
      return Eigen::Vector3d(StellarAberration(p, observer_ssb.velocity_km_s + dt * acceleration) -
                             p);
    };
    const Eigen::Vector3d shift = correction_at(0.0);
    const Eigen::Vector3d rate = 0.5 * (correction_at(1.0) - correction_at(-1.0));
    apparent.position_km += shift;
    apparent.velocity_km_s += rate;
  }
  if (light_time_s) *light_time_s = lt;
  return apparent;
}

}  // namespace celestim::spice
