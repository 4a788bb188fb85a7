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
#include <X11/extensions/XShm.h>
#include <sys/ipc.h>
#include <sys/shm.h>

#include <unistd.h>

#include <atomic>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.h"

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

namespace {

// XShmAttach reports a refusal (a server that cannot map the segment) asynchronously, as an X
// error; this handler catches it during the attach only.
std::atomic<bool> attach_failed{false};
int OnAttachError(Display* /*display*/, XErrorEvent* /*event*/) {
  attach_failed = true;
  return 0;
}

// Per-channel tables from a pixel field to the code at `bits`.
struct ChannelTables {
  unsigned long masks[3];
  int shifts[3];
  std::vector<std::uint16_t> scaled[3];

  ChannelTables(const XImage& image, int bits) {
    masks[0] = image.red_mask;
    masks[1] = image.green_mask;
    masks[2] = image.blue_mask;
    for (int c = 0; c < 3; ++c) {
      shifts[c] = std::countr_zero(masks[c]);
      const int width = std::popcount(masks[c]);
      if (width <= 0 || width > 16) throw std::runtime_error("X screen: unsupported visual");
      scaled[c].resize(std::size_t{1} << width);
      for (std::size_t v = 0; v < scaled[c].size(); ++v) scaled[c][v] = ScaleField(v, width, bits);
    }
  }
  // False when the channels differ.
  bool Grey(unsigned long pixel, std::uint16_t& code) const {
    const std::uint16_t r = scaled[0][(pixel & masks[0]) >> shifts[0]];
    const std::uint16_t g = scaled[1][(pixel & masks[1]) >> shifts[1]];
    const std::uint16_t b = scaled[2][(pixel & masks[2]) >> shifts[2]];
    code = r;
    return r == g && r == b;
  }
};

cv::Mat GreyOf(const XImage& image, const cv::Size& size, int bits) {
  const ChannelTables tables(image, bits);
  cv::Mat out(size, CV_16UC1);
  bool grey = true;
  // 32-bit pixels in this host's byte order are read in place; anything else through XGetPixel.
  const bool direct = image.bits_per_pixel == 32 && image.byte_order == LSBFirst &&
                      std::endian::native == std::endian::little;
  for (int y = 0; y < size.height; ++y) {
    auto* row = out.ptr<std::uint16_t>(y);
    const auto* pixels = reinterpret_cast<const std::uint32_t*>(
        image.data + static_cast<std::ptrdiff_t>(y) * image.bytes_per_line);
    for (int x = 0; x < size.width; ++x) {
      const unsigned long pixel = direct ? pixels[x] : XGetPixel(const_cast<XImage*>(&image), x, y);
      grey &= tables.Grey(pixel, row[x]);
    }
  }
  if (!grey) {
    throw std::runtime_error(
        "display X screen: red, green and blue differ (driver colour correction?)");
  }
  return out;
}

}  // namespace

XScreenCapture::XScreenCapture(GLFWwindow* window)
    : window_(window), display_(glfwGetX11Display()) {
  // CELESTIM_X_CAPTURE=xgetimage forces the socket path: for an X server whose MIT-SHM
  // misbehaves, and for the tests of that path.
  const char* forced = std::getenv("CELESTIM_X_CAPTURE");
  const std::string method = forced != nullptr ? forced : "";
  if (!method.empty() && method != "shm" && method != "xgetimage") {
    throw InputError("CELESTIM_X_CAPTURE='" + method +
                     "': must be 'shm' (the default) or 'xgetimage'");
  }
  shm_usable_ =
      method != "xgetimage" && XShmQueryExtension(static_cast<Display*>(display_)) != False;
}

XScreenCapture::~XScreenCapture() { ReleaseShared(); }

void XScreenCapture::ReleaseShared() {
  auto* info = static_cast<XShmSegmentInfo*>(shm_info_);
  auto* image = static_cast<XImage*>(shm_image_);
  if (info != nullptr && info->shmaddr != nullptr) {
    XShmDetach(static_cast<Display*>(display_), info);
    XSync(static_cast<Display*>(display_), False);
    shmdt(info->shmaddr);
  }
  if (image != nullptr) {
    image->data = nullptr;  // the segment, detached above
    XDestroyImage(image);
  }
  delete info;
  shm_info_ = nullptr;
  shm_image_ = nullptr;
  shm_size_ = cv::Size();
}

// Creates the shared image of `size` and attaches its segment to the server. False (and shared
// memory is not tried again) when the server or the system refuses.
bool XScreenCapture::AttachShared(const cv::Size& size) {
  auto* display = static_cast<Display*>(display_);
  const auto give_up = [this] {
    shm_usable_ = false;
    ReleaseShared();
    return false;
  };
  const int screen = DefaultScreen(display);
  auto* info = new XShmSegmentInfo{};
  shm_info_ = info;
  XImage* image = XShmCreateImage(display,
                                  DefaultVisual(display, screen),
                                  static_cast<unsigned>(DefaultDepth(display, screen)),
                                  ZPixmap,
                                  nullptr,
                                  info,
                                  static_cast<unsigned>(size.width),
                                  static_cast<unsigned>(size.height));
  if (image == nullptr) return give_up();
  shm_image_ = image;
  info->shmid = shmget(IPC_PRIVATE,
                       static_cast<std::size_t>(image->bytes_per_line) * image->height,
                       IPC_CREAT | 0600);
  if (info->shmid < 0) return give_up();
  void* address = shmat(info->shmid, nullptr, 0);
  if (address == reinterpret_cast<void*>(-1)) {
    shmctl(info->shmid, IPC_RMID, nullptr);
    return give_up();
  }
  info->shmaddr = image->data = static_cast<char*>(address);
  info->readOnly = False;
  attach_failed = false;
  XSync(display, False);
  XErrorHandler previous = XSetErrorHandler(&OnAttachError);
  XShmAttach(display, info);
  XSync(display, False);
  XSetErrorHandler(previous);
  // Marked for removal now: the segment goes when both sides detach, even after a crash.
  shmctl(info->shmid, IPC_RMID, nullptr);
  if (attach_failed) {
    shmdt(info->shmaddr);
    info->shmaddr = nullptr;  // not attached: nothing to detach
    return give_up();
  }
  shm_size_ = size;
  return true;
}

// The shared image filled with the screen at (x, y), or nullptr when shared memory cannot be
// used here.
void* XScreenCapture::ReadShared(int x, int y, const cv::Size& size) {
  if (shm_image_ == nullptr || shm_size_ != size) {
    ReleaseShared();
    if (!AttachShared(size)) return nullptr;
  }
  auto* display = static_cast<Display*>(display_);
  auto* image = static_cast<XImage*>(shm_image_);
  if (XShmGetImage(display, DefaultRootWindow(display), image, x, y, AllPlanes) == False) {
    throw std::runtime_error("XShmGetImage of the screen region failed");
  }
  return image;
}

cv::Mat XScreenCapture::Grey(const cv::Rect& region, int bits) {
  auto* display = static_cast<Display*>(display_);
  int window_x = 0, window_y = 0;
  glfwGetWindowPos(window_, &window_x, &window_y);
  const int x = window_x + region.x;
  const int y = window_y + region.y;
  XSync(display, False);
  if (shm_usable_) {
    if (auto* image = static_cast<XImage*>(ReadShared(x, y, region.size()))) {
      return GreyOf(*image, region.size(), bits);
    }
  }
  XImage* image = XGetImage(display,
                            DefaultRootWindow(display),
                            x,
                            y,
                            static_cast<unsigned>(region.width),
                            static_cast<unsigned>(region.height),
                            AllPlanes,
                            ZPixmap);
  if (image == nullptr) throw std::runtime_error("XGetImage of the screen region failed");
  try {
    cv::Mat grey = GreyOf(*image, region.size(), bits);
    XDestroyImage(image);
    return grey;
  } catch (...) {
    XDestroyImage(image);
    throw;
  }
}

}  // namespace celestim::display_internal
