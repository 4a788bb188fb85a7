// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Internal to display/: the X11 and GLX pieces the GLFW display uses, behind plain types so that
// Xlib's macros (None, Status, Bool, …) stay inside x11_support.cpp.

#include <cstdint>
#include <opencv2/core.hpp>

struct GLFWwindow;

namespace celestim::display_internal {

// GLX_OML_sync_control counters of a window: when each buffer swap completed, in vertical
// blanks and unadjusted system time, so that "presented" is the vblank that showed the frame and
// not merely the return of a call.
class SwapCounters {
 public:
  explicit SwapCounters(GLFWwindow* window);

  bool available() const { return get_sync_values_ != nullptr; }
  // ust_us: microseconds of CLOCK_MONOTONIC (Mesa, NVIDIA) of the last vblank; msc: vblank
  // count; sbc: number of completed swaps. False when unavailable or the call failed.
  bool Query(std::int64_t* ust_us, std::int64_t* msc, std::int64_t* sbc) const;

 private:
  void* display_ = nullptr;
  unsigned long drawable_ = 0;
  void* get_sync_values_ = nullptr;
};

// Reads the X screen under a region of a window's client area (what is really on the screen,
// including anything covering the window). Through MIT-SHM when the server offers it (a local
// server): the server copies the pixels into shared memory, where XGetImage sends them over the
// socket (1440² under Xvfb: 0.7 ms against 45–60 ms). Elsewhere (a remote display) XGetImage.
class XScreenCapture {
 public:
  explicit XScreenCapture(GLFWwindow* window);
  ~XScreenCapture();
  XScreenCapture(const XScreenCapture&) = delete;
  XScreenCapture& operator=(const XScreenCapture&) = delete;

  // The grey codes under `region` as CV_16UC1, scaled to `bits` (exact when the visual has
  // that many bits per channel). Throws std::runtime_error when the read fails or when red,
  // green and blue differ somewhere (colour correction by the driver).
  cv::Mat Grey(const cv::Rect& region, int bits);
  bool shared_memory() const { return shm_usable_; }

 private:
  bool AttachShared(const cv::Size& size);
  void* ReadShared(int x, int y, const cv::Size& size);
  void ReleaseShared();

  GLFWwindow* window_;
  void* display_;
  bool shm_usable_ = false;
  void* shm_image_ = nullptr;  // XImage* of the shared segment, of shm_size_
  void* shm_info_ = nullptr;   // XShmSegmentInfo*
  cv::Size shm_size_;
};

// Installs, once per process, an Xlib I/O error handler that replaces Xlib's default ("X
// connection to :0 broken", exit 1): it says that the display was lost, that finished work is
// kept, and ends the process with exit status 4, the CLI's device fault (apps/command_registry.h).
// Xlib gives the handler no way to return to the program (it exits when the handler returns), so
// the handler exits itself; everything a bench run writes is complete-or-absent on disk, so the run
// resumes.
void InstallDisplayLostHandler();

}  // namespace celestim::display_internal
