// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The Model JSON of a generated body (docs/model.md, field by field): a base shape, a target
// resolution, fractal roughness, craters and boulders from power-law size-frequency
// distributions, and smooth/rough terrain units for comet-like bodies. Lengths are metres;
// fractions are plain numbers. Every reader error is a ConfigError naming file, field and value.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace celestim {

struct ModelBase {
  enum class Kind { kEllipsoid, kMesh };
  Kind kind = Kind::kEllipsoid;
  Eigen::Vector3d semi_axes_m{500.0, 400.0, 300.0};  // kEllipsoid: x, y, z semi-axes
  std::string mesh_file;                             // kMesh: resolved path of an OBJ or PLY
  double scale_to_m = 1.0;                           // kMesh: metres per mesh unit
};

// A cumulative power law N(>D) ∝ D^−exponent between min and max diameter, `count` draws.
struct PowerLawSfd {
  int count = 0;
  double min_diameter_m = 1.0;
  double max_diameter_m = 10.0;
  double exponent = 2.0;  // b of N(>D) ∝ D^−b
};

struct RoughnessOctave {
  double wavelength_m = 100.0;
  double amplitude_m = 1.0;  // peak height of this octave's gradient noise
};

struct CraterModel {
  PowerLawSfd sfd;
  double depth_to_diameter = 0.2;        // rim crest to floor over rim diameter
  double rim_height_to_diameter = 0.04;  // rim crest above the surrounding surface
  double ejecta_extent_radii = 3.0;      // the ejecta blanket ends at this many radii
  double ejecta_exponent = 3.0;          // blanket thickness ∝ (r/R)^−exponent
  double max_overlap = 0.5;  // overlap depth over the smaller diameter allowed between craters
  int max_attempts = 100;    // placements tried per crater before it is dropped
};

struct BoulderModel {
  PowerLawSfd sfd;                      // volume-equivalent diameters
  int rock_meshes = 8;                  // distinct randomised rock shapes, shared by instances
  int rock_frequency = 6;               // geodesic frequency of a rock (20·f² faces)
  double rock_irregularity = 0.25;      // relative relief of the rock's noise and facets
  double min_embedded_fraction = 0.15;  // share of the rock's height below the surface
  double max_embedded_fraction = 0.5;
  double prominent_diameter_m = 0;  // at least this: "prominent" class (0: 4 × min diameter)
  double max_overlap = 0.0;         // as craters, on bounding spheres
  int max_attempts = 100;
};

// Comet-like bodies: a fractal noise mask splits the surface into smooth and rough units.
struct TerrainModel {
  double wavelength_m = 500.0;         // largest wavelength of the mask noise
  double smooth_fraction = 0.5;        // share of the surface in smooth units
  double transition = 0.15;            // width of the smooth→rough blend, in mask units
  double smooth_roughness = 0.1;       // roughness amplitude factor in smooth units
  double smooth_crater_density = 0.1;  // crater density factor in smooth units
  double smooth_boulder_density = 0.05;
};

struct ModelConfig {
  std::uint64_t seed = 1;
  ModelBase base;
  std::size_t target_faces = 200000;  // the surface has at least this many faces
  std::vector<RoughnessOctave> roughness;
  std::optional<CraterModel> craters;
  std::optional<BoulderModel> boulders;
  std::optional<TerrainModel> terrain;
  double volume_tolerance = 0.01;  // |V − V_base| / V_base allowed after roughness and craters
  bool restore_volume = true;      // beyond the tolerance: rescale to V_base (else an error)
  std::string source_file;         // "" when built in code
};

// Octaves λ_i = largest_wavelength_m / 2^i, a_i = amplitude_m · 2^(−hurst·i), i < octaves.
std::vector<RoughnessOctave> FractalOctaves(double largest_wavelength_m,
                                            double amplitude_m,
                                            int octaves,
                                            double hurst);

class JsonReader;

// Relative paths (base mesh) are resolved against the directory of `file`.
ModelConfig ReadModelConfig(const nlohmann::json& json, const std::string& file);
// The same for a model inside another file (e.g. a Body JSON's /shape/model): errors name the
// node's full JSON path.
ModelConfig ReadModelConfig(const JsonReader& root);
ModelConfig ReadModelConfigFile(const std::string& path);
// JSON that ReadModelConfig accepts back (octaves written out explicitly).
nlohmann::json ModelConfigToJson(const ModelConfig& config);

// The built-in examples: "rubble" (a boulder-strewn rubble pile) and "comet" (smooth and rough
// units). Throws InputError for another name.
ModelConfig ExampleModel(const std::string& name);
const std::vector<std::string>& ExampleModelNames();

}  // namespace celestim
