// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Frames per second and show-to-presented latency of the GLFW display, full screen on the first
// monitor, for a 1024² image and a screen-sized one (2560x1440 under scripts/with-display).
//   display_bench [--frames N] [--bits 8|10] [--window WxH]
// (--window: a window of that size instead of full screen, to see what the screen size costs.)
// Under Xvfb there is no vsync: the numbers are the cost of upload, drawing (llvmpipe) and the
// copy to the X screen, i.e. the display path's own overhead.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "core/errors.h"
#include "display/display.h"
#include "display/display_show.h"

namespace celestim {
namespace {

struct Row {
  std::string name;
  cv::Size size;
  int type;
  bool extras;  // LUT + dithering + frame markers
};

int Run(int frames, int bits, cv::Size window) {
  DisplayOptions options;
  options.requested_bits = bits;
  if (!window.empty()) {
    options.fullscreen = false;
    options.window_width_px = window.width;
    options.window_height_px = window.height;
  }
  std::unique_ptr<Display> display = OpenGlfwDisplay(options);
  std::printf("display: %s\n", display->Describe().c_str());
  std::printf("%d frames per row, back to back (no pacing)\n\n", frames);
  const cv::Size screen = display->size();
  const std::string full = std::to_string(screen.width) + "x" + std::to_string(screen.height);
  std::vector<Row> rows;
  if (screen != cv::Size(1024, 1024)) {
    rows.push_back({"1024x1024", {1024, 1024}, CV_8UC1, false});
    rows.push_back({"1024x1024", {1024, 1024}, CV_16UC1, false});
  }
  rows.insert(rows.end(),
              {
                  {full, screen, CV_8UC1, false},
                  {full, screen, CV_16UC1, false},
                  {full + " +LUT+dither+markers", screen, CV_16UC1, true},
              });
  std::printf("%-32s %5s %9s %9s %9s %9s %9s %11s %11s\n",
              "image",
              "input",
              "frames/s",
              "lat mean",
              "lat p50",
              "lat p95",
              "lat max",
              "show→swap",
              "swap→pres");
  std::printf(
      "%-32s %5s %9s %9s %9s %9s %9s %11s %11s\n", "", "", "", "ms", "ms", "ms", "ms", "ms", "ms");
  for (const Row& row : rows) {
    PresentationOptions p;
    if (row.extras) {
      for (int k = 0; k < 1024; ++k) p.lut.levels.push_back(std::pow(k / 1023.0, 1 / 2.2));
      p.dither = true;
      p.markers.enabled = true;
    }
    display->SetPresentation(p);
    // Two images, alternated, so that every frame uploads new pixels.
    std::vector<cv::Mat> images;
    for (int i = 0; i < 2; ++i) {
      images.emplace_back(row.size, row.type);
      cv::randu(images.back(), 0, row.type == CV_8UC1 ? 256 : 65536);
    }
    for (int i = 0; i < 3; ++i) display->Show(images[i % 2], 0);  // warm-up: allocation, JIT
    std::vector<PresentTiming> timings;
    for (int i = 0; i < frames; ++i) timings.push_back(display->Show(images[i % 2], i));
    const TimingStats s = ComputeTimingStats(timings);
    double to_swap = 0, to_present = 0;
    for (const PresentTiming& t : timings) {
      to_swap += t.swap_s - t.show_s;
      to_present += t.presented_s - t.swap_s;
    }
    std::printf("%-32s %5s %9.1f %9.2f %9.2f %9.2f %9.2f %11.2f %11.2f\n",
                row.name.c_str(),
                row.type == CV_8UC1 ? "8" : "16",
                s.frames_per_s,
                1e3 * s.latency_mean_s,
                1e3 * s.latency_p50_s,
                1e3 * s.latency_p95_s,
                1e3 * s.latency_max_s,
                1e3 * to_swap / frames,
                1e3 * to_present / frames);
  }
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  int frames = 100, bits = 8;
  cv::Size window;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--bits") == 0 && i + 1 < argc) {
      bits = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--window") == 0 && i + 1 < argc &&
               std::sscanf(argv[i + 1], "%dx%d", &window.width, &window.height) == 2) {
      ++i;
    } else {
      std::fprintf(stderr, "usage: %s [--frames N] [--bits 8|10] [--window WxH]\n", argv[0]);
      return 2;
    }
  }
  if (frames < 2) frames = 2;
  try {
    return celestim::Run(frames, bits, window);
  } catch (const celestim::InputError& e) {
    std::fprintf(stderr, "display_bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "display_bench: internal error: %s\n", e.what());
    return 1;
  }
}
