// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// glTF 2.0 shapes: a mesh written and read back, node transforms against Eigen's, triangle strips
// and fans, and malformed files, each error naming the file and the element.
#include "core/gltf_io.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/procedural_body.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

class GltfFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("celestim-gltf-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A .gltf with its buffer in "buffer.bin": `floats` then `indices` (uint32), and `json`'s
  // accessors, buffer views, meshes and nodes as given.
  std::string Write(const std::vector<float>& floats,
                    const std::vector<std::uint32_t>& indices,
                    nlohmann::json json,
                    const std::string& name = "model.gltf") {
    std::ofstream bin(dir_ / "buffer.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(floats.data()),
              static_cast<std::streamsize>(floats.size() * 4));
    bin.write(reinterpret_cast<const char*>(indices.data()),
              static_cast<std::streamsize>(indices.size() * 4));
    bin.close();
    json["asset"] = {{"version", "2.0"}};
    json["buffers"] = {
        {{"uri", "buffer.bin"}, {"byteLength", 4 * (floats.size() + indices.size())}}};
    if (!json.contains("bufferViews")) {
      json["bufferViews"] = {
          {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 4 * floats.size()}},
          {{"buffer", 0}, {"byteOffset", 4 * floats.size()}, {"byteLength", 4 * indices.size()}}};
    }
    const fs::path path = dir_ / name;
    std::ofstream(path) << json.dump(1);
    return path.string();
  }

  // One triangle, (0,0,0) (1,0,0) (0,1,0), as mesh 0 of a node with `node` fields (and children).
  std::string Triangle(const nlohmann::json& nodes, int mode = 4) {
    return Write(
        {0, 0, 0, 1, 0, 0, 0, 1, 0},
        {0, 1, 2},
        {{"accessors",
          {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
           {{"bufferView", 1}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}}}},
         {"meshes",
          {{{"name", "tri"},
            {"primitives",
             {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", mode}}}}}}},
         {"nodes", nodes},
         {"scenes", {{{"nodes", {0}}}}},
         {"scene", 0}});
  }

  std::string ErrorOf(const std::string& path) {
    try {
      LoadGltf(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }

  fs::path dir_;
};

using FaceCorners = std::array<std::array<float, 3>, 3>;

std::vector<FaceCorners> Faces(const TriangleMesh& mesh) {
  std::vector<FaceCorners> faces;
  for (const Eigen::Vector3i& f : mesh.faces) {
    FaceCorners c;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = mesh.vertices_m[static_cast<std::size_t>(f[k])];
      c[static_cast<std::size_t>(k)] = {v.x(), v.y(), v.z()};
    }
    // The same triangle whatever corner comes first (winding kept).
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    faces.push_back(c);
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

TEST_F(GltfFiles, AMeshWrittenAndReadBackIsTheSameWithItsGroupsAndTextureCoordinates) {
  TriangleMesh mesh = MakeGeodesicSphere(6, 250.0);
  // Two groups (north, south) and per-corner texture coordinates from the corner's position.
  mesh.group_names = {"north", "south"};
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f centre =
        (mesh.vertices_m[f[0]] + mesh.vertices_m[f[1]] + mesh.vertices_m[f[2]]) / 3;
    mesh.face_groups.push_back(centre.z() >= 0 ? 0 : 1);
    Eigen::Vector3i corners;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = mesh.vertices_m[f[k]];
      corners[k] = static_cast<int>(mesh.texcoords.size());
      mesh.texcoords.emplace_back(0.5f + v.x() / 600, 0.5f + v.y() / 600);
    }
    mesh.face_texcoords.push_back(corners);
  }
  for (const char* name : {"sphere.gltf", "sphere.glb"}) {
    const std::string path = (dir_ / name).string();
    SaveGltf(mesh, path);
    const LoadedMesh loaded = LoadGltf(path);
    EXPECT_EQ(loaded.mesh.NumVertices(), mesh.NumVertices()) << "joined back at the seams";
    EXPECT_EQ(Faces(loaded.mesh), Faces(mesh)) << name;
    EXPECT_EQ(loaded.mesh.group_names, mesh.group_names);
    ASSERT_TRUE(loaded.mesh.HasTexcoords());
    // Each face's group and corner texture coordinates, matched by the face's first vertex.
    for (std::size_t f = 0; f < loaded.mesh.NumFaces(); ++f) {
      const Eigen::Vector3i& face = loaded.mesh.faces[f];
      const Eigen::Vector3f& a = loaded.mesh.vertices_m[face[0]];
      const float z =
          (a.z() + loaded.mesh.vertices_m[face[1]].z() + loaded.mesh.vertices_m[face[2]].z()) / 3;
      EXPECT_EQ(loaded.mesh.face_groups[f], z >= 0 ? 0 : 1);
      const Eigen::Vector2f uv = loaded.mesh.texcoords[loaded.mesh.face_texcoords[f][0]];
      EXPECT_NEAR(uv.x(), 0.5f + a.x() / 600, 1e-6);
      EXPECT_NEAR(uv.y(), 0.5f + a.y() / 600, 1e-6);
    }
  }
  EXPECT_FALSE(fs::exists(dir_ / "sphere.glb.partial")) << "written through a temporary";
}

TEST_F(GltfFiles, NodeTransformsAreAppliedParentFirst) {
  // Parent: T(10, 0, 0) · R(90° about z) · S(2); child: a matrix translating by (0, 0, 5).
  const double h = std::sqrt(0.5);
  const std::string path =
      Triangle({{{"translation", {10, 0, 0}},
                 {"rotation", {0, 0, h, h}},
                 {"scale", {2, 2, 2}},
                 {"children", {1}}},
                {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"mesh", 0}}});
  const LoadedMesh loaded = LoadGltf(path);
  ASSERT_EQ(loaded.mesh.NumFaces(), 1u);
  Eigen::Affine3d expected = Eigen::Translation3d(10, 0, 0) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                             Eigen::Scaling(2.0) * Eigen::Translation3d(0, 0, 5);
  const Eigen::Vector3d corners[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3f got = loaded.mesh.vertices_m[loaded.mesh.faces[0][k]];
    EXPECT_LT((got.cast<double>() - expected * corners[k]).norm(), 1e-5) << k;
  }
  // A mirroring scale turns the winding back, so the face still faces the same way.
  const LoadedMesh mirrored = LoadGltf(Triangle({{{"scale", {-1, 1, 1}}, {"mesh", 0}}}));
  const auto normal = [](const TriangleMesh& m) {
    const Eigen::Vector3f a = m.vertices_m[m.faces[0][0]], b = m.vertices_m[m.faces[0][1]],
                          c = m.vertices_m[m.faces[0][2]];
    return (b - a).cross(c - a).normalized();
  };
  EXPECT_NEAR(normal(mirrored.mesh).z(), 1.0, 1e-6);
}

TEST_F(GltfFiles, StripsAndFansAreTriangulatedAndLinesLeftOutWithANote) {
  const std::vector<float> square = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const nlohmann::json accessors = {
      {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
      {{"bufferView", 1}, {"componentType", 5125}, {"count", 4}, {"type", "SCALAR"}}};
  for (const auto& [mode, order] :
       {std::pair{5, std::vector<std::uint32_t>{0, 1, 2, 3}}, {6, {0, 1, 3, 2}}}) {
    const std::string path =
        Write(square,
              order,
              {{"accessors", accessors},
               {"meshes",
                {{{"primitives",
                   {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", mode}}}}}}},
               {"nodes", {{{"mesh", 0}}}}});
    const LoadedMesh loaded = LoadGltf(path);
    ASSERT_EQ(loaded.mesh.NumFaces(), 2u) << "mode " << mode;
    for (const Eigen::Vector3i& f : loaded.mesh.faces) {
      const Eigen::Vector3f a = loaded.mesh.vertices_m[f[0]], b = loaded.mesh.vertices_m[f[1]],
                            c = loaded.mesh.vertices_m[f[2]];
      EXPECT_GT((b - a).cross(c - a).z(), 0) << "mode " << mode << ": counter-clockwise from +z";
    }
  }
  const std::string with_lines =
      Write(square,
            {0, 1, 2, 3},
            {{"accessors",
              {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
               {{"bufferView", 1}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}},
               {{"bufferView", 1}, {"componentType", 5125}, {"count", 2}, {"type", "SCALAR"}}}},
             {"meshes",
              {{{"primitives",
                 {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}},
                  {{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"mode", 1}}}}}}},
             {"nodes", {{{"mesh", 0}}}}});
  const LoadedMesh loaded = LoadGltf(with_lines);
  EXPECT_EQ(loaded.mesh.NumFaces(), 1u);
  ASSERT_EQ(loaded.report.notes.size(), 1u);
  EXPECT_NE(loaded.report.notes[0].find("points or lines (mode 1)"), std::string::npos)
      << loaded.report.notes[0];
}

TEST_F(GltfFiles, MalformedFilesSayWhatIsWrongAndWhere) {
  const std::string missing = (dir_ / "absent.glb").string();
  EXPECT_NE(ErrorOf(missing).find(missing + ": no such file"), std::string::npos);

  const fs::path truncated = dir_ / "truncated.gltf";
  std::ofstream(truncated) << R"({"asset": {"version": "2.0"}, "meshes": [)";
  EXPECT_NE(ErrorOf(truncated.string()).find(truncated.string() + ": not a readable glTF 2.0 file"),
            std::string::npos)
      << ErrorOf(truncated.string());

  const fs::path garbage = dir_ / "garbage.glb";
  std::ofstream(garbage) << "glTF but not really";
  EXPECT_NE(ErrorOf(garbage.string()).find("not a readable glTF 2.0 file"), std::string::npos);

  // An accessor longer than its buffer view; an index past the vertices; no POSITION.
  const nlohmann::json mesh = {
      {{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}};
  std::string path =
      Write({0, 0, 0, 1, 0, 0, 0, 1, 0},
            {0, 1, 2},
            {{"accessors",
              {{{"bufferView", 0}, {"componentType", 5126}, {"count", 30}, {"type", "VEC3"}},
               {{"bufferView", 1}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}}}},
             {"meshes", mesh},
             {"nodes", {{{"mesh", 0}}}}},
            "long.gltf");
  EXPECT_NE(
      ErrorOf(path).find("mesh 0 primitive 0 POSITION (accessor 0): 30 elements run past the end"),
      std::string::npos)
      << ErrorOf(path);
  path = Write({0, 0, 0, 1, 0, 0, 0, 1, 0},
               {0, 1, 7},
               {{"accessors",
                 {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                  {{"bufferView", 1}, {"componentType", 5125}, {"count", 3}, {"type", "SCALAR"}}}},
                {"meshes", mesh},
                {"nodes", {{{"mesh", 0}}}}},
               "index.gltf");
  EXPECT_NE(ErrorOf(path).find("mesh 0 primitive 0: index 7 at 2 is outside its 3 vertices"),
            std::string::npos)
      << ErrorOf(path);
  path = Write({0, 0, 0},
               {0},
               {{"accessors",
                 {{{"bufferView", 0}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}}}},
                {"meshes", {{{"primitives", {{{"attributes", {{"NORMAL", 0}}}}}}}}},
                {"nodes", {{{"mesh", 0}}}}},
               "nopos.gltf");
  EXPECT_NE(ErrorOf(path).find("mesh 0 primitive 0: no POSITION"), std::string::npos)
      << ErrorOf(path);
  // No triangles at all.
  path = Write({0, 0, 0}, {0}, {{"nodes", {{{"name", "empty"}}}}}, "empty.gltf");
  EXPECT_NE(ErrorOf(path).find("no triangles"), std::string::npos) << ErrorOf(path);
  // A file without materials has no base-colour texture.
  EXPECT_TRUE(LoadGltfBaseColor(Triangle({{{"mesh", 0}}})).empty()) << "no material: no texture";
}

}  // namespace
}  // namespace celestim
