// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A progress bar for long runs on standard error: redrawn in place on a terminal; otherwise (logs,
// CI, output redirected) one line for the first step, then one per 10 % and at least one every
// `quiet_period`, with rate and time left, so a long run is never silent. Thread-safe Advance().

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace celestim {

class ProgressBar {
 public:
  ProgressBar(std::string label,
              std::size_t total,
              bool enabled = true,
              std::chrono::duration<double> quiet_period = std::chrono::seconds(30));
  ~ProgressBar();
  void Advance(std::size_t steps = 1);
  void Finish();

 private:
  void Draw(std::size_t done, bool final_line);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool is_terminal_;
  std::atomic<std::size_t> done_{0};
  std::size_t last_decile_ = 0;
  bool finished_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::duration<double> quiet_period_;
  std::chrono::steady_clock::time_point last_line_;
};

}  // namespace celestim
