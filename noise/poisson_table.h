// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Exact Poisson draws for one fixed mean from a Walker alias table (A. J. Walker, ACM TOMS 3(3),
// 1977; built in O(n) as in M. D. Vose, IEEE TSE 17(9), 1991). One 64-bit draw does it: its top
// bits pick a column, the 48 bits after them are compared with the column's threshold.
//
// The table holds every k within half_width_sigmas·√mean (plus a margin) of the mean. The two
// tails beyond are two more outcomes of the table, with their whole probability; drawing one
// continues by inversion from the window's edge. So nothing is cut off: the probabilities are
// those of the pmf, to 2^-48 (the pmf values themselves, exp(k ln μ − μ − ln k!), are rounded
// to ≈ 1e-13 relative).

#include <cstdint>
#include <vector>

#include "core/random.h"

namespace celestim {

class PoissonAliasTable {
 public:
  // mean in (0, 1e5]; half_width_sigmas > 0 (small values make the tails common: for tests).
  explicit PoissonAliasTable(double mean, double half_width_sigmas = 6.0);

  double Draw(SampleStream& stream) const {
    const std::uint64_t bits = stream.NextBits();
    const std::uint64_t column = bits >> column_shift_;
    const std::uint64_t below = (bits >> (kAliasBits - column_bits_)) & kThresholdMask;
    const std::uint64_t entry = entries_[column];
    // Branch-free choice between the column and its alias: the comparison is a coin flip for
    // most columns, which a branch would mispredict about half the time.
    const std::uint64_t alias = entry & kAliasMask;
    const std::uint64_t keep_mask = std::uint64_t{0} - std::uint64_t{below < (entry >> kAliasBits)};
    const auto outcome = static_cast<std::uint32_t>(alias ^ ((column ^ alias) & keep_mask));
    if (outcome < window_size_) return static_cast<double>(lowest_ + static_cast<int>(outcome));
    return outcome == window_size_ ? DrawLowerTail(stream) : DrawUpperTail(stream);
  }

  double mean() const { return mean_; }
  // The tabulated window [lowest, highest] and the probability outside it on either side.
  int lowest() const { return lowest_; }
  int highest() const { return lowest_ + static_cast<int>(window_size_) - 1; }
  double lower_tail_probability() const { return lower_tail_; }
  double upper_tail_probability() const { return upper_tail_; }
  std::size_t columns() const { return entries_.size(); }

 private:
  // A column's entry: its threshold (48 bits) above its alias (16 bits), one load a draw. The
  // threshold's 2^-48 resolution is below the rounding of the pmf values themselves.
  static constexpr int kAliasBits = 16;
  static constexpr std::uint64_t kAliasMask = (std::uint64_t{1} << kAliasBits) - 1;
  static constexpr std::uint64_t kThresholdMask = (std::uint64_t{1} << 48) - 1;

  double DrawLowerTail(SampleStream& stream) const;
  double DrawUpperTail(SampleStream& stream) const;

  double mean_ = 0;
  int lowest_ = 0;
  std::uint32_t window_size_ = 0;  // outcomes window_size_ and window_size_ + 1 are the tails
  int column_bits_ = 0;            // log2(columns) ≤ kAliasBits
  int column_shift_ = 0;           // 64 − column_bits_
  double lower_tail_ = 0, upper_tail_ = 0;
  double pmf_below_window_ = 0, pmf_above_window_ = 0;  // p(lowest − 1), p(highest + 1)
  // A draw's 48 bits after the column's keep the column below its threshold, else take its alias.
  std::vector<std::uint64_t> entries_;
};

}  // namespace celestim
