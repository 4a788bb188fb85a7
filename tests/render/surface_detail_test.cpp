// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Sub-facet detail: the relief's RMS follows the configured power law, crater populations follow
// their size-frequency distribution, a surface point gets the same height whoever computes it,
// the amplified surface is closed where tessellation levels change, and a close-up render of an
// amplified sphere has no hole inside its silhouette and no NaN.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <set>
#include <utility>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/frames.h"
#include "core/procedural_body.h"
#include "render/line_scan.h"
#include "render/renderer.h"
#include "render/scene_builder.h"
#include "render/surface_detail.h"

namespace celestim {
namespace {

SurfaceDetailDesc ReliefOnly(double rms_m, double wavelength_m, double hurst) {
  SurfaceDetailDesc desc;
  desc.seed = 3;
  desc.relief.rms_height_m = rms_m;
  desc.relief.wavelength_m = wavelength_m;
  desc.relief.hurst = hurst;
  return desc;
}

// RMS of the height over many random points of a plane, keeping scales down to `spacing_m`.
double ReliefRms(const SurfaceHeight& height, double spacing_m, double extent_m) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-extent_m, extent_m);
  double sum2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d point(coordinate(rng), coordinate(rng), 1000.0);
    const double h = height.Height(point, Eigen::Vector3d::UnitZ(), spacing_m);
    sum2 += h * h;
  }
  return std::sqrt(sum2 / n);
}

TEST(SurfaceDetail, OneOctaveHasTheConfiguredRms) {
  for (const double wavelength : {0.25, 4.0}) {
    SurfaceDetailDesc desc = ReliefOnly(0.3, 1.0, 0.8);
    desc.relief.max_wavelength_m = wavelength;
    desc.relief.min_wavelength_m = wavelength;
    const SurfaceHeight height(desc, "plane", 100.0);
    const double expected = 0.3 * std::pow(wavelength, 0.8);
    EXPECT_NEAR(ReliefRms(height, 1e-6, 200.0 * wavelength) / expected, 1.0, 0.03) << wavelength;
  }
}

TEST(SurfaceDetail, PowerLawSpectrumOverOctaves) {
  // Octaves 8, 4, 2, 1 m: total variance Σ (0.5 λ^H)² for H = 0.5.
  SurfaceDetailDesc desc = ReliefOnly(0.5, 1.0, 0.5);
  desc.relief.max_wavelength_m = 8.0;
  desc.relief.min_wavelength_m = 1.0;
  const SurfaceHeight height(desc, "plane", 100.0);
  double variance = 0;
  for (const double l : {8.0, 4.0, 2.0, 1.0}) variance += 0.25 * l;
  EXPECT_NEAR(ReliefRms(height, 1e-6, 1000.0) / std::sqrt(variance), 1.0, 0.03);
  // At a spacing of 1 m only the 8 and 4 m octaves survive (weights 1 at ≥ 4 spacings).
  EXPECT_NEAR(ReliefRms(height, 1.0, 1000.0) / std::sqrt(0.25 * 12.0), 1.0, 0.03);
}

TEST(SurfaceDetail, HeightDependsOnTheBodySeedAndPointOnly) {
  SurfaceDetailDesc desc = ReliefOnly(0.5, 1.0, 0.8);
  desc.craters.density_per_m2 = 0.05;
  desc.boulders.density_per_m2 = 0.02;
  desc.boulders.slope = 2.5;
  const SurfaceHeight a(desc, "bennu", 20.0), b(desc, "bennu", 20.0), other(desc, "ryugu", 20.0);
  desc.seed = 4;
  const SurfaceHeight reseeded(desc, "bennu", 20.0);
  int differs_by_name = 0, differs_by_seed = 0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d point(13.1 * k, -7.3 * k, 251.0);
    const Eigen::Vector3d normal = point.normalized();
    const double h = a.Height(point, normal, 0.01);
    EXPECT_EQ(h, b.Height(point, normal, 0.01));  // bit for bit
    differs_by_name += h != other.Height(point, normal, 0.01);
    differs_by_seed += h != reseeded.Height(point, normal, 0.01);
  }
  EXPECT_GT(differs_by_name, 95);
  EXPECT_GT(differs_by_seed, 95);
}

// Fraction of a plane inside at least one crater, and the number of craters seen, against the
// size-frequency distribution: N(>D) = c D^−2 between 1 and 8 m.
TEST(SurfaceDetail, CratersFollowTheirSizeFrequencyDistribution) {
  SurfaceDetailDesc desc;
  desc.seed = 9;
  desc.craters.density_per_m2 = 0.02;
  desc.craters.slope = 2.0;
  desc.craters.min_diameter_m = 1.0;
  desc.craters.max_diameter_m = 8.0;
  const SurfaceHeight height(desc, "plane", 100.0);
  const double extent_m = 300.0, step_m = 0.25;
  std::set<std::uint64_t> seen;
  std::size_t inside = 0, points = 0;
  for (double x = 0; x < extent_m; x += step_m) {
    for (double y = 0; y < extent_m; y += step_m) {
      DetailFeature feature;
      height.Height({x, y, 0.1}, Eigen::Vector3d::UnitZ(), 1e-3, &feature);
      ++points;
      if (feature.kind == DetailFeature::Kind::kCrater) {
        ++inside;
        seen.insert(feature.id);
      }
    }
  }
  // Expected areal fraction: 1 − exp(−∫ n(D) π D²/4 dD), n(D) = 2 c D^−3.
  const double covered = 2.0 * 0.02 * std::numbers::pi / 4.0 * std::log(8.0);
  EXPECT_NEAR(static_cast<double>(inside) / points / (1.0 - std::exp(-covered)), 1.0, 0.1);
  const double expected_count = 0.02 * (1.0 - 1.0 / 64.0) * extent_m * extent_m;
  EXPECT_NEAR(static_cast<double>(seen.size()),
              expected_count,
              4.0 * std::sqrt(expected_count) + 0.03 * expected_count);
}

TEST(SurfaceDetail, RocksStandOnTheSurfaceUpToTheirHeight) {
  SurfaceDetailDesc desc;
  desc.boulders.density_per_m2 = 0.01;
  desc.boulders.slope = 2.5;
  desc.boulders.min_diameter_m = 1.0;
  desc.boulders.max_diameter_m = 4.0;
  desc.boulders.height_to_diameter = 0.5;
  const SurfaceHeight height(desc, "plane", 100.0);
  double highest = 0;
  std::size_t on_rock = 0;
  for (double x = 0; x < 200; x += 0.2) {
    for (double y = 0; y < 200; y += 0.2) {
      DetailFeature feature;
      const double h = height.Height({x, y, 0.0}, Eigen::Vector3d::UnitZ(), 1e-3, &feature);
      ASSERT_GE(h, 0.0);  // rocks only add
      if (feature.kind == DetailFeature::Kind::kBoulder) {
        ++on_rock;
        EXPECT_GT(h, 0.0);
      }
      highest = std::max(highest, h);
    }
  }
  EXPECT_GT(on_rock, 0u);
  EXPECT_LE(highest, 0.5 * 4.0 + 1e-9);  // the exposed height of the largest rock
  EXPECT_GT(highest, 0.5 * 1.0 * 0.6);
}

// Two views whose cameras are at the same range from a model vertex give that vertex the same
// displaced position, bit for bit: detail is a function of the point and the scale kept.
TEST(SurfaceDetail, AVertexIsDisplacedTheSameFromTwoViews) {
  const TriangleMesh sphere = MakeGeodesicSphere(20, 100.0);
  SurfaceDetailDesc desc = ReliefOnly(0.5, 4.0, 0.8);
  desc.craters.density_per_m2 = 0.02;
  const SurfaceHeight height(desc, "ball", 9.0);
  const MeshEdges edges = BuildMeshEdges(sphere);
  TriangleMesh copy = sphere;
  const std::vector<Eigen::Vector3f> normals = [&] {
    std::vector<Eigen::Vector3f> n;
    for (const auto& v : sphere.vertices_m) n.push_back(v.normalized());
    return n;
  }();
  const std::size_t v = 0;
  const Eigen::Vector3d target = sphere.vertices_m[v].cast<double>();
  const Eigen::Vector3d up = target.normalized();
  const Eigen::Vector3d side = up.unitOrthogonal();
  std::vector<Eigen::Vector3d> placed;
  for (const double tilt : {0.0, 0.6}) {
    DetailView view;
    const Eigen::Vector3d dir = (std::cos(tilt) * up + std::sin(tilt) * side).normalized();
    view.camera_in_body = target + 40.0 * dir;
    view.axis_in_body = -dir;
    view.half_angle_rad = 0.3;
    view.pixel_angle_rad = 1e-2;
    const AmplifiedSurface s = AmplifySurface(copy, normals, edges, height, view);
    EXPECT_TRUE(s.refined);
    EXPECT_GT(s.mesh->NumFaces(), 3 * sphere.NumFaces() / 2);
    EXPECT_EQ(s.spacing_scale, 1.0);  // the budget did not coarsen one view
    placed.push_back(s.mesh->vertices_m[v].cast<double>() + s.origin_m);
  }
  EXPECT_LT((placed[0] - placed[1]).norm(), 1e-5);  // float rounding relative to each origin
  EXPECT_GT((placed[0] - target).norm(), 1e-4);     // and it was displaced
}

// Every edge of a non-degenerate face is met once in each direction: the surface is closed,
// with no crack where a finely tessellated face meets a coarse one.
TEST(SurfaceDetail, AmplifiedSurfaceIsClosedAcrossLevelChanges) {
  const TriangleMesh sphere = MakeGeodesicSphere(12, 100.0);
  SurfaceDetailDesc desc = ReliefOnly(1.0, 8.0, 0.8);
  desc.craters.density_per_m2 = 0.01;
  desc.boulders.density_per_m2 = 0.01;
  const SurfaceHeight height(desc, "ball", 15.0);
  const MeshEdges edges = BuildMeshEdges(sphere);
  std::vector<Eigen::Vector3f> normals;
  for (const auto& v : sphere.vertices_m) normals.push_back(v.normalized());
  DetailView view;
  view.camera_in_body = {0, 0, 130};
  view.axis_in_body = Eigen::Vector3d(0.3, 0, -1).normalized();
  view.half_angle_rad = 0.4;
  view.pixel_angle_rad = 2e-3;
  const AmplifiedSurface s = AmplifySurface(sphere, normals, edges, height, view);
  ASSERT_GE(s.triangles_per_face, 16.0);
  // Each directed edge, and each reversed: equal sorted lists with no repeats mean every edge
  // is met exactly once in each direction.
  std::vector<std::pair<int, int>> forward, backward;
  std::size_t faces = 0;
  for (const Eigen::Vector3i& f : s.mesh->faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;  // collapsed on a coarse edge
    ++faces;
    for (int k = 0; k < 3; ++k) {
      forward.emplace_back(f[k], f[(k + 1) % 3]);
      backward.emplace_back(f[(k + 1) % 3], f[k]);
    }
  }
  std::sort(forward.begin(), forward.end());
  std::sort(backward.begin(), backward.end());
  std::size_t unmatched = 0;
  for (std::size_t k = 0; k < forward.size(); ++k) {
    unmatched += forward[k] != backward[k] || (k > 0 && forward[k] == forward[k - 1]);
  }
  EXPECT_GT(faces, 20u * 144u);
  EXPECT_EQ(unmatched, 0u);
  for (const Eigen::Vector3f& v : s.mesh->vertices_m) ASSERT_TRUE(v.allFinite());
}

BodyDesc DetailedBall(double radius_m) {
  BodyDesc body;
  body.name = "ball";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_radius_m = radius_m;
  body.shape.sphere_frequency = 16;
  body.material = {"lommel_seeliger", {{"albedo", 0.2}}};
  SurfaceDetailDesc detail = ReliefOnly(0.01 * radius_m, 0.05 * radius_m, 0.8);
  detail.craters.density_per_m2 = 2.0 / (radius_m * radius_m);
  detail.boulders.density_per_m2 = 0.5 / (radius_m * radius_m);
  detail.boulders.slope = 2.5;
  detail.spacing_px = 3.0;
  body.detail = detail;
  return body;
}

// A close-up of an amplified sphere: every pixel whose ray passes well inside the sphere (by
// more than the deepest detail) meets the surface; no NaN; two renders are identical.
TEST(SurfaceDetail, CloseUpRenderHasNoHoleInsideTheSilhouette) {
  const double radius_m = 100.0;
  const BodyDesc body = DetailedBall(radius_m);
  Renderer renderer(2);
  BodyGeometryCache cache;
  AddBody(renderer, cache.Get(body), body);
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(256, 256, 0.9);
  scene.outputs.labels = {"mask_silhouette", "depth_range"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -(radius_m + 60.0)};
  sample.sun.direction = Eigen::Vector3d(0.5, -0.3, -1.0).normalized();
  const RenderedFrame frame = renderer.Render(scene, sample);
  const RenderedFrame again = renderer.Render(scene, sample);
  EXPECT_EQ(cv::norm(frame.radiance, again.radiance, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(frame.labels.at("depth_range"), again.labels.at("depth_range"), cv::NORM_INF),
            0.0);
  ASSERT_TRUE(cv::checkRange(frame.radiance));
  const cv::Mat& mask = frame.labels.at("mask_silhouette/ball");
  const double margin_m = 0.1 * radius_m;  // far more than relief, craters and rocks reach
  std::size_t inside = 0, holes = 0;
  for (int row = 0; row < 256; ++row) {
    for (int col = 0; col < 256; ++col) {
      const Eigen::Vector3d dir = scene.camera.Unproject({col + 0.5, row + 0.5});
      const Eigen::Vector3d to_centre = -sample.camera.position_m;
      const double miss = (to_centre - to_centre.dot(dir) * dir).norm();
      if (miss > radius_m - margin_m) continue;
      ++inside;
      holes += mask.at<uint8_t>(row, col) == 0;
    }
  }
  EXPECT_GT(inside, 10000u);
  EXPECT_EQ(holes, 0u);
  // The detail shows: the same view without it differs.
  BodyDesc plain = body;
  plain.detail.reset();
  Renderer flat(2);
  AddBody(flat, cache.Get(plain), plain);
  const RenderedFrame smooth = flat.Render(scene, sample);
  EXPECT_GT(cv::norm(frame.radiance, smooth.radiance, cv::NORM_L1) /
                cv::norm(smooth.radiance, cv::NORM_L1),
            0.05);
}

// A line-scan frame over an amplified sphere: its rows share one surface built for the frame's
// view, whose extended camera holds every row's ground line; the frame has no hole and differs
// from rows that each build their own surface only by the level-of-detail differences between
// the two views (under 2 % mean).
TEST(SurfaceDetail, LineScanRowsShareOneSurfaceBuiltForTheFrame) {
  const double radius_m = 100.0;
  const BodyDesc body = DetailedBall(radius_m);
  Renderer renderer(2);
  BodyGeometryCache cache;
  AddBody(renderer, cache.Get(body), body);
  ASSERT_TRUE(renderer.HasDetail());
  SceneDesc scene;
  scene.camera = CameraModel(128, 1, 256.0, 256.0, 64.0, 0.5);  // 0.23 m pixels at 60 m
  scene.line_scan = true;
  scene.outputs.labels = {"mask_silhouette"};
  std::vector<GeometrySample> rows(64);
  for (int r = 0; r < 64; ++r) {
    rows[r].bodies = {Pose{}};
    rows[r].camera.position_m = {0, -10.0 + 0.3 * r, -(radius_m + 60.0)};
    rows[r].sun.direction = Eigen::Vector3d(0.5, -0.3, -1.0).normalized();
  }
  const std::optional<LineScanFrameView> view = FrameViewOfLineScan(renderer, scene, rows);
  ASSERT_TRUE(view);
  const CameraModel& frame_camera = view->scene.camera;
  EXPECT_GT(frame_camera.height(), 64 * 1.2);  // 0.3 m a row at 0.23 m a pixel, plus margins
  EXPECT_LT(frame_camera.height(), 64 * 1.3 + 40);
  for (const GeometrySample& row : rows) {
    // The row's middle ray meets the ball; that point lies inside the frame view's image.
    const Eigen::Vector3d o = row.camera.position_m, d(0, 0, 1);
    const double t = -o.dot(d) - std::sqrt(std::pow(o.dot(d), 2) - o.squaredNorm() + 1e4);
    const std::optional<Eigen::Vector2d> px = frame_camera.Project(
        view->sample.camera.orientation.conjugate() * (o + t * d - view->sample.camera.position_m));
    ASSERT_TRUE(px);
    EXPECT_GT(px->y(), 8.0);
    EXPECT_LT(px->y(), frame_camera.height() - 8.0);
  }

  const RenderedFrame frame = RenderLineScan(renderer, scene, rows);
  EXPECT_GT(frame.stats.amplified_triangles, 1000u);
  ASSERT_TRUE(cv::checkRange(frame.radiance));
  EXPECT_EQ(cv::countNonZero(frame.labels.at("mask_silhouette/ball")), 64 * 128);
  cv::Mat per_row(64, 128, CV_32FC1);
  for (int r = 0; r < 64; ++r) renderer.Render(scene, rows[r]).radiance.copyTo(per_row.row(r));
  const double difference =
      cv::norm(frame.radiance, per_row, cv::NORM_L1) / cv::norm(per_row, cv::NORM_L1);
  EXPECT_LT(difference, 0.02);
  // The same surface, not a flat one: without detail the frame differs by far more.
  BodyDesc plain = body;
  plain.detail.reset();
  Renderer flat(2);
  AddBody(flat, cache.Get(plain), plain);
  const RenderedFrame smooth = RenderLineScan(flat, scene, rows);
  const double detail_shows = cv::norm(frame.radiance, smooth.radiance, cv::NORM_L1) /
                              cv::norm(smooth.radiance, cv::NORM_L1);
  std::printf("line scan: frame surface vs per-row surfaces %.4f, vs no detail %.4f (mean)\n",
              difference,
              detail_shows);
  EXPECT_GT(detail_shows, 5 * difference);
}

// Labels on an amplified sphere describe the amplified surface: the body point of each pixel
// lies at its depth along the pixel's ray and off the model's sphere by the detail's height;
// amplified rocks carry boulder_instance values from 32768 up and class 2 or 3, the rest of the
// surface class 1; amplified craters carry crater_rim values from 32768 up.
TEST(SurfaceDetail, LabelsDescribeTheAmplifiedSurface) {
  const double radius_m = 100.0;
  BodyDesc body = DetailedBall(radius_m);
  body.detail->boulders.density_per_m2 = 0.02;
  body.detail->craters.density_per_m2 = 0.02;
  Renderer renderer(2);
  BodyGeometryCache cache;
  AddBody(renderer, cache.Get(body), body);
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(160, 160, 0.6);
  scene.outputs.labels = {"mask_silhouette",
                          "depth_range",
                          "body_xyz",
                          "boulder_instance",
                          "class_hierarchy",
                          "crater_rim"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -(radius_m + 30.0)};
  sample.sun.direction = Eigen::Vector3d(0.5, -0.3, -1.0).normalized();
  const RenderedFrame frame = renderer.Render(scene, sample);
  ASSERT_GT(frame.stats.amplified_triangles, 0u);
  const cv::Mat& mask = frame.labels.at("mask_silhouette/ball");
  const cv::Mat& depth = frame.labels.at("depth_range");
  const cv::Mat& xyz = frame.labels.at("body_xyz");
  const cv::Mat& rocks = frame.labels.at("boulder_instance");
  const cv::Mat& classes = frame.labels.at("class_hierarchy");
  const cv::Mat& rims = frame.labels.at("crater_rim");
  std::size_t on_body = 0, on_rock = 0, on_rim = 0, off_sphere = 0;
  double worst_depth_error = 0;
  for (int row = 0; row < 160; ++row) {
    for (int col = 0; col < 160; ++col) {
      if (mask.at<uint8_t>(row, col) == 0) continue;
      ++on_body;
      const cv::Vec3f p = xyz.at<cv::Vec3f>(row, col);
      const Eigen::Vector3d point(p[0], p[1], p[2]);
      worst_depth_error =
          std::max(worst_depth_error,
                   std::abs((point - sample.camera.position_m).norm() - depth.at<float>(row, col)));
      off_sphere += std::abs(point.norm() - radius_m) > 1e-3;
      const uint16_t rock = rocks.at<uint16_t>(row, col);
      const uint8_t cls = classes.at<uint8_t>(row, col);
      if (rock != 0) {
        ++on_rock;
        EXPECT_GE(rock, 32768);
        EXPECT_TRUE(cls == 2 || cls == 3) << int(cls);
      } else {
        EXPECT_EQ(cls, 1);
      }
      const uint16_t rim = rims.at<uint16_t>(row, col);
      if (rim != 0) {
        ++on_rim;
        EXPECT_GE(rim, 32768);
      }
    }
  }
  EXPECT_GT(on_body, 10000u);
  EXPECT_LT(worst_depth_error, 1e-3);  // float depth at ~30 m
  EXPECT_GT(off_sphere, on_body / 2);  // the surface is not the model's
  EXPECT_GT(on_rock, 20u);
  EXPECT_GT(on_rim, 20u);
}

// A descent from 100 km to 1 m above an amplified sphere (radius 100 m): no pixel whose ray
// passes deeper than any crater inside the sphere misses the surface at any level of detail, no
// NaN, and popping stays under the shot noise. Popping: the image change from the level of
// detail alone between consecutive frames 1 % apart in range (the vertex spacing scaled by
// 1.01, the camera fixed), in units of the shot noise √e of the pixel, the body's mean at
// 10 000 e⁻: its 99th percentile over the body is < 1 and its mean < 0.2. (A lone pixel may
// still flip at a shadow edge: a point-sampled shadow ray is either blocked or not.)
TEST(SurfaceDetail, DescentHasNoHoleNoNaNAndPopsBelowShotNoise) {
  const double radius_m = 100.0;
  BodyDesc body;
  body.name = "ball";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_radius_m = radius_m;
  body.shape.sphere_frequency = 16;
  body.material = {"lommel_seeliger", {{"albedo", 0.2}}};
  SurfaceDetailDesc detail = ReliefOnly(0.02, 1.0, 0.8);
  detail.craters.density_per_m2 = 0.01;
  detail.craters.max_diameter_m = 6.0;
  detail.boulders.density_per_m2 = 0.02;
  detail.boulders.max_diameter_m = 0.4;
  body.detail = detail;
  // Deeper than any crater (0.15 · 6 m) plus the facets' sagitta under the sphere (~0.1 m).
  const double margin_m = 1.2;
  BodyGeometryCache cache;
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(128, 128, 60.0 * std::numbers::pi / 180.0);
  scene.outputs.labels = {"mask_silhouette"};
  const Eigen::Vector3d up = Eigen::Vector3d(0.2, 0.1, -1.0).normalized();
  std::size_t frames_amplified = 0;
  for (const double altitude_m : {1e5, 1e4, 1e3, 300.0, 100.0, 30.0, 10.0, 3.0, 1.0}) {
    GeometrySample sample;
    sample.bodies = {Pose{}};
    sample.camera.position_m = (radius_m + altitude_m) * up;
    sample.camera.orientation =
        LookAt(sample.camera.position_m, Eigen::Vector3d::Zero(), up.unitOrthogonal());
    sample.sun.direction = Eigen::Vector3d(0.8, 0.3, -0.6).normalized();
    BodyDesc coarser = body;
    coarser.detail->spacing_px *= 1.01;
    Renderer renderer(2), renderer_coarser(2);
    AddBody(renderer, cache.Get(body), body);
    AddBody(renderer_coarser, cache.Get(coarser), coarser);
    const RenderedFrame frame = renderer.Render(scene, sample);
    frames_amplified += frame.stats.amplified_triangles > 0;
    ASSERT_TRUE(cv::checkRange(frame.radiance)) << altitude_m;
    const cv::Mat& mask = frame.labels.at("mask_silhouette/ball");
    std::size_t holes = 0;
    const Eigen::Matrix3d inertial_from_camera = sample.camera.orientation.toRotationMatrix();
    for (int row = 0; row < 128; ++row) {
      for (int col = 0; col < 128; ++col) {
        const Eigen::Vector3d dir =
            inertial_from_camera * scene.camera.Unproject({col + 0.5, row + 0.5});
        const Eigen::Vector3d to_centre = -sample.camera.position_m;
        if (to_centre.dot(dir) <= 0) continue;
        if ((to_centre - to_centre.dot(dir) * dir).norm() > radius_m - margin_m) continue;
        holes += mask.at<uint8_t>(row, col) == 0;
      }
    }
    EXPECT_EQ(holes, 0u) << "altitude " << altitude_m << " m";
    if (frame.stats.amplified_triangles == 0) continue;
    const RenderedFrame other = renderer_coarser.Render(scene, sample);
    double sum_body = 0;
    int on_body = 0;
    for (int row = 0; row < 128; ++row) {
      for (int col = 0; col < 128; ++col) {
        if (mask.at<uint8_t>(row, col) == 0) continue;
        sum_body += frame.radiance.at<float>(row, col);
        ++on_body;
      }
    }
    ASSERT_GT(sum_body, 0.0);
    const double electrons_per_radiance = 10000.0 * on_body / sum_body;
    std::vector<double> change;  // |Δe| / √e per body pixel
    for (int row = 0; row < 128; ++row) {
      for (int col = 0; col < 128; ++col) {
        if (mask.at<uint8_t>(row, col) == 0) continue;
        const double e1 = electrons_per_radiance * frame.radiance.at<float>(row, col);
        const double e2 = electrons_per_radiance * other.radiance.at<float>(row, col);
        change.push_back(std::abs(e1 - e2) / std::sqrt(std::max(0.5 * (e1 + e2), 1.0)));
      }
    }
    std::sort(change.begin(), change.end());
    const double p99 = change[static_cast<std::size_t>(0.99 * (change.size() - 1))];
    double mean = 0;
    for (const double c : change) mean += c / static_cast<double>(change.size());
    EXPECT_LT(p99, 1.0) << "altitude " << altitude_m << " m";
    EXPECT_LT(mean, 0.2) << "altitude " << altitude_m << " m";
  }
  EXPECT_GE(frames_amplified, 4u);
}

// The albedo factor exp(σ n − σ²/2): mean 1, log-standard deviation σ with every octave kept;
// a rock's own factor varies from rock to rock with log-standard deviation rock_rms.
TEST(SurfaceDetail, AlbedoVariationHasMeanOneAndTheConfiguredSpread) {
  SurfaceDetailDesc desc;
  desc.albedo.rms = 0.3;
  desc.albedo.hurst = 0.3;
  desc.albedo.rock_rms = 0.4;
  const SurfaceHeight height(desc, "plane", 8.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coordinate(-2000.0, 2000.0);
  double sum = 0, sum_log = 0, sum_log2 = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double f = height.AlbedoFactor({coordinate(rng), coordinate(rng), 3.0}, 1e-9, nullptr);
    sum += f;
    sum_log += std::log(f);
    sum_log2 += std::log(f) * std::log(f);
  }
  EXPECT_NEAR(sum / n, 1.0, 0.02);
  const double log_mean = sum_log / n;
  EXPECT_NEAR(std::sqrt(sum_log2 / n - log_mean * log_mean), 0.3, 0.3 * 0.05);
  // Rocks alone: the fractal part off.
  desc.albedo.rms = 0;
  const SurfaceHeight rocks(desc, "plane", 8.0);
  double rock_log = 0, rock_log2 = 0;
  const int m = 20000;
  for (int k = 0; k < m; ++k) {
    DetailFeature rock;
    rock.kind = DetailFeature::Kind::kBoulder;
    rock.id = 0x9E3779B97F4A7C15ull * static_cast<std::uint64_t>(k + 1);
    const double f = std::log(rocks.AlbedoFactor({0, 0, 0}, 1.0, &rock));
    rock_log += f;
    rock_log2 += f * f;
  }
  EXPECT_NEAR(rock_log / m, -0.5 * 0.4 * 0.4, 0.01);
  EXPECT_NEAR(std::sqrt(rock_log2 / m - (rock_log / m) * (rock_log / m)), 0.4, 0.01);
  EXPECT_EQ(rocks.AlbedoFactor({0, 0, 0}, 1.0, nullptr), 1.0);  // off a rock: nothing
}

TEST(SurfaceDetail, BodyFileRoundTripsAndNamesBadFields) {
  const nlohmann::json json = {
      {"name", "rock"},
      {"shape", {{"sphere", {{"radius_m", 10.0}}}}},
      {"material", {{"model", "lambert"}, {"albedo", 0.1}}},
      {"detail",
       {{"seed", 5},
        {"spacing_px", 2.5},
        {"relief", {{"rms_height_m", 0.1}, {"wavelength_m", 1.0}, {"hurst", 0.7}}},
        {"craters", {{"density_per_m2", 0.01}, {"slope", 2.0}, {"max_diameter_m", 4.0}}},
        {"boulders", {{"density_per_m2", 0.001}, {"slope", 3.0}, {"height_to_diameter", 0.4}}}}}};
  const BodyDesc body = ReadBody(json, "rock.json");
  ASSERT_TRUE(body.detail.has_value());
  EXPECT_EQ(body.detail->seed, 5u);
  EXPECT_DOUBLE_EQ(body.detail->relief.hurst, 0.7);
  EXPECT_DOUBLE_EQ(*body.detail->craters.max_diameter_m, 4.0);
  const BodyDesc again = ReadBody(BodyToJson(body), "rock.json");
  EXPECT_EQ(BodyToJson(again).dump(), BodyToJson(body).dump());

  nlohmann::json bad = json;
  bad["detail"]["relief"]["hurst"] = 1.5;
  try {
    ReadBody(bad, "rock.json");
    FAIL() << "accepted hurst 1.5";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rock.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/detail/relief/hurst"), std::string::npos) << e.what();
  }
  bad = json;
  bad["detail"]["craters"]["densty_per_m2"] = 1;
  EXPECT_THROW(ReadBody(bad, "rock.json"), InputError);
}

}  // namespace
}  // namespace celestim
