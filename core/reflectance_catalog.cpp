// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/reflectance_catalog.h"

namespace celestim {
namespace {

// Ranges are wide enough for every published fit we know (photometry.md section 8) and narrow
// enough that no model overflows: the phase exponents below stay within ±544 at g = 180°.
constexpr double kMaxPerDeg = 0.5;
constexpr double kMaxPerDeg2 = 5e-3;
constexpr double kMaxPerDeg3 = 5e-5;

ReflectanceParameterSpec Required(const char* name, double min_value, double max_value) {
  return {name, std::nullopt, min_value, max_value};
}

ReflectanceParameterSpec Optional(const char* name,
                                  double default_value,
                                  double min_value,
                                  double max_value) {
  return {name, default_value, min_value, max_value};
}

// β, γ, δ of a phase polynomial in g [deg] (an exponent, or magnitudes for Minnaert); 0 is flat.
ReflectanceParameterSpec Beta() { return Optional("beta", 0.0, -kMaxPerDeg, kMaxPerDeg); }
ReflectanceParameterSpec Gamma() { return Optional("gamma", 0.0, -kMaxPerDeg2, kMaxPerDeg2); }
ReflectanceParameterSpec Delta() { return Optional("delta", 0.0, -kMaxPerDeg3, kMaxPerDeg3); }

}  // namespace

const std::map<std::string, std::vector<ReflectanceParameterSpec>>& KnownReflectanceModels() {
  static const std::map<std::string, std::vector<ReflectanceParameterSpec>> models = {
      {"lambert", {Required("albedo", 0.0, 1.0)}},
      // I/F = π·albedo·exp(βg + γg² + δg³)·μ₀/(μ₀ + μ).
      {"lommel_seeliger", {Required("albedo", 0.0, 1.0), Beta(), Gamma(), Delta()}},
      // Defaults: Bennu, OCAMS MapCam panchromatic (Golish et al. 2021).
      {"rolo",
       {Optional("c0", 0.0101, 0.0, 1.0),
        Optional("c1", 0.2729, 0.0, 10.0),
        Optional("a0", 0.07936, -1.0, 1.0),
        Optional("a1", -2.191e-3, -0.1, 0.1),
        Optional("a2", 3.691e-5, -1e-2, 1e-2),
        Optional("a3", -3.854e-7, -1e-4, 1e-4),
        Optional("a4", 1.671e-9, -1e-6, 1e-6)}},
      // I/F = π·albedo·exp(βg + γg² + δg³)·D_Akimov(η).
      {"akimov",
       {Required("albedo", 0.0, 1.0), Beta(), Gamma(), Delta(), Optional("eta", 1.0, 0.0, 2.0)}},
      // I/F = π·albedo·10^(−0.4·β·g)·D_Akimov(η), β in mag/deg.
      {"linear_akimov",
       {Required("albedo", 0.0, 1.0),
        Optional("beta", 0.04, 0.0, 0.2),
        Optional("eta", 1.0, 0.0, 2.0)}},
      // Defaults of l1..l3: McEwen's lunar L(g).
      {"lunar_lambert",
       {Required("albedo", 0.0, 1.0),
        Optional("l1", -0.019, -1.0, 1.0),
        Optional("l2", 2.42e-4, -0.1, 0.1),
        Optional("l3", -1.46e-6, -1e-3, 1e-3),
        Beta(),
        Gamma(),
        Delta()}},
      // β, γ, δ in magnitudes; k = k0 + b·g.
      {"minnaert",
       {Required("albedo", 0.0, 1.0),
        Beta(),
        Gamma(),
        Delta(),
        Optional("k0", 0.5, 0.0, 2.0),
        Optional("b", 0.0, -0.01, 0.01)}},
      {"hapke",
       {Required("w", 0.0, 1.0),
        Optional("b", 0.0, -0.99, 0.99),
        Optional("c", 0.0, 0.0, 1.0),
        Optional("theta_bar_deg", 0.0, 0.0, 60.0),
        Optional("bs0", 0.0, 0.0, 10.0),
        Optional("hs", 0.05, 1e-4, 1.0),
        Optional("bc0", 0.0, 0.0, 1.0),
        Optional("hc", 0.05, 1e-4, 1.0),
        Optional("phi", 0.0, 0.0, 0.75)}},
  };
  return models;
}

}  // namespace celestim
