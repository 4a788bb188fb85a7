// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/random_variates.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

namespace celestim {
namespace {

struct Moments {
  double mean = 0;
  double variance = 0;  // population
  double skewness = 0;
  double kurtosis = 0;
};

Moments MomentsOf(const std::vector<double>& x) {
  Moments m;
  const double n = static_cast<double>(x.size());
  for (const double v : x) m.mean += v;
  m.mean /= n;
  double m2 = 0, m3 = 0, m4 = 0;
  for (const double v : x) {
    const double d = v - m.mean;
    m2 += d * d;
    m3 += d * d * d;
    m4 += d * d * d * d;
  }
  m2 /= n;
  m3 /= n;
  m4 /= n;
  m.variance = m2;
  m.skewness = m3 / std::pow(m2, 1.5);
  m.kurtosis = m4 / (m2 * m2);
  return m;
}

std::vector<double> Normals(std::size_t n, std::uint64_t seed) {
  std::vector<double> x;
  x.reserve(n);
  for (std::size_t i = 0; x.size() < n; ++i) {
    SampleStream stream(seed, 1, i);  // many short streams, as the noise steps use them
    for (int j = 0; j < 1000 && x.size() < n; ++j) x.push_back(StandardNormal(stream));
  }
  return x;
}

double NormalTail(double z) { return std::erfc(z / std::sqrt(2.0)); }  // P(|Z| > z)

TEST(StandardNormal, MomentsAndTails) {
  const std::size_t n = 2000000;
  const std::vector<double> x = Normals(n, 42);
  const Moments m = MomentsOf(x);
  const double sn = std::sqrt(double(n));
  // Five standard errors of each estimator for a normal sample.
  EXPECT_NEAR(m.mean, 0.0, 5 / sn);
  EXPECT_NEAR(m.variance, 1.0, 5 * std::sqrt(2.0) / sn);
  EXPECT_NEAR(m.skewness, 0.0, 5 * std::sqrt(6.0) / sn);
  EXPECT_NEAR(m.kurtosis, 3.0, 5 * std::sqrt(24.0) / sn);
  // Tails, including beyond the ziggurat's base r = 3.44.
  for (const double z : {1.0, 2.0, 3.0, 3.442619855899, 4.0}) {
    const double p = NormalTail(z);
    const double count = static_cast<double>(
        std::count_if(x.begin(), x.end(), [z](double v) { return std::abs(v) > z; }));
    EXPECT_NEAR(count / n, p, 5 * std::sqrt(p * (1 - p) / n) + 1.0 / n) << z;
  }
}

TEST(StandardNormal, KolmogorovSmirnov) {
  std::vector<double> x = Normals(200000, 7);
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    d = std::max({d, std::abs(cdf - i / n), std::abs(cdf - (i + 1) / n)});
  }
  EXPECT_LT(d * std::sqrt(n), 1.95);  // 0.1 % critical value of the KS statistic
}

TEST(StandardNormal, SameKeySameSequence) {
  SampleStream a(3, 4, 5);
  SampleStream b(3, 4, 5);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(StandardNormal(a), StandardNormal(b));
}

TEST(Poisson, MeanAndVarianceAcrossRegimes) {
  const std::size_t n = 200000;
  for (const double lambda : {0.3, 4.0, 9.99, 10.0, 25.0, 300.0, 1e4, 1e7, 1e12}) {
    std::vector<double> x;
    x.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      SampleStream stream(11, static_cast<std::uint64_t>(lambda * 100), i);
      x.push_back(Poisson(stream, lambda));
    }
    const Moments m = MomentsOf(x);
    EXPECT_NEAR(m.mean, lambda, 5 * std::sqrt(lambda / n)) << lambda;
    // Var(s²) ≈ (μ4 − σ⁴)/n with μ4 = λ + 3λ² for a Poisson variable.
    EXPECT_NEAR(m.variance, lambda, 5 * std::sqrt((lambda + 2 * lambda * lambda) / n)) << lambda;
    for (const double v : x) ASSERT_EQ(v, std::floor(v));
  }
}

TEST(Poisson, FrequenciesMatchPmf) {
  // Below 10 (inversion) and across algorithm PD's regimes: the switch, means where step S or the
  // hat decide often (10–40), and large means where step I takes about half the draws.
  for (const double lambda : {4.0, 10.0, 13.7, 25.0, 64.5, 300.0, 999.0}) {
    const int n = 400000;
    const int top = static_cast<int>(lambda + 12 * std::sqrt(lambda) + 20);
    std::vector<double> counts(static_cast<std::size_t>(top) + 1, 0.0);
    for (int i = 0; i < n; ++i) {
      SampleStream stream(
          21, static_cast<std::uint64_t>(lambda * 10), static_cast<std::uint64_t>(i));
      counts[std::min<std::size_t>(static_cast<std::size_t>(top),
                                   static_cast<std::size_t>(Poisson(stream, lambda)))] += 1;
    }
    // Chi-square over the bins with an expected count ≥ 20 (pmf from std::lgamma).
    double chi2 = 0;
    int bins = 0;
    for (int k = 0; k < top; ++k) {
      const double expected = n * std::exp(k * std::log(lambda) - lambda - std::lgamma(k + 1.0));
      if (expected < 20) continue;
      chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
      ++bins;
    }
    // Mean `bins`, standard deviation √(2·bins): five of them above.
    EXPECT_LT(chi2, bins + 5 * std::sqrt(2.0 * bins)) << lambda;
  }
}

TEST(PoissonForSensor, MatchesPoissonMomentsAroundTheNormalThreshold) {
  const std::size_t n = 200000;
  for (const double lambda : {kPoissonNormalThreshold - 1,
                              kPoissonNormalThreshold,
                              kPoissonNormalThreshold + 1,
                              4e4,
                              1e9}) {
    std::vector<double> x;
    x.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      SampleStream stream(12, static_cast<std::uint64_t>(lambda), i);
      x.push_back(PoissonForSensor(stream, lambda));
    }
    const Moments m = MomentsOf(x);
    EXPECT_NEAR(m.mean, lambda, 5 * std::sqrt(lambda / n)) << lambda;
    // Poisson variance λ; the rounded normal adds 1/12, far inside the sampling tolerance.
    EXPECT_NEAR(m.variance, lambda, 5 * std::sqrt((lambda + 2 * lambda * lambda) / n)) << lambda;
    for (const double v : x) ASSERT_EQ(v, std::floor(v));
  }
}

TEST(PoissonForSensor, ExactPoissonBelowTheThresholdNormalAbove) {
  for (std::uint64_t i = 0; i < 1000; ++i) {
    SampleStream a(13, 1, i), b(13, 1, i);
    ASSERT_EQ(PoissonForSensor(a, 999.5), Poisson(b, 999.5));
  }
  // Above: exactly round(λ + √λ·z) with z the stream's first normal.
  for (std::uint64_t i = 0; i < 1000; ++i) {
    SampleStream a(13, 2, i), b(13, 2, i);
    const double lambda = 2500;
    ASSERT_EQ(PoissonForSensor(a, lambda),
              std::nearbyint(lambda + std::sqrt(lambda) * StandardNormal(b)));
  }
}

TEST(Poisson, ZeroAndNegativeMeans) {
  SampleStream stream(1, 2, 3);
  EXPECT_EQ(Poisson(stream, 0), 0);
  EXPECT_EQ(Poisson(stream, -5), 0);
  EXPECT_EQ(Poisson(stream, std::nan("")), 0);
}

TEST(LogFactorial, MatchesLgamma) {
  for (int k = 0; k < 2000; ++k) {
    EXPECT_NEAR(LogFactorial(k), std::lgamma(k + 1.0), 1e-12 * std::max(1.0, std::lgamma(k + 1.0)))
        << k;
  }
  for (const double k : {1e5, 1e8, 1e12}) {
    EXPECT_NEAR(LogFactorial(k), std::lgamma(k + 1.0), 1e-13 * std::lgamma(k + 1.0)) << k;
  }
}

TEST(DistinctIndices, DistinctSortedAndUniform) {
  SampleStream stream(5, 6, 7);
  const auto all = DistinctIndices(stream, 100, 100);
  ASSERT_EQ(all.size(), 100u);
  for (std::uint64_t i = 0; i < 100; ++i) EXPECT_EQ(all[i], i);

  // Each index of [0, 50) is picked with probability 10/50.
  std::vector<double> hits(50, 0.0);
  const int trials = 20000;
  for (int t = 0; t < trials; ++t) {
    SampleStream s(9, 0, static_cast<std::uint64_t>(t));
    const auto chosen = DistinctIndices(s, 10, 50);
    ASSERT_EQ(chosen.size(), 10u);
    ASSERT_TRUE(std::is_sorted(chosen.begin(), chosen.end()));
    ASSERT_EQ(std::set<std::uint64_t>(chosen.begin(), chosen.end()).size(), 10u);
    for (const auto i : chosen) hits[i] += 1;
  }
  const double p = 0.2;
  for (const double h : hits) EXPECT_NEAR(h / trials, p, 5 * std::sqrt(p * (1 - p) / trials));
}

TEST(UniformIndex, CoversRange) {
  SampleStream stream(1, 1, 1);
  std::vector<int> seen(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const auto k = UniformIndex(stream, 7);
    ASSERT_LT(k, 7u);
    ++seen[k];
  }
  for (const int s : seen) EXPECT_NEAR(s, 1000, 5 * std::sqrt(1000 * 6.0 / 7));
}

}  // namespace
}  // namespace celestim
