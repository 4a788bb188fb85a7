// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// ICQ and vertex/facet table readers (core/mesh_io.h), and the published sizes of the real
// shape models (SOURCES.md of the shared data) through every reader.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/mesh_io.h"
#include "mesh_test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

Eigen::Vector3d Extent(const TriangleMesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices_m[f[k]].cast<double>());
      hi = hi.cwiseMax(mesh.vertices_m[f[k]].cast<double>());
    }
  }
  return hi - lo;
}

// An ICQ grid of q×q quads per cube face: point (i, j) of face f on the cube [-1, 1]³, pushed
// out to the sphere of `radius` when radius > 0. Edge points are computed from the same three
// numbers on every face holding them, so their text is identical (as in Gaskell's files).
std::string IcqText(int q, double radius) {
  std::ostringstream out;
  out << q << "\n";
  for (int f = 0; f < 6; ++f) {
    const int axis = f % 3;
    const double sign = f < 3 ? 1.0 : -1.0;
    for (int j = 0; j <= q; ++j) {
      for (int i = 0; i <= q; ++i) {
        const double u = -1.0 + 2.0 * i / q, v = -1.0 + 2.0 * j / q;
        Eigen::Vector3d p;
        p[axis] = sign;
        p[(axis + 1) % 3] = u;
        p[(axis + 2) % 3] = v;
        if (radius > 0) {
          // The norm from the sorted magnitudes: the same bits whichever face computes it.
          std::array<double, 3> m = {std::abs(p[0]), std::abs(p[1]), std::abs(p[2])};
          std::sort(m.begin(), m.end());
          p *= radius / std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
        }
        char line[128];
        std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
        out << line;
      }
    }
  }
  return out.str();
}

TEST(LoadIcq, CubeGridEnclosesTheCubeExactly) {
  TempDir dir;
  const std::string path = dir.File("cube.icq");
  WriteFile(path, IcqText(4, 0.0));
  const LoadedMesh loaded = LoadMesh(path);
  // 6 (q+1)² grid points, edges shared: 6 q² + 2 distinct vertices, 12 q² triangles.
  EXPECT_EQ(loaded.mesh.NumVertices(), 6u * 16 + 2);
  EXPECT_EQ(loaded.mesh.NumFaces(), 12u * 16);
  EXPECT_TRUE(IsClosedAndOriented(loaded.mesh));
  EXPECT_NEAR(SignedVolume(loaded.mesh), 8.0, 1e-5);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 0u);
}

TEST(LoadIcq, SphereGridConvergesToTheSphereVolume) {
  TempDir dir;
  const std::string path = dir.File("SPHERE.TXT");  // Gaskell's own name, sniffed as ICQ
  WriteFile(path, IcqText(32, 2.0));
  const LoadedMesh loaded = LoadMesh(path);
  EXPECT_TRUE(IsClosedAndOriented(loaded.mesh));
  const double sphere = 4.0 / 3.0 * std::numbers::pi * 8.0;
  const double volume = SignedVolume(loaded.mesh);
  // Inscribed polyhedron: a little smaller than the sphere, by under 0.5 % at q = 32.
  EXPECT_LT(volume, sphere);
  EXPECT_GT(volume, 0.995 * sphere);
}

TEST(LoadIcq, RejectsMalformedFiles) {
  TempDir dir;
  const std::string truncated = dir.File("truncated.icq");
  std::string text = IcqText(3, 1.0);
  WriteFile(truncated, text.substr(0, text.size() / 2));
  const std::string message = InputErrorMessage([&] { LoadMesh(truncated); });
  EXPECT_NE(message.find(truncated + ": ICQ q = 3 needs 6 x (q+1)^2 = 96 vertex lines"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;

  const std::string bad_q = dir.File("bad_q.icq");
  WriteFile(bad_q, "three\n0 0 0\n");
  EXPECT_NE(
      InputErrorMessage([&] { LoadMesh(bad_q); }).find("line 1: expected the ICQ grid size q"),
      std::string::npos);

  const std::string bad_number = dir.File("bad_number.icq");
  text = IcqText(1, 1.0);
  text.replace(text.find('\n') + 1, 1, "x");
  WriteFile(bad_number, text);
  EXPECT_NE(
      InputErrorMessage([&] { LoadMesh(bad_number); }).find("line 2: expected 3 numbers x y z"),
      std::string::npos);

  const std::string empty = dir.File("empty.icq");
  WriteFile(empty, "");
  EXPECT_NE(InputErrorMessage([&] { LoadMesh(empty); }).find("empty ICQ file"), std::string::npos);
}

// ---- vertex / facet tables ---------------------------------------------------------------

// A unit right tetrahedron: volume 1/6.
void WriteTetrahedron(const std::string& vertices, const std::string& facets) {
  WriteFile(vertices, "0,0,0,0\n0,1,0,0\n0,0,1,0\n0,0,0,1\n");
  WriteFile(facets, "1,3,2,,\n1,2,4,,\n1,4,3,,\n2,3,4,,\n");
}

TEST(LoadVertexFacetTables, ReadsIdColumnsAndOneBasedFacets) {
  TempDir dir;
  WriteTetrahedron(dir.File("tet_vert_met.csv"), dir.File("tet_facet.csv"));
  const LoadedMesh loaded = LoadMesh(dir.File("tet_vert_met.csv"));  // finds tet_facet.csv
  EXPECT_EQ(loaded.mesh.NumVertices(), 4u);
  EXPECT_EQ(loaded.mesh.NumFaces(), 4u);
  EXPECT_TRUE(IsClosedAndOriented(loaded.mesh));
  EXPECT_NEAR(SignedVolume(loaded.mesh), 1.0 / 6.0, 1e-7);
}

TEST(LoadVertexFacetTables, ReadsZeroBasedWhitespaceTables) {
  TempDir dir;
  WriteFile(dir.File("v.tab"), "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  WriteFile(dir.File("f.tab"), "0 2 1\n0 1 3\n0 3 2\n1 2 3\n");
  const LoadedMesh loaded = LoadVertexFacetTables(dir.File("v.tab"), dir.File("f.tab"));
  EXPECT_NEAR(SignedVolume(loaded.mesh), 1.0 / 6.0, 1e-7);
}

TEST(LoadVertexFacetTables, RejectsMalformedTables) {
  TempDir dir;
  WriteFile(dir.File("a_vert.csv"), "0,0,0,0\n0,1,0,0\n0,0,1\n");  // last row has 3 numbers: ok
  WriteFile(dir.File("a_facet.csv"), "1,2,7,,\n");
  std::string message = InputErrorMessage([&] { LoadMesh(dir.File("a_vert.csv")); });
  EXPECT_NE(message.find("a_facet.csv: line 1: vertex index 7 outside [1, 3]"), std::string::npos)
      << message;

  WriteFile(dir.File("b_vert.csv"), "0,0,0,0\n0,1,zero,0\n");
  WriteFile(dir.File("b_facet.csv"), "1,2,3\n");
  message = InputErrorMessage([&] { LoadMesh(dir.File("b_vert.csv")); });
  EXPECT_NE(message.find("b_vert.csv: line 2: expected a vertex"), std::string::npos) << message;

  WriteFile(dir.File("c_vert.csv"), "0,0,0\n");
  message = InputErrorMessage([&] { LoadMesh(dir.File("c_vert.csv")); });
  EXPECT_NE(message.find("needs its facet table"), std::string::npos) << message;

  WriteFile(dir.File("d_vert.csv"), "0,0,0\n1,0,0\n0,1,0\n");
  WriteFile(dir.File("d_facet.csv"), "1,2.5,3\n");
  message = InputErrorMessage([&] { LoadMesh(dir.File("d_vert.csv")); });
  EXPECT_NE(message.find("line 1: vertex index is not an integer"), std::string::npos) << message;
}

// ---- published sizes of the real models (SOURCES.md) -------------------------------------

// SOURCES.md prints extents to 3–4 significant digits: the tolerance is 0.1 % or half a unit
// of the last printed digit, whichever is larger.
void ExpectExtent(const TriangleMesh& mesh, const Eigen::Vector3d& published, double last_digit) {
  const Eigen::Vector3d extent = Extent(mesh);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(extent[k], published[k], std::max(1e-3 * published[k], 0.5 * last_digit))
        << "axis " << k;
  }
}

// Gaskell's 64q models keep the ICQ vertex order in their OBJ exports: the vertex list written
// back as an ICQ file is the ICQ model itself.
std::string IcqFromObjVertices(const std::string& obj_path, int q) {
  std::ifstream in(obj_path);
  std::ostringstream out;
  out << q << "\n";
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) out << line.substr(2) << "\n";
  }
  return out.str();
}

TEST(PublishedShapes, ErosAsIcq) {
  const std::string obj = SharedFile("eros/eros_64.obj");
  if (!fs::exists(obj)) GTEST_SKIP() << obj << " not found (shared data absent)";
  TempDir dir;
  const std::string icq = dir.File("eros_64.icq");
  WriteFile(icq, IcqFromObjVertices(obj, 64));
  const LoadedMesh loaded = LoadMesh(icq);
  EXPECT_EQ(loaded.mesh.NumFaces(), 49152u);
  EXPECT_EQ(loaded.mesh.NumVertices(), 6u * 64 * 64 + 2);
  EXPECT_TRUE(IsClosedAndOriented(loaded.mesh));
  EXPECT_NEAR(SignedVolume(loaded.mesh), 2506.0, 1e-3 * 2506.0);  // km³
  ExpectExtent(loaded.mesh, {32.66, 16.88, 11.96}, 0.01);
  // The same surface as the OBJ's own faces, up to the choice of each quad's diagonal.
  EXPECT_NEAR(SignedVolume(loaded.mesh), SignedVolume(LoadMesh(obj).mesh), 1e-4 * 2506.0);
}

TEST(PublishedShapes, BennuPly) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("bennu/bennu-osiris2019.ply");
  if (!loaded)
    GTEST_SKIP() << SharedFile("bennu/bennu-osiris2019.ply") << " not found (shared data absent)";
  ExpectExtent(loaded->mesh, {0.563, 0.536, 0.498}, 0.001);
  const double volume = SignedVolume(loaded->mesh);
  EXPECT_NEAR(volume, 4.0 / 3.0 * std::numbers::pi * std::pow(0.2449, 3), 1e-3 * volume);
}

TEST(PublishedShapes, Comet67pPly) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("67p/67p-spc.ply");
  if (!loaded) GTEST_SKIP() << SharedFile("67p/67p-spc.ply") << " not found (shared data absent)";
  EXPECT_NEAR(SignedVolume(loaded->mesh), 18.75, 1e-3 * 18.75);
  ExpectExtent(loaded->mesh, {5.04, 3.70, 3.27}, 0.01);
}

TEST(PublishedShapes, VestaPly) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("vesta/vesta-dawn-hamo.ply");
  if (!loaded)
    GTEST_SKIP() << SharedFile("vesta/vesta-dawn-hamo.ply") << " not found (shared data absent)";
  ExpectExtent(loaded->mesh, {576, 556, 467}, 1.0);
  EXPECT_NEAR(std::cbrt(SignedVolume(loaded->mesh) * 3.0 / (4.0 * std::numbers::pi)), 261.6, 0.05);
}

TEST(PublishedShapes, DidymosVertexFacetTables) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("didymos/Didymos_A_vert_met.csv");
  if (!loaded)
    GTEST_SKIP() << SharedFile("didymos/Didymos_A_vert_met.csv")
                 << " not found (shared data absent)";
  EXPECT_EQ(loaded->mesh.NumVertices(), 1000u);
  EXPECT_EQ(loaded->mesh.NumFaces(), 1996u);
  EXPECT_TRUE(IsClosedAndOriented(loaded->mesh));
  ExpectExtent(loaded->mesh, {832, 838, 786}, 1.0);  // metres
  const double diameter_m =
      2.0 * std::cbrt(SignedVolume(loaded->mesh) * 3.0 / (4.0 * std::numbers::pi));
  EXPECT_NEAR(diameter_m, 780.0, 0.5);
}

}  // namespace
}  // namespace celestim
