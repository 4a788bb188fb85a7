// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Spacecraft clocks, SCLK type 1 (SPICE's SCLK required reading): encoded ticks ↔ ET through the
// kernel's (ticks, parallel time, seconds per most-significant count) coefficients, and clock
// strings "p/f1:f2…" (fields as integer counts of each modulus) to ticks.

#include <string>
#include <vector>

#include "spice/text_kernel.h"
#include "spice/time.h"

namespace celestim::spice {

class SpacecraftClock {
 public:
  // The clock of NAIF id `clock_id` (negative, as the spacecraft's) from the kernel pool.
  // Throws InputError naming the missing SCLK01_… variable.
  static SpacecraftClock FromPool(const KernelPool& pool,
                                  int clock_id,
                                  const LeapSeconds& leap_seconds);

  double EtFromTicks(double ticks) const;
  double TicksFromEt(double et) const;
  // "1/0123456789:123" or "0123456789.123" (partition optional), to encoded ticks.
  double TicksFromString(const std::string& text) const;

 private:
  int id_ = 0;
  bool parallel_is_tt_ = false;  // SCLK01_TIME_SYSTEM 2: TDT; 1 or absent: TDB
  std::vector<double> moduli_, offsets_;
  std::vector<double> partition_start_, partition_end_;
  std::vector<double> ticks_, parallel_, rate_;  // the coefficient triplets
  double ticks_per_count_ = 1;
  const LeapSeconds* leap_seconds_ = nullptr;
};

}  // namespace celestim::spice
