// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// A CORTO scene and a 3-sample CORTO geometry file render the body where the same poses,
// written in celestim's own format, put it.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/render_job.h"
#include "render/renderer.h"

namespace celestim {
namespace {

// CORTO's look-at (basics_GenerateCloud_input.py): back = (c − target)/|c − target|,
// right = ẑ × back, up = back × right, R = [right up back] (camera → world, Blender axes).
Eigen::Quaterniond BlenderLookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d back = (eye - target).normalized();
  const Eigen::Vector3d right = Eigen::Vector3d::UnitZ().cross(back).normalized();
  const Eigen::Vector3d up = back.cross(right);
  Eigen::Matrix3d r;
  r << right, up, back;
  return Eigen::Quaterniond(r);
}

nlohmann::json Row(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Row(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

void Write(const std::filesystem::path& path, const nlohmann::json& json) {
  std::ofstream(path) << json.dump(2);
}

Eigen::Vector2d Centroid(const cv::Mat& radiance) {
  const cv::Moments m = cv::moments(radiance, /*binaryImage=*/false);
  return {m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5};  // moments put pixel centres at integers
}

TEST(CortoImport, ThreeSamplesRenderWhereNativePosesPutTheBody) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_corto_render_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);

  const Eigen::Vector3d eyes[3] = {{12, 5, 3}, {-4, 9, -2}, {3, -3, 8}};
  // Aim beside the body so that it sits off-centre and any axis error shows.
  const Eigen::Vector3d targets[3] = {{0.4, -0.3, 0.2}, {-0.5, 0.1, 0.3}, {0.2, 0.6, -0.2}};
  const Eigen::Vector3d sun(4e4, 1e4, 2e4);
  const Eigen::Quaterniond body_q(
      Eigen::AngleAxisd(0.8, Eigen::Vector3d(0.3, -1, 0.2).normalized()));

  nlohmann::json corto_geometry, native_samples = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    corto_geometry["camera"]["position"].push_back(Row(eyes[i]));
    corto_geometry["camera"]["orientation"].push_back(Row(BlenderLookAt(eyes[i], targets[i])));
    corto_geometry["body"]["position"].push_back(Row(Eigen::Vector3d::Zero()));
    corto_geometry["body"]["orientation"].push_back(Row(body_q));
    corto_geometry["sun"]["position"].push_back(Row(sun));
    const Eigen::Quaterniond native_q = LookAt(eyes[i], targets[i], Eigen::Vector3d::UnitZ());
    native_samples.push_back(
        {{"camera", {{"position_m", Row(eyes[i] * 1000.0)}, {"orientation", Row(native_q)}}},
         {"bodies", {{{"position_m", {0, 0, 0}}, {"orientation", Row(body_q)}}}},
         {"sun", {{"direction", Row(sun.normalized())}}}});
  }
  Write(dir / "corto_geometry.json", corto_geometry);
  Write(dir / "corto_scene.json",
        {{"camera_settings",
          {{"fov", 20},
           {"res_x", 320},
           {"res_y", 240},
           {"film_exposure", 1},
           {"bit_encoding", "16"},
           {"viewtransform", "Standard"}}},
         {"sun_settings", {{"energy", 5}}},
         {"body_settings", {{"pass_index", 1}}}});
  Write(dir / "geometry.json", {{"samples", native_samples}});
  Write(dir / "scene.json",
        {{"camera", {{"resolution_px", {320, 240}}, {"fov_deg", 20}, {"fov_axis", "width"}}},
         {"sun", {{"irradiance_W_m2", 5}}},
         {"image", {{"radiance_full_scale_W_m2_sr", 1}}}});
  // A 1 km body; the CORTO files are in km (1 BU = 1000 m), the native ones in metres.
  Write(dir / "body.json",
        {{"shape", {{"procedural", {{"seed", 5}, {"frequency", 30}, {"mean_radius_m", 1000}}}}},
         {"material", {{"model", "lambert"}, {"albedo", 0.3}}}});

  RenderJobFiles corto_files;
  corto_files.scene = (dir / "corto_scene.json").string();
  corto_files.geometry = (dir / "corto_geometry.json").string();
  corto_files.bodies = {(dir / "body.json").string()};
  corto_files.corto_unit_m = 1000.0;
  const RenderJob corto = LoadRenderJob(corto_files);
  RenderJobFiles native_files;
  native_files.scene = (dir / "scene.json").string();
  native_files.geometry = (dir / "geometry.json").string();
  native_files.bodies = {(dir / "body.json").string()};
  const RenderJob native = LoadRenderJob(native_files);
  ASSERT_EQ(corto.geometry.samples.size(), 3u);
  const auto mesh = BuildBodyMesh(native.bodies[0]);
  Renderer renderer;
  renderer.AddBody(mesh, native.bodies[0].material, 1);
  for (int i = 0; i < 3; ++i) {
    const cv::Mat a = renderer.Render(corto.scene, corto.geometry.samples[i]).radiance;
    const cv::Mat b = renderer.Render(native.scene, native.geometry.samples[i]).radiance;
    ASSERT_GT(cv::countNonZero(b), 200) << "sample " << i;
    const Eigen::Vector2d ca = Centroid(a), cb = Centroid(b);
    EXPECT_LT((ca - cb).norm(), 0.5)
        << "sample " << i << ": " << ca.transpose() << " vs " << cb.transpose();
    // The body centre projects away from the image centre, as the aim point says.
    const Eigen::Matrix3d camera_from_inertial =
        native.geometry.samples[i].camera.orientation.toRotationMatrix().transpose();
    const auto centre = native.scene.camera.Project(
        camera_from_inertial * (-native.geometry.samples[i].camera.position_m));
    ASSERT_TRUE(centre);
    EXPECT_GT((*centre - Eigen::Vector2d(160, 120)).norm(), 3.0);
    // The lit centroid lies on the body's disk (mean radius 1 km).
    const double range_m = native.geometry.samples[i].camera.position_m.norm();
    EXPECT_LT((cb - *centre).norm(), native.scene.camera.fx() * 1000.0 / range_m);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim
