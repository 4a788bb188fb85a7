// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

// A regular-ish tetrahedron around the origin, faces CCW from outside.
TriangleMesh Tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices_m = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  mesh.faces = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return mesh;
}

// The what() of the InputError `action` throws, or "" (and a test failure) when it does not.
std::string InputErrorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

void ExpectContains(const std::string& text, std::initializer_list<const char*> parts) {
  for (const char* part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in '" << text << "'";
  }
}

TEST(TriangleMesh, BoundingRadiusIsTheFarthestVertex) {
  TriangleMesh mesh;
  mesh.vertices_m = {{3, 4, 0}, {0, 0, -6}, {1, 1, 1}};
  EXPECT_DOUBLE_EQ(mesh.BoundingRadius(), 6.0);
  EXPECT_EQ(mesh.NumVertices(), 3u);
  EXPECT_EQ(mesh.NumFaces(), 0u);
}

TEST(TriangleMesh, BoundingRadiusOfAnEmptyMeshIsZero) {
  EXPECT_EQ(TriangleMesh().BoundingRadius(), 0.0);
}

TEST(TriangleMesh, ScaleMultipliesEveryCoordinate) {
  TriangleMesh mesh = Tetrahedron();
  mesh.Scale(1000.0);
  EXPECT_EQ(mesh.vertices_m[1], Eigen::Vector3f(1000, -1000, -1000));
  EXPECT_EQ(mesh.vertices_m[3], Eigen::Vector3f(-1000, -1000, 1000));
  EXPECT_NEAR(mesh.BoundingRadius(), 1000.0 * std::sqrt(3.0), 1e-3);
  EXPECT_EQ(mesh.faces, Tetrahedron().faces);
}

TEST(CheckAndCleanMesh, KeepsAValidMeshUnchanged) {
  TriangleMesh mesh = Tetrahedron();
  const MeshCleanReport report = CheckAndCleanMesh(mesh, "tetra.ply");
  EXPECT_EQ(report.degenerate_faces_dropped, 0u);
  EXPECT_EQ(mesh.faces, Tetrahedron().faces);
  EXPECT_EQ(mesh.vertices_m, Tetrahedron().vertices_m);
}

TEST(CheckAndCleanMesh, RejectsAnIndexBeyondTheVertexCount) {
  TriangleMesh mesh = Tetrahedron();
  mesh.faces[1] = {0, 7, 1};
  const std::string message = InputErrorMessage([&] { CheckAndCleanMesh(mesh, "model.obj"); });
  EXPECT_EQ(message, "model.obj: face 1 has vertex index 7 outside [0, 4)");
}

TEST(CheckAndCleanMesh, RejectsANegativeIndex) {
  TriangleMesh mesh = Tetrahedron();
  mesh.faces[3] = {1, -1, 2};
  const std::string message = InputErrorMessage([&] { CheckAndCleanMesh(mesh, "model.ply"); });
  ExpectContains(message, {"model.ply", "face 3", "vertex index -1", "[0, 4)"});
}

TEST(CheckAndCleanMesh, RejectsANanVertex) {
  TriangleMesh mesh = Tetrahedron();
  mesh.vertices_m[2].x() = std::numeric_limits<float>::quiet_NaN();
  const std::string message = InputErrorMessage([&] { CheckAndCleanMesh(mesh, "nan.obj"); });
  EXPECT_EQ(message, "nan.obj: vertex 2 has a non-finite coordinate (nan, 1, -1)");
}

TEST(CheckAndCleanMesh, RejectsAnInfiniteVertex) {
  TriangleMesh mesh = Tetrahedron();
  mesh.vertices_m[0].z() = -std::numeric_limits<float>::infinity();
  const std::string message = InputErrorMessage([&] { CheckAndCleanMesh(mesh, "inf.obj"); });
  ExpectContains(message, {"inf.obj", "vertex 0", "-inf"});
}

TEST(CheckAndCleanMesh, DropsAndCountsDegenerateFaces) {
  TriangleMesh mesh = Tetrahedron();  // bounding radius sqrt(3): the area floor is 3e-12
  mesh.vertices_m.push_back({0.5f, 0.5f, 0.5f});        // 4: midpoint of vertex 0 and the origin
  mesh.vertices_m.push_back({1.0f, 1.0f, 1.0000001f});  // 5: one float step from vertex 0
  mesh.vertices_m.push_back({0, 0, 0});                 // 6: the origin
  mesh.vertices_m.push_back({1, 1, 1});                 // 7: same position as vertex 0
  mesh.vertices_m.push_back({1e-7f, 0, 0});             // 8
  mesh.vertices_m.push_back({0, 1e-7f, 0});             // 9
  mesh.faces.push_back({0, 0, 1});                      // dropped: repeated index
  mesh.faces.push_back({0, 4, 3});                      // kept: area ~0.6
  mesh.faces.push_back({2, 1, 1});                      // dropped: repeated index
  mesh.faces.push_back({0, 4, 6});                      // dropped: collinear
  mesh.faces.push_back({0, 5, 2});                      // kept: thin but real, area ~1.7e-7
  mesh.faces.push_back({0, 7, 1});                      // dropped: two coincident vertices
  mesh.faces.push_back({6, 8, 9});                      // dropped: area 5e-15, a numerical sliver
  const MeshCleanReport report = CheckAndCleanMesh(mesh, "mixed.obj");
  EXPECT_EQ(report.degenerate_faces_dropped, 5u);
  ASSERT_EQ(mesh.NumFaces(), 6u);
  for (int f = 0; f < 4; ++f) EXPECT_EQ(mesh.faces[f], Tetrahedron().faces[f]);
  EXPECT_EQ(mesh.faces[4], Eigen::Vector3i(0, 4, 3));
  EXPECT_EQ(mesh.faces[5], Eigen::Vector3i(0, 5, 2));
  EXPECT_EQ(mesh.NumVertices(), 10u);  // vertices are never removed
}

TEST(CheckAndCleanMesh, RejectsAMeshWithOnlyDegenerateFaces) {
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  mesh.faces = {{0, 1, 2}, {1, 1, 2}};
  const std::string message = InputErrorMessage([&] { CheckAndCleanMesh(mesh, "flat.ply"); });
  ExpectContains(message, {"flat.ply", "no faces", "2 degenerate"});
}

TEST(CheckAndCleanMesh, RejectsAMeshWithNoFaces) {
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(InputErrorMessage([&] { CheckAndCleanMesh(mesh, "points.ply"); }),
            "points.ply: mesh has no faces");
}

TEST(CheckAndCleanMesh, DropsAZeroAreaFaceEvenWhenAllVerticesAreAtTheOrigin) {
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  mesh.faces = {{0, 1, 2}};
  EXPECT_NE(InputErrorMessage([&] { CheckAndCleanMesh(mesh, "dot.obj"); }).find("no faces"),
            std::string::npos);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(CheckAndCleanMesh, TurnsClockwiseClosedMeshAround) {
  // A tetrahedron wound clockwise seen from outside (negative signed volume).
  TriangleMesh mesh;
  mesh.vertices_m = {{1, 1, 1}, {-1, -1, 1}, {-1, 1, -1}, {1, -1, -1}};
  mesh.faces = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  const MeshCleanReport report = CheckAndCleanMesh(mesh, "cw.obj");
  EXPECT_TRUE(report.winding_flipped);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f n = (mesh.vertices_m[f[1]] - mesh.vertices_m[f[0]])
                                  .cross(mesh.vertices_m[f[2]] - mesh.vertices_m[f[0]]);
    const Eigen::Vector3f centroid =
        (mesh.vertices_m[f[0]] + mesh.vertices_m[f[1]] + mesh.vertices_m[f[2]]) / 3.0f;
    EXPECT_GT(n.dot(centroid), 0.0f);
  }
  // Counter-clockwise now: a second pass changes nothing.
  EXPECT_FALSE(CheckAndCleanMesh(mesh, "ccw.obj").winding_flipped);
  // An open mesh (one face removed) is left as it is.
  TriangleMesh open = mesh;
  for (Eigen::Vector3i& f : open.faces) std::swap(f[1], f[2]);
  open.faces.pop_back();
  EXPECT_FALSE(CheckAndCleanMesh(open, "open.obj").winding_flipped);
}

}  // namespace
}  // namespace celestim
