// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Procedural bodies from a Model JSON (core/model_config.h; docs/model.md): the base shape
// refined to the target resolution (Loop subdivision, volume restored), fractal roughness,
// craters from a power-law size-frequency distribution with a bowl, rim and ejecta profile,
// boulders as instances of a few shared randomised rock meshes, partially embedded and oriented
// to the local surface, and smooth/rough terrain units for comet-like bodies.
//
// The surface keeps the base mesh's topology (only vertices move), so a closed outward
// 2-manifold base gives a closed outward 2-manifold body. The same config gives the same body
// bit for bit: random numbers come from counter-based streams (core/random.h) keyed by the seed
// and the feature's index, and the code compiles without floating-point contraction.

#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/model_config.h"
#include "core/model_features.h"

namespace celestim {

struct ModelReport {
  int loop_levels = 0;           // Loop subdivisions applied to a mesh base
  double base_volume_m3 = 0;     // after refinement (the volume kept)
  double volume_change = 0;      // (V − V_base) / V_base after roughness and craters
  bool volume_restored = false;  // |volume_change| exceeded the tolerance: body rescaled
  int craters_requested = 0, craters_placed = 0;
  int boulders_requested = 0, boulders_placed = 0;
  double smooth_area_fraction = 0;  // terrain: share of the area in smooth units
  double seconds_refine = 0, seconds_relief = 0, seconds_boulders = 0;
};

struct GeneratedBody {
  // Body frame, metres. Terrain units, when asked for, are face groups "smooth" and "rough".
  TriangleMesh surface;
  std::vector<Crater> craters;  // by decreasing diameter
  BoulderField boulders;        // by decreasing diameter
  ModelReport report;
};

// Throws InputError for an unreadable or open base mesh, or a volume change beyond the
// tolerance when restore_volume is false.
GeneratedBody GenerateBody(const ModelConfig& config);

// ---- Building blocks (exposed for tests and benchmarks) ---------------------------------------

// One Loop subdivision step (4 faces per face; Warren's weights) of a closed 2-manifold.
// Throws InputError when an edge is not shared by exactly two faces.
TriangleMesh LoopSubdivide(const TriangleMesh& mesh);

// Signed volume by the divergence theorem (positive for a closed outward mesh), and its centroid.
double MeshVolume(const TriangleMesh& mesh);
Eigen::Vector3d MeshVolumeCentroid(const TriangleMesh& mesh);

// Height of the crater profile over the pre-crater surface at r = x·R (R the rim radius),
// for depth d and rim height h (metres) and the ejecta extent x_e and exponent k:
//   x ≤ 1: h + d (x² − 1);  1 < x < x_e: h (x^−k − x_e^−k) / (1 − x_e^−k);  else 0.
double CraterProfile(double x, double depth_m, double rim_height_m, double extent, double exponent);

// A randomised rock: centroid at the origin, volume-equivalent diameter 1, closed and outward.
// `angularity` in [0, 1]: from a few shallow cuts on a lumpy block to many deep fracture planes.
TriangleMesh MakeRockMesh(
    std::uint64_t seed, int index, int frequency, double irregularity, double angularity = 0.5);

// Inverse-CDF draw from a truncated cumulative power law N(>D) ∝ D^−b on [min, max], u in [0, 1).
double SamplePowerLaw(const PowerLawSfd& sfd, double u);

// Fractal gradient noise sum Σ a_i n(p / λ_i) (n in about [−1, 1]), octave i seeded by (seed, i).
double FractalNoise(const std::vector<RoughnessOctave>& octaves,
                    std::uint64_t seed,
                    const Eigen::Vector3d& p);

}  // namespace celestim
