// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The Kieffer & Stone (2005, AJ 129, 2887) ROLO model of the disk-integrated Moon, band
// 553.8 nm: a brightness reference for Moon renders (photometry.md §3b).
//
//   ln A = Σᵢ₌₀³ aᵢ gⁱ + Σⱼ₌₁³ bⱼ Φ^(2j−1) + c₁θ + c₂φ + c₃Φθ + c₄Φφ
//          + d₁ e^(−g/p₁) + d₂ e^(−g/p₂) + d₃ cos((g − p₃)/p₄)
//
// g: absolute phase angle, in RADIANS in the a-polynomial and in DEGREES in the d-terms; Φ: the
// selenographic longitude of the Sun, radians; θ, φ: selenographic latitude and longitude of the
// observer, degrees. The c-terms follow the original paper's pairing (c₁θ + c₂φ); a later
// discussion swaps them, which changes A by well under 1 % at libration angles below 8°.
// A is the disk-equivalent reflectance: the irradiance at the observer is
//   E_obs = A · Ω_M · E☉/π,  Ω_M = π R²/d² (6.4177e-5 sr at 384 400 km).

namespace celestim {

// Disk-equivalent reflectance A at 553.8 nm. Angles as the header says: phase in radians here
// (converted inside), Sun longitude in radians, observer latitude/longitude in degrees.
double KiefferStoneReflectance553(double phase_rad,
                                  double sun_longitude_rad,
                                  double observer_latitude_deg,
                                  double observer_longitude_deg);

}  // namespace celestim
