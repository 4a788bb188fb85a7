// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// `celestim display show` and `celestim display list`: a slide show of image files on the
// bench monitor, and the monitors with their modes.

#include <cstddef>
#include <string>
#include <vector>

#include "display/display.h"

namespace celestim {

struct DisplayShowOptions {
  std::vector<std::string> images;  // 8- or 16-bit single-channel files, shown in this order
  std::string config_path;          // display config (display/display_config.h); "" for defaults
  std::string monitor;              // index or name; "" = the config's, else "0"
  double fps = 1.0;                 // images per second: each stays on screen 1/fps s
  bool loop = false;                // repeat until Escape, window close, Ctrl-C or max_duration_s
  double max_duration_s = 0;        // stop after this long; 0 = no limit
  bool windowed = false;            // a window instead of full screen (development)
  int bits = 0;                     // 8 or 10 bits per channel; 0 = the config's, else 8
  bool markers = false;             // draw frame markers (layout from the config)

  void Check() const;
};

// Present-to-present intervals and show-to-presented latencies of a run of frames.
struct TimingStats {
  std::size_t frames = 0;
  double frames_per_s = 0;  // (frames − 1) / (last presented − first presented)
  double interval_mean_s = 0, interval_min_s = 0, interval_max_s = 0, interval_std_s = 0;
  double latency_mean_s = 0, latency_p50_s = 0, latency_p95_s = 0, latency_max_s = 0;
};
TimingStats ComputeTimingStats(const std::vector<PresentTiming>& timings);

struct DisplayShowReport {
  std::string display;  // Display::Describe()
  std::vector<PresentTiming> timings;
  bool stopped_by_user = false;  // Escape, window close or Ctrl-C before the end
  TimingStats stats;
};

// Loads and checks every image first (an unreadable, colour or too large image is an InputError
// naming the file, before anything is shown), opens the display, shows the images at `fps`
// (frame ids 0, 1, 2, … in showing order) and returns when done. Throws InputError without a
// display or with bad options.
DisplayShowReport ShowImageSequence(const DisplayShowOptions& options);

// The two commands: run, print a summary on standard output, return the exit code (0).
int RunDisplayShow(const DisplayShowOptions& options);
int RunDisplayList();

}  // namespace celestim
