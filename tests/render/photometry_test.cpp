// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Every reflectance model against values worked out by hand from its published formula
// (photometry.md), the Bennu normal-albedo self-checks, identities between models, Hapke's
// limits, and finite non-negative output on a dense grid of possible and impossible geometries.
//
// The hand values were computed outside celestim from the formulas as printed, with the surface
// geometry built from vectors: n = (0, 0, 1), s = (sin i, 0, cos i), v = (sin e cos ψ,
// sin e sin ψ, cos e), so μ₀ = n·s, μ = n·v, cos g = s·v. The Akimov photometric latitude β and
// longitude γ come from the frame e₁ = v, e₂ = (s − (s·v)v)/|…|, p = e₁ × e₂ (observer at γ = 0,
// Sun at γ = +g): γ = atan2(n·e₂, n·e₁), β = asin(n·p). The comments give the intermediate terms.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/reflectance_catalog.h"
#include "render/photometric_models.h"
#include "render/photometry.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;

struct Geometry {
  double mu0;
  double mu;
  double cos_phase;
};

// The geometry of incidence i, emission e and azimuth ψ between their planes (degrees):
// cos g = cos i cos e + sin i sin e cos ψ, written as cos(i − e) − sin i sin e (1 − cos ψ) so that
// ψ = 0 with i = e gives cos g = 1 exactly.
Geometry FromAngles(double i_deg, double e_deg, double psi_deg) {
  const double i = i_deg * kRadPerDeg;
  const double e = e_deg * kRadPerDeg;
  const double psi = psi_deg * kRadPerDeg;
  return {std::cos(i),
          std::cos(e),
          std::cos(i - e) - std::sin(i) * std::sin(e) * (1.0 - std::cos(psi))};
}

struct HandValue {
  double i_deg;
  double e_deg;
  double psi_deg;
  double radiance_factor;  // I/F
};

// 1e-8: the rows with ψ = 180° are ill-conditioned, since cos ψ = −1 to rounding places ψ up to
// ~1e-8 rad from π (and Hapke's roughness terms follow ψ/π).
void ExpectHandValues(const ReflectanceModel& model,
                      const std::vector<HandValue>& values,
                      double relative_tolerance = 1e-8) {
  for (const HandValue& v : values) {
    const Geometry geo = FromAngles(v.i_deg, v.e_deg, v.psi_deg);
    EXPECT_NEAR(model.RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                v.radiance_factor,
                relative_tolerance * v.radiance_factor)
        << "i = " << v.i_deg << "°, e = " << v.e_deg << "°, ψ = " << v.psi_deg << "°";
  }
}

std::unique_ptr<ReflectanceModel> Make(const std::string& model,
                                       const std::map<std::string, double>& parameters) {
  return CreateReflectanceModel(ReflectanceDesc{model, parameters});
}

// Bennu, OCAMS MapCam panchromatic (Golish et al. 2021; photometry.md sections 2–6, 8).
std::unique_ptr<ReflectanceModel> BennuLommelSeeliger() {
  return Make("lommel_seeliger",
              {{"albedo", 0.0270}, {"beta", -3.395e-2}, {"gamma", 2.577e-4}, {"delta", -1.579e-6}});
}
std::unique_ptr<ReflectanceModel> BennuAkimov() {
  return Make("akimov",
              {{"albedo", 0.0136}, {"beta", -3.38e-2}, {"gamma", 3.025e-4}, {"delta", -1.898e-6}});
}
std::unique_ptr<ReflectanceModel> BennuMinnaert() {
  return Make("minnaert",
              {{"albedo", 0.0139},
               {"beta", 3.807e-2},
               {"gamma", -3.408e-4},
               {"delta", 1.977e-6},
               {"k0", 0.53},
               {"b", 2.1e-3}});
}

// Hapke rows of photometry.md section 7 (Bennu, 67P, Itokawa, Didymos proxy).
std::map<std::string, double> HapkeBennu() {
  return {{"w", 0.031}, {"b", -0.32}, {"theta_bar_deg", 20.0}, {"bs0", 3.9}, {"hs", 0.11}};
}
std::map<std::string, double> Hapke67P() {
  return {{"w", 0.034}, {"b", -0.0786}, {"theta_bar_deg", 27.0}, {"bs0", 2.25}, {"hs", 0.061}};
}
std::map<std::string, double> HapkeItokawa() {
  return {{"w", 0.39}, {"b", -0.337}, {"theta_bar_deg", 30.9}, {"bs0", 0.73}, {"hs", 0.024}};
}
std::map<std::string, double> HapkeDidymosProxy() {
  return {
      {"w", 0.57}, {"b", 0.35}, {"c", 0.56}, {"theta_bar_deg", 40.0}, {"bs0", 0.98}, {"hs", 0.05}};
}

// ---- Hand values ----------------------------------------------------------------------------

TEST(LambertModel, HandValues) {
  ExpectHandValues(*Make("lambert", {{"albedo", 0.3}}),
                   {
                       // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
                       //   μ₀ = 0.8660254038, μ = 0.5; I/F = 0.3·μ₀
                       {30, 60, 90, 0.259807621135},
                       // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
                       //   μ₀ = 0.001745328366, μ = 0.8660254038; I/F = 0.3·μ₀
                       {89.9, 30, 45, 0.000523598509769},
                       // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
                       //   μ₀ = 0.7660444431, μ = 0.001745328366; I/F = 0.3·μ₀
                       {40, 89.9, 120, 0.229813332936},
                       // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
                       //   μ₀ = 0.8191520443, μ = 0.8191520443; I/F = 0.3·μ₀
                       {35, 35, 0, 0.245745613287},
                       // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
                       //   μ₀ = 0.008726535498, μ = 0.008726535498; I/F = 0.3·μ₀
                       {89.5, 89.5, 180, 0.00261796064951},
                       // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
                       //   μ₀ = 0.001745328366, μ = 0.01570731731; I/F = 0.3·μ₀
                       {89.9, 89.1, 180, 0.000523598509769},
                       // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
                       //   μ₀ = 0.5, μ = 0.9396926208; I/F = 0.3·μ₀
                       {60, 20, 150, 0.15},
                       // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
                       //   μ₀ = 1, μ = 0.7660444431; I/F = 0.3·μ₀
                       {0, 40, 0, 0.3},
                   });
}

// I/F = π·0.0270·exp(βg + γg² + δg³)·μ₀/(μ₀ + μ), g in degrees.
TEST(LommelSeeligerModel, HandValuesBennu) {
  ExpectHandValues(
      *BennuLommelSeeliger(),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; exp(-1.538138636) = 0.2147805142; LS = 0.6339745962
          {30, 60, 90, 0.011549957081},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; exp(-1.638601603) = 0.1942514931;
          //   LS = 0.002011278211
          {89.9, 30, 45, 3.31398204696e-05},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; exp(-2.672333821) = 0.06909079147;
          //   LS = 0.9977268148
          {40, 89.9, 120, 0.00584716634323},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; exp(0) = 1; LS = 0.5
          {35, 35, 0, 0.0424115008235},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; exp(-6.876184581) = 0.001032074339; LS = 0.5
          {89.5, 89.5, 180, 4.3771821661e-05},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; exp(-6.876184581) = 0.001032074339;
          //   LS = 0.1000036555
          {89.9, 89.1, 180, 8.75468434788e-06},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; exp(-1.822413288) = 0.1616352075; LS = 0.3472963553
          {60, 20, 150, 0.00476156621107},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; exp(-1.046736) = 0.351081812; LS = 0.5662371657
          {0, 40, 0, 0.0168624369761},
      });
}

// I/F = μ₀/(μ₀ + μ)·[C₀e^{−C₁g} + A₀ + A₁g + … + A₄g⁴] with the Bennu defaults.
TEST(RoloModel, HandValuesBennuDefaults) {
  ExpectHandValues(
      *Make("rolo", {}),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; bracket = 0.01717071376; LS = 0.6339745962
          {30, 60, 90, 0.0108857963241},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; bracket = 0.01509677303; LS = 0.002011278211
          {89.9, 30, 45, 3.03638106543e-05},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; bracket = 0.01558470733; LS = 0.9977268148
          {40, 89.9, 120, 0.0155492804026},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; bracket = 0.08946; LS = 0.5
          {35, 35, 0, 0.04473},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; bracket = 0.3748961724; LS = 0.5
          {89.5, 89.5, 180, 0.187448086176},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; bracket = 0.3748961724; LS = 0.1000036555
          {89.9, 89.1, 180, 0.0374909876676},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; bracket = 0.01207688153; LS = 0.3472963553
          {60, 20, 150, 0.00419425693855},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; bracket = 0.03038834347; LS = 0.5662371657
          {0, 40, 0, 0.0172070094767},
      });
}

// I/F = π·0.0136·exp(βg + γg² + δg³)·D, D = cos(g/2)cos[π/(π−g)(γ−g/2)](cos β)^{g/(π−g)}/cos γ.
TEST(AkimovModel, HandValuesBennu) {
  ExpectHandValues(*BennuAkimov(),
                   {
                       // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
                       //   μ₀ = 0.8660254038, μ = 0.5; β = -28.7105148°, γ = 55.24365756°; D
                       //   = 1.117981525; exp(-1.427993611) = 0.2397895511
                       {30, 60, 90, 0.0114539072622},
                       // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
                       //   μ₀ = 0.001745328366, μ = 0.8660254038; β = -22.22194366°, γ =
                       //   -20.68936499°; D = 0.002568143939; exp(-1.519394185) = 0.218844426
                       {89.9, 30, 45, 2.40128457916e-05},
                       // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
                       //   μ₀ = 0.7660444431, μ = 0.001745328366; β = -35.98525052°, γ
                       //   = 89.87641628°; D = 1.06563469; exp(-2.536350825) = 0.07915472282
                       {40, 89.9, 120, 0.00360391021829},
                       // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
                       //   μ₀ = 0.8191520443, μ = 0.8191520443; D = 1 (its g → 0 limit); exp(0) = 1
                       {35, 35, 0, 0.0427256600888},
                       // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
                       //   μ₀ = 0.008726535498, μ = 0.008726535498; β = -4.020176234e-13°, γ
                       //   = 89.5°; D = 1; exp(-7.243470922) = 0.0007148263428
                       {89.5, 89.5, 180, 3.05414273442e-05},
                       // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
                       //   μ₀ = 0.001745328366, μ = 0.01570731731; β = -4.019980284e-13°, γ
                       //   = 89.1°; D = 0.171680989; exp(-7.243470922) = 0.0007148263428
                       {89.9, 89.1, 180, 5.24338245266e-06},
                       // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
                       //   μ₀ = 0.5, μ = 0.9396926208; β = -8.71900218°, γ = 18.06986832°; D =
                       //   0.6524603998; exp(-1.689953324) = 0.1845281369
                       {60, 20, 150, 0.00514405419858},
                       // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
                       //   μ₀ = 1, μ = 0.7660444431; β = 0°, γ = 40°; D = 1.10520193;
                       //   exp(-0.989472) = 0.3717729353
                       {0, 40, 0, 0.0175552971911},
                   });
}

// The lunar exponent η = 0.34 in (cos β)^{ηg/(π−g)}, flat phase function, A = 0.1.
TEST(AkimovModel, HandValuesLunarExponent) {
  ExpectHandValues(*Make("akimov", {{"albedo", 0.1}, {"eta", 0.34}}),
                   {
                       // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
                       //   μ₀ = 0.8660254038, μ = 0.5; β = -28.7105148°, γ = 55.24365756°; D
                       //   = 1.173146496; exp(0) = 1
                       {30, 60, 90, 0.368554841273},
                       // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
                       //   μ₀ = 0.001745328366, μ = 0.8660254038; β = -22.22194366°, γ =
                       //   -20.68936499°; D = 0.002651161885; exp(0) = 1
                       {89.9, 30, 45, 0.000832887070296},
                       // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
                       //   μ₀ = 0.7660444431, μ = 0.001745328366; β = -35.98525052°, γ
                       //   = 89.87641628°; D = 1.318460915; exp(0) = 1
                       {40, 89.9, 120, 0.414206712423},
                       // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
                       //   μ₀ = 0.8191520443, μ = 0.8191520443; D = 1 (its g → 0 limit); exp(0) = 1
                       {35, 35, 0, 0.314159265359},
                       // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
                       //   μ₀ = 0.008726535498, μ = 0.008726535498; β = -4.020176234e-13°, γ
                       //   = 89.5°; D = 1; exp(0) = 1
                       {89.5, 89.5, 180, 0.314159265359},
                       // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
                       //   μ₀ = 0.001745328366, μ = 0.01570731731; β = -4.019980284e-13°, γ
                       //   = 89.1°; D = 0.171680989; exp(0) = 1
                       {89.9, 89.1, 180, 0.053935173388},
                       // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
                       //   μ₀ = 0.5, μ = 0.9396926208; β = -8.71900218°, γ = 18.06986832°; D =
                       //   0.6562717338; exp(0) = 1
                       {60, 20, 150, 0.206173845779},
                       // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
                       //   μ₀ = 1, μ = 0.7660444431; β = 0°, γ = 40°; D = 1.10520193; exp(0) = 1
                       {0, 40, 0, 0.347209426289},
                   });
}

// I/F = π·0.02·10^{−0.4·0.04·g}·D (default β = 0.04 mag/deg, η = 1).
TEST(LinearAkimovModel, HandValuesDefaultSlope) {
  ExpectHandValues(*Make("linear_akimov", {{"albedo", 0.02}}),
                   {
                       // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
                       //   μ₀ = 0.8660254038, μ = 0.5; β = -28.7105148°, γ = 55.24365756°;
                       //   D = 1.117981525; 10^(-0.4·0.04·g) = 0.09344208069
                       {30, 60, 90, 0.00656382502582},
                       // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
                       //   μ₀ = 0.001745328366, μ = 0.8660254038;
                       //   β = -22.22194366°, γ = -20.68936499°; D = 0.002568143939;
                       //   10^(-0.4·0.04·g) = 0.07811927669
                       {89.9, 30, 45, 1.2605423559e-05},
                       // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
                       //   μ₀ = 0.7660444431, μ = 0.001745328366;
                       //   β = -35.98525052°, γ = 89.87641628°; D = 1.06563469;
                       //   10^(-0.4·0.04·g) = 0.01825318725
                       {40, 89.9, 120, 0.00122215679591},
                       // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
                       //   μ₀ = 0.8191520443, μ = 0.8191520443; g = 0; D = 1; 10^(-0.4·0.04·g) = 1
                       {35, 35, 0, 0.0628318530718},
                       // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
                       //   μ₀ = 0.008726535498, μ = 0.008726535498;
                       //   β = -4.020176234e-13°, γ = 89.5°; D = 1;
                       //   10^(-0.4·0.04·g) = 0.001367728826
                       {89.5, 89.5, 180, 8.59369366119e-05},
                       // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
                       //   μ₀ = 0.001745328366, μ = 0.01570731731; β = -4.019980284e-13°, γ
                       //   = 89.1°; D = 0.171680989; 10^(-0.4·0.04·g) = 0.001367728826
                       {89.9, 89.1, 180, 1.47537382712e-05},
                       // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
                       //   μ₀ = 0.5, μ = 0.9396926208; β = -8.71900218°, γ = 18.06986832°;
                       //   D = 0.6524603998; 10^(-0.4·0.04·g) = 0.05715868867
                       {60, 20, 150, 0.0023432373594},
                       // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
                       //   μ₀ = 1, μ = 0.7660444431; β = 0°, γ = 40°; D = 1.10520193;
                       //   10^(-0.4·0.04·g) = 0.2290867653
                       {0, 40, 0, 0.0159082168684},
                   });
}

// I/F = 0.1·exp(−0.01g + 1e-5g²)·[2Lμ₀/(μ₀ + μ) + (1 − L)μ₀], McEwen L(g) clamped to [0, 1].
TEST(LunarLambertModel, HandValuesMcEwen) {
  ExpectHandValues(
      *Make("lunar_lambert", {{"albedo", 0.1}, {"beta", -0.01}, {"gamma", 1e-5}}),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; L = 0.390462797; f = exp(-0.6020131738) = 0.5477078942
          {30, 60, 90, 0.056028419339},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; L = 0.3602280758;
          //   f = exp(-0.644136102) = 0.5251159929
          {89.9, 30, 45, 0.000134726376672},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; L = -0.08046609363 → 0;
          //   f = exp(-0.9685795926) = 0.379621873
          {40, 89.9, 120, 0.0290807226333},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; L = 1; f = exp(0) = 1
          {35, 35, 0, 0.1},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; L = -3.02067294 → 0;
          //   f = exp(-1.46959) = 0.230019774
          {89.5, 89.5, 180, 0.000200727572282},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; L = -3.02067294 → 0;
          //   f = exp(-1.46959) = 0.230019774
          {89.9, 89.1, 180, 4.01460036216e-05},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; L = 0.2999801418; f = exp(-0.7164781006) = 0.4884695707
          {60, 20, 150, 0.0272748683152},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; L = 0.53376; f = exp(-0.384) = 0.6811314272
          {0, 40, 0, 0.0729293889247},
      });
}

// I/F = π·0.0139·10^{−0.4(βg + γg² + δg³)}·μ₀^k μ^{k−1}, k = 0.53 + 2.1e-3·g.
TEST(MinnaertModel, HandValuesBennu) {
  ExpectHandValues(*BennuMinnaert(),
                   {
                       // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
                       //   μ₀ = 0.8660254038, μ = 0.5; k = 0.6651162968; 10^(-0.4·1.565218908) =
                       //   0.2365442725; μ₀^k μ^(k−1) = 1.146200635
                       {30, 60, 90, 0.0118396197504},
                       // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
                       //   μ₀ = 0.001745328366, μ = 0.8660254038; k = 0.6753254845;
                       //   10^(-0.4·1.657652082) = 0.2172396863; μ₀^k μ^(k−1) = 0.01437644675
                       {89.9, 30, 45, 0.000136381480302},
                       // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
                       //   μ₀ = 0.7660444431, μ = 0.001745328366; k = 0.7581992944;
                       //   10^(-0.4·2.649466051) = 0.08713920225; μ₀^k μ^(k−1) = 3.794525633
                       {40, 89.9, 120, 0.0144389543585},
                       // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
                       //   μ₀ = 0.8191520443, μ = 0.8191520443; k = 0.53; 10^(-0.4·0) = 1;
                       //   μ₀^k μ^(k−1) = 0.9881022112
                       {35, 35, 0, 0.0431485836025},
                       // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
                       //   μ₀ = 0.008726535498, μ = 0.008726535498; k = 0.9059;
                       //   10^(-0.4·7.233722403) = 0.001277941692; μ₀^k μ^(k−1) = 0.02129979491
                       {89.5, 89.5, 180, 1.18864216884e-06},
                       // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
                       //   μ₀ = 0.001745328366, μ = 0.01570731731; k = 0.9059;
                       //   10^(-0.4·7.233722403) = 0.001277941692; μ₀^k μ^(k−1) = 0.004689897032
                       {89.9, 89.1, 180, 2.61721270267e-07},
                       // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
                       //   μ₀ = 0.5, μ = 0.9396926208; k = 0.6931329538; 10^(-0.4·1.827567235) =
                       //   0.1857689412; μ₀^k μ^(k−1) = 0.6304286661
                       {60, 20, 150, 0.00511415317371},
                       // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
                       //   μ₀ = 1, μ = 0.7660444431; k = 0.614; 10^(-0.4·1.104048) = 0.3617268946;
                       //   μ₀^k μ^(k−1) = 1.108352663
                       {0, 40, 0, 0.0175074720569},
                   });
}

// Itokawa (Tatsumi et al. 2018 via photometry.md): one-term HG, shadow hiding, roughness.
TEST(HapkeModel, HandValuesItokawa) {
  ExpectHandValues(
      *Make("hapke", HapkeItokawa()),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; ψ = 90°; p = 1.190036788; B_S = 0.02682936077; B_C = 0;
          //   K = 1; μ₀ₑ = 0.5992217609; μₑ = 0.5256416346; H·H = 1.144864952·1.136759703;
          //   S = 0.9915744498
          {30, 60, 90, 0.0784570523887},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; ψ = 45°; p = 1.084394437; B_S = 0.02454168441;
          //   B_C = 0; K = 1; μ₀ₑ = 0.4234907882; μₑ = 0.7470610671; H·H = 1.123590921·1.158541668;
          //   S = 0.003636766012
          {89.9, 30, 45, 0.000181231525281},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; ψ = 120°; p = 0.5783847324; B_S =
          //   0.0123611094; B_C = 0; K = 1; μ₀ₑ = 0.4322178602; μₑ = 0.3983745798; H·H
          //   = 1.124818594·1.119935195; S = 0.897451231
          {40, 89.9, 120, 0.0384874883548},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; ψ = 0°; p = 3.041615765; B_S = 0.73; B_C = 0;
          //   K = 1; μ₀ₑ = 0.583478015; μₑ = 0.583478015; H·H = 1.143213761·1.143213761; S = 1
          {35, 35, 0, 0.271485482627},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; ψ = 180°; p = 0.3709267248;
          //   B_S = 0.0001528627074; B_C = 0; K = 1; μ₀ₑ = 0.005985960835; μₑ = 0.005985960835;
          //   H·H = 1.006299063·1.006299063; S = 0.0002103603808
          {89.5, 89.5, 180, 3.93406201335e-06},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; ψ = 180°; p = 0.3709267248;
          //   B_S = 0.0001528627074; B_C = 0; K = 1; μ₀ₑ = 0.006022470388; μₑ = 0.005949747467;
          //   H·H = 1.006330493·1.006267846; S = 4.181774701e-05
          {89.9, 89.1, 180, 7.8680694421e-07},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; ψ = 150°; p = 0.9281807748; B_S = 0.02112868013; B_C = 0;
          //   K = 1; μ₀ₑ = 0.5296539597; μₑ = 0.5807485536; H·H = 1.137228442·1.142923126;
          //   S = 0.5894136312
          {60, 20, 150, 0.0341976977407},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; ψ = 0°; p = 1.920459686; B_S = 0.04515810352; B_C = 0;
          //   K = 1; μ₀ₑ = 0.6859492907; μₑ = 0.5689300524; H·H = 1.153255946·1.141649362; S = 1
          {0, 40, 0, 0.123849145623},
      });
}

// Every term at once: two-term HG, both opposition effects, porosity, roughness.
TEST(HapkeModel, HandValuesAllTerms) {
  ExpectHandValues(
      *Make("hapke",
            {{"w", 0.57},
             {"b", 0.35},
             {"c", 0.56},
             {"theta_bar_deg", 40.0},
             {"bs0", 0.98},
             {"hs", 0.05},
             {"bc0", 0.5},
             {"hc", 0.03},
             {"phi", 0.4}}),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; ψ = 90°; p = 0.8893482437; B_S = 0.07216325532;
          //   B_C = 0.0005427814037; K = 1.627373629; μ₀ₑ = 0.5079307668; μₑ = 0.5219697917;
          //   H·H = 1.173914718·1.176654015; S = 0.9159589334
          {30, 60, 90, 0.139908814633},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; ψ = 45°; p = 0.8419567902; B_S = 0.0662262907;
          //   B_C = 0.0004530432835; K = 1.627373629; μ₀ₑ = 0.4832673421; μₑ = 0.6698777457;
          //   H·H = 1.168978534·1.202808013; S = 0.002768850994
          {89.9, 30, 45, 0.000350997465872},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; ψ = 120°; p = 0.7678582012;
          //   B_S = 0.03394883469; B_C = 0.0001134518309; K = 1.627373629; μ₀ₑ = 0.3840833234;
          //   μₑ = 0.3884806251; H·H = 1.147332382·1.148359835; S = 0.6768304643
          {40, 89.9, 120, 0.086740637514},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; ψ = 0°; p = 1.94627641; B_S = 0.98; B_C = 0.5;
          //   K = 1.627373629; μ₀ₑ = 0.5213411237; μₑ = 0.5213411237; H·H
          //   = 1.176532411·1.176532411; S = 1
          {35, 35, 0, 0.737071429881},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; ψ = 180°; p = 1.605128353;
          //   B_S = 0.0004274300155; B_C = 1.713111479e-08; K = 1.627373629; μ₀ₑ = 0.004869192129;
          //   μₑ = 0.004869192129; H·H = 1.005335213·1.005335213; S = 0.0001073461659
          {89.5, 89.5, 180, 2.01204632685e-05},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; ψ = 180°; p = 1.605128353;
          //   B_S = 0.0004274300155; B_C = 1.713111479e-08; K = 1.627373629; μ₀ₑ = 0.004890570304;
          //   μₑ = 0.004848053868; H·H = 1.005354958·1.005315673; S = 2.137670312e-05
          {89.9, 89.1, 180, 4.02424224814e-06},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; ψ = 150°; p = 0.781050234; B_S = 0.05729622669;
          //   B_C = 0.0003345671762; K = 1.627373629; μ₀ₑ = 0.5477868672; μₑ = 0.4329178906;
          //   H·H = 1.181564582·1.15837362; S = 0.4271279774
          {60, 20, 150, 0.0661093668319},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; ψ = 0°; p = 1.27541911; B_S = 0.1183659982;
          //   B_C = 0.001569108811; K = 1.627373629; μ₀ₑ = 0.5579753993; μₑ = 0.5267101729;
          //   H·H = 1.183458984·1.177567804; S = 1
          {0, 40, 0, 0.217451749816},
      });
}

// Smooth surface (θ̄ = 0: S = 1, μ₀ₑ = μ₀, μₑ = μ), no opposition effects.
TEST(HapkeModel, HandValuesSmooth) {
  ExpectHandValues(
      *Make("hapke", {{"w", 0.6}, {"b", -0.2}}),
      {
          // i = 30°, e = 60°, ψ = 90° (generic): g = 64.34109373°
          //   μ₀ = 0.8660254038, μ = 0.5; p = 1.189588337; B_S = 0; B_C = 0; K = 1;
          //   μ₀ₑ = 0.8660254038; μₑ = 0.5; H·H = 1.313467198·1.242596795; S = 1
          {30, 60, 90, 0.173236582531},
          // i = 89.9°, e = 30°, ψ = 45° (grazing incidence): g = 69.20261166°
          //   μ₀ = 0.001745328366, μ = 0.8660254038; p = 1.128172219; B_S = 0; B_C = 0;
          //   K = 1; μ₀ₑ = 0.001745328366; μₑ = 0.8660254038; H·H = 1.003572064·1.313467198; S = 1
          {89.9, 30, 45, 0.000436346166193},
          // i = 40°, e = 89.9°, ψ = 120° (grazing emission): g = 108.6663307°
          //   μ₀ = 0.7660444431, μ = 0.001745328366; p = 0.7604915713; B_S = 0; B_C = 0;
          //   K = 1; μ₀ₑ = 0.7660444431; μₑ = 0.001745328366; H·H = 1.297393258·1.003572064; S = 1
          {40, 89.9, 120, 0.159015584634},
          // i = 35°, e = 35°, ψ = 0° (opposition, g = 0): g = 0°
          //   μ₀ = 0.8191520443, μ = 0.8191520443; p = 1.875; B_S = 0; B_C = 0; K = 1;
          //   μ₀ₑ = 0.8191520443; μₑ = 0.8191520443; H·H = 1.306174506·1.306174506; S = 1
          {35, 35, 0, 0.193581887953},
          // i = 89.5°, e = 89.5°, ψ = 180° (g = 179°, symmetric): g = 179°
          //   μ₀ = 0.008726535498, μ = 0.008726535498; p = 0.5555908132; B_S = 0; B_C =
          //   0; K = 1; μ₀ₑ = 0.008726535498; μₑ = 0.008726535498; H·H = 1.013752057·1.013752057;
          //   S = 1
          {89.5, 89.5, 180, 0.0437463034792},
          // i = 89.9°, e = 89.1°, ψ = 180° (g = 179°, e < i): g = 179°
          //   μ₀ = 0.001745328366, μ = 0.01570731731; p = 0.5555908132; B_S = 0; B_C = 0;
          //   K = 1; μ₀ₑ = 0.001745328366; μₑ = 0.01570731731; H·H = 1.003572064·1.022107237; S = 1
          {89.9, 89.1, 180, 0.00872055500539},
          // i = 60°, e = 20°, ψ = 150° (e < i, wide azimuth): g = 77.68235896°
          //   μ₀ = 0.5, μ = 0.9396926208; p = 1.02918397; B_S = 0; B_C = 0; K = 1;
          //   μ₀ₑ = 0.5; μₑ = 0.9396926208; H·H = 1.242596795·1.324150611; S = 1
          {60, 20, 150, 0.0872357708916},
          // i = 0°, e = 40°, ψ = 0° (sub-solar, ψ undefined): g = 40°
          //   μ₀ = 1, μ = 0.7660444431; p = 1.527910923; B_S = 0; B_C = 0; K = 1; μ₀ₑ =
          //   1; μₑ = 0.7660444431; H·H = 1.33226144·1.297393258; S = 1
          {0, 40, 0, 0.191646756818},
      });
}

// ---- Self-checks and identities -------------------------------------------------------------

// photometry.md: the normal albedo (g = 0, i = e = 0) reproduces the stated geometric albedo.
TEST(Photometry, NormalAlbedoMatchesBennuGeometricAlbedos) {
  EXPECT_NEAR(BennuLommelSeeliger()->RadianceFactor(1, 1, 1), 0.0424, 1e-3);  // π·0.0270/2
  EXPECT_NEAR(Make("rolo", {})->RadianceFactor(1, 1, 1), 0.0447, 1e-3);       // (C₀ + A₀)/2
  EXPECT_NEAR(BennuAkimov()->RadianceFactor(1, 1, 1), 0.0427, 1e-3);          // π·0.0136
  EXPECT_NEAR(BennuMinnaert()->RadianceFactor(1, 1, 1), 0.0437, 1e-3);        // π·0.0139
  // The exact values of those expressions.
  EXPECT_DOUBLE_EQ(BennuLommelSeeliger()->RadianceFactor(1, 1, 1), kPi * 0.0270 / 2);
  EXPECT_DOUBLE_EQ(Make("rolo", {})->RadianceFactor(1, 1, 1), (0.0101 + 0.07936) / 2);
  EXPECT_DOUBLE_EQ(BennuAkimov()->RadianceFactor(1, 1, 1), kPi * 0.0136);
  EXPECT_DOUBLE_EQ(BennuMinnaert()->RadianceFactor(1, 1, 1), kPi * 0.0139);
}

// With l₁ = l₂ = l₃ = 0, L = 1: lunar-Lambert is Lommel–Seeliger with π·A_LS = 2A.
TEST(LunarLambertModel, UnitLimbWeightIsDoubledLommelSeeliger) {
  const auto lunar = Make("lunar_lambert", {{"albedo", 0.2}, {"l1", 0}, {"l2", 0}, {"l3", 0}});
  const auto lommel = Make("lommel_seeliger", {{"albedo", 2 * 0.2 / kPi}});
  for (const auto& [i, e, psi] : std::vector<std::array<double, 3>>{
           {30, 60, 90}, {89.9, 10, 45}, {5, 89.9, 170}, {45, 45, 0}, {89.5, 89.5, 180}}) {
    const Geometry geo = FromAngles(i, e, psi);
    EXPECT_NEAR(lunar->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                lommel->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                1e-15);
  }
}

// L = 1 − g (per degree) is ≤ 0 from g = 1°, clamped to 0: pure Lambert.
TEST(LunarLambertModel, ClampedZeroLimbWeightIsLambert) {
  const auto lunar = Make("lunar_lambert", {{"albedo", 0.2}, {"l1", -1}, {"l2", 0}, {"l3", 0}});
  const auto lambert = Make("lambert", {{"albedo", 0.2}});
  for (const auto& [i, e, psi] : std::vector<std::array<double, 3>>{
           {30, 60, 90}, {89.9, 10, 45}, {5, 89.9, 170}, {45, 40, 20}, {89.5, 89.5, 180}}) {
    const Geometry geo = FromAngles(i, e, psi);
    EXPECT_NEAR(lunar->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                lambert->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                1e-15);
  }
}

TEST(MinnaertModel, UnitExponentIsLambert) {
  const auto minnaert = Make("minnaert", {{"albedo", 0.1}, {"k0", 1.0}, {"b", 0.0}});
  const auto lambert = Make("lambert", {{"albedo", kPi * 0.1}});
  for (const auto& [i, e, psi] : std::vector<std::array<double, 3>>{
           {30, 60, 90}, {89.9, 10, 45}, {5, 89.9, 170}, {45, 45, 0}, {89.5, 89.5, 180}}) {
    const Geometry geo = FromAngles(i, e, psi);
    EXPECT_NEAR(minnaert->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                lambert->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
                1e-15);
  }
}

// For k < 1, μ^{k−1} uses max(μ, 1e-3): finite at the limb, continuous where the floor starts.
TEST(MinnaertModel, LimbFloor) {
  const auto minnaert = Make("minnaert", {{"albedo", 0.1}, {"k0", 0.5}});
  const double at_floor = kPi * 0.1 * std::sqrt(0.5) / std::sqrt(kMinnaertLimbMu);
  EXPECT_NEAR(minnaert->RadianceFactor(0.5, 1e-3, 0.0), at_floor, 1e-12);
  EXPECT_NEAR(minnaert->RadianceFactor(0.5, 1e-9, 0.0), at_floor, 1e-12);
  EXPECT_NEAR(minnaert->RadianceFactor(0.5, 4e-3, 0.0), at_floor / 2, 1e-12);
}

TEST(AkimovDisk, OppositionLimbAndTerminator) {
  // g = 0: D = 1 wherever the point is.
  EXPECT_DOUBLE_EQ(AkimovDisk(0.3, 0.3, 0.0, 1.0), 1.0);
  // On the photometric equator (β = 0) at the limb (γ = π/2): D → cos(g/2)·π/(π − g); the limb
  // point has μ = 0 and μ₀ = cos(g − π/2) = sin g. Approach it with μ = 1e-12.
  const double g = 60 * kRadPerDeg;
  EXPECT_NEAR(AkimovDisk(std::sin(g), 1e-12, g, 1.0), std::cos(g / 2) * kPi / (kPi - g), 1e-9);
  EXPECT_NEAR(AkimovDisk(std::sin(g), 0.0, g, 1.0), std::cos(g / 2) * kPi / (kPi - g), 1e-12);
  // Terminator (γ = g − π/2): μ₀ = 0, D = 0.
  EXPECT_NEAR(AkimovDisk(0.0, std::sin(g), g, 1.0), 0.0, 1e-15);
  // The centre line γ = g/2, β = 0 (μ = μ₀ = cos(g/2)): D = 1 for every g.
  for (double phase_deg : {10.0, 90.0, 179.0}) {
    const double phase = phase_deg * kRadPerDeg;
    EXPECT_NEAR(AkimovDisk(std::cos(phase / 2), std::cos(phase / 2), phase, 1.0), 1.0, 1e-9);
  }
}

// An impossible triple (i = 0 and e = 60° need g = 60°) is evaluated at the nearest possible g.
TEST(Photometry, ImpossiblePhaseIsClampedToTheGeometry) {
  const auto model = BennuLommelSeeliger();
  const double mu = 0.5;
  const double possible = model->RadianceFactor(1.0, mu, std::cos(60 * kRadPerDeg));
  EXPECT_DOUBLE_EQ(model->RadianceFactor(1.0, mu, 1.0), possible);   // asks g = 0
  EXPECT_DOUBLE_EQ(model->RadianceFactor(1.0, mu, -1.0), possible);  // asks g = 180°
  EXPECT_EQ(model->RadianceFactor(0.0, mu, 0.5), 0.0);
  EXPECT_EQ(model->RadianceFactor(0.5, -0.1, 0.5), 0.0);
}

// ---- Hapke ----------------------------------------------------------------------------------

// Chandrasekhar's H for isotropic scattering, solved from
// 1/H(x) = √(1 − w) + (w/2)∫₀¹ x'H(x')/(x + x') dx' by fixed-point iteration on a midpoint rule.
class ChandrasekharH {
 public:
  explicit ChandrasekharH(double w) : w_(w), h_(kNodes, 1.0) {
    for (int iteration = 0; iteration < 10000; ++iteration) {
      std::vector<double> next(kNodes);
      double change = 0.0;
      for (int j = 0; j < kNodes; ++j) {
        next[j] = (*this)(Node(j));
        change = std::max(change, std::abs(next[j] - h_[j]));
      }
      h_.swap(next);
      if (change < 1e-13) break;
    }
  }
  double operator()(double x) const {
    double integral = 0.0;
    for (int k = 0; k < kNodes; ++k) integral += Node(k) * h_[k] / (x + Node(k)) / kNodes;
    return 1.0 / (std::sqrt(1.0 - w_) + 0.5 * w_ * integral);
  }

 private:
  static constexpr int kNodes = 400;
  static double Node(int k) { return (k + 0.5) / kNodes; }
  double w_;
  std::vector<double> h_;
};

// Hapke 2002 states the approximation is within 1 % of the exact H.
TEST(HapkeH, WithinOnePercentOfChandrasekhar) {
  for (double w : {0.1, 0.5, 0.9, 0.99}) {
    const ChandrasekharH exact(w);
    for (double x : {0.01, 0.1, 0.3, 0.5, 0.8, 1.0}) {
      EXPECT_NEAR(HapkeH(x, w), exact(x), 0.01 * exact(x)) << "w = " << w << ", x = " << x;
    }
  }
  // The textbook value for conservative scattering, H(1) = 2.9078 (Chandrasekhar 1960).
  EXPECT_NEAR(HapkeH(1.0, 1.0), 2.9078, 0.01 * 2.9078);
  EXPECT_EQ(HapkeH(0.0, 0.5), 1.0);
}

// θ̄ = 0, B = 0, K = 1, b = 0: r = (w/4π)·μ₀/(μ₀ + μ)·H(μ₀)H(μ), so I/F = (w/4)·…
TEST(HapkeModel, SmoothIsotropicIsLommelSeeligerTimesH) {
  const auto model = Make("hapke", {{"w", 0.5}});
  const Geometry geo = FromAngles(30, 50, 70);
  const double value = model->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase);
  // By hand (Hapke 2002 H): r₀ = (1 − √0.5)/(1 + √0.5) = 0.171572875254;
  // H(0.866025403784) = 1/(1 − 0.5·0.866025·(0.171573 + (1 − 2·0.171573·0.866025)/2·0.767652))
  //                   = 1.23625307006;
  // H(0.642787609687) = 1.20870879576 (ln((1 + x)/x) = 0.938335481718);
  // I/F = 0.125·0.866025/(0.866025 + 0.642788)·1.236253·1.208709 = 0.107209751436.
  EXPECT_NEAR(value, 0.107209751436, 1e-11);
  // Against the exact H: the two 1 % errors of Hapke 2002 at most.
  const ChandrasekharH exact(0.5);
  const double with_exact_h =
      0.5 / 4 * geo.mu0 / (geo.mu0 + geo.mu) * exact(geo.mu0) * exact(geo.mu);
  EXPECT_NEAR(value, with_exact_h, 0.02 * with_exact_h);
}

TEST(HapkeModel, RoughnessVanishesAsThetaBarGoesToZero) {
  const std::map<std::string, double> smooth = {{"w", 0.39}, {"b", -0.337}};
  const auto flat = Make("hapke", smooth);
  for (const auto& [i, e, psi] : std::vector<std::array<double, 3>>{
           {30, 60, 90}, {60, 20, 150}, {89.9, 89.1, 180}, {0, 40, 0}}) {
    const Geometry geo = FromAngles(i, e, psi);
    const double reference = flat->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase);
    double previous_deviation = std::numeric_limits<double>::infinity();
    for (double theta_bar_deg : {1.0, 0.1, 0.01, 0.001}) {
      auto rough_parameters = smooth;
      rough_parameters["theta_bar_deg"] = theta_bar_deg;
      const auto rough = Make("hapke", rough_parameters);
      const double deviation =
          std::abs(rough->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase) / reference - 1.0);
      EXPECT_LE(deviation, previous_deviation) << "θ̄ = " << theta_bar_deg << "°";
      previous_deviation = deviation;
    }
    EXPECT_LT(previous_deviation, 1e-9) << "i = " << i << "°, e = " << e << "°";
  }
}

// At g = 0, B_S = B_S0 and B_C = B_C0. Shadow hiding multiplies the single-scattering term only:
// the ratio to the model without it is [p(1 + B_S0) + M]/[p + M], M = H(μ₀)H(μ) − 1, which tends
// to 1 + B_S0 as multiple scattering vanishes. Coherent backscatter multiplies everything.
TEST(HapkeModel, OppositionSurgeRatiosAtZeroPhase) {
  const Geometry geo = FromAngles(30, 30, 0);
  auto ratio = [&](std::map<std::string, double> surge, std::map<std::string, double> plain) {
    return Make("hapke", surge)->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase) /
           Make("hapke", plain)->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase);
  };
  // Bennu, smooth: p = HG(−0.32) at cos g = 1 = (1 − 0.32²)/(1 − 0.32)³.
  const double w = 0.031;
  const double p = (1 - 0.32 * 0.32) / std::pow(1 - 0.32, 3);
  const double m = HapkeH(geo.mu0, w) * HapkeH(geo.mu, w) - 1.0;
  EXPECT_NEAR(ratio({{"w", w}, {"b", -0.32}, {"bs0", 3.9}, {"hs", 0.11}},
                    {{"w", w}, {"b", -0.32}, {"hs", 0.11}}),
              (p * (1 + 3.9) + m) / (p + m),
              1e-12);
  // Negligible multiple scattering, rough surface: 1 + B_S0.
  EXPECT_NEAR(ratio({{"w", 1e-7}, {"b", -0.32}, {"theta_bar_deg", 20}, {"bs0", 3.9}},
                    {{"w", 1e-7}, {"b", -0.32}, {"theta_bar_deg", 20}}),
              1 + 3.9,
              1e-6);
  // Coherent backscatter with bs0 = 0: exactly 1 + B_C0.
  EXPECT_NEAR(ratio({{"w", 0.5}, {"theta_bar_deg", 20}, {"bc0", 0.6}, {"hc", 0.02}},
                    {{"w", 0.5}, {"theta_bar_deg", 20}, {"hc", 0.02}}),
              1.6,
              1e-12);
}

// ---- Robustness -----------------------------------------------------------------------------

struct NamedModel {
  std::string label;
  std::unique_ptr<ReflectanceModel> model;
};

std::vector<NamedModel> DefaultAndTypicalModels() {
  std::vector<NamedModel> models;
  auto add = [&](const std::string& label,
                 const std::string& name,
                 const std::map<std::string, double>& parameters) {
    models.push_back({label, Make(name, parameters)});
  };
  add("lambert", "lambert", {{"albedo", 0.3}});
  add("lommel_seeliger default", "lommel_seeliger", {{"albedo", 0.1}});
  models.push_back({"lommel_seeliger Bennu", BennuLommelSeeliger()});
  add("rolo default (Bennu)", "rolo", {});
  add("rolo steep", "rolo", {{"a0", 0.05}, {"a1", -1e-3}, {"a2", 0}, {"a3", 0}, {"a4", 0}});
  add("akimov default", "akimov", {{"albedo", 0.1}});
  models.push_back({"akimov Bennu", BennuAkimov()});
  add("akimov lunar eta", "akimov", {{"albedo", 0.1}, {"eta", 0.34}});
  add("linear_akimov default", "linear_akimov", {{"albedo", 0.02}});
  add("lunar_lambert default", "lunar_lambert", {{"albedo", 0.1}});
  add("lunar_lambert phase", "lunar_lambert", {{"albedo", 0.1}, {"beta", -0.01}, {"gamma", 1e-5}});
  add("minnaert default", "minnaert", {{"albedo", 0.1}});
  models.push_back({"minnaert Bennu", BennuMinnaert()});
  add("minnaert k0 = 0", "minnaert", {{"albedo", 0.1}, {"k0", 0.0}, {"b", -0.01}});
  add("hapke default", "hapke", {{"w", 0.5}});
  add("hapke Bennu", "hapke", HapkeBennu());
  add("hapke 67P", "hapke", Hapke67P());
  add("hapke 67P alt", "hapke", {{"w", 0.052}, {"b", -0.42}, {"theta_bar_deg", 19.0}});
  add("hapke Itokawa", "hapke", HapkeItokawa());
  add("hapke Didymos proxy", "hapke", HapkeDidymosProxy());
  add("hapke extreme",
      "hapke",
      {{"w", 1.0},
       {"b", 0.99},
       {"c", 0.5},
       {"theta_bar_deg", 60},
       {"bs0", 10},
       {"hs", 1e-4},
       {"bc0", 1},
       {"hc", 1e-4},
       {"phi", 0.75}});
  return models;
}

// μ₀, μ ∈ [0, 1] and cos g ∈ [−1, 1] on a 60-point grid with the endpoints, plus values next to 0
// and ±1; most triples are impossible geometries.
std::vector<double> GridValues(double lo, double hi) {
  std::vector<double> values;
  for (int k = 0; k < 60; ++k) values.push_back(lo + (hi - lo) * k / 59.0);
  for (double tiny : {1e-300, 1e-12, 1e-6}) {
    values.push_back(lo + tiny);
    values.push_back(hi - (tiny < 1e-16 ? 1e-16 : tiny));
  }
  return values;
}

TEST(Photometry, FiniteAndNonNegativeOnDenseGrid) {
  const std::vector<double> cosines = GridValues(0.0, 1.0);
  const std::vector<double> cos_phases = GridValues(-1.0, 1.0);
  for (const NamedModel& m : DefaultAndTypicalModels()) {
    int bad = 0;
    for (double mu0 : cosines) {
      for (double mu : cosines) {
        for (double cos_phase : cos_phases) {
          const double value = m.model->RadianceFactor(mu0, mu, cos_phase);
          if (!(std::isfinite(value) && value >= 0.0) && bad++ < 5) {
            ADD_FAILURE() << m.label << ": I/F(" << mu0 << ", " << mu << ", " << cos_phase
                          << ") = " << value;
          }
        }
      }
    }
    EXPECT_EQ(bad, 0) << m.label;
  }
}

// ---- Factory and catalog --------------------------------------------------------------------

TEST(CreateReflectanceModel, FillsDefaults) {
  // ROLO with no parameters is Bennu; Hapke's defaults are a smooth surface without surges.
  const Geometry geo = FromAngles(30, 60, 90);
  RoloCoefficients bennu;
  EXPECT_EQ(Make("rolo", {})->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
            RoloModel(bennu).RadianceFactor(geo.mu0, geo.mu, geo.cos_phase));
  HapkeParameters smooth;
  smooth.w = 0.4;
  EXPECT_EQ(Make("hapke", {{"w", 0.4}})->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase),
            HapkeModel(smooth).RadianceFactor(geo.mu0, geo.mu, geo.cos_phase));
}

TEST(CreateReflectanceModel, RejectsBadMaterials) {
  EXPECT_THROW(Make("phong", {}), InputError);
  EXPECT_THROW(Make("hapke", {}), InputError);                                      // w is required
  EXPECT_THROW(Make("lambert", {{"albedo", 1.5}}), InputError);                     // out of range
  EXPECT_THROW(Make("hapke", {{"w", 0.3}, {"hs", 0.0}}), InputError);               // h must be > 0
  EXPECT_THROW(Make("hapke", {{"w", 0.3}, {"theta_bar", 20.0}}), InputError);       // misspelt
  EXPECT_THROW(Make("lommel_seeliger", {{"albedo", 0.1}, {"k0", 1}}), InputError);  // not its own
}

TEST(KnownReflectanceModels, EveryModelBuildsFromItsDefaults) {
  for (const auto& [name, specs] : KnownReflectanceModels()) {
    std::map<std::string, double> parameters;
    for (const ReflectanceParameterSpec& spec : specs) {
      EXPECT_LE(spec.min_value, spec.max_value) << name << "." << spec.name;
      if (spec.default_value) {
        EXPECT_GE(*spec.default_value, spec.min_value) << name << "." << spec.name;
        EXPECT_LE(*spec.default_value, spec.max_value) << name << "." << spec.name;
      } else {
        parameters[spec.name] = 0.5 * (spec.min_value + spec.max_value);
      }
    }
    std::unique_ptr<ReflectanceModel> model;
    EXPECT_NO_THROW(model = Make(name, parameters)) << name;
    if (model) {
      const Geometry geo = FromAngles(30, 40, 50);
      EXPECT_GT(model->RadianceFactor(geo.mu0, geo.mu, geo.cos_phase), 0.0) << name;
    }
  }
}

}  // namespace
}  // namespace celestim
