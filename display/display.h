// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The display of the optical bench: the monitor behind the collimator. A Display puts every
// image pixel on exactly one screen pixel (display/presentation.h says how codes are formed),
// and Show() returns once the frame is on screen, with its timing, so that the camera grab that
// follows is known to show it.
//
// OpenGlfwDisplay() is the real one (GLFW 3 + OpenGL 3.3 core); MockDisplay (mocks/) presents
// into an in-memory screen with a physical emission model.
//
// Thread safety: a GLFW display must be opened, used and closed on one thread, and GLFW wants
// that to be the process's main thread on some platforms. Only one GLFW display at a time.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "display/presentation.h"

namespace celestim {

struct VideoMode {
  int width_px = 0;
  int height_px = 0;
  int refresh_hz = 0;  // 0 when the system does not say (Xvfb reports a nominal rate)
  int red_bits = 0;
  int green_bits = 0;
  int blue_bits = 0;
};

struct MonitorInfo {
  int index = 0;  // 0 is the primary monitor
  std::string name;
  int x_px = 0;  // position on the virtual desktop
  int y_px = 0;
  int physical_width_mm = 0;  // as reported by EDID (0 when unknown)
  int physical_height_mm = 0;
  VideoMode current_mode;
  std::vector<VideoMode> modes;
};

// How the frame's on-screen time was obtained.
enum class PresentClock {
  kSwapCounter,  // GLX_OML_sync_control: the vertical blank at which the swap completed
  kFinish,       // glFinish() after the swap returned (no swap counters: e.g. Xvfb)
  kSimulated,    // a mock display's simulated clock
};

// Times are seconds of std::chrono::steady_clock (CLOCK_MONOTONIC on Linux, the clock of
// camera drivers' timestamps).
struct PresentTiming {
  std::uint32_t frame_id = 0;
  double show_s = 0;       // Show() called
  double swap_s = 0;       // buffer swap issued (after upload, drawing and pacing)
  double presented_s = 0;  // frame on screen
  // presented_s minus the previous frame's (NaN for the first frame of a display).
  double interval_s = 0;
  std::int64_t vblank_count = -1;  // media stream counter of the swap (kSwapCounter only)
  PresentClock clock = PresentClock::kFinish;

  double LatencyS() const { return presented_s - show_s; }
};

enum class CaptureSource {
  kNone,
  kBackBuffer,  // glReadPixels of the back buffer before the swap (what OpenGL drew)
  kXScreen,     // XGetImage of the X screen after the swap (what the X server shows)
};

struct DisplayOptions {
  // Monitor index ("0" is the primary monitor) or name (as `celestim display list` shows).
  std::string monitor = "0";
  // Full-screen at the monitor's native mode (its largest; the current refresh rate when that
  // mode has it), or a window of window_width_px × window_height_px for development.
  bool fullscreen = true;
  int window_width_px = 1024;
  int window_height_px = 1024;
  // Bits per channel asked of the framebuffer: 8, or 10 for a 30-bit screen. bit_depth() says
  // what was granted.
  int requested_bits = 8;
  bool vsync = true;
  // Pacing: each Show() presents no sooner than this after the previous frame. Swap throttling
  // by vsync is not relied upon (Xvfb and some compositors do not throttle).
  double min_frame_interval_s = 0;
  bool hide_cursor = true;
  // Read the frame back on each Show() (tests and self-checks; costs a read of the region).
  CaptureSource capture = CaptureSource::kNone;
  cv::Rect capture_region;  // screen pixels; empty: the whole screen
  PresentationOptions presentation;

  void Check() const;
};

class Display {
 public:
  virtual ~Display() = default;

  virtual int width_px() const = 0;
  virtual int height_px() const = 0;
  cv::Size size() const { return {width_px(), height_px()}; }
  // Bits per channel of the screen's drive codes.
  virtual int bit_depth() const = 0;
  // Nominal refresh rate (Hz), 0 when unknown.
  virtual double refresh_hz() const = 0;
  // One line: monitor, mode, depth, renderer.
  virtual std::string Describe() const = 0;

  // Changes placement, LUT, dithering, background and markers for the following frames.
  // Throws InputError for bad options.
  virtual void SetPresentation(const PresentationOptions& options) = 0;
  virtual const PresentationOptions& presentation() const = 0;

  // Shows a CV_8UC1 or CV_16UC1 image and returns after it is on screen. Throws InputError for
  // an unsupported image, one that does not fit, or a monitor that was disconnected.
  virtual PresentTiming Show(const cv::Mat& image, std::uint32_t frame_id) = 0;

  // Keeps the current frame on screen for `seconds` while handling window events (redrawing
  // when the window system asks). Returns false when the user asked to close the window
  // (Escape, window close).
  virtual bool Hold(double seconds) = 0;

  // Drive codes (CV_16UC1) of the last frame as captured (DisplayOptions::capture and
  // capture_region), or empty when nothing was captured.
  virtual cv::Mat LastFrame() const = 0;

  virtual void Close() = 0;
};

// Opens the GLFW display. Throws InputError when there is no display (DISPLAY unset or
// unusable), no monitor, the monitor is not found, or no suitable OpenGL context can be made:
// the message names the problem.
std::unique_ptr<Display> OpenGlfwDisplay(const DisplayOptions& options);

// Monitors and their modes. Throws InputError when there is no display.
std::vector<MonitorInfo> ListMonitors();
// Text for `celestim display list`.
std::string FormatMonitorList(const std::vector<MonitorInfo>& monitors);

}  // namespace celestim
