// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Deterministic procedural asteroid: a geodesic sphere (icosahedron with each face split into
// frequency² triangles, 20·frequency² faces in all) stretched into a triaxial ellipsoid, roughened
// with fractal gradient noise and pocked with bowl-shaped craters with raised rims. The same
// options give the same mesh bit for bit on every platform: random numbers come from
// std::mt19937_64 raw output (not std:: distributions, whose algorithms are unspecified).

#include <cstdint>

#include "core/mesh.h"

namespace celestim {

struct ProceduralAsteroidOptions {
  std::uint64_t seed = 1;           // random seed for noise and craters
  double mean_radius_m = 500.0;     // radius before the axis ratios are applied, metres
  int frequency = 100;              // geodesic subdivision; 100 gives 200 000 faces
  double axis_ratio_b = 0.85;       // y semi-axis / x semi-axis
  double axis_ratio_c = 0.70;       // z semi-axis / x semi-axis
  double noise_amplitude = 0.06;    // fractal noise height, fraction of the radius (0: none)
  int noise_octaves = 6;            // octaves of the fractal noise
  int num_craters = 250;            // craters (0: none)
  double max_crater_radius = 0.35;  // largest crater radius, radians of arc on the unit sphere
  double min_crater_radius = 0.02;  // smallest crater radius, radians of arc
  double crater_depth = 0.2;        // crater depth / crater radius (arc length on the body)

  // Throws InputError naming the field when an option is out of range.
  void Check() const;
};

// Generates the mesh (body frame, metres, CCW outward faces). Throws InputError on bad options.
TriangleMesh MakeProceduralAsteroid(const ProceduralAsteroidOptions& options);

// A unit-radius geodesic sphere with vertices exactly on the sphere (the analytic test body).
TriangleMesh MakeGeodesicSphere(int frequency, double radius_m = 1.0);

}  // namespace celestim
