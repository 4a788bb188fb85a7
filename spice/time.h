// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Time systems as SPICE converts them, from a leap-seconds kernel (LSK):
//   TAI = UTC + ΔAT (the kernel's DELTET/DELTA_AT table of leap seconds),
//   TT  = TAI + DELTET/DELTA_T_A (32.184 s),
//   TDB = TT + K·sin E, E = M + EB·sin M, M = M0 + M1·TT (the periodic term, < 1.7 ms).
// "ET" is TDB seconds past J2000, SPICE's ephemeris time.

#include <string>
#include <vector>

#include "spice/text_kernel.h"

namespace celestim::spice {

class LeapSeconds {
 public:
  // From the DELTET/* variables of a loaded LSK. Throws InputError naming the missing variable.
  static LeapSeconds FromPool(const KernelPool& pool);

  // TDB seconds past J2000 of a UTC calendar time ("2015-06-16T15:46:15.123",
  // "2016-12-31T23:59:60.5" inside a leap second, "2015 JUN 16 15:46:15"). Throws InputError naming
  // `source`.
  double EtFromUtc(const std::string& utc, const std::string& source = "UTC time") const;
  // ISO UTC text of an ET, with `decimals` digits of seconds (a leap second reads :60).
  std::string UtcFromEt(double et, int decimals = 6) const;

  double TdbMinusTt(double tt) const;
  // TAI − UTC in seconds at UTC `utc_formal` (calendar seconds past J2000 without leap seconds).
  double DeltaAt(double utc_formal) const;

 private:
  double delta_t_a_ = 32.184, k_ = 0, eb_ = 0, m0_ = 0, m1_ = 0;
  std::vector<double> leap_values_;  // ΔAT from
  std::vector<double> leap_dates_;   // this formal UTC on
};

}  // namespace celestim::spice
