// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/sclk.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/errors.h"

namespace celestim::spice {
namespace {

std::vector<double> Required(const KernelPool& pool, const std::string& name) {
  std::vector<double> values = pool.Numbers(name);
  if (values.empty()) {
    throw InputError("spacecraft clock: the loaded kernels give no " + name +
                     " (load the mission's SCLK kernel)");
  }
  return values;
}

// TDB from TT and back (SCLK parallel time may be TDT).
double TdbFromTt(const LeapSeconds& ls, double tt) { return tt + ls.TdbMinusTt(tt); }
double TtFromTdb(const LeapSeconds& ls, double tdb) {
  double tt = tdb;
  for (int i = 0; i < 3; ++i) tt = tdb - ls.TdbMinusTt(tt);
  return tt;
}

}  // namespace

SpacecraftClock SpacecraftClock::FromPool(const KernelPool& pool,
                                          int clock_id,
                                          const LeapSeconds& leap_seconds) {
  SpacecraftClock clock;
  clock.id_ = clock_id;
  clock.leap_seconds_ = &leap_seconds;
  const std::string n = std::to_string(std::abs(clock_id));
  const std::vector<double> type = Required(pool, "SCLK_DATA_TYPE_" + n);
  if (type[0] != 1) {
    throw InputError("spacecraft clock " + std::to_string(clock_id) + ": SCLK type " +
                     std::to_string(type[0]) + " is not supported (type 1 is)");
  }
  const auto system = pool.Number("SCLK01_TIME_SYSTEM_" + n);
  clock.parallel_is_tt_ = system && *system == 2;
  clock.moduli_ = Required(pool, "SCLK01_MODULI_" + n);
  clock.offsets_ = Required(pool, "SCLK01_OFFSETS_" + n);
  clock.partition_start_ = Required(pool, "SCLK_PARTITION_START_" + n);
  clock.partition_end_ = Required(pool, "SCLK_PARTITION_END_" + n);
  const std::vector<double> coefficients = Required(pool, "SCLK01_COEFFICIENTS_" + n);
  if (coefficients.size() % 3 != 0 || clock.moduli_.size() != clock.offsets_.size() ||
      clock.partition_start_.size() != clock.partition_end_.size()) {
    throw InputError(
        "spacecraft clock " + std::to_string(clock_id) +
        ": SCLK01 coefficients, moduli/offsets or partitions have inconsistent lengths");
  }
  for (std::size_t i = 0; i < coefficients.size(); i += 3) {
    clock.ticks_.push_back(coefficients[i]);
    clock.parallel_.push_back(coefficients[i + 1]);
    clock.rate_.push_back(coefficients[i + 2]);
  }
  for (std::size_t i = 1; i < clock.moduli_.size(); ++i) clock.ticks_per_count_ *= clock.moduli_[i];
  return clock;
}

double SpacecraftClock::EtFromTicks(double ticks) const {
  const auto after = std::upper_bound(ticks_.begin(), ticks_.end(), ticks);
  const std::size_t i =
      after == ticks_.begin() ? 0 : static_cast<std::size_t>(after - ticks_.begin() - 1);
  const double parallel = parallel_[i] + rate_[i] * (ticks - ticks_[i]) / ticks_per_count_;
  return parallel_is_tt_ ? TdbFromTt(*leap_seconds_, parallel) : parallel;
}

double SpacecraftClock::TicksFromEt(double et) const {
  const double parallel = parallel_is_tt_ ? TtFromTdb(*leap_seconds_, et) : et;
  const auto after = std::upper_bound(parallel_.begin(), parallel_.end(), parallel);
  const std::size_t i =
      after == parallel_.begin() ? 0 : static_cast<std::size_t>(after - parallel_.begin() - 1);
  if (rate_[i] == 0) throw InputError("spacecraft clock " + std::to_string(id_) + ": a zero rate");
  return ticks_[i] + (parallel - parallel_[i]) * ticks_per_count_ / rate_[i];
}

double SpacecraftClock::TicksFromString(const std::string& text) const {
  std::string fields_text = text;
  int partition = 0;
  const std::size_t slash = text.find('/');
  if (slash != std::string::npos) {
    partition = static_cast<int>(
        std::clamp(std::strtol(text.substr(0, slash).c_str(), nullptr, 10), -1L, 1000000L));
    fields_text = text.substr(slash + 1);
    if (partition < 1 || partition > static_cast<int>(partition_start_.size())) {
      throw InputError("spacecraft clock " + std::to_string(id_) + ": '" + text +
                       "' names partition " + std::to_string(partition) + " of " +
                       std::to_string(partition_start_.size()));
    }
  }
  std::vector<double> fields;
  std::string current;
  for (const char c : fields_text + ":") {
    if (c == ':' || c == '.' || c == ',' || c == ' ' || c == '-') {
      if (!current.empty()) {
        char* end = nullptr;
        const double v = std::strtod(current.c_str(), &end);
        if (*end != '\0')
          throw InputError("spacecraft clock " + std::to_string(id_) + ": cannot read '" + text +
                           "'");
        fields.push_back(v);
      }
      current.clear();
    } else {
      current += c;
    }
  }
  if (fields.empty() || fields.size() > moduli_.size()) {
    throw InputError("spacecraft clock " + std::to_string(id_) + ": '" + text + "' has " +
                     std::to_string(fields.size()) + " fields; the clock has " +
                     std::to_string(moduli_.size()));
  }
  fields.resize(moduli_.size(), 0.0);
  double raw = 0;
  for (std::size_t k = 0; k < fields.size(); ++k)
    raw = raw * (k > 0 ? moduli_[k] : 1) + (fields[k] - offsets_[k]);
  if (partition == 0) {
    for (std::size_t p = 0; p < partition_start_.size(); ++p) {
      if (partition_start_[p] <= raw && raw <= partition_end_[p]) {
        partition = static_cast<int>(p) + 1;
        break;
      }
    }
    if (partition == 0) {
      throw InputError("spacecraft clock " + std::to_string(id_) + ": '" + text +
                       "' lies in no partition");
    }
  }
  double encoded = raw - partition_start_[static_cast<std::size_t>(partition - 1)];
  for (int p = 0; p + 1 < partition; ++p) encoded += partition_end_[p] - partition_start_[p];
  return encoded;
}

}  // namespace celestim::spice
