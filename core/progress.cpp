// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace celestim {

ProgressBar::ProgressBar(std::string label,
                         std::size_t total,
                         bool enabled,
                         std::chrono::duration<double> quiet_period)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled && total > 0),
      is_terminal_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      quiet_period_(quiet_period),
      last_line_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Advance(std::size_t steps) {
  const std::size_t done = done_.fetch_add(steps) + steps;
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  const std::size_t decile = done * 10 / total_;
  const auto now = std::chrono::steady_clock::now();
  const bool first = done == steps;  // the first Advance: the run has started
  if (is_terminal_ || first || decile > last_decile_ || now - last_line_ >= quiet_period_) {
    last_decile_ = decile;
    last_line_ = now;
    Draw(done, false);
  }
}

void ProgressBar::Finish() {
  std::lock_guard lock(mutex_);
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (is_terminal_) Draw(done_.load(), true);
}

void ProgressBar::Draw(std::size_t done, bool final_line) {
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = static_cast<double>(done) / static_cast<double>(total_);
  const double left_s = done > 0 ? elapsed_s * (1.0 / fraction - 1.0) : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr,
               "%s%s [%s] %zu/%zu  %.1f s elapsed, %.1f s left%s",
               is_terminal_ ? "\r" : "",
               label_.c_str(),
               bar.c_str(),
               done,
               total_,
               elapsed_s,
               left_s,
               is_terminal_ && !final_line ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace celestim
