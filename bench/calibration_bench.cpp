// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Calibration error against run time on the mock bench, and the per-frame cost of the mocks
// and of the pre-warp at full size (TinyV3RSE: 1440² screen, 1024² camera).
//
//   celestim_calibration_bench [--quick]
//
// Table 1: for each (views, phase steps, noise) the geometric calibration's frames, seconds,
// dense screen → camera error against the synthetic optics' truth (RMS and max over the field)
// and the intrinsics errors, at half size (720² screen, 512² camera) and one run at full size.
// Table 2: milliseconds per frame of SyntheticOptics::Photons, MockCamera::Grab (with the EMVA
// sensor) and PreWarp::Apply.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "calibration/calibration_file.h"
#include "calibration/geometric.h"
#include "calibration/photometric.h"
#include "calibration/prewarp.h"
#include "mocks/mock_camera.h"
#include "mocks/mock_display.h"
#include "mocks/synthetic_optics.h"
#include "tests/calibration/test_bench.h"

namespace celestim {
namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// TinyV3RSE at full size or at half of it, with the defects, lens distortion and sensor it
// shares with the calibration tests' bench (tests/calibration/test_bench.h).
SyntheticOpticsOptions Bench(bool full_size, bool noise) {
  const int scale = full_size ? 1 : 2;
  SyntheticOpticsOptions o = testing::BenchOpticsBase();
  o.screen.width_px = 1440 / scale;
  o.screen.height_px = 1440 / scale;
  o.screen.pixel_pitch_um = 44.1 * scale;
  o.pixel_size_um = 18.0 * scale;
  const int n = 1024 / scale;
  o.camera = CameraModel(n,
                         n,
                         50.7e3 / o.pixel_size_um,
                         50.75e3 / o.pixel_size_um,
                         0.5 * n + 3.3 / scale,
                         0.5 * n - 2.2 / scale,
                         testing::BenchLensDistortion());
  // Pixels of half the area at full size: four times the exposure for the same signal.
  o.sensor.exposure_s = full_size ? 2e-3 : 0.5e-3;
  o.noise = noise;
  return o;
}

struct Errors {
  double rms = 0, max = 0;
};

Errors DenseError(const GeometricCalibration& g, const SyntheticOptics& truth) {
  Errors e;
  double sum = 0;
  int count = 0;
  const CameraModel& cam = truth.camera();
  for (int r = 4; r < g.screen_to_camera_x.rows - 4; r += 2) {
    for (int c = 4; c < g.screen_to_camera_x.cols - 4; c += 2) {
      const auto t = truth.ScreenToCamera({c + 0.5, r + 0.5});
      if (!t || t->x() < 2 || t->y() < 2 || t->x() > cam.width() - 2 || t->y() > cam.height() - 2) {
        continue;
      }
      const double d = std::hypot(g.screen_to_camera_x.at<float>(r, c) - t->x(),
                                  g.screen_to_camera_y.at<float>(r, c) - t->y());
      if (!std::isfinite(d)) {
        e.max = INFINITY;
        continue;
      }
      sum += d * d;
      e.max = std::max(e.max, d);
      ++count;
    }
  }
  e.rms = std::sqrt(sum / std::max(1, count));
  return e;
}

void CalibrationRow(bool full_size, int views, int steps, bool noise) {
  const SyntheticOpticsOptions optics = Bench(full_size, noise);
  testing::MockBench bench(optics);
  GeometricOptions g = testing::TestGeometricOptions(optics);
  g.views = views;
  g.phase.steps = steps;
  const auto start = std::chrono::steady_clock::now();
  const GeometricCalibration result =
      CalibrateGeometry(bench.display, bench.camera, g, bench.ViewSetter());
  const double seconds = Seconds(start);
  bench.camera.SetMount({});
  const Errors e = DenseError(result, bench.camera.optics());
  const CameraModel& t = optics.camera;
  std::printf("| %4d² | %5d | %5d | %-5s | %6d | %7.1f | %8.4f | %8.4f | %9.5f | %7.3f | %7.3f |\n",
              optics.camera.width(),
              views,
              steps,
              noise ? "EMVA" : "none",
              result.pattern_frames,
              seconds,
              e.rms,
              e.max,
              100 * std::abs(result.camera.fx() / t.fx() - 1),
              result.camera.cx() - t.cx(),
              result.camera.cy() - t.cy());
  std::fflush(stdout);
}

template <typename F>
double MillisecondsPerCall(int calls, F&& f) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) f();
  return 1e3 * Seconds(start) / calls;
}

void FrameCosts() {
  const SyntheticOpticsOptions optics = Bench(true, true);
  testing::MockBench bench(optics);
  MockDisplay& display = bench.display;
  MockCamera& camera = bench.camera;
  cv::Mat image(1440, 1440, CV_8UC1);
  cv::randu(image, 0, 255);
  display.Show(image, 1);
  camera.Grab(1.0);  // builds the maps once
  const double photons_ms =
      MillisecondsPerCall(10, [&] { (void)camera.optics().Photons(display.radiance(), 1, 1e-3); });
  const double grab_ms = MillisecondsPerCall(10, [&] { (void)camera.Grab(1.0); });
  const double show_ms = MillisecondsPerCall(10, [&] { display.Show(image, 2); });
  // A pre-warp from an identity-like calibration of the same geometry (truth maps).
  Calibration c;
  GeometricCalibration geo;
  geo.camera = optics.camera;
  geo.screen_to_camera_x.create(1440, 1440, CV_32FC1);
  geo.screen_to_camera_y.create(1440, 1440, CV_32FC1);
  for (int r = 0; r < 1440; ++r) {
    for (int col = 0; col < 1440; ++col) {
      const auto u = camera.optics().ScreenToCamera({col + 0.5, r + 0.5});
      geo.screen_to_camera_x.at<float>(r, col) = u ? static_cast<float>(u->x()) : NAN;
      geo.screen_to_camera_y.at<float>(r, col) = u ? static_cast<float>(u->y()) : NAN;
    }
  }
  c.geometric = geo;
  const PreWarp prewarp(c, optics.camera);
  cv::Mat render(1024, 1024, CV_32FC1);
  cv::randu(render, 0.0, 1.0);
  const double prewarp_ms = MillisecondsPerCall(10, [&] { (void)prewarp.Apply(render); });
  std::printf("\n| per frame at full size (1440² screen, 1024² camera) | ms |\n|---|---|\n");
  std::printf("| SyntheticOptics::Photons (filter + bilinear + vignetting) | %.1f |\n", photons_ms);
  std::printf("| MockCamera::Grab (optics + EMVA 12-bit sensor) | %.1f |\n", grab_ms);
  std::printf("| MockDisplay::Show (codes + radiance screen) | %.1f |\n", show_ms);
  std::printf("| PreWarp::Apply (remap + gain + 16-bit) | %.1f |\n", prewarp_ms);
  std::printf("| end to end: pre-warp + show + grab | %.1f (%.1f Hz) |\n",
              prewarp_ms + show_ms + grab_ms,
              1e3 / (prewarp_ms + show_ms + grab_ms));
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  using celestim::CalibrationRow;
  std::printf(
      "| camera | views | steps | noise | frames | seconds | dense rms px | dense max px "
      "| fx err %% | cx err px | cy err px |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  CalibrationRow(false, 3, 4, false);
  CalibrationRow(false, 3, 8, false);
  CalibrationRow(false, 5, 8, false);
  if (!quick) {
    CalibrationRow(false, 8, 8, false);
    CalibrationRow(false, 3, 4, true);
    CalibrationRow(false, 3, 8, true);
    CalibrationRow(false, 5, 8, true);
    CalibrationRow(false, 5, 12, true);
    CalibrationRow(true, 5, 8, true);
  }
  celestim::FrameCosts();
  return 0;
}
