// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The reflectance models celestim implements (render/photometry.h says what a model must answer).
//
// Conventions shared by every model here (photometry.md, section 1):
// - Inputs are μ₀ = cos i, μ = cos e and cos g, with the phase angle g taken from the vectors
//   (cos g = s·v), never from i + e.
// - A triple (μ₀, μ, cos g) is geometrically possible only when |i − e| ≤ g ≤ i + e. A renderer
//   with interpolated normals or a tabulation grid can ask for impossible triples, so every model
//   first clamps g into that interval; for possible triples this changes nothing.
// - μ₀ ≤ 0 or μ ≤ 0 (unlit or unseen) gives 0, and μ₀, μ above 1 count as 1.
// - Coefficients published per degree of g receive g in degrees; everything else is in radians.
// - Every model returns I/F = π·r directly: there is no further factor μ₀ to apply.
// - With parameters inside the ranges of core/reflectance_catalog.cpp, the result is finite
//   and ≥ 0 for every input; CreateReflectanceModel (render/photometry.h) enforces those ranges.

#include "render/photometry.h"

namespace celestim {

// Lambert: r = A·μ₀/π, so I/F = A·μ₀ (A: Lambertian albedo; photometry.md section 1).
class LambertModel final : public ReflectanceModel {
 public:
  explicit LambertModel(double albedo) : albedo_(albedo) {}
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double albedo_;
};

// c₁g + c₂g² + c₃g³ with g in degrees: the phase polynomial of Takir et al. 2015 and Golish et
// al. 2021, used as an exponent (natural or magnitude) by several models below.
struct PhasePolynomialDeg {
  double c1_per_deg = 0.0;
  double c2_per_deg2 = 0.0;
  double c3_per_deg3 = 0.0;
  double At(double phase_deg) const {
    return phase_deg * (c1_per_deg + phase_deg * (c2_per_deg2 + phase_deg * c3_per_deg3));
  }
};

// Empirical Lommel–Seeliger (Takir et al. 2015; Golish et al. 2021; photometry.md section 2):
//   I/F = π·A_LS·exp(βg + γg² + δg³)·μ₀/(μ₀ + μ),  g in degrees.
// With β = γ = δ = 0 it is the single-scattering limit of isotropic particles, A_LS = w/(4π).
class LommelSeeligerModel final : public ReflectanceModel {
 public:
  LommelSeeligerModel(double albedo, PhasePolynomialDeg exponent);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double pi_albedo_;
  PhasePolynomialDeg exponent_;
};

// Disk-resolved ROLO model (Buratti et al. 2011 phase function; Takir et al. 2015; Golish et al.
// 2021; photometry.md section 3a):
//   I/F = μ₀/(μ₀ + μ)·max(0, C₀e^{−C₁g} + A₀ + A₁g + A₂g² + A₃g³ + A₄g⁴),  g in degrees.
// The max(0, …) is ours: a fitted polynomial can turn negative outside the phase range of its fit,
// where the surface must come out black rather than negative. (Bennu's stays positive but rises
// again beyond its minimum at g ≈ 91°, to 0.28 at 170°, three times its g = 0 value: an
// extrapolation, not an observation.)
struct RoloCoefficients {
  double c0 = 0.0101;  // opposition surge amplitude (Bennu MapCam pan, Golish et al. 2021)
  double c1_per_deg = 0.2729;
  double a0 = 0.07936;
  double a1_per_deg = -2.191e-3;
  double a2_per_deg2 = 3.691e-5;
  double a3_per_deg3 = -3.854e-7;
  double a4_per_deg4 = 1.671e-9;
};

class RoloModel final : public ReflectanceModel {
 public:
  explicit RoloModel(const RoloCoefficients& coefficients);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  RoloCoefficients k_;
};

// The Akimov disk function (Akimov 1988; Shkuratov et al. 2011, PSS 59, eq. 19; photometry.md
// section 4), angles in radians:
//   D = cos(g/2)·cos[π/(π − g)·(γ − g/2)]·(cos β)^{ηg/(π − g)}/cos γ,
// with photometric latitude β and longitude γ defined by μ = cos β cos γ, μ₀ = cos β cos(g − γ)
// (photometry.md section 1). Evaluated as cos(g/2)·sin(kε)/sin ε·(cos β)^{ηg/(π−g)} with
// ε = π/2 − γ and k = π/(π − g), which is the same expression with the limb's 0/0 (ε → 0,
// ratio → k) and the terminator's zero (kε = π) explicit. D = 1 at g = 0. Exposed for tests.
double AkimovDisk(double mu0, double mu, double phase_rad, double eta);

// Akimov disk with the exponential phase law (Golish et al. 2021; photometry.md section 4):
//   I/F = π·A_AK·exp(βg + γg² + δg³)·D(g, β_ph, γ_ph),  g in degrees in the exponent.
// η = 1 is Akimov's parameterless disk, η ≈ 0.34 the lunar fit (Velikodsky et al. 2011).
class AkimovModel final : public ReflectanceModel {
 public:
  AkimovModel(double albedo, PhasePolynomialDeg exponent, double eta);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double pi_albedo_;
  PhasePolynomialDeg exponent_;
  double eta_;
};

// "Linear Akimov": Akimov disk × a phase law linear in magnitude (jylipy Akimov_LinMag;
// photometry.md section 4):
//   I/F = π·A_LAK·10^{−0.4·β·g}·D(g, β_ph, γ_ph),  β in mag/deg, g in degrees.
// β > 0 darkens with phase (the OSIRIS-REx code writes +0.4·b·g with b < 0: b = −β).
class LinearAkimovModel final : public ReflectanceModel {
 public:
  LinearAkimovModel(double albedo, double slope_mag_per_deg, double eta);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double pi_albedo_;
  double slope_mag_per_deg_;
  double eta_;
};

// Lunar-Lambert (McEwen 1991 form; photometry.md section 5):
//   I/F = A·f(g)·[2L(g)·μ₀/(μ₀ + μ) + (1 − L(g))·μ₀],
//   L(g) = 1 + l₁g + l₂g² + l₃g³,  f(g) = exp(βg + γg² + δg³),  g in degrees.
// L is clamped to [0, 1], its physical range (L = 1: doubled Lommel–Seeliger, L = 0: Lambert).
// The McEwen lunar cubic falls below 0 beyond g ≈ 103.9°, where the unclamped bracket would turn
// negative near the limb; clamped, the surface is Lambertian there.
struct LunarLambertLimbPolynomial {
  double l1_per_deg = -0.019;  // McEwen lunar values
  double l2_per_deg2 = 2.42e-4;
  double l3_per_deg3 = -1.46e-6;
};

class LunarLambertModel final : public ReflectanceModel {
 public:
  LunarLambertModel(double albedo, LunarLambertLimbPolynomial limb, PhasePolynomialDeg exponent);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double albedo_;
  LunarLambertLimbPolynomial limb_;
  PhasePolynomialDeg exponent_;
};

// Minnaert with a phase-dependent exponent (Takir et al. 2015; Golish et al. 2021;
// photometry.md section 6):
//   I/F = π·A_M·10^{−0.4(βg + γg² + δg³)}·μ₀^k·μ^{k−1},  k = k₀ + b·g,  g in degrees.
// k is clamped to ≥ 0. For k < 1, μ^{k−1} diverges at the limb; there μ is replaced by
// max(μ, kMinnaertLimbMu) in that factor only, which acts beyond e = 89.94° on a sliver of limb
// carrying a negligible share of a body's light. k = 1 is Lambert with albedo π·A_M.
inline constexpr double kMinnaertLimbMu = 1e-3;

class MinnaertModel final : public ReflectanceModel {
 public:
  MinnaertModel(double albedo, PhasePolynomialDeg magnitude, double k0, double k_slope_per_deg);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  double pi_albedo_;
  PhasePolynomialDeg magnitude_;
  double k0_;
  double k_slope_per_deg_;
};

// Hapke's isotropic multiple-scattering approximation with both opposition effects, porosity and
// macroscopic roughness (photometry.md section 7; Hapke 1984, Icarus 59; Hapke 2002, Icarus 157;
// Hapke 2008, Icarus 195; Hapke 2012, Theory of Reflectance and Emittance Spectroscopy, ch. 12):
//   r = K·(w/4π)·μ₀ₑ/(μ₀ₑ + μₑ)·{p(g)[1 + B_S(g)] + [H(μ₀ₑ/K)H(μₑ/K) − 1]}·[1 + B_C(g)]·S,
//   I/F = π·r.
// - p(g) = (1 − c)·HG(b) + c·HG(−b), HG(b) = (1 − b²)/(1 + 2b cos g + b²)^{3/2}; b < 0 is
//   backscattering, c = 0 the one-term function.
// - Shadow hiding: B_S = B_S0/(1 + tan(g/2)/h_S), entering as 1 + B_S (CORTO drops the "1 +").
// - Coherent backscatter: B_C = B_C0·[1 + (1 − e^{−x})/x]/[2(1 + x)²], x = tan(g/2)/h_C.
// - H: Hapke 2002 approximation (HapkeH below).
// - K = −ln(1 − 1.209φ^{2/3})/(1.209φ^{2/3}) (Hapke 2008), φ the filling factor (volume fraction
//   of solids, 1 − porosity); φ = 0 gives K = 1, the classical model.
// - Roughness (Hapke 1984): μ₀ₑ, μₑ and S from i, e, the mean slope θ̄ and the azimuth
//   ψ between the incidence and emission planes, cos g = cos i cos e + sin i sin e cos ψ (ψ = 0
//   when i or e is 0). θ̄ = 0 gives S = 1, μ₀ₑ = μ₀, μₑ = μ.
struct HapkeParameters {
  double w = 0.1;              // single-scattering albedo
  double b = 0.0;              // Henyey–Greenstein asymmetry, (−1, 1)
  double c = 0.0;              // weight of the HG(−b) lobe
  double theta_bar_rad = 0.0;  // mean slope angle of macroscopic roughness, [0, π/3]
  double bs0 = 0.0;            // shadow-hiding amplitude
  double hs = 0.05;            // shadow-hiding angular width, > 0
  double bc0 = 0.0;            // coherent-backscatter amplitude
  double hc = 0.05;            // coherent-backscatter angular width, > 0
  double phi = 0.0;            // filling factor, [0, 0.752)
};

class HapkeModel final : public ReflectanceModel {
 public:
  explicit HapkeModel(const HapkeParameters& parameters);
  double RadianceFactor(double mu0, double mu, double cos_phase) const override;

 private:
  struct Roughness {
    double mu0_eff;
    double mu_eff;
    double shadowing;
  };
  Roughness RoughSurface(double mu0, double mu, double cos_phase) const;

  HapkeParameters p_;
  double porosity_k_;  // K
  double tan_theta_;   // tan θ̄
  double cot_theta_;   // cot θ̄
  double chi_;         // χ(θ̄) = (1 + π tan²θ̄)^{−1/2}
};

// Chandrasekhar's H function for isotropic scatterers, Hapke 2002 approximation (photometry.md
// section 7): H(x) ≈ [1 − w·x·(r₀ + (1 − 2r₀x)/2·ln((1 + x)/x))]⁻¹,
// r₀ = (1 − √(1 − w))/(1 + √(1 − w)). H(0) = 1. Within 1 % of the exact function.
double HapkeH(double x, double w);

}  // namespace celestim
