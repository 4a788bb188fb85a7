// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/surface_detail.h"

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

#include "core/errors.h"
#include "render/render_scene.h"

namespace celestim {
namespace {

// ---- Location hashing ------------------------------------------------------------------------

std::uint64_t Mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// One finaliser over odd-multiplier products of the coordinates: a lattice cell's hash at a
// third of the cost of chaining three (the coordinates enter with distinct large odd factors, so
// neighbouring cells differ in many bits before mixing).
std::uint64_t HashCell(std::uint64_t key, std::int64_t x, std::int64_t y, std::int64_t z) {
  return Mix(key ^ (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^
             (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full) ^
             (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull));
}

double Unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// The k-th uniform number of a cell's stream.
double Draw(std::uint64_t cell_hash, std::uint64_t k) {
  return Unit(Mix(cell_hash + 0x632BE59BD9B4E019ull * (k + 1)));
}

std::uint64_t NameHash(const std::string& name) {  // FNV-1a
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (const unsigned char c : name) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

double SmoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Weight of a scale `size_m` at vertex spacing `spacing_m`: 0 under twice the spacing (the
// tessellation cannot carry it), 1 from four times, smooth between (no popping as the range
// changes).
double ScaleWeight(double size_m, double spacing_m) {
  return SmoothStep(0.5 * (size_m / spacing_m - 2.0));
}

// ---- Gradient noise ----------------------------------------------------------------------------

// Perlin's gradients: the twelve edge midpoints of the cube.
constexpr double kGradients[12][3] = {{1, 1, 0},
                                      {-1, 1, 0},
                                      {1, -1, 0},
                                      {-1, -1, 0},
                                      {1, 0, 1},
                                      {-1, 0, 1},
                                      {1, 0, -1},
                                      {-1, 0, -1},
                                      {0, 1, 1},
                                      {0, -1, 1},
                                      {0, 1, -1},
                                      {0, -1, -1}};
// RMS of GradientNoise over space (the octave RMS test in tests/render checks it).
constexpr double kNoiseRms = 0.2678;

double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

double GradientNoise(const Eigen::Vector3d& q, std::uint64_t key) {
  const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  const double x = q.x() - fx, y = q.y() - fy, z = q.z() - fz;
  double corner[8];
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double* g = kGradients[HashCell(key, ix + dx, iy + dy, iz + dz) % 12];
    corner[c] = g[0] * (x - dx) + g[1] * (y - dy) + g[2] * (z - dz);
  }
  const double u = Fade(x), v = Fade(y), w = Fade(z);
  const auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  const double x00 = lerp(corner[0], corner[1], u), x10 = lerp(corner[2], corner[3], u);
  const double x01 = lerp(corner[4], corner[5], u), x11 = lerp(corner[6], corner[7], u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

Eigen::Matrix3d RandomRotation(std::uint64_t h) {
  Eigen::Quaterniond q(Draw(h, 0) - 0.5, Draw(h, 1) - 0.5, Draw(h, 2) - 0.5, Draw(h, 3) - 0.5);
  if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
  return q.normalized().toRotationMatrix();
}

// Poisson variate of mean `mean` (≤ 64; exp(−mean) given) from a cell's stream, by inversion.
int PoissonCount(double mean, double exp_minus_mean, std::uint64_t cell_hash) {
  const double u = Draw(cell_hash, 1000);
  double p = exp_minus_mean, cumulative = p;
  int k = 0;
  while (u > cumulative && k < 512) {
    ++k;
    p *= mean / k;
    cumulative += p;
  }
  return k;
}

// Diameter of a power-law population N(>D) ∝ D^−slope truncated to [lo, hi], by inversion
// (lo_pow = lo^−slope, hi_pow = hi^−slope).
double PowerLawDiameter(double u, double lo_pow, double hi_pow, double slope) {
  return std::pow(lo_pow - u * (lo_pow - hi_pow), -1.0 / slope);
}

// Candidate features of one size bin that may reach `point`: those of its lattice cell and the
// 26 around it (a feature reaches at most one cell from its centre). A candidate reaches at most
// `horizontal_reach_m` along the surface from its centre, and only centres within half the bin's
// smallest diameter of the tangent plane (normal `normal`) count: cells holding no such centre
// are skipped.
template <typename Bin, typename Visit>
void ForEachCandidate(const Bin& bin,
                      double horizontal_reach_m,
                      const Eigen::Vector3d& point,
                      const Eigen::Vector3d& normal,
                      Visit&& visit) {
  const double slab_m = 0.5 * bin.min_diameter_m;
  const double reach_m = std::hypot(horizontal_reach_m, slab_m);
  const double cell_m = bin.cell_m, mean_per_cell = bin.mean_per_cell;
  const double exp_minus_mean = bin.exp_minus_mean;
  const std::uint64_t key = bin.key;
  const double half_depth = 0.5 * cell_m * normal.cwiseAbs().sum();  // a cell's half-extent on n
  const Eigen::Vector3d base = point / cell_m;
  const auto x0 = static_cast<std::int64_t>(std::floor(base.x())) - 1;
  const auto y0 = static_cast<std::int64_t>(std::floor(base.y())) - 1;
  const auto z0 = static_cast<std::int64_t>(std::floor(base.z())) - 1;
  // Offsets of the first cell's centre from the point, then per step along each axis.
  const double ox = (static_cast<double>(x0) + 0.5) * cell_m - point.x();
  const double oy = (static_cast<double>(y0) + 0.5) * cell_m - point.y();
  const double oz = (static_cast<double>(z0) + 0.5) * cell_m - point.z();
  const double reach2 = reach_m * reach_m;
  for (int c = 0; c < 27; ++c) {
    const int dx = c % 3, dy = (c / 3) % 3, dz = c / 9;
    const double cx_m = ox + dx * cell_m, cy_m = oy + dy * cell_m, cz_m = oz + dz * cell_m;
    if (std::abs(normal.x() * cx_m + normal.y() * cy_m + normal.z() * cz_m) > slab_m + half_depth) {
      continue;
    }
    // Distance from the point to the cell (the box of half-width cell/2 about its centre).
    const double h = 0.5 * cell_m;
    const double ex = std::max(std::abs(cx_m) - h, 0.0), ey = std::max(std::abs(cy_m) - h, 0.0),
                 ez = std::max(std::abs(cz_m) - h, 0.0);
    if (ex * ex + ey * ey + ez * ez > reach2) continue;
    const std::int64_t cx = x0 + dx, cy = y0 + dy, cz = z0 + dz;
    const std::uint64_t cell = HashCell(key, cx, cy, cz);
    const int count = PoissonCount(mean_per_cell, exp_minus_mean, cell);
    for (int m = 0; m < count; ++m) {
      const std::uint64_t feature = Mix(cell ^ (0xA24BAED4963EE407ull * (m + 1)));
      const Eigen::Vector3d centre((cx + Draw(feature, 0)) * cell_m,
                                   (cy + Draw(feature, 1)) * cell_m,
                                   (cz + Draw(feature, 2)) * cell_m);
      visit(feature, centre);
    }
  }
}

// Bins [2^k, 2^(k+1)) m of a population, longest first, between its bounds.
constexpr double kMaxMeanPerCell = 16.0;

}  // namespace

// ---- SurfaceHeight -----------------------------------------------------------------------------

SurfaceHeight::SurfaceHeight(const SurfaceDetailDesc& desc,
                             const std::string& body_key,
                             double mean_facet_m)
    : desc_(desc), body_seed_(Mix(desc.seed) ^ NameHash(body_key)) {
  finest_scale_m_ = std::numeric_limits<double>::infinity();
  const ReliefDesc& relief = desc.relief;
  if (relief.rms_height_m > 0) {
    const double longest = relief.max_wavelength_m.value_or(mean_facet_m);
    const double shortest = std::max(relief.min_wavelength_m, longest * 0x1.0p-30);
    // Octaves on a ladder of powers of two metres: the same octaves whatever the model.
    for (int k = static_cast<int>(std::floor(std::log2(longest))); std::ldexp(1.0, k) >= shortest;
         --k) {
      const double wavelength = std::ldexp(1.0, k);
      const std::uint64_t key =
          Mix(body_seed_ ^ (0x1000ull + static_cast<std::uint64_t>(k + 2000)));
      Octave octave{wavelength,
                    relief.rms_height_m * std::pow(wavelength / relief.wavelength_m, relief.hurst),
                    RandomRotation(key),
                    key};
      max_abs_height_m_ += 3.0 * octave.rms_m;
      finest_scale_m_ = std::min(finest_scale_m_, wavelength);
      octaves_.push_back(octave);
    }
  }
  if (desc.albedo.rms > 0) {
    const double longest = relief.max_wavelength_m.value_or(mean_facet_m);
    double sum2 = 0;
    for (int k = static_cast<int>(std::floor(std::log2(longest))), n = 0; n < 40; --k, ++n) {
      const double wavelength = std::ldexp(1.0, k);
      const std::uint64_t key =
          Mix(body_seed_ ^ (0x4000'0000ull + static_cast<std::uint64_t>(k + 2000)));
      const double rms = std::pow(wavelength / longest, desc.albedo.hurst);
      sum2 += rms * rms;
      albedo_octaves_.push_back({wavelength, rms, RandomRotation(key), key});
    }
    for (Octave& octave : albedo_octaves_) octave.rms_m /= std::sqrt(sum2);
  }
  const auto make_bins = [&](const PopulationDesc& population,
                             std::uint64_t tag,
                             std::vector<SizeBin>& bins,
                             const char* what) {
    if (!(population.density_per_m2 > 0)) return;
    const double largest = population.max_diameter_m.value_or(mean_facet_m);
    const double smallest = std::max(population.min_diameter_m, largest * 0x1.0p-30);
    bool capped = false;
    for (int k = static_cast<int>(std::floor(std::log2(largest)));
         std::ldexp(1.0, k + 1) > smallest;
         --k) {
      const double lo = std::max(std::ldexp(1.0, k), smallest);
      const double hi = std::min(std::ldexp(1.0, k + 1), largest);
      if (!(hi > lo)) continue;
      const double per_m2 = population.density_per_m2 *
                            (std::pow(lo, -population.slope) - std::pow(hi, -population.slope));
      SizeBin bin{lo, hi, hi, 0, 1, Mix(body_seed_ ^ (tag + static_cast<std::uint64_t>(k + 2000)))};
      // Centres fill a slab of thickness `lo` about the surface: per cell, per_m2 · cell³ / lo.
      bin.mean_per_cell = per_m2 * bin.cell_m * bin.cell_m * bin.cell_m / lo;
      if (bin.mean_per_cell > kMaxMeanPerCell) {
        capped = true;
        bin.mean_per_cell = kMaxMeanPerCell;
      }
      finest_scale_m_ = std::min(finest_scale_m_, lo);
      bin.exp_minus_mean = std::exp(-bin.mean_per_cell);
      bin.min_pow = std::pow(lo, -population.slope);
      bin.max_pow = std::pow(hi, -population.slope);
      bins.push_back(bin);
    }
    if (capped) {
      spdlog::warn(
          "{}: detail {} denser than {} per {} lattice cell are capped there (the "
          "size-frequency distribution is steeper than saturation allows)",
          body_key,
          what,
          kMaxMeanPerCell,
          "feature");
    }
  };
  make_bins(desc.craters, 0x2000'0000ull, crater_bins_, "craters");
  make_bins(desc.boulders, 0x3000'0000ull, rock_bins_, "boulders");
  // The largest crater and rock (overlaps add more; this estimate only widens the view test,
  // the frame's own extent is measured on its vertices).
  if (!crater_bins_.empty()) {
    const double d = crater_bins_.front().max_diameter_m;
    max_abs_height_m_ += d * (desc.craters.depth_to_diameter + desc.craters.rim_height_to_diameter);
  }
  if (!rock_bins_.empty()) {
    max_abs_height_m_ += desc.boulders.height_to_diameter * rock_bins_.front().max_diameter_m;
  }
  if (!std::isfinite(finest_scale_m_)) finest_scale_m_ = mean_facet_m;
}

double SurfaceHeight::Relief(const Eigen::Vector3d& point, double spacing_m) const {
  double height = 0;
  for (const Octave& octave : octaves_) {
    const double weight = ScaleWeight(octave.wavelength_m, spacing_m);
    if (weight <= 0) break;  // the rest are shorter still
    const Eigen::Vector3d q = octave.rotation * point / octave.wavelength_m;
    height += weight * octave.rms_m / kNoiseRms * GradientNoise(q, octave.key);
  }
  return height;
}

// One crater candidate `id` at `centre` of `bin` seen from `point`: adds its profile to `height`.
void SurfaceHeight::AddCrater(std::uint64_t id,
                              const Eigen::Vector3d& centre,
                              const SizeBin& bin,
                              const Eigen::Vector3d& point,
                              const Eigen::Vector3d& normal,
                              double spacing_m,
                              CraterState& state) const {
  const CraterPopulationDesc& p = desc_.craters;
  const Eigen::Vector3d d = centre - point;
  const double z = normal.dot(d);
  if (std::abs(z) > 0.5 * bin.min_diameter_m) return;  // not on this part of the surface
  const double diameter = PowerLawDiameter(Draw(id, 3), bin.min_pow, bin.max_pow, p.slope);
  const double radius = 0.5 * diameter;
  const double rho2 = std::max(0.0, d.squaredNorm() - z * z);
  if (rho2 >= 4.0 * radius * radius) return;
  const double weight = ScaleWeight(diameter, spacing_m);
  if (weight <= 0) return;
  const double r = std::sqrt(rho2) / radius;
  const double freshness = 0.25 + 0.75 * Draw(id, 4);  // degraded craters are shallower
  const double rim = p.rim_height_to_diameter * diameter * freshness;
  const double depth = p.depth_to_diameter * diameter * freshness;
  if (r < 1.0) {
    state.height += weight * (rim + depth * (r * r - 1.0));
  } else {
    // Ejecta falling off as r^−3, reaching zero at two radii.
    state.height += weight * rim * (1.0 / (r * r * r) - 0.125) / 0.875;
  }
  if (!state.feature) return;
  if (std::abs(r - 1.0) <= 0.1 && diameter < state.rim_diameter) {
    state.rim_diameter = diameter;
    state.feature->rim_id = id | 1;
  }
  if (r < 1.0 && diameter < state.inner_diameter) {
    state.inner_diameter = diameter;
    state.feature->kind = DetailFeature::Kind::kCrater;
    state.feature->id = id;
  }
}

double SurfaceHeight::Craters(const Eigen::Vector3d& point,
                              const Eigen::Vector3d& normal,
                              double spacing_m,
                              DetailFeature* feature) const {
  CraterState state;
  state.feature = feature;
  for (const SizeBin& bin : crater_bins_) {
    if (ScaleWeight(bin.max_diameter_m, spacing_m) <= 0) break;  // the rest are smaller
    ForEachCandidate(bin,
                     bin.max_diameter_m,  // a crater's ejecta end at one diameter
                     point,
                     normal,
                     [&](std::uint64_t id, const Eigen::Vector3d& centre) {
                       AddCrater(id, centre, bin, point, normal, spacing_m, state);
                     });
  }
  return state.height;
}

// Height above the local surface, at `point`, of rock `id` whose candidate centre is `centre`
// (0 where the rock is not). The rock is a convex polytope fixed in the body frame: a box of
// random proportions and orientation with four corners cut off, bigger rocks a little more
// equant. Its centre sits below the candidate's foot on the surface so that the top of its
// column stands `exposed` high; the rest is buried.
double SurfaceHeight::RockHeight(std::uint64_t id,
                                 const Eigen::Vector3d& centre,
                                 const SizeBin& bin,
                                 const Eigen::Vector3d& point,
                                 const Eigen::Vector3d& normal,
                                 double* diameter_out) const {
  const Eigen::Vector3d d = centre - point;
  const double z = normal.dot(d);
  if (std::abs(z) > 0.5 * bin.min_diameter_m) return 0;
  const double diameter =
      PowerLawDiameter(Draw(id, 3), bin.min_pow, bin.max_pow, desc_.boulders.slope);
  *diameter_out = diameter;
  const double radius = 0.5 * diameter;
  const Eigen::Vector3d horizontal = d - z * normal;  // from the point to below the centre
  if (horizontal.squaredNorm() >= 3.0 * radius * radius) return 0;
  const Eigen::Matrix3d axes = RandomRotation(Mix(id ^ 0x5851F42D4C957F2Dull));
  const double flatten =
      0.45 + 0.4 * Draw(id, 5) + 0.1 * std::min(1.0, diameter / bin.max_diameter_m);
  constexpr int kPlanes = 10;
  Eigen::Vector3d plane_normal[kPlanes];
  double plane_offset[kPlanes];
  for (int a = 0; a < 3; ++a) {
    const double extent = radius * (a == 2 ? flatten : 0.75 + 0.25 * Draw(id, 6 + a));
    plane_normal[2 * a] = axes.col(a);
    plane_normal[2 * a + 1] = -axes.col(a);
    plane_offset[2 * a] = extent * (0.8 + 0.2 * Draw(id, 9 + a));
    plane_offset[2 * a + 1] = extent * (0.8 + 0.2 * Draw(id, 12 + a));
  }
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d corner(
        Draw(id, 15 + 3 * c) - 0.5, Draw(id, 16 + 3 * c) - 0.5, Draw(id, 17 + 3 * c) - 0.5);
    plane_normal[6 + c] = (axes * corner).normalized();
    plane_offset[6 + c] = radius * (0.55 + 0.3 * Draw(id, 30 + c));
  }
  // The box's highest point along the normal: the rock's top stands at most `exposed` high
  // (lower where a cut corner was the top).
  double box_top = 0;
  for (int a = 0; a < 3; ++a) {
    const double up = plane_normal[2 * a].dot(normal);
    box_top += up > 0 ? up * plane_offset[2 * a] : -up * plane_offset[2 * a + 1];
  }
  const double exposed = desc_.boulders.height_to_diameter * diameter * (0.6 + 0.4 * Draw(id, 35));
  const double centre_height = exposed - box_top;
  // The polytope's interval on the vertical line through the point.
  double top = std::numeric_limits<double>::infinity();
  double bottom = -top;
  for (int i = 0; i < kPlanes; ++i) {
    const double up = plane_normal[i].dot(normal);
    const double limit = plane_offset[i] + plane_normal[i].dot(horizontal);
    if (up > 1e-9) {
      top = std::min(top, centre_height + limit / up);
    } else if (up < -1e-9) {
      bottom = std::max(bottom, centre_height + limit / up);
    } else if (limit < 0) {
      return 0;  // outside a vertical face
    }
  }
  return top > bottom && top > 0 ? top : 0;
}

double SurfaceHeight::Rocks(const Eigen::Vector3d& point,
                            const Eigen::Vector3d& normal,
                            double spacing_m,
                            DetailFeature* feature) const {
  double highest = 0;
  for (const SizeBin& bin : rock_bins_) {
    if (ScaleWeight(bin.max_diameter_m, spacing_m) <= 0) break;
    ForEachCandidate(bin,
                     std::sqrt(0.75) * bin.max_diameter_m,  // a rock's box corner, √3 R
                     point,
                     normal,
                     [&](std::uint64_t id, const Eigen::Vector3d& centre) {
                       double diameter = 0;
                       const double top = RockHeight(id, centre, bin, point, normal, &diameter);
                       if (!(top > 0)) return;
                       const double h = ScaleWeight(diameter, spacing_m) * top;
                       if (!(h > highest)) return;
                       highest = h;
                       if (feature) {
                         feature->kind = DetailFeature::Kind::kBoulder;
                         feature->id = id;
                         feature->prominent = diameter >= 0.5 * rock_bins_.front().max_diameter_m;
                       }
                     });
  }
  return highest;
}

double SurfaceHeight::AlbedoFactor(const Eigen::Vector3d& point,
                                   double footprint_m,
                                   const DetailFeature* feature) const {
  const AlbedoVariationDesc& a = desc_.albedo;
  double exponent = 0;
  if (a.rms > 0) {
    double n = 0;
    for (const Octave& octave : albedo_octaves_) {
      const double weight = ScaleWeight(octave.wavelength_m, footprint_m);
      if (weight <= 0) break;
      n += weight * octave.rms_m / kNoiseRms *
           GradientNoise(octave.rotation * point / octave.wavelength_m, octave.key);
    }
    exponent += a.rms * n - 0.5 * a.rms * a.rms;
  }
  if (a.rock_rms > 0 && feature && feature->kind == DetailFeature::Kind::kBoulder) {
    // A normal variate of the rock's own (Box–Muller on two of its draws).
    const double u1 = std::max(Draw(feature->id, 40), 1e-300), u2 = Draw(feature->id, 41);
    const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    exponent += a.rock_rms * g - 0.5 * a.rock_rms * a.rock_rms;
  }
  return std::exp(exponent);
}

double SurfaceHeight::Height(const Eigen::Vector3d& point,
                             const Eigen::Vector3d& normal,
                             double spacing_m,
                             DetailFeature* feature) const {
  if (feature) *feature = {};
  double height = Relief(point, spacing_m);
  if (!crater_bins_.empty()) height += Craters(point, normal, spacing_m, feature);
  if (!rock_bins_.empty()) {
    DetailFeature rock;
    const double rock_height = Rocks(point, normal, spacing_m, feature ? &rock : nullptr);
    if (rock_height > 0) {
      height += rock_height;
      if (feature) {  // a rock hides the crater under it, rim included
        rock.rim_id = 0;
        *feature = rock;
      }
    }
  }
  return height;
}

// ---- Tessellation ------------------------------------------------------------------------------

MeshEdges BuildMeshEdges(const TriangleMesh& mesh) {
  MeshEdges out;
  std::map<std::pair<int, int>, int> index;
  out.face_edges.resize(mesh.NumFaces());
  const auto edge_of = [&](int a, int b) {
    const std::pair<int, int> key(std::min(a, b), std::max(a, b));
    const auto [it, inserted] = index.emplace(key, static_cast<int>(out.edges.size()));
    if (inserted) out.edges.push_back({key.first, key.second});
    return it->second;
  };
  for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
    const Eigen::Vector3i& v = mesh.faces[f];
    out.face_edges[f] = {edge_of(v[0], v[1]), edge_of(v[0], v[2]), edge_of(v[1], v[2])};
  }
  return out;
}

namespace {

// Points of a model face (A, B, C) are named by integer barycentric coordinates (i, j) at
// resolution kGrid: A + (i/kGrid)(B − A) + (j/kGrid)(C − A). Splitting halves coordinates, so
// a face can be refined kMaxDepth times.
constexpr int kMaxDepth = 20;
constexpr std::int64_t kGrid = std::int64_t{1} << kMaxDepth;

struct GridPoint {
  std::int64_t i = 0, j = 0;
};

}  // namespace

bool DetailView::SeesSphere(const Eigen::Vector3d& centre, double radius) const {
  const Eigen::Vector3d to = centre - camera_in_body;
  const double distance = to.norm();
  if (distance <= radius) return true;
  if (!side_normals.empty()) {
    for (std::size_t i = 0; i < side_normals.size(); ++i) {
      if (side_normals[i].dot(to) < -radius - side_margins[i] * distance) return false;
    }
    return true;
  }
  const double angle = std::acos(std::clamp(to.dot(axis_in_body) / distance, -1.0, 1.0));
  return angle <= half_angle_rad + std::asin(radius / distance);
}

namespace {

// Faces that face the camera, or nearly (detail stands out of a face seen at grazing
// incidence), mark themselves and their edges: the others stay coarse, hidden behind the body's
// near side. Facing is decided on the model alone, so both faces of an edge agree on the edge.
void MarkFront(const TriangleMesh& base,
               const MeshEdges& edges,
               const DetailView& view,
               std::vector<char>& front_faces,
               std::vector<char>& front_edges) {
  front_faces.assign(base.NumFaces(), 0);
  front_edges.assign(edges.edges.size(), 0);
  for (std::size_t f = 0; f < base.NumFaces(); ++f) {
    const Eigen::Vector3i& v = base.faces[f];
    const Eigen::Vector3d a = base.vertices_m[v[0]].cast<double>();
    const Eigen::Vector3d n =
        (base.vertices_m[v[1]].cast<double>() - a).cross(base.vertices_m[v[2]].cast<double>() - a);
    const Eigen::Vector3d to_camera = view.camera_in_body - a;
    if (n.dot(to_camera) < -0.25 * n.norm() * to_camera.norm()) continue;
    front_faces[f] = 1;
    for (const int e : edges.face_edges[f]) front_edges[static_cast<std::size_t>(e)] = 1;
  }
}

// Everything one frame's tessellation reads.
struct TessellationInput {
  const TriangleMesh& base;
  const std::vector<Eigen::Vector3f>& normals;
  const MeshEdges& edges;
  const SurfaceHeight& height;
  const DetailView& view;
  std::vector<char> front_faces, front_edges;
  double spacing_per_m = 0;  // vertex spacing per metre of range
};

// Segments are split beyond this many spacings: halving then leaves pieces between 0.7 and
// 1.4 spacings, one spacing on (geometric) average.
constexpr double kSplitSpacings = 1.4;

// Where a grid point of face f lies: on a model edge (named by its edge and its position k/kGrid
// from the edge's lower vertex), at a model vertex, or inside the face.
struct PointKey {
  enum class Kind { kCorner, kEdge, kInner } kind = Kind::kInner;
  int index = 0;       // corner: model vertex; edge: model edge
  std::int64_t k = 0;  // edge: position from its lower vertex
};

PointKey KeyOf(const TessellationInput& in, std::size_t f, const GridPoint& p) {
  const Eigen::Vector3i& v = in.base.faces[f];
  if (p.i == 0 && p.j == 0) return {PointKey::Kind::kCorner, v[0], 0};
  if (p.i == kGrid) return {PointKey::Kind::kCorner, v[1], 0};
  if (p.j == kGrid) return {PointKey::Kind::kCorner, v[2], 0};
  const auto& fe = in.edges.face_edges[f];
  int edge = -1, from = 0;
  std::int64_t along = 0;
  if (p.j == 0) {
    edge = fe[0], from = v[0], along = p.i;
  } else if (p.i == 0) {
    edge = fe[1], from = v[0], along = p.j;
  } else if (p.i + p.j == kGrid) {
    edge = fe[2], from = v[1], along = p.j;
  } else {
    return {PointKey::Kind::kInner, 0, 0};
  }
  const int lower = in.edges.edges[static_cast<std::size_t>(edge)][0];
  return {PointKey::Kind::kEdge, edge, from == lower ? along : kGrid - along};
}

// A grid point's place on the model's surface and its interpolated (not normalised) normal.
// Points of a model edge are placed from that edge's endpoints alone, lower index first, so
// both faces of the edge compute the same bits.
void BasePoint(const TessellationInput& in,
               std::size_t f,
               const GridPoint& p,
               const PointKey& key,
               Eigen::Vector3d& point,
               Eigen::Vector3d& normal) {
  const auto vertex = [&](int v) {
    return in.base.vertices_m[static_cast<std::size_t>(v)].cast<double>();
  };
  const auto vertex_normal = [&](int v) {
    return in.normals[static_cast<std::size_t>(v)].cast<double>();
  };
  if (key.kind == PointKey::Kind::kCorner) {
    point = vertex(key.index);
    normal = vertex_normal(key.index);
    return;
  }
  if (key.kind == PointKey::Kind::kEdge) {
    const auto [lo, hi] = in.edges.edges[static_cast<std::size_t>(key.index)];
    const double t = static_cast<double>(key.k) / static_cast<double>(kGrid);
    point = vertex(lo) + t * (vertex(hi) - vertex(lo));
    normal = vertex_normal(lo) + t * (vertex_normal(hi) - vertex_normal(lo));
    return;
  }
  const Eigen::Vector3i& v = in.base.faces[f];
  const double u = static_cast<double>(p.i) / static_cast<double>(kGrid);
  const double w = static_cast<double>(p.j) / static_cast<double>(kGrid);
  point = vertex(v[0]) + u * (vertex(v[1]) - vertex(v[0])) + w * (vertex(v[2]) - vertex(v[0]));
  normal = vertex_normal(v[0]) + u * (vertex_normal(v[1]) - vertex_normal(v[0])) +
           w * (vertex_normal(v[2]) - vertex_normal(v[0]));
}

// How far the segment between grid points p and q of face f (base points a and b, as
// BasePoint places them) is beyond its split threshold: its length over kSplitSpacings vertex
// spacings at its nearest point (split when > 1), or 0 when it is not to be split at all (out of
// view, facing away, at the grid's resolution, finer than any detail). On a model edge it
// depends on the edge's own points and facing only (BasePoint places them from the edge alone,
// and every step below is symmetric in a and b), so both faces agree and the surface has no
// crack; inside the face, on the face.
double SplitRatio(const TessellationInput& in,
                  std::size_t f,
                  const GridPoint& p,
                  const GridPoint& q,
                  const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b) {
  if (((p.i + q.i) | (p.j + q.j)) & 1) return 0;  // at the grid's resolution
  // On a model edge when both ends are (a corner is on two; the segment is on the common one).
  const bool on_ab = p.j == 0 && q.j == 0, on_ac = p.i == 0 && q.i == 0;
  const bool on_bc = p.i + p.j == kGrid && q.i + q.j == kGrid;
  if (on_ab || on_ac || on_bc) {
    const int edge = in.edges.face_edges[f][on_ab ? 0 : (on_ac ? 1 : 2)];
    if (!in.front_edges[static_cast<std::size_t>(edge)]) return 0;
  } else if (!in.front_faces[f]) {
    return 0;
  }
  const double length = (b - a).norm();
  if (length < 0.5 * in.height.FinestScale()) return 0;  // nothing finer to carry
  const Eigen::Vector3d mid = 0.5 * (a + b);
  if (!in.view.SeesSphere(mid, 0.5 * length + in.height.MaxAbsHeight())) return 0;
  const double nearest = std::min({(a - in.view.camera_in_body).norm(),
                                   (b - in.view.camera_in_body).norm(),
                                   (mid - in.view.camera_in_body).norm()});
  return length / (kSplitSpacings * in.spacing_per_m * nearest);
}

// A vertex just split off a segment (parents a, b) is `t` of the way from the segment's middle to
// its own place; its shading normal follows the same way (t = 1: none).
struct Morph {
  int a = -1, b = -1;
  float t = 1;
};

// One face's share of the amplified surface: its points (keys and displaced positions) and
// triangles in local indices.
struct FacePatch {
  std::vector<PointKey> keys;
  std::vector<GridPoint> grid;
  std::vector<Eigen::Vector3d> base_points;  // on the model's face (BasePoint)
  std::vector<Eigen::Vector3f> positions;    // displaced, relative to the surface's origin
  std::vector<DetailFeature> features;
  std::vector<Morph> morphs;  // local indices of the parents
  std::vector<Eigen::Vector3i> triangles;
};

class FaceTessellator {
 public:
  FaceTessellator(const TessellationInput& in, std::size_t f, const Eigen::Vector3d& origin)
      : in_(in), f_(f), origin_(origin) {}

  FacePatch Run() {
    const int a = Point({0, 0}), b = Point({kGrid, 0}), c = Point({0, kGrid});
    Refine(a, b, c, 0);
    return std::move(patch_);
  }

 private:
  // The point at grid position p (a corner of the face, or, with `parent`, the midpoint of the
  // segment (parent[0], parent[1]) split at ratio `ratio`).
  int Point(const GridPoint& p, const int* parent = nullptr, double ratio = 0) {
    const std::uint64_t id =
        (static_cast<std::uint64_t>(p.i) << 32) | static_cast<std::uint64_t>(p.j);
    const auto [it, inserted] = local_.emplace(id, static_cast<int>(patch_.keys.size()));
    if (!inserted) return it->second;
    const PointKey key = KeyOf(in_, f_, p);
    Eigen::Vector3d point, normal;
    BasePoint(in_, f_, p, key, point, normal);
    normal.normalize();
    const double spacing = in_.spacing_per_m * (point - in_.view.camera_in_body).norm();
    DetailFeature feature;
    const double h = in_.height.Height(point, normal, spacing, &feature);
    patch_.keys.push_back(key);
    patch_.grid.push_back(p);
    patch_.base_points.push_back(point);
    Eigen::Vector3d position = point + h * normal - origin_;
    Morph morph;
    if (parent != nullptr && ratio < 2.0) {
      // Morphs from the middle of its segment (just split) to its own height (split at twice
      // the spacing), so that a split changes nothing at once: no popping as the range changes.
      // The segment and its ends are the same from both faces of a model edge.
      const Eigen::Vector3d middle =
          0.5 * (patch_.positions[static_cast<std::size_t>(parent[0])].cast<double>() +
                 patch_.positions[static_cast<std::size_t>(parent[1])].cast<double>());
      const double t = std::clamp(ratio - 1.0, 0.0, 1.0);
      position = middle + t * (position - middle);
      morph = {parent[0], parent[1], static_cast<float>(t)};
    }
    patch_.morphs.push_back(morph);
    patch_.positions.push_back(position.cast<float>());
    patch_.features.push_back(feature);
    return it->second;
  }
  int MidPoint(int a, int b, double ratio) {
    const int parent[2] = {a, b};
    return Point(Mid(a, b), parent, ratio);
  }
  GridPoint Mid(int p, int q) const {
    const GridPoint& a = patch_.grid[static_cast<std::size_t>(p)];
    const GridPoint& b = patch_.grid[static_cast<std::size_t>(q)];
    return {(a.i + b.i) / 2, (a.j + b.j) / 2};
  }
  double Ratio(int p, int q) const {
    const auto i = static_cast<std::size_t>(p), j = static_cast<std::size_t>(q);
    return SplitRatio(
        in_, f_, patch_.grid[i], patch_.grid[j], patch_.base_points[i], patch_.base_points[j]);
  }
  // Triangle (a, b, c), counter-clockwise: split the edges that ask for it (1, 2 or 3 of them),
  // refine the pieces.
  void Refine(int a, int b, int c, int depth) {
    const double rab = Ratio(a, b), rbc = Ratio(b, c), rca = Ratio(c, a);
    const bool ab = rab > 1, bc = rbc > 1, ca = rca > 1;
    const int splits = ab + bc + ca;
    if (splits == 0 || depth >= 3 * kMaxDepth) {
      patch_.triangles.emplace_back(a, b, c);
      return;
    }
    if (splits == 3) {
      const int mab = MidPoint(a, b, rab), mbc = MidPoint(b, c, rbc), mca = MidPoint(c, a, rca);
      Refine(a, mab, mca, depth + 1);
      Refine(mab, b, mbc, depth + 1);
      Refine(mca, mbc, c, depth + 1);
      Refine(mab, mbc, mca, depth + 1);
      return;
    }
    // Rotate so that the split edges come first: (a, b) is split; with two, (b, c) too.
    if (splits == 1) {
      if (bc) return RefineOne(b, c, a, rbc, depth);
      if (ca) return RefineOne(c, a, b, rca, depth);
      return RefineOne(a, b, c, rab, depth);
    }
    if (!ab) return RefineTwo(b, c, a, rbc, rca, depth);
    if (!bc) return RefineTwo(c, a, b, rca, rab, depth);
    return RefineTwo(a, b, c, rab, rbc, depth);
  }
  void RefineOne(int a, int b, int c, double rab, int depth) {  // (a, b) split
    const int m = MidPoint(a, b, rab);
    Refine(a, m, c, depth + 1);
    Refine(m, b, c, depth + 1);
  }
  // (a, b) and (b, c) split.
  void RefineTwo(int a, int b, int c, double rab, double rbc, int depth) {
    const int mab = MidPoint(a, b, rab), mbc = MidPoint(b, c, rbc);
    Refine(mab, b, mbc, depth + 1);
    // The quad (a, mab, mbc, c) along a fixed diagonal (inside the face: no neighbour depends
    // on it). Not the shorter one: that choice would flip as the points morph, and pop.
    Refine(a, mab, mbc, depth + 1);
    Refine(a, mbc, c, depth + 1);
  }

  const TessellationInput& in_;
  std::size_t f_;
  Eigen::Vector3d origin_;
  FacePatch patch_;
  std::unordered_map<std::uint64_t, int> local_;
};

// Texture coordinates of a patch point from its face's corners (a model's UV seams run along
// its edges, so each face keeps its own).
Eigen::Vector2f PatchTexcoord(const TriangleMesh& base, std::size_t f, const GridPoint& p) {
  const Eigen::Vector3i& tc = base.face_texcoords[f];
  if (tc.minCoeff() < 0) return Eigen::Vector2f::Zero();
  const float u = static_cast<float>(static_cast<double>(p.i) / kGrid);
  const float w = static_cast<float>(static_cast<double>(p.j) / kGrid);
  const Eigen::Vector2f& a = base.texcoords[tc[0]];
  return a + u * (base.texcoords[tc[1]] - a) + w * (base.texcoords[tc[2]] - a);
}

// Joins the patches into one mesh: model vertices keep their indices, a model edge's points are
// shared by its two faces, inner points are the face's own.
void JoinPatches(const TriangleMesh& base,
                 std::vector<FacePatch>& patches,
                 AmplifiedSurface& out,
                 std::vector<Morph>& morphs) {
  auto mesh = std::make_shared<TriangleMesh>();
  const std::size_t corners = base.NumVertices();
  mesh->vertices_m.assign(corners, Eigen::Vector3f::Zero());
  morphs.assign(corners, Morph{});
  out.vertex_features.assign(corners, DetailFeature{});
  std::unordered_map<std::uint64_t, int> edge_points;
  const bool textured = base.HasTexcoords();
  for (std::size_t f = 0; f < patches.size(); ++f) {
    FacePatch& patch = patches[f];
    std::vector<int> global(patch.keys.size());
    std::vector<int> texcoord(patch.keys.size(), -1);
    for (std::size_t k = 0; k < patch.keys.size(); ++k) {
      const PointKey& key = patch.keys[k];
      int index = -1;
      if (key.kind == PointKey::Kind::kCorner) {
        index = key.index;
        mesh->vertices_m[static_cast<std::size_t>(index)] = patch.positions[k];
        out.vertex_features[static_cast<std::size_t>(index)] = patch.features[k];
      } else {
        bool fresh = true;
        if (key.kind == PointKey::Kind::kEdge) {
          const std::uint64_t id =
              static_cast<std::uint64_t>(key.index) * static_cast<std::uint64_t>(kGrid + 1) +
              static_cast<std::uint64_t>(key.k);
          const auto [it, inserted] =
              edge_points.emplace(id, static_cast<int>(mesh->vertices_m.size()));
          index = it->second;
          fresh = inserted;
        } else {
          index = static_cast<int>(mesh->vertices_m.size());
        }
        if (fresh) {
          mesh->vertices_m.push_back(patch.positions[k]);
          out.vertex_features.push_back(patch.features[k]);
          Morph morph = patch.morphs[k];
          if (morph.t < 1)
            morph = {global[static_cast<std::size_t>(morph.a)],
                     global[static_cast<std::size_t>(morph.b)],
                     morph.t};
          morphs.push_back(morph);
        }
      }
      global[k] = index;
      if (textured) {
        texcoord[k] = static_cast<int>(mesh->texcoords.size());
        mesh->texcoords.push_back(PatchTexcoord(base, f, patch.grid[k]));
      }
    }
    const bool has_uv = textured && base.face_texcoords[f].minCoeff() >= 0;
    for (const Eigen::Vector3i& t : patch.triangles) {
      mesh->faces.emplace_back(global[t[0]], global[t[1]], global[t[2]]);
      out.base_face.push_back(static_cast<unsigned>(f));
      if (textured) {
        mesh->face_texcoords.push_back(
            has_uv ? Eigen::Vector3i(texcoord[t[0]], texcoord[t[1]], texcoord[t[2]])
                   : Eigen::Vector3i(-1, -1, -1));
      }
      if (base.HasGroups()) mesh->face_groups.push_back(base.face_groups[f]);
    }
    patch = FacePatch{};  // free as we go
  }
  mesh->group_names = base.group_names;
  out.mesh = std::move(mesh);
}

}  // namespace

AmplifiedSurface AmplifySurface(const TriangleMesh& base,
                                const std::vector<Eigen::Vector3f>& base_normals,
                                const MeshEdges& edges,
                                const SurfaceHeight& height,
                                const DetailView& view) {
  if (base_normals.size() != base.NumVertices() || edges.face_edges.size() != base.NumFaces()) {
    throw std::logic_error("AmplifySurface: normals or edges do not match the mesh");
  }
  TessellationInput in{base, base_normals, edges, height, view, {}, {}, 0.0};
  MarkFront(base, edges, view, in.front_faces, in.front_edges);
  AmplifiedSurface out;
  // The model vertex nearest the camera: the origin of the float vertices.
  double nearest_d2 = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& v : base.vertices_m) {
    const double d2 = (v.cast<double>() - view.camera_in_body).squaredNorm();
    if (d2 < nearest_d2) nearest_d2 = d2, out.origin_m = v.cast<double>();
  }
  const std::int64_t budget = height.desc().max_triangles;
  std::vector<Morph> morphs;
  for (int attempt = 0;; ++attempt) {
    in.spacing_per_m = height.desc().spacing_px * out.spacing_scale * view.pixel_angle_rad;
    std::vector<FacePatch> patches(base.NumFaces());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, base.NumFaces(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t f = range.begin(); f < range.end(); ++f) {
                          patches[f] = FaceTessellator(in, f, out.origin_m).Run();
                        }
                      });
    std::int64_t triangles = 0;
    for (const FacePatch& patch : patches)
      triangles += static_cast<std::int64_t>(patch.triangles.size());
    if (triangles > budget && attempt < 8) {
      out.spacing_scale *=
          1.1 * std::sqrt(static_cast<double>(triangles) / static_cast<double>(budget));
      continue;
    }
    out.triangles_per_face = static_cast<double>(triangles) / static_cast<double>(base.NumFaces());
    JoinPatches(base, patches, out, morphs);
    break;
  }
  out.vertex_normals = render_detail::VertexNormals(*out.mesh);
  // Morphing vertices' normals from their segment's (parents come first): at t = 0 the
  // interpolated normal field is the one before the split, unnormalised as shading interpolates.
  for (std::size_t v = 0; v < morphs.size(); ++v) {
    const Morph& m = morphs[v];
    if (!(m.t < 1)) continue;
    const Eigen::Vector3f middle = 0.5f * (out.vertex_normals[static_cast<std::size_t>(m.a)] +
                                           out.vertex_normals[static_cast<std::size_t>(m.b)]);
    out.vertex_normals[v] = middle + m.t * (out.vertex_normals[v] - middle);
  }
  double radius2 = 0;
  for (const Eigen::Vector3f& v : out.mesh->vertices_m) {
    radius2 = std::max(radius2, (v.cast<double>() + out.origin_m).squaredNorm());
  }
  out.bounding_radius_m = std::sqrt(radius2);
  out.refined = out.mesh->NumFaces() > base.NumFaces();
  return out;
}

}  // namespace celestim
