// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The size-frequency fit that the model generator's tests and the model benchmark measure the
// generated craters and boulders with.

#include <cmath>
#include <vector>

namespace celestim::testing {

// Maximum-likelihood exponent b of a power law truncated to [lo, hi]:
// d/db of n ln b − b Σ ln D − n ln(lo^−b − hi^−b) = 0, solved by bisection. NaN for fewer than
// two diameters, which fix no exponent.
inline double FitTruncatedPowerLaw(const std::vector<double>& d, double lo, double hi) {
  if (d.size() < 2) return std::nan("");
  double sum_log = 0;
  for (double x : d) sum_log += std::log(x);
  const double n = static_cast<double>(d.size());
  auto score = [&](double b) {
    const double a = std::pow(lo, -b), c = std::pow(hi, -b);
    return n / b - sum_log + n * (a * std::log(lo) - c * std::log(hi)) / (a - c);
  };
  double left = 0.05, right = 20.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (left + right);
    (score(mid) > 0 ? left : right) = mid;
  }
  return 0.5 * (left + right);
}

}  // namespace celestim::testing
