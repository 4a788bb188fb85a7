// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// L1 and L2 labels against analytic spheres and known textures.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/image_io.h"
#include "core/label_catalog.h"
#include "core/mesh_io.h"
#include "core/procedural_body.h"
#include "render/job_runner.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

BodyDesc SphereBody(const std::string& name, bool smooth) {
  BodyDesc body;
  body.name = name;
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.smooth_normals = smooth;
  body.material = {"lambert", {{"albedo", 0.3}}};
  return body;
}

std::optional<double> HitUnitSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double b = o.dot(d), disc = b * b - (o.squaredNorm() - 1.0);
  if (disc < 0) return std::nullopt;
  return -b - std::sqrt(disc);
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(Labels, SphereMapsMatchAnalyticValues) {
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(200)),
                   SphereBody("ball", true));
  SceneDesc scene;
  scene.camera = CameraModel(160, 160, 1500, 1500, 80.3, 79.6);
  scene.sun.irradiance_W_m2 = 1000.0;
  scene.outputs.labels = {"depth_range",
                          "depth_z",
                          "normal_camera",
                          "normal_body",
                          "incidence",
                          "emission",
                          "phase",
                          "longitude_latitude",
                          "body_xyz",
                          "slope"};
  GeometrySample sample;
  Pose body;
  body.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, -2, 0.5).normalized()));
  sample.bodies = {body};
  sample.camera.position_m = {3.0, -19.0, 4.0};
  sample.camera.orientation = LookAt(sample.camera.position_m, {0.1, 0, -0.1}, {0, 0, 1});
  sample.sun.direction = Eigen::Vector3d(0.4, -0.8, 0.45).normalized();
  const RenderedFrame frame = renderer.Render(scene, sample);
  ASSERT_EQ(frame.labels.size(), 11u);  // longitude_latitude is two maps
  const Eigen::Matrix3d inertial_from_camera = sample.camera.orientation.toRotationMatrix();
  const Eigen::Matrix3d inertial_from_body = body.orientation.toRotationMatrix();
  const Eigen::Vector3d sun = *sample.sun.direction;
  int compared = 0;
  double worst_depth = 0, worst_angle = 0;
  for (int row = 0; row < 160; ++row) {
    for (int col = 0; col < 160; ++col) {
      const Eigen::Vector3d d_cam = scene.camera.Unproject({col + 0.5, row + 0.5});
      const Eigen::Vector3d d = inertial_from_camera * d_cam;
      const auto t = HitUnitSphere(sample.camera.position_m, d);
      if (!t) continue;
      const Eigen::Vector3d p = sample.camera.position_m + *t * d;  // = normal
      // Away from the limb: a facet lies inside the sphere by up to its sagitta (~5e-6 here),
      // which reaches the depth divided by cos(emission).
      if (-p.dot(d) < 0.5) continue;
      ++compared;
      worst_depth = std::max(worst_depth,
                             std::abs(frame.labels.at("depth_range").at<float>(row, col) / *t - 1));
      const double z = (*t * d_cam).z();
      worst_depth =
          std::max(worst_depth, std::abs(frame.labels.at("depth_z").at<float>(row, col) / z - 1));
      const cv::Vec3f nc = frame.labels.at("normal_camera").at<cv::Vec3f>(row, col);
      const Eigen::Vector3d n_cam = inertial_from_camera.transpose() * p;
      worst_angle =
          std::max(worst_angle, AngleBetween(Eigen::Vector3d(nc[0], nc[1], nc[2]), n_cam));
      const cv::Vec3f nb = frame.labels.at("normal_body").at<cv::Vec3f>(row, col);
      const Eigen::Vector3d p_body = inertial_from_body.transpose() * p;
      worst_angle =
          std::max(worst_angle, AngleBetween(Eigen::Vector3d(nb[0], nb[1], nb[2]), p_body));
      const cv::Vec3f xyz = frame.labels.at("body_xyz").at<cv::Vec3f>(row, col);
      worst_angle =
          std::max(worst_angle, AngleBetween(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]), p_body));
      auto check_angle = [&](const char* name, double expected) {
        worst_angle =
            std::max(worst_angle, std::abs(frame.labels.at(name).at<float>(row, col) - expected));
      };
      check_angle("incidence", std::acos(p.dot(sun)));
      check_angle("emission", std::acos(-p.dot(d)));
      check_angle("phase", std::acos(-sun.dot(d)));
      const double lon = std::atan2(p_body.y(), p_body.x());
      if (std::abs(std::abs(lon) - kPi) > 1e-3) check_angle("longitude", lon);
      check_angle("latitude", std::asin(p_body.z()));
      // Slope of a sphere: the facet normal is radial to within the facet's size (~0.2°).
      EXPECT_LT(frame.labels.at("slope").at<float>(row, col), 0.3 * kDeg);
    }
  }
  ASSERT_GT(compared, 3000);
  std::printf("%d pixels: worst depth error %.2e relative, worst angle error %.4f deg\n",
              compared,
              worst_depth,
              worst_angle / kDeg);
  EXPECT_LT(worst_depth, 1e-6);
  EXPECT_LT(worst_angle, 0.05 * kDeg);
}

TEST(Labels, CentreOfFigureIsTheProjectionOfTheCentre) {
  BrownConrady distortion{-0.12, 0.03, 0.0, 4e-4, -2e-4};
  for (const double range_m : {10.0, 1e12}) {
    Renderer renderer;
    renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(30)),
                     SphereBody("b", false));
    SceneDesc scene;
    scene.camera = CameraModel(640, 480, 800, 790, 321.7, 238.2, distortion);
    scene.outputs.labels = {"l1"};
    GeometrySample sample;
    Pose body;
    body.position_m = {0.5, -0.25, 0.125};
    sample.bodies = {body};
    sample.camera.position_m =
        body.position_m - Eigen::Vector3d(0.21, -0.13, 1.0).normalized() * range_m;
    // The camera-to-body vector as the inertial positions give it (after their rounding).
    const Eigen::Vector3d offset = body.position_m - sample.camera.position_m;
    sample.camera.orientation = Eigen::Quaterniond::Identity();
    sample.sun.direction = Eigen::Vector3d(0, 0, -1);
    const RenderedFrame frame = renderer.Render(scene, sample);
    const auto& cof = frame.l1["bodies"][0]["centre_of_figure_px"];
    // By hand: x = X/Z, y = Y/Z, Brown–Conrady, then K.
    const double x = offset.x() / offset.z(), y = offset.y() / offset.z(), r2 = x * x + y * y;
    const double radial = 1 + distortion.k1 * r2 + distortion.k2 * r2 * r2;
    const double xd = x * radial + 2 * distortion.p1 * x * y + distortion.p2 * (r2 + 2 * x * x);
    const double yd = y * radial + distortion.p1 * (r2 + 2 * y * y) + 2 * distortion.p2 * x * y;
    EXPECT_NEAR(cof[0].get<double>(), 800 * xd + 321.7, 1e-6) << range_m;
    EXPECT_NEAR(cof[1].get<double>(), 790 * yd + 238.2, 1e-6) << range_m;
    EXPECT_TRUE(frame.l1["bodies"][0]["centre_of_figure_visible"].get<bool>());
    EXPECT_NEAR(frame.l1["bodies"][0]["range_m"].get<double>() / offset.norm(), 1.0, 1e-15);
  }
}

TEST(Labels, MasksWithAndWithoutShadows) {
  // A binary: the secondary between the Sun and the primary.
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(60)),
                   SphereBody("primary", false));
  auto small = std::make_shared<TriangleMesh>(MakeGeodesicSphere(20));
  small->Scale(0.2);
  BodyDesc secondary_body = SphereBody("secondary", false);
  secondary_body.pass_index = 2;
  renderer.AddBody(small, secondary_body);
  SceneDesc scene;
  scene.camera = CameraModel(200, 200, 700, 700, 100, 100);
  scene.outputs.labels = {"mask_lit", "mask_silhouette", "instance", "l1"};
  GeometrySample sample;
  Pose secondary;
  secondary.position_m = {0, 0, -3};
  sample.bodies = {Pose{}, secondary};
  sample.sun.direction = Eigen::Vector3d(0, 0, -1);
  sample.camera.position_m = {-5, 0, -8.66};
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, -1}, {0, 1, 0});
  const RenderedFrame frame = renderer.Render(scene, sample);
  for (const char* body : {"primary", "secondary"}) {
    const cv::Mat lit = frame.labels.at(std::string("mask_lit/") + body);
    const cv::Mat silhouette = frame.labels.at(std::string("mask_silhouette/") + body);
    EXPECT_EQ(cv::countNonZero(lit & ~silhouette), 0) << body;  // silhouette ⊇ lit
  }
  // The secondary's shadow: on the primary's silhouette, not in its lit mask, near the Sun line.
  const cv::Mat shadowed =
      frame.labels.at("mask_silhouette/primary") & ~frame.labels.at("mask_lit/primary");
  const auto shadow_centre =
      scene.camera.Project(sample.camera.orientation.toRotationMatrix().transpose() *
                           (Eigen::Vector3d(0, 0, -1) - sample.camera.position_m));
  ASSERT_TRUE(shadow_centre);
  EXPECT_EQ(shadowed.at<uint8_t>(static_cast<int>(shadow_centre->y()),
                                 static_cast<int>(shadow_centre->x())),
            255);
  EXPECT_GT(cv::countNonZero(shadowed), 100);
  // Instance map: pass indices.
  const cv::Mat instance = frame.labels.at("instance");
  EXPECT_EQ(cv::countNonZero(instance == 1),
            cv::countNonZero(frame.labels.at("mask_silhouette/primary")));
  // L1 bounding boxes contain the masks.
  const auto& bbox = frame.l1["bodies"][1]["bbox_silhouette_px"];
  const cv::Rect rect = cv::boundingRect(frame.labels.at("mask_silhouette/secondary"));
  EXPECT_EQ(bbox[0].get<int>(), rect.x);
  EXPECT_EQ(bbox[2].get<int>(), rect.width);

  // A convex body at phase 0: both masks are equal.
  sample.bodies[1].position_m = {100, 100, 100};
  sample.sun.direction = (-sample.camera.position_m).normalized() * -1.0;
  const RenderedFrame opposition = renderer.Render(scene, sample);
  EXPECT_EQ(cv::countNonZero(opposition.labels.at("mask_lit/primary") !=
                             opposition.labels.at("mask_silhouette/primary")),
            0);
}

TEST(Labels, LabelTextureDiskAppearsWhereItsPatchProjects) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_label_texture";
  std::filesystem::create_directories(dir);
  // A disk of 10° radius centred at longitude 20°, latitude 10°, class 7, in a 0–360° map.
  const double lon0 = 20 * kDeg, lat0 = 10 * kDeg, radius = 10 * kDeg;
  const Eigen::Vector3d centre(
      std::cos(lat0) * std::cos(lon0), std::cos(lat0) * std::sin(lon0), std::sin(lat0));
  cv::Mat map(720, 1440, CV_16UC1, cv::Scalar(1));
  for (int r = 0; r < map.rows; ++r) {
    for (int c = 0; c < map.cols; ++c) {
      const double lon = (c + 0.5) / map.cols * 2 * kPi, lat = kPi / 2 - (r + 0.5) / map.rows * kPi;
      const Eigen::Vector3d p(
          std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      if (AngleBetween(p, centre) < radius) map.at<uint16_t>(r, c) = 7;
    }
  }
  cv::imwrite((dir / "classes.png").string(), map);
  BodyDesc body = SphereBody("moonlet", false);
  body.label_map = LabelTextureDesc{(dir / "classes.png").string(), true};
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(120)), body);
  SceneDesc scene;
  scene.camera = CameraModel(200, 200, 900, 900, 100, 100);
  scene.outputs.labels = {"class_texture"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = centre * 6.0 + Eigen::Vector3d(0, 0, 0.5);
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, 0}, {0, 0, 1});
  sample.sun.direction = centre;
  const cv::Mat classes = renderer.Render(scene, sample).labels.at("class_texture");
  int agree = 0, checked = 0;
  for (int row = 0; row < 200; ++row) {
    for (int col = 0; col < 200; ++col) {
      const Eigen::Vector3d d =
          sample.camera.orientation * scene.camera.Unproject({col + 0.5, row + 0.5});
      const auto t = HitUnitSphere(sample.camera.position_m, d);
      if (!t) continue;
      const double angle = AngleBetween(sample.camera.position_m + *t * d, centre);
      if (std::abs(angle - radius) < 0.5 * kDeg) continue;  // the rim: one texel or facet away
      ++checked;
      agree += (classes.at<uint16_t>(row, col) == 7) == (angle < radius);
    }
  }
  ASSERT_GT(checked, 5000);
  EXPECT_EQ(agree, checked);
  EXPECT_GT(cv::countNonZero(classes == 7), 1000);
  std::filesystem::remove_all(dir);
}

TEST(Labels, ObjGroupsBecomeClasses) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_label_groups";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "two.obj") << "v -2 -1 0\nv -0.2 -1 0\nv -0.2 1 0\nv -2 1 0\n"
                                    "v 0.2 -1 0\nv 2 -1 0\nv 2 1 0\nv 0.2 1 0\n"
                                    "g surface\nf 1 2 3 4\ng boulder\nf 5 6 7 8\n";
  const LoadedMesh loaded = LoadMesh((dir / "two.obj").string());
  ASSERT_EQ(loaded.mesh.group_names.size(), 2u);
  BodyDesc body = SphereBody("field", false);
  body.group_classes = {{"boulder", 3}};
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(loaded.mesh), body);
  SceneDesc scene;
  scene.camera = CameraModel(100, 50, 25, 25, 50, 25);
  scene.outputs.labels = {"class_group"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, 2};
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, 0}, {0, 1, 0});
  sample.sun.direction = Eigen::Vector3d(0, 0, 1);
  const cv::Mat classes = renderer.Render(scene, sample).labels.at("class_group");
  EXPECT_EQ(classes.at<uint16_t>(25, 30), 1);  // "surface": first group, unmapped → index + 1
  EXPECT_EQ(classes.at<uint16_t>(25, 70), 3);  // "boulder" → 3
  EXPECT_EQ(classes.at<uint16_t>(25, 50), 0);  // the gap: background
  std::filesystem::remove_all(dir);
}

TEST(Labels, TerminatorFollowsTheLitBoundary) {
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(100)),
                   SphereBody("b", true));
  SceneDesc scene;
  scene.camera = CameraModel(128, 128, 500, 500, 64, 64);
  scene.outputs.labels = {"terminator", "incidence"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -10};
  sample.sun.direction = Eigen::Vector3d(1, 0, 0);  // phase 90°: the terminator is the centre line
  const RenderedFrame frame = renderer.Render(scene, sample);
  const cv::Mat terminator = frame.labels.at("terminator");
  ASSERT_GT(cv::countNonZero(terminator), 60);
  for (int row = 0; row < 128; ++row) {
    for (int col = 0; col < 128; ++col) {
      if (terminator.at<uint8_t>(row, col)) {
        EXPECT_NEAR(col + 0.5, 64.0, 1.01) << row;
      }
    }
  }
}

TEST(Labels, RequestingASubsetWritesExactlyThatSubset) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_label_subset";
  std::filesystem::remove_all(dir);
  RenderJob job;
  job.scene.camera = CameraModel(64, 64, 200, 200, 32, 32);
  job.scene.outputs.image_png = false;
  job.scene.outputs.labels = {"depth_range", "mask_lit", "l1"};
  BodyDesc body = SphereBody("rock one", false);
  body.shape.sphere_frequency = 10;
  job.bodies = {body};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -8};
  sample.sun.direction = Eigen::Vector3d(0, 0, -1);
  job.geometry.samples = {sample, sample};
  RunRenderJob(job, {dir.string(), false, 0, false});
  std::vector<std::string> written;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file())
      written.push_back(std::filesystem::relative(entry.path(), dir).string());
  }
  std::sort(written.begin(), written.end());
  const std::vector<std::string> expected = {"l1/000000.json",
                                             "l1/000001.json",
                                             "labels/depth_range/000000.tiff",
                                             "labels/depth_range/000001.tiff",
                                             "labels/mask_lit/rock_one/000000.png",
                                             "labels/mask_lit/rock_one/000001.png",
                                             "manifest.jsonl",
                                             "render_run.json"};
  EXPECT_EQ(written, expected);
  std::ifstream manifest(dir / "manifest.jsonl");
  std::string line;
  int lines = 0;
  while (std::getline(manifest, line)) {
    const auto json = nlohmann::json::parse(line);
    EXPECT_EQ(json["sample"].get<int>(), lines);
    EXPECT_EQ(json["labels"].size(), 2u);
    ++lines;
  }
  EXPECT_EQ(lines, 2);
  const cv::Mat depth = ReadImage((dir / "labels/depth_range/000000.tiff").string());
  EXPECT_NEAR(depth.at<float>(32, 32), 7.0, 1e-2);  // 8 m to the centre, radius 1 (coarse facets)
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(Labels, SameLabelsWhetherTheImageRaysAreReusedOrNot) {
  // 1 spp with a point Sun reuses the image's rays; 16 spp traces separate centre rays.
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(40)),
                   SphereBody("b", false));
  SceneDesc scene;
  scene.camera = CameraModel(96, 96, 300, 300, 48, 48);
  scene.outputs.labels = {"mask_lit", "depth_range", "incidence", "l1"};
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -8};
  sample.sun.direction = Eigen::Vector3d(0.6, 0.2, -0.77).normalized();
  const RenderedFrame reused = renderer.Render(scene, sample);
  scene.render.samples_per_pixel = 16;
  const RenderedFrame traced = renderer.Render(scene, sample);
  for (const char* key : {"mask_lit/b", "depth_range", "incidence"}) {
    EXPECT_EQ(cv::norm(reused.labels.at(key), traced.labels.at(key), cv::NORM_INF), 0.0) << key;
  }
  EXPECT_EQ(reused.l1["bodies"][0]["bbox_lit_px"], traced.l1["bodies"][0]["bbox_lit_px"]);
  // The same tiles are traced both times: 16 samples and an extra centre ray per pixel of them.
  EXPECT_EQ(traced.stats.primary_rays, 17u * reused.stats.primary_rays);
  EXPECT_LT(reused.stats.primary_rays, 96u * 96);  // the sky tiles in the corners are skipped
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(Labels, EveryCatalogueLabelIsWrittenWithItsCatalogueType) {
  Renderer renderer(1);
  BodyDesc body;
  body.name = "ball";
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(8, 1.0)), body);
  SceneDesc scene;
  scene.camera = CameraModel(24, 24, 60, 60, 12, 12);
  std::vector<std::string> names;
  for (const LabelSpec& spec : LabelCatalog()) {
    scene.outputs.labels.insert(spec.name);
    names.push_back(spec.name);
  }
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = {0, 0, -5};
  sample.sun.direction = Eigen::Vector3d(0.3, 0, -1).normalized();
  const RenderedFrame frame = renderer.Render(scene, sample);
  const std::vector<std::string> keys = LabelOutputKeys(names, {"ball"});
  EXPECT_EQ(frame.labels.size(), keys.size());
  for (const std::string& key : keys) {
    ASSERT_TRUE(frame.labels.count(key)) << key;
    EXPECT_EQ(frame.labels.at(key).type(), FindLabelMap(key)->cv_type) << key;
  }
  EXPECT_GT(cv::countNonZero(frame.labels.at("mask_silhouette/ball")), 100);
}

// "auto" shading normals: flat facets while the mean facet spans at most smooth_above_facet_px
// at the body's nearest point, interpolated normals beyond; each frame exactly as the explicit
// setting renders it.
TEST(Labels, AutoNormalsAreFlatForSmallFacetsAndSmoothForLargeOnes) {
  const auto mesh = std::make_shared<const TriangleMesh>(MakeGeodesicSphere(6));
  double area = 0;
  for (const Eigen::Vector3i& f : mesh->faces) {
    const Eigen::Vector3d a = mesh->vertices_m[static_cast<std::size_t>(f[0])].cast<double>();
    area += 0.5 * (mesh->vertices_m[static_cast<std::size_t>(f[1])].cast<double>() - a)
                      .cross(mesh->vertices_m[static_cast<std::size_t>(f[2])].cast<double>() - a)
                      .norm();
  }
  const double facet_m = std::sqrt(4.0 * area / mesh->faces.size() / std::sqrt(3.0));
  const double f_px = 400, threshold_px = 20;
  // Distance of the nearest point at which a facet spans exactly the threshold.
  const double switch_nearest_m = facet_m * f_px / threshold_px;
  SceneDesc scene;
  scene.camera = CameraModel(96, 96, f_px, f_px, 48, 48);
  scene.outputs.labels = {"normal_camera"};
  const auto normals = [&](const BodyDesc& body, double nearest_m) {
    Renderer renderer(2);
    renderer.AddBody(mesh, body);
    GeometrySample sample;
    sample.camera.position_m = {0, 0, -(nearest_m + 1.0)};  // unit sphere: nearest point 1 m closer
    sample.bodies.push_back(Pose{});
    sample.sun.direction = Eigen::Vector3d(0.3, 0.2, -1).normalized();
    return renderer.Render(scene, sample).labels.at("normal_camera");
  };
  BodyDesc automatic = SphereBody("ball", false);
  automatic.shape.auto_smooth_normals = true;
  automatic.shape.smooth_above_facet_px = threshold_px;
  const BodyDesc flat = SphereBody("ball", false), smooth = SphereBody("ball", true);
  for (const double factor : {0.8, 1.25}) {
    const double nearest_m = switch_nearest_m * factor;  // facets 1.25× and 0.8× the threshold
    const cv::Mat got = normals(automatic, nearest_m);
    const cv::Mat expected = normals(factor < 1 ? smooth : flat, nearest_m);
    const cv::Mat other = normals(factor < 1 ? flat : smooth, nearest_m);
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0) << factor;
    EXPECT_GT(cv::norm(got, other, cv::NORM_INF), 1e-3) << factor;
  }
}

}  // namespace
}  // namespace celestim
