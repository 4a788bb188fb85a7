// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Domain randomisation of a JSON config: any value may be replaced by a distribution object,
//   {"dist": "fixed", "value": v}
//   {"dist": "uniform", "min": a, "max": b}            a ≤ b
//   {"dist": "normal", "mean": m, "std": s, "min": a, "max": b}   min/max optional: truncation
//   {"dist": "log_uniform", "min": a, "max": b}        0 < a ≤ b
//   {"dist": "choice", "values": [...], "weights": [...]}         weights optional, ≥ 0
// with "integer": true on uniform, normal and log_uniform for integer fields (uniform then draws
// each integer of [a, b] with equal probability; the others round). Each value is drawn from a
// stream keyed by (image seed, hash of its JSON path), so a draw does not change when other
// parameters are added or removed, and the same image seed always gives the same values.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "core/random.h"

namespace celestim {

struct ParameterDistribution {
  enum class Kind { kFixed, kUniform, kNormal, kLogUniform, kChoice };
  Kind kind = Kind::kFixed;
  bool integer = false;
  double min = 0;   // uniform, log_uniform; normal: truncation (−∞ when not given)
  double max = 0;   // uniform, log_uniform; normal: truncation (+∞ when not given)
  double mean = 0;  // normal
  double std = 0;   // normal
  std::vector<nlohmann::json> values;      // choice; fixed: the one value
  std::vector<double> cumulative_weights;  // choice, normalised, last = 1

  nlohmann::json Sample(SampleStream& stream) const;
  // Values that bound what Sample() can return, for checking a config before any image: the
  // ends of the range (normal: the truncation bounds, else mean ± 6 std), a non-integral interior
  // point for real-valued ones (so that an integer field without "integer": true is caught),
  // and every choice.
  std::vector<nlohmann::json> Extremes() const;
};

// An object with a "dist" key.
bool IsDistributionObject(const nlohmann::json& value);
// Reads and checks one distribution object (unknown keys, empty ranges, bad weights).
ParameterDistribution ReadDistribution(const JsonReader& reader);

struct RandomParameter {
  std::string path;  // JSON Pointer in the document
  ParameterDistribution distribution;
};
// Every distribution object in the document under `root`, in document order.
std::vector<RandomParameter> FindRandomParameters(const JsonReader& root);

struct SampledParameter {
  std::string path;
  nlohmann::json value;
};
struct SampledDocument {
  nlohmann::json document;  // with every distribution replaced by its draw
  std::vector<SampledParameter> sampled;
};
SampledDocument SampleParameters(const nlohmann::json& document,
                                 const std::vector<RandomParameter>& parameters,
                                 std::uint64_t seed);

// FNV-1a, 64 bits: stable hashes of paths and file names for stream keys.
std::uint64_t StableHash(const std::string& text);

}  // namespace celestim
