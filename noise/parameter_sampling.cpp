// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/parameter_sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "noise/random_variates.h"
#include "noise/working_image.h"

namespace celestim {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A truncated normal draw is repeated at most this often, then clamped into its bounds.
constexpr int kMaxNormalAttempts = 1000;

using Kind = ParameterDistribution::Kind;

Kind ReadKind(const JsonReader& reader) {
  const std::string name = reader.String("dist");
  if (name == "fixed") return Kind::kFixed;
  if (name == "uniform") return Kind::kUniform;
  if (name == "normal") return Kind::kNormal;
  if (name == "log_uniform") return Kind::kLogUniform;
  if (name == "choice") return Kind::kChoice;
  reader.FailMember("dist",
                    "unknown distribution (known: fixed, uniform, normal, log_uniform, choice)");
}

void ReadRange(const JsonReader& reader, ParameterDistribution& d) {
  d.min = reader.Number("min");
  d.max = reader.Number("max");
  if (!(d.min <= d.max)) reader.FailMember("max", "must be ≥ min");
  if (d.kind == Kind::kLogUniform && !(d.min > 0)) reader.FailMember("min", "must be > 0");
}

void ReadNormal(const JsonReader& reader, ParameterDistribution& d) {
  d.mean = reader.Number("mean");
  d.std = reader.Number("std");
  if (!(d.std >= 0)) reader.FailMember("std", "must be ≥ 0");
  d.min = reader.NumberOr("min", -kInfinity);
  d.max = reader.NumberOr("max", kInfinity);
  if (!(d.min <= d.max)) reader.FailMember("max", "must be ≥ min");
}

void ReadChoice(const JsonReader& reader, ParameterDistribution& d) {
  const JsonReader values = reader.Child("values");
  const std::size_t n = values.ArraySize();
  if (n == 0) reader.FailMember("values", "needs at least one value");
  for (std::size_t i = 0; i < n; ++i) d.values.push_back(values.Element(i).value());
  std::vector<double> weights(n, 1.0);
  if (reader.Has("weights")) weights = reader.Child("weights").AsNumbers(n);
  double total = 0;
  for (const double w : weights) {
    if (!(w >= 0)) reader.FailMember("weights", "must be ≥ 0");
    total += w;
  }
  if (!(total > 0)) reader.FailMember("weights", "must not all be 0");
  double running = 0;
  for (const double w : weights) {
    running += w;
    d.cumulative_weights.push_back(running / total);
  }
  d.cumulative_weights.back() = 1.0;
}

double SampleReal(const ParameterDistribution& d, SampleStream& stream) {
  switch (d.kind) {
    case Kind::kUniform:
      if (d.integer) {
        const double lo = std::ceil(d.min);
        const double count = std::floor(d.max) - lo + 1;
        return lo + static_cast<double>(UniformIndex(stream, static_cast<std::uint64_t>(count)));
      }
      return d.min + (d.max - d.min) * stream.Next();
    case Kind::kLogUniform:
      return std::exp(std::log(d.min) + (std::log(d.max) - std::log(d.min)) * stream.Next());
    case Kind::kNormal:
      for (int i = 0; i < kMaxNormalAttempts; ++i) {
        const double x = d.mean + d.std * StandardNormal(stream);
        if (d.min <= x && x <= d.max) return x;
      }
      return std::clamp(d.mean, d.min, d.max);
    default:
      return 0;
  }
}

nlohmann::json NumberJson(double x, bool integer) {
  if (integer) return static_cast<std::int64_t>(std::llround(x));
  return x;
}

}  // namespace

bool IsDistributionObject(const nlohmann::json& value) {
  return value.is_object() && value.contains("dist");
}

ParameterDistribution ReadDistribution(const JsonReader& reader) {
  ParameterDistribution d;
  d.kind = ReadKind(reader);
  switch (d.kind) {
    case Kind::kFixed:
      d.values.push_back(reader.Child("value").value());
      d.cumulative_weights = {1.0};
      break;
    case Kind::kUniform:
    case Kind::kLogUniform:
      ReadRange(reader, d);
      break;
    case Kind::kNormal:
      ReadNormal(reader, d);
      break;
    case Kind::kChoice:
      ReadChoice(reader, d);
      break;
  }
  if (d.kind == Kind::kUniform || d.kind == Kind::kLogUniform || d.kind == Kind::kNormal) {
    d.integer = reader.BoolOr("integer", false);
    if (d.integer && d.kind == Kind::kUniform && std::ceil(d.min) > std::floor(d.max)) {
      reader.Fail("no integer lies in [min, max]");
    }
  }
  reader.CheckAllKeysRead();
  return d;
}

nlohmann::json ParameterDistribution::Sample(SampleStream& stream) const {
  if (kind == Kind::kFixed) return values.front();
  if (kind == Kind::kChoice) {
    const double u = stream.Next();
    const auto it = std::upper_bound(cumulative_weights.begin(), cumulative_weights.end(), u);
    const auto index = std::min<std::size_t>(it - cumulative_weights.begin(), values.size() - 1);
    return values[index];
  }
  return NumberJson(SampleReal(*this, stream), integer);
}

std::vector<nlohmann::json> ParameterDistribution::Extremes() const {
  if (kind == Kind::kFixed || kind == Kind::kChoice) return values;
  double lo = min;
  double hi = max;
  if (kind == Kind::kNormal) {
    lo = std::max(min, mean - 6 * std);
    hi = std::min(max, mean + 6 * std);
    if (lo > hi) lo = hi = std::clamp(mean, min, max);
  }
  if (integer) {
    if (kind == Kind::kUniform) {
      lo = std::ceil(lo);
      hi = std::floor(hi);
    }
    return {NumberJson(lo, true), NumberJson(hi, true)};
  }
  // Real draws are JSON floats, which an integer field rejects even at an integral midpoint.
  return {nlohmann::json(lo), nlohmann::json(hi), nlohmann::json(lo + (hi - lo) / 2)};
}

std::vector<RandomParameter> FindRandomParameters(const JsonReader& root) {
  std::vector<RandomParameter> found;
  const nlohmann::json& value = root.value();
  if (IsDistributionObject(value)) {
    found.push_back({root.path(), ReadDistribution(root)});
  } else if (value.is_object()) {
    for (const auto& [key, unused] : value.items()) {
      for (RandomParameter& p : FindRandomParameters(root.Child(key)))
        found.push_back(std::move(p));
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      for (RandomParameter& p : FindRandomParameters(root.Element(i)))
        found.push_back(std::move(p));
    }
  }
  return found;
}

SampledDocument SampleParameters(const nlohmann::json& document,
                                 const std::vector<RandomParameter>& parameters,
                                 std::uint64_t seed) {
  SampledDocument result;
  result.document = document;
  for (const RandomParameter& p : parameters) {
    SampleStream stream(seed, kParameterStream, StableHash(p.path));
    nlohmann::json value = p.distribution.Sample(stream);
    result.document[nlohmann::json::json_pointer(p.path)] = value;
    result.sampled.push_back({p.path, std::move(value)});
  }
  return result;
}

std::uint64_t StableHash(const std::string& text) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace celestim
