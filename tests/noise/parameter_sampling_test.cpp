// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/parameter_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/errors.h"

namespace celestim {
namespace {

using Json = nlohmann::json;

ParameterDistribution Read(const Json& json) {
  return ReadDistribution(JsonReader(json, "test.json", "/p"));
}

std::vector<Json> Draws(const ParameterDistribution& d, int n) {
  std::vector<Json> draws;
  for (int i = 0; i < n; ++i) {
    SampleStream stream(static_cast<std::uint64_t>(i), 0, 0);
    draws.push_back(d.Sample(stream));
  }
  return draws;
}

std::pair<double, double> MeanVariance(const std::vector<double>& x) {
  double mean = 0;
  for (const double v : x) mean += v;
  mean /= x.size();
  double variance = 0;
  for (const double v : x) variance += (v - mean) * (v - mean);
  return {mean, variance / x.size()};
}

std::vector<double> Numbers(const std::vector<Json>& draws) {
  std::vector<double> x;
  for (const Json& j : draws) x.push_back(j.get<double>());
  return x;
}

constexpr int kDraws = 40000;

TEST(ParameterDistribution, Uniform) {
  const auto d = Read({{"dist", "uniform"}, {"min", 0.5}, {"max", 2.0}});
  const std::vector<double> x = Numbers(Draws(d, kDraws));
  for (const double v : x) ASSERT_TRUE(v >= 0.5 && v <= 2.0);
  const auto [mean, variance] = MeanVariance(x);
  const double var = 1.5 * 1.5 / 12;
  EXPECT_NEAR(mean, 1.25, 5 * std::sqrt(var / kDraws));
  EXPECT_NEAR(variance, var, 5 * std::sqrt(0.8 / kDraws) * var);
}

TEST(ParameterDistribution, IntegerUniformCoversEveryInteger) {
  const auto d = Read({{"dist", "uniform"}, {"min", 2}, {"max", 6}, {"integer", true}});
  std::map<std::int64_t, int> counts;
  for (const Json& j : Draws(d, kDraws)) {
    ASSERT_TRUE(j.is_number_integer());
    ++counts[j.get<std::int64_t>()];
  }
  ASSERT_EQ(counts.size(), 5u);
  EXPECT_EQ(counts.begin()->first, 2);
  EXPECT_EQ(counts.rbegin()->first, 6);
  for (const auto& [value, count] : counts) {
    EXPECT_NEAR(count / double(kDraws), 0.2, 5 * std::sqrt(0.2 * 0.8 / kDraws)) << value;
  }
}

TEST(ParameterDistribution, TruncatedNormal) {
  const auto free = Read({{"dist", "normal"}, {"mean", 3.0}, {"std", 0.5}});
  const auto [mean, variance] = MeanVariance(Numbers(Draws(free, kDraws)));
  EXPECT_NEAR(mean, 3.0, 5 * 0.5 / std::sqrt(kDraws));
  EXPECT_NEAR(variance, 0.25, 5 * std::sqrt(2.0 / kDraws) * 0.25);
  const auto cut = Read({{"dist", "normal"}, {"mean", 0.01}, {"std", 0.01}, {"min", 0}});
  for (const double v : Numbers(Draws(cut, kDraws))) ASSERT_GE(v, 0.0);
}

TEST(ParameterDistribution, LogUniform) {
  const auto d = Read({{"dist", "log_uniform"}, {"min", 1e-5}, {"max", 1e-3}});
  std::vector<double> logs;
  for (const double v : Numbers(Draws(d, kDraws))) {
    ASSERT_TRUE(v >= 1e-5 * (1 - 1e-12) && v <= 1e-3 * (1 + 1e-12));
    logs.push_back(std::log10(v));
  }
  const auto [mean, variance] = MeanVariance(logs);
  EXPECT_NEAR(mean, -4.0, 5 * std::sqrt(4.0 / 12 / kDraws));
  EXPECT_NEAR(variance, 4.0 / 12, 5 * std::sqrt(0.8 / kDraws) * 4.0 / 12);
}

TEST(ParameterDistribution, WeightedChoiceAndFixed) {
  const auto d =
      Read({{"dist", "choice"}, {"values", {"gaussian", "speckle", true}}, {"weights", {1, 3, 0}}});
  int speckle = 0;
  for (const Json& j : Draws(d, kDraws)) {
    ASSERT_TRUE(j == "gaussian" || j == "speckle");
    speckle += j == "speckle";
  }
  EXPECT_NEAR(speckle / double(kDraws), 0.75, 5 * std::sqrt(0.75 * 0.25 / kDraws));
  const auto fixed = Read({{"dist", "fixed"}, {"value", {1, 2}}});
  EXPECT_EQ(Draws(fixed, 3)[2], Json({1, 2}));
}

TEST(ParameterDistribution, ExtremesBoundTheDraws) {
  const auto d = Read({{"dist", "normal"}, {"mean", 1.0}, {"std", 0.1}, {"max", 1.2}});
  const auto extremes = d.Extremes();
  ASSERT_EQ(extremes.size(), 3u);
  EXPECT_DOUBLE_EQ(extremes[0].get<double>(), 0.4);
  EXPECT_DOUBLE_EQ(extremes[1].get<double>(), 1.2);
  EXPECT_TRUE(extremes[2].is_number_float());
  const auto i = Read({{"dist", "uniform"}, {"min", 0.5}, {"max", 4.5}, {"integer", true}});
  EXPECT_EQ(i.Extremes(), (std::vector<Json>{1, 4}));
}

TEST(ParameterDistribution, ErrorsNameTheField) {
  const auto expect_error = [](const Json& json, const std::string& path) {
    try {
      Read(json);
      ADD_FAILURE() << "no error for " << json.dump();
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.json_path(), path) << e.what();
      EXPECT_EQ(e.file(), "test.json");
    }
  };
  expect_error({{"dist", "gamma"}}, "/p/dist");
  expect_error({{"dist", "uniform"}, {"min", 2}, {"max", 1}}, "/p/max");
  expect_error({{"dist", "log_uniform"}, {"min", 0}, {"max", 1}}, "/p/min");
  expect_error({{"dist", "uniform"}, {"min", 0}, {"max", 1}, {"mx", 1}}, "/p/mx");
  expect_error({{"dist", "choice"}, {"values", Json::array()}}, "/p/values");
  expect_error({{"dist", "choice"}, {"values", {1, 2}}, {"weights", {1}}}, "/p/weights");
  expect_error({{"dist", "normal"}, {"mean", 0}, {"std", -1}}, "/p/std");
}

TEST(SampleParameters, KeyedByImageSeedAndPath) {
  const Json document = {{"a", {{"x", {{"dist", "uniform"}, {"min", 0}, {"max", 1}}}}},
                         {"b", {{"dist", "uniform"}, {"min", 0}, {"max", 1}}},
                         {"c", 5}};
  const auto parameters = FindRandomParameters(JsonReader(document, "test.json"));
  ASSERT_EQ(parameters.size(), 2u);
  EXPECT_EQ(parameters[0].path, "/a/x");
  EXPECT_EQ(parameters[1].path, "/b");
  const SampledDocument first = SampleParameters(document, parameters, 10);
  const SampledDocument again = SampleParameters(document, parameters, 10);
  EXPECT_EQ(first.document, again.document);
  EXPECT_EQ(first.document["c"], 5);
  EXPECT_TRUE(first.document["a"]["x"].is_number_float());
  ASSERT_EQ(first.sampled.size(), 2u);
  EXPECT_EQ(first.sampled[0].value, first.document["a"]["x"]);
  EXPECT_NE(first.document["a"]["x"], first.document["b"]);
  EXPECT_NE(first.document, SampleParameters(document, parameters, 11).document);
  // Dropping a parameter leaves the other's draw unchanged.
  const SampledDocument alone = SampleParameters(document, {parameters[1]}, 10);
  EXPECT_EQ(alone.document["b"], first.document["b"]);
}

TEST(StableHash, Fnv1a) {
  EXPECT_EQ(StableHash(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(StableHash("a"), 0xaf63dc4c8601ec8cULL);
}

}  // namespace
}  // namespace celestim
