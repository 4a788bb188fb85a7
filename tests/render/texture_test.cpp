// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/gltf_io.h"
#include "core/mesh_io.h"
#include "core/model_io.h"
#include "core/procedural_body.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;

// A 2 × 2 square facing +z with UVs (0,0) bottom-left … (1,1) top-right.
constexpr const char* kQuadObj =
    "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n";

// The square seen face-on from z = 2 by a 64² camera (mesh +Y up in the image), lit along the
// normal by an irradiance of π: radiance = albedo × texel.
struct QuadView {
  SceneDesc scene;
  GeometrySample sample;
};
QuadView FacingQuad() {
  QuadView v;
  v.scene.camera = CameraModel(64, 64, 64, 64, 32, 32);
  v.scene.sun.irradiance_W_m2 = kPi;
  v.sample.camera.position_m = {0, 0, 2};
  v.sample.camera.orientation = LookAt(v.sample.camera.position_m, {0, 0, 0}, {0, 1, 0});
  v.sample.sun.direction = Eigen::Vector3d(0, 0, 1);
  v.sample.bodies = {Pose{}};
  return v;
}

// What pixel (row, col) of FacingQuad reads of a 2 × 2 map `texel(r, c)` (image row 0 at v = 1),
// filtered bilinearly with wrap-around.
template <typename Texel>
double QuadPixelValue(int row, int col, Texel texel) {
  const double u = (col + 0.5) / 64.0, v = 1.0 - (row + 0.5) / 64.0;
  const double x = u * 2 - 0.5, y = (1 - v) * 2 - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double tx = x - x0, ty = y - y0;
  const auto t = [&](int r, int c) { return static_cast<double>(texel((r + 2) % 2, (c + 2) % 2)); };
  return (1 - ty) * ((1 - tx) * t(y0, x0) + tx * t(y0, x0 + 1)) +
         ty * ((1 - tx) * t(y0 + 1, x0) + tx * t(y0 + 1, x0 + 1));
}

TEST(Texture, BilinearIsExactAtTexelCentresAndLinearBetween) {
  const Texture t(cv::Mat((cv::Mat_<float>(2, 3) << 0, 1, 2, 10, 11, 12)));
  EXPECT_DOUBLE_EQ(t.Bilinear(0.5, 0.5, false, false), 0.0);
  EXPECT_DOUBLE_EQ(t.Bilinear(2.5, 1.5, false, false), 12.0);
  EXPECT_DOUBLE_EQ(t.Bilinear(1.0, 0.5, false, false), 0.5);
  EXPECT_DOUBLE_EQ(t.Bilinear(1.5, 1.0, false, false), 6.0);
  // Past the right edge: clamped, or wrapped to column 0.
  EXPECT_DOUBLE_EQ(t.Bilinear(3.0, 0.5, false, false), 2.0);
  EXPECT_DOUBLE_EQ(t.Bilinear(3.0, 0.5, true, false), 1.0);
}

TEST(Texture, LoadNormalisesIntegerImages) {
  const auto path = std::filesystem::temp_directory_path() / "celestim_texture_16.png";
  const cv::Mat image = (cv::Mat_<uint16_t>(1, 2) << 0, 65535);
  cv::imwrite(path.string(), image);
  const Texture t = Texture::Load(path.string());
  EXPECT_DOUBLE_EQ(t.Bilinear(0.5, 0.5, false, false), 0.0);
  EXPECT_DOUBLE_EQ(t.Bilinear(1.5, 0.5, false, false), 1.0);
  std::filesystem::remove(path);
  EXPECT_THROW(Texture::Load("/nonexistent/map.png"), InputError);
}

TEST(Texture, EquirectangularLongitudeAndLatitude) {
  // A ramp in longitude over [−180°, 180°): value = u; rows are latitude bands.
  cv::Mat ramp(90, 360, CV_32FC1);
  for (int r = 0; r < ramp.rows; ++r) {
    for (int c = 0; c < ramp.cols; ++c)
      ramp.at<float>(r, c) = (c + 0.5f) / 360.0f + 10.0f * (r == 0);
  }
  const Texture t(ramp);
  // Longitude 30° east on the equator: u = 210/360.
  const Eigen::Vector3d p(std::cos(kPi / 6), std::sin(kPi / 6), 0.0);
  EXPECT_NEAR(t.SampleEquirectangular(p, /*longitude_from_zero=*/false), 210.0 / 360.0, 1e-7);
  EXPECT_NEAR(t.SampleEquirectangular(p, /*longitude_from_zero=*/true), 30.0 / 360.0, 1e-7);
  // The north pole reads row 0.
  EXPECT_NEAR(t.SampleEquirectangular({0, 0, 1}, false), 10.0 + 180.5 / 360.0, 0.01);
}

TEST(TexturedRender, EquirectangularMapScalesRadianceByTexel) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_texture_render";
  std::filesystem::create_directories(dir);
  cv::Mat ramp(180, 360, CV_32FC1);
  for (int r = 0; r < ramp.rows; ++r) {
    for (int c = 0; c < ramp.cols; ++c) {
      ramp.at<float>(r, c) = 0.2f + 0.8f * (c + 0.5f) / 360.0f - 0.1f * (r > 90);
    }
  }
  cv::imwrite((dir / "map.tiff").string(), ramp);
  const auto mesh = std::make_shared<const TriangleMesh>(MakeGeodesicSphere(100));
  BodyDesc plain;
  plain.material = {"lambert", {{"albedo", 0.5}}};
  BodyDesc textured = plain;
  textured.albedo_map =
      TextureDesc{(dir / "map.tiff").string(), TextureDesc::Mapping::kEquirectangular, 2.0, false};
  Renderer renderer;
  renderer.AddBody(mesh, plain);
  renderer.AddBody(mesh, textured);
  EXPECT_EQ(renderer.NumMeshes(), 1);

  SceneDesc scene;
  scene.camera = CameraModel(128, 128, 300, 300, 64, 64);
  scene.sun.irradiance_W_m2 = 1000.0;
  GeometrySample sample;
  sample.camera.position_m = {6, 0, 0};  // sees longitude 0 at the image centre
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, 0}, {0, 0, 1});
  sample.sun.direction = Eigen::Vector3d(1, 0.3, 0.2).normalized();
  Pose away;
  away.position_m = {0, 0, 1e3};
  sample.bodies = {Pose{}, away};
  const cv::Mat reference = renderer.Render(scene, sample).radiance;
  sample.bodies = {away, Pose{}};
  const cv::Mat image = renderer.Render(scene, sample).radiance;
  int compared = 0;
  for (int row = 8; row < 120; row += 3) {
    for (int col = 8; col < 120; col += 3) {
      if (reference.at<float>(row, col) < 1.0f) continue;
      // The exact sphere point seen by this pixel, and its longitude/latitude.
      const Eigen::Vector3d d =
          sample.camera.orientation * scene.camera.Unproject({col + 0.5, row + 0.5});
      const Eigen::Vector3d o = sample.camera.position_m;
      const double b = o.dot(d), disc = b * b - (o.squaredNorm() - 1.0);
      if (disc < 0) continue;
      const Eigen::Vector3d p = o + (-b - std::sqrt(disc)) * d;
      // Skip the poles and the latitude step at the equator, which bilinear filtering blurs.
      if (std::abs(std::asin(p.z())) > 1.3 || std::abs(p.z()) < 0.05) continue;
      const double u = (std::atan2(p.y(), p.x()) + kPi) / (2 * kPi);
      const double texel = 0.2 + 0.8 * u - 0.1 * (p.z() < 0);
      EXPECT_NEAR(image.at<float>(row, col) / reference.at<float>(row, col), 2.0 * texel, 2e-3)
          << row << "," << col;
      ++compared;
    }
  }
  EXPECT_GT(compared, 200);
  std::filesystem::remove_all(dir);
}

TEST(TexturedRender, UvMapFollowsObjTextureCoordinates) {
  // A square facing the camera with UVs (0,0) bottom-left … (1,1) top-right, and a 2×2 map.
  const auto dir = std::filesystem::temp_directory_path() / "celestim_texture_uv";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "quad.obj") << kQuadObj;
  const cv::Mat map = (cv::Mat_<uint8_t>(2, 2) << 255, 51, 102, 153);
  cv::imwrite((dir / "map.png").string(), map);
  LoadedMesh loaded = LoadMesh((dir / "quad.obj").string());
  ASSERT_TRUE(loaded.mesh.HasTexcoords());
  ASSERT_EQ(loaded.mesh.face_texcoords.size(), 2u);
  BodyDesc body;
  body.material = {"lambert", {{"albedo", 1.0}}};
  body.albedo_map = TextureDesc{(dir / "map.png").string(), TextureDesc::Mapping::kUv, 1.0, true};
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(loaded.mesh), body);
  const QuadView view = FacingQuad();
  const cv::Mat image = renderer.Render(view.scene, view.sample).radiance;
  // Texture row 0 (top) is v = 1, the top of the square.
  const double texels[2][2] = {{1.0, 0.2}, {0.4, 0.6}};
  const auto texel = [&](int r, int c) { return texels[r][c]; };
  for (const auto& [row, col] :
       {std::pair{16, 16}, {16, 47}, {47, 16}, {47, 47}, {5, 60}, {31, 32}}) {
    EXPECT_NEAR(image.at<float>(row, col), QuadPixelValue(row, col, texel), 2e-3 * (1 + 1e-9))
        << row << "," << col;
  }
  // Top-left quadrant reads the top-left texel (255) more than any other.
  EXPECT_GT(image.at<float>(16, 16), 0.95);
  EXPECT_LT(image.at<float>(16, 47), 0.25);
  std::filesystem::remove_all(dir);
}

TEST(TexturedRender, UvMapNeedsTextureCoordinates) {
  BodyDesc body;
  body.name = "bare";
  body.albedo_map = TextureDesc{"unused.png", TextureDesc::Mapping::kUv, 1.0, true};
  Renderer renderer;
  EXPECT_THROW(renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(4)), body),
               InputError);
}

TEST(TexturedRender, ItokawaObjCarriesItsUvs) {
  const std::filesystem::path obj =
      std::filesystem::path(CELESTIM_SHARED_DIR) / "data/itokawa/ItokawaHayabusa.obj";
  if (!std::filesystem::exists(obj)) GTEST_SKIP() << "no shared data";
  const LoadedMesh loaded = LoadMesh(obj.string());
  EXPECT_EQ(loaded.mesh.texcoords.size(), 25350u);
  EXPECT_EQ(loaded.mesh.face_texcoords.size(), loaded.mesh.faces.size());
  for (const Eigen::Vector3i& c : loaded.mesh.face_texcoords) ASSERT_GE(c.minCoeff(), 0);
}

// glTF shapes: the same mesh as OBJ and as glTF gives the same image, bit for bit; the glTF's
// base-colour texture (sRGB) is the albedo map, decoded to linear values.
TEST(GltfRender, AGltfWrittenFromAnObjRendersIdentically) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_gltf_render";
  std::filesystem::create_directories(dir);
  ProceduralAsteroidOptions asteroid;
  asteroid.frequency = 20;
  const TriangleMesh mesh = MakeProceduralAsteroid(asteroid);
  SaveObj(mesh, (dir / "body.obj").string());
  SaveGltf(mesh, (dir / "body.glb").string());
  SaveGltf(mesh, (dir / "body.gltf").string());
  SceneDesc scene;
  scene.camera = CameraModel(96, 96, 120, 120, 48, 48);
  GeometrySample sample;
  sample.camera.position_m = {-2500, 400, 300};
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, 0}, {0, 0, 1});
  sample.sun.direction = Eigen::Vector3d(-0.4, 0.9, 0.2).normalized();
  sample.bodies = {Pose{}};
  const auto render = [&](const std::string& file) {
    Renderer renderer;
    BodyDesc body;
    body.material = {"lambert", {{"albedo", 0.3}}};
    renderer.AddBody(std::make_shared<const TriangleMesh>(LoadMesh((dir / file).string()).mesh),
                     body);
    return renderer.Render(scene, sample).radiance;
  };
  const cv::Mat obj = render("body.obj");
  double peak = 0;
  cv::minMaxLoc(obj, nullptr, &peak);
  ASSERT_GT(peak, 0);
  EXPECT_EQ(cv::norm(obj, render("body.glb"), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(obj, render("body.gltf"), cv::NORM_INF), 0.0);
  std::filesystem::remove_all(dir);
}

TEST(GltfRender, TheBaseColourTextureIsTheAlbedoInLinearUnits) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_gltf_texture";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "quad.obj") << kQuadObj;
  // Four grey sRGB levels, and one colour (BGR order on disk): its luminance in linear units.
  const cv::Mat map = (cv::Mat_<cv::Vec3b>(2, 2) << cv::Vec3b(255, 255, 255),
                       cv::Vec3b(51, 51, 51),
                       cv::Vec3b(102, 102, 102),
                       cv::Vec3b(40, 180, 220));
  cv::imwrite((dir / "map.png").string(), map);
  SaveGltf(LoadMesh((dir / "quad.obj").string()).mesh,
           (dir / "quad.glb").string(),
           (dir / "map.png").string());
  const auto linear = [](double dn) {
    const double v = dn / 255;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
  };
  const cv::Mat base = LoadGltfBaseColor((dir / "quad.glb").string());
  ASSERT_EQ(base.size(), cv::Size(2, 2));
  EXPECT_NEAR(base.at<float>(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(base.at<float>(0, 1), linear(51), 1e-6);
  EXPECT_NEAR(base.at<float>(1, 0), linear(102), 1e-6);
  EXPECT_NEAR(base.at<float>(1, 1),
              0.2126 * linear(220) + 0.7152 * linear(180) + 0.0722 * linear(40),
              1e-6);

  // Rendered as a shape file, the texture comes with it: radiance = linear texel at normal
  // incidence (irradiance π, albedo 1), at the quadrants' centres where bilinear filtering
  // of the 2×2 map gives the texel itself only at the texel centres (16, 16) etc.
  BodyDesc body;
  body.shape.kind = ShapeDesc::Kind::kFile;
  body.shape.file = (dir / "quad.glb").string();
  body.material = {"lambert", {{"albedo", 1.0}}};
  Renderer renderer;
  renderer.AddBody(std::make_shared<const TriangleMesh>(LoadMesh(body.shape.file).mesh), body);
  const QuadView view = FacingQuad();
  const cv::Mat image = renderer.Render(view.scene, view.sample).radiance;
  const auto texel = [&](int r, int c) { return base.at<float>(r, c); };
  for (const auto& [row, col] : {std::pair{16, 16}, {16, 47}, {47, 16}, {47, 47}, {31, 32}}) {
    EXPECT_NEAR(image.at<float>(row, col), QuadPixelValue(row, col, texel), 2e-3)
        << row << "," << col;
  }
  // Declined in the shape: the plain albedo.
  body.shape.gltf_base_color = false;
  Renderer plain;
  plain.AddBody(std::make_shared<const TriangleMesh>(LoadMesh(body.shape.file).mesh), body);
  EXPECT_NEAR(plain.Render(view.scene, view.sample).radiance.at<float>(47, 47), 1.0, 2e-3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim
