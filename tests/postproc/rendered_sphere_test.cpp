// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The acceptance criteria on rendered spheres, against truths independent of the pipeline: the
// poses the renderer was given, and where the body actually appears in the S2 pixels.

#include <gtest/gtest.h>

#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/frames.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/procedural_body.h"
#include "postproc/labels.h"
#include "postproc/pipeline.h"
#include "postproc/recovery.h"
#include "render/renderer.h"

namespace celestim {
namespace {

struct RenderedSphere {
  SceneDesc scene;
  GeometrySample sample;
  RenderedFrame frame;
  cv::Mat image;  // 16-bit DN
};

// A unit sphere seen from `camera_position` (looking at `look_at`), lit from `sun`.
RenderedSphere RenderSphere(const CameraModel& camera,
                            const Eigen::Vector3d& camera_position,
                            const Eigen::Vector3d& look_at,
                            const Eigen::Vector3d& sun) {
  static Renderer* renderer = [] {
    auto* r = new Renderer(0);
    BodyDesc body;
    body.name = "ball";
    body.shape.kind = ShapeDesc::Kind::kSphere;
    body.material = {"lambert", {{"albedo", 0.3}}};
    r->AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(64)), body);
    return r;
  }();
  RenderedSphere s;
  s.scene.camera = camera;
  s.scene.sun.irradiance_W_m2 = 1000.0;
  s.scene.outputs.labels = {"l1", "mask_silhouette", "depth_range", "normal_camera"};
  Pose body;
  body.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  s.sample.bodies = {body};
  s.sample.camera.position_m = camera_position;
  s.sample.camera.orientation = LookAt(camera_position, look_at, {0, 0, 1});
  s.sample.sun.direction = sun.normalized();
  s.frame = renderer->Render(s.scene, s.sample);
  s.image = QuantizeRadiance(s.frame.radiance, s.scene.RadianceFullScale(), 16);
  return s;
}

// Centre of the circle through the silhouette's limb: a least-squares (Kåsa) fit to the centres
// of the mask pixels that have a background 4-neighbour, leaving out the image border, where the
// S1 window may have cut the body. Independent of every label.
Eigen::Vector2d LimbCentre(const cv::Mat& mask) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int r = 1; r + 1 < mask.rows; ++r) {
    for (int c = 1; c + 1 < mask.cols; ++c) {
      if (!mask.at<uint8_t>(r, c)) continue;
      if (mask.at<uint8_t>(r - 1, c) && mask.at<uint8_t>(r + 1, c) && mask.at<uint8_t>(r, c - 1) &&
          mask.at<uint8_t>(r, c + 1)) {
        continue;
      }
      const double x = c + 0.5, y = r + 0.5;
      const Eigen::Vector3d a(x, y, 1.0);  // x² + y² = 2 cx x + 2 cy y + (r² − cx² − cy²)
      normal += a * a.transpose();
      rhs += a * (x * x + y * y);
    }
  }
  const Eigen::Vector3d solution = normal.ldlt().solve(rhs);
  return 0.5 * solution.head<2>();
}

Eigen::Vector2d BrightnessCentroid(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_64F);
  const cv::Moments m = cv::moments(f, false);
  return {m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5};
}

bool AllFinite(const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  return cv::checkRange(f, true);
}

TEST(RenderedSphere, CarriedCoFLandsOnTheBodyCentreInS2ForTenPaddings) {
  // Off-axis, 60° phase: the CoB sits well away from the CoF, so δ matters.
  const CameraModel camera(320, 240, 800.0, 800.0, 160.0, 120.0);
  const RenderedSphere s =
      RenderSphere(camera, {-3, -20, 2}, {-0.6, 0, 0.5}, Eigen::Vector3d(1.0, -0.6, 0.3));
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 64;
  options.box_margin = 1.6;
  // Every lit pixel in Γ, so no window cuts light away and the image centroid can be compared.
  options.blobs.threshold_method = ThresholdMethod::kFixed;
  options.blobs.fixed_threshold = 0;
  PipelineWorkspace ws;
  const BodyDetection detection = DetectBody(s.image, options, ws);
  ASSERT_EQ(detection.blobs.blobs.size(), 1u);
  const PointLabels s0 = ReadL1PointLabels(s.frame.l1, "l1", detection.blobs.cob_px);
  ASSERT_EQ(s0.bodies.size(), 1u);
  ASSERT_GT((*s0.bodies[0].delta_px).norm(), 5.0);
  const cv::Mat& mask = s.frame.labels.at("mask_silhouette/ball");
  const MapPolicy policy = MapPolicyFor("mask_silhouette/ball", mask, Interpolation::kArea);
  double worst_cof = 0, worst_cob = 0;
  for (int k = 0; k < 10; ++k) {
    options.padding = k % 2 ? PaddingPolicy::kUniform : PaddingPolicy::kWithinImage;
    const PostprocTransform t = PlanTransform(detection, options, {42, 0, k});
    const PointLabels s2 = PointLabelsS0ToS2(s0, t);
    cv::Mat image_s2, mask_s2;
    TransformImage(s.image, t, ws, image_s2);
    TransformLabelMap(mask, cv::Mat(), t, policy, ws, mask_s2);
    const Eigen::Vector2d centre_in_s2 = LimbCentre(mask_s2);
    EXPECT_LT((*s2.bodies[0].cof_px - centre_in_s2).norm(), 0.5)
        << "repeat " << k << ": CoF " << s2.bodies[0].cof_px->transpose() << ", body centre "
        << centre_in_s2.transpose();
    // The image content agrees too: the brightness centroid of the S2 image is the carried CoB
    // (the pipeline's, and the renderer's radiance-weighted one).
    const Eigen::Vector2d centroid_s2 = BrightnessCentroid(image_s2);
    EXPECT_LT((s2.cob_px - centroid_s2).norm(), 0.1) << "repeat " << k;
    EXPECT_LT((*s2.cob_render_px - centroid_s2).norm(), 0.1) << "repeat " << k;
    worst_cof = std::max(worst_cof, (*s2.bodies[0].cof_px - centre_in_s2).norm());
    worst_cob = std::max(worst_cob, (s2.cob_px - centroid_s2).norm());
    EXPECT_LT((s2.cob_px + *s2.bodies[0].delta_px - *s2.bodies[0].cof_px).norm(), 1e-9);
  }
  std::printf("CoF to limb centre: %.3f S2 px, CoB to image centroid: %.3f S2 px (worst of 10)\n",
              worst_cof,
              worst_cob);
}

TEST(RenderedSphere, EquationsA15ToA19RecoverTheTruePositionFromExactS2Labels) {
  // A distorted lens, so K⁻¹ alone is not enough; the camera model's inverse is exact.
  const CameraModel camera(
      320, 240, 700.0, 690.0, 163.2, 118.7, BrownConrady{-0.25, 0.08, 0.0, 2e-3, -1e-3});
  const Eigen::Vector3d camera_position(-4, -18, 3);
  const RenderedSphere s =
      RenderSphere(camera, camera_position, {-1.4, 0, 1.0}, Eigen::Vector3d(0.3, -1, 0.2));
  const RigidTransform camera_from_body = CameraFromBody(s.sample.camera, s.sample.bodies[0]);
  const Eigen::Vector3d truth = camera_from_body.translation;
  const Eigen::Vector3d camera_in_body = camera_from_body.Inverse().translation;
  const double range = truth.norm();
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 128;
  options.padding = PaddingPolicy::kUniform;
  PipelineWorkspace ws;
  const BodyDetection detection = DetectBody(s.image, options, ws);
  const PointLabels s0 = ReadL1PointLabels(s.frame.l1, "l1", detection.blobs.cob_px);
  const CameraModel camera_s0 = CameraFromL1(s.frame.l1, "l1");
  double worst_model = 0, best_pinhole = 1;
  for (int k = 0; k < 10; ++k) {
    const PostprocTransform made = PlanTransform(detection, options, {9, 1, k});
    // Inference reads the stored record back.
    const nlohmann::json record = TransformToJson(made);
    const PostprocTransform t = TransformFromJson(JsonReader(record, "transform.json"));
    const BodyPointLabels b2 = PointLabelsS0ToS2(s0, made).bodies[0];
    // A17–A19 from δ and ρ.
    const Eigen::Vector3d p = RecoverPositionInCamera(t, camera_s0, *b2.delta_px, b2.range);
    EXPECT_LT((p - truth).norm(), 0.005 * range);  // the acceptance criterion
    EXPECT_LT((p - truth).norm(), 1e-9 * range);   // and what exact labels actually give
    // The bare K⁻¹ of A19 ignores the distortion: measurably off for this lens.
    const OpticalObservation o = RecoverObservation(t, *b2.delta_px, b2.range);
    const Eigen::Vector3d pinhole = o.range_s0 * LineOfSightPinhole(camera_s0, o.cof_s0_px);
    EXPECT_GT((pinhole - truth).norm(), 1e-4 * range);
    worst_model = std::max(worst_model, (p - truth).norm() / range);
    best_pinhole = std::min(best_pinhole, (pinhole - truth).norm() / range);
    // A15 from the Cartesian label; A16 from the angles of the camera in the body frame and ρ.
    EXPECT_LT((RecoverCartesianS0(t, b2.position_in_camera) - truth).norm(), 1e-9 * range);
    const Eigen::Vector3d from_angles = RecoverSphericalS0(t, b2.phi1_rad, b2.phi2_rad, b2.range);
    EXPECT_LT((from_angles - camera_in_body).norm(), 1e-9 * range);
  }
  std::printf(
      "position error / range: camera model %.1e, bare K⁻¹ %.1e\n", worst_model, best_pinhole);
}

TEST(RenderedSphere, BorderTouchingAndImageFillingBodiesGiveFiniteSamples) {
  const CameraModel camera(200, 160, 500.0, 500.0, 100.0, 80.0);
  PipelineOptions options;
  options.output_width_px = options.output_height_px = 64;
  // Cut by the left edge of the image.
  const RenderedSphere edge =
      RenderSphere(camera, {0, -12, 0}, {2.1, 0, 0}, Eigen::Vector3d(0.2, -1, 0.1));
  // Closer than its own radius in pixels: the disc covers the whole image.
  const RenderedSphere fill =
      RenderSphere(camera, {0, -1.3, 0}, {0, 0, 0}, Eigen::Vector3d(0.2, -1, 0.1));
  int k = 0;
  for (const RenderedSphere* s : {&edge, &fill}) {
    const cv::Mat& mask = s->frame.labels.at("mask_silhouette/ball");
    const cv::Mat& depth = s->frame.labels.at("depth_range");
    if (s == &fill) {
      ASSERT_EQ(cv::countNonZero(mask), mask.rows * mask.cols);
      options.blobs.threshold_method = ThresholdMethod::kFixed;  // nothing is background
      options.blobs.fixed_threshold = 0;
    }
    PipelineWorkspace ws;
    const BodyDetection detection = DetectBody(s->image, options, ws);
    ASSERT_FALSE(detection.Empty());
    if (s == &edge) {
      EXPECT_EQ(detection.blobs.box.u_px, 0);
    } else {
      EXPECT_EQ(detection.blobs.box, (PixelBox{0, 0, 200, 160}));
    }
    const PointLabels s0 = ReadL1PointLabels(s->frame.l1, "l1", detection.blobs.cob_px);
    for (PaddingPolicy policy : {PaddingPolicy::kWithinImage, PaddingPolicy::kUniform}) {
      options.padding = policy;
      const PostprocTransform t = PlanTransform(detection, options, {1, 2, k++});
      cv::Mat image_s2, depth_s2;
      TransformImage(s->image, t, ws, image_s2);
      TransformLabelMap(depth,
                        BodyCoverage(s->frame.labels),
                        t,
                        MapPolicyFor("depth_range", depth, Interpolation::kArea),
                        ws,
                        depth_s2);
      EXPECT_TRUE(AllFinite(image_s2));
      EXPECT_TRUE(AllFinite(depth_s2));
      const PointLabels s2 = PointLabelsS0ToS2(s0, t);
      ASSERT_TRUE(s2.bodies[0].cof_px.has_value());
      EXPECT_TRUE(s2.bodies[0].cof_px->allFinite());
      EXPECT_LT((t.S2ToS0(*s2.bodies[0].cof_px) - *s0.bodies[0].cof_px).norm(), 1e-9);
    }
  }
}

TEST(RenderedSphere, BodyOutOfViewGivesAnEmptyDetection) {
  const CameraModel camera(120, 100, 300.0, 300.0, 60.0, 50.0);
  const RenderedSphere s =
      RenderSphere(camera, {0, -10, 0}, {5, -10, 0}, Eigen::Vector3d(0.2, -1, 0.1));
  PipelineOptions options;
  PipelineWorkspace ws;
  const BodyDetection detection = DetectBody(s.image, options, ws);
  EXPECT_TRUE(detection.Empty());
  EXPECT_THROW(PlanTransform(detection, options, {}), InputError);
}

}  // namespace
}  // namespace celestim
