// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The label transforms of Appendix A (A1–A19) against direct computation: exact round trips,
// the stored record, and the S2 camera.

#include "postproc/transform.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "postproc/labels.h"
#include "postproc/recovery.h"

namespace celestim {
namespace {

// A random valid transform, square or rectangular output, γ ≥ Γ, window anywhere.
PostprocTransform RandomTransform(std::mt19937_64& rng) {
  auto uniform_int = [&](int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(rng);
  };
  PostprocTransform t;
  t.source_width_px = uniform_int(1, 5000);
  t.source_height_px = uniform_int(1, 5000);
  t.box.width_px = uniform_int(1, t.source_width_px);
  t.box.height_px = uniform_int(1, t.source_height_px);
  t.box.u_px = uniform_int(0, t.source_width_px - t.box.width_px);
  t.box.v_px = uniform_int(0, t.source_height_px - t.box.height_px);
  const int unit_u = uniform_int(1, 4), unit_v = uniform_int(1, 4);
  const int units = uniform_int(1, 3);
  t.output_width_px = unit_u * units * 16;
  t.output_height_px = unit_v * units * 16;
  const int tmin =
      std::max((t.box.width_px + unit_u - 1) / unit_u, (t.box.height_px + unit_v - 1) / unit_v);
  const int tt = tmin + uniform_int(0, 300);
  t.gamma_u_px = unit_u * tt;
  t.gamma_v_px = unit_v * tt;
  t.alpha_u_px = uniform_int(0, t.gamma_u_px - t.box.width_px);
  t.alpha_v_px = uniform_int(0, t.gamma_v_px - t.box.height_px);
  t.cob_s0_px = {std::uniform_real_distribution<double>(0, t.source_width_px)(rng),
                 std::uniform_real_distribution<double>(0, t.source_height_px)(rng)};
  t.Check();
  return t;
}

TEST(PostprocTransform, PointRoundTripS0ToS2ToS0IsExactTo1e9Px) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-3000.0, 8000.0);
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const PostprocTransform t = RandomTransform(rng);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector2d p0(coordinate(rng), coordinate(rng));
      worst = std::max(worst, (t.S2ToS0(t.S0ToS2(p0)) - p0).cwiseAbs().maxCoeff());
      worst = std::max(worst, (t.S1ToS0(t.S0ToS1(p0)) - p0).cwiseAbs().maxCoeff());
      const Eigen::Vector2d p2 = t.S0ToS2(p0);
      worst = std::max(worst, (t.S0ToS2(t.S2ToS0(p2)) - p2).cwiseAbs().maxCoeff());
      worst = std::max(worst, (t.OffsetS2ToS0(t.OffsetS0ToS2(p0)) - p0).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(PostprocTransform, MatchesEquationsA1ToA14Literally) {
  PostprocTransform t;
  t.source_width_px = 1024;
  t.source_height_px = 1024;
  t.box = {300, 400, 150, 90};
  t.gamma_u_px = t.gamma_v_px = 256;
  t.alpha_u_px = 40;
  t.alpha_v_px = 100;
  t.output_width_px = t.output_height_px = 128;
  t.Check();
  const Eigen::Vector2d cob(371.25, 433.5);
  // A1: CoB − Γ + α; A8: × 128/γ.
  const Eigen::Vector2d s1 = cob - Eigen::Vector2d(300, 400) + Eigen::Vector2d(40, 100);
  EXPECT_EQ(t.S0ToS1(cob), s1);
  EXPECT_EQ(t.S1ToS2(s1), s1 * 0.5);
  EXPECT_EQ(t.Scale(), 0.5);
  EXPECT_EQ(t.OffsetS0ToS2({3.0, -2.0}), Eigen::Vector2d(1.5, -1.0));     // A3, A10
  EXPECT_EQ(t.LengthS0ToS2(3000.0), 1500.0);                              // A4, A11
  EXPECT_EQ(t.PositionS0ToS2({2, 4, 6}), Eigen::Vector3d(1, 2, 3));       // A5, A12
  EXPECT_EQ(t.LengthS2ToS0(1500.0), 3000.0);                              // A18
  EXPECT_EQ(RecoverCartesianS0(t, {1, 2, 3}), Eigen::Vector3d(2, 4, 6));  // A15
}

TEST(PostprocTransform, JsonRecordRoundTripsBitForBit) {
  std::mt19937_64 rng(11);
  const auto dir = std::filesystem::temp_directory_path() / "celestim_postproc_transform_json";
  std::filesystem::create_directories(dir);
  for (int trial = 0; trial < 50; ++trial) {
    PostprocTransform t = RandomTransform(rng);
    t.background_value = 0.1 * trial + 1e-17;
    t.padded = trial % 2 == 0;
    t.interpolation = static_cast<Interpolation>(trial % 4);
    t.threshold = 1.0 / 3.0 + trial;
    t.seed = 0xfedcba9876543210ULL + static_cast<std::uint64_t>(trial);
    t.sample = static_cast<std::uint64_t>(trial) * 1000;
    t.repeat = trial % 7;
    const std::string path = (dir / "t.json").string();
    WriteTextAtomically(path, TransformToJson(t).dump(2));
    const PostprocTransform back = ReadTransformFile(path);
    EXPECT_EQ(TransformToJson(back), TransformToJson(t));
    const Eigen::Vector2d p(123.456789, -98.7654321);
    EXPECT_EQ(back.S0ToS2(p), t.S0ToS2(p));
    EXPECT_EQ(back.cob_s0_px, t.cob_s0_px);
  }
  std::filesystem::remove_all(dir);
}

TEST(PostprocTransform, RecordErrorsNameTheField) {
  std::mt19937_64 rng(3);
  const PostprocTransform t = RandomTransform(rng);
  nlohmann::json json = TransformToJson(t);
  json["alpha_px"] = {t.gamma_u_px, 0};  // beyond γ − Γ3
  try {
    TransformFromJson(JsonReader(json, "t.json"));
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("alpha_px"), std::string::npos) << e.what();
  }
  json = TransformToJson(t);
  json["gamma_px"] = {t.gamma_u_px + 1, t.gamma_v_px};  // breaks the aspect ratio
  EXPECT_THROW(TransformFromJson(JsonReader(json, "t.json")), ConfigError);
  json = TransformToJson(t);
  json["extra"] = 1;
  EXPECT_THROW(TransformFromJson(JsonReader(json, "t.json")), ConfigError);
  json = TransformToJson(t);
  json["interpolation"] = "lanczos";
  EXPECT_THROW(TransformFromJson(JsonReader(json, "t.json")), InputError);
}

// The S2 camera projects every point where the S0 camera's projection lands after S0 → S2.
TEST(PostprocTransform, CameraInS2ProjectsExactlyLikeTheTransformedS0Projection) {
  std::mt19937_64 rng(5);
  const CameraModel camera(
      1200, 900, 1500.0, 1480.0, 610.3, 447.9, BrownConrady{-0.12, 0.03, 0.0, 1e-3, -5e-4});
  std::uniform_real_distribution<double> xy(-0.3, 0.3);
  double worst = 0, worst_back = 0, worst_ray = 0;
  for (int trial = 0; trial < 200; ++trial) {
    PostprocTransform t = RandomTransform(rng);
    t.source_width_px = camera.width();
    t.source_height_px = camera.height();
    t.box = {100, 200, 50, 60};
    const CameraModel s2 = CameraInS2(camera, t);
    const CameraModel back = CameraInS0(s2, t);
    worst_back = std::max({worst_back,
                           std::abs(back.fx() - camera.fx()),
                           std::abs(back.cx() - camera.cx()),
                           std::abs(back.cy() - camera.cy())});
    const Eigen::Vector3d x(xy(rng), xy(rng), 1.0);
    const Eigen::Vector2d expected = t.S0ToS2(*camera.Project(x));
    worst = std::max(worst, (*s2.Project(x) - expected).norm());
    // A19 in S2 with the S2 camera gives the same line of sight as in S0.
    worst_ray = std::max(worst_ray, (s2.Unproject(expected) - x.normalized()).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_ray, 1e-11);
  EXPECT_LT(worst_back, 1e-9);
}

TEST(Recovery, SphericalAndCartesianAreInverses) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal(0.0, 1000.0);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p(normal(rng), normal(rng), normal(rng));
    const SphericalPosition s = CartesianToSpherical(p);
    EXPECT_LT((SphericalToCartesian(s.phi1_rad, s.phi2_rad, s.radius) - p).norm(), 1e-9);
    EXPECT_LE(std::abs(s.phi2_rad), std::numbers::pi / 2);
  }
  const SphericalPosition origin = CartesianToSpherical(Eigen::Vector3d::Zero());
  EXPECT_EQ(origin.radius, 0.0);
  EXPECT_FALSE(std::isnan(origin.phi1_rad) || std::isnan(origin.phi2_rad));
}

TEST(Recovery, PinholeLineOfSightIsKInverseAndAgreesWithTheModelWithoutDistortion) {
  const CameraModel camera(640, 480, 800.0, 820.0, 321.0, 239.5);
  const Eigen::Vector2d pixel(100.25, 400.75);
  Eigen::Matrix3d k;
  k << 800.0, 0, 321.0, 0, 820.0, 239.5, 0, 0, 1;
  const Eigen::Vector3d expected =
      (k.inverse() * Eigen::Vector3d(pixel.x(), pixel.y(), 1.0)).normalized();  // A19 as printed
  EXPECT_LT((LineOfSightPinhole(camera, pixel) - expected).norm(), 1e-15);
  EXPECT_LT((LineOfSight(camera, pixel) - expected).norm(), 1e-15);
}

// Every point label moved S0 → S2 → S0 returns to itself within 1e-9 (pixels, or 1e-9 relative
// for lengths), and the S2 values follow A1–A14.
TEST(PointLabels, EveryLabelRoundTripsThroughS2) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const PostprocTransform t = RandomTransform(rng);
    PointLabels s0;
    s0.cob_px = t.cob_s0_px;
    s0.cob_render_px = Eigen::Vector2d(u(rng) * 4000, u(rng) * 4000);
    s0.camera = CameraModel(t.source_width_px,
                            t.source_height_px,
                            2000,
                            2000,
                            0.5 * t.source_width_px,
                            0.5 * t.source_height_px);
    BodyPointLabels b;
    b.cof_px = Eigen::Vector2d(u(rng) * 4000, u(rng) * 4000);
    b.delta_px = *b.cof_px - s0.cob_px;
    b.range = 1e3 + u(rng) * 1e7;
    b.position_in_camera = {u(rng) * 1e4, -u(rng) * 1e4, b.range};
    b.camera_position_in_body = {-u(rng) * 1e6, u(rng) * 1e6, u(rng) * 1e5};
    const SphericalPosition angles = CartesianToSpherical(b.camera_position_in_body);
    b.phi1_rad = angles.phi1_rad;
    b.phi2_rad = angles.phi2_rad;
    b.phase_angle_rad = u(rng) * 3;
    b.bbox_silhouette_px = BoxPx(10, 20, 30, 40);
    s0.bodies = {b};
    const PointLabels s2 = PointLabelsS0ToS2(s0, t);
    const PointLabels back = PointLabelsS2ToS0(s2, t);
    const BodyPointLabels& b2 = s2.bodies[0];
    const BodyPointLabels& r = back.bodies[0];
    EXPECT_LT((back.cob_px - s0.cob_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((*back.cob_render_px - *s0.cob_render_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((*r.cof_px - *b.cof_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((*r.delta_px - *b.delta_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((*r.bbox_silhouette_px - *b.bbox_silhouette_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(std::abs(r.range / b.range - 1), 1e-12);
    EXPECT_LT((r.position_in_camera - b.position_in_camera).norm() / b.range, 1e-12);
    EXPECT_LT((r.camera_position_in_body - b.camera_position_in_body).norm() /
                  b.camera_position_in_body.norm(),
              1e-12);
    EXPECT_EQ(b2.phi1_rad, b.phi1_rad);  // A13
    EXPECT_EQ(b2.phi2_rad, b.phi2_rad);
    EXPECT_EQ(b2.phase_angle_rad, b.phase_angle_rad);  // A14
    // δ in S2 is CoF_S2 − CoB_S2: the offset transform is consistent with the point transform.
    EXPECT_LT((*b2.delta_px - (*b2.cof_px - s2.cob_px)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(std::abs(b2.range - b.range * t.output_width_px / t.gamma_u_px), 1e-6);
    // A17 + A18 with the exact S2 labels give back the S0 CoF and range.
    const OpticalObservation o = RecoverObservation(t, *b2.delta_px, b2.range);
    EXPECT_LT((o.cof_s0_px - *b.cof_px).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(std::abs(o.range_s0 / b.range - 1), 1e-12);
    // A16 with the unchanged angles.
    const Eigen::Vector3d p = RecoverSphericalS0(
        t, b2.phi1_rad, b2.phi2_rad, s2.bodies[0].camera_position_in_body.norm());
    EXPECT_LT((p - b.camera_position_in_body).norm() / b.camera_position_in_body.norm(), 1e-12);
    EXPECT_THROW(PointLabelsS0ToS2(s2, t), InputError);  // already in S2
  }
}

}  // namespace
}  // namespace celestim
