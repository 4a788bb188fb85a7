// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What a photometric (reflectance) model must answer.
//
// A model gives the radiance factor I/F = π·r (r: bidirectional reflectance, sr⁻¹) at a surface
// point from the cosines of the incidence angle i (μ₀ = n·s), the emission angle e (μ = n·v) and
// the phase angle g (cos g = s·v, from the vectors, never i + e), with n the outward normal,
// s the unit vector to the Sun and v the unit vector to the observer. The renderer turns it into
// radiance L = (I/F)/π · E☉ (photometry.md, section 1). The renderer calls it only with μ₀ > 0
// and μ > 0; the models of render/photometric_models.h also accept any other input and return a
// finite value ≥ 0 for it.
//
// How to add a model: implement ReflectanceModel in render/photometric_models.h, register its
// name and parameters in core/reflectance_catalog.cpp (KnownReflectanceModels), construct it in
// CreateReflectanceModel, and test it against values computed by hand from the published formula.

#include <memory>
#include <vector>

#include "core/scene_description.h"

namespace celestim {

class ReflectanceModel {
 public:
  virtual ~ReflectanceModel() = default;
  // Radiance factor I/F; dimensionless, ≥ 0. Thread-safe (models are immutable).
  virtual double RadianceFactor(double mu0, double mu, double cos_phase) const = 0;
};

// The model a material names, with catalog defaults filled in for parameters it leaves out.
// Throws InputError for an unknown model, a missing required parameter, a parameter the model
// does not take, or a value outside its catalog range (core/reflectance_catalog.h).
std::unique_ptr<ReflectanceModel> CreateReflectanceModel(const ReflectanceDesc& material);

// Radiant intensity [W/sr] towards the observer of a sphere of unit radius lit by a unit
// irradiance (1 W/m²) at phase angle `phase_rad`: ∫ r·μ dA over the lit and visible surface,
// r = (I/F)/π. A body of radius R lit by E at range d thus gives the flux E·R²·I(g)/d² at the
// observer. Computed by Gauss–Legendre quadrature in photometric coordinates (longitude γ from
// the sub-observer meridian towards the Sun, latitude β), over the lune γ ∈ [g − π/2, π/2]
// where μ = cos β cos γ and μ₀ = cos β cos(g − γ) are both positive. Relative error at g ≤ 179°:
// ~1e-12 for Lambert and Lommel–Seeliger, ≤ 1e-7 for the rough Hapke rows of photometry.md, up
// to 5e-5 for Minnaert with k < 1 (μ^k at the limb, and its μ floor). Lambert gives
// (2A/3)(sin g + (π − g) cos g)/π. Phase angles outside [0, π] are folded (|g|, then 0 from π
// on). Costs 5184 model evaluations; thread-safe if the model is.
double SphereIntensity(const ReflectanceModel& model, double phase_rad);

// SphereIntensity tabulated for renderers that need it per frame and per body. Samples are
// evenly spaced in u with g = π·sin²(πu/2), dense near g = 0 (narrow opposition surges) and near
// g = π (where I falls to 0), and interpolated by cubic Hermite splines in log I (in I itself if
// some I(g < π) is 0). Against SphereIntensity the relative error is ≤ 3e-6 for g ≤ 179°, also
// with opposition surges as narrow as h = 0.001; a phase curve with a kink (a ROLO bracket
// clamped at 0) is off by up to 1e-3·I(0) next to the kink. The model is used only while
// constructing (3.7 million evaluations for 721 samples, 0.02–0.4 s). Queries take O(1) and are
// thread-safe.
class SphereIntensityTable {
 public:
  explicit SphereIntensityTable(const ReflectanceModel& model, int samples = 721);
  // Same meaning and phase folding as SphereIntensity.
  double operator()(double phase_rad) const;

 private:
  double step_;                 // of u
  bool log_space_;              // nodes_ hold log I, else I
  std::vector<double> nodes_;   // at u = k·step_, k < samples − 1 (the last sample is I(π) = 0)
  std::vector<double> slopes_;  // d(nodes_)/dk, for the Hermite spline
};

}  // namespace celestim
