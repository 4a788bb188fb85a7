// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Per-stage latency of a HIL run (render, warp, present, exposure, grab, verify, postproc, save,
// end_to_end), end-to-end rate and dropped / mismatched frames, as a table and as JSON.
// Thread-safe: stages on different threads record into one RunTiming.

#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace celestim {

// Seconds of std::chrono::steady_clock (the clock of displays and cameras).
inline double SteadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct LatencySummary {
  std::size_t count = 0;
  double mean_s = 0, p50_s = 0, p99_s = 0, max_s = 0;
};
// Percentiles by linear interpolation between order statistics (numpy's default).
LatencySummary Summarize(std::vector<double> samples_s);

struct FrameCounters {
  std::size_t frames = 0;         // samples completed in this run
  std::size_t skipped = 0;        // already present (resumed)
  std::size_t dropped = 0;        // given up after every retry (absent from the dataset)
  std::size_t mismatched = 0;     // grabs whose frame marker named another frame (retried)
  std::size_t unreadable = 0;     // grabs whose marker could not be decoded (retried)
  std::size_t camera_faults = 0;  // timeouts, incomplete frames, a camera gone
  std::size_t reconnects = 0;     // times the camera was opened again after it went away
};

class RunTiming {
 public:
  // Stage names in the order tables show them.
  static const std::vector<std::string>& StageOrder();

  void Record(const std::string& stage, double seconds);
  void Start();  // wall clock of the run starts (first frame)
  void Stop();
  FrameCounters& counters() { return counters_; }
  const FrameCounters& counters() const { return counters_; }
  std::mutex& mutex() { return mutex_; }

  double wall_s() const { return stop_s_ - start_s_; }
  // Completed frames per second of wall time.
  double EndToEndHz() const;
  std::map<std::string, LatencySummary> Summaries() const;
  // For monitors that read a run while it lasts (hil/run_monitor.h), each a copy under the lock:
  // the samples of every stage from index first[stage] on, and the counters.
  std::map<std::string, std::vector<double>> SamplesFrom(
      const std::map<std::string, std::size_t>& first) const;
  FrameCounters CountersSnapshot() const;
  nlohmann::json ToJson() const;
  std::string Table() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<double>> samples_;
  FrameCounters counters_;
  double start_s_ = 0, stop_s_ = 0;
};

}  // namespace celestim
