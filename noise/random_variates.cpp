// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/random_variates.h"

#include "noise/poisson_table.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <unordered_set>

namespace celestim {
namespace {

// Ziggurat constants for 128 layers (Marsaglia & Tsang 2000): the tail starts at r and every
// layer, the base strip with its tail included, has area v.
constexpr int kLayers = 128;
constexpr double kTailStart = 3.442619855899;
constexpr double kLayerArea = 9.91256303526217e-3;

struct ZigguratTables {
  // Layer i covers abscissae [0, x[i]] between heights f[i] and f[i + 1]; x[0] is the width of a
  // rectangle of area v and height f(r), and x[kLayers] = 0 is the peak.
  std::array<double, kLayers + 1> x;
  std::array<double, kLayers + 1> f;
};

double Gauss(double x) { return std::exp(-0.5 * x * x); }

const ZigguratTables& Tables() {
  static const ZigguratTables tables = [] {
    ZigguratTables t;
    t.x[0] = kLayerArea / Gauss(kTailStart);
    t.x[1] = kTailStart;
    // x[i] · (f(x[i + 1]) − f(x[i])) = v: each layer has the same area.
    for (int i = 2; i < kLayers; ++i) {
      t.x[i] = std::sqrt(-2.0 * std::log(kLayerArea / t.x[i - 1] + Gauss(t.x[i - 1])));
    }
    t.x[kLayers] = 0;
    for (int i = 0; i <= kLayers; ++i) t.f[i] = Gauss(t.x[i]);
    return t;
  }();
  return tables;
}

// Uniform in (0, 1], safe for log().
double OpenZeroUniform(SampleStream& stream) { return 1.0 - stream.Next(); }

// The k with F(k − 1) < u ≤ F(k) for the Poisson CDF F, summed from k = 0.
double InvertPoissonCdf(double u, double mean) {
  double p = std::exp(-mean);
  double cumulative = p;
  double k = 0;
  // p > 0: when u lies above the cumulative sum's rounded limit, stop where p underflows.
  while (u > cumulative && p > 0) {
    k += 1;
    p *= mean / k;
    cumulative += p;
  }
  return k;
}

double PoissonByInversion(SampleStream& stream, double mean) {
  return InvertPoissonCdf(stream.Next(), mean);
}

// Poisson(μ) for μ ≥ 10: algorithm PD of Ahrens & Dieter (ACM Trans. Math. Software 8(2),
// 1982), a normal deviate accepted at once when it is large enough (step I) or under a cubic
// squeeze (step S), else the quotient test (Q) and, on rejection, a Laplace hat (E, H). About
// three draws in four end in steps I and S for one normal and at most one uniform, with no
// logarithm. The paper evaluates p(k) through a polynomial for ln(1 + v); here it is
// exp(k ln μ − μ − ln k!) with LogFactorial (exact to rounding), so the sampler is exact.
double PoissonPd(SampleStream& stream, double mu) {
  const double s = std::sqrt(mu);
  const double cube_scale = 6.0 * mu * mu;
  const double big_l = std::floor(mu - 1.1484);
  // Steps N, I and S.
  const double g = mu + s * StandardNormal(stream);
  double k = -1, u = 0;
  if (g >= 0) {
    k = std::floor(g);
    if (k >= big_l) return k;
    const double mu_minus_k = mu - k;
    u = stream.Next();
    if (cube_scale * u >= mu_minus_k * mu_minus_k * mu_minus_k) return k;
  }
  // Step P: the hat's constants (Hermite corrections of the normal density).
  const double omega = 1.0 / (std::sqrt(2.0 * std::numbers::pi) * s);
  const double b1 = 1.0 / (24.0 * mu);
  const double b2 = 0.3 * b1 * b1;
  const double c3 = b1 * b2 / 7.0;
  const double c2 = b2 - 15.0 * c3;
  const double c1 = b1 - 6.0 * b2 + 45.0 * c3;
  const double c0 = 1.0 - b1 + 3.0 * b2 - 15.0 * c3;
  const double c = 0.1069 / mu;
  const double log_mu = std::log(mu);
  // Step F: ln p(k) and the hat f(k) = fy · exp(fx).
  double log_p = 0, fx = 0, fy = 0;
  const auto subroutine_f = [&](double kk) {
    log_p = kk * log_mu - mu - LogFactorial(kk);
    const double x = (kk + 0.5 - mu) / s;
    const double xx = x * x;
    fx = -0.5 * xx;
    fy = omega * (((c3 * xx + c2) * xx + c1) * xx + c0);
  };
  if (g >= 0) {
    // Step Q: quotient acceptance of the normal deviate's k.
    subroutine_f(k);
    if (fy - u * fy <= std::exp(log_p - fx)) return k;
  }
  for (;;) {
    // Step E: t from the double-exponential hat (t ≤ −0.6744 has p(k) < f(k) for μ ≥ 10).
    const double e = -std::log(OpenZeroUniform(stream));
    const double signed_u = 2.0 * stream.Next() - 1.0;
    const double t = 1.8 + (signed_u >= 0 ? e : -e);
    if (!(t > -0.6744)) continue;
    k = std::floor(mu + s * t);
    subroutine_f(k);
    // Step H: hat acceptance.
    if (c * std::abs(signed_u) <= std::exp(log_p + e) - fy * std::exp(fx + e)) return k;
  }
}

constexpr int kLogFactorialTableSize = 256;

const std::array<double, kLogFactorialTableSize>& LogFactorialTable() {
  static const std::array<double, kLogFactorialTableSize> table = [] {
    std::array<double, kLogFactorialTableSize> t;
    t[0] = 0;
    for (int k = 1; k < kLogFactorialTableSize; ++k) t[k] = t[k - 1] + std::log(double(k));
    return t;
  }();
  return table;
}

// Poisson(r) for 0 ≤ r < 1 by inversion, with the squeeze e^(−r) ≥ 1 − r: a draw below 1 − r
// is 0 without an exponential, which leaves one for a fraction ≤ r of the draws.
double SmallPoisson(SampleStream& stream, double r) {
  if (r == 0) return 0;
  const double u = stream.Next();
  return u < 1 - r ? 0.0 : InvertPoissonCdf(u, r);
}

// The alias tables of the grid means (kPoissonFineGridStep apart below kPoissonFineGridLimit,
// kPoissonCoarseGridStep apart above), built on first use by whichever thread needs one (a thread
// that loses the race to publish its table deletes it).
class PoissonTableGrid {
 public:
  static constexpr std::size_t kFineCells =
      static_cast<std::size_t>(kPoissonFineGridLimit / kPoissonFineGridStep);
  static constexpr std::size_t kSize =
      kFineCells +
      static_cast<std::size_t>((kPoissonTableLimit - kPoissonFineGridLimit) /
                               kPoissonCoarseGridStep) +
      1;

  ~PoissonTableGrid() {
    for (auto& slot : slots_) delete slot.load(std::memory_order_relaxed);
  }

  // The cell holding `mean` (in [0, kPoissonTableLimit)) and its grid mean, q ≤ mean.
  static std::size_t Cell(double mean) {
    if (mean < kPoissonFineGridLimit) return static_cast<std::size_t>(mean / kPoissonFineGridStep);
    return kFineCells +
           static_cast<std::size_t>((mean - kPoissonFineGridLimit) / kPoissonCoarseGridStep);
  }
  static double GridMean(std::size_t cell) {
    if (cell < kFineCells) return static_cast<double>(cell) * kPoissonFineGridStep;
    return kPoissonFineGridLimit + static_cast<double>(cell - kFineCells) * kPoissonCoarseGridStep;
  }

  const PoissonAliasTable& At(std::size_t cell) {
    const PoissonAliasTable* table = slots_[cell].load(std::memory_order_acquire);
    if (table) return *table;
    auto built = std::make_unique<PoissonAliasTable>(GridMean(cell));
    const PoissonAliasTable* expected = nullptr;
    if (slots_[cell].compare_exchange_strong(expected, built.get(), std::memory_order_acq_rel)) {
      return *built.release();
    }
    return *expected;
  }

 private:
  std::array<std::atomic<const PoissonAliasTable*>, kSize> slots_{};
};

PoissonTableGrid& TableGrid() {
  static PoissonTableGrid grid;
  return grid;
}

// Poisson(λ) = Poisson(q) + Poisson(λ − q) for independent draws (a sum of independent Poisson
// variables is Poisson with the summed mean): q, the grid mean below λ, from its alias table
// (one 64-bit draw), and the remainder by SmallPoisson. The grid steps are exact binary
// fractions, so q and λ − q are exact.
double PoissonFromTables(SampleStream& stream, double mean) {
  const std::size_t cell = PoissonTableGrid::Cell(mean);
  const double remainder = mean - PoissonTableGrid::GridMean(cell);
  const double tabulated = cell == 0 ? 0.0 : TableGrid().At(cell).Draw(stream);
  return tabulated + SmallPoisson(stream, remainder);
}

}  // namespace

double StandardNormal(SampleStream& stream) {
  const ZigguratTables& t = Tables();
  for (;;) {
    const std::uint64_t bits = stream.NextBits();
    const int layer = static_cast<int>(bits & 0x7f);
    const bool negative = ((bits >> 7) & 1) != 0;
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
    const double x = u * t.x[layer];
    if (x < t.x[layer + 1]) return negative ? -x : x;
    if (layer == 0) {
      // Tail beyond r (Marsaglia 1964): r + a with a exponential, accepted with e^(−a²/2).
      double a = 0;
      double b = 0;
      do {
        a = -std::log(OpenZeroUniform(stream)) / kTailStart;
        b = -std::log(OpenZeroUniform(stream));
      } while (b + b < a * a);
      return negative ? -(kTailStart + a) : kTailStart + a;
    }
    // Wedge of layer `layer`: accept under the curve.
    const double y = t.f[layer] + stream.Next() * (t.f[layer + 1] - t.f[layer]);
    if (y < Gauss(x)) return negative ? -x : x;
  }
}

double Poisson(SampleStream& stream, double mean) {
  if (!(mean > 0)) return 0;
  if (mean < kPoissonTableLimit) return PoissonFromTables(stream, mean);
  return PoissonPd(stream, mean);
}

double PoissonWithoutTables(SampleStream& stream, double mean) {
  if (!(mean > 0)) return 0;
  return mean < 10 ? PoissonByInversion(stream, mean) : PoissonPd(stream, mean);
}

double PoissonForSensor(SampleStream& stream, double mean) {
  if (!(mean >= kPoissonNormalThreshold)) return Poisson(stream, mean);
  return std::max(0.0, std::nearbyint(mean + std::sqrt(mean) * StandardNormal(stream)));
}

std::uint64_t UniformIndex(SampleStream& stream, std::uint64_t n) {
  const auto index = static_cast<std::uint64_t>(stream.Next() * static_cast<double>(n));
  return std::min(index, n - 1);
}

std::vector<std::uint64_t> DistinctIndices(SampleStream& stream, std::uint64_t k, std::uint64_t n) {
  if (k > n) throw std::invalid_argument("DistinctIndices: k > n");
  std::unordered_set<std::uint64_t> chosen;
  chosen.reserve(k);
  for (std::uint64_t j = n - k; j < n; ++j) {
    const std::uint64_t t = UniformIndex(stream, j + 1);
    if (!chosen.insert(t).second) chosen.insert(j);
  }
  std::vector<std::uint64_t> sorted(chosen.begin(), chosen.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

double LogFactorial(double k) {
  if (k < kLogFactorialTableSize) return LogFactorialTable()[static_cast<int>(k)];
  const double inv = 1.0 / k;
  const double inv2 = inv * inv;
  return k * std::log(k) - k + 0.5 * std::log(2 * std::numbers::pi * k) +
         inv * (1.0 / 12 - inv2 * (1.0 / 360 - inv2 / 1260));
}

}  // namespace celestim
