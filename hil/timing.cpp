// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/timing.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace celestim {
namespace {

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const double position = p * static_cast<double>(sorted.size() - 1);
  const auto lower = static_cast<std::size_t>(position);
  const std::size_t upper = std::min(lower + 1, sorted.size() - 1);
  const double fraction = position - static_cast<double>(lower);
  return sorted[lower] + fraction * (sorted[upper] - sorted[lower]);
}

}  // namespace

LatencySummary Summarize(std::vector<double> samples_s) {
  LatencySummary summary;
  summary.count = samples_s.size();
  if (samples_s.empty()) return summary;
  std::sort(samples_s.begin(), samples_s.end());
  summary.mean_s = std::accumulate(samples_s.begin(), samples_s.end(), 0.0) /
                   static_cast<double>(samples_s.size());
  summary.p50_s = Percentile(samples_s, 0.50);
  summary.p99_s = Percentile(samples_s, 0.99);
  summary.max_s = samples_s.back();
  return summary;
}

const std::vector<std::string>& RunTiming::StageOrder() {
  static const std::vector<std::string> order = {"render",
                                                 "warp",
                                                 "present",
                                                 "exposure",
                                                 "grab",
                                                 "verify",
                                                 "noise",
                                                 "postproc",
                                                 "encode",
                                                 "save",
                                                 "send",
                                                 "end_to_end"};
  return order;
}

void RunTiming::Record(const std::string& stage, double seconds) {
  std::lock_guard lock(mutex_);
  samples_[stage].push_back(seconds);
}

std::map<std::string, std::vector<double>> RunTiming::SamplesFrom(
    const std::map<std::string, std::size_t>& first) const {
  std::lock_guard lock(mutex_);
  std::map<std::string, std::vector<double>> out;
  for (const auto& [stage, samples] : samples_) {
    const auto it = first.find(stage);
    const std::size_t from = std::min(samples.size(), it == first.end() ? 0 : it->second);
    out[stage].assign(samples.begin() + static_cast<std::ptrdiff_t>(from), samples.end());
  }
  return out;
}

FrameCounters RunTiming::CountersSnapshot() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

void RunTiming::Start() { start_s_ = stop_s_ = SteadyNowS(); }
void RunTiming::Stop() { stop_s_ = SteadyNowS(); }

double RunTiming::EndToEndHz() const {
  const double wall = wall_s();
  return wall > 0 ? static_cast<double>(counters_.frames) / wall : 0.0;
}

std::map<std::string, LatencySummary> RunTiming::Summaries() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, LatencySummary> summaries;
  for (const auto& [stage, samples] : samples_) summaries[stage] = Summarize(samples);
  return summaries;
}

nlohmann::json RunTiming::ToJson() const {
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [stage, s] : Summaries()) {
    stages[stage] = {{"count", s.count},
                     {"mean_s", s.mean_s},
                     {"p50_s", s.p50_s},
                     {"p99_s", s.p99_s},
                     {"max_s", s.max_s}};
  }
  return {{"stages", stages},
          {"wall_s", wall_s()},
          {"end_to_end_hz", EndToEndHz()},
          {"frames", counters_.frames},
          {"skipped", counters_.skipped},
          {"dropped", counters_.dropped},
          {"mismatched", counters_.mismatched},
          {"unreadable", counters_.unreadable},
          {"camera_faults", counters_.camera_faults},
          {"reconnects", counters_.reconnects}};
}

std::string RunTiming::Table() const {
  const auto summaries = Summaries();
  std::string text = "stage        count    mean ms     p50 ms     p99 ms     max ms\n";
  char line[160];
  for (const std::string& stage : StageOrder()) {
    const auto it = summaries.find(stage);
    if (it == summaries.end()) continue;
    const LatencySummary& s = it->second;
    std::snprintf(line,
                  sizeof(line),
                  "%-10s %7zu %10.2f %10.2f %10.2f %10.2f\n",
                  stage.c_str(),
                  s.count,
                  1e3 * s.mean_s,
                  1e3 * s.p50_s,
                  1e3 * s.p99_s,
                  1e3 * s.max_s);
    text += line;
  }
  std::snprintf(line,
                sizeof(line),
                "%zu frames in %.2f s: %.2f Hz end to end; %zu skipped, %zu dropped, "
                "%zu mismatched, %zu unreadable, %zu camera faults\n",
                counters_.frames,
                wall_s(),
                EndToEndHz(),
                counters_.skipped,
                counters_.dropped,
                counters_.mismatched,
                counters_.unreadable,
                counters_.camera_faults);
  text += line;
  return text;
}

}  // namespace celestim
