// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/lunar_reference.h"

#include <cmath>
#include <numbers>

namespace celestim {

double KiefferStoneReflectance553(double phase_rad,
                                  double sun_longitude_rad,
                                  double observer_latitude_deg,
                                  double observer_longitude_deg) {
  // Band 553.8 nm (photometry.md §3b), and the band-independent constants.
  constexpr double a[4] = {-2.12504, -1.65970, 0.38409, -0.20655};
  constexpr double b[3] = {0.04052, 0.01009, -0.00388};
  constexpr double d[3] = {0.37206, -0.10745, 0.00347};
  constexpr double c1 = 0.00034115, c2 = -0.0013425, c3 = 0.00095906, c4 = 0.00066229;
  constexpr double p1 = 4.06054, p2 = 12.8802, p3 = -30.5858, p4 = 16.7498;  // degrees
  const double g = std::abs(phase_rad);
  const double g_deg = g * 180.0 / std::numbers::pi;
  const double phi_sun = sun_longitude_rad;
  const double theta = observer_latitude_deg, phi = observer_longitude_deg;
  const double ln_a = a[0] + a[1] * g + a[2] * g * g + a[3] * g * g * g + b[0] * phi_sun +
                      b[1] * std::pow(phi_sun, 3) + b[2] * std::pow(phi_sun, 5) + c1 * theta +
                      c2 * phi + c3 * phi_sun * theta + c4 * phi_sun * phi +
                      d[0] * std::exp(-g_deg / p1) + d[1] * std::exp(-g_deg / p2) +
                      d[2] * std::cos((g_deg - p3) / p4);
  return std::exp(ln_a);
}

}  // namespace celestim
