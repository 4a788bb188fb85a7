// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The `detail` block of a Body file (docs/config.md, "Sub-facet detail"): relief, craters and
// boulders added below the shape model's resolution, where the camera resolves finer than the
// model's facets. Lengths in metres, densities per square metre of surface.

#include <cstdint>
#include <optional>

namespace celestim {

// Fractal relief: a sum of octaves of location-seeded gradient noise whose RMS height follows a
// power law in wavelength, rms(λ) = rms_height_m · (λ / wavelength_m)^hurst.
struct ReliefDesc {
  double rms_height_m = 0;  // RMS height of the octave at wavelength_m
  double wavelength_m = 1;  // reference wavelength of rms_height_m
  double hurst = 0.8;       // 0 < H ≤ 1: 1 self-similar slopes, smaller rougher at short scales
  // Longest octave; nullopt: the mean facet edge of the shape model (longer relief is the
  // model's own).
  std::optional<double> max_wavelength_m;
  double min_wavelength_m = 0;  // shortest octave (besides the pixel footprint)
};

// A population by cumulative size–frequency distribution N(>D) = density_per_m2 · (D / 1 m)^−slope
// features per square metre, between min_diameter_m and max_diameter_m.
struct PopulationDesc {
  double density_per_m2 = 0;             // N(>1 m) per m²
  double slope = 2.0;                    // cumulative power-law exponent
  double min_diameter_m = 0;             // besides the pixel footprint
  std::optional<double> max_diameter_m;  // nullopt: the mean facet edge of the shape model
};

struct CraterPopulationDesc : PopulationDesc {
  double depth_to_diameter = 0.15;  // fresh crater; each crater is made shallower at random
  double rim_height_to_diameter = 0.04;
};

struct BoulderPopulationDesc : PopulationDesc {
  double height_to_diameter = 0.5;  // exposed height of the rock above the local surface
};

// Albedo variation: I/F is multiplied by exp(σ n − σ²/2), mean 1, where n is fractal gradient
// noise of unit RMS with octave RMS ∝ wavelength^hurst (from the longest relief wavelength
// down to the pixel footprint), plus, on a rock, a normal variate of its own (σ = rock_rms).
struct AlbedoVariationDesc {
  double rms = 0;       // σ of the fractal part (0: none)
  double hurst = 0.3;   // small: variation at every scale, as regolith
  double rock_rms = 0;  // σ of one rock's factor against another's (0: none)
};

struct SurfaceDetailDesc {
  std::uint64_t seed = 0;  // with the body's name: the same surface point, the same detail
  ReliefDesc relief;
  CraterPopulationDesc craters;
  BoulderPopulationDesc boulders;
  AlbedoVariationDesc albedo;
  // Vertex spacing of the amplified surface, in pixels at each point's range; features whose
  // size is under twice that are left out, faded in between two and four.
  double spacing_px = 2.0;
  std::int64_t max_triangles = 4'000'000;  // the spacing grows where a frame would exceed it
};

}  // namespace celestim
