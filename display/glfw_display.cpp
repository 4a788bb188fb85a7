// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The GLFW 3 + OpenGL 3.3 core display. One full-screen triangle per frame; the fragment shader
// maps each screen pixel to an image texel with texelFetch (integer texture, no sampling, no
// filtering), looks its drive code up in an integer table (the LUT, quantisation and dithering
// of display/presentation.h, built on the CPU) and draws the frame marker from a uniform bit
// mask. So the drawn codes are exactly those of ComposeScreenCodes().

#define GLFW_INCLUDE_NONE
#include <GL/glcorearb.h>
#include <GLFW/glfw3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/errors.h"
#include "display/display.h"
#include "display/frame_marker.h"
#include "display/x11_support.h"

namespace celestim {
namespace {

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---- GLFW library: initialised while anything uses it ---------------------------------------

class GlfwDisplay;

std::mutex g_glfw_mutex;
int g_glfw_users = 0;
std::string g_glfw_last_error;
std::vector<GlfwDisplay*> g_open_displays;

void OnGlfwError(int /*code*/, const char* description) {
  g_glfw_last_error = description != nullptr ? description : "unknown GLFW error";
}

std::string TakeGlfwError() {
  std::string e = g_glfw_last_error.empty() ? "no details" : g_glfw_last_error;
  g_glfw_last_error.clear();
  return e;
}

void OnMonitorEvent(GLFWmonitor* monitor, int event);

// Initialises GLFW, or throws InputError naming why there is no display.
void AcquireGlfw() {
  std::lock_guard<std::mutex> lock(g_glfw_mutex);
  if (g_glfw_users > 0) {
    ++g_glfw_users;
    return;
  }
  // Checked first: GLFW would only say "Failed to open display", which hides the usual cause.
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == '\0') && (wayland == nullptr || *wayland == '\0')) {
    throw InputError(
        "no display: DISPLAY is not set (run on the bench's X session, or under "
        "scripts/with-display)");
  }
  glfwSetErrorCallback(OnGlfwError);
  g_glfw_last_error.clear();
  if (glfwInit() != GLFW_TRUE) {
    throw InputError("no display: cannot open display '" +
                     std::string(display != nullptr ? display : wayland) + "' (" + TakeGlfwError() +
                     ")");
  }
  glfwSetMonitorCallback(OnMonitorEvent);
  // GLFW 3.3 on X11 (Debian's libglfw3): the X server's loss is a device fault, not Xlib's exit.
  if (display != nullptr && *display != '\0') display_internal::InstallDisplayLostHandler();
  g_glfw_users = 1;
}

void ReleaseGlfw() {
  std::lock_guard<std::mutex> lock(g_glfw_mutex);
  if (--g_glfw_users == 0) glfwTerminate();
}

struct GlfwUser {
  GlfwUser() { AcquireGlfw(); }
  ~GlfwUser() { ReleaseGlfw(); }
  GlfwUser(const GlfwUser&) = delete;
  GlfwUser& operator=(const GlfwUser&) = delete;
};

VideoMode ToVideoMode(const GLFWvidmode& m) {
  return VideoMode{m.width, m.height, m.refreshRate, m.redBits, m.greenBits, m.blueBits};
}

std::string MonitorName(GLFWmonitor* monitor) {
  const char* name = glfwGetMonitorName(monitor);
  return name != nullptr ? name : "";
}

std::string MonitorListText(GLFWmonitor** monitors, int count) {
  std::string text = std::to_string(count) + (count == 1 ? " monitor:" : " monitors:");
  for (int i = 0; i < count; ++i) {
    text += (i ? ", " : " ") + std::to_string(i) + " '" + MonitorName(monitors[i]) + "'";
  }
  return text;
}

bool IsIndex(const std::string& s) {
  return !s.empty() && s.size() < 6 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

GLFWmonitor* SelectMonitor(const std::string& spec, int* index) {
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  if (monitors == nullptr || count == 0) {
    const char* display = std::getenv("DISPLAY");
    throw InputError("no monitor found on display '" +
                     std::string(display != nullptr ? display : "") + "'");
  }
  if (IsIndex(spec)) {
    const int i = std::stoi(spec);
    if (i >= count) {
      throw InputError("monitor " + spec + " not found (" + MonitorListText(monitors, count) + ")");
    }
    *index = i;
    return monitors[i];
  }
  for (int i = 0; i < count; ++i) {
    if (MonitorName(monitors[i]) == spec) {
      *index = i;
      return monitors[i];
    }
  }
  throw InputError("monitor '" + spec + "' not found (" + MonitorListText(monitors, count) + ")");
}

// The native mode: the largest; at the current refresh rate when that mode offers it, so that
// the monitor does not change its timing for nothing.
GLFWvidmode NativeMode(GLFWmonitor* monitor) {
  const GLFWvidmode* current = glfwGetVideoMode(monitor);
  int count = 0;
  const GLFWvidmode* modes = glfwGetVideoModes(monitor, &count);
  if (modes == nullptr || count == 0) {
    if (current == nullptr) throw InputError("monitor '" + MonitorName(monitor) + "' has no mode");
    return *current;
  }
  GLFWvidmode best = modes[0];
  auto area = [](const GLFWvidmode& m) { return static_cast<long>(m.width) * m.height; };
  auto bits = [](const GLFWvidmode& m) { return m.redBits + m.greenBits + m.blueBits; };
  for (int i = 0; i < count; ++i) {
    const GLFWvidmode& m = modes[i];
    const bool same_size = area(m) == area(best);
    const bool at_current_rate = current != nullptr && m.refreshRate == current->refreshRate;
    const bool best_at_current_rate =
        current != nullptr && best.refreshRate == current->refreshRate;
    if (area(m) > area(best) || (same_size && at_current_rate && !best_at_current_rate) ||
        (same_size && at_current_rate == best_at_current_rate &&
         (bits(m) > bits(best) || (bits(m) == bits(best) && m.refreshRate > best.refreshRate)))) {
      best = m;
    }
  }
  return best;
}

// ---- OpenGL entry points (loaded through GLFW: no loader library) ----------------------------

#define CELESTIM_GL_FUNCTIONS(X)                     \
  X(PFNGLGETSTRINGPROC, GetString)                   \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)               \
  X(PFNGLGETERRORPROC, GetError)                     \
  X(PFNGLVIEWPORTPROC, Viewport)                     \
  X(PFNGLDISABLEPROC, Disable)                       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)               \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                 \
  X(PFNGLREADPIXELSPROC, ReadPixels)                 \
  X(PFNGLFINISHPROC, Finish)                         \
  X(PFNGLGENTEXTURESPROC, GenTextures)               \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)         \
  X(PFNGLBINDTEXTUREPROC, BindTexture)               \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)           \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                 \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)           \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)           \
  X(PFNGLCREATESHADERPROC, CreateShader)             \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)             \
  X(PFNGLCOMPILESHADERPROC, CompileShader)           \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)               \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)     \
  X(PFNGLDELETESHADERPROC, DeleteShader)             \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)           \
  X(PFNGLATTACHSHADERPROC, AttachShader)             \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)               \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)             \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)   \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)           \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                 \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation) \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                   \
  X(PFNGLUNIFORM2IPROC, Uniform2i)                   \
  X(PFNGLUNIFORM4IPROC, Uniform4i)                   \
  X(PFNGLUNIFORM1UIPROC, Uniform1ui)                 \
  X(PFNGLUNIFORM1UIVPROC, Uniform1uiv)               \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)       \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)       \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                 \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)       \
  X(PFNGLGETFRAMEBUFFERATTACHMENTPARAMETERIVPROC, GetFramebufferAttachmentParameteriv)

struct Gl {
#define CELESTIM_GL_MEMBER(type, name) type name = nullptr;
  CELESTIM_GL_FUNCTIONS(CELESTIM_GL_MEMBER)
#undef CELESTIM_GL_MEMBER

  void Load() {
#define CELESTIM_GL_LOAD(type, name)                             \
  name = reinterpret_cast<type>(glfwGetProcAddress("gl" #name)); \
  if (name == nullptr) throw InputError("OpenGL function gl" #name " is not available");
    CELESTIM_GL_FUNCTIONS(CELESTIM_GL_LOAD)
#undef CELESTIM_GL_LOAD
  }
};

constexpr const char* kVertexShader = R"(#version 330 core
// One triangle covering the viewport; no vertex data.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
uniform usampler2D u_image;      // input codes, row 0 = top image row
uniform usampler2D u_table;      // drive-code table, 256 entries per row
uniform ivec2 u_image_origin;    // screen pixel of image texel (0, 0), y down
uniform ivec2 u_image_size;
uniform int u_screen_height;
uniform uint u_fraction_bits;    // 0, or 6 with dithering
uniform uint u_output_max;       // 2^bits - 1
uniform uint u_background;       // drive code outside the image
uniform ivec4 u_marker;          // x, y (screen, y down), cell px (0 = off), unused
uniform uint u_marker_bits[5];   // 140 cells, row-major, bit i of word i / 32
out vec4 frag_color;

uint Bayer8(ivec2 p) {
  uint x = uint(p.x), y = uint(p.y), v = 0u;
  for (int bit = 0; bit < 3; ++bit) {
    v = (v << 1) | (((x ^ y) >> bit) & 1u);
    v = (v << 1) | ((y >> bit) & 1u);
  }
  return v;
}

void main() {
  ivec2 p = ivec2(int(gl_FragCoord.x), u_screen_height - 1 - int(gl_FragCoord.y));
  uint code = u_background;
  int cell = u_marker.z;
  ivec2 m = p - u_marker.xy;
  if (cell > 0 && m.x >= 0 && m.y >= 0 && m.x < 14 * cell && m.y < 10 * cell) {
    int i = (m.y / cell) * 14 + m.x / cell;
    code = ((u_marker_bits[i >> 5] >> uint(i & 31)) & 1u) * u_output_max;
  } else {
    ivec2 t = p - u_image_origin;
    if (all(greaterThanEqual(t, ivec2(0))) && all(lessThan(t, u_image_size))) {
      uint v = texelFetch(u_image, t, 0).r;
      uint e = texelFetch(u_table, ivec2(int(v & 255u), int(v >> 8)), 0).r;
      code = u_fraction_bits == 0u ? e : (e + Bayer8(p)) >> u_fraction_bits;
    }
  }
  float level = float(code) / float(u_output_max);
  frag_color = vec4(level, level, level, 1.0);
}
)";

// ---- The display ------------------------------------------------------------------------------

class GlfwDisplay final : public Display {
 public:
  explicit GlfwDisplay(const DisplayOptions& options);
  ~GlfwDisplay() override { Close(); }

  int width_px() const override { return width_; }
  int height_px() const override { return height_; }
  int bit_depth() const override { return bits_; }
  double refresh_hz() const override { return refresh_hz_; }
  std::string Describe() const override { return description_; }
  void SetPresentation(const PresentationOptions& options) override;
  const PresentationOptions& presentation() const override { return options_.presentation; }
  PresentTiming Show(const cv::Mat& image, std::uint32_t frame_id) override;
  bool Hold(double seconds) override;
  cv::Mat LastFrame() const override { return last_frame_; }
  void Close() override;

  void OnMonitorDisconnected(GLFWmonitor* monitor) {
    if (monitor == monitor_) monitor_lost_ = true;
  }

 private:
  void CreateWindow();
  void CreateGlObjects();
  void UploadImage(const cv::Mat& image);
  void UploadTable(int input_bits);
  void Draw();
  cv::Mat ReadBackBuffer(const cv::Rect& region);
  void CheckUsable();
  void MakeCurrent() {
    if (glfwGetCurrentContext() != window_) glfwMakeContextCurrent(window_);
  }
  void CheckGl(const char* where);
  double PresentedTime(std::int64_t sbc_before, std::int64_t* msc, PresentClock* clock);

  DisplayOptions options_;
  GlfwUser glfw_;
  GLFWmonitor* monitor_ = nullptr;
  int monitor_index_ = 0;
  std::string monitor_name_;
  GLFWwindow* window_ = nullptr;
  Gl gl_;
  int width_ = 0, height_ = 0, bits_ = 8;
  double refresh_hz_ = 0;
  std::string description_;
  bool monitor_lost_ = false;
  bool refresh_requested_ = false;

  GLuint program_ = 0, vao_ = 0, image_texture_ = 0, table_textures_[2] = {0, 0};
  bool table_valid_[2] = {false, false};
  struct {
    GLint image_origin, image_size, screen_height, fraction_bits, output_max, background, marker,
        marker_bits;
  } uniforms_{};
  cv::Size texture_size_;
  int texture_type_ = -1;

  // The frame being shown, to redraw it when the window system asks.
  bool has_frame_ = false;
  int frame_input_bits_ = 8;
  cv::Point frame_origin_;
  cv::Size frame_size_;
  std::uint32_t frame_id_ = 0;

  std::unique_ptr<display_internal::SwapCounters> swap_counters_;
  std::unique_ptr<display_internal::XScreenCapture> x_capture_;  // for CaptureSource::kXScreen
  bool swap_counters_usable_ = false;
  double last_presented_s_ = std::numeric_limits<double>::quiet_NaN();
  cv::Mat last_frame_;
};

void OnMonitorEvent(GLFWmonitor* monitor, int event) {
  if (event != GLFW_DISCONNECTED) return;
  for (GlfwDisplay* d : g_open_displays) d->OnMonitorDisconnected(monitor);
}

GlfwDisplay::GlfwDisplay(const DisplayOptions& options) : options_(options) {
  options_.Check();
  monitor_ = SelectMonitor(options_.monitor, &monitor_index_);
  monitor_name_ = MonitorName(monitor_);
  try {
    CreateWindow();
    // A defined (background) screen from the start, and the shader compiled now (llvmpipe
    // compiles at the first draw) instead of delaying the first real frame.
    has_frame_ = true;
    Draw();
    glfwSwapBuffers(window_);
    gl_.Finish();
  } catch (...) {
    Close();
    throw;
  }
  g_open_displays.push_back(this);
}

void GlfwDisplay::CreateWindow() {
  const GLFWvidmode mode = NativeMode(monitor_);
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const int bits = options_.requested_bits;
  glfwWindowHint(GLFW_RED_BITS, bits);
  glfwWindowHint(GLFW_GREEN_BITS, bits);
  glfwWindowHint(GLFW_BLUE_BITS, bits);
  // Alpha is never used; a 30-bit visual has only 2 alpha bits, so alpha must not weigh in.
  glfwWindowHint(GLFW_ALPHA_BITS, GLFW_DONT_CARE);
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  glfwWindowHint(GLFW_STENCIL_BITS, 0);
  glfwWindowHint(GLFW_SAMPLES, 0);
  glfwWindowHint(GLFW_SRGB_CAPABLE, GLFW_FALSE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
  // A full-screen window that iconifies when it loses focus would leave the bench dark.
  glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_FALSE);
  glfwWindowHint(GLFW_REFRESH_RATE, mode.refreshRate > 0 ? mode.refreshRate : GLFW_DONT_CARE);
  const char* title = "celestim display";
  if (options_.fullscreen) {
    window_ = glfwCreateWindow(mode.width, mode.height, title, monitor_, nullptr);
  } else {
    window_ = glfwCreateWindow(
        options_.window_width_px, options_.window_height_px, title, nullptr, nullptr);
  }
  if (window_ == nullptr) {
    throw InputError("cannot open an OpenGL 3.3 core window on monitor " +
                     std::to_string(monitor_index_) + " '" + monitor_name_ +
                     "': " + TakeGlfwError());
  }
  glfwSetWindowUserPointer(window_, this);
  glfwSetWindowRefreshCallback(window_, [](GLFWwindow* w) {
    static_cast<GlfwDisplay*>(glfwGetWindowUserPointer(w))->refresh_requested_ = true;
  });
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
    if (key == GLFW_KEY_ESCAPE && action == GLFW_PRESS) glfwSetWindowShouldClose(w, GLFW_TRUE);
  });
  if (options_.hide_cursor) glfwSetInputMode(window_, GLFW_CURSOR, GLFW_CURSOR_HIDDEN);
  glfwMakeContextCurrent(window_);
  gl_.Load();
  glfwSwapInterval(options_.vsync ? 1 : 0);
  glfwGetFramebufferSize(window_, &width_, &height_);
  if (options_.fullscreen && (width_ != mode.width || height_ != mode.height)) {
    throw InputError("full-screen window on monitor '" + monitor_name_ + "' is " +
                     std::to_string(width_) + "x" + std::to_string(height_) +
                     " framebuffer pixels, not the mode's " + std::to_string(mode.width) + "x" +
                     std::to_string(mode.height) + ": the window system scales it");
  }
  refresh_hz_ = mode.refreshRate;

  GLint red = 0, green = 0, blue = 0;
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  gl_.GetFramebufferAttachmentParameteriv(
      GL_DRAW_FRAMEBUFFER, GL_BACK_LEFT, GL_FRAMEBUFFER_ATTACHMENT_RED_SIZE, &red);
  gl_.GetFramebufferAttachmentParameteriv(
      GL_DRAW_FRAMEBUFFER, GL_BACK_LEFT, GL_FRAMEBUFFER_ATTACHMENT_GREEN_SIZE, &green);
  gl_.GetFramebufferAttachmentParameteriv(
      GL_DRAW_FRAMEBUFFER, GL_BACK_LEFT, GL_FRAMEBUFFER_ATTACHMENT_BLUE_SIZE, &blue);
  bits_ = std::min({red, green, blue});
  if (bits_ < 1 || bits_ > 16) {
    throw InputError("monitor '" + monitor_name_ + "': framebuffer reports " +
                     std::to_string(bits_) + " bits per channel");
  }
  CreateGlObjects();
  swap_counters_ = std::make_unique<display_internal::SwapCounters>(window_);
  if (options_.capture == CaptureSource::kXScreen) {
    x_capture_ = std::make_unique<display_internal::XScreenCapture>(window_);
  }
  swap_counters_usable_ = swap_counters_->available();

  const char* version = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
  const char* renderer = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
  description_ = "monitor " + std::to_string(monitor_index_) + " '" + monitor_name_ + "', " +
                 (options_.fullscreen ? "full screen " : "window ") + std::to_string(width_) + "x" +
                 std::to_string(height_) + " @ " + std::to_string(mode.refreshRate) + " Hz, " +
                 std::to_string(bits_) + " bits, OpenGL " + (version != nullptr ? version : "?") +
                 ", " + (renderer != nullptr ? renderer : "?");
}

void GlfwDisplay::CheckGl(const char* where) {
  const GLenum error = gl_.GetError();
  if (error != GL_NO_ERROR) {
    throw std::runtime_error(std::string("OpenGL error ") + std::to_string(error) + " in " + where);
  }
}

GLuint CompileShader(const Gl& gl, GLenum type, const char* source) {
  const GLuint shader = gl.CreateShader(type);
  gl.ShaderSource(shader, 1, &source, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl.GetShaderInfoLog(shader, sizeof(log), nullptr, log);
    gl.DeleteShader(shader);
    throw std::runtime_error(std::string("display shader does not compile: ") + log);
  }
  return shader;
}

void GlfwDisplay::CreateGlObjects() {
  const GLuint vs = CompileShader(gl_, GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = CompileShader(gl_, GL_FRAGMENT_SHADER, kFragmentShader);
  program_ = gl_.CreateProgram();
  gl_.AttachShader(program_, vs);
  gl_.AttachShader(program_, fs);
  gl_.LinkProgram(program_);
  gl_.DeleteShader(vs);
  gl_.DeleteShader(fs);
  GLint ok = 0;
  gl_.GetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    gl_.GetProgramInfoLog(program_, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("display shader does not link: ") + log);
  }
  gl_.UseProgram(program_);
  gl_.Uniform1i(gl_.GetUniformLocation(program_, "u_image"), 0);
  gl_.Uniform1i(gl_.GetUniformLocation(program_, "u_table"), 1);
  uniforms_.image_origin = gl_.GetUniformLocation(program_, "u_image_origin");
  uniforms_.image_size = gl_.GetUniformLocation(program_, "u_image_size");
  uniforms_.screen_height = gl_.GetUniformLocation(program_, "u_screen_height");
  uniforms_.fraction_bits = gl_.GetUniformLocation(program_, "u_fraction_bits");
  uniforms_.output_max = gl_.GetUniformLocation(program_, "u_output_max");
  uniforms_.background = gl_.GetUniformLocation(program_, "u_background");
  uniforms_.marker = gl_.GetUniformLocation(program_, "u_marker");
  uniforms_.marker_bits = gl_.GetUniformLocation(program_, "u_marker_bits");

  gl_.GenVertexArrays(1, &vao_);
  gl_.BindVertexArray(vao_);
  GLuint textures[3];
  gl_.GenTextures(3, textures);
  image_texture_ = textures[0];
  table_textures_[0] = textures[1];
  table_textures_[1] = textures[2];
  for (GLuint t : textures) {
    gl_.BindTexture(GL_TEXTURE_2D, t);
    // Integer textures are incomplete with linear filtering; texelFetch ignores it anyway.
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  // Anything that could change a written value: dithering by the driver, blending, sRGB.
  gl_.Disable(GL_DITHER);
  gl_.Disable(GL_BLEND);
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.Disable(GL_FRAMEBUFFER_SRGB);
  gl_.Disable(GL_MULTISAMPLE);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.Viewport(0, 0, width_, height_);
  CheckGl("set-up");
}

void GlfwDisplay::SetPresentation(const PresentationOptions& options) {
  options.Check();
  if (window_ == nullptr) throw InputError("display is closed");
  if (options.markers.enabled) MarkerRect(size(), options.markers);  // fits, or throws
  options_.presentation = options;
  table_valid_[0] = table_valid_[1] = false;
}

void GlfwDisplay::UploadImage(const cv::Mat& image) {
  const bool is8 = image.depth() == CV_8U;
  const GLenum format = GL_RED_INTEGER, type = is8 ? GL_UNSIGNED_BYTE : GL_UNSIGNED_SHORT;
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, image_texture_);
  gl_.PixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(image.step1()));
  if (image.size() != texture_size_ || image.type() != texture_type_) {
    gl_.TexImage2D(GL_TEXTURE_2D,
                   0,
                   is8 ? GL_R8UI : GL_R16UI,
                   image.cols,
                   image.rows,
                   0,
                   format,
                   type,
                   image.data);
    texture_size_ = image.size();
    texture_type_ = image.type();
  } else {
    gl_.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.cols, image.rows, format, type, image.data);
  }
  gl_.PixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  CheckGl("image upload");
}

void GlfwDisplay::UploadTable(int input_bits) {
  const int slot = input_bits == 8 ? 0 : 1;
  gl_.ActiveTexture(GL_TEXTURE1);
  gl_.BindTexture(GL_TEXTURE_2D, table_textures_[slot]);
  if (!table_valid_[slot]) {
    const DriveCodeTable table = DriveCodeTable::Build(
        input_bits, bits_, options_.presentation.lut, options_.presentation.dither);
    const int rows = static_cast<int>(table.entries.size() / 256);
    gl_.TexImage2D(GL_TEXTURE_2D,
                   0,
                   GL_R32UI,
                   256,
                   rows,
                   0,
                   GL_RED_INTEGER,
                   GL_UNSIGNED_INT,
                   table.entries.data());
    table_valid_[slot] = true;
    CheckGl("table upload");
  }
}

void GlfwDisplay::Draw() {
  const PresentationOptions& p = options_.presentation;
  const std::uint32_t output_max = (1u << bits_) - 1u;
  UploadTable(frame_input_bits_);
  gl_.UseProgram(program_);
  gl_.BindVertexArray(vao_);
  gl_.Uniform2i(uniforms_.image_origin, frame_origin_.x, frame_origin_.y);
  gl_.Uniform2i(uniforms_.image_size, frame_size_.width, frame_size_.height);
  gl_.Uniform1i(uniforms_.screen_height, height_);
  gl_.Uniform1ui(uniforms_.fraction_bits, p.dither ? kDitherFractionBits : 0);
  gl_.Uniform1ui(uniforms_.output_max, output_max);
  gl_.Uniform1ui(uniforms_.background, LevelToCode(p.background_level, bits_));
  if (p.markers.enabled) {
    const cv::Rect rect = MarkerRect(size(), p.markers);
    const std::array<bool, kMarkerCells> cells = MarkerCells(frame_id_);
    GLuint words[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < kMarkerCells; ++i) {
      if (cells[i]) words[i >> 5] |= 1u << (i & 31);
    }
    gl_.Uniform4i(uniforms_.marker, rect.x, rect.y, p.markers.cell_px, 0);
    gl_.Uniform1uiv(uniforms_.marker_bits, 5, words);
  } else {
    gl_.Uniform4i(uniforms_.marker, 0, 0, 0, 0);
  }
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
  CheckGl("draw");
}

cv::Mat GlfwDisplay::ReadBackBuffer(const cv::Rect& region) {
  // Read before the swap: after it the back buffer is undefined, and on Xvfb the front buffer
  // reads back as garbage.
  gl_.ReadBuffer(GL_BACK);
  const GLint y = height_ - region.y - region.height;  // OpenGL rows are bottom-up
  cv::Mat rgb(region.height, region.width, CV_16UC3);
  if (bits_ == 8 || bits_ == 10) {
    // The framebuffer's own packing (BGRA8 or BGR10A2): Mesa copies it without conversion,
    // where a read as RGB16 takes it through float per pixel (4–5 times slower).
    cv::Mat packed(region.height, region.width, CV_32SC1);
    gl_.ReadPixels(region.x,
                   y,
                   region.width,
                   region.height,
                   GL_BGRA,
                   bits_ == 8 ? GL_UNSIGNED_INT_8_8_8_8_REV : GL_UNSIGNED_INT_2_10_10_10_REV,
                   packed.data);
    CheckGl("read-back");
    const int b = bits_;
    const std::uint32_t mask = (1u << b) - 1u;
    for (int row = 0; row < region.height; ++row) {
      const auto* in = packed.ptr<std::uint32_t>(region.height - 1 - row);
      auto* out = rgb.ptr<cv::Vec3w>(row);
      for (int col = 0; col < region.width; ++col) {
        const std::uint32_t v = in[col];
        out[col] = cv::Vec3w(static_cast<std::uint16_t>((v >> (2 * b)) & mask),
                             static_cast<std::uint16_t>((v >> b) & mask),
                             static_cast<std::uint16_t>(v & mask));
      }
    }
    return rgb;
  }
  gl_.ReadPixels(region.x, y, region.width, region.height, GL_RGB, GL_UNSIGNED_SHORT, rgb.data);
  CheckGl("read-back");
  cv::flip(rgb, rgb, 0);
  // UNORM16 back to codes of the framebuffer depth (exact: the read rounds to nearest).
  const std::uint32_t max = (1u << bits_) - 1u;
  rgb.forEach<cv::Vec3w>([max](cv::Vec3w& v, const int*) {
    for (int c = 0; c < 3; ++c) v[c] = static_cast<std::uint16_t>((v[c] * max + 32767u) / 65535u);
  });
  return rgb;
}

// The red channel, after checking that green and blue carry the same codes: a colour-managed or
// dithering driver would show up here.
cv::Mat GreyCodes(const cv::Mat& rgb, const char* source) {
  std::vector<cv::Mat> channels;
  cv::split(rgb, channels);
  if (cv::countNonZero(channels[0] != channels[1]) != 0 ||
      cv::countNonZero(channels[0] != channels[2]) != 0) {
    throw std::runtime_error(std::string("display ") + source +
                             ": red, green and blue differ (driver colour correction?)");
  }
  return channels[0];
}

void GlfwDisplay::CheckUsable() {
  if (window_ == nullptr) throw InputError("display is closed");
  if (monitor_lost_) {
    throw InputError("monitor " + std::to_string(monitor_index_) + " '" + monitor_name_ +
                     "' was disconnected");
  }
}

double GlfwDisplay::PresentedTime(std::int64_t sbc_before, std::int64_t* msc, PresentClock* clock) {
  if (swap_counters_usable_) {
    // The swap has completed when the swap counter moves; its vblank time is then the latest
    // UST. Bounded wait: a driver that lists the extension but never counts falls back.
    const double deadline = NowS() + 0.25;
    std::int64_t ust = 0, sbc = 0;
    while (swap_counters_->Query(&ust, msc, &sbc)) {
      if (sbc > sbc_before && ust > 0) {
        *clock = PresentClock::kSwapCounter;
        return static_cast<double>(ust) * 1e-6;
      }
      if (NowS() > deadline) break;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    swap_counters_usable_ = false;
  }
  *msc = -1;
  *clock = PresentClock::kFinish;
  return NowS();
}

PresentTiming GlfwDisplay::Show(const cv::Mat& image, std::uint32_t frame_id) {
  PresentTiming timing;
  timing.frame_id = frame_id;
  timing.show_s = NowS();
  CheckUsable();
  MakeCurrent();
  glfwPollEvents();
  CheckDisplayImage(image);
  const cv::Point origin = ImageOrigin(image.size(), size(), options_.presentation);
  UploadImage(image);
  frame_input_bits_ = image.depth() == CV_8U ? 8 : 16;
  frame_origin_ = origin;
  frame_size_ = image.size();
  frame_id_ = frame_id;
  has_frame_ = true;
  Draw();

  const cv::Rect region =
      options_.capture_region.empty() ? cv::Rect(0, 0, width_, height_) : options_.capture_region;
  if (options_.capture == CaptureSource::kBackBuffer) {
    last_frame_ = GreyCodes(ReadBackBuffer(region), "read-back");
  }

  if (std::isfinite(last_presented_s_) && options_.min_frame_interval_s > 0) {
    const double target = last_presented_s_ + options_.min_frame_interval_s;
    // Sleep most of the way, then spin: sleeps overshoot by up to a scheduler tick.
    const double sleep_s = target - NowS() - 0.002;
    if (sleep_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
    while (NowS() < target) {
    }
  }
  std::int64_t ust = 0, msc = 0, sbc_before = 0;
  if (swap_counters_usable_ && !swap_counters_->Query(&ust, &msc, &sbc_before)) {
    swap_counters_usable_ = false;
  }
  timing.swap_s = NowS();
  glfwSwapBuffers(window_);
  // Returns when the GPU has executed everything up to the swap, i.e. the frame is handed to
  // scan-out (with vsync, at the vblank on drivers that block there).
  gl_.Finish();
  timing.presented_s = PresentedTime(sbc_before, &timing.vblank_count, &timing.clock);
  timing.interval_s = timing.presented_s - last_presented_s_;  // NaN for the first frame
  last_presented_s_ = timing.presented_s;
  refresh_requested_ = false;

  if (options_.capture == CaptureSource::kXScreen) {
    last_frame_ = x_capture_->Grey(region, bits_);
  }
  return timing;
}

bool GlfwDisplay::Hold(double seconds) {
  CheckUsable();
  MakeCurrent();
  const double end = NowS() + std::max(0.0, seconds);
  for (;;) {
    if (glfwWindowShouldClose(window_)) return false;
    if (monitor_lost_) CheckUsable();
    if (refresh_requested_ && has_frame_) {
      refresh_requested_ = false;
      Draw();
      glfwSwapBuffers(window_);
      gl_.Finish();
    }
    const double left = end - NowS();
    if (left <= 0) return true;
    glfwWaitEventsTimeout(std::min(left, 0.05));
  }
}

void GlfwDisplay::Close() {
  g_open_displays.erase(std::remove(g_open_displays.begin(), g_open_displays.end(), this),
                        g_open_displays.end());
  if (window_ == nullptr) return;
  swap_counters_.reset();
  x_capture_.reset();
  glfwMakeContextCurrent(window_);
  if (gl_.DeleteProgram != nullptr) {  // loaded: the window may fail before that
    if (image_texture_ != 0) gl_.DeleteTextures(1, &image_texture_);
    if (table_textures_[0] != 0) gl_.DeleteTextures(2, table_textures_);
    if (vao_ != 0) gl_.DeleteVertexArrays(1, &vao_);
    if (program_ != 0) gl_.DeleteProgram(program_);
  }
  glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
  window_ = nullptr;
}

}  // namespace

void DisplayOptions::Check() const {
  if (monitor.empty()) throw InputError("monitor must be an index or a name, not empty");
  if (requested_bits != 8 && requested_bits != 10) {
    throw InputError("display bit depth must be 8 or 10, not " + std::to_string(requested_bits));
  }
  if (!fullscreen && (window_width_px < 1 || window_height_px < 1 || window_width_px > 16384 ||
                      window_height_px > 16384)) {
    throw InputError("window size " + std::to_string(window_width_px) + "x" +
                     std::to_string(window_height_px) + " is not 1 … 16384 pixels a side");
  }
  if (!std::isfinite(min_frame_interval_s) || min_frame_interval_s < 0 ||
      min_frame_interval_s > 3600) {
    throw InputError("minimum frame interval must be 0 … 3600 s, not " +
                     std::to_string(min_frame_interval_s));
  }
  if (!capture_region.empty() && (capture_region.x < 0 || capture_region.y < 0)) {
    throw InputError("capture region must lie on the screen");
  }
  presentation.Check();
}

std::unique_ptr<Display> OpenGlfwDisplay(const DisplayOptions& options) {
  auto display = std::make_unique<GlfwDisplay>(options);
  // The region is checked against the real screen size, known only now.
  const cv::Rect r = options.capture_region;
  if (!r.empty() &&
      (r.x + r.width > display->width_px() || r.y + r.height > display->height_px())) {
    throw InputError("capture region does not lie on the " + std::to_string(display->width_px()) +
                     "x" + std::to_string(display->height_px()) + " screen");
  }
  if (options.presentation.markers.enabled)
    MarkerRect(display->size(), options.presentation.markers);
  return display;
}

std::vector<MonitorInfo> ListMonitors() {
  GlfwUser glfw;
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  std::vector<MonitorInfo> list;
  for (int i = 0; i < count; ++i) {
    MonitorInfo info;
    info.index = i;
    info.name = MonitorName(monitors[i]);
    glfwGetMonitorPos(monitors[i], &info.x_px, &info.y_px);
    glfwGetMonitorPhysicalSize(monitors[i], &info.physical_width_mm, &info.physical_height_mm);
    if (const GLFWvidmode* current = glfwGetVideoMode(monitors[i])) {
      info.current_mode = ToVideoMode(*current);
    }
    int n = 0;
    const GLFWvidmode* modes = glfwGetVideoModes(monitors[i], &n);
    for (int k = 0; k < n; ++k) info.modes.push_back(ToVideoMode(modes[k]));
    list.push_back(std::move(info));
  }
  return list;
}

std::string FormatMonitorList(const std::vector<MonitorInfo>& monitors) {
  if (monitors.empty()) return "no monitor found\n";
  auto mode_text = [](const VideoMode& m) {
    return std::to_string(m.width_px) + "x" + std::to_string(m.height_px) + " @ " +
           std::to_string(m.refresh_hz) + " Hz, " + std::to_string(m.red_bits) + "/" +
           std::to_string(m.green_bits) + "/" + std::to_string(m.blue_bits) + " bits";
  };
  std::string text;
  for (const MonitorInfo& m : monitors) {
    text += std::to_string(m.index) + ": '" + m.name + "'" + (m.index == 0 ? " (primary)" : "") +
            " at (" + std::to_string(m.x_px) + ", " + std::to_string(m.y_px) + "), " +
            std::to_string(m.physical_width_mm) + "x" + std::to_string(m.physical_height_mm) +
            " mm, current " + mode_text(m.current_mode) + "\n";
    for (const VideoMode& mode : m.modes) text += "    " + mode_text(mode) + "\n";
  }
  return text;
}

}  // namespace celestim
