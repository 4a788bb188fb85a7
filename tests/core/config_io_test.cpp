// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/config_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

constexpr const char* kScene = R"({
  "camera": {"resolution_px": [640, 480], "fov_deg": 20, "fov_axis": "height",
             "principal_point_px": [320.5, 240.25], "distortion": {"k1": -0.1}},
  "sun": {"irradiance_W_m2": 1000},
  "image": {"bit_depth": 8, "radiance_full_scale_W_m2_sr": 50},
  "outputs": {"image_png": true, "radiance_tiff": true},
  "render": {"shadows": false}
})";

constexpr const char* kGeometry = R"({"samples": [
  {"camera": {"position_m": [0, -10, 0], "orientation": [1, 0, 0, 0]},
   "bodies": [{"position_m": [1e12, 0, 0], "orientation": [0.7071067811865476, 0, 0, 0.7071067811865476]}],
   "sun": {"direction": [2, 0, 0]}},
  {"camera": {"position_m": [0, -10, 0], "orientation": [1, 0, 0, 0]},
   "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
   "sun": {"position_m": [1.5e11, 0, 0]}},
  {"camera": {"position_m": [0, -10, 0], "orientation": [1, 0, 0, 0]},
   "bodies": [{"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]}],
   "sun": {"orientation": [0.7071067811865476, 0.7071067811865476, 0, 0]}}
]})";

SceneDesc Scene(const std::string& text) {
  return ReadScene(ParseJsonText(text, "s.json"), "s.json");
}
GeometryDesc Geometry(const std::string& text) {
  return ReadGeometry(ParseJsonText(text, "g.json"), "g.json");
}
BodyDesc Body(const std::string& text) {
  return ReadBody(ParseJsonText(text, "/tmp/b.json"), "/tmp/b.json");
}

// Runs `read`, expects a ConfigError, and returns it.
template <typename F>
ConfigError ExpectConfigError(F read) {
  try {
    read();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return ConfigError("", "", "", "");
}

TEST(ReadScene, AllFields) {
  const SceneDesc scene = Scene(kScene);
  EXPECT_EQ(scene.camera.width(), 640);
  EXPECT_EQ(scene.camera.height(), 480);
  EXPECT_NEAR(scene.camera.fx(), 240.0 / std::tan(10.0 * std::numbers::pi / 180), 1e-9);
  EXPECT_DOUBLE_EQ(scene.camera.cx(), 320.5);
  EXPECT_DOUBLE_EQ(scene.camera.distortion().k1, -0.1);
  EXPECT_DOUBLE_EQ(*scene.sun.irradiance_W_m2, 1000);
  EXPECT_EQ(scene.image.bit_depth, 8);
  EXPECT_DOUBLE_EQ(scene.RadianceFullScale(), 50);
  EXPECT_TRUE(scene.outputs.radiance_tiff);
  EXPECT_FALSE(scene.render.shadows);
}

TEST(ReadScene, Defaults) {
  const SceneDesc scene = Scene(R"({"camera": {"resolution_px": [100, 50], "focal_length_mm": 50,
                                               "pixel_pitch_um": 5}})");
  EXPECT_NEAR(scene.camera.fx(), 10000, 1e-6);
  EXPECT_DOUBLE_EQ(scene.camera.cx(), 50);
  EXPECT_FALSE(scene.sun.irradiance_W_m2);
  EXPECT_DOUBLE_EQ(scene.NominalIrradiance(), 1361);
  EXPECT_EQ(scene.image.bit_depth, 16);
  EXPECT_NEAR(scene.RadianceFullScale(), 1361 / std::numbers::pi, 1e-9);
  EXPECT_TRUE(scene.outputs.image_png);
  EXPECT_TRUE(scene.render.shadows);
}

TEST(ReadScene, ErrorsNameFieldAndValue) {
  const std::string camera = R"("camera": {"resolution_px": [64, 64], "fov_deg": 10})";
  struct Case {
    std::string json, path, value;
  };
  const Case cases[] = {
      {R"({"sun": {}})", "/camera", ""},
      {R"({"camera": {"resolution_px": [64, 64], "fov_deg": "wide"}})",
       "/camera/fov_deg",
       "\"wide\""},
      {R"({"camera": {"resolution_px": [64, 64], "fov_deg": NaN}})", "/camera/fov_deg", "NaN"},
      {R"({"camera": {"resolution_px": [64, 64.5], "fov_deg": 10}})",
       "/camera/resolution_px/1",
       "64.5"},
      {R"({"camera": {"resolution_px": [64, 64], "fov_deg": 200}})", "/camera/fov_deg", "200"},
      {"{" + camera + R"(, "image": {"bit_depth": 12}})", "/image/bit_depth", "12"},
      {"{" + camera + R"(, "sun": {"irradiance_W_m2": -Infinity}})",
       "/sun/irradiance_W_m2",
       "-Infinity"},
      {"{" + camera + R"(, "image": {"bitdepth": 8}})", "/image/bitdepth", "8"},
      {"{" + camera + R"(, "camera2": 1})", "/camera2", "1"},
  };
  for (const Case& c : cases) {
    const ConfigError e = ExpectConfigError([&] { Scene(c.json); });
    EXPECT_EQ(e.file(), "s.json") << c.json;
    EXPECT_EQ(e.json_path(), c.path) << c.json;
    EXPECT_EQ(e.value(), c.value) << c.json;
    EXPECT_NE(std::string(e.what()).find(c.path), std::string::npos) << e.what();
  }
}

TEST(ReadScene, SyntaxErrorGivesLine) {
  try {
    Scene("{\n  \"camera\": {\n    \"fov_deg\": 10,,\n  }\n}");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: invalid JSON at line 3"), std::string::npos)
        << e.what();
  }
}

TEST(ReadGeometry, ThreeSunForms) {
  const GeometryDesc g = Geometry(kGeometry);
  ASSERT_EQ(g.samples.size(), 3u);
  EXPECT_DOUBLE_EQ(g.samples[0].bodies[0].position_m.x(), 1e12);
  EXPECT_NEAR(
      (g.samples[0].bodies[0].orientation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY())
          .norm(),
      0,
      1e-12);
  EXPECT_NEAR(
      (g.samples[0].sun.DirectionFrom({5, 5, 5}) - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  // A Sun position gives the direction from the body.
  EXPECT_NEAR(
      (g.samples[1].sun.DirectionFrom({0, 0, 0}) - Eigen::Vector3d::UnitX()).norm(), 0, 1e-15);
  // q_S: +90° about X takes the lamp's +Z (towards the Sun) to −Y.
  EXPECT_NEAR(
      (g.samples[2].sun.DirectionFrom({0, 0, 0}) + Eigen::Vector3d::UnitY()).norm(), 0, 1e-12);
}

TEST(ReadGeometry, ErrorsNameFieldAndValue) {
  struct Case {
    std::string json, path;
  };
  const std::string cam = R"("camera": {"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0]})";
  const std::string body = R"("bodies": [{"position_m": [0, 0, 5], "orientation": [1, 0, 0, 0]}])";
  const std::string sun = R"("sun": {"direction": [1, 0, 0]})";
  const Case cases[] = {
      {R"({"samples": []})", "/samples"},
      {R"({"samples": [{"camera": {"position_m": [0, 0, 0], "orientation": [0, 0, 0, 0]}, )" +
           body + ", " + sun + "}]}",
       "/samples/0/camera/orientation"},
      {R"({"samples": [{"camera": {"position_m": [0, 0, 0], "orientation": [1, 0, 0, 0.5]}, )" +
           body + ", " + sun + "}]}",
       "/samples/0/camera/orientation"},
      {"{\"samples\": [{" + cam + ", " + body + R"(, "sun": {"direction": [0, 0, 0]}}]})",
       "/samples/0/sun/direction"},
      {"{\"samples\": [{" + cam + ", " + body + R"(, "sun": {}}]})", "/samples/0/sun"},
      {"{\"samples\": [{" + cam + ", " + sun + "}]}", "/samples/0/bodies"},
      {"{\"samples\": [{" + cam + ", " + body + ", " + sun + R"(}, {)" + cam +
           R"(, "bodies": [{"position_m": [0, NaN, 5], "orientation": [1, 0, 0, 0]}], )" + sun +
           "}]}",
       "/samples/1/bodies/0/position_m/1"},
  };
  for (const Case& c : cases) {
    const ConfigError e = ExpectConfigError([&] { Geometry(c.json); });
    EXPECT_EQ(e.json_path(), c.path) << c.json << "\n" << e.what();
  }
}

TEST(ReadBody, ShapesAndMaterial) {
  const BodyDesc sphere = Body(R"({"name": "ball", "pass_index": 3,
      "shape": {"sphere": {"radius_m": 2.5, "frequency": 10}},
      "material": {"model": "lambert", "albedo": 0.3}})");
  EXPECT_EQ(sphere.name, "ball");
  EXPECT_EQ(sphere.pass_index, 3);
  EXPECT_EQ(sphere.shape.kind, ShapeDesc::Kind::kSphere);
  EXPECT_DOUBLE_EQ(sphere.shape.sphere_radius_m, 2.5);
  EXPECT_DOUBLE_EQ(sphere.material.Parameter("albedo"), 0.3);
  const BodyDesc rock = Body(R"({"shape": {"procedural": {"seed": 9, "num_craters": 0}},
      "material": {"model": "lambert", "albedo": 0.1}})");
  EXPECT_EQ(rock.name, "b");  // file stem
  EXPECT_EQ(rock.shape.procedural.seed, 9u);
  EXPECT_EQ(rock.shape.procedural.num_craters, 0);
}

TEST(ReadBody, RelativeMeshPathResolvesAgainstBodyFile) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_config_io_test";
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "m.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string body_file = (dir / "body.json").string();
  const BodyDesc body =
      ReadBody(ParseJsonText(R"({"shape": {"file": "meshes/m.obj", "scale_to_m": 1000},
      "material": {"model": "lambert", "albedo": 0.1}})",
                             body_file),
               body_file);
  EXPECT_EQ(body.shape.file, (dir / "meshes" / "m.obj").string());
  EXPECT_DOUBLE_EQ(body.shape.scale_to_m, 1000);
  // A shape file chooses its shading normals per frame unless the file says otherwise.
  EXPECT_TRUE(body.shape.auto_smooth_normals);
  EXPECT_DOUBLE_EQ(body.shape.smooth_above_facet_px, 8.0);
  const auto read = [&](const std::string& shape) {
    return ReadBody(ParseJsonText(R"({"shape": {"file": "meshes/m.obj", )" + shape +
                                      R"(}, "material": {"model": "lambert", "albedo": 0.1}})",
                                  body_file),
                    body_file);
  };
  const BodyDesc flat = read(R"("smooth_normals": false)");
  EXPECT_FALSE(flat.shape.smooth_normals);
  EXPECT_FALSE(flat.shape.auto_smooth_normals);
  const BodyDesc smooth = read(R"("smooth_normals": true)");
  EXPECT_TRUE(smooth.shape.smooth_normals);
  EXPECT_FALSE(smooth.shape.auto_smooth_normals);
  const BodyDesc coarse = read(R"("smooth_normals": "auto", "smooth_above_facet_px": 4)");
  EXPECT_TRUE(coarse.shape.auto_smooth_normals);
  EXPECT_DOUBLE_EQ(coarse.shape.smooth_above_facet_px, 4.0);
  // Written and read back the same.
  for (const BodyDesc& b : {flat, smooth, coarse, body}) {
    const BodyDesc again = ReadBody(BodyToJson(b), body_file);
    EXPECT_EQ(again.shape.smooth_normals, b.shape.smooth_normals);
    EXPECT_EQ(again.shape.auto_smooth_normals, b.shape.auto_smooth_normals);
    EXPECT_EQ(again.shape.smooth_above_facet_px, b.shape.smooth_above_facet_px);
  }
  // Other shapes are flat unless told.
  EXPECT_FALSE(Body(R"({"shape": {"sphere": {}}, "material": {"model": "lambert", "albedo": 0.1}})")
                   .shape.auto_smooth_normals);
  // A threshold without "auto", and a word other than "auto", are refused.
  EXPECT_THROW(read(R"("smooth_normals": true, "smooth_above_facet_px": 4)"), ConfigError);
  EXPECT_THROW(read(R"("smooth_normals": "yes")"), ConfigError);
  std::filesystem::remove_all(dir);
}

TEST(ReadBody, ErrorsNameFieldAndValue) {
  struct Case {
    std::string json, path, value;
  };
  const std::string lambert = R"("material": {"model": "lambert", "albedo": 0.1})";
  const Case cases[] = {
      {R"({"shape": {"sphere": {}}, "material": {"model": "phong", "albedo": 0.1}})",
       "/material/model",
       "\"phong\""},
      {R"({"shape": {"sphere": {}}, "material": {"model": "lambert"}})", "/material/albedo", ""},
      {R"({"shape": {"sphere": {}}, "material": {"model": "lambert", "albedo": 1.5}})",
       "/material/albedo",
       "1.5"},
      {R"({"shape": {"file": "no/such/mesh.obj"}, )" + lambert + "}",
       "/shape/file",
       "\"no/such/mesh.obj\""},
      {R"({"shape": {"sphere": {}, "file": "x.obj"}, )" + lambert + "}", "/shape", ""},
      {R"({"shape": {"procedural": {"frequency": 0}}, )" + lambert + "}", "/shape/procedural", ""},
      {R"({"shape": {"procedural": {"seed": -1}}, )" + lambert + "}",
       "/shape/procedural/seed",
       "-1"},
      {R"({"pass_index": 0, "shape": {"sphere": {}}, )" + lambert + "}", "/pass_index", "0"},
  };
  for (const Case& c : cases) {
    const ConfigError e = ExpectConfigError([&] { Body(c.json); });
    EXPECT_EQ(e.json_path(), c.path) << c.json << "\n" << e.what();
    if (!c.value.empty()) {
      EXPECT_EQ(e.value(), c.value) << e.what();
    }
  }
}

TEST(ConfigIo, WrittenJsonReadsBackTheSame) {
  const SceneDesc scene = Scene(kScene);
  const SceneDesc again = ReadScene(SceneToJson(scene), "again.json");
  EXPECT_NEAR(again.camera.fx(), scene.camera.fx(), 1e-9);
  EXPECT_DOUBLE_EQ(again.camera.cy(), scene.camera.cy());
  EXPECT_DOUBLE_EQ(again.camera.distortion().k1, scene.camera.distortion().k1);
  EXPECT_DOUBLE_EQ(again.RadianceFullScale(), scene.RadianceFullScale());
  EXPECT_EQ(again.image.bit_depth, scene.image.bit_depth);
  const GeometryDesc geometry = Geometry(kGeometry);
  const GeometryDesc g2 = ReadGeometry(GeometryToJson(geometry), "again.json");
  ASSERT_EQ(g2.samples.size(), 3u);
  EXPECT_TRUE(
      g2.samples[0].bodies[0].orientation.isApprox(geometry.samples[0].bodies[0].orientation));
  EXPECT_EQ(*g2.samples[1].sun.position_m, *geometry.samples[1].sun.position_m);
}

// pixel_aspect = pixel height / width: fy = fx / aspect; a field of view across the height fixes
// fy. Written back, the camera reads the same.
TEST(ConfigIo, NonSquarePixelsReadAndWriteBack) {
  const auto camera = [](const std::string& fields) {
    return Scene(R"({"camera": {"resolution_px": [400, 100], )" + fields +
                 R"(}, "sun": {"irradiance_W_m2": 1000}})")
        .camera;
  };
  const CameraModel wide = camera(R"("fov_deg": 40, "pixel_aspect": 2)");
  EXPECT_NEAR(wide.fx(), 200.0 / std::tan(20.0 * std::numbers::pi / 180.0), 1e-9);
  EXPECT_NEAR(wide.fy(), wide.fx() / 2.0, 1e-9);
  const CameraModel tall = camera(R"("fov_deg": 10, "fov_axis": "height", "pixel_aspect": 0.5)");
  EXPECT_NEAR(tall.fy(), 50.0 / std::tan(5.0 * std::numbers::pi / 180.0), 1e-9);
  EXPECT_NEAR(tall.fx(), tall.fy() * 0.5, 1e-9);
  const CameraModel pitch =
      camera(R"("focal_length_mm": 50, "pixel_pitch_um": 10, "pixel_aspect": 1.5)");
  EXPECT_NEAR(pitch.fx(), 5000.0, 1e-9);
  EXPECT_NEAR(pitch.fy(), 5000.0 / 1.5, 1e-9);
  SceneDesc scene =
      Scene(R"({"camera": {"resolution_px": [400, 100], "fov_deg": 40, "pixel_aspect": 2},
                             "sun": {"irradiance_W_m2": 1000}})");
  const SceneDesc again = ReadScene(SceneToJson(scene), "again.json");
  EXPECT_NEAR(again.camera.fx(), scene.camera.fx(), 1e-9);
  EXPECT_NEAR(again.camera.fy(), scene.camera.fy(), 1e-9);
  try {
    camera(R"("fov_deg": 40, "pixel_aspect": 0)");
    ADD_FAILURE() << "pixel_aspect 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pixel_aspect"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(ReadScene, RenderSensorAndSunFields) {
  const SceneDesc scene = ReadScene(ParseJsonText(R"({
    "camera": {"resolution_px": [32, 32], "fov_deg": 5},
    "sun": {"distance_au": 2.0, "extended_disk": true},
    "sensor": {"aperture_diameter_m": 0.02, "exposure_s": 0.1, "quantum_efficiency": 0.5,
               "full_well_e": 1e5},
    "outputs": {"electrons_tiff": true},
    "render": {"samples_per_pixel": 16, "pixel_filter": "gaussian", "filter_sigma_px": 0.7,
               "bounces": 2, "seed": 42, "min_resolved_diameter_px": 3}})",
                                                  "s.json"),
                                    "s.json");
  EXPECT_FALSE(scene.sun.irradiance_W_m2);
  EXPECT_DOUBLE_EQ(scene.NominalIrradiance(), 1361.0 / 4.0);
  EXPECT_TRUE(scene.sun.extended_disk);
  ASSERT_TRUE(scene.sensor);
  EXPECT_DOUBLE_EQ(scene.sensor->quantum_efficiency, 0.5);
  EXPECT_DOUBLE_EQ(scene.sensor->transmission, 1.0);
  EXPECT_TRUE(scene.outputs.electrons_tiff);
  EXPECT_EQ(scene.render.samples_per_pixel, 16);
  EXPECT_TRUE(scene.render.gaussian_filter);
  EXPECT_EQ(scene.render.bounces, 2);
  EXPECT_EQ(scene.render.seed, 42u);
  // Round trip.
  const SceneDesc again = ReadScene(SceneToJson(scene), "again.json");
  EXPECT_EQ(again.render.samples_per_pixel, 16);
  EXPECT_DOUBLE_EQ(again.sensor->full_well_e, 1e5);
  EXPECT_TRUE(again.sun.extended_disk);
}

TEST(ReadScene, RenderFieldErrors) {
  const std::string camera = R"("camera": {"resolution_px": [32, 32], "fov_deg": 5})";
  const std::pair<std::string, std::string> cases[] = {
      {R"("render": {"samples_per_pixel": 8})", "/render/samples_per_pixel"},
      {R"("render": {"pixel_filter": "tent"})", "/render/pixel_filter"},
      {R"("render": {"bounces": 9})", "/render/bounces"},
      {R"("outputs": {"electrons_tiff": true})", "/outputs/electrons_tiff"},
      {R"("sensor": {"exposure_s": 1})", "/sensor/aperture_diameter_m"},
      {R"("sensor": {"aperture_diameter_m": 0.1, "exposure_s": 1, "quantum_efficiency": 1.5})",
       "/sensor/quantum_efficiency"},
  };
  for (const auto& [fragment, path] : cases) {
    try {
      ReadScene(ParseJsonText("{" + camera + ", " + fragment + "}", "s.json"), "s.json");
      ADD_FAILURE() << fragment;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.json_path(), path) << e.what();
    }
  }
}

TEST(ReadBody, AlbedoMap) {
  const auto dir = std::filesystem::temp_directory_path() / "celestim_config_albedo";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "map.png") << "not read here";
  const std::string file = (dir / "body.json").string();
  const BodyDesc body = ReadBody(ParseJsonText(R"({"shape": {"sphere": {}},
      "material": {"model": "hapke", "w": 0.3},
      "albedo_map": {"file": "map.png", "mapping": "uv", "scale": 0.5}})",
                                               file),
                                 file);
  ASSERT_TRUE(body.albedo_map);
  EXPECT_EQ(body.albedo_map->file, (dir / "map.png").string());
  EXPECT_EQ(body.albedo_map->mapping, TextureDesc::Mapping::kUv);
  EXPECT_DOUBLE_EQ(body.albedo_map->scale, 0.5);
  EXPECT_DOUBLE_EQ(body.material.Parameter("hs"), 0.05);  // catalog default filled in
  try {
    ReadBody(
        ParseJsonText(R"({"shape": {"sphere": {}}, "material": {"model": "lambert", "albedo": 0.1},
        "albedo_map": {"file": "missing.png"}})",
                      file),
        file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/albedo_map/file");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// A file name longer than the system takes (ENAMETOOLONG) is a file not found, named in the
// error: not a std::filesystem exception escaping the reader (found by the config fuzzer).
TEST(ReadBody, AFileNameTooLongForTheSystemIsNotFound) {
  const std::string name(5000, 'v');
  const nlohmann::json body = {{"shape", {{"file", name + ".obj"}}},
                               {"material", {{"model", "lambert"}, {"albedo", 0.1}}}};
  try {
    ReadBody(body, "/tmp/b.json");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/shape/file");
  }
  EXPECT_THROW(ReadImage(name + ".png"), MissingFileError);
}

}  // namespace
}  // namespace celestim
