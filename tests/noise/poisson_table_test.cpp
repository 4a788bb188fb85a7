// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/poisson_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "noise/random_variates.h"

namespace celestim {
namespace {

double PoissonPmf(double mean, int k) {
  return std::exp(k * std::log(mean) - mean - std::lgamma(k + 1.0));
}

double PoissonCdf(double mean, int k) {  // P(X ≤ k)
  double sum = 0;
  for (int j = 0; j <= k; ++j) sum += PoissonPmf(mean, j);
  return sum;
}

// Pearson's chi-square of `counts` (counts[k] draws of k, the last bin holding everything above)
// against the pmf, over the bins expecting ≥ 20; returns chi2 minus its mean in standard
// deviations √(2·bins).
double ChiSquareExcessSigmas(const std::vector<double>& counts, double mean, double n) {
  double chi2 = 0;
  int bins = 0;
  for (std::size_t k = 0; k + 1 < counts.size(); ++k) {
    const double expected = n * PoissonPmf(mean, static_cast<int>(k));
    if (expected < 20) continue;
    chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
    ++bins;
  }
  return (chi2 - bins) / std::sqrt(2.0 * bins);
}

template <class Draw>
std::vector<double> Histogram(double mean, int n, std::uint64_t key, Draw draw) {
  const int top = static_cast<int>(mean + 12 * std::sqrt(mean) + 20);
  std::vector<double> counts(static_cast<std::size_t>(top) + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    SampleStream stream(31, key, static_cast<std::uint64_t>(i));
    const double k = draw(stream);
    EXPECT_EQ(k, std::floor(k));
    counts[std::min(static_cast<std::size_t>(top), static_cast<std::size_t>(k))] += 1;
  }
  return counts;
}

TEST(PoissonAliasTable, TailProbabilitiesAreThePmfsOutsideTheWindow) {
  for (const double mean : {0.5, 3.0, 40.0, 500.0, 999.5}) {
    for (const double half_width : {0.5, 6.0}) {
      const PoissonAliasTable table(mean, half_width);
      const double lower = table.lowest() > 0 ? PoissonCdf(mean, table.lowest() - 1) : 0.0;
      const double upper = 1 - PoissonCdf(mean, table.highest());
      EXPECT_NEAR(table.lower_tail_probability(), lower, 1e-12 + 1e-9 * lower) << mean;
      EXPECT_NEAR(table.upper_tail_probability(), upper, 1e-12 + 1e-9 * upper) << mean;
      EXPECT_EQ(table.columns() & (table.columns() - 1), 0u);  // a power of two
    }
  }
}

TEST(PoissonAliasTable, FrequenciesMatchThePmfWithTheTailsDrawnOften) {
  // A window of ±0.5 σ (and the margin) leaves 20–30 % of the draws to the tails' inversion.
  const int n = 300000;
  for (const double mean : {12.0, 40.0, 500.0}) {
    const PoissonAliasTable table(mean, 0.5);
    double outside = 0;
    const std::vector<double> counts =
        Histogram(mean, n, static_cast<std::uint64_t>(mean * 10), [&](SampleStream& s) {
          const double k = table.Draw(s);
          if (k < table.lowest() || k > table.highest()) outside += 1;
          return k;
        });
    EXPECT_LT(ChiSquareExcessSigmas(counts, mean, n), 5) << mean;
    const double p_outside = table.lower_tail_probability() + table.upper_tail_probability();
    EXPECT_GT(p_outside, 0.15) << mean;
    EXPECT_NEAR(outside / n, p_outside, 5 * std::sqrt(p_outside * (1 - p_outside) / n)) << mean;
  }
}

TEST(PoissonAliasTable, FrequenciesMatchThePmfWithTheDefaultWindow) {
  const int n = 300000;
  for (const double mean : {0.5, 7.0, 64.5, 999.5}) {
    const PoissonAliasTable table(mean);
    const std::vector<double> counts =
        Histogram(mean, n, 7 + static_cast<std::uint64_t>(mean), [&](SampleStream& s) {
          return table.Draw(s);
        });
    EXPECT_LT(ChiSquareExcessSigmas(counts, mean, n), 5) << mean;
  }
}

TEST(PoissonAliasTable, RejectsMeansItCannotTabulate) {
  EXPECT_THROW(PoissonAliasTable(0.0), std::invalid_argument);
  EXPECT_THROW(PoissonAliasTable(-1.0), std::invalid_argument);
  EXPECT_THROW(PoissonAliasTable(std::nan("")), std::invalid_argument);
  EXPECT_THROW(PoissonAliasTable(2e5), std::invalid_argument);
  EXPECT_THROW(PoissonAliasTable(10.0, 0.0), std::invalid_argument);
}

TEST(Poisson, TablesAndTheTableFreeSamplerDrawTheSameDistribution) {
  // Means off the grid (a remainder to draw), on it (none), in its first cell (no table) and at
  // its top; the two samplers are compared through the same pmf test.
  const int n = 300000;
  for (const double mean : {0.2, 0.5, 1.3, 9.75, 10.0, 13.7, 255.25, 999.9}) {
    const std::vector<double> with =
        Histogram(mean, n, 1000 + static_cast<std::uint64_t>(mean * 100), [&](SampleStream& s) {
          return Poisson(s, mean);
        });
    const std::vector<double> without =
        Histogram(mean, n, 2000 + static_cast<std::uint64_t>(mean * 100), [&](SampleStream& s) {
          return PoissonWithoutTables(s, mean);
        });
    EXPECT_LT(ChiSquareExcessSigmas(with, mean, n), 5) << mean;
    EXPECT_LT(ChiSquareExcessSigmas(without, mean, n), 5) << mean;
  }
}

TEST(Poisson, DrawsDoNotDependOnWhichThreadBuiltTheTables) {
  // Two threads racing to build the same tables draw what one thread draws alone.
  const auto draws = [](std::uint64_t key) {
    std::vector<double> x;
    for (int i = 0; i < 4000; ++i) {
      SampleStream stream(41, key, static_cast<std::uint64_t>(i));
      x.push_back(Poisson(stream, 300.0 + 0.37 * (i % 1500)));
    }
    return x;
  };
  std::vector<double> a, b;
  std::thread ta([&] { a = draws(1); });
  std::thread tb([&] { b = draws(1); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, draws(1));
}

}  // namespace
}  // namespace celestim
