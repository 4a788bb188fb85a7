// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/poisson_table.h"

#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "noise/random_variates.h"

namespace celestim {
namespace {

double Pmf(double mean, int k) {
  if (k == 0) return std::exp(-mean);
  return std::exp(k * std::log(mean) - mean - LogFactorial(k));
}

// P(X < lowest), summed from the smallest terms up.
double LowerTailSum(double mean, int lowest) {
  double sum = 0;
  for (int k = 0; k < lowest; ++k) sum += Pmf(mean, k);
  return sum;
}

// P(X > highest): the terms fall monotonically there (highest > mean); stop once they no longer
// change the sum.
double UpperTailSum(double mean, int highest) {
  double sum = 0;
  double p = Pmf(mean, highest + 1);
  for (int k = highest + 1; p > 0 && p >= sum * 1e-20; ++k) {
    sum += p;
    p *= mean / (k + 1);
  }
  return sum;
}

}  // namespace

PoissonAliasTable::PoissonAliasTable(double mean, double half_width_sigmas) : mean_(mean) {
  if (!(mean > 0 && mean <= 1e5)) {
    throw std::invalid_argument("PoissonAliasTable: mean " + std::to_string(mean) +
                                " is outside (0, 1e5]");
  }
  if (!(half_width_sigmas > 0)) {
    throw std::invalid_argument("PoissonAliasTable: half_width_sigmas must be positive");
  }
  const double half_width = half_width_sigmas * std::sqrt(mean);
  lowest_ = std::max(0, static_cast<int>(std::floor(mean - half_width - 1)));
  const int highest = static_cast<int>(std::ceil(mean + half_width + 2));
  window_size_ = static_cast<std::uint32_t>(highest - lowest_ + 1);

  // Outcomes: the window's k, then the lower and the upper tail; padded with impossible columns
  // to a power of two so that a column is just the draw's top bits.
  const std::size_t outcomes = window_size_ + 2;
  const std::size_t columns = std::bit_ceil(outcomes);
  if (columns > 65536) throw std::invalid_argument("PoissonAliasTable: window too wide");
  column_bits_ = std::countr_zero(columns);
  column_shift_ = 64 - column_bits_;

  std::vector<double> probability(columns, 0.0);
  for (std::uint32_t i = 0; i < window_size_; ++i) {
    probability[i] = Pmf(mean, lowest_ + static_cast<int>(i));
  }
  probability[window_size_] = LowerTailSum(mean, lowest_);
  probability[window_size_ + 1] = UpperTailSum(mean, highest);
  double total = 0;
  for (const double p : probability) total += p;
  for (double& p : probability) p /= total;
  lower_tail_ = probability[window_size_];
  upper_tail_ = probability[window_size_ + 1];
  pmf_below_window_ = lowest_ > 0 ? Pmf(mean, lowest_ - 1) / total : 0;
  pmf_above_window_ = Pmf(mean, highest + 1) / total;

  // Vose's construction on probabilities scaled by the column count.
  std::vector<double> scaled(columns);
  std::vector<std::uint32_t> small, large;
  for (std::size_t i = 0; i < columns; ++i) {
    scaled[i] = probability[i] * static_cast<double>(columns);
    (scaled[i] < 1 ? small : large).push_back(static_cast<std::uint32_t>(i));
  }
  std::vector<double> keep(columns, 1.0);
  std::vector<std::uint32_t> alias(columns);
  for (std::size_t i = 0; i < columns; ++i) alias[i] = static_cast<std::uint32_t>(i);
  while (!small.empty() && !large.empty()) {
    const std::uint32_t s = small.back();
    small.pop_back();
    const std::uint32_t l = large.back();
    keep[s] = scaled[s];
    alias[s] = l;
    scaled[l] = (scaled[l] + scaled[s]) - 1;
    if (scaled[l] < 1) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left over has a scaled probability of 1 up to rounding: it keeps its column (its
  // alias is itself, so the threshold does not matter).
  entries_.resize(columns);
  for (std::size_t i = 0; i < columns; ++i) {
    const std::uint64_t threshold =
        keep[i] >= 1 ? kThresholdMask : static_cast<std::uint64_t>(std::ldexp(keep[i], 48));
    entries_[i] = (threshold << kAliasBits) | alias[i];
  }
}

double PoissonAliasTable::DrawLowerTail(SampleStream& stream) const {
  // Inversion downwards from lowest − 1, on the tail's own probability: p(k − 1) = p(k) · k / μ.
  const double u = stream.Next() * lower_tail_;
  int k = lowest_ - 1;
  double p = pmf_below_window_;
  double cumulative = p;
  while (u >= cumulative && k > 0) {
    p *= k / mean_;
    --k;
    cumulative += p;
  }
  return k;
}

double PoissonAliasTable::DrawUpperTail(SampleStream& stream) const {
  // Inversion upwards from highest + 1: p(k + 1) = p(k) · μ / (k + 1).
  const double u = stream.Next() * upper_tail_;
  int k = highest() + 1;
  double p = pmf_above_window_;
  double cumulative = p;
  while (u >= cumulative && p > 0) {
    ++k;
    p *= mean_ / k;
    cumulative += p;
  }
  return k;
}

}  // namespace celestim
