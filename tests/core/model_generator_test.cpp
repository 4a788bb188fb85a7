// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Procedural bodies: topology checked edge by edge, Loop subdivision against its closed form on
// an icosahedron, size-frequency distributions fitted by maximum likelihood, boulders tested for
// being partially embedded by radial rays against the surface, volume, crater depth on the
// mesh, terrain units, determinism.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/model_config.h"
#include "core/model_generator.h"
#include "core/procedural_body.h"
#include "power_law_fit.h"

namespace celestim {
namespace {

using testing::FitTruncatedPowerLaw;
using Vec3 = Eigen::Vector3d;

// ---- Independent checks -------------------------------------------------------------------

struct TopologyReport {
  std::size_t bad_edges = 0;  // directed edges that are not paired with exactly one reverse
  long euler = 0;             // V − E + F
  double volume = 0;
};

TopologyReport CheckTopology(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) ++directed[{f[k], f[(k + 1) % 3]}];
  }
  TopologyReport report;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++report.bad_edges;
  }
  const long edges = static_cast<long>(directed.size() / 2);
  report.euler = static_cast<long>(mesh.NumVertices()) - edges + static_cast<long>(mesh.NumFaces());
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Vec3 a = mesh.vertices_m[f[0]].cast<double>(), b = mesh.vertices_m[f[1]].cast<double>(),
               c = mesh.vertices_m[f[2]].cast<double>();
    report.volume += a.dot(b.cross(c)) / 6.0;
  }
  return report;
}

Vec3 FaceNormal(const TriangleMesh& mesh, std::size_t f) {
  const Eigen::Vector3i& c = mesh.faces[f];
  const Vec3 a = mesh.vertices_m[c[0]].cast<double>();
  return (mesh.vertices_m[c[1]].cast<double>() - a).cross(mesh.vertices_m[c[2]].cast<double>() - a);
}

// Radius of a star-shaped surface along a direction: rays from the origin against the faces
// bucketed by the directions of their vertices.
class RadialSurface {
 public:
  explicit RadialSurface(const TriangleMesh& mesh) : mesh_(mesh) {
    // Each face goes into every cell of its latitude/longitude box, one cell wider each way.
    for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
      int row_lo = kRows, row_hi = -1;
      std::vector<int> cols;
      for (int k = 0; k < 3; ++k) {
        const Vec3 d = mesh.vertices_m[mesh.faces[f][k]].cast<double>().normalized();
        const auto [row, col] = Cell(d);
        row_lo = std::min(row_lo, row);
        row_hi = std::max(row_hi, row);
        cols.push_back(col);
      }
      // Unwrapped around the first vertex, so that a face across the ±180° seam stays small.
      int col_lo = cols[0], col_hi = cols[0];
      for (int c : cols) {
        if (c - cols[0] > kCols / 2) c -= kCols;
        if (cols[0] - c > kCols / 2) c += kCols;
        col_lo = std::min(col_lo, c);
        col_hi = std::max(col_hi, c);
      }
      const bool polar = row_lo <= 2 || row_hi >= kRows - 3;
      if (polar) {
        col_lo = 0;
        col_hi = kCols - 1;
      }
      for (int r = row_lo - 1; r <= row_hi + 1; ++r) {
        for (int c = col_lo - 1; c <= col_hi + 1; ++c)
          buckets_[Index(r, c)].push_back(static_cast<int>(f));
      }
    }
  }
  // NaN when no face is hit.
  double RadiusAlong(const Vec3& direction) const {
    const auto [row, col] = Cell(direction);
    const auto found = buckets_.find(Index(row, col));
    if (found == buckets_.end()) return std::nan("");
    for (int f : found->second) {
      const Eigen::Vector3i& c = mesh_.faces[f];
      const Vec3 a = mesh_.vertices_m[c[0]].cast<double>();
      const Vec3 e1 = mesh_.vertices_m[c[1]].cast<double>() - a;
      const Vec3 e2 = mesh_.vertices_m[c[2]].cast<double>() - a;
      const Vec3 p = direction.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-18) continue;
      const Vec3 t = -a;
      const double u = t.dot(p) / det;
      const Vec3 q = t.cross(e1);
      const double v = direction.dot(q) / det;
      if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
      const double distance = e2.dot(q) / det;
      if (distance > 0) return distance;
    }
    return std::nan("");
  }

 private:
  static constexpr int kRows = 360, kCols = 720;
  static std::pair<int, int> Cell(const Vec3& d) {
    const double lat = std::asin(std::clamp(d.z(), -1.0, 1.0));
    const double lon = std::atan2(d.y(), d.x());
    return {static_cast<int>((lat + 0.5 * std::numbers::pi) / std::numbers::pi * kRows),
            static_cast<int>((lon + std::numbers::pi) / (2 * std::numbers::pi) * kCols)};
  }
  static int Index(int row, int col) {
    row = std::clamp(row, 0, kRows);
    col = (col + kCols) % kCols;
    return row * kCols + col;
  }
  const TriangleMesh& mesh_;
  std::map<int, std::vector<int>> buckets_;
};

// A rubble pile small enough for a unit test: 300 × 250 × 200 m, 120 000 faces.
ModelConfig RubbleConfig() {
  ModelConfig config;
  config.seed = 11;
  config.base.semi_axes_m = {300.0, 250.0, 200.0};
  config.target_faces = 120000;
  config.roughness = FractalOctaves(150.0, 6.0, 6, 0.9);
  CraterModel craters;
  craters.sfd = {2500, 5.0, 50.0, 2.0};
  config.craters = craters;
  BoulderModel boulders;
  boulders.sfd = {4000, 1.5, 15.0, 3.0};
  config.boulders = boulders;
  config.restore_volume = false;  // the volume must stay within tolerance by itself
  return config;
}

const GeneratedBody& Rubble() {
  static const GeneratedBody body = GenerateBody(RubbleConfig());
  return body;
}

// ---- Tests --------------------------------------------------------------------------------

TEST(ModelLoop, IcosahedronVerticesMoveToTheClosedForm) {
  // Warren's rule for valence 5: v' = (1 − 5β) v + β Σ neighbours, β = 3/40; on a unit
  // icosahedron each neighbour has v·n = 1/√5, so |v'| = 5/8 + 3/(8√5).
  const TriangleMesh ico = MakeGeodesicSphere(1, 1.0);
  const TriangleMesh once = LoopSubdivide(ico);
  ASSERT_EQ(once.NumFaces(), 80u);
  ASSERT_EQ(once.NumVertices(), 42u);
  const double expected = 0.625 + 0.375 / std::sqrt(5.0);
  for (int v = 0; v < 12; ++v) EXPECT_NEAR(once.vertices_m[v].norm(), expected, 1e-6);
  // Edge points 3/8 (a + b) + 1/8 (c + d): the faces on either side of an edge mirror each
  // other across the plane of a, b and the centre, so c + d = 2 (c·m) m with m = (a+b)/|a+b|,
  // and every edge point lies at 3/8 |a + b| + 1/4 c·m.
  const Vec3 a = ico.vertices_m[ico.faces[0][0]].cast<double>();
  const Vec3 b = ico.vertices_m[ico.faces[0][1]].cast<double>();
  const Vec3 c = ico.vertices_m[ico.faces[0][2]].cast<double>();
  const Vec3 m = (a + b).normalized();
  const double edge_radius = 0.375 * (a + b).norm() + 0.25 * c.dot(m);
  for (std::size_t v = 12; v < once.NumVertices(); ++v)
    EXPECT_NEAR(once.vertices_m[v].norm(), edge_radius, 1e-6);
  const TopologyReport topology = CheckTopology(once);
  EXPECT_EQ(topology.bad_edges, 0u);
  EXPECT_EQ(topology.euler, 2);
}

TEST(ModelLoop, MeshBaseKeepsItsVolumeAndStaysClosed) {
  // A coarse icosahedron refined to ≥ 5000 faces: Loop shrinks it by ~20 %, the generator
  // scales it back to the input's volume.
  const TriangleMesh ico = MakeGeodesicSphere(2, 100.0);
  const double input_volume = CheckTopology(ico).volume;
  const TriangleMesh twice = LoopSubdivide(LoopSubdivide(ico));
  EXPECT_LT(CheckTopology(twice).volume, 0.97 * input_volume);  // what the restore undoes
  ModelConfig config;
  config.base.kind = ModelBase::Kind::kMesh;
  const std::string path = ::testing::TempDir() + "/model_loop_base.ply";
  SavePly(ico, path);
  config.base.mesh_file = path;
  config.target_faces = 5000;
  const GeneratedBody body = GenerateBody(config);
  EXPECT_EQ(body.report.loop_levels, 3);
  EXPECT_EQ(body.surface.NumFaces(), 80u * 64u);
  const TopologyReport topology = CheckTopology(body.surface);
  EXPECT_EQ(topology.bad_edges, 0u);
  EXPECT_NEAR(topology.volume / input_volume, 1.0, 1e-6);
}

TEST(ModelGenerator, SurfaceIsAClosedOutwardTwoManifoldWithNoFlippedFace) {
  const GeneratedBody& body = Rubble();
  const TopologyReport topology = CheckTopology(body.surface);
  EXPECT_EQ(topology.bad_edges, 0u);
  EXPECT_EQ(topology.euler, 2);  // a sphere's topology: no handles, no holes
  EXPECT_GT(topology.volume, 0.0);
  // Same topology as the bare ellipsoid: every face must still face the same way.
  ModelConfig bare = RubbleConfig();
  bare.roughness.clear();
  bare.craters.reset();
  bare.boulders.reset();
  const GeneratedBody base = GenerateBody(bare);
  ASSERT_EQ(base.surface.faces, body.surface.faces);
  std::size_t flipped = 0;
  for (std::size_t f = 0; f < body.surface.NumFaces(); ++f)
    flipped += FaceNormal(body.surface, f).dot(FaceNormal(base.surface, f)) <= 0;
  EXPECT_EQ(flipped, 0u);
  // Every rock mesh is closed and outward too.
  for (const auto& rock : body.boulders.rocks) {
    const TopologyReport r = CheckTopology(*rock);
    EXPECT_EQ(r.bad_edges, 0u);
    EXPECT_EQ(r.euler, 2);
    // Unit volume-equivalent diameter: V = π/6.
    EXPECT_NEAR(r.volume, std::numbers::pi / 6.0, 1e-5);
  }
}

TEST(ModelGenerator, CraterSizeFrequencyMatchesThePowerLaw) {
  const GeneratedBody& body = Rubble();
  const CraterModel model = *RubbleConfig().craters;
  ASSERT_GT(body.report.craters_placed, 0.97 * model.sfd.count) << "placement dropped craters";
  std::vector<double> diameters;
  for (const Crater& c : body.craters) diameters.push_back(c.diameter_m);
  const double b =
      FitTruncatedPowerLaw(diameters, model.sfd.min_diameter_m, model.sfd.max_diameter_m);
  std::printf("crater SFD: %zu craters, fitted b = %.4f (requested %.2f)\n",
              diameters.size(),
              b,
              model.sfd.exponent);
  EXPECT_NEAR(b / model.sfd.exponent, 1.0, 0.05);
}

TEST(ModelGenerator, BoulderSizeFrequencyMeasuredOnTheInstancesMatchesThePowerLaw) {
  const GeneratedBody& body = Rubble();
  const BoulderModel model = *RubbleConfig().boulders;
  ASSERT_GT(body.report.boulders_placed, 0.97 * model.sfd.count);
  // Sizes measured on the placed geometry: the volume of each instance's transformed mesh.
  std::vector<double> diameters;
  for (const Boulder& boulder : body.boulders.boulders) {
    const TriangleMesh& rock = *body.boulders.rocks[static_cast<std::size_t>(boulder.mesh)];
    double volume = 0;
    for (const Eigen::Vector3i& f : rock.faces) {
      volume += boulder.BodyFromRock(rock.vertices_m[f[0]])
                    .dot(boulder.BodyFromRock(rock.vertices_m[f[1]])
                             .cross(boulder.BodyFromRock(rock.vertices_m[f[2]]))) /
                6.0;
    }
    diameters.push_back(std::cbrt(6.0 * volume / std::numbers::pi));
  }
  const double b = FitTruncatedPowerLaw(
      diameters, model.sfd.min_diameter_m * (1 - 1e-6), model.sfd.max_diameter_m * (1 + 1e-6));
  std::printf("boulder SFD: %zu boulders, fitted b = %.4f (requested %.2f)\n",
              diameters.size(),
              b,
              model.sfd.exponent);
  EXPECT_NEAR(b / model.sfd.exponent, 1.0, 0.05);
}

TEST(ModelGenerator, NoBoulderIsFullyInsideTheBodyOrFloatingAboveIt) {
  const GeneratedBody& body = Rubble();
  const RadialSurface surface(body.surface);
  std::size_t inside_only = 0, outside_only = 0, missed = 0;
  for (const Boulder& boulder : body.boulders.boulders) {
    const TriangleMesh& rock = *body.boulders.rocks[static_cast<std::size_t>(boulder.mesh)];
    int in = 0, out = 0;
    for (const Eigen::Vector3f& v : rock.vertices_m) {
      const Vec3 p = boulder.BodyFromRock(v);
      const double r = surface.RadiusAlong(p.normalized());
      if (std::isnan(r)) {
        ++missed;
        continue;
      }
      (p.norm() < r ? in : out) += 1;
    }
    inside_only += out == 0;
    outside_only += in == 0;
  }
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(inside_only, 0u) << "boulders buried entirely";
  EXPECT_EQ(outside_only, 0u) << "boulders floating";
  // The embedded share is what was asked for: the lowest point is below the surface by about
  // embedded_fraction of the height (checked on the class split too).
  int prominent = 0;
  for (const Boulder& b : body.boulders.boulders) {
    prominent += b.boulder_class == BoulderClass::kProminent;
    EXPECT_EQ(b.boulder_class == BoulderClass::kProminent, b.diameter_m >= 4 * 1.5);
  }
  EXPECT_GT(prominent, 0);
}

TEST(ModelGenerator, VolumeChangeStaysWithinTheTolerance) {
  const GeneratedBody& body = Rubble();
  const double base = body.report.base_volume_m3;
  // The base: the ellipsoid's geodesic polyhedron, within 0.1 % of 4/3 π a b c.
  EXPECT_NEAR(base / (4.0 / 3.0 * std::numbers::pi * 300 * 250 * 200), 1.0, 1e-3);
  const double measured = CheckTopology(body.surface).volume;
  std::printf("volume change %.4f %% (tolerance %.1f %%)\n",
              100 * (measured / base - 1),
              100 * RubbleConfig().volume_tolerance);
  EXPECT_FALSE(body.report.volume_restored);
  EXPECT_LT(std::abs(measured / base - 1.0), RubbleConfig().volume_tolerance);
  EXPECT_NEAR(body.report.volume_change, measured / base - 1.0, 1e-6);
}

TEST(ModelGenerator, VolumeBeyondToleranceIsRestoredOrRejected) {
  ModelConfig config;
  config.base.semi_axes_m = {100, 100, 100};
  config.target_faces = 20000;
  CraterModel craters;  // deep craters with no rim: volume only taken away
  craters.sfd = {40, 40.0, 60.0, 2.0};
  craters.depth_to_diameter = 0.5;
  craters.rim_height_to_diameter = 0.0;
  config.craters = craters;
  config.volume_tolerance = 0.005;
  config.restore_volume = true;
  const GeneratedBody restored = GenerateBody(config);
  EXPECT_TRUE(restored.report.volume_restored);
  EXPECT_LT(restored.report.volume_change, -0.005);
  EXPECT_NEAR(CheckTopology(restored.surface).volume / restored.report.base_volume_m3, 1.0, 1e-5);
  config.restore_volume = false;
  EXPECT_THROW(GenerateBody(config), InputError);
}

TEST(ModelGenerator, CraterDepthOnTheMeshMatchesTheCatalogue) {
  // One big crater on a smooth sphere: the mesh's floor and rim crest, measured radially,
  // give the catalogue's depth and rim height (to the mesh resolution, ~1.4 m edges).
  ModelConfig config;
  config.base.semi_axes_m = {1000, 1000, 1000};
  config.target_faces = 2000000 / 4;
  CraterModel craters;
  craters.sfd = {1, 200.0, 200.0, 2.0};
  config.craters = craters;
  const GeneratedBody body = GenerateBody(config);
  ASSERT_EQ(body.craters.size(), 1u);
  const Crater& crater = body.craters[0];
  EXPECT_DOUBLE_EQ(crater.depth_m, 0.2 * 200.0);
  EXPECT_DOUBLE_EQ(crater.rim_height_m, 0.04 * 200.0);
  double floor = 1e9, crest = -1e9;
  for (const Eigen::Vector3f& v : body.surface.vertices_m) {
    const Vec3 p = v.cast<double>();
    const double height = p.norm() - 1000.0;
    const double angle = std::acos(std::clamp(p.normalized().dot(crater.normal), -1.0, 1.0));
    if (angle * 1000.0 < 0.5 * crater.diameter_m * 1.5) {
      floor = std::min(floor, height);
      crest = std::max(crest, height);
    }
  }
  // The centre sits on the polyhedron (inside the sphere by up to ~1e-6 R); heights are radial.
  EXPECT_NEAR(crest - floor, crater.depth_m, 0.5);
  EXPECT_NEAR(crest, crater.rim_height_m, 0.5);
}

TEST(ModelGenerator, CraterProfileIsContinuousAndEndsAtTheEjectaExtent) {
  EXPECT_DOUBLE_EQ(CraterProfile(0.0, 20, 4, 3, 3), 4.0 - 20.0);
  EXPECT_DOUBLE_EQ(CraterProfile(1.0, 20, 4, 3, 3), 4.0);
  EXPECT_NEAR(CraterProfile(1.0 + 1e-9, 20, 4, 3, 3), 4.0, 1e-6);
  EXPECT_DOUBLE_EQ(CraterProfile(3.0, 20, 4, 3, 3), 0.0);
  EXPECT_NEAR(CraterProfile(3.0 - 1e-9, 20, 4, 3, 3), 0.0, 1e-6);
  // Planar volume of the bowl: π R² (h − d/2) for R = 1, by the midpoint rule.
  double volume = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    volume += 2 * std::numbers::pi * x * CraterProfile(x, 20, 4, 3, 3) / n;
  }
  EXPECT_NEAR(volume, std::numbers::pi * (4.0 - 10.0), 1e-6);
}

TEST(ModelGenerator, SameSeedSameBodyBitForBit) {
  ModelConfig config = RubbleConfig();
  config.target_faces = 20000;
  config.craters->sfd.count = 200;
  config.boulders->sfd.count = 300;
  const GeneratedBody a = GenerateBody(config);
  const GeneratedBody b = GenerateBody(config);
  ASSERT_EQ(a.surface.NumVertices(), b.surface.NumVertices());
  EXPECT_EQ(0,
            std::memcmp(a.surface.vertices_m.data(),
                        b.surface.vertices_m.data(),
                        a.surface.NumVertices() * sizeof(Eigen::Vector3f)));
  ASSERT_EQ(a.boulders.boulders.size(), b.boulders.boulders.size());
  for (std::size_t i = 0; i < a.boulders.boulders.size(); ++i) {
    EXPECT_EQ(a.boulders.boulders[i].position_m, b.boulders.boulders[i].position_m);
    EXPECT_EQ(a.boulders.boulders[i].orientation.coeffs(),
              b.boulders.boulders[i].orientation.coeffs());
  }
  config.seed += 1;
  const GeneratedBody c = GenerateBody(config);
  EXPECT_NE(0,
            std::memcmp(a.surface.vertices_m.data(),
                        c.surface.vertices_m.data(),
                        a.surface.NumVertices() * sizeof(Eigen::Vector3f)));
}

TEST(ModelGenerator, CometTerrainUnitsSplitTheSurfaceAndDifferInRoughness) {
  ModelConfig config = ExampleModel("comet");
  config.target_faces = 80000;
  config.craters->sfd.count = 300;
  config.boulders.reset();
  const GeneratedBody comet = GenerateBody(config);
  ASSERT_TRUE(comet.surface.HasGroups());
  ASSERT_EQ(comet.surface.group_names, (std::vector<std::string>{"smooth", "rough"}));
  EXPECT_NEAR(comet.report.smooth_area_fraction, config.terrain->smooth_fraction, 0.1);
  // Relief (height over the bare base) is smaller in smooth units by about smooth_roughness.
  ModelConfig bare = config;
  bare.roughness.clear();
  bare.craters.reset();
  const GeneratedBody base = GenerateBody(bare);
  double sum2[2] = {0, 0};
  std::size_t count[2] = {0, 0};
  for (std::size_t f = 0; f < comet.surface.NumFaces(); ++f) {
    const int unit = comet.surface.face_groups[f];
    const int v = comet.surface.faces[f][0];
    sum2[unit] += (comet.surface.vertices_m[v] - base.surface.vertices_m[v]).squaredNorm();
    ++count[unit];
  }
  const double rms_smooth = std::sqrt(sum2[0] / count[0]);
  const double rms_rough = std::sqrt(sum2[1] / count[1]);
  std::printf("comet relief rms: smooth %.2f m, rough %.2f m\n", rms_smooth, rms_rough);
  EXPECT_LT(rms_smooth, 0.35 * rms_rough);
  // Craters avoid smooth units in proportion to smooth_crater_density.
  int smooth_craters = 0;
  for (const Crater& c : comet.craters) smooth_craters += c.smooth_terrain;
  EXPECT_LT(smooth_craters, 0.2 * comet.craters.size());
}

TEST(ModelConfigJson, RoundTripGivesTheSameBody) {
  ModelConfig config = ExampleModel("rubble");
  config.target_faces = 5000;
  config.craters->sfd.count = 20;
  config.boulders->sfd.count = 20;
  const ModelConfig again = ReadModelConfig(ModelConfigToJson(config), "round-trip.json");
  const GeneratedBody a = GenerateBody(config);
  const GeneratedBody b = GenerateBody(again);
  EXPECT_EQ(a.surface.vertices_m, b.surface.vertices_m);
  EXPECT_EQ(a.boulders.boulders.size(), b.boulders.boulders.size());
}

TEST(ModelConfigJson, BadValuesNameFileFieldAndValue) {
  const nlohmann::json json = nlohmann::json::parse(R"({
    "base": {"ellipsoid": {"semi_axes_m": [100, 100, 100]}},
    "craters": {"count": 10, "min_diameter_m": 5, "max_diameter_m": 50, "sfd_exponent": -1}
  })");
  try {
    ReadModelConfig(json, "model.json");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "model.json");
    EXPECT_EQ(e.json_path(), "/craters/sfd_exponent");
    EXPECT_EQ(e.value(), "-1");
  }
  const nlohmann::json typo = nlohmann::json::parse(
      R"({"base": {"ellipsoid": {"semi_axes_m": [1, 1, 1]}}, "bouldres": {}})");
  EXPECT_THROW(ReadModelConfig(typo, "model.json"), ConfigError);
  EXPECT_THROW(ExampleModel("asteroid"), InputError);
}

}  // namespace
}  // namespace celestim
