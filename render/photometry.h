// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What a photometric (reflectance) model must answer.
//
// A model gives the radiance factor I/F = π·r (r: bidirectional reflectance, sr⁻¹) at a surface
// point from the cosines of the incidence angle i (μ₀ = n·s), the emission angle e (μ = n·v) and
// the phase angle g (cos g = s·v, from the vectors, never i + e), with n the outward normal,
// s the unit vector to the Sun and v the unit vector to the observer. The renderer turns it into
// radiance L = (I/F)/π · E☉ (photometry.md, section 1). Only called with μ₀ > 0 and μ > 0.
//
// How to add a model: implement ReflectanceModel, register its name and parameters in
// core/reflectance_catalog.cpp (KnownReflectanceModels), construct it in CreateReflectanceModel, and test
// it against values computed by hand from the published formula.

#include <memory>

#include "core/scene_description.h"

namespace celestim {

class ReflectanceModel {
 public:
  virtual ~ReflectanceModel() = default;
  // Radiance factor I/F; dimensionless, ≥ 0.
  virtual double RadianceFactor(double mu0, double mu, double cos_phase) const = 0;
};

// Lambert: r = A·μ₀/π, so I/F = A·μ₀ (A: Lambertian albedo).
class LambertModel final : public ReflectanceModel {
 public:
  explicit LambertModel(double albedo) : albedo_(albedo) {}
  double RadianceFactor(double mu0, double /*mu*/, double /*cos_phase*/) const override {
    return albedo_ * mu0;
  }

 private:
  double albedo_;
};

// The model a material names; throws InputError for an unknown name.
std::unique_ptr<ReflectanceModel> CreateReflectanceModel(const ReflectanceDesc& material);

}  // namespace celestim
