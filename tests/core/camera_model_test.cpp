// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/frames.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

TEST(CameraModel, FieldOfViewGivesFocalLength) {
  // 90° across 1000 px: the image edge is at tan(45°) = 1 in normalised coordinates.
  const CameraModel camera = CameraModel::FromFieldOfView(1000, 500, std::numbers::pi / 2);
  EXPECT_NEAR(camera.fx(), 500.0, 1e-9);
  EXPECT_DOUBLE_EQ(camera.cx(), 500.0);
  EXPECT_DOUBLE_EQ(camera.cy(), 250.0);
  const auto edge = camera.Project({1.0, 0.0, 1.0});
  ASSERT_TRUE(edge);
  EXPECT_NEAR(edge->x(), 1000.0, 1e-9);
  const CameraModel by_height = CameraModel::FromFieldOfView(1000, 500, std::numbers::pi / 2, true);
  EXPECT_NEAR(by_height.fx(), 250.0, 1e-9);
}

TEST(CameraModel, FocalLengthAndPixelPitch) {
  // 50 mm lens, 5 µm pixels: 10 000 px focal length.
  const CameraModel camera = CameraModel::FromFocalLength(2048, 2048, 50e-3, 5e-6);
  EXPECT_NEAR(camera.fx(), 10000.0, 1e-6);
}

TEST(CameraModel, PixelCentreConvention) {
  const CameraModel camera = CameraModel::FromFieldOfView(4, 4, std::numbers::pi / 2);
  // The boresight goes through the image centre, the corner between pixels (1,1) and (2,2).
  const auto centre = camera.Project({0, 0, 1});
  ASSERT_TRUE(centre);
  EXPECT_DOUBLE_EQ(centre->x(), 2.0);
  EXPECT_DOUBLE_EQ(centre->y(), 2.0);
  // +X right, +Y down.
  EXPECT_GT(camera.Project({0.1, 0.2, 1})->x(), 2.0);
  EXPECT_GT(camera.Project({0.1, 0.2, 1})->y(), 2.0);
}

TEST(CameraModel, BehindCameraDoesNotProject) {
  const CameraModel camera = CameraModel::FromFieldOfView(100, 100, 0.5);
  EXPECT_FALSE(camera.Project({0, 0, -1}));
  EXPECT_FALSE(camera.Project({1, 0, 0}));
}

TEST(CameraModel, DistortionMatchesFormula) {
  BrownConrady d{0.1, -0.05, 0.01, 0.001, -0.002};
  const CameraModel camera(640, 480, 500, 510, 321.5, 239.25, d);
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  const double radial = 1 + d.k1 * r2 + d.k2 * r2 * r2 + d.k3 * r2 * r2 * r2;
  const double xd = x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x);
  const double yd = y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y;
  const auto pixel = camera.Project({x * 2, y * 2, 2});
  ASSERT_TRUE(pixel);
  EXPECT_NEAR(pixel->x(), 500 * xd + 321.5, 1e-9);
  EXPECT_NEAR(pixel->y(), 510 * yd + 239.25, 1e-9);
}

TEST(CameraModel, ProjectUnprojectRoundTrip) {
  for (const BrownConrady& d : {BrownConrady{},
                                BrownConrady{-0.28, 0.07, 0.0, 1e-3, -5e-4},
                                BrownConrady{0.15, 0.02, -0.01, 0, 0}}) {
    const CameraModel camera(1024, 768, 900, 900, 515.3, 380.1, d);
    for (double u = 0.5; u < 1024; u += 51.1) {
      for (double v = 0.5; v < 768; v += 47.3) {
        const Eigen::Vector3d ray = camera.Unproject({u, v});
        EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
        EXPECT_GT(ray.z(), 0.0);
        const auto back = camera.Project(ray * 7.5);
        ASSERT_TRUE(back);
        EXPECT_NEAR(back->x(), u, 1e-6) << "k1=" << d.k1 << " at " << u << "," << v;
        EXPECT_NEAR(back->y(), v, 1e-6);
      }
    }
  }
}

// r_d = r (1 + k1 r²) with k1 = −0.5 turns back where 1 − 1.5 r² = 0: r = √(2/3), r_d = √(2/3)·2/3.
TEST(CameraModel, DistortionFoldIsFoundAndNothingProjectsBeyondIt) {
  BrownConrady d;
  d.k1 = -0.5;
  const CameraModel camera(100, 100, 100.0, 100.0, 50.0, 50.0, d);
  EXPECT_NEAR(camera.FoldRadius(), std::sqrt(2.0 / 3.0), 1e-12);
  EXPECT_NEAR(camera.MaxDistortedRadius(), std::sqrt(2.0 / 3.0) * 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(camera.CornerDistortedRadius(), std::sqrt(0.5), 1e-12);
  // Inside the fold a point projects and comes back; beyond it, it does not project (without
  // the check, r = 1.2 would land at r_d = 0.336, inside the image).
  EXPECT_TRUE(camera.Project({0.5, 0.0, 1.0}).has_value());
  EXPECT_FALSE(camera.Project({1.2, 0.0, 1.0}).has_value());
  const Eigen::Vector3d ray = camera.Unproject({50.0 + 30.0, 50.0});
  EXPECT_NEAR((*camera.Project(ray) - Eigen::Vector2d(80.0, 50.0)).norm(), 0.0, 1e-9);
  // A distorted radius the lens never reaches (0.6 > 0.544) has no ray.
  const Eigen::Vector2d none = camera.Undistort({0.6, 0.0});
  EXPECT_TRUE(std::isnan(none.x()) && std::isnan(none.y()));
  EXPECT_TRUE(std::isinf(CameraModel(10, 10, 5.0, 5.0, 5.0, 5.0).FoldRadius()));
  BrownConrady barrel_free;
  barrel_free.k1 = 0.2;  // pincushion: r_d grows for ever
  EXPECT_TRUE(std::isinf(CameraModel(10, 10, 5.0, 5.0, 5.0, 5.0, barrel_free).FoldRadius()));
}

TEST(CameraModel, SceneFileRefusesALensThatFoldsInsideTheImage) {
  const auto scene = [](double k1) {
    const std::string text = R"({"camera": {"resolution_px": [100, 100], "fov_deg": 60,
        "distortion": {"k1": )" +
                             std::to_string(k1) + "}}}";
    return ReadScene(ParseJsonText(text, "s.json"), "s.json");
  };
  EXPECT_NO_THROW(scene(-0.1));  // corners at r_d = 0.816 < 1.217
  try {
    scene(-0.5);  // largest r_d 0.544 < the corners' 0.816
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/camera/distortion") << e.what();
  }
}

TEST(LookAt, RefusesAnUpVectorAlongTheView) {
  EXPECT_THROW(LookAt({0, 0, 0}, {0, 0, 10}, {0, 0, 1}), InputError);
  EXPECT_THROW(LookAt({0, 0, 0}, {0, 0, 10}, {0, 0, -3}), InputError);
  EXPECT_THROW(LookAt({0, 0, 0}, {0, 0, 10}, {0, 0, 0}), InputError);
  EXPECT_THROW(LookAt({1, 2, 3}, {1, 2, 3}, {0, 1, 0}), InputError);
  const Eigen::Quaterniond q = LookAt({0, 0, 0}, {0, 0, 10}, {0, -1, 1e-3});
  EXPECT_NEAR((q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace celestim
