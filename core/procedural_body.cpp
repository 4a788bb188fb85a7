// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/procedural_body.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <map>
#include <numeric>
#include <random>
#include <sstream>
#include <utility>
#include <vector>

#include "core/errors.h"

// Bit-for-bit reproducibility: everything below uses only +, -, *, /, sqrt and floor, which
// IEEE 754 rounds exactly the same everywhere, never sin/cos/exp/log/pow, whose last bit differs
// between C libraries.

namespace celestim {
namespace {

constexpr int kMaxFrequency = 2000;

// ---------------------------------------------------------------------------------------------
// Geodesic sphere

constexpr double kPhi = 1.6180339887498948482;  // golden ratio

constexpr double kIcosahedronVertices[12][3] = {
    {-1, kPhi, 0},
    {1, kPhi, 0},
    {-1, -kPhi, 0},
    {1, -kPhi, 0},
    {0, -1, kPhi},
    {0, 1, kPhi},
    {0, -1, -kPhi},
    {0, 1, -kPhi},
    {kPhi, 0, -1},
    {kPhi, 0, 1},
    {-kPhi, 0, -1},
    {-kPhi, 0, 1},
};

// Counter-clockwise seen from outside.
constexpr int kIcosahedronFaces[20][3] = {
    {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1},
};

// A geodesic sphere with unit direction vectors in double precision, shared by the exact sphere
// and the displaced asteroid.
struct UnitGeodesic {
  std::vector<Eigen::Vector3d> directions;
  std::vector<Eigen::Vector3i> faces;
};

class GeodesicBuilder {
 public:
  explicit GeodesicBuilder(int frequency) : f_(frequency) {
    for (const auto& v : kIcosahedronVertices) {
      corners_.push_back(Eigen::Vector3d(v[0], v[1], v[2]).normalized());
    }
  }

  UnitGeodesic Build() {
    const std::size_t n = static_cast<std::size_t>(f_);
    result_.directions.reserve(10 * n * n + 2);
    result_.directions.insert(result_.directions.end(), corners_.begin(), corners_.end());
    result_.faces.reserve(20 * n * n);
    grid_.resize((n + 1) * (n + 2) / 2);
    for (const auto& face : kIcosahedronFaces) SubdivideFace(face[0], face[1], face[2]);
    return std::move(result_);
  }

 private:
  // Grid point (i, j) of a face (a, b, c) is ((f - i - j) a + i b + j c) / f: i steps towards b,
  // j towards c. Row j holds i = 0 .. f - j.
  std::size_t GridIndex(int i, int j) const {
    return static_cast<std::size_t>(j) * (f_ + 1) - static_cast<std::size_t>(j) * (j - 1) / 2 + i;
  }

  int AddDirection(const Eigen::Vector3d& point) {
    result_.directions.push_back(point.normalized());
    return static_cast<int>(result_.directions.size()) - 1;
  }

  // The vertex `t` steps of f along the icosahedron edge from corner u to corner w. Each edge's
  // f - 1 inner vertices are made once, from its lower- to its higher-numbered corner, so the
  // two faces along an edge share them and the mesh is closed.
  int EdgeVertex(int u, int w, int t) {
    const std::pair<int, int> key(std::min(u, w), std::max(u, w));
    auto [it, inserted] = edge_start_.try_emplace(key, 0);
    if (inserted) {
      it->second = static_cast<int>(result_.directions.size());
      for (int s = 1; s < f_; ++s) {
        AddDirection(double(f_ - s) * corners_[key.first] + double(s) * corners_[key.second]);
      }
    }
    return it->second + (u < w ? t : f_ - t) - 1;
  }

  int GridVertex(int a, int b, int c, int i, int j) {
    if (i == 0 && j == 0) return a;
    if (i == f_) return b;
    if (j == f_) return c;
    if (j == 0) return EdgeVertex(a, b, i);
    if (i == 0) return EdgeVertex(a, c, j);
    if (i + j == f_) return EdgeVertex(b, c, j);
    return AddDirection(double(f_ - i - j) * corners_[a] + double(i) * corners_[b] +
                        double(j) * corners_[c]);
  }

  void SubdivideFace(int a, int b, int c) {
    for (int j = 0; j <= f_; ++j) {
      for (int i = 0; i + j <= f_; ++i) grid_[GridIndex(i, j)] = GridVertex(a, b, c, i, j);
    }
    // Both triangle kinds keep the winding of (a, b, c): f(f+1)/2 "up" plus f(f-1)/2 "down".
    for (int j = 0; j < f_; ++j) {
      for (int i = 0; i + j < f_; ++i) {
        result_.faces.emplace_back(
            grid_[GridIndex(i, j)], grid_[GridIndex(i + 1, j)], grid_[GridIndex(i, j + 1)]);
        if (i + j + 1 < f_) {
          result_.faces.emplace_back(grid_[GridIndex(i + 1, j)],
                                     grid_[GridIndex(i + 1, j + 1)],
                                     grid_[GridIndex(i, j + 1)]);
        }
      }
    }
  }

  const int f_;
  std::vector<Eigen::Vector3d> corners_;
  std::map<std::pair<int, int>, int> edge_start_;
  std::vector<int> grid_;
  UnitGeodesic result_;
};

// ---------------------------------------------------------------------------------------------
// Random numbers

// SplitMix64 finaliser: derives independent streams (noise, craters) from one seed, so that
// changing the number of craters does not change the noise.
std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + stream * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from the top 53 bits.
double UniformDouble(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform in [0, 1)^3. The draws are sequenced one by one: the evaluation order of function
// arguments differs between compilers.
Eigen::Vector3d UniformVector(std::mt19937_64& rng) {
  const double x = UniformDouble(rng);
  const double y = UniformDouble(rng);
  const double z = UniformDouble(rng);
  return {x, y, z};
}

// Uniform direction: rejection sampling in the cube avoids trigonometric functions.
Eigen::Vector3d UniformDirection(std::mt19937_64& rng) {
  while (true) {
    const Eigen::Vector3d p = 2 * UniformVector(rng) - Eigen::Vector3d::Ones();
    const double norm_squared = p.squaredNorm();
    if (norm_squared <= 1.0 && norm_squared > 1e-6) return p / std::sqrt(norm_squared);
  }
}

// ratio^u for u in [0, 1), from 32 bits of u: ratio^u is the product of ratio^(2^-k) over the set
// bits k, and ratio^(2^-k) is k repeated square roots. Replaces std::pow (see top of file).
double PowerOfFraction(double ratio, double u) {
  double result = 1.0;
  double root = ratio;
  for (int k = 1; k <= 32; ++k) {
    root = std::sqrt(root);
    u *= 2;
    if (u >= 1) {
      result *= root;
      u -= 1;
    }
  }
  return result;
}

// sin(x) by its Taylor series, accurate to double precision for |x| <= 1 (all it is used for).
double SinSmall(double x) {
  double term = x;
  double sum = x;
  for (int n = 1; n <= 10; ++n) {
    term *= -x * x / ((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}

// Chord length between two unit vectors an arc `angle` apart.
double ChordOfArc(double angle) { return 2 * SinSmall(angle / 2); }

// ---------------------------------------------------------------------------------------------
// Gradient noise (Perlin's improved noise, 2002) with a seeded permutation

class GradientNoise {
 public:
  explicit GradientNoise(std::mt19937_64& rng) {
    std::array<int, 256> permutation;
    std::iota(permutation.begin(), permutation.end(), 0);
    // Fisher-Yates with raw engine output; the modulo bias (< 2^-56) does not matter here.
    for (int i = 255; i > 0; --i) {
      std::swap(permutation[i], permutation[rng() % static_cast<std::uint64_t>(i + 1)]);
    }
    for (int i = 0; i < 512; ++i) hash_[i] = permutation[i & 255];
  }

  // In about [-1, 1]; zero at integer lattice points.
  double operator()(double x, double y, double z) const {
    const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const int xi = static_cast<int>(fx) & 255, yi = static_cast<int>(fy) & 255,
              zi = static_cast<int>(fz) & 255;
    x -= fx;
    y -= fy;
    z -= fz;
    const double u = Fade(x), v = Fade(y), w = Fade(z);
    const int a = hash_[xi] + yi, aa = hash_[a] + zi, ab = hash_[a + 1] + zi;
    const int b = hash_[xi + 1] + yi, ba = hash_[b] + zi, bb = hash_[b + 1] + zi;
    const double near_z =
        Lerp(v,
             Lerp(u, Grad(hash_[aa], x, y, z), Grad(hash_[ba], x - 1, y, z)),
             Lerp(u, Grad(hash_[ab], x, y - 1, z), Grad(hash_[bb], x - 1, y - 1, z)));
    const double far_z = Lerp(
        v,
        Lerp(u, Grad(hash_[aa + 1], x, y, z - 1), Grad(hash_[ba + 1], x - 1, y, z - 1)),
        Lerp(u, Grad(hash_[ab + 1], x, y - 1, z - 1), Grad(hash_[bb + 1], x - 1, y - 1, z - 1)));
    return Lerp(w, near_z, far_z);
  }

 private:
  static double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
  static double Lerp(double t, double a, double b) { return a + t * (b - a); }
  // One of 12 edge-of-cube gradients, picked by the hash.
  static double Grad(int hash, double x, double y, double z) {
    const int h = hash & 15;
    const double u = h < 8 ? x : y;
    const double v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) == 0 ? u : -u) + ((h & 2) == 0 ? v : -v);
  }

  std::array<int, 512> hash_;
};

// Fractal sum of noise octaves on the unit sphere, scaled to about [-1, 1].
class FractalNoise {
 public:
  // Summed octaves of gradient noise sampled on a sphere stay within about +-0.5; doubling
  // makes noise_amplitude the peak relief, as documented.
  static constexpr double kGain = 2.0;

  FractalNoise(std::uint64_t seed, int octaves) : rng_(MixSeed(seed, 1)), noise_(rng_) {
    // Random offsets keep the octaves' lattices (where the noise is zero) from lining up.
    for (int o = 0; o < octaves; ++o) {
      offsets_.push_back(256 * UniformVector(rng_));
    }
  }

  double operator()(const Eigen::Vector3d& direction) const {
    // Lowest octave: a couple of lattice cells across the body, i.e. lumps of body size.
    double frequency = 1.5;
    double amplitude = 1.0;
    double sum = 0.0;
    double total_amplitude = 0.0;
    for (const Eigen::Vector3d& offset : offsets_) {
      const Eigen::Vector3d p = frequency * direction + offset;
      sum += amplitude * noise_(p.x(), p.y(), p.z());
      total_amplitude += amplitude;
      frequency *= 2;
      amplitude *= 0.5;
    }
    return kGain * sum / total_amplitude;
  }

 private:
  std::mt19937_64 rng_;
  GradientNoise noise_;
  std::vector<Eigen::Vector3d> offsets_;
};

// ---------------------------------------------------------------------------------------------
// Craters

// The rim falls to zero this many crater radii outside the rim crest.
constexpr double kRimWidth = 0.5;
// Rim crest height above the surrounding surface, as a fraction of the depth.
constexpr double kRimHeightFraction = 0.25;

struct Crater {
  Eigen::Vector3d centre;
  double radius = 0.0;        // arc, radians
  double chord_radius = 0.0;  // chord from the centre to the rim crest, on the unit sphere
  double min_cos = 0.0;       // dot products below this are outside the crater's reach
  double depth = 0.0;         // floor below the surface, fraction of the body radius
  double rim_height = 0.0;    // fraction of the body radius
};

std::vector<Crater> MakeCraters(const ProceduralAsteroidOptions& options) {
  std::mt19937_64 rng(MixSeed(options.seed, 2));
  std::vector<Crater> craters(static_cast<std::size_t>(options.num_craters));
  const double ratio = options.max_crater_radius / options.min_crater_radius;
  for (Crater& crater : craters) {
    crater.centre = UniformDirection(rng);
    // Log-uniform: many small craters, few large ones.
    crater.radius = options.min_crater_radius * PowerOfFraction(ratio, UniformDouble(rng));
    crater.chord_radius = ChordOfArc(crater.radius);
    const double reach = ChordOfArc(crater.radius * (1 + kRimWidth));
    crater.min_cos = 1 - reach * reach / 2;
    crater.depth = options.crater_depth * crater.radius;
    crater.rim_height = kRimHeightFraction * crater.depth;
  }
  // Large craters first: the later, smaller ones are younger and cut into them.
  std::stable_sort(craters.begin(), craters.end(), [](const Crater& a, const Crater& b) {
    return a.radius > b.radius;
  });
  return craters;
}

// Relative height after `crater` forms on terrain of relative height `height` (earlier craters).
// Inside, a parabolic bowl from -depth at the centre to the rim crest, which progressively
// replaces the older relief towards the centre (an impact excavates what was there); outside,
// the rim decays smoothly to zero on top of the older relief.
double ApplyCrater(const Crater& crater, double chord, double height) {
  const double x = chord / crater.chord_radius;
  if (x < 1) {
    const double x2 = x * x;
    return height * x2 - crater.depth + (crater.depth + crater.rim_height) * x2;
  }
  const double t = (x - 1) / kRimWidth;
  if (t >= 1) return height;
  return height + crater.rim_height * (1 - t * t * (3 - 2 * t));
}

double CraterHeight(const std::vector<Crater>& craters, const Eigen::Vector3d& direction) {
  double height = 0.0;
  for (const Crater& crater : craters) {
    const double cos_angle = direction.dot(crater.centre);
    if (cos_angle < crater.min_cos) continue;  // cheap reject: most craters are far away
    const double chord = std::sqrt(std::max(0.0, 2 - 2 * cos_angle));
    height = ApplyCrater(crater, chord, height);
  }
  return height;
}

// Distance from the centre to a triaxial ellipsoid of semi-axes (1, b, c) along `direction`.
double EllipsoidRadius(const Eigen::Vector3d& d, double b, double c) {
  const double y = d.y() / b, z = d.z() / c;
  return 1 / std::sqrt(d.x() * d.x() + y * y + z * z);
}

// The radius factor never drops below this, so the radius stays positive and every face keeps
// a positive triple product with the origin: the surface cannot fold over itself.
constexpr double kMinRadiusFactor = 0.2;

// ---------------------------------------------------------------------------------------------
// Option checks

std::string FormatValue(double value) {
  std::ostringstream text;
  text << std::setprecision(10) << value;
  return text.str();
}

void Require(bool ok, const std::string& field, const std::string& range, double value) {
  if (ok) return;
  throw InputError("procedural asteroid: " + field + " must be in " + range +
                   " (value: " + FormatValue(value) + ")");
}

// Written as `lo <= v && v <= hi` so that NaN fails.
bool InClosed(double v, double lo, double hi) { return lo <= v && v <= hi; }
bool InLeftOpen(double v, double lo, double hi) { return lo < v && v <= hi; }

void CheckGeodesicArguments(int frequency, double radius_m) {
  if (frequency < 1 || frequency > kMaxFrequency) {
    throw InputError("geodesic sphere: frequency must be in [1, " + std::to_string(kMaxFrequency) +
                     "] (value: " + std::to_string(frequency) + ")");
  }
  if (!(radius_m > 0 && std::isfinite(radius_m))) {
    throw InputError("geodesic sphere: radius must be positive and finite (value: " +
                     FormatValue(radius_m) + ")");
  }
}

}  // namespace

void ProceduralAsteroidOptions::Check() const {
  Require(InLeftOpen(mean_radius_m, 0, 1e8), "mean_radius_m", "(0, 1e8]", mean_radius_m);
  Require(frequency >= 1 && frequency <= kMaxFrequency,
          "frequency",
          "[1, " + std::to_string(kMaxFrequency) + "]",
          frequency);
  Require(InLeftOpen(axis_ratio_b, 0, 1), "axis_ratio_b", "(0, 1]", axis_ratio_b);
  Require(InLeftOpen(axis_ratio_c, 0, 1), "axis_ratio_c", "(0, 1]", axis_ratio_c);
  Require(InClosed(noise_amplitude, 0, 0.5), "noise_amplitude", "[0, 0.5]", noise_amplitude);
  Require(noise_octaves >= 1 && noise_octaves <= 16, "noise_octaves", "[1, 16]", noise_octaves);
  Require(num_craters >= 0 && num_craters <= 100000, "num_craters", "[0, 100000]", num_craters);
  // A crater of more than a radian would cover most of a hemisphere.
  Require(InLeftOpen(max_crater_radius, 0, 1), "max_crater_radius", "(0, 1]", max_crater_radius);
  Require(InLeftOpen(min_crater_radius, 0, max_crater_radius),
          "min_crater_radius",
          "(0, max_crater_radius = " + FormatValue(max_crater_radius) + "]",
          min_crater_radius);
  Require(InClosed(crater_depth, 0, 1), "crater_depth", "[0, 1]", crater_depth);
}

TriangleMesh MakeGeodesicSphere(int frequency, double radius_m) {
  CheckGeodesicArguments(frequency, radius_m);
  UnitGeodesic geodesic = GeodesicBuilder(frequency).Build();
  TriangleMesh mesh;
  mesh.vertices_m.reserve(geodesic.directions.size());
  for (const Eigen::Vector3d& d : geodesic.directions) {
    mesh.vertices_m.push_back((radius_m * d).cast<float>());
  }
  mesh.faces = std::move(geodesic.faces);
  return mesh;
}

TriangleMesh MakeProceduralAsteroid(const ProceduralAsteroidOptions& options) {
  options.Check();
  UnitGeodesic geodesic = GeodesicBuilder(options.frequency).Build();
  const FractalNoise noise(options.seed, options.noise_octaves);
  const std::vector<Crater> craters = MakeCraters(options);

  TriangleMesh mesh;
  mesh.vertices_m.reserve(geodesic.directions.size());
  for (const Eigen::Vector3d& d : geodesic.directions) {
    double factor = 1.0 + CraterHeight(craters, d);
    if (options.noise_amplitude > 0) factor += options.noise_amplitude * noise(d);
    const double radius = options.mean_radius_m *
                          EllipsoidRadius(d, options.axis_ratio_b, options.axis_ratio_c) *
                          std::max(factor, kMinRadiusFactor);
    mesh.vertices_m.push_back((radius * d).cast<float>());
  }
  mesh.faces = std::move(geodesic.faces);
  return mesh;
}

}  // namespace celestim
