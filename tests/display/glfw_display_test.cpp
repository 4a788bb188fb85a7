// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The GLFW display for real: run these under an X server (scripts/with-display starts a private
// 2560x1440 Xvfb when there is none). Without a display they skip, unless
// CELESTIM_REQUIRE_DISPLAY is set (CI), where a missing display fails them. The 10-bit and
// no-display cases run in child processes of this test program, so that DISPLAY can differ.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/image_io.h"
#include "display/display.h"
#include "display/display_show.h"
#include "display/frame_marker.h"
#include "mocks/mock_display.h"
#include "tests/support/xvfb_server.h"

extern char** environ;

namespace celestim {
namespace {

bool DisplayRequired() { return std::getenv("CELESTIM_REQUIRE_DISPLAY") != nullptr; }

// Skips (or fails, when a display is required) a test that has no display.
#define SKIP_WITHOUT_DISPLAY(display, error)                                    \
  if ((display) == nullptr) {                                                   \
    if (DisplayRequired()) FAIL() << "CELESTIM_REQUIRE_DISPLAY set: " << error; \
    GTEST_SKIP() << error;                                                      \
  }

// ---- test images ----------------------------------------------------------------------------

cv::Mat Ramp(cv::Size size, int type) {
  cv::Mat m(size, type);
  const int modulus = type == CV_8UC1 ? 256 : 65536;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const int v = static_cast<int>((static_cast<long>(y) * size.width + x) % modulus);
      if (type == CV_8UC1) {
        m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
      } else {
        m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
      }
    }
  }
  return m;
}

cv::Mat Checkerboard(cv::Size size, int type) {
  const int hi = type == CV_8UC1 ? 255 : 65535;
  cv::Mat m(size, type);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const int v = (x + y) % 2 ? hi : 0;
      if (type == CV_8UC1) {
        m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
      } else {
        m.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(v);
      }
    }
  }
  return m;
}

cv::Mat Noise(cv::Size size, int type, int seed) {
  cv::Mat m(size, type);
  cv::theRNG().state = static_cast<std::uint64_t>(seed);
  cv::randu(m, 0, type == CV_8UC1 ? 256 : 65536);
  return m;
}

// Expected screen for the identity mapping, computed independently of display/presentation:
// code = floor(v · M / V + 1/2), background 0.
cv::Mat ExpectedIdentity(const cv::Mat& image, cv::Point origin, cv::Size screen, int bits) {
  const std::uint64_t out_max = (1u << bits) - 1u;
  const std::uint64_t in_max = image.depth() == CV_8U ? 255 : 65535;
  cv::Mat expected(screen, CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const std::uint64_t v =
          image.depth() == CV_8U ? image.at<std::uint8_t>(y, x) : image.at<std::uint16_t>(y, x);
      expected.at<std::uint16_t>(origin.y + y, origin.x + x) =
          static_cast<std::uint16_t>((2 * v * out_max + in_max) / (2 * in_max));
    }
  }
  return expected;
}

// Number of differing pixels, with the first one described.
::testing::AssertionResult SameCodes(const cv::Mat& got, const cv::Mat& expected) {
  if (got.size() != expected.size() || got.type() != expected.type()) {
    return ::testing::AssertionFailure()
           << "read back " << got.cols << "x" << got.rows << " " << cv::typeToString(got.type())
           << ", expected " << expected.cols << "x" << expected.rows << " "
           << cv::typeToString(expected.type());
  }
  const cv::Mat diff = got != expected;
  const int n = cv::countNonZero(diff);
  if (n == 0) return ::testing::AssertionSuccess();
  std::vector<cv::Point> where;
  cv::findNonZero(diff, where);
  return ::testing::AssertionFailure()
         << n << " pixels differ; first at (" << where[0].x << ", " << where[0].y << "): read "
         << got.at<std::uint16_t>(where[0]) << ", expected "
         << expected.at<std::uint16_t>(where[0]);
}

// ---- child processes ------------------------------------------------------------------------

struct ChildResult {
  int exit_code = -1;
  std::string output;
};

// Runs one test of this program in a child process with a changed environment (nullopt
// removes a variable). GTEST_* variables are dropped so that the child runs exactly `test`.
ChildResult RunSelf(const std::string& test,
                    const std::map<std::string, std::optional<std::string>>& env) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    if (env.count(key) || key.rfind("GTEST_", 0) == 0) continue;
    env_strings.push_back(entry);
  }
  for (const auto& [key, value] : env) {
    if (value) env_strings.push_back(key + "=" + *value);
  }
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  std::string filter = "--gtest_filter=" + test;
  std::string disabled = "--gtest_also_run_disabled_tests";
  char* argv[] = {exe.data(), filter.data(), disabled.data(), nullptr};

  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    close(fds[0]);
    close(fds[1]);
    execve(exe.c_str(), argv, envp.data());
    _exit(127);
  }
  close(fds[1]);
  ChildResult result;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) > 0;) result.output.append(buffer, n);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

using testing::XvfbServer;

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("celestim_display_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// ---- full screen, read back -----------------------------------------------------------------

class FullScreen : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      DisplayOptions options;
      options.capture = CaptureSource::kBackBuffer;
      display_ = OpenGlfwDisplay(options);
    } catch (const InputError& e) {
      error_ = e.what();
    }
  }
  static void TearDownTestSuite() { display_.reset(); }
  void TearDown() override {
    if (display_) display_->SetPresentation({});
  }

  static std::unique_ptr<Display> display_;
  static std::string error_;
};
std::unique_ptr<Display> FullScreen::display_;
std::string FullScreen::error_;

TEST_F(FullScreen, CoversTheMonitorAtItsNativeMode) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const std::vector<MonitorInfo> monitors = ListMonitors();
  ASSERT_FALSE(monitors.empty());
  int largest = 0;
  for (const VideoMode& m : monitors[0].modes) {
    largest = std::max(largest, m.width_px * m.height_px);
  }
  EXPECT_EQ(display_->width_px() * display_->height_px(), largest);
  EXPECT_EQ(display_->bit_depth(), 8);
  EXPECT_NE(display_->Describe().find(monitors[0].name), std::string::npos) << display_->Describe();
  std::printf("[ display  ] %s\n", display_->Describe().c_str());
}

TEST_F(FullScreen, EightBitImagesReadBackPixelExact) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  struct Case {
    const char* name;
    cv::Mat image;
    std::optional<cv::Point> offset;  // nullopt: centred
  };
  const std::vector<Case> cases = {
      {"full-screen ramp", Ramp(screen, CV_8UC1), cv::Point(0, 0)},
      {"checkerboard 1001x777 at (3, 5)", Checkerboard({1001, 777}, CV_8UC1), cv::Point(3, 5)},
      {"noise 1279x719 centred", Noise({1279, 719}, CV_8UC1, 1), std::nullopt},
      {"noise 17x9 in the bottom-right corner",
       Noise({17, 9}, CV_8UC1, 2),
       cv::Point(screen.width - 17, screen.height - 9)},
      {"ramp 1x1 at (1, 0)", Ramp({1, 1}, CV_8UC1) + 200, cv::Point(1, 0)},
  };
  std::uint32_t id = 0;
  for (const Case& c : cases) {
    PresentationOptions p;
    p.centered = !c.offset.has_value();
    if (c.offset) p.offset_x_px = c.offset->x, p.offset_y_px = c.offset->y;
    display_->SetPresentation(p);
    display_->Show(c.image, id++);
    const cv::Point origin =
        c.offset ? *c.offset
                 : cv::Point((screen.width - c.image.cols) / 2, (screen.height - c.image.rows) / 2);
    EXPECT_TRUE(SameCodes(display_->LastFrame(), ExpectedIdentity(c.image, origin, screen, 8)))
        << c.name;
  }
}

TEST_F(FullScreen, SixteenBitImagesShowTheDocumentedQuantisation) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  const int bits = display_->bit_depth();
  // Every 16-bit value (the ramp wraps through 0 … 65535 over the screen), a one-pixel
  // checkerboard of the extremes, and noise at an odd size and offset.
  const std::vector<std::pair<cv::Mat, cv::Point>> cases = {
      {Ramp(screen, CV_16UC1), {0, 0}},
      {Checkerboard({999, 555}, CV_16UC1), {1, 2}},
      {Noise({1023, 1023}, CV_16UC1, 3), {screen.width - 1023 - 7, 11}},
  };
  for (const auto& [image, origin] : cases) {
    PresentationOptions p;
    p.centered = false;
    p.offset_x_px = origin.x;
    p.offset_y_px = origin.y;
    display_->SetPresentation(p);
    display_->Show(image, 0);
    EXPECT_TRUE(SameCodes(display_->LastFrame(), ExpectedIdentity(image, origin, screen, bits)))
        << image.cols << "x" << image.rows;
  }
}

TEST_F(FullScreen, LutIsAppliedOnTheGpu) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  // An inverse-gamma calibration LUT of 256 entries on an 8-bit ramp: reads back as LUT(ramp).
  PresentationOptions p;
  for (int k = 0; k < 256; ++k) {
    p.lut.levels.push_back(std::round(255 * std::pow(k / 255.0, 1 / 2.2)) / 255);
  }
  display_->SetPresentation(p);
  const cv::Mat ramp = Ramp({256, 9}, CV_8UC1);
  display_->Show(ramp, 0);
  const cv::Mat got = display_->LastFrame();
  const cv::Point origin((screen.width - 256) / 2, (screen.height - 9) / 2);
  int wrong = 0;
  for (int y = 0; y < 9; ++y) {
    for (int x = 0; x < 256; ++x) {
      const int k = ramp.at<std::uint8_t>(y, x);
      wrong +=
          got.at<std::uint16_t>(origin.y + y, origin.x + x) != std::round(255 * p.lut.levels[k]);
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(cv::countNonZero(got), cv::countNonZero(ramp));  // background stays 0

  // A 1024-entry LUT (interpolated for 16-bit input) on every 16-bit value, against the
  // reference of display/presentation.h.
  PresentationOptions q;
  for (int k = 0; k < 1024; ++k) q.lut.levels.push_back(0.05 + 0.9 * std::pow(k / 1023.0, 0.45));
  display_->SetPresentation(q);
  const cv::Mat ramp16 = Ramp(screen, CV_16UC1);
  display_->Show(ramp16, 0);
  EXPECT_TRUE(SameCodes(display_->LastFrame(),
                        ComposeScreenCodes(ramp16, 0, screen, display_->bit_depth(), q)));
}

TEST_F(FullScreen, DitheringMatchesTheReferenceAndKeepsBlockMeans) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  PresentationOptions p;
  p.dither = true;
  p.centered = false;
  p.offset_x_px = 5;  // not a multiple of 8: the pattern is anchored to the screen
  p.offset_y_px = 3;
  display_->SetPresentation(p);
  // Bands 40 columns wide of one value each.
  cv::Mat image(64, 800, CV_16UC1);
  for (int x = 0; x < image.cols; ++x) image.col(x).setTo(cv::Scalar((x / 40) * 1500 + 123));
  display_->Show(image, 0);
  const cv::Mat got = display_->LastFrame();
  EXPECT_TRUE(SameCodes(got, ComposeScreenCodes(image, 0, screen, display_->bit_depth(), p)));
  // Over an aligned 8×8 block of one input value the mean is that value to 1/64 of a code.
  int blocks = 0;
  for (int x = 8; x + 8 <= 800 + 5; x += 8) {
    const int value = image.at<std::uint16_t>(0, x - 5);
    if (image.at<std::uint16_t>(0, x + 7 - 5) != value) continue;
    const double mean = cv::mean(got(cv::Rect(x, 8, 8, 8)))[0];
    const double exact = value * ((1 << display_->bit_depth()) - 1) / 65535.0;
    EXPECT_NEAR(mean, exact, 0.5 / 64 + 1e-9) << x;
    ++blocks;
  }
  EXPECT_GT(blocks, 50);
}

TEST_F(FullScreen, FrameMarkersDecodeInEveryCorner) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  const cv::Mat image = Noise(screen, CV_8UC1, 4);  // the marker sits over image content
  std::mt19937 rng(11);
  for (Corner corner :
       {Corner::kTopLeft, Corner::kTopRight, Corner::kBottomLeft, Corner::kBottomRight}) {
    PresentationOptions p;
    p.markers.enabled = true;
    p.markers.corner = corner;
    p.markers.cell_px = 3;
    p.markers.margin_px = 1;
    display_->SetPresentation(p);
    const std::uint32_t id = static_cast<std::uint32_t>(rng());
    display_->Show(image, id);
    const cv::Mat got = display_->LastFrame();
    const MarkerDecodeResult r = DecodeFrameMarker(got, cv::Rect2d(MarkerRect(screen, p.markers)));
    ASSERT_TRUE(r.ok()) << r.Describe();
    EXPECT_EQ(r.frame_id, id);
    EXPECT_TRUE(SameCodes(got, ComposeScreenCodes(image, id, screen, 8, p)));
  }
}

TEST_F(FullScreen, AgreesWithTheMockDisplay) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  PresentationOptions p;
  p.centered = false;
  p.offset_x_px = 101;
  p.offset_y_px = 33;
  p.dither = true;
  p.background_level = 0.1;
  p.lut.levels = {0.0, 0.2, 0.7, 1.0};
  p.markers.enabled = true;
  p.markers.corner = Corner::kBottomLeft;
  display_->SetPresentation(p);
  MockDisplayOptions mock_options;
  mock_options.width_px = display_->width_px();
  mock_options.height_px = display_->height_px();
  mock_options.bit_depth = display_->bit_depth();
  mock_options.presentation = p;
  MockDisplay mock(mock_options);
  const cv::Mat image = Noise({777, 555}, CV_16UC1, 5);
  display_->Show(image, 99);
  mock.Show(image, 99);
  EXPECT_TRUE(SameCodes(display_->LastFrame(), mock.codes()));
}

TEST_F(FullScreen, RejectsWhatItCannotShowPixelExact) {
  SKIP_WITHOUT_DISPLAY(display_, error_);
  const cv::Size screen = display_->size();
  try {
    display_->Show(cv::Mat(screen.height, screen.width + 1, CV_8UC1, cv::Scalar(0)), 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(display_->Show(cv::Mat(10, 10, CV_8UC3), 0), InputError);
  EXPECT_THROW(display_->Show(cv::Mat(10, 10, CV_32FC1), 0), InputError);
  PresentationOptions p;
  p.markers.enabled = true;
  p.markers.cell_px = 200;  // 2800 px wide
  EXPECT_THROW(display_->SetPresentation(p), InputError);
}

// ---- what the X server shows ----------------------------------------------------------------

// On a private Xvfb: the root window is read, and another test's window on a shared server
// could cover ours. Each test runs DisplayChild.DISABLED_XScreen with a read-back method.
class XScreen : public ::testing::Test {
 protected:
  void SetUp() override {
    xvfb_ = std::make_unique<XvfbServer>("1920x1080x24");
    if (xvfb_->display().empty()) {
      if (DisplayRequired()) FAIL() << "CELESTIM_REQUIRE_DISPLAY set: cannot start Xvfb";
      GTEST_SKIP() << "Xvfb is not available";
    }
  }
  // nullopt: the default (MIT-SHM when the server has it).
  ChildResult RunChild(const std::optional<std::string>& capture) const {
    return RunSelf("DisplayChild.DISABLED_XScreen",
                   {{"DISPLAY", xvfb_->display()},
                    {"WAYLAND_DISPLAY", std::nullopt},
                    {"CELESTIM_X_CAPTURE", capture}});
  }
  static void ExpectPassed(const ChildResult& child) {
    EXPECT_EQ(child.exit_code, 0) << child.output;
    EXPECT_NE(child.output.find("[  PASSED  ] 1 test"), std::string::npos) << child.output;
  }
  std::unique_ptr<XvfbServer> xvfb_;
};

TEST_F(XScreen, ShowsTheImageAtItsPlaceOnTheScreen) { ExpectPassed(RunChild(std::nullopt)); }

// The same codes through XGetImage, the path for X servers without MIT-SHM; a wrong value of
// the variable is an error that names it.
TEST_F(XScreen, TheXGetImagePathReadsTheSameCodes) {
  ExpectPassed(RunChild("xgetimage"));
  const ChildResult wrong = RunChild("socket");
  EXPECT_NE(wrong.exit_code, 0) << wrong.output;
  EXPECT_NE(wrong.output.find("CELESTIM_X_CAPTURE='socket'"), std::string::npos) << wrong.output;
}

TEST(DisplayChild, DISABLED_XScreen) {
  DisplayOptions options;
  options.capture = CaptureSource::kXScreen;
  options.presentation.centered = false;
  options.presentation.offset_x_px = 9;
  options.presentation.offset_y_px = 4;
  std::unique_ptr<Display> display = OpenGlfwDisplay(options);
  ASSERT_EQ(display->size(), cv::Size(1920, 1080));
  const cv::Mat image =
      Checkerboard({1001, 777}, CV_16UC1) / 3 + Noise({1001, 777}, CV_16UC1, 6) / 2;
  display->Show(image, 0);
  EXPECT_TRUE(SameCodes(display->LastFrame(),
                        ExpectedIdentity(image, {9, 4}, display->size(), display->bit_depth())));
}

// ---- timing ---------------------------------------------------------------------------------

TEST(Timing, ShowReturnsAfterPresentationWithPacedIntervals) {
  std::unique_ptr<Display> display;
  std::string error;
  const double min_interval_s = 0.02;
  try {
    DisplayOptions options;
    options.min_frame_interval_s = min_interval_s;
    display = OpenGlfwDisplay(options);
  } catch (const InputError& e) {
    error = e.what();
  }
  SKIP_WITHOUT_DISPLAY(display, error);
  const cv::Mat image = Noise({1024, 1024}, CV_8UC1, 7);
  std::vector<PresentTiming> timings;
  for (std::uint32_t id = 0; id < 15; ++id) {
    const auto before = std::chrono::steady_clock::now();
    timings.push_back(display->Show(image, id));
    const double after_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    const PresentTiming& t = timings.back();
    EXPECT_EQ(t.frame_id, id);
    EXPECT_GE(t.show_s, std::chrono::duration<double>(before.time_since_epoch()).count() - 1e-6);
    EXPECT_LE(t.show_s, t.swap_s);
    EXPECT_LE(t.swap_s, t.presented_s);
    EXPECT_LE(t.presented_s, after_s);  // returned only after the frame was presented
    EXPECT_NE(t.clock, PresentClock::kSimulated);
    if (id == 0) {
      EXPECT_TRUE(std::isnan(t.interval_s));
    } else {
      EXPECT_GE(t.interval_s, min_interval_s - 2e-4) << id;  // paced, not left to vsync
      EXPECT_NEAR(t.interval_s, t.presented_s - timings[id - 1].presented_s, 1e-12);
    }
  }
  const TimingStats stats = ComputeTimingStats(timings);
  EXPECT_EQ(stats.frames, 15u);
  EXPECT_GT(stats.frames_per_s, 0);
  EXPECT_LE(stats.frames_per_s, 1 / min_interval_s + 1);
  std::printf(
      "[ timing   ] %.1f frames/s, interval %.2f ± %.2f ms, latency mean %.2f ms, p95 %.2f ms\n",
      stats.frames_per_s,
      1e3 * stats.interval_mean_s,
      1e3 * stats.interval_std_s,
      1e3 * stats.latency_mean_s,
      1e3 * stats.latency_p95_s);

  const auto hold_start = std::chrono::steady_clock::now();
  EXPECT_TRUE(display->Hold(0.05));
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - hold_start).count(),
            0.05);
}

// ---- frame markers over 1000 consecutive frames ---------------------------------------------

TEST(FrameMarkers, ThousandConsecutiveIdsDecodeFromTheReadBackScreen) {
  // A small window, so that 1000 frames take a few seconds under llvmpipe; only the patch is
  // read back.
  std::unique_ptr<Display> display;
  std::string error;
  DisplayOptions options;
  options.fullscreen = false;
  options.window_width_px = 320;
  options.window_height_px = 200;
  options.presentation.markers.enabled = true;
  options.presentation.markers.corner = Corner::kBottomRight;
  options.presentation.markers.cell_px = 2;
  options.presentation.markers.margin_px = 1;
  options.capture = CaptureSource::kBackBuffer;
  options.capture_region = MarkerRect({320, 200}, options.presentation.markers);
  try {
    display = OpenGlfwDisplay(options);
  } catch (const InputError& e) {
    error = e.what();
  }
  SKIP_WITHOUT_DISPLAY(display, error);
  ASSERT_EQ(display->size(), cv::Size(320, 200));
  const cv::Mat image = Noise({320, 200}, CV_16UC1, 8);
  const cv::Rect2d patch(0, 0, options.capture_region.width, options.capture_region.height);
  int failures = 0;
  for (std::uint32_t id = 1000000; id < 1001000; ++id) {
    display->Show(image, id);
    const MarkerDecodeResult r = DecodeFrameMarker(display->LastFrame(), patch);
    if (!r.ok() || r.frame_id != id) {
      if (++failures < 5) ADD_FAILURE() << "frame " << id << ": " << r.Describe();
    }
  }
  EXPECT_EQ(failures, 0);
}

// ---- monitors and their errors --------------------------------------------------------------

TEST(Monitors, ListAndSelectByIndexOrName) {
  std::vector<MonitorInfo> monitors;
  std::string error;
  try {
    monitors = ListMonitors();
  } catch (const InputError& e) {
    error = e.what();
  }
  const MonitorInfo* first = monitors.empty() ? nullptr : &monitors[0];
  SKIP_WITHOUT_DISPLAY(first, error);
  for (const MonitorInfo& m : monitors) EXPECT_FALSE(m.modes.empty()) << m.name;
  const std::string text = FormatMonitorList(monitors);
  EXPECT_NE(text.find("'" + first->name + "' (primary)"), std::string::npos) << text;
  if (first->name == "screen") {  // Xvfb: one monitor, one mode, the screen size
    EXPECT_EQ(monitors.size(), 1u);
    ASSERT_EQ(first->modes.size(), 1u);
    EXPECT_EQ(first->modes[0].width_px, first->current_mode.width_px);
  }

  DisplayOptions by_name;
  by_name.monitor = first->name;
  by_name.fullscreen = false;
  by_name.window_width_px = 64;
  by_name.window_height_px = 48;
  EXPECT_EQ(OpenGlfwDisplay(by_name)->size(), cv::Size(64, 48));

  const std::string count = std::to_string(monitors.size());
  for (const std::string& spec : {std::string("99"), std::string("no-such-monitor")}) {
    DisplayOptions options;
    options.monitor = spec;
    try {
      OpenGlfwDisplay(options);
      ADD_FAILURE() << spec;
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string named =
          spec == "99" ? "monitor 99 not found (" : "monitor 'no-such-monitor' not found (";
      EXPECT_EQ(what.rfind(named + count + " monitor", 0), 0u) << what;
    }
  }
}

// ---- no display (child processes) -----------------------------------------------------------

TEST(NoDisplay, ShowAndListRaiseInputErrorNamingTheProblem) {
  const auto dir = TempDir("no_display");
  const std::string image = (dir / "ramp.png").string();
  WritePng(image, Ramp({64, 32}, CV_8UC1));
  const ChildResult unset = RunSelf("DisplayChild.DISABLED_NoDisplay",
                                    {{"DISPLAY", std::nullopt},
                                     {"WAYLAND_DISPLAY", std::nullopt},
                                     {"CELESTIM_TEST_IMAGE", image},
                                     {"CELESTIM_TEST_EXPECT", "no display: DISPLAY is not set"}});
  EXPECT_EQ(unset.exit_code, 0) << unset.output;
  EXPECT_NE(unset.output.find("[  PASSED  ] 1 test"), std::string::npos) << unset.output;

  // A display that is set but has no server.
  int number = 4242;
  while (std::filesystem::exists("/tmp/.X11-unix/X" + std::to_string(number))) ++number;
  const std::string bogus = ":" + std::to_string(number);
  const ChildResult dead =
      RunSelf("DisplayChild.DISABLED_NoDisplay",
              {{"DISPLAY", bogus},
               {"WAYLAND_DISPLAY", std::nullopt},
               {"CELESTIM_TEST_IMAGE", image},
               {"CELESTIM_TEST_EXPECT", "no display: cannot open display '" + bogus + "'"}});
  EXPECT_EQ(dead.exit_code, 0) << dead.output;
  EXPECT_NE(dead.output.find("[  PASSED  ] 1 test"), std::string::npos) << dead.output;
  std::filesystem::remove_all(dir);
}

TEST(DisplayChild, DISABLED_NoDisplay) {
  const char* image = std::getenv("CELESTIM_TEST_IMAGE");
  const char* expect = std::getenv("CELESTIM_TEST_EXPECT");
  ASSERT_NE(image, nullptr);
  ASSERT_NE(expect, nullptr);
  DisplayShowOptions options;
  options.images = {image};
  options.fps = 100;
  try {
    ShowImageSequence(options);
    ADD_FAILURE() << "showed without a display";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(expect, 0), 0u) << e.what();
    std::printf("show: %s\n", e.what());
  }
  try {
    ListMonitors();
    ADD_FAILURE() << "listed monitors without a display";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(expect, 0), 0u) << e.what();
  }
  EXPECT_THROW(OpenGlfwDisplay({}), InputError);
}

// ---- 10 bits per channel (a private 30-bit Xvfb screen) -------------------------------------

TEST(TenBit, SixteenBitInputShowsThroughA30BitScreen) {
  XvfbServer xvfb("2560x1440x30");
  if (xvfb.display().empty()) {
    if (DisplayRequired()) FAIL() << "CELESTIM_REQUIRE_DISPLAY set: cannot start Xvfb";
    GTEST_SKIP() << "Xvfb is not available";
  }
  const ChildResult child =
      RunSelf("DisplayChild.DISABLED_TenBitScreen",
              {{"DISPLAY", xvfb.display()}, {"WAYLAND_DISPLAY", std::nullopt}});
  EXPECT_EQ(child.exit_code, 0) << child.output;
  EXPECT_NE(child.output.find("[  PASSED  ] 1 test"), std::string::npos) << child.output;
}

TEST(DisplayChild, DISABLED_TenBitScreen) {
  DisplayOptions options;
  options.requested_bits = 10;
  options.capture = CaptureSource::kBackBuffer;
  std::unique_ptr<Display> display = OpenGlfwDisplay(options);
  ASSERT_EQ(display->bit_depth(), 10) << display->Describe();
  const cv::Size screen = display->size();
  ASSERT_EQ(screen, cv::Size(2560, 1440));
  // Every 16-bit value, quantised to floor(v · 1023 / 65535 + 1/2).
  const cv::Mat ramp16 = Ramp(screen, CV_16UC1);
  display->Show(ramp16, 0);
  EXPECT_TRUE(SameCodes(display->LastFrame(), ExpectedIdentity(ramp16, {0, 0}, screen, 10)));
  // Odd size and offset; an 8-bit image on the same screen.
  PresentationOptions p;
  p.centered = false;
  p.offset_x_px = 13;
  p.offset_y_px = 7;
  display->SetPresentation(p);
  const cv::Mat noise16 = Noise({1001, 777}, CV_16UC1, 9);
  display->Show(noise16, 1);
  EXPECT_TRUE(SameCodes(display->LastFrame(), ExpectedIdentity(noise16, {13, 7}, screen, 10)));
  const cv::Mat checker8 =
      Checkerboard({333, 111}, CV_8UC1) / 2 + Noise({333, 111}, CV_8UC1, 10) / 2;
  display->Show(checker8, 2);
  EXPECT_TRUE(SameCodes(display->LastFrame(), ExpectedIdentity(checker8, {13, 7}, screen, 10)));
  // LUT and dithering at 10 bits, against the reference.
  p.lut.levels = {0.0, 0.01, 0.1, 0.5, 1.0};
  p.dither = true;
  display->SetPresentation(p);
  display->Show(noise16, 3);
  EXPECT_TRUE(SameCodes(display->LastFrame(), ComposeScreenCodes(noise16, 3, screen, 10, p)));
  display->Close();

  // What the X server shows, 10 bits per channel.
  options.capture = CaptureSource::kXScreen;
  options.presentation.centered = false;
  options.presentation.offset_x_px = 1;
  options.presentation.offset_y_px = 1;
  display = OpenGlfwDisplay(options);
  display->Show(noise16, 4);
  EXPECT_TRUE(SameCodes(display->LastFrame(), ExpectedIdentity(noise16, {1, 1}, screen, 10)));
}

// ---- `celestim display show` ----------------------------------------------------------------

TEST(DisplayShow, ShowsImageFilesInOrderAndStopsWhenAsked) {
  const auto dir = TempDir("show");
  const std::vector<std::string> files = {
      (dir / "a.png").string(), (dir / "b.png").string(), (dir / "c.png").string()};
  WritePng(files[0], Ramp({640, 480}, CV_8UC1));
  WritePng(files[1], Noise({1001, 777}, CV_16UC1, 11));
  WritePng(files[2], Checkerboard({33, 17}, CV_8UC1));
  // Errors about files come before any display is opened, naming the file.
  DisplayShowOptions bad;
  bad.images = {files[0], (dir / "missing.png").string()};
  try {
    ShowImageSequence(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
  const std::string colour = (dir / "colour.png").string();
  ASSERT_TRUE(cv::imwrite(colour, cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3))));
  bad.images = {colour};
  try {
    ShowImageSequence(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("colour.png"), std::string::npos) << e.what();
  }

  DisplayShowOptions options;
  options.images = files;
  options.fps = 25;
  DisplayShowReport report;
  std::string error;
  try {
    report = ShowImageSequence(options);
  } catch (const InputError& e) {
    error = e.what();
  }
  const std::string* shown = error.empty() ? &report.display : nullptr;
  SKIP_WITHOUT_DISPLAY(shown, error);
  ASSERT_EQ(report.timings.size(), 3u);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(report.timings[i].frame_id, i);
  EXPECT_FALSE(report.stopped_by_user);
  EXPECT_EQ(report.stats.frames, 3u);

  options.loop = true;
  options.fps = 10;
  options.max_duration_s = 1.0;
  const auto start = std::chrono::steady_clock::now();
  report = ShowImageSequence(options);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(report.timings.size(), 4u);  // looped past the three files
  EXPECT_LE(report.timings.size(), 10u);
  EXPECT_GE(elapsed, 1.0);
  EXPECT_LT(elapsed, 10.0);
  EXPECT_EQ(report.timings[3].frame_id, 3u);

  const std::string wide = (dir / "wide.png").string();
  WritePng(wide, cv::Mat(4, 20000, CV_8UC1, cv::Scalar(9)));
  options.images = {wide};
  options.loop = false;
  try {
    ShowImageSequence(options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wide.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim
