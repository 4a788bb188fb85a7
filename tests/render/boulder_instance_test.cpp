// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Boulders of a generated body rendered as Embree instances of shared rock meshes: the
// boulder_instance mask of each visible boulder is centred on the boulder's projection, the
// hierarchical classes follow the boulders' classes, and crater rims land where the projected
// rim circles are.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>

#include "core/model_generator.h"
#include "render/renderer.h"

namespace celestim {
namespace {

// A 100 m sphere strewn with 2–5 m boulders, seen from 150 m above its +Z pole.
ModelConfig BoulderField() {
  ModelConfig config;
  config.seed = 5;
  config.base.semi_axes_m = {100.0, 100.0, 100.0};
  config.target_faces = 80000;
  BoulderModel boulders;
  boulders.sfd = {3000, 2.0, 5.0, 3.0};
  boulders.min_embedded_fraction = 0.1;
  boulders.max_embedded_fraction = 0.3;
  boulders.prominent_diameter_m = 3.5;
  config.boulders = boulders;
  return config;
}

struct Scene {
  SceneDesc scene;
  GeometrySample sample;
};

Scene NadirView(const std::set<std::string>& labels) {
  Scene s;
  s.scene.camera = CameraModel::FromFieldOfView(512, 512, 30.0 * std::numbers::pi / 180.0);
  s.scene.sun.irradiance_W_m2 = 1361.0;
  s.scene.outputs.labels = labels;
  s.sample.bodies.push_back(Pose{});
  s.sample.camera.position_m = {0.0, 0.0, 250.0};
  s.sample.camera.orientation =
      LookAt(s.sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  s.sample.sun.direction = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  return s;
}

TEST(BoulderInstances, MaskCentroidsMatchProjectedBoulderCentres) {
  const GeneratedBody body = GenerateBody(BoulderField());
  ASSERT_GT(body.boulders.boulders.size(), 2900u);
  Renderer renderer(2);
  BodyDesc desc;
  desc.name = "field";
  const int id = renderer.AddBody(std::make_shared<const TriangleMesh>(body.surface), desc);
  renderer.AddSurfaceFeatures(id, body.boulders, body.craters);
  // Instancing: one BVH for the surface and one per rock mesh, none per boulder.
  EXPECT_EQ(renderer.NumMeshes(), 1 + static_cast<int>(body.boulders.rocks.size()));
  EXPECT_EQ(renderer.NumBoulders(id), static_cast<int>(body.boulders.boulders.size()));

  const Scene view = NadirView({"boulder_instance", "class_hierarchy", "instance"});
  const RenderedFrame frame = renderer.Render(view.scene, view.sample);
  const cv::Mat& mask = frame.labels.at("boulder_instance");
  const cv::Mat& classes = frame.labels.at("class_hierarchy");
  struct Moments {
    double n = 0, u = 0, v = 0;
    bool touches_border = false;
  };
  std::map<int, Moments> moments;
  std::size_t class_mismatches = 0;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      const int b = mask.at<uint16_t>(r, c);
      const int k = classes.at<uint8_t>(r, c);
      if (b == 0) {
        class_mismatches += k > 1;
        continue;
      }
      const Boulder& boulder = body.boulders.boulders[static_cast<std::size_t>(b - 1)];
      class_mismatches += k != static_cast<int>(boulder.boulder_class);
      Moments& m = moments[b];
      m.n += 1;
      m.u += c + 0.5;
      m.v += r + 0.5;
      m.touches_border |= r == 0 || c == 0 || r == mask.rows - 1 || c == mask.cols - 1;
    }
  }
  EXPECT_EQ(class_mismatches, 0u);
  // Boulder pixels still carry the body's pass index in the instance label.
  EXPECT_EQ(frame.labels.at("instance").at<uint16_t>(256, 256), 1);

  const RigidTransform camera_from_body = CameraFromBody(view.sample.camera, Pose{});
  int tested = 0;
  double worst_px = 0, sum_px = 0;
  for (const auto& [b, m] : moments) {
    if (m.n < 20 || m.touches_border) continue;  // too small to centre, or cut by the frame
    const Boulder& boulder = body.boulders.boulders[static_cast<std::size_t>(b - 1)];
    // Visible: the mask holds at least 70 % of the projected volume-equivalent disk (so it is
    // neither hidden behind the body's limb nor by another boulder).
    const Eigen::Vector3d centre = camera_from_body * boulder.position_m;
    const double disk_px =
        std::numbers::pi *
        std::pow(0.5 * boulder.diameter_m * view.scene.camera.fx() / centre.z(), 2);
    if (m.n < 0.7 * disk_px) continue;
    const auto projected = view.scene.camera.Project(centre);
    ASSERT_TRUE(projected.has_value());
    const double error_px = std::hypot(m.u / m.n - projected->x(), m.v / m.n - projected->y());
    worst_px = std::max(worst_px, error_px);
    sum_px += error_px;
    ++tested;
    EXPECT_LT(error_px, 1.0) << "boulder " << b << " (" << m.n << " px)";
  }
  std::printf("boulder mask centroids: %d boulders tested, mean %.3f px, worst %.3f px\n",
              tested,
              sum_px / std::max(tested, 1),
              worst_px);
  EXPECT_GT(tested, 100);
}

TEST(BoulderInstances, CraterRimsLieOnTheProjectedRimCircles) {
  ModelConfig config;
  config.seed = 3;
  config.base.semi_axes_m = {100.0, 100.0, 100.0};
  config.target_faces = 200000;
  CraterModel craters;
  craters.sfd = {30, 10.0, 30.0, 2.0};
  craters.max_overlap = 0.0;  // separate rims: each rim point belongs to one crater
  config.craters = craters;
  const GeneratedBody body = GenerateBody(config);
  Renderer renderer(2);
  const BodyDesc desc;
  const int id = renderer.AddBody(std::make_shared<const TriangleMesh>(body.surface), desc);
  renderer.AddSurfaceFeatures(id, body.boulders, body.craters);
  const Scene view = NadirView({"crater_rim"});
  const RenderedFrame frame = renderer.Render(view.scene, view.sample);
  const cv::Mat& rims = frame.labels.at("crater_rim");
  const RigidTransform camera_from_body = CameraFromBody(view.sample.camera, Pose{});
  int points = 0, hits = 0;
  for (const Crater& crater : body.craters) {
    // Points of the rim crest: radius R around the centre in the crater's tangent plane,
    // raised by the rim height; only craters facing the camera.
    if (crater.normal.z() < 0.6) continue;
    const Eigen::Vector3d t1 = crater.normal.cross(Eigen::Vector3d::UnitX()).normalized();
    const Eigen::Vector3d t2 = crater.normal.cross(t1);
    for (int k = 0; k < 72; ++k) {
      const double a = 2 * std::numbers::pi * k / 72;
      const Eigen::Vector3d rim = crater.centre_m + crater.rim_height_m * crater.normal +
                                  0.5 * crater.diameter_m * (std::cos(a) * t1 + std::sin(a) * t2);
      const auto px = view.scene.camera.Project(camera_from_body * rim);
      if (!px || px->x() < 1 || px->y() < 1 || px->x() > 511 || px->y() > 511) continue;
      ++points;
      bool found = false;  // the crater's id within one pixel of the projected rim point
      for (int dr = -1; dr <= 1 && !found; ++dr) {
        for (int dc = -1; dc <= 1 && !found; ++dc) {
          found = rims.at<uint16_t>(static_cast<int>(px->y()) + dr,
                                    static_cast<int>(px->x()) + dc) == crater.id;
        }
      }
      hits += found;
    }
  }
  std::printf("crater rim points: %d of %d on their crater's rim mask\n", hits, points);
  ASSERT_GT(points, 100);
  EXPECT_GT(hits, 0.97 * points);
}

}  // namespace
}  // namespace celestim
