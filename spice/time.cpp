// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/time.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "core/errors.h"

namespace celestim::spice {
namespace {

double Required(const KernelPool& pool, const std::string& name, std::size_t index) {
  const auto value = pool.Number(name, index);
  if (!value) {
    throw InputError("leap seconds: the loaded kernels give no " + name +
                     (index > 0 ? " element " + std::to_string(index) : std::string()) +
                     " (load a leap-seconds kernel such as naif0012.tls)");
  }
  return *value;
}

// Splits the seconds off a calendar text: "… 23:59:60.5" → ("… 23:59:00", 60.5). None: −1.
double SecondsField(const std::string& text, std::string& without_seconds) {
  const std::size_t colon = text.find_last_of(':');
  const std::size_t first_colon = text.find(':');
  if (colon == std::string::npos || colon == first_colon) {
    without_seconds = text;
    return -1;
  }
  char* end = nullptr;
  const std::string field = text.substr(colon + 1);
  const double seconds = std::strtod(field.c_str(), &end);
  if (end == field.c_str()) {
    without_seconds = text;
    return -1;
  }
  without_seconds = text.substr(0, colon) + ":00";
  return seconds;
}

}  // namespace

LeapSeconds LeapSeconds::FromPool(const KernelPool& pool) {
  LeapSeconds ls;
  ls.delta_t_a_ = Required(pool, "DELTET/DELTA_T_A", 0);
  ls.k_ = Required(pool, "DELTET/K", 0);
  ls.eb_ = Required(pool, "DELTET/EB", 0);
  ls.m0_ = Required(pool, "DELTET/M", 0);
  ls.m1_ = Required(pool, "DELTET/M", 1);
  const std::vector<double> table = pool.Numbers("DELTET/DELTA_AT");
  if (table.size() < 2 || table.size() % 2 != 0) {
    throw InputError("leap seconds: DELTET/DELTA_AT must hold (ΔAT, @date) pairs; it has " +
                     std::to_string(table.size()) + " values");
  }
  for (std::size_t i = 0; i < table.size(); i += 2) {
    if (!ls.leap_dates_.empty() && !(table[i + 1] > ls.leap_dates_.back())) {
      throw InputError("leap seconds: DELTET/DELTA_AT dates are not increasing");
    }
    ls.leap_values_.push_back(table[i]);
    ls.leap_dates_.push_back(table[i + 1]);
  }
  return ls;
}

double LeapSeconds::DeltaAt(double utc_formal) const {
  // Before the table's first date SPICE uses its first value.
  const auto after = std::upper_bound(leap_dates_.begin(), leap_dates_.end(), utc_formal);
  if (after == leap_dates_.begin()) return leap_values_.front();
  return leap_values_[static_cast<std::size_t>(after - leap_dates_.begin() - 1)];
}

double LeapSeconds::TdbMinusTt(double tt) const {
  const double m = m0_ + m1_ * tt;
  return k_ * std::sin(m + eb_ * std::sin(m));
}

double LeapSeconds::EtFromUtc(const std::string& utc, const std::string& source) const {
  std::string minute_text;
  const double seconds = SecondsField(utc, minute_text);
  const double minute = CalendarSecondsPastJ2000(minute_text, source);
  const double sec = std::max(seconds, 0.0);
  if (seconds >= 60.0) {
    // Only inside a leap second: the minute before a ΔAT step.
    if (!(seconds < 61.0) || DeltaAt(minute + 60.0) == DeltaAt(minute)) {
      throw InputError(source + ": '" + utc + "' names a second 60 where there is no leap second");
    }
  }
  // ΔAT of the minute the time is written in: a second 60 still belongs to the old count.
  const double tai = minute + sec + DeltaAt(minute);
  const double tt = tai + delta_t_a_;
  return tt + TdbMinusTt(tt);
}

std::string LeapSeconds::UtcFromEt(double et, int decimals) const {
  if (!(std::abs(et) < 3e11)) {  // ±9500 years: beyond, calendar years no longer have 4 digits
    throw InputError("ET " + std::to_string(et) +
                     " is outside the years −7500 … 11500 that UTC text covers");
  }
  // TT from TDB: TDB − TT varies by < 3e-10 s per second, so two fixed-point steps are exact.
  double tt = et - TdbMinusTt(et);
  tt = et - TdbMinusTt(tt);
  const double tai = tt - delta_t_a_;
  // Leap second i starts at TAI date_i + ΔAT_{i−1} and lasts until date_i + ΔAT_i; inside it the
  // clock reads 23:59:60.x of the day before date_i.
  double formal = tai - leap_values_.front();
  double leap_extra = 0;
  for (std::size_t i = leap_dates_.size(); i-- > 1;) {
    const double starts = leap_dates_[i] + leap_values_[i - 1];
    if (tai < starts) continue;
    if (tai < leap_dates_[i] + leap_values_[i]) {
      formal = leap_dates_[i] - 1.0 + (tai - starts);
      leap_extra = 1.0;
    } else {
      formal = tai - leap_values_[i];
    }
    break;
  }
  if (leap_extra == 0 && leap_dates_.size() > 1 && tai < leap_dates_[1] + leap_values_[0]) {
    formal = tai - leap_values_.front();
  }
  const double scale = std::pow(10.0, std::clamp(decimals, 0, 9));
  formal = std::round(formal * scale) / scale;  // so that 59.9999996 prints as the next minute
  const double days = std::floor((formal + 43200.0) / 86400.0);
  double in_day = formal + 43200.0 - days * 86400.0;
  const std::time_t unix_day = static_cast<std::time_t>((days + 10957.0) * 86400.0);
  std::tm date{};
  gmtime_r(&unix_day, &date);
  const int hour = static_cast<int>(in_day / 3600.0);
  in_day -= hour * 3600.0;
  const int minute = static_cast<int>(in_day / 60.0);
  const double second = in_day - minute * 60.0 + leap_extra;
  char text[80];
  std::snprintf(text,
                sizeof(text),
                "%04d-%02d-%02dT%02d:%02d:%0*.*f",
                date.tm_year + 1900,
                date.tm_mon + 1,
                date.tm_mday,
                hour,
                minute,
                decimals > 0 ? decimals + 3 : 2,
                decimals,
                second);
  return text;
}

}  // namespace celestim::spice
