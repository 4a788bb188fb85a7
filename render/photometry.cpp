// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/photometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/reflectance_catalog.h"
#include "render/photometric_models.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180.0;

// ---- Parameters -----------------------------------------------------------------------------

std::string NumberText(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// The value of one parameter: given, else the catalog default; checked against the range.
double ResolveParameter(const ReflectanceDesc& material, const ReflectanceParameterSpec& spec) {
  const auto given = material.parameters.find(spec.name);
  if (given == material.parameters.end() && !spec.default_value) {
    throw InputError("reflectance model " + material.model + " needs parameter " + spec.name);
  }
  const double value = given != material.parameters.end() ? given->second : *spec.default_value;
  if (!(value >= spec.min_value && value <= spec.max_value)) {
    throw InputError("reflectance model " + material.model + ": parameter " + spec.name + " = " +
                     NumberText(value) + " is outside [" + NumberText(spec.min_value) + ", " +
                     NumberText(spec.max_value) + "]");
  }
  return value;
}

// A material's parameters completed with catalog defaults and checked against the catalog: the
// same rules the config reader applies, for materials built in code.
class ResolvedParameters {
 public:
  explicit ResolvedParameters(const ReflectanceDesc& material) {
    const auto& models = KnownReflectanceModels();
    const auto model = models.find(material.model);
    if (model == models.end()) {
      throw InputError("unknown reflectance model: " + material.model);
    }
    const std::vector<ReflectanceParameterSpec>& specs = model->second;
    for (const auto& parameter : material.parameters) {
      const std::string& name = parameter.first;
      const auto is_named = [&](const ReflectanceParameterSpec& s) { return s.name == name; };
      if (std::none_of(specs.begin(), specs.end(), is_named)) {
        throw InputError("reflectance model " + material.model + " has no parameter " + name);
      }
    }
    for (const ReflectanceParameterSpec& spec : specs) {
      values_[spec.name] = ResolveParameter(material, spec);
    }
  }

  double operator[](const std::string& name) const { return values_.at(name); }

  PhasePolynomialDeg Phase() const {
    return {values_.at("beta"), values_.at("gamma"), values_.at("delta")};
  }

 private:
  std::map<std::string, double> values_;
};

std::unique_ptr<ReflectanceModel> MakeHapke(const ResolvedParameters& p) {
  HapkeParameters h;
  h.w = p["w"];
  h.b = p["b"];
  h.c = p["c"];
  h.theta_bar_rad = p["theta_bar_deg"] * kRadPerDeg;
  h.bs0 = p["bs0"];
  h.hs = p["hs"];
  h.bc0 = p["bc0"];
  h.hc = p["hc"];
  h.phi = p["phi"];
  return std::make_unique<HapkeModel>(h);
}

std::unique_ptr<ReflectanceModel> MakeRolo(const ResolvedParameters& p) {
  RoloCoefficients k;
  k.c0 = p["c0"];
  k.c1_per_deg = p["c1"];
  k.a0 = p["a0"];
  k.a1_per_deg = p["a1"];
  k.a2_per_deg2 = p["a2"];
  k.a3_per_deg3 = p["a3"];
  k.a4_per_deg4 = p["a4"];
  return std::make_unique<RoloModel>(k);
}

// ---- Sphere quadrature ----------------------------------------------------------------------

// Gauss–Legendre rule on [0, 1] (nodes by Newton iteration on P_n).
template <int N>
struct GaussLegendre {
  std::array<double, N> nodes{};
  std::array<double, N> weights{};
  GaussLegendre() {
    for (int k = 0; k < N; ++k) {
      double x = std::cos(kPi * (k + 0.75) / (N + 0.5));  // initial guess for root k
      double derivative = 1.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        double p_prev = 1.0;
        double p = x;
        for (int n = 2; n <= N; ++n) {
          const double p_next = ((2.0 * n - 1.0) * x * p - (n - 1.0) * p_prev) / n;
          p_prev = p;
          p = p_next;
        }
        derivative = N * (x * p - p_prev) / (x * x - 1.0);
        const double dx = p / derivative;
        x -= dx;
        if (std::abs(dx) < 1e-16) break;
      }
      nodes[k] = 0.5 * (1.0 - x);
      weights[k] = 1.0 / ((1.0 - x * x) * derivative * derivative);  // 2/(…) halved for [0, 1]
    }
  }
};

// Nodes per dimension and sub-interval. The lune integrand is smooth inside each of its halves
// (see SphereIntensity), so the error falls fast with N; 36 gives ≤ 1e-6 for Lambert and
// Lommel–Seeliger at every g ≤ 179°.
constexpr int kSphereNodes = 36;

const GaussLegendre<kSphereNodes>& SphereRule() {
  static const GaussLegendre<kSphereNodes> rule;
  return rule;
}

// Maps t ∈ [0, 1] to s = 3t² − 2t³, whose derivative 6t(1 − t) vanishes at both ends: integrands
// behaving like (distance to an end)^α, such as Minnaert's μ^k at the limb, become smooth.
struct EndpointMap {
  double s;
  double ds_dt;
};
EndpointMap SmoothEnds(double t) { return {t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t)}; }

// The table samples u ∈ [0, 1] evenly, with g = π·sin²(πu/2): dense near g = 0, where
// opposition surges are narrow, and near g = π, where I falls to 0 like a power of π − g.
constexpr int kMinTableSamples = 5;
double TablePhase(double u) {
  const double s = std::sin(0.5 * kPi * u);
  return kPi * s * s;
}
double TableVariable(double phase_rad) {
  return (2.0 / kPi) * std::asin(std::sqrt(std::min(phase_rad / kPi, 1.0)));
}

}  // namespace

std::unique_ptr<ReflectanceModel> CreateReflectanceModel(const ReflectanceDesc& material) {
  const ResolvedParameters p(material);
  const std::string& name = material.model;
  if (name == "lambert") return std::make_unique<LambertModel>(p["albedo"]);
  if (name == "lommel_seeliger") {
    return std::make_unique<LommelSeeligerModel>(p["albedo"], p.Phase());
  }
  if (name == "rolo") return MakeRolo(p);
  if (name == "akimov") return std::make_unique<AkimovModel>(p["albedo"], p.Phase(), p["eta"]);
  if (name == "linear_akimov") {
    return std::make_unique<LinearAkimovModel>(p["albedo"], p["beta"], p["eta"]);
  }
  if (name == "lunar_lambert") {
    return std::make_unique<LunarLambertModel>(
        p["albedo"], LunarLambertLimbPolynomial{p["l1"], p["l2"], p["l3"]}, p.Phase());
  }
  if (name == "minnaert") {
    return std::make_unique<MinnaertModel>(p["albedo"], p.Phase(), p["k0"], p["b"]);
  }
  if (name == "hapke") return MakeHapke(p);
  // A catalog entry without a model behind it.
  throw InputError("reflectance model " + name + " is not implemented");
}

// The lune is symmetric in β and split at γ = g/2, the line i = e: there the models built on
// "which of i, e is smaller" (Hapke's roughness) have a kink, which must not fall inside a
// Gauss–Legendre interval. Both halves have the width π/2 − g/2.
double SphereIntensity(const ReflectanceModel& model, double phase_rad) {
  const double g = std::abs(phase_rad);
  if (!(g < kPi)) return 0.0;
  const double cos_g = std::cos(g);
  const double half_width = 0.5 * (kPi - g);
  const auto& rule = SphereRule();
  double sum = 0.0;
  for (int half = 0; half < 2; ++half) {
    const double gamma_start = half == 0 ? g - 0.5 * kPi : 0.5 * g;
    for (int a = 0; a < kSphereNodes; ++a) {
      const EndpointMap ga = SmoothEnds(rule.nodes[a]);
      const double gamma = gamma_start + half_width * ga.s;
      const double cos_gamma = std::cos(gamma);
      const double cos_sun_gamma = std::cos(g - gamma);
      double row = 0.0;
      for (int b = 0; b < kSphereNodes; ++b) {
        const EndpointMap bt = SmoothEnds(rule.nodes[b]);
        const double cos_beta = std::cos(0.5 * kPi * bt.s);
        const double mu = cos_beta * cos_gamma;
        const double mu0 = cos_beta * cos_sun_gamma;
        // r·μ·dA with r = (I/F)/π and dA = cos β dβ dγ.
        row += rule.weights[b] * bt.ds_dt * model.RadianceFactor(mu0, mu, cos_g) * mu * cos_beta;
      }
      sum += rule.weights[a] * ga.ds_dt * row;
    }
  }
  // ×2 for β < 0, ×(π/2) and ×half_width for the maps onto [0, π/2] and the γ halves, 1/π from r.
  return 2.0 * (0.5 * kPi) * half_width * sum / kPi;
}

SphereIntensityTable::SphereIntensityTable(const ReflectanceModel& model, int samples)
    : step_(1.0 / (std::max(samples, kMinTableSamples) - 1)) {
  const int n = std::max(samples, kMinTableSamples);
  std::vector<double> values(n);
  for (int k = 0; k < n; ++k) values[k] = SphereIntensity(model, TablePhase(k * step_));
  // The last sample is I(π) = 0 and is reached linearly; log I needs all the others positive.
  log_space_ = std::all_of(values.begin(), values.end() - 1, [](double v) { return v > 0.0; });
  nodes_.resize(n - 1);
  for (int k = 0; k + 1 < n; ++k) nodes_[k] = log_space_ ? std::log(values[k]) : values[k];
  // Fourth-order central differences. g(u) is even about u = 0, so the samples at −k equal those
  // at +k there; near u = 1 second-order backward differences avoid the last sample.
  const int m = n - 1;
  const auto at = [&](int k) { return nodes_[std::abs(k)]; };
  slopes_.resize(m);
  for (int k = 0; k < m; ++k) {
    slopes_[k] = k + 2 < m ? (at(k - 2) - 8.0 * at(k - 1) + 8.0 * at(k + 1) - at(k + 2)) / 12.0
                           : 0.5 * (3.0 * at(k) - 4.0 * at(k - 1) + at(k - 2));
  }
}

double SphereIntensityTable::operator()(double phase_rad) const {
  const double g = std::abs(phase_rad);
  if (!(g < kPi)) return 0.0;
  const double position = TableVariable(g) / step_;
  const int last = static_cast<int>(nodes_.size()) - 1;  // the sample before I(π) = 0
  const int k = std::min(static_cast<int>(position), last);
  const double t = position - k;
  if (k == last) return (log_space_ ? std::exp(nodes_[k]) : nodes_[k]) * std::max(1.0 - t, 0.0);
  const double t2 = t * t;
  const double t3 = t2 * t;
  const double f = (2 * t3 - 3 * t2 + 1) * nodes_[k] + (t3 - 2 * t2 + t) * slopes_[k] +
                   (-2 * t3 + 3 * t2) * nodes_[k + 1] + (t3 - t2) * slopes_[k + 1];
  return log_space_ ? std::exp(f) : std::max(f, 0.0);
}

}  // namespace celestim
