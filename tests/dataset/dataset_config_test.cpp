// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/dataset_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/errors.h"
#include "core/json_reader.h"
#include "dataset_fixture.h"

namespace celestim {
namespace {

using celestim::testing::DatasetJson;
using celestim::testing::SmallDataset;
using ::testing::HasSubstr;

DatasetConfig Read(const std::string& text) {
  return ReadDatasetConfig(ParseJsonText(text, "ds.json"), "ds.json", /*build_mesh=*/false);
}

TEST(DatasetConfig, EverySampleDependsOnTheSeedAndItsIndexOnly) {
  const DatasetConfig config = Read(DatasetJson({}));
  // Drawn in another order, sample 7 is the same; other samples differ.
  const DatasetSample a = SampleDataset(config, 7);
  SampleDataset(config, 3);
  const DatasetSample b = SampleDataset(config, 7);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.range_m, b.range_m);
  EXPECT_EQ(a.geometry.camera.position_m, b.geometry.camera.position_m);
  EXPECT_EQ(a.body.material.Parameter("albedo"), b.body.material.Parameter("albedo"));
  EXPECT_NE(SampleDataset(config, 8).range_m, a.range_m);
  EXPECT_EQ(a.seed, SampleSeed(1234, 7));
}

TEST(DatasetConfig, DrawsStayInTheirRangesAndMakeTheViewpointTheyDescribe) {
  SmallDataset d;
  d.samples = 300;
  const DatasetConfig config = Read(DatasetJson(d));
  double min_range = 1e9, max_range = 0;
  for (std::size_t i = 0; i < config.num_samples; ++i) {
    const DatasetSample s = SampleDataset(config, i);
    ASSERT_GE(s.range_m, 3000);
    ASSERT_LE(s.range_m, 5000);
    min_range = std::min(min_range, s.range_m);
    max_range = std::max(max_range, s.range_m);
    // The camera is at the drawn range and the Sun at the drawn phase angle.
    const Eigen::Vector3d to_camera = s.geometry.camera.position_m.normalized();
    EXPECT_NEAR(s.geometry.camera.position_m.norm(), s.range_m, 1e-9);
    EXPECT_NEAR(std::acos(std::clamp(s.geometry.sun.direction->dot(to_camera), -1.0, 1.0)),
                s.phase_rad,
                1e-7);
    EXPECT_LE(s.phase_rad, 120 * std::numbers::pi / 180 + 1e-12);
    const double albedo = s.body.material.Parameter("albedo");
    EXPECT_GE(albedo, 0.05);
    EXPECT_LE(albedo, 0.4);
    ASSERT_TRUE(s.noise.has_value());
    ASSERT_TRUE(s.scene.sun.irradiance_W_m2.has_value());
    EXPECT_GE(*s.scene.sun.irradiance_W_m2, 900);
    // Every drawn value is recorded under its JSON path.
    EXPECT_EQ(s.sampled.size(), 5u);
  }
  // 300 uniform draws span most of [3000, 5000].
  EXPECT_LT(min_range, 3100);
  EXPECT_GT(max_range, 4900);
}

TEST(DatasetConfig, RejectsDistributionsThatWouldChangeTheMesh) {
  std::string text = DatasetJson({});
  const std::string fixed = R"("radius_m": 500)";
  text.replace(
      text.find(fixed), fixed.size(), R"("radius_m": {"dist": "uniform", "min": 1, "max": 2})");
  try {
    Read(text);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/body/shape/sphere/radius_m");
    EXPECT_THAT(e.what(), HasSubstr("may not be a distribution"));
  }
}

TEST(DatasetConfig, ADistributionThatCanDrawABadValueFailsOnLoading) {
  SmallDataset d;
  d.material = R"({"model": "lambert", "albedo": {"dist": "uniform", "min": 0.5, "max": 1.5}})";
  try {
    Read(DatasetJson(d));
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/body/material/albedo");
    EXPECT_EQ(e.value(), "1.5");
  }
}

TEST(DatasetConfig, ErrorsNameTheField) {
  std::string text = DatasetJson({});
  text.replace(text.find("\"range_m\""), 9, "\"range_km\"");
  EXPECT_THROW(
      {
        try {
          Read(text);
        } catch (const ConfigError& e) {
          EXPECT_EQ(e.json_path(), "/viewpoint/range_km");
          throw;
        }
      },
      ConfigError);
  SmallDataset d;
  d.labels = R"(["mask_lit", "depth_zz"])";
  EXPECT_THROW(Read(DatasetJson(d)), InputError);
}

}  // namespace
}  // namespace celestim
