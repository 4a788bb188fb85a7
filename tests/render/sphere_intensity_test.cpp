// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Disk-integrated brightness of a unit sphere: the lune quadrature against the closed forms of
// Lambert and Lommel–Seeliger and against a brute-force sum over the surface, and the table
// against the quadrature.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "render/photometric_models.h"
#include "render/photometry.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;

std::unique_ptr<ReflectanceModel> Make(const std::string& model,
                                       const std::map<std::string, double>& parameters) {
  return CreateReflectanceModel(ReflectanceDesc{model, parameters});
}

const std::vector<double> kClosedFormPhasesDeg = {0, 30, 60, 90, 120, 150, 170};

// I(g) = (2A/3)·(sin g + (π − g) cos g)/π: the classical Lambert sphere (Russell 1916); at g = 0
// it is the geometric albedo 2A/3.
TEST(SphereIntensity, LambertClosedForm) {
  const double albedo = 0.3;
  const LambertModel model(albedo);
  for (double phase_deg : kClosedFormPhasesDeg) {
    const double g = phase_deg * kRadPerDeg;
    const double exact = 2 * albedo / 3 * (std::sin(g) + (kPi - g) * std::cos(g)) / kPi;
    EXPECT_NEAR(SphereIntensity(model, g), exact, 1e-5 * exact) << "g = " << phase_deg << "°";
  }
}

// I/F = π·A·μ₀/(μ₀ + μ), so r = A·μ₀/(μ₀ + μ). At g = 0 (μ₀ = μ over the visible hemisphere),
// I(0) = A∫ μ·μ/(2μ) dΩ = (A/2)∫ μ dΩ = (A/2)·π. The phase dependence is the Lommel–Seeliger
// integral phase function Φ(g) = 1 − sin(g/2) tan(g/2) ln cot(g/4), Φ(0) = 1, so
// I(g) = (π/2)·A·Φ(g).
TEST(SphereIntensity, LommelSeeligerClosedForm) {
  const double albedo = 0.05;
  const auto model = Make("lommel_seeliger", {{"albedo", albedo}});
  for (double phase_deg : kClosedFormPhasesDeg) {
    const double g = phase_deg * kRadPerDeg;
    const double phi =
        g == 0 ? 1.0 : 1 - std::sin(g / 2) * std::tan(g / 2) * std::log(1 / std::tan(g / 4));
    const double exact = 0.5 * kPi * albedo * phi;
    EXPECT_NEAR(SphereIntensity(*model, g), exact, 1e-4 * exact) << "g = " << phase_deg << "°";
  }
}

// At g = 0 the intensity of the unit sphere is the geometric albedo. For models without limb
// darkening at opposition (Lommel–Seeliger, ROLO, Akimov) it equals the normal albedo. For
// Minnaert, r·μ = A·μ^{2k} at g = 0 and ∫ μ^{2k} dΩ = 2π/(2k + 1), so I(0) = 2πA/(2k₀ + 1).
TEST(SphereIntensity, GeometricAlbedoOfBennuModels) {
  EXPECT_NEAR(
      SphereIntensity(
          *Make(
              "lommel_seeliger",
              {{"albedo", 0.0270}, {"beta", -3.395e-2}, {"gamma", 2.577e-4}, {"delta", -1.579e-6}}),
          0.0),
      kPi * 0.0270 / 2,
      1e-9);
  EXPECT_NEAR(SphereIntensity(*Make("rolo", {}), 0.0), (0.0101 + 0.07936) / 2, 1e-9);
  EXPECT_NEAR(SphereIntensity(*Make("akimov", {{"albedo", 0.0136}}), 0.0), kPi * 0.0136, 1e-9);
  const double minnaert = 2 * kPi * 0.0139 / (2 * 0.53 + 1);
  EXPECT_NEAR(SphereIntensity(*Make("minnaert", {{"albedo", 0.0139}, {"k0", 0.53}}), 0.0),
              minnaert,
              1e-5 * minnaert);
}

// Independent of the lune coordinates: a midpoint sum over the visible hemisphere in a frame with
// the observer on +z and the Sun in the x–z plane, dA = sin θ dθ dφ. The terminator crosses its
// cells, which limits it to a few 1e-6.
double SurfaceSum(const ReflectanceModel& model, double phase_rad) {
  constexpr int kTheta = 800;
  constexpr int kPhi = 1600;
  const double sun_x = std::sin(phase_rad);
  const double sun_z = std::cos(phase_rad);
  const double d_theta = 0.5 * kPi / kTheta;
  const double d_phi = 2 * kPi / kPhi;
  double sum = 0.0;
  for (int a = 0; a < kTheta; ++a) {
    const double theta = (a + 0.5) * d_theta;
    const double mu = std::cos(theta);
    for (int b = 0; b < kPhi; ++b) {
      const double phi = (b + 0.5) * d_phi;
      const double mu0 = std::sin(theta) * std::cos(phi) * sun_x + mu * sun_z;
      if (mu0 <= 0) continue;
      sum += model.RadianceFactor(mu0, mu, sun_z) / kPi * mu * std::sin(theta);
    }
  }
  return sum * d_theta * d_phi;
}

TEST(SphereIntensity, MatchesBruteForceSurfaceSum) {
  const auto hapke = Make(
      "hapke", {{"w", 0.39}, {"b", -0.337}, {"theta_bar_deg", 30.9}, {"bs0", 0.73}, {"hs", 0.024}});
  const auto akimov = Make("akimov", {{"albedo", 0.1}, {"eta", 0.34}});
  for (const ReflectanceModel* model : {hapke.get(), akimov.get()}) {
    for (double phase_deg : {0.0, 45.0, 100.0, 150.0}) {
      const double g = phase_deg * kRadPerDeg;
      const double brute = SurfaceSum(*model, g);
      EXPECT_NEAR(SphereIntensity(*model, g), brute, 2e-5 * brute) << "g = " << phase_deg << "°";
    }
  }
}

TEST(SphereIntensity, FoldsPhaseAngle) {
  const LambertModel model(0.5);
  EXPECT_DOUBLE_EQ(SphereIntensity(model, -0.7), SphereIntensity(model, 0.7));
  EXPECT_EQ(SphereIntensity(model, kPi), 0.0);
  EXPECT_EQ(SphereIntensity(model, 4.0), 0.0);
  EXPECT_GT(SphereIntensity(model, 179.9 * kRadPerDeg), 0.0);
}

// ---- Table ----------------------------------------------------------------------------------

struct TableCase {
  std::string label;
  std::string model;
  std::map<std::string, double> parameters;
};

class SphereIntensityTableTest : public ::testing::TestWithParam<TableCase> {};

// Relative 1e-4 at phase angles between the samples, densest near g = 0 where the opposition
// surges are.
TEST_P(SphereIntensityTableTest, MatchesDirectQuadrature) {
  const auto model = Make(GetParam().model, GetParam().parameters);
  const SphereIntensityTable table(*model);
  std::vector<double> phases_deg = {0.0};
  for (double g = 0.013; g < 3.0; g += 0.097) phases_deg.push_back(g);
  for (double g = 3.0; g <= 179.0; g += 1.37) phases_deg.push_back(g);
  phases_deg.push_back(179.0);
  for (double phase_deg : phases_deg) {
    const double g = phase_deg * kRadPerDeg;
    const double direct = SphereIntensity(*model, g);
    EXPECT_NEAR(table(g), direct, 1e-4 * direct) << "g = " << phase_deg << "°";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Models,
    SphereIntensityTableTest,
    ::testing::Values(
        TableCase{"Lambert", "lambert", {{"albedo", 0.3}}},
        TableCase{
            "LommelSeeligerBennu",
            "lommel_seeliger",
            {{"albedo", 0.0270}, {"beta", -3.395e-2}, {"gamma", 2.577e-4}, {"delta", -1.579e-6}}},
        TableCase{"RoloBennu", "rolo", {}},
        TableCase{"MinnaertBennu",
                  "minnaert",
                  {{"albedo", 0.0139},
                   {"beta", 3.807e-2},
                   {"gamma", -3.408e-4},
                   {"delta", 1.977e-6},
                   {"k0", 0.53},
                   {"b", 2.1e-3}}},
        TableCase{
            "HapkeItokawa",
            "hapke",
            {{"w", 0.39}, {"b", -0.337}, {"theta_bar_deg", 30.9}, {"bs0", 0.73}, {"hs", 0.024}}},
        TableCase{"HapkeNarrowCoherentBackscatter",
                  "hapke",
                  {{"w", 0.57},
                   {"b", 0.35},
                   {"c", 0.56},
                   {"theta_bar_deg", 40.0},
                   {"bs0", 0.98},
                   {"hs", 0.05},
                   {"bc0", 0.8},
                   {"hc", 0.005},
                   {"phi", 0.4}}}),
    [](const ::testing::TestParamInfo<TableCase>& info) { return info.param.label; });

TEST(SphereIntensityTable, FoldsPhaseAngle) {
  const LambertModel model(0.5);
  const SphereIntensityTable table(model);
  EXPECT_DOUBLE_EQ(table(-0.7), table(0.7));
  EXPECT_NEAR(table(0.0), 2 * 0.5 / 3, 1e-12);
  EXPECT_EQ(table(kPi), 0.0);
  EXPECT_EQ(table(4.0), 0.0);
}

// A phase curve that reaches 0 before g = π (the ROLO bracket 0.05 − 0.001g, clamped at 0 from
// g = 50°) is interpolated in I rather than log I: still accurate where it is positive, and 0
// (never negative) where it is 0.
TEST(SphereIntensityTable, PhaseCurveReachingZero) {
  const auto model =
      Make("rolo", {{"c0", 0}, {"a0", 0.05}, {"a1", -1e-3}, {"a2", 0}, {"a3", 0}, {"a4", 0}});
  const SphereIntensityTable table(*model);
  for (double phase_deg = 0.0; phase_deg <= 45.0; phase_deg += 1.1) {
    const double g = phase_deg * kRadPerDeg;
    const double direct = SphereIntensity(*model, g);
    EXPECT_NEAR(table(g), direct, 1e-4 * direct) << "g = " << phase_deg << "°";
  }
  for (double phase_deg = 52.0; phase_deg < 180.0; phase_deg += 3.3) {
    EXPECT_EQ(table(phase_deg * kRadPerDeg), 0.0) << "g = " << phase_deg << "°";
  }
  const SphereIntensityTable black(LambertModel(0.0));
  EXPECT_EQ(black(1.0), 0.0);
}

}  // namespace
}  // namespace celestim
