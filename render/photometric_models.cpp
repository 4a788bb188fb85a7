// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/photometric_models.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;

// NaN-safe clamp: std::fmax/fmin return the number when the other argument is NaN.
double ClampTo(double x, double lo, double hi) { return std::fmin(std::fmax(x, lo), hi); }

// A possible illumination and viewing geometry at a surface point.
struct Geometry {
  double mu0;        // cos i, in (0, 1]
  double mu;         // cos e, in (0, 1]
  double phase_rad;  // g, in [|i − e|, i + e]
  double cos_phase;  // cos g
  double PhaseDeg() const { return phase_rad * kDegPerRad; }
};

// The geometry the models evaluate: nullopt when the point is unlit or unseen; otherwise g is
// clamped into [|i − e|, i + e], the range in which a normal with these μ₀ and μ exists (spherical
// triangle inequality for the directions n, s, v; i, e ≤ π/2 makes i + e + g ≤ 2π automatic).
std::optional<Geometry> ConsistentGeometry(double mu0, double mu, double cos_phase) {
  if (!(mu0 > 0.0) || !(mu > 0.0)) return std::nullopt;
  Geometry geo;
  geo.mu0 = std::fmin(mu0, 1.0);
  geo.mu = std::fmin(mu, 1.0);
  geo.cos_phase = ClampTo(cos_phase, -1.0, 1.0);
  geo.phase_rad = std::acos(geo.cos_phase);
  const double incidence_rad = std::acos(geo.mu0);
  const double emission_rad = std::acos(geo.mu);
  const double min_phase_rad = std::abs(incidence_rad - emission_rad);
  const double max_phase_rad = incidence_rad + emission_rad;
  if (geo.phase_rad < min_phase_rad || geo.phase_rad > max_phase_rad) {
    geo.phase_rad = ClampTo(geo.phase_rad, min_phase_rad, max_phase_rad);
    geo.cos_phase = std::cos(geo.phase_rad);
  }
  return geo;
}

double LommelSeeligerDisk(const Geometry& geo) { return geo.mu0 / (geo.mu0 + geo.mu); }

// Henyey–Greenstein with the sign convention of photometry.md section 7 (b < 0: backscatter).
double HenyeyGreenstein(double b, double cos_phase) {
  const double denominator = 1.0 + 2.0 * b * cos_phase + b * b;
  return (1.0 - b * b) / (denominator * std::sqrt(denominator));
}

// (1 − e^{−x})/x, which tends to 1 as x → 0.
double OneMinusExpOverX(double x) { return x < 1e-12 ? 1.0 : -std::expm1(-x) / x; }

// Hapke 2008 porosity factor; φ → 0 gives 1.
double PorosityFactor(double filling_factor) {
  const double y = 1.209 * std::pow(filling_factor, 2.0 / 3.0);
  return y < 1e-12 ? 1.0 : -std::log1p(-y) / y;
}

// Terms of Hapke's roughness correction for one direction at zenith angle x (Hapke 1984).
struct RoughnessTerms {
  double cos_x;
  double sin_x;
  double e1;            // E₁(x) = exp(−(2/π) cot θ̄ cot x)
  double one_minus_e1;  // 1 − E₁(x), kept exact when E₁ → 1 at grazing angles
  double e2;            // E₂(x) = exp(−(1/π) cot²θ̄ cot²x)
  double eta;           // η(x) = χ[cos x + sin x tan θ̄ E₂/(2 − E₁)]
};

RoughnessTerms MakeRoughnessTerms(double cos_x, double tan_theta, double cot_theta, double chi) {
  RoughnessTerms t;
  t.cos_x = cos_x;
  t.sin_x = std::sqrt((1.0 - cos_x) * (1.0 + cos_x));
  // cot x = cos x / sin x is +inf at x = 0, where both E vanish as they should.
  const double cot_x = t.cos_x / t.sin_x;
  const double a1 = (2.0 / kPi) * cot_theta * cot_x;
  const double a2 = (1.0 / kPi) * (cot_theta * cot_x) * (cot_theta * cot_x);
  t.e1 = std::exp(-a1);
  t.one_minus_e1 = -std::expm1(-a1);
  t.e2 = std::exp(-a2);
  t.eta = chi * (t.cos_x + t.sin_x * tan_theta * t.e2 / (1.0 + t.one_minus_e1));
  return t;
}

// a / b for the roughness fractions, 0 where both vanish (i = e = 90°, ψ = π).
double SafeRatio(double a, double b) { return b > 0.0 ? a / b : 0.0; }

}  // namespace

double AkimovDisk(double mu0, double mu, double phase_rad, double eta) {
  // Below this phase angle D differs from 1 by less than g/π (its limb value is cos(g/2)·k).
  constexpr double kOppositionPhaseRad = 1e-9;
  if (phase_rad < kOppositionPhaseRad) return 1.0;
  const double sin_g = std::sin(phase_rad);
  // (cos β cos γ, cos β sin γ)·sin g, from μ = cos β cos γ and μ₀ = cos β cos(g − γ).
  const double x = mu * sin_g;
  const double y = mu0 - mu * std::cos(phase_rad);
  const double lit_width_rad = kPi - phase_rad;  // ε runs from 0 (limb) to π − g (terminator)
  if (!(lit_width_rad > 0.0)) return 0.0;        // g = π: nothing is both lit and visible
  const double epsilon = ClampTo(std::atan2(x, y), 0.0, lit_width_rad);
  const double cos_beta = ClampTo(std::hypot(x, y) / sin_g, 0.0, 1.0);
  const double k = kPi / lit_width_rad;
  const double sin_epsilon = std::sin(epsilon);
  const double ratio = sin_epsilon > 0.0 ? std::fmax(std::sin(k * epsilon), 0.0) / sin_epsilon : k;
  return std::cos(0.5 * phase_rad) * ratio * std::pow(cos_beta, eta * phase_rad / lit_width_rad);
}

double HapkeH(double x, double w) {
  if (!(x > 0.0)) return 1.0;
  const double gamma = std::sqrt(1.0 - w);
  const double r0 = (1.0 - gamma) / (1.0 + gamma);
  // ln((1 + x)/x) = log1p(1/x).
  return 1.0 / (1.0 - w * x * (r0 + 0.5 * (1.0 - 2.0 * r0 * x) * std::log1p(1.0 / x)));
}

// ---- Lambert --------------------------------------------------------------------------------

double LambertModel::RadianceFactor(double mu0, double mu, double /*cos_phase*/) const {
  return mu0 > 0.0 && mu > 0.0 ? albedo_ * std::fmin(mu0, 1.0) : 0.0;
}

// ---- Lommel–Seeliger ------------------------------------------------------------------------

LommelSeeligerModel::LommelSeeligerModel(double albedo, PhasePolynomialDeg exponent)
    : pi_albedo_(kPi * albedo), exponent_(exponent) {}

double LommelSeeligerModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  return pi_albedo_ * std::exp(exponent_.At(geo->PhaseDeg())) * LommelSeeligerDisk(*geo);
}

// ---- ROLO -----------------------------------------------------------------------------------

RoloModel::RoloModel(const RoloCoefficients& coefficients) : k_(coefficients) {}

double RoloModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  const double g = geo->PhaseDeg();
  const double polynomial =
      k_.a0 +
      g * (k_.a1_per_deg + g * (k_.a2_per_deg2 + g * (k_.a3_per_deg3 + g * k_.a4_per_deg4)));
  const double phase_function = k_.c0 * std::exp(-k_.c1_per_deg * g) + polynomial;
  return LommelSeeligerDisk(*geo) * std::fmax(phase_function, 0.0);
}

// ---- Akimov ---------------------------------------------------------------------------------

AkimovModel::AkimovModel(double albedo, PhasePolynomialDeg exponent, double eta)
    : pi_albedo_(kPi * albedo), exponent_(exponent), eta_(eta) {}

double AkimovModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  return pi_albedo_ * std::exp(exponent_.At(geo->PhaseDeg())) *
         AkimovDisk(geo->mu0, geo->mu, geo->phase_rad, eta_);
}

LinearAkimovModel::LinearAkimovModel(double albedo, double slope_mag_per_deg, double eta)
    : pi_albedo_(kPi * albedo), slope_mag_per_deg_(slope_mag_per_deg), eta_(eta) {}

double LinearAkimovModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  const double phase_function = std::pow(10.0, -0.4 * slope_mag_per_deg_ * geo->PhaseDeg());
  return pi_albedo_ * phase_function * AkimovDisk(geo->mu0, geo->mu, geo->phase_rad, eta_);
}

// ---- Lunar-Lambert --------------------------------------------------------------------------

LunarLambertModel::LunarLambertModel(double albedo,
                                     LunarLambertLimbPolynomial limb,
                                     PhasePolynomialDeg exponent)
    : albedo_(albedo), limb_(limb), exponent_(exponent) {}

double LunarLambertModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  const double g = geo->PhaseDeg();
  const double limb_weight = ClampTo(
      1.0 + g * (limb_.l1_per_deg + g * (limb_.l2_per_deg2 + g * limb_.l3_per_deg3)), 0.0, 1.0);
  const double disk = 2.0 * limb_weight * LommelSeeligerDisk(*geo) + (1.0 - limb_weight) * geo->mu0;
  return albedo_ * std::exp(exponent_.At(g)) * disk;
}

// ---- Minnaert -------------------------------------------------------------------------------

MinnaertModel::MinnaertModel(double albedo,
                             PhasePolynomialDeg magnitude,
                             double k0,
                             double k_slope_per_deg)
    : pi_albedo_(kPi * albedo), magnitude_(magnitude), k0_(k0), k_slope_per_deg_(k_slope_per_deg) {}

double MinnaertModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  const double g = geo->PhaseDeg();
  const double k = std::fmax(k0_ + k_slope_per_deg_ * g, 0.0);
  const double limb_mu = k < 1.0 ? std::fmax(geo->mu, kMinnaertLimbMu) : geo->mu;
  return pi_albedo_ * std::pow(10.0, -0.4 * magnitude_.At(g)) * std::pow(geo->mu0, k) *
         std::pow(limb_mu, k - 1.0);
}

// ---- Hapke ----------------------------------------------------------------------------------

HapkeModel::HapkeModel(const HapkeParameters& parameters)
    : p_(parameters),
      porosity_k_(PorosityFactor(parameters.phi)),
      tan_theta_(std::tan(parameters.theta_bar_rad)),
      cot_theta_(1.0 / tan_theta_),
      chi_(1.0 / std::sqrt(1.0 + kPi * tan_theta_ * tan_theta_)) {}

// Hapke 1984 roughness correction, as written in photometry.md section 7.
HapkeModel::Roughness HapkeModel::RoughSurface(double mu0, double mu, double cos_phase) const {
  if (!(p_.theta_bar_rad > 0.0)) return {mu0, mu, 1.0};
  const RoughnessTerms in = MakeRoughnessTerms(mu0, tan_theta_, cot_theta_, chi_);
  const RoughnessTerms out = MakeRoughnessTerms(mu, tan_theta_, cot_theta_, chi_);
  // Azimuth between the planes of incidence and emission; undefined (take 0) when i or e is 0.
  const double sin_product = in.sin_x * out.sin_x;
  const double cos_psi =
      sin_product > 0.0 ? ClampTo((cos_phase - mu0 * mu) / sin_product, -1.0, 1.0) : 1.0;
  const double psi = std::acos(cos_psi);
  const double sin2_half_psi = 0.5 * (1.0 - cos_psi);
  const double f = std::exp(-2.0 * std::tan(0.5 * psi));  // 0 at ψ = π (tan → huge)
  // The direction nearer the zenith ("near") and the other ("far") enter asymmetrically.
  const bool incidence_nearer = mu0 >= mu;
  const RoughnessTerms& near = incidence_nearer ? in : out;
  const RoughnessTerms& far = incidence_nearer ? out : in;
  // 2 − E₁(far) − (ψ/π)E₁(near), written as a sum of non-negative parts.
  const double denominator = far.one_minus_e1 + (1.0 - psi / kPi) + (psi / kPi) * near.one_minus_e1;
  const double near_tilt = SafeRatio(cos_psi * far.e2 + sin2_half_psi * near.e2, denominator);
  const double far_tilt = SafeRatio(far.e2 - sin2_half_psi * near.e2, denominator);
  const double near_eff =
      ClampTo(chi_ * (near.cos_x + near.sin_x * tan_theta_ * near_tilt), 0.0, 1.0);
  const double far_eff = ClampTo(chi_ * (far.cos_x + far.sin_x * tan_theta_ * far_tilt), 0.0, 1.0);
  const double mu0_eff = incidence_nearer ? near_eff : far_eff;
  const double mu_eff = incidence_nearer ? far_eff : near_eff;
  // S = (μₑ/η(e))(μ₀/η(i))χ/[1 − f + fχ·cos(near)/η(near)].
  const double near_ratio = near.cos_x / near.eta;
  const double shadowing =
      (mu_eff / out.eta) * (mu0 / in.eta) * chi_ / (1.0 - f + f * chi_ * near_ratio);
  return {mu0_eff, mu_eff, shadowing};
}

double HapkeModel::RadianceFactor(double mu0, double mu, double cos_phase) const {
  const auto geo = ConsistentGeometry(mu0, mu, cos_phase);
  if (!geo) return 0.0;
  const Roughness rough = RoughSurface(geo->mu0, geo->mu, geo->cos_phase);
  if (!(rough.mu0_eff > 0.0)) return 0.0;
  const double tan_half_phase = std::tan(0.5 * geo->phase_rad);  // finite: g ≤ i + e < π
  const double single = (1.0 - p_.c) * HenyeyGreenstein(p_.b, geo->cos_phase) +
                        p_.c * HenyeyGreenstein(-p_.b, geo->cos_phase);
  const double shadow_hiding = p_.bs0 * p_.hs / (p_.hs + tan_half_phase);
  const double x = tan_half_phase / p_.hc;
  const double coherent = p_.bc0 * (1.0 + OneMinusExpOverX(x)) / (2.0 * (1.0 + x) * (1.0 + x));
  const double k = porosity_k_;
  const double multiple = HapkeH(rough.mu0_eff / k, p_.w) * HapkeH(rough.mu_eff / k, p_.w) - 1.0;
  // I/F = π·r: the 1/(4π) of r becomes 1/4.
  return k * (p_.w / 4.0) * rough.mu0_eff / (rough.mu0_eff + rough.mu_eff) *
         (single * (1.0 + shadow_hiding) + multiple) * (1.0 + coherent) * rough.shadowing;
}

}  // namespace celestim
