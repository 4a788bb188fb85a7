// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The transform a calibrated bench records between rendered and camera pixels: exactly
// K_camera · K_render⁻¹ between two pinholes (a 1024² render seen by a 384² camera), and for a
// distorted camera the least-squares homography whose stated residuals bound its error against
// the exact map on a finer grid; the record names both cameras so the exact map can be rebuilt.

#include <gtest/gtest.h>

#include <numbers>

#include <opencv2/imgproc.hpp>

#include "core/record_json.h"
#include "hil/postproc_stage.h"
#include "hil/stages.h"

namespace celestim {
namespace {

cv::Point2d Apply(const cv::Matx33d& h, double x, double y) {
  const cv::Vec3d q = h * cv::Vec3d(x, y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

double WorstError(const CameraHomography& h, const CameraModel& render, const CameraModel& image) {
  double worst = 0;
  for (int j = 0; j <= 64; ++j) {
    for (int i = 0; i <= 64; ++i) {
      const Eigen::Vector2d p(render.width() * i / 64.0, render.height() * j / 64.0);
      const auto q = image.Project(render.Unproject(p));
      if (!q) continue;
      const cv::Point2d fitted = Apply(h.image_from_rendered, p.x(), p.y());
      worst = std::max(worst, std::hypot(fitted.x - q->x(), fitted.y - q->y()));
    }
  }
  return worst;
}

TEST(CameraHomography, TwoPinholesMapExactlyByTheirIntrinsics) {
  const double fov = 20.0 * std::numbers::pi / 180.0;
  const CameraModel render = CameraModel::FromFieldOfView(1024, 1024, fov);
  const CameraModel camera(384, 384, 1100.0, 1100.0, 190.3, 195.1);
  const CameraHomography h = HomographyBetweenCameras(render, camera);
  EXPECT_TRUE(h.exact);
  EXPECT_LT(WorstError(h, render, camera), 1e-9);
  // The render's principal point lands on the camera's; scale f_camera / f_render.
  const cv::Point2d centre = Apply(h.image_from_rendered, render.cx(), render.cy());
  EXPECT_NEAR(centre.x, 190.3, 1e-12);
  EXPECT_NEAR(centre.y, 195.1, 1e-12);
  EXPECT_NEAR(h.image_from_rendered(0, 0), 1100.0 / render.fx(), 1e-15);
}

TEST(CameraHomography, ADistortedCameraGetsAFitWithHonestResiduals) {
  const CameraModel render = CameraModel::FromFieldOfView(512, 512, 0.3);
  BrownConrady distortion;
  distortion.k1 = -0.15;
  const CameraModel camera(400, 400, 700.0, 700.0, 200.0, 200.0, distortion);
  const CameraHomography h = HomographyBetweenCameras(render, camera);
  EXPECT_FALSE(h.exact);
  EXPECT_GT(h.rms_px, 0.01);  // barrel distortion is not a homography
  const double worst = WorstError(h, render, camera);
  // The fit's own maximum (33² points) against a 65² grid: the same to within a small margin.
  EXPECT_NEAR(h.max_px, worst, 0.1 * worst);
  // The record names both cameras: the exact map can be rebuilt from it.
  const nlohmann::json t = CameraHomographyTransform(h, render, camera);
  const CameraModel back = ReadCameraIntrinsicsJson(JsonReader(t["image_camera"], "t.json"));
  const auto q = back.Project(render.Unproject({10.5, 20.5}));
  const auto expected = camera.Project(render.Unproject({10.5, 20.5}));
  ASSERT_TRUE(q && expected);
  EXPECT_NEAR((*q - *expected).norm(), 0.0, 1e-9);
  EXPECT_EQ(t["exact"], false);
  EXPECT_DOUBLE_EQ(t["fit_max_px"].get<double>(), h.max_px);
}

// A calibrated grab through a camera of half the render's focal length, post-processed: it is
// first resampled into rendered pixels, so its S0 → S2 box is the render's own (to a pixel).
TEST(CameraHomography, PostprocessingResamplesACalibratedGrabIntoRenderedPixels) {
  const CameraModel render(256, 256, 400.0, 400.0, 128.0, 128.0);
  const CameraModel camera(128, 128, 200.0, 200.0, 64.0, 64.0);
  RenderedImage rendered;
  rendered.image = cv::Mat::zeros(256, 256, CV_8UC1);
  cv::circle(rendered.image, {140, 120}, 30, cv::Scalar(200), cv::FILLED);
  AcquiredImage grab;
  cv::resize(rendered.image, grab.image, {128, 128}, 0, 0, cv::INTER_AREA);
  grab.transform =
      CameraHomographyTransform(HomographyBetweenCameras(render, camera), render, camera);
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 64;
  PostprocStage stage(options, 3);
  stage.Apply(rendered, grab);
  AcquiredImage direct;
  direct.image = rendered.image.clone();
  direct.transform = {{"type", "homography"},
                      {"image_from_rendered", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
  PostprocStage(options, 3).Apply(rendered, direct);
  const nlohmann::json& a = grab.postproc["transform"]["box_px"];
  const nlohmann::json& b = direct.postproc["transform"]["box_px"];
  ASSERT_TRUE(a.is_array() && b.is_array()) << grab.postproc.dump();
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(a[k].get<double>(), b[k].get<double>(), 1.0) << k;
  EXPECT_TRUE(grab.transform.contains("resampled_from_camera"));
  // Without the cameras a grab in other pixels is refused, as before.
  AcquiredImage bare;
  bare.image = grab.image.clone();
  bare.transform = {{"type", "homography"},
                    {"image_from_rendered", {{0.5, 0, 0}, {0, 0.5, 0}, {0, 0, 1}}}};
  EXPECT_THROW(PostprocStage(options, 3).Apply(rendered, bare), InputError);
}

}  // namespace
}  // namespace celestim
