// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Photometric calibration and the pre-warp, end to end on the mocks: render → pre-warp → mock
// display → synthetic optics → mock camera, against the render itself.
#include "calibration/prewarp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "tests/calibration/test_bench.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

using testing::Calibrated;
using testing::CalibratedBench;

// Grabs what the camera sees of `render` shown through the pre-warp, as rendered levels.
cv::Mat ShowAndGrab(CalibratedBench& c, const PreWarp& prewarp, const cv::Mat& render, int frames) {
  c.bench->display.SetPresentation(prewarp.Presentation());
  c.bench->display.Show(prewarp.Apply(render), 1);
  return prewarp.CameraToRenderLevel(GrabAverage(c.bench->camera, frames, 0));
}

// Lambertian sphere lit from the upper left, radius 0.06 rad seen from the camera (analytic
// ray-sphere intersection through the camera model), levels in [0, 1].
cv::Mat RenderSphere(const CameraModel& camera) {
  const Eigen::Vector3d centre(0.02, -0.01, 1.0);
  const double radius = 0.06;
  const Eigen::Vector3d sun = Eigen::Vector3d(-0.6, -0.5, -0.4).normalized();
  cv::Mat image(camera.height(), camera.width(), CV_32FC1, cv::Scalar(0));
  constexpr int kSub = 4;  // supersampling per axis
  for (int r = 0; r < camera.height(); ++r) {
    for (int c = 0; c < camera.width(); ++c) {
      double sum = 0;
      for (int i = 0; i < kSub * kSub; ++i) {
        const Eigen::Vector2d px(c + (i % kSub + 0.5) / kSub, r + (i / kSub + 0.5) / kSub);
        const Eigen::Vector3d d = camera.Unproject(px);
        const double b = d.dot(centre), disc = b * b - centre.squaredNorm() + radius * radius;
        if (disc < 0) continue;
        const Eigen::Vector3d hit = d * (b - std::sqrt(disc));
        const Eigen::Vector3d n = (hit - centre).normalized();
        sum += std::max(0.0, -n.dot(sun)) * 0.9;
      }
      image.at<float>(r, c) = static_cast<float>(sum / (kSub * kSub));
    }
  }
  return image;
}

cv::Point2d Centroid(const cv::Mat& image) {
  const cv::Moments m = cv::moments(image, false);
  // cv::moments puts pixel centres at integers: ours are at +0.5.
  return {m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5};
}

class PhotometricTest : public ::testing::TestWithParam<bool> {};

TEST_P(PhotometricTest, GrabbedLevelIsLinearInTheRenderedLevel) {
  const bool noise = GetParam();
  CalibratedBench& c = Calibrated(noise);
  const CameraModel camera = testing::TestBench(noise).camera;
  const PreWarp prewarp(c.calibration, camera);
  const cv::Rect centre(192, 192, 128, 128);
  std::vector<double> rendered, measured;
  for (double level = 0.05; level < 0.951; level += 0.05) {
    const cv::Mat render(camera.height(), camera.width(), CV_32FC1, cv::Scalar(level));
    const cv::Mat grabbed = ShowAndGrab(c, prewarp, render, noise ? 2 : 1);
    rendered.push_back(level);
    measured.push_back(cv::mean(grabbed(centre))[0]);
  }
  const LinearityFit fit = FitLine(rendered, measured);
  std::printf("%s: slope %.4f, intercept %.4f, max deviation %.4f of full scale\n",
              noise ? "noisy" : "noise-free",
              fit.slope,
              fit.intercept,
              fit.max_deviation);
  EXPECT_LE(fit.max_deviation, 0.01);
  EXPECT_NEAR(fit.slope, 1.0, 0.02);
}

TEST_P(PhotometricTest, FlatFieldIsCorrectedWithinTwoPercent) {
  const bool noise = GetParam();
  CalibratedBench& c = Calibrated(noise);
  const CameraModel camera = testing::TestBench(noise).camera;
  const PreWarp prewarp(c.calibration, camera);
  const cv::Mat render(camera.height(), camera.width(), CV_32FC1, cv::Scalar(0.6));
  const cv::Mat grabbed = ShowAndGrab(c, prewarp, render, noise ? 4 : 1);
  // Without correction the vignetting alone (cos⁴) darkens the corners of the field by ~5 %.
  const cv::Mat& vignetting = c.bench->camera.optics().vignetting();
  double vmin = 0, vmax = 0;
  cv::minMaxLoc(vignetting, &vmin, &vmax);
  // 16 × 16 blocks inside the field (the flat field map says where the screen is seen).
  const cv::Mat& flat = c.calibration.photometric->flat;
  double worst = 0;
  int blocks = 0;
  for (int y = 0; y + 16 <= grabbed.rows; y += 16) {
    for (int x = 0; x + 16 <= grabbed.cols; x += 16) {
      const cv::Rect block(x, y, 16, 16);
      double fmin = 0;
      cv::minMaxLoc(flat(block), &fmin);
      if (fmin <= 0) continue;  // block outside the field (flat is 0 there)
      worst = std::max(worst, std::abs(cv::mean(grabbed(block))[0] / 0.6 - 1));
      ++blocks;
    }
  }
  std::printf("%s: flat field residual %.4f over %d blocks (uncorrected vignetting %.3f)\n",
              noise ? "noisy" : "noise-free",
              worst,
              blocks,
              1 - vmin / vmax);
  EXPECT_GT(blocks, 600);
  EXPECT_GT(1 - vmin / vmax, 0.04);
  EXPECT_LE(worst, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Noise,
                         PhotometricTest,
                         ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "Emva" : "NoiseFree"; });

class EndToEndTest : public ::testing::TestWithParam<bool> {};

TEST_P(EndToEndTest, CameraSeesTheRender) {
  const bool noise = GetParam();
  CalibratedBench& c = Calibrated(noise);
  // The render uses the calibrated camera model, as the HIL runner does.
  const CameraModel camera = c.calibration.geometric->camera;
  const cv::Mat render = RenderSphere(camera);
  const PreWarp prewarp(c.calibration, camera);
  const cv::Mat grabbed = ShowAndGrab(c, prewarp, render, 1);
  cv::Mat clipped;
  cv::max(grabbed, 0.0, clipped);
  cv::min(clipped, 1.0, clipped);
  const double ssim = Ssim(render, clipped);
  // Centroids of the body: pixels above 2 % (the noise floor stays out of the moments).
  cv::Mat body_render, body_grab;
  cv::threshold(render, body_render, 0.02, 0, cv::THRESH_TOZERO);
  cv::threshold(clipped, body_grab, 0.02, 0, cv::THRESH_TOZERO);
  const cv::Point2d a = Centroid(body_render), b = Centroid(body_grab);
  std::printf("%s: SSIM %.4f, centroid render (%.3f, %.3f) grabbed (%.3f, %.3f): %.4f px\n",
              noise ? "noisy" : "noise-free",
              ssim,
              a.x,
              a.y,
              b.x,
              b.y,
              cv::norm(a - b));
  EXPECT_GE(ssim, 0.95);
  EXPECT_LE(cv::norm(a - b), 0.1);
}

INSTANTIATE_TEST_SUITE_P(Noise, EndToEndTest, ::testing::Values(false, true), [](const auto& info) {
  return info.param ? "Emva" : "NoiseFree";
});

TEST(PreWarp, RefusesACalibrationWithoutADenseMap) {
  Calibration empty;
  EXPECT_THROW(PreWarp(empty, CameraModel::FromFieldOfView(64, 64, 0.3)), InputError);
}

}  // namespace
}  // namespace celestim
