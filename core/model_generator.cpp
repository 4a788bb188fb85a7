// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/model_generator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/mesh_io.h"
#include "core/model_spatial.h"
#include "core/procedural_body.h"
#include "core/random.h"

namespace celestim {
namespace {

using Vec3 = Eigen::Vector3d;

// Independent random streams, so that e.g. changing the number of boulders leaves the craters
// as they were.
enum Stream : std::uint64_t {
  kCraterSizes = 1,
  kCraterPlacement = 2,
  kBoulderSizes = 3,
  kBoulderPlacement = 4,
  kRocks = 5,
  kRoughness = 6,
  kTerrain = 7,
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// ---- Gradient noise ---------------------------------------------------------------------------

double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Dot product with one of Perlin's twelve cube-edge gradients.
double Gradient(std::uint64_t hash, double x, double y, double z) {
  switch (hash % 12) {
    case 0:
      return x + y;
    case 1:
      return -x + y;
    case 2:
      return x - y;
    case 3:
      return -x - y;
    case 4:
      return x + z;
    case 5:
      return -x + z;
    case 6:
      return x - z;
    case 7:
      return -x - z;
    case 8:
      return y + z;
    case 9:
      return -y + z;
    case 10:
      return y - z;
    default:
      return -y - z;
  }
}

// Perlin's improved noise with corner gradients from a hash of (seed, lattice point) instead of
// a permutation table: no period, no table, in about [−1, 1].
double GradientNoise(const Vec3& p, std::uint64_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const double x = p.x() - fx, y = p.y() - fy, z = p.z() - fz;
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  auto corner = [&](int dx, int dy, int dz) {
    const std::uint64_t h =
        MixBits(seed ^ MixBits(static_cast<std::uint64_t>(ix + dx) * 0x8da6b343ULL ^
                               static_cast<std::uint64_t>(iy + dy) * 0xd8163841ULL ^
                               static_cast<std::uint64_t>(iz + dz) * 0xcb1ab31fULL));
    return Gradient(h >> 7, x - dx, y - dy, z - dz);
  };
  const double u = Fade(x), v = Fade(y), w = Fade(z);
  auto lerp = [](double t, double a, double b) { return a + t * (b - a); };
  return lerp(
      w,
      lerp(v, lerp(u, corner(0, 0, 0), corner(1, 0, 0)), lerp(u, corner(0, 1, 0), corner(1, 1, 0))),
      lerp(
          v, lerp(u, corner(0, 0, 1), corner(1, 0, 1)), lerp(u, corner(0, 1, 1), corner(1, 1, 1))));
}

// ---- Mesh utilities (double precision) --------------------------------------------------------

struct WorkMesh {
  std::vector<Vec3> positions;
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> face_groups;
  std::vector<std::string> group_names;
};

WorkMesh ToWork(const TriangleMesh& mesh) {
  WorkMesh work;
  work.positions.reserve(mesh.NumVertices());
  for (const Eigen::Vector3f& v : mesh.vertices_m) work.positions.push_back(v.cast<double>());
  work.faces = mesh.faces;
  work.face_groups = mesh.face_groups;
  work.group_names = mesh.group_names;
  return work;
}

TriangleMesh ToMesh(const WorkMesh& work) {
  TriangleMesh mesh;
  mesh.vertices_m.reserve(work.positions.size());
  for (const Vec3& p : work.positions) mesh.vertices_m.push_back(p.cast<float>());
  mesh.faces = work.faces;
  mesh.face_groups = work.face_groups;
  mesh.group_names = work.group_names;
  return mesh;
}

double Volume(const std::vector<Vec3>& p, const std::vector<Eigen::Vector3i>& faces) {
  double six_volume = 0;
  for (const Eigen::Vector3i& f : faces) six_volume += p[f[0]].dot(p[f[1]].cross(p[f[2]]));
  return six_volume / 6.0;
}

// Centroid of the solid: signed tetrahedra from the origin, weighted by their volume.
Vec3 VolumeCentroid(const std::vector<Vec3>& p, const std::vector<Eigen::Vector3i>& faces) {
  Vec3 sum = Vec3::Zero();
  double six_volume = 0;
  for (const Eigen::Vector3i& f : faces) {
    const double v = p[f[0]].dot(p[f[1]].cross(p[f[2]]));
    sum += v * (p[f[0]] + p[f[1]] + p[f[2]]);
    six_volume += v;
  }
  return six_volume != 0 ? Vec3(sum / (4.0 * six_volume)) : Vec3::Zero();
}

void ScaleAbout(std::vector<Vec3>& p, const Vec3& centre, double factor) {
  for (Vec3& v : p) v = centre + factor * (v - centre);
}

std::vector<Vec3> VertexNormals(const std::vector<Vec3>& p,
                                const std::vector<Eigen::Vector3i>& faces) {
  std::vector<Vec3> normals(p.size(), Vec3::Zero());
  for (const Eigen::Vector3i& f : faces) {
    const Vec3 n = (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  for (Vec3& n : normals) {
    const double length = n.norm();
    n = length > 0 ? Vec3(n / length) : Vec3::UnitZ();
  }
  return normals;
}

// Every undirected edge with its two opposite vertices; a closed 2-manifold has each edge in
// exactly two faces, once in each direction.
struct Edge {
  int a, b;         // a < b
  int opposite[2];  // the third vertex of each face
};

struct EdgeTable {
  std::vector<Edge> edges;
  std::vector<int> face_edges;  // 3 per face: edge of corner k → k+1
};

EdgeTable BuildEdges(const std::vector<Eigen::Vector3i>& faces) {
  struct HalfEdge {
    std::uint64_t key;
    int face, corner;
  };
  std::vector<HalfEdge> half(3 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t>(faces[f][k]);
      const auto b = static_cast<std::uint64_t>(faces[f][(k + 1) % 3]);
      half[3 * f + k] = {std::min(a, b) << 32 | std::max(a, b), static_cast<int>(f), k};
    }
  }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : 3 * x.face + x.corner < 3 * y.face + y.corner;
  });
  EdgeTable table;
  table.face_edges.resize(3 * faces.size());
  table.edges.reserve(half.size() / 2);
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    const int a = static_cast<int>(half[i].key >> 32),
              b = static_cast<int>(half[i].key & 0xFFFFFFFFu);
    auto directed_from = [&](const HalfEdge& h) { return faces[h.face][h.corner]; };
    if (j - i != 2 || directed_from(half[i]) == directed_from(half[i + 1])) {
      throw InputError("mesh is not a closed, consistently oriented 2-manifold: edge (" +
                       std::to_string(a) + ", " + std::to_string(b) + ") is in " +
                       std::to_string(j - i) + " face(s)" +
                       (j - i == 2 ? " with the same direction" : ""));
    }
    Edge edge{a, b, {0, 0}};
    for (int s = 0; s < 2; ++s) {
      const HalfEdge& h = half[i + s];
      edge.opposite[s] = faces[h.face][(h.corner + 2) % 3];
      table.face_edges[3 * h.face + h.corner] = static_cast<int>(table.edges.size());
    }
    table.edges.push_back(edge);
    i = j;
  }
  return table;
}

WorkMesh LoopStep(const WorkMesh& in) {
  const EdgeTable table = BuildEdges(in.faces);
  const std::size_t n = in.positions.size();
  WorkMesh out;
  out.positions.resize(n + table.edges.size());
  std::vector<Vec3> neighbour_sum(n, Vec3::Zero());
  std::vector<int> valence(n, 0);
  for (std::size_t e = 0; e < table.edges.size(); ++e) {
    const Edge& edge = table.edges[e];
    const Vec3& a = in.positions[edge.a];
    const Vec3& b = in.positions[edge.b];
    neighbour_sum[edge.a] += b;
    neighbour_sum[edge.b] += a;
    ++valence[edge.a];
    ++valence[edge.b];
    out.positions[n + e] =
        0.375 * (a + b) + 0.125 * (in.positions[edge.opposite[0]] + in.positions[edge.opposite[1]]);
  }
  for (std::size_t v = 0; v < n; ++v) {
    const int k = valence[v];
    const double beta = k == 3 ? 3.0 / 16.0 : 3.0 / (8.0 * k);
    out.positions[v] = (1.0 - k * beta) * in.positions[v] + beta * neighbour_sum[v];
  }
  out.faces.reserve(4 * in.faces.size());
  for (std::size_t f = 0; f < in.faces.size(); ++f) {
    const Eigen::Vector3i& c = in.faces[f];
    const int e01 = static_cast<int>(n) + table.face_edges[3 * f];
    const int e12 = static_cast<int>(n) + table.face_edges[3 * f + 1];
    const int e20 = static_cast<int>(n) + table.face_edges[3 * f + 2];
    out.faces.emplace_back(c[0], e01, e20);
    out.faces.emplace_back(c[1], e12, e01);
    out.faces.emplace_back(c[2], e20, e12);
    out.faces.emplace_back(e01, e12, e20);
  }
  if (!in.face_groups.empty()) {
    out.face_groups.reserve(4 * in.face_groups.size());
    for (int g : in.face_groups) out.face_groups.insert(out.face_groups.end(), 4, g);
  }
  out.group_names = in.group_names;
  return out;
}

// ---- Sampling ---------------------------------------------------------------------------------

// A unit vector uniform on the sphere, by rejection from the cube (no trigonometry).
Vec3 RandomUnitVector(SampleStream& stream) {
  for (;;) {
    const Vec3 v(2.0 * stream.Next() - 1.0, 2.0 * stream.Next() - 1.0, 2.0 * stream.Next() - 1.0);
    const double n2 = v.squaredNorm();
    if (n2 > 1e-6 && n2 <= 1.0) return v / std::sqrt(n2);
  }
}

// Area-weighted points on a mesh, with the interpolated vertex normal there.
class SurfaceSampler {
 public:
  SurfaceSampler(const std::vector<Vec3>& positions,
                 const std::vector<Eigen::Vector3i>& faces,
                 const std::vector<Vec3>& normals)
      : p_(positions), faces_(faces), normals_(normals), cdf_(faces.size()) {
    double total = 0;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Eigen::Vector3i& c = faces[f];
      total += 0.5 * (p_[c[1]] - p_[c[0]]).cross(p_[c[2]] - p_[c[0]]).norm();
      cdf_[f] = total;
    }
  }
  double TotalArea() const { return cdf_.empty() ? 0.0 : cdf_.back(); }

  struct Sample {
    Vec3 point, normal;
    int face;
  };
  Sample Draw(SampleStream& stream) const {
    const double target = stream.Next() * TotalArea();
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), target);
    const int face = static_cast<int>(std::min<std::size_t>(it - cdf_.begin(), cdf_.size() - 1));
    double s = stream.Next(), t = stream.Next();
    if (s + t > 1.0) {
      s = 1.0 - s;
      t = 1.0 - t;
    }
    const Eigen::Vector3i& c = faces_[face];
    const double r = 1.0 - s - t;
    Sample sample;
    sample.face = face;
    sample.point = r * p_[c[0]] + s * p_[c[1]] + t * p_[c[2]];
    sample.normal = (r * normals_[c[0]] + s * normals_[c[1]] + t * normals_[c[2]]).normalized();
    return sample;
  }

 private:
  const std::vector<Vec3>& p_;
  const std::vector<Eigen::Vector3i>& faces_;
  const std::vector<Vec3>& normals_;
  std::vector<double> cdf_;
};

// Diameters drawn from the SFD, largest first (placement order: big features claim room first).
std::vector<double> DrawDiameters(const PowerLawSfd& sfd, std::uint64_t seed, Stream stream) {
  std::vector<double> diameters(static_cast<std::size_t>(sfd.count));
  for (int i = 0; i < sfd.count; ++i) {
    SampleStream s(seed, stream, static_cast<std::uint64_t>(i));
    diameters[i] = SamplePowerLaw(sfd, s.Next());
  }
  std::sort(diameters.begin(), diameters.end(), std::greater<>());
  return diameters;
}

// Overlap of two spheres (or discs): penetration depth over the smaller diameter, at most 1.
double OverlapFraction(double r1, double r2, double distance) {
  return std::min(1.0, (r1 + r2 - distance) / (2.0 * std::min(r1, r2)));
}

// ---- Terrain units ----------------------------------------------------------------------------

class TerrainMask {
 public:
  TerrainMask(const TerrainModel& model, std::uint64_t seed, const std::vector<Vec3>& vertices)
      : model_(model),
        seed_(MixBits(seed ^ kTerrain)),
        octaves_{{model.wavelength_m, 1.0},
                 {0.5 * model.wavelength_m, 0.5},
                 {0.25 * model.wavelength_m, 0.25}} {
    // Threshold at the smooth_fraction quantile of the mask over the vertices.
    std::vector<double> values(vertices.size());
    for (std::size_t v = 0; v < vertices.size(); ++v) values[v] = Mask(vertices[v]);
    const std::size_t k = std::min(values.size() - 1,
                                   static_cast<std::size_t>(model.smooth_fraction * values.size()));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    threshold_ = model.smooth_fraction <= 0   ? -1e300
                 : model.smooth_fraction >= 1 ? 1e300
                                              : values[k];
  }
  // 1 in smooth units, 0 in rough units, a smoothstep across the transition.
  double SmoothWeight(const Vec3& p) const {
    const double x =
        std::clamp((threshold_ + 0.5 * model_.transition - Mask(p)) / model_.transition, 0.0, 1.0);
    return x * x * (3.0 - 2.0 * x);
  }
  bool IsSmooth(const Vec3& p) const { return SmoothWeight(p) > 0.5; }

 private:
  double Mask(const Vec3& p) const { return FractalNoise(octaves_, seed_, p); }
  const TerrainModel& model_;
  std::uint64_t seed_;
  std::vector<RoughnessOctave> octaves_;
  double threshold_ = 0;
};

// ---- Base shape -------------------------------------------------------------------------------

WorkMesh BuildBase(const ModelConfig& config, ModelReport& report) {
  if (config.base.kind == ModelBase::Kind::kEllipsoid) {
    // The ellipsoid is analytic: a geodesic sphere at the target resolution, stretched, is
    // already the refined base (vertices exactly on the ellipsoid).
    const int frequency = std::max(
        1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(config.target_faces) / 20.0))));
    if (frequency > 2000) throw InputError("model: target_faces too large for an ellipsoid base");
    WorkMesh work = ToWork(MakeGeodesicSphere(frequency, 1.0));
    for (Vec3& p : work.positions) p = p.cwiseProduct(config.base.semi_axes_m);
    return work;
  }
  LoadedMesh loaded = LoadMesh(config.base.mesh_file);
  if (config.base.scale_to_m != 1.0) loaded.mesh.Scale(config.base.scale_to_m);
  WorkMesh work = ToWork(loaded.mesh);
  try {
    BuildEdges(work.faces);
  } catch (const InputError& e) {
    throw InputError(config.base.mesh_file + ": base " + e.what());
  }
  const double volume = Volume(work.positions, work.faces);
  // Loop smoothing shrinks the shape; it is scaled back about its centroid to the input volume.
  while (work.faces.size() < config.target_faces) {
    work = LoopStep(work);
    ++report.loop_levels;
  }
  if (report.loop_levels > 0) {
    const double refined = Volume(work.positions, work.faces);
    ScaleAbout(
        work.positions, VolumeCentroid(work.positions, work.faces), std::cbrt(volume / refined));
  }
  return work;
}

// ---- Craters ----------------------------------------------------------------------------------

std::vector<Crater> PlaceCraters(const CraterModel& model,
                                 std::uint64_t seed,
                                 const SurfaceSampler& sampler,
                                 const TerrainMask* terrain,
                                 double smooth_density) {
  const std::vector<double> diameters = DrawDiameters(model.sfd, seed, kCraterSizes);
  std::vector<Crater> craters;
  SphereIndex placed;
  for (std::size_t i = 0; i < diameters.size(); ++i) {
    const double radius = 0.5 * diameters[i];
    SampleStream stream(seed, kCraterPlacement, i);
    for (int attempt = 0; attempt < model.max_attempts; ++attempt) {
      const SurfaceSampler::Sample s = sampler.Draw(stream);
      const bool smooth = terrain && terrain->IsSmooth(s.point);
      if (smooth && stream.Next() >= smooth_density) continue;
      bool overlaps = false;
      placed.ForEachNear(s.point, radius, [&](int, const Vec3& c, double r) {
        overlaps |= OverlapFraction(radius, r, (c - s.point).norm()) > model.max_overlap;
      });
      if (overlaps) continue;
      Crater crater;
      crater.id = static_cast<int>(craters.size()) + 1;
      crater.centre_m = s.point;
      crater.normal = s.normal;
      crater.diameter_m = diameters[i];
      crater.depth_m = model.depth_to_diameter * diameters[i];
      crater.rim_height_m = model.rim_height_to_diameter * diameters[i];
      crater.smooth_terrain = smooth;
      placed.Insert(crater.id, s.point, radius);
      craters.push_back(crater);
      break;
    }
  }
  return craters;
}

}  // namespace

double CraterProfile(
    double x, double depth_m, double rim_height_m, double extent, double exponent) {
  if (x <= 1.0) return rim_height_m + depth_m * (x * x - 1.0);
  if (x >= extent) return 0.0;
  const double tail = std::pow(extent, -exponent);
  return rim_height_m * (std::pow(x, -exponent) - tail) / (1.0 - tail);
}

double SamplePowerLaw(const PowerLawSfd& sfd, double u) {
  // N(>D)/N = (D^−b − D_max^−b) / (D_min^−b − D_max^−b) = 1 − u, solved for D.
  if (sfd.max_diameter_m <= sfd.min_diameter_m) return sfd.min_diameter_m;
  const double ratio = std::pow(sfd.max_diameter_m / sfd.min_diameter_m, -sfd.exponent);
  const double d = sfd.min_diameter_m * std::pow(1.0 - u * (1.0 - ratio), -1.0 / sfd.exponent);
  return std::clamp(d, sfd.min_diameter_m, sfd.max_diameter_m);
}

double FractalNoise(const std::vector<RoughnessOctave>& octaves,
                    std::uint64_t seed,
                    const Eigen::Vector3d& p) {
  double sum = 0;
  for (std::size_t i = 0; i < octaves.size(); ++i) {
    if (octaves[i].amplitude_m == 0) continue;
    const std::uint64_t octave_seed = MixBits(seed + 0x632be59bd9b4e019ULL * (i + 1));
    // A per-octave offset keeps the lattices (where every octave is zero) from lining up.
    const Vec3 offset(static_cast<double>(octave_seed & 0xFFFF) / 65536.0 * 97.0,
                      static_cast<double>((octave_seed >> 16) & 0xFFFF) / 65536.0 * 89.0,
                      static_cast<double>((octave_seed >> 32) & 0xFFFF) / 65536.0 * 83.0);
    sum +=
        octaves[i].amplitude_m * GradientNoise(p / octaves[i].wavelength_m + offset, octave_seed);
  }
  return sum;
}

TriangleMesh LoopSubdivide(const TriangleMesh& mesh) { return ToMesh(LoopStep(ToWork(mesh))); }

double MeshVolume(const TriangleMesh& mesh) {
  const WorkMesh work = ToWork(mesh);
  return Volume(work.positions, work.faces);
}

Eigen::Vector3d MeshVolumeCentroid(const TriangleMesh& mesh) {
  const WorkMesh work = ToWork(mesh);
  return VolumeCentroid(work.positions, work.faces);
}

TriangleMesh MakeRockMesh(
    std::uint64_t seed, int index, int frequency, double irregularity, double angularity) {
  WorkMesh rock = ToWork(MakeGeodesicSphere(frequency, 1.0));
  SampleStream stream(seed, kRocks, static_cast<std::uint64_t>(index));
  // Elongated and flattened (axis ratios as measured on Itokawa's boulders, ~0.7 and ~0.5 at
  // irregularity 0.5), lumpy, and cut by planes for a faceted, fractured look: from 3 shallow
  // cuts (angularity 0, a weathered block) to 11 deep ones (angularity 1, a fresh fragment).
  const Vec3 axes(1.0,
                  1.0 - 0.6 * irregularity * stream.Next(),
                  1.0 - irregularity * (0.4 + 0.6 * stream.Next()));
  const std::uint64_t noise_seed = stream.NextBits();
  const double lumpiness = 1.0 - 0.6 * angularity;  // fractures replace lumps
  const std::vector<RoughnessOctave> lumps = {{0.9, 0.35 * irregularity * lumpiness},
                                              {0.45, 0.15 * irregularity * lumpiness}};
  const int planes = 3 + static_cast<int>(stream.Next() * (5.0 + 4.0 * angularity));
  const double depth = irregularity * (1.0 + 0.8 * angularity);
  std::vector<std::pair<Vec3, double>> cuts;
  for (int k = 0; k < planes; ++k) {
    // Never deeper than 0.35 of the radius: a rock, not a sliver.
    cuts.emplace_back(RandomUnitVector(stream),
                      std::max(0.35, 1.0 - depth * (0.2 + 0.6 * stream.Next())));
  }
  for (Vec3& p : rock.positions) {
    const Vec3 direction = p;  // unit: the geodesic sphere's vertex
    Vec3 q =
        ((1.0 + FractalNoise(lumps, noise_seed, 1.5 * direction)) * direction).cwiseProduct(axes);
    // Each vertex moves along its own ray from the centre, so the rock stays star-shaped and
    // no face folds over.
    const Vec3 ray = q.normalized();
    double length = q.norm();
    for (const auto& [normal, distance] : cuts) {
      const double c = ray.dot(normal);
      if (c > 1e-9) length = std::min(length, distance / c);
    }
    p = length * ray;
  }
  const Vec3 centroid = VolumeCentroid(rock.positions, rock.faces);
  for (Vec3& p : rock.positions) p -= centroid;
  const double volume = Volume(rock.positions, rock.faces);
  const double scale = std::cbrt(std::numbers::pi / (6.0 * volume));
  for (Vec3& p : rock.positions) p *= scale;
  return ToMesh(rock);
}

namespace {

// Displacements of every vertex: roughness along the vertex normal (scaled down in smooth
// units), crater profiles along each crater's normal. All additive, so the order of features
// does not matter.
void ApplyRelief(const ModelConfig& config,
                 const std::vector<Vec3>& normals,
                 const TerrainMask* terrain,
                 const std::vector<Crater>& craters,
                 std::vector<Vec3>& positions) {
  SphereIndex crater_index;
  const CraterModel* model = config.craters ? &*config.craters : nullptr;
  for (std::size_t c = 0; c < craters.size(); ++c) {
    crater_index.Insert(static_cast<int>(c),
                        craters[c].centre_m,
                        0.5 * craters[c].diameter_m * model->ejecta_extent_radii);
  }
  const std::uint64_t roughness_seed = MixBits(config.seed ^ kRoughness);
  const double smooth_factor = terrain ? config.terrain->smooth_roughness : 1.0;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const Vec3 p = positions[v];
    Vec3 displaced = p;
    if (!config.roughness.empty()) {
      double height = FractalNoise(config.roughness, roughness_seed, p);
      if (terrain) height *= 1.0 - terrain->SmoothWeight(p) * (1.0 - smooth_factor);
      displaced += height * normals[v];
    }
    crater_index.ForEachNear(p, 0.0, [&](int c, const Vec3&, double) {
      const Crater& crater = craters[static_cast<std::size_t>(c)];
      const double radius = 0.5 * crater.diameter_m;
      const Vec3 q = p - crater.centre_m;
      const double along = q.dot(crater.normal);
      if (std::abs(along) > radius * model->ejecta_extent_radii) return;  // other side of body
      const double x = std::sqrt(std::max(0.0, q.squaredNorm() - along * along)) / radius;
      if (x >= model->ejecta_extent_radii) return;
      displaced += CraterProfile(x,
                                 crater.depth_m,
                                 crater.rim_height_m,
                                 model->ejecta_extent_radii,
                                 model->ejecta_exponent) *
                   crater.normal;
    });
    positions[v] = displaced;
  }
}

// The final surface, indexed for local queries by boulder placement.
class SurfaceQuery {
 public:
  SurfaceQuery(const std::vector<Vec3>& p, const std::vector<Eigen::Vector3i>& faces)
      : p_(p), faces_(faces) {
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Eigen::Vector3i& c = faces[f];
      const Vec3 centroid = (p[c[0]] + p[c[1]] + p[c[2]]) / 3.0;
      double radius = 0;
      for (int k = 0; k < 3; ++k) radius = std::max(radius, (p[c[k]] - centroid).norm());
      index_.Insert(static_cast<int>(f), centroid, radius);
    }
  }

  // Area-weighted normal of the faces within `radius` of `point` (`face` always counts).
  Vec3 MeanNormal(const Vec3& point, double radius, int face) const {
    Vec3 sum = AreaNormal(face);
    index_.ForEachNear(point, radius, [&](int f, const Vec3& centroid, double) {
      if (f != face && (centroid - point).norm() <= radius) sum += AreaNormal(f);
    });
    return sum.normalized();
  }

  // Height of `q` above the surface along unit `n`: h with q − h·n on the surface, the crossing
  // nearest to `expected`. nullopt when the line meets no face near q.
  std::optional<double> HeightAlong(const Vec3& q,
                                    const Vec3& n,
                                    double expected,
                                    double reach) const {
    std::optional<double> best;
    const Vec3 foot = q - expected * n;
    index_.ForEachNear(foot, reach, [&](int f, const Vec3&, double) {
      const auto h = LineCrossing(f, q, n);
      if (h && (!best || std::abs(*h - expected) < std::abs(*best - expected))) best = h;
    });
    return best;
  }

 private:
  Vec3 AreaNormal(int f) const {
    const Eigen::Vector3i& c = faces_[f];
    return (p_[c[1]] - p_[c[0]]).cross(p_[c[2]] - p_[c[0]]);
  }
  // Möller–Trumbore on the line q − h·n.
  std::optional<double> LineCrossing(int f, const Vec3& q, const Vec3& n) const {
    const Eigen::Vector3i& c = faces_[f];
    const Vec3 e1 = p_[c[1]] - p_[c[0]], e2 = p_[c[2]] - p_[c[0]];
    const Vec3 dir = -n;
    const Vec3 pv = dir.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-300) return std::nullopt;
    const Vec3 tv = q - p_[c[0]];
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) return std::nullopt;
    const Vec3 qv = tv.cross(e1);
    const double v = dir.dot(qv) / det;
    if (v < 0 || u + v > 1) return std::nullopt;
    return e2.dot(qv) / det;
  }

  const std::vector<Vec3>& p_;
  const std::vector<Eigen::Vector3i>& faces_;
  SphereIndex index_;
};

struct RockInfo {
  int bottom_vertex = 0, top_vertex = 0;  // lowest and highest along the rock's z axis
  double bottom_z = 0, top_z = 0;
  double bounding_radius = 0;
};

RockInfo DescribeRock(const TriangleMesh& rock) {
  RockInfo info;
  for (std::size_t v = 0; v < rock.NumVertices(); ++v) {
    const Eigen::Vector3f& p = rock.vertices_m[v];
    if (p.z() < rock.vertices_m[info.bottom_vertex].z()) info.bottom_vertex = static_cast<int>(v);
    if (p.z() > rock.vertices_m[info.top_vertex].z()) info.top_vertex = static_cast<int>(v);
    info.bounding_radius = std::max(info.bounding_radius, static_cast<double>(p.norm()));
  }
  info.bottom_z = rock.vertices_m[info.bottom_vertex].z();
  info.top_z = rock.vertices_m[info.top_vertex].z();
  return info;
}

// A rotation taking the rock's z axis to `normal`, with a random turn about it.
Eigen::Quaterniond OrientToSurface(const Vec3& normal, SampleStream& stream) {
  double a = 0, b = 0, r2 = 0;
  do {  // a random direction in the plane, by rejection (no trigonometry)
    a = 2.0 * stream.Next() - 1.0;
    b = 2.0 * stream.Next() - 1.0;
    r2 = a * a + b * b;
  } while (r2 < 1e-6 || r2 > 1.0);
  const Vec3 reference = std::abs(normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = normal.cross(reference).normalized();
  const Vec3 t2 = normal.cross(t1);
  const Vec3 x_axis = (a * t1 + b * t2) / std::sqrt(r2);
  Eigen::Matrix3d rotation;
  rotation.col(0) = x_axis;
  rotation.col(1) = normal.cross(x_axis);
  rotation.col(2) = normal;
  return Eigen::Quaterniond(rotation).normalized();
}

BoulderField PlaceBoulders(const BoulderModel& model,
                           std::uint64_t seed,
                           const std::vector<Vec3>& positions,
                           const std::vector<Eigen::Vector3i>& faces,
                           const TerrainMask* terrain,
                           double smooth_density) {
  BoulderField field;
  std::vector<RockInfo> info;
  for (int k = 0; k < model.rock_meshes; ++k) {
    // Rock k's angularity grows with k: small boulders take the angular ones (below).
    const double angularity = model.rock_meshes > 1 ? k / (model.rock_meshes - 1.0) : 0.5;
    auto rock = std::make_shared<TriangleMesh>(
        MakeRockMesh(seed, k, model.rock_frequency, model.rock_irregularity, angularity));
    info.push_back(DescribeRock(*rock));
    field.rocks.push_back(std::move(rock));
  }
  const std::vector<Vec3> normals = VertexNormals(positions, faces);
  const SurfaceSampler sampler(positions, faces, normals);
  const SurfaceQuery surface(positions, faces);
  const double prominent_m =
      model.prominent_diameter_m > 0 ? model.prominent_diameter_m : 4.0 * model.sfd.min_diameter_m;
  const std::vector<double> diameters = DrawDiameters(model.sfd, seed, kBoulderSizes);
  SphereIndex placed;
  for (std::size_t i = 0; i < diameters.size(); ++i) {
    const double d = diameters[i];
    SampleStream stream(seed, kBoulderPlacement, i);
    for (int attempt = 0; attempt < model.max_attempts; ++attempt) {
      const SurfaceSampler::Sample s = sampler.Draw(stream);
      if (terrain && terrain->IsSmooth(s.point) && stream.Next() >= smooth_density) continue;
      Boulder boulder;
      // Shape varies with size: half the choice is the size (the smallest take the most angular
      // rocks, fresh fragments; the largest the blockiest), half is chance.
      const double size_rank =
          diameters.size() > 1
              ? std::clamp(std::log(d / model.sfd.min_diameter_m) /
                               std::log(model.sfd.max_diameter_m / model.sfd.min_diameter_m),
                           0.0,
                           1.0)
              : 0.5;
      boulder.mesh = std::min(
          model.rock_meshes - 1,
          static_cast<int>((0.5 * (1.0 - size_rank) + 0.5 * stream.Next()) * model.rock_meshes));
      const RockInfo& rock = info[static_cast<std::size_t>(boulder.mesh)];
      const Vec3 normal = surface.MeanNormal(s.point, 0.5 * d, s.face);
      boulder.orientation = OrientToSurface(normal, stream);
      boulder.embedded_fraction =
          model.min_embedded_fraction +
          stream.Next() * (model.max_embedded_fraction - model.min_embedded_fraction);
      boulder.diameter_m = d;
      // The plane at embedded_fraction of the rock's height passes through the surface point.
      const double plane_z =
          rock.bottom_z + boulder.embedded_fraction * (rock.top_z - rock.bottom_z);
      boulder.position_m = s.point - d * plane_z * normal;
      const double bounding = d * rock.bounding_radius;
      bool overlaps = false;
      placed.ForEachNear(boulder.position_m, bounding, [&](int, const Vec3& c, double r) {
        overlaps |=
            OverlapFraction(bounding, r, (c - boulder.position_m).norm()) > model.max_overlap;
      });
      if (overlaps) continue;
      // Partially embedded: the top above the local surface, the bottom below it.
      const TriangleMesh& mesh = *field.rocks[static_cast<std::size_t>(boulder.mesh)];
      const Vec3 top = boulder.BodyFromRock(mesh.vertices_m[rock.top_vertex]);
      const Vec3 bottom = boulder.BodyFromRock(mesh.vertices_m[rock.bottom_vertex]);
      const double reach = 0.5 * d + 1e-3;
      const auto h_top = surface.HeightAlong(top, normal, (top - s.point).dot(normal), reach);
      const auto h_bottom =
          surface.HeightAlong(bottom, normal, (bottom - s.point).dot(normal), reach);
      if (!h_top || !h_bottom || !(*h_top > 0) || !(*h_bottom < 0)) continue;
      boulder.boulder_class = d >= prominent_m ? BoulderClass::kProminent : BoulderClass::kSmall;
      boulder.id = static_cast<int>(field.boulders.size()) + 1;
      placed.Insert(boulder.id, boulder.position_m, bounding);
      field.boulders.push_back(boulder);
      break;
    }
  }
  return field;
}

void SetTerrainGroups(const TerrainMask& terrain, WorkMesh& mesh, double& smooth_area_fraction) {
  mesh.group_names = {"smooth", "rough"};
  mesh.face_groups.assign(mesh.faces.size(), 1);
  double smooth_area = 0, total_area = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& c = mesh.faces[f];
    const Vec3& a = mesh.positions[c[0]];
    const Vec3& b = mesh.positions[c[1]];
    const Vec3& d = mesh.positions[c[2]];
    const double area = 0.5 * (b - a).cross(d - a).norm();
    total_area += area;
    if (terrain.IsSmooth((a + b + d) / 3.0)) {
      mesh.face_groups[f] = 0;
      smooth_area += area;
    }
  }
  smooth_area_fraction = total_area > 0 ? smooth_area / total_area : 0.0;
}

}  // namespace

GeneratedBody GenerateBody(const ModelConfig& config) {
  GeneratedBody body;
  ModelReport& report = body.report;
  auto start = std::chrono::steady_clock::now();
  WorkMesh mesh = BuildBase(config, report);
  report.base_volume_m3 = Volume(mesh.positions, mesh.faces);
  if (!(report.base_volume_m3 > 0)) {
    throw InputError("model: the base shape has no positive volume (faces wound inwards?)");
  }
  report.seconds_refine = Seconds(start);

  start = std::chrono::steady_clock::now();
  const std::vector<Vec3> normals = VertexNormals(mesh.positions, mesh.faces);
  std::optional<TerrainMask> terrain;
  if (config.terrain) terrain.emplace(*config.terrain, config.seed, mesh.positions);
  const TerrainMask* mask = terrain ? &*terrain : nullptr;
  if (config.craters && config.craters->sfd.count > 0) {
    const SurfaceSampler sampler(mesh.positions, mesh.faces, normals);
    body.craters = PlaceCraters(*config.craters,
                                config.seed,
                                sampler,
                                mask,
                                mask ? config.terrain->smooth_crater_density : 1.0);
    report.craters_requested = config.craters->sfd.count;
  }
  if (terrain) SetTerrainGroups(*terrain, mesh, report.smooth_area_fraction);
  if (!config.roughness.empty() || !body.craters.empty()) {
    ApplyRelief(config, normals, mask, body.craters, mesh.positions);
  }
  for (Crater& crater : body.craters) {
    crater.longitude_rad = std::atan2(crater.centre_m.y(), crater.centre_m.x());
    crater.latitude_rad =
        std::asin(std::clamp(crater.centre_m.z() / crater.centre_m.norm(), -1.0, 1.0));
  }
  report.craters_placed = static_cast<int>(body.craters.size());
  const double volume = Volume(mesh.positions, mesh.faces);
  report.volume_change = (volume - report.base_volume_m3) / report.base_volume_m3;
  if (std::abs(report.volume_change) > config.volume_tolerance) {
    if (!config.restore_volume) {
      throw InputError("model: roughness and craters change the volume by " +
                       std::to_string(100.0 * report.volume_change) + " % (tolerance " +
                       std::to_string(100.0 * config.volume_tolerance) +
                       " %); lower their amplitudes or set volume.restore");
    }
    const Vec3 centre = VolumeCentroid(mesh.positions, mesh.faces);
    const double factor = std::cbrt(report.base_volume_m3 / volume);
    ScaleAbout(mesh.positions, centre, factor);
    for (Crater& crater : body.craters) {
      crater.centre_m = centre + factor * (crater.centre_m - centre);
      crater.diameter_m *= factor;
      crater.depth_m *= factor;
      crater.rim_height_m *= factor;
    }
    report.volume_restored = true;
  }
  report.seconds_relief = Seconds(start);

  start = std::chrono::steady_clock::now();
  if (config.boulders && config.boulders->sfd.count > 0) {
    body.boulders = PlaceBoulders(*config.boulders,
                                  config.seed,
                                  mesh.positions,
                                  mesh.faces,
                                  mask,
                                  mask ? config.terrain->smooth_boulder_density : 1.0);
    report.boulders_requested = config.boulders->sfd.count;
  }
  report.boulders_placed = static_cast<int>(body.boulders.boulders.size());
  report.seconds_boulders = Seconds(start);
  body.surface = ToMesh(mesh);
  return body;
}

}  // namespace celestim
