// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/x11_support.h"

#define GLFW_INCLUDE_NONE
#include <GL/glx.h>
#include <GL/glxext.h>
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#define GLFW_EXPOSE_NATIVE_GLX
#include <GLFW/glfw3native.h>
#include <X11/Xutil.h>

#include <unistd.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

namespace celestim::display_internal {
namespace {

// The CLI's exit status for a device fault (apps/command_registry.h kExitDeviceFault): the
// display is a device of the bench.
constexpr int kDisplayLostExit = 4;

bool HasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == ' ' || p[n] == '\0';
    if (starts && ends) return true;
  }
  return false;
}

// Scales an m-bit field value to `bits`, rounding to nearest.
std::uint16_t ScaleField(unsigned long value, int field_bits, int bits) {
  if (field_bits == bits) return static_cast<std::uint16_t>(value);
  const unsigned long in_max = (1ul << field_bits) - 1, out_max = (1ul << bits) - 1;
  return static_cast<std::uint16_t>((2 * value * out_max + in_max) / (2 * in_max));
}

// Async-signal-safe enough for Xlib's I/O error path: write(2) and _exit(2) only.
int OnDisplayLost(Display* display) {
  const char* name = display != nullptr ? DisplayString(display) : nullptr;
  const char* head = "[error] display lost: the X server ";
  const char* tail =
      " went away (it was stopped, crashed or the session ended): the run stopped here; every "
      "sample written so far is complete, and the same command resumes once the display is "
      "back\n";
  (void)!write(STDERR_FILENO, head, std::strlen(head));
  if (name != nullptr) (void)!write(STDERR_FILENO, name, std::strlen(name));
  (void)!write(STDERR_FILENO, tail, std::strlen(tail));
  _exit(kDisplayLostExit);
}

}  // namespace

void InstallDisplayLostHandler() {
  static std::once_flag once;
  std::call_once(once, [] { XSetIOErrorHandler(OnDisplayLost); });
}

SwapCounters::SwapCounters(GLFWwindow* window) {
  Display* display = glfwGetX11Display();
  const GLXWindow drawable = glfwGetGLXWindow(window);
  if (display == nullptr || drawable == 0) return;
  if (!HasExtension(glXQueryExtensionsString(display, DefaultScreen(display)),
                    "GLX_OML_sync_control")) {
    return;
  }
  display_ = display;
  drawable_ = drawable;
  get_sync_values_ = reinterpret_cast<void*>(
      glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glXGetSyncValuesOML")));
}

bool SwapCounters::Query(std::int64_t* ust_us, std::int64_t* msc, std::int64_t* sbc) const {
  if (get_sync_values_ == nullptr) return false;
  auto get = reinterpret_cast<PFNGLXGETSYNCVALUESOMLPROC>(get_sync_values_);
  return get(static_cast<Display*>(display_), drawable_, ust_us, msc, sbc) != False;
}

cv::Mat CaptureXScreen(GLFWwindow* window, const cv::Rect& region, int bits) {
  Display* display = glfwGetX11Display();
  int window_x = 0, window_y = 0;
  glfwGetWindowPos(window, &window_x, &window_y);
  // The root window shows what is really on the screen, including anything covering ours.
  const Window root = DefaultRootWindow(display);
  XSync(display, False);
  XImage* image = XGetImage(display,
                            root,
                            window_x + region.x,
                            window_y + region.y,
                            static_cast<unsigned>(region.width),
                            static_cast<unsigned>(region.height),
                            AllPlanes,
                            ZPixmap);
  if (image == nullptr) {
    throw std::runtime_error("XGetImage of the screen region failed");
  }
  const unsigned long masks[3] = {image->red_mask, image->green_mask, image->blue_mask};
  int shifts[3], widths[3];
  for (int c = 0; c < 3; ++c) {
    shifts[c] = std::countr_zero(masks[c]);
    widths[c] = std::popcount(masks[c]);
  }
  cv::Mat out(region.height, region.width, CV_16UC3);
  for (int y = 0; y < region.height; ++y) {
    auto* row = out.ptr<cv::Vec3w>(y);
    for (int x = 0; x < region.width; ++x) {
      const unsigned long pixel = XGetPixel(image, x, y);
      for (int c = 0; c < 3; ++c) {
        row[x][c] = ScaleField((pixel & masks[c]) >> shifts[c], widths[c], bits);
      }
    }
  }
  XDestroyImage(image);
  return out;
}

}  // namespace celestim::display_internal
