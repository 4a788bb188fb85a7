// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/procedural_body.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kUnitSphereVolume = 4.0 / 3.0 * std::numbers::pi;

// Volume enclosed by a closed mesh (divergence theorem: sum of origin-apex tetrahedra).
double SignedVolume(const TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices_m[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[f[2]].cast<double>();
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

struct EdgeCheck {
  std::size_t num_edges = 0;
  bool every_edge_in_two_faces = true;
  bool consistently_oriented = true;  // each edge used once in each direction
};

EdgeCheck CheckEdges(const TriangleMesh& mesh) {
  std::vector<std::pair<int, int>> directed;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) directed.emplace_back(f[k], f[(k + 1) % 3]);
  }
  std::vector<std::pair<int, int>> undirected;
  for (const auto& [a, b] : directed) undirected.emplace_back(std::min(a, b), std::max(a, b));
  std::sort(undirected.begin(), undirected.end());
  std::sort(directed.begin(), directed.end());

  EdgeCheck check;
  for (std::size_t i = 0; i < undirected.size();) {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j] == undirected[i]) ++j;
    if (j - i != 2) check.every_edge_in_two_faces = false;
    ++check.num_edges;
    i = j;
  }
  check.consistently_oriented =
      std::adjacent_find(directed.begin(), directed.end()) == directed.end();
  return check;
}

void ExpectClosedOrientedManifold(const TriangleMesh& mesh) {
  const EdgeCheck edges = CheckEdges(mesh);
  EXPECT_TRUE(edges.every_edge_in_two_faces);
  EXPECT_TRUE(edges.consistently_oriented);
  const auto euler = static_cast<long long>(mesh.NumVertices()) -
                     static_cast<long long>(edges.num_edges) +
                     static_cast<long long>(mesh.NumFaces());
  EXPECT_EQ(euler, 2);
}

std::string InputErrorMessage(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// A plain sphere: no noise, no craters, no flattening.
ProceduralAsteroidOptions SmoothSphereOptions() {
  ProceduralAsteroidOptions options;
  options.frequency = 24;
  options.mean_radius_m = 100.0;
  options.axis_ratio_b = 1.0;
  options.axis_ratio_c = 1.0;
  options.noise_amplitude = 0.0;
  options.num_craters = 0;
  return options;
}

// ---------------------------------------------------------------------------------------------
// Geodesic sphere

TEST(GeodesicSphere, HasTwentyFrequencySquaredFaces) {
  for (const int f : {1, 2, 3, 7, 16}) {
    SCOPED_TRACE(f);
    const TriangleMesh mesh = MakeGeodesicSphere(f);
    EXPECT_EQ(mesh.NumFaces(), 20u * f * f);
    EXPECT_EQ(mesh.NumVertices(), 10u * f * f + 2);  // Euler: V = E - F + 2 with E = 3F/2
  }
}

TEST(GeodesicSphere, IsAClosedOrientedManifold) {
  for (const int f : {1, 2, 5, 32}) {
    SCOPED_TRACE(f);
    ExpectClosedOrientedManifold(MakeGeodesicSphere(f));
  }
}

TEST(GeodesicSphere, VerticesLieOnTheSphere) {
  for (const double radius : {1.0, 3.5}) {
    const TriangleMesh mesh = MakeGeodesicSphere(20, radius);
    for (const Eigen::Vector3f& v : mesh.vertices_m) {
      ASSERT_NEAR(v.cast<double>().norm() / radius, 1.0, 1e-6);
    }
  }
}

TEST(GeodesicSphere, FrequencyOneIsTheIcosahedron) {
  // Regular icosahedron inscribed in the unit sphere: edge a = 4 / sqrt(10 + 2 sqrt 5),
  // volume 5 (3 + sqrt 5) a^3 / 12.
  const double a = 4.0 / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  const double volume = 5.0 * (3.0 + std::sqrt(5.0)) * a * a * a / 12.0;
  const TriangleMesh mesh = MakeGeodesicSphere(1);
  EXPECT_NEAR(SignedVolume(mesh), volume, 1e-6);
  for (const Eigen::Vector3i& f : mesh.faces) {
    EXPECT_NEAR((mesh.vertices_m[f[1]] - mesh.vertices_m[f[0]]).norm(), a, 1e-6);
  }
}

TEST(GeodesicSphere, VolumeApproachesTheBallFromBelow) {
  double previous = 0.0;
  for (const int f : {1, 2, 4, 8, 16, 64}) {
    SCOPED_TRACE(f);
    const double volume = SignedVolume(MakeGeodesicSphere(f));
    EXPECT_GT(volume, previous);
    EXPECT_LT(volume, kUnitSphereVolume);  // an inscribed polyhedron
    previous = volume;
  }
  EXPECT_NEAR(previous, kUnitSphereVolume, 1e-3 * kUnitSphereVolume);
}

TEST(GeodesicSphere, VolumeScalesWithTheRadiusCubed) {
  EXPECT_NEAR(
      SignedVolume(MakeGeodesicSphere(8, 2.0)), 8.0 * SignedVolume(MakeGeodesicSphere(8)), 1e-5);
}

TEST(GeodesicSphere, FaceNormalsPointOutwards) {
  const TriangleMesh mesh = MakeGeodesicSphere(12);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices_m[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[f[2]].cast<double>();
    ASSERT_GT((b - a).cross(c - a).dot(a + b + c), 0.0);
  }
}

TEST(GeodesicSphere, FacesAreNearlyUniform) {
  // Projecting the subdivided icosahedron stretches faces near its corners less than 2x.
  const TriangleMesh mesh = MakeGeodesicSphere(16);
  double smallest = std::numeric_limits<double>::infinity();
  double largest = 0.0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices_m[f[0]];
    const double area = 0.5 * (mesh.vertices_m[f[1]] - a).cross(mesh.vertices_m[f[2]] - a).norm();
    smallest = std::min(smallest, area);
    largest = std::max(largest, area);
  }
  EXPECT_LT(largest / smallest, 2.0);
}

TEST(GeodesicSphere, RejectsBadArguments) {
  EXPECT_EQ(InputErrorMessage([] { MakeGeodesicSphere(0); }),
            "geodesic sphere: frequency must be in [1, 2000] (value: 0)");
  EXPECT_NE(InputErrorMessage([] { MakeGeodesicSphere(4, -1.0); }).find("radius"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Procedural asteroid

TEST(ProceduralAsteroid, DefaultOptionsGiveTwoHundredThousandFaces) {
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = MakeProceduralAsteroid(ProceduralAsteroidOptions());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::testing::Test::RecordProperty("generation_ms", std::to_string(1000 * seconds));
  EXPECT_EQ(mesh.NumFaces(), 200000u);
  EXPECT_EQ(mesh.NumVertices(), 100002u);
  ExpectClosedOrientedManifold(mesh);
  TriangleMesh cleaned = mesh;
  EXPECT_EQ(CheckAndCleanMesh(cleaned, "asteroid").degenerate_faces_dropped, 0u);
}

TEST(ProceduralAsteroid, RadiiStayNearTheEllipsoid) {
  const ProceduralAsteroidOptions options;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    const Eigen::Vector3d d = v.cast<double>().normalized();
    const double y = d.y() / options.axis_ratio_b;
    const double z = d.z() / options.axis_ratio_c;
    const double ellipsoid = options.mean_radius_m / std::sqrt(d.x() * d.x() + y * y + z * z);
    const double ratio = v.cast<double>().norm() / ellipsoid;
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
  }
  // Noise +-6% of the radius; the deepest crater (radius 0.35, depth 0.2 x radius) 7%.
  EXPECT_GT(lowest, 0.80);
  EXPECT_LT(lowest, 0.97);  // there are craters and noise at all
  EXPECT_LT(highest, 1.12);
  EXPECT_GT(highest, 1.02);
  EXPECT_LE(mesh.BoundingRadius(), 1.12 * options.mean_radius_m);
}

TEST(ProceduralAsteroid, VolumeIsCloseToTheEllipsoid) {
  const ProceduralAsteroidOptions options;
  const double ellipsoid = kUnitSphereVolume * std::pow(options.mean_radius_m, 3) *
                           options.axis_ratio_b * options.axis_ratio_c;
  const double volume = SignedVolume(MakeProceduralAsteroid(options));
  EXPECT_GT(volume, 0.0);
  EXPECT_NEAR(volume / ellipsoid, 1.0, 0.1);
}

TEST(ProceduralAsteroid, CentreOfVolumeIsNearTheOrigin) {
  const ProceduralAsteroidOptions options;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double six_volume = 0.0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices_m[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[f[2]].cast<double>();
    const double six_tetra = a.dot(b.cross(c));
    six_volume += six_tetra;
    moment += six_tetra * (a + b + c) / 4.0;
  }
  EXPECT_LT((moment / six_volume).norm(), 0.05 * options.mean_radius_m);
}

TEST(ProceduralAsteroid, SameSeedGivesTheSameMesh) {
  ProceduralAsteroidOptions options;
  options.frequency = 40;
  options.seed = 12345;
  const TriangleMesh first = MakeProceduralAsteroid(options);
  const TriangleMesh second = MakeProceduralAsteroid(options);
  EXPECT_EQ(first.vertices_m, second.vertices_m);
  EXPECT_EQ(first.faces, second.faces);
}

TEST(ProceduralAsteroid, DifferentSeedsGiveDifferentMeshes) {
  ProceduralAsteroidOptions options;
  options.frequency = 40;
  const TriangleMesh first = MakeProceduralAsteroid(options);
  options.seed = 2;
  const TriangleMesh second = MakeProceduralAsteroid(options);
  ASSERT_EQ(first.NumVertices(), second.NumVertices());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < first.NumVertices(); ++i) {
    differing += (first.vertices_m[i] - second.vertices_m[i]).norm() > 1e-3f;
  }
  EXPECT_GT(differing, first.NumVertices() * 9 / 10);
  EXPECT_EQ(first.faces, second.faces);  // the topology is the geodesic sphere's
}

TEST(ProceduralAsteroid, WithoutReliefIsTheEllipsoid) {
  ProceduralAsteroidOptions options = SmoothSphereOptions();
  options.axis_ratio_b = 0.8;
  options.axis_ratio_c = 0.5;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  const double a = options.mean_radius_m, b = a * 0.8, c = a * 0.5;
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    const double x = v.x() / a, y = v.y() / b, z = v.z() / c;
    ASSERT_NEAR(x * x + y * y + z * z, 1.0, 1e-5);
  }
  ExpectClosedOrientedManifold(mesh);
}

TEST(ProceduralAsteroid, WithoutReliefOrFlatteningIsTheGeodesicSphere) {
  const ProceduralAsteroidOptions options = SmoothSphereOptions();
  const TriangleMesh asteroid = MakeProceduralAsteroid(options);
  const TriangleMesh sphere = MakeGeodesicSphere(options.frequency, options.mean_radius_m);
  ASSERT_EQ(asteroid.NumVertices(), sphere.NumVertices());
  EXPECT_EQ(asteroid.faces, sphere.faces);
  for (std::size_t i = 0; i < sphere.NumVertices(); ++i) {
    ASSERT_LT((asteroid.vertices_m[i] - sphere.vertices_m[i]).norm(), 1e-4f);
  }
}

TEST(ProceduralAsteroid, NoiseAloneStaysWithinItsAmplitude) {
  ProceduralAsteroidOptions options = SmoothSphereOptions();
  options.noise_amplitude = 0.1;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    const double ratio = v.cast<double>().norm() / options.mean_radius_m;
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
  }
  // The scaled noise peaks near +-1 (within +-1.3 over 60 seeds), so the radius near +-10%.
  EXPECT_GT(lowest, 0.85);
  EXPECT_LT(highest, 1.15);
  EXPECT_LT(lowest, 0.95);
  EXPECT_GT(highest, 1.05);
}

TEST(ProceduralAsteroid, OneCraterHasTheRequestedDepthRimAndReach) {
  ProceduralAsteroidOptions options = SmoothSphereOptions();
  options.frequency = 80;
  options.num_craters = 1;
  options.min_crater_radius = 0.3;
  options.max_crater_radius = 0.3;
  options.crater_depth = 0.2;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = 0.0;
  std::size_t moved = 0;
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    const double ratio = v.cast<double>().norm() / options.mean_radius_m;
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
    moved += std::abs(ratio - 1.0) > 1e-6;
  }
  const double depth = 0.2 * 0.3;
  EXPECT_NEAR(lowest, 1.0 - depth, 0.002);          // floor
  EXPECT_NEAR(highest, 1.0 + 0.25 * depth, 0.002);  // rim crest
  // The crater reaches 1.5 radii (rim included): a cap of (1 - cos 0.45) / 2 of the sphere.
  const double cap = (1.0 - std::cos(0.45)) / 2.0;
  EXPECT_NEAR(static_cast<double>(moved) / mesh.NumVertices(), cap, 0.1 * cap);
}

TEST(ProceduralAsteroid, CratersStayInsideTheirRadiusRange) {
  // With every crater the same small size, nothing lies deeper than one crater's depth, even
  // where they overlap (a younger crater replaces the older relief near its centre).
  ProceduralAsteroidOptions options = SmoothSphereOptions();
  options.frequency = 60;
  options.num_craters = 400;
  options.min_crater_radius = 0.1;
  options.max_crater_radius = 0.1;
  const TriangleMesh mesh = MakeProceduralAsteroid(options);
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    lowest = std::min(lowest, v.cast<double>().norm() / options.mean_radius_m);
  }
  const double depth = options.crater_depth * 0.1;
  EXPECT_GT(lowest, 1.0 - 1.3 * depth);
  EXPECT_LT(lowest, 1.0 - 0.8 * depth);
}

TEST(ProceduralAsteroid, CheckNamesTheBadField) {
  struct Case {
    const char* field;
    std::function<void(ProceduralAsteroidOptions&)> spoil;
  };
  const Case cases[] = {
      {"mean_radius_m", [](auto& o) { o.mean_radius_m = -1.0; }},
      {"mean_radius_m", [](auto& o) { o.mean_radius_m = std::nan(""); }},
      {"frequency", [](auto& o) { o.frequency = 2001; }},
      {"axis_ratio_b", [](auto& o) { o.axis_ratio_b = 0.0; }},
      {"axis_ratio_c", [](auto& o) { o.axis_ratio_c = 1.5; }},
      {"noise_amplitude", [](auto& o) { o.noise_amplitude = -0.01; }},
      {"noise_octaves", [](auto& o) { o.noise_octaves = 0; }},
      {"num_craters", [](auto& o) { o.num_craters = -1; }},
      {"max_crater_radius", [](auto& o) { o.max_crater_radius = 2.0; }},
      {"min_crater_radius", [](auto& o) { o.min_crater_radius = 0.5; }},
      {"min_crater_radius", [](auto& o) { o.min_crater_radius = 0.0; }},
      {"crater_depth", [](auto& o) { o.crater_depth = 1.5; }},
  };
  EXPECT_NO_THROW(ProceduralAsteroidOptions().Check());
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    ProceduralAsteroidOptions options;
    c.spoil(options);
    const std::string message = InputErrorMessage([&] { options.Check(); });
    EXPECT_EQ(message.rfind(std::string("procedural asteroid: ") + c.field + " must be in ", 0), 0u)
        << message;
    EXPECT_NE(InputErrorMessage([&] { MakeProceduralAsteroid(options); }), "");
  }
}

TEST(ProceduralAsteroid, CheckMessageGivesTheRangeAndValue) {
  ProceduralAsteroidOptions options;
  options.frequency = 0;
  EXPECT_EQ(InputErrorMessage([&] { options.Check(); }),
            "procedural asteroid: frequency must be in [1, 2000] (value: 0)");
  options = ProceduralAsteroidOptions();
  options.crater_depth = 1.25;
  EXPECT_EQ(InputErrorMessage([&] { options.Check(); }),
            "procedural asteroid: crater_depth must be in [0, 1] (value: 1.25)");
}

}  // namespace
}  // namespace celestim
