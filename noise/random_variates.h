// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Random variates drawn from a counter-based SampleStream (core/random.h). Each function consumes
// a variable number of draws from the stream it is given, so give every pixel, row or item its
// own stream: then a value depends only on the stream's key, never on threads or on draw order
// elsewhere.

#include <cstdint>
#include <vector>

#include "core/random.h"

namespace celestim {

// Standard normal N(0, 1): the ziggurat of Marsaglia & Tsang (J. Stat. Softw. 5(8), 2000) with
// 128 layers, taking the layer, the sign and a 53-bit abscissa from separate bits of one 64-bit
// draw (which avoids the layer/abscissa correlation of the original 32-bit version).
double StandardNormal(SampleStream& stream);

// Means below which Poisson draws from tables. The grid means q have an alias table each
// (noise/poisson_table.h), built on first use: every 1/8 below kPoissonFineGridLimit, where a dark
// sky's pixels lie, and every 1/2 above (6.5 MB of tables for the whole grid).
inline constexpr double kPoissonTableLimit = 1000.0;
inline constexpr double kPoissonFineGridLimit = 64.0;
inline constexpr double kPoissonFineGridStep = 0.125;
inline constexpr double kPoissonCoarseGridStep = 0.5;

// Poisson(mean) for any mean ≥ 0 (0 for a mean ≤ 0 or NaN), exact. Below kPoissonTableLimit the
// sum of two independent draws: Poisson(q) from the alias table of the grid mean q below the
// mean, and Poisson(mean − q) by inversion (one uniform, and an exponential for at most a fraction
// mean − q < grid step of the draws). From kPoissonTableLimit, Ahrens & Dieter's algorithm PD (ACM
// TOMS 8(2), 1982; a normal deviate with squeeze, quotient and hat acceptance, p(k) from
// LogFactorial). Returned as a double so that means far beyond the int range (MATLAB scales float
// images by 1e12) work.
double Poisson(SampleStream& stream, double mean);

// The same distribution without tables, as Poisson drew before them: inversion below 10, PD
// above. A reference for tests and benches.
double PoissonWithoutTables(SampleStream& stream, double mean);

// Means from which PoissonForSensor uses the normal approximation: the Poisson skewness 1/√λ is
// ≤ 0.032 there and the excess kurtosis 1/λ ≤ 0.001, far below what a sensor's photon-transfer
// measurement resolves.
inline constexpr double kPoissonNormalThreshold = 1000.0;

// Poisson(mean) for photon shot noise: exact (Poisson above) below kPoissonNormalThreshold, the
// rounded normal round(λ + √λ·N(0, 1)) from there (mean λ, variance λ + 1/12, never negative).
// One normal draw and nothing else: what makes a 1024² sensor frame with bright pixels cheaper.
double PoissonForSensor(SampleStream& stream, double mean);

// Uniform integer in [0, n), n ≥ 1 (53-bit resolution: bias below n / 2^53).
std::uint64_t UniformIndex(SampleStream& stream, std::uint64_t n);

// k distinct integers of [0, n), sorted ascending (Floyd's algorithm, k draws); k ≤ n.
std::vector<std::uint64_t> DistinctIndices(SampleStream& stream, std::uint64_t k, std::uint64_t n);

// ln(k!) for integral k ≥ 0: a table below 256, Stirling's series (to k⁻⁵) above.
double LogFactorial(double k);

}  // namespace celestim
