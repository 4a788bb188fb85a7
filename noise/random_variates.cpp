// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/random_variates.h"

#include <algorithm>
#include <array>
#include <cmath>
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

double PoissonByInversion(SampleStream& stream, double mean) {
  const double u = stream.Next();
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

double PoissonPtrs(SampleStream& stream, double mean) {
  const double sqrt_mean = std::sqrt(mean);
  const double b = 0.931 + 2.53 * sqrt_mean;
  const double a = -0.059 + 0.02483 * b;
  const double v_r = 0.9277 - 3.6224 / (b - 2);
  // The two logarithms of the acceptance test only once it is reached: many draws end at the
  // squeeze before it (35 % of them at a mean of 10, 67 % at 100, 76 % at 1000).
  bool have_logs = false;
  double log_mean = 0;
  double log_inv_alpha = 0;
  for (;;) {
    const double u = stream.Next() - 0.5;
    const double v = stream.Next();
    const double us = 0.5 - std::abs(u);
    const double k = std::floor((2 * a / us + b) * u + mean + 0.43);
    if (us >= 0.07 && v <= v_r) return k;
    if (k < 0 || (us < 0.013 && v > us)) continue;
    if (!have_logs) {
      have_logs = true;
      log_mean = std::log(mean);
      log_inv_alpha = std::log(1.1239 + 1.1328 / (b - 3.4));
    }
    if (std::log(v) + log_inv_alpha - std::log(a / (us * us) + b) <=
        -mean + k * log_mean - LogFactorial(k)) {
      return k;
    }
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
  return mean < 10 ? PoissonByInversion(stream, mean) : PoissonPtrs(stream, mean);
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
