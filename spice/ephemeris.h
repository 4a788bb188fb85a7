// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// States of bodies from loaded SPK segments, as SPICE's SPKEZR gives them: geometric, or corrected
// for light time (LT: one Newtonian step; CN: converged) and stellar aberration (+S), of a target
// seen from an observer, in J2000. Segments loaded later take priority over earlier ones for the
// same body, as in SPICE.

#include <string>
#include <vector>

#include "spice/spk.h"

namespace celestim::spice {

enum class Aberration { kNone, kLt, kLtS, kCn, kCnS };
// "NONE", "LT", "LT+S", "CN", "CN+S" (case and spaces ignored). Throws InputError naming `source`.
Aberration ParseAberration(const std::string& text, const std::string& source);
const char* AberrationName(Aberration a);

constexpr double kSpeedOfLight_km_s = 299792.458;

class Ephemeris {
 public:
  void Add(std::vector<SpkSegment> segments);
  bool Empty() const { return segments_.empty(); }

  // The state of `body` relative to the solar-system barycentre (NAIF id 0) in J2000.
  StateVector SsbState(int body, double et) const;
  // `target` relative to `observer` in J2000, corrected by `correction`; the one-way light time
  // when `light_time_s` is given. Throws InputError naming the body, the time asked and the
  // coverage there is when a segment is missing.
  StateVector State(int target,
                    int observer,
                    double et,
                    Aberration correction,
                    double* light_time_s = nullptr) const;

  // Every body a segment gives, with the time ranges that cover it (for messages and `spice
  // coverage`).
  std::string CoverageText(int body) const;

 private:
  const SpkSegment& SegmentFor(int body, double et) const;
  StateVector Relative(int body, int centre, double et) const;

  std::vector<SpkSegment> segments_;  // load order; searched from the back
};

}  // namespace celestim::spice
