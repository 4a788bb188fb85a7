// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/display_show.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>

#include "core/errors.h"
#include "core/image_io.h"
#include "display/display_config.h"

namespace celestim {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;

void OnInterrupt(int) { g_interrupted = 1; }

// Ctrl-C ends a looping show cleanly (summary printed, window closed) instead of killing it.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    previous_ = std::signal(SIGINT, OnInterrupt);
  }
  ~InterruptGuard() { std::signal(SIGINT, previous_); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_)(int) = SIG_DFL;
};

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (v[i + 1] - v[i]) * (pos - static_cast<double>(i));
}

}  // namespace

void DisplayShowOptions::Check() const {
  if (images.empty()) throw InputError("display show: no image given");
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000) {
    throw InputError("display show: --fps must be in (0, 1000], not " + std::to_string(fps));
  }
  if (!std::isfinite(max_duration_s) || max_duration_s < 0) {
    throw InputError("display show: maximum duration must be ≥ 0 s, not " +
                     std::to_string(max_duration_s));
  }
  if (bits != 0 && bits != 8 && bits != 10) {
    throw InputError("display show: --bits must be 8 or 10, not " + std::to_string(bits));
  }
}

TimingStats ComputeTimingStats(const std::vector<PresentTiming>& timings) {
  TimingStats s;
  s.frames = timings.size();
  if (timings.empty()) return s;
  std::vector<double> intervals, latencies;
  for (const PresentTiming& t : timings) {
    latencies.push_back(t.LatencyS());
    if (std::isfinite(t.interval_s)) intervals.push_back(t.interval_s);
  }
  double sum = 0;
  for (double l : latencies) sum += l;
  s.latency_mean_s = sum / static_cast<double>(latencies.size());
  s.latency_p50_s = Percentile(latencies, 0.5);
  s.latency_p95_s = Percentile(latencies, 0.95);
  s.latency_max_s = *std::max_element(latencies.begin(), latencies.end());
  if (!intervals.empty()) {
    double isum = 0, isq = 0;
    for (double i : intervals) isum += i;
    s.interval_mean_s = isum / static_cast<double>(intervals.size());
    for (double i : intervals) isq += (i - s.interval_mean_s) * (i - s.interval_mean_s);
    s.interval_std_s = std::sqrt(isq / static_cast<double>(intervals.size()));
    s.interval_min_s = *std::min_element(intervals.begin(), intervals.end());
    s.interval_max_s = *std::max_element(intervals.begin(), intervals.end());
  }
  const double span = timings.back().presented_s - timings.front().presented_s;
  if (timings.size() > 1 && span > 0)
    s.frames_per_s = static_cast<double>(timings.size() - 1) / span;
  return s;
}

DisplayShowReport ShowImageSequence(const DisplayShowOptions& options) {
  options.Check();
  DisplayOptions display_options =
      options.config_path.empty() ? DisplayOptions{} : LoadDisplayConfig(options.config_path);
  if (!options.monitor.empty()) display_options.monitor = options.monitor;
  if (options.bits != 0) display_options.requested_bits = options.bits;
  if (options.windowed) display_options.fullscreen = false;
  if (options.markers) display_options.presentation.markers.enabled = true;

  std::vector<cv::Mat> images;
  for (const std::string& path : options.images) {
    cv::Mat image = ReadImage(path);
    CheckDisplayImage(image, path);
    images.push_back(std::move(image));
  }
  if (display_options.fullscreen == false) {
    // A development window as large as the largest image, unless the config sets its size.
    if (options.config_path.empty()) {
      for (const cv::Mat& image : images) {
        display_options.window_width_px = std::max(display_options.window_width_px, image.cols);
        display_options.window_height_px = std::max(display_options.window_height_px, image.rows);
      }
    }
  }
  std::unique_ptr<Display> display = OpenGlfwDisplay(display_options);
  for (std::size_t i = 0; i < images.size(); ++i) {
    try {
      ImageOrigin(images[i].size(), display->size(), display->presentation());
    } catch (const InputError& e) {
      throw InputError(options.images[i] + ": " + e.what());
    }
  }

  DisplayShowReport report;
  report.display = display->Describe();
  InterruptGuard interrupt_guard;
  const double period_s = 1.0 / options.fps;
  const double start_s = NowS();
  std::uint32_t frame_id = 0;
  bool done = false;
  while (!done) {
    for (const cv::Mat& image : images) {
      report.timings.push_back(display->Show(image, frame_id));
      ++frame_id;
      // Next frame on a fixed schedule from the start, so that per-frame costs do not add up.
      double next_s = start_s + frame_id * period_s;
      if (options.max_duration_s > 0 && next_s - start_s >= options.max_duration_s) {
        next_s = start_s + options.max_duration_s;
        done = true;
      }
      // Short holds, so that Ctrl-C is seen within 0.1 s even at low frame rates.
      bool open = true;
      for (double left = next_s - NowS(); open && !g_interrupted && left > 0;
           left = next_s - NowS()) {
        open = display->Hold(std::min(left, 0.1));
      }
      if (!open || g_interrupted) {
        report.stopped_by_user = true;
        done = true;
      }
      if (done) break;
    }
    if (!options.loop) done = true;
  }
  display->Close();
  report.stats = ComputeTimingStats(report.timings);
  return report;
}

int RunDisplayShow(const DisplayShowOptions& options) {
  const DisplayShowReport report = ShowImageSequence(options);
  const TimingStats& s = report.stats;
  std::printf("celestim display: %zu frames of %zu images on %s%s\n",
              s.frames,
              options.images.size(),
              report.display.c_str(),
              report.stopped_by_user ? " (stopped)" : "");
  if (s.frames > 1) {
    std::printf(
        "  present-to-present: mean %.3f ms, min %.3f, max %.3f, std %.3f (%.2f frames/s)\n",
        1e3 * s.interval_mean_s,
        1e3 * s.interval_min_s,
        1e3 * s.interval_max_s,
        1e3 * s.interval_std_s,
        s.frames_per_s);
  }
  if (s.frames > 0) {
    std::printf("  show-to-presented: mean %.3f ms, p50 %.3f, p95 %.3f, max %.3f\n",
                1e3 * s.latency_mean_s,
                1e3 * s.latency_p50_s,
                1e3 * s.latency_p95_s,
                1e3 * s.latency_max_s);
  }
  return 0;
}

int RunDisplayList() {
  std::fputs(FormatMonitorList(ListMonitors()).c_str(), stdout);
  return 0;
}

}  // namespace celestim
