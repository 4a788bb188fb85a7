// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_config.h"
#include "noise/noise_pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/errors.h"

namespace celestim {
namespace {

using Json = nlohmann::json;

NoiseConfig Read(const Json& json) { return ReadNoiseConfig(json, "noise.json"); }

NoiseOptions Options(const Json& json) { return SampleNoiseOptions(Read(json), 0).options; }

// Expects a ConfigError at `path` (as written in the file) whose message contains `text`.
void ExpectError(const Json& json, const std::string& path, const std::string& text = "") {
  try {
    Read(json);
    ADD_FAILURE() << "no error for " << json.dump();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), path) << e.what();
    EXPECT_EQ(e.file(), "noise.json");
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

const Json kFullNative = {
    {"seed", 12},
    {"description", "every step"},
    {"gaussian_blur", {{"sigma_px", {1.0, 2.0}}, {"filter_size_px", 7}}},
    {"motion_blur", {{"length_px", 9}, {"angle_deg", 30}}},
    {"generic_noise", {{"type", "salt_pepper"}, {"density", 0.1}, {"salt_fraction", 0.25}}},
    {"gamma", {{"gamma", 1.2}, {"input_range", {0.1, 0.9}}, {"output_range", {0, 1}}}},
    {"brightness", {{"gain", 1.17}}},
    {"dead_pixels", {{"count", 5}, {"pixels", {{1, 2}, {3, 4}}}, {"value", 1}}},
    {"dead_buckets", {{"rows", 1}, {"columns", 2}, {"random", 3}, {"row_probability", 0.25}}},
    {"blooming", {{"sigma_px", 10}, {"threshold", 0.98}, {"amplitude", 0.5}}},
    {"radiation_lines",
     {{"count", 4}, {"length_px", {5, 40}}, {"intensity", 0.8}, {"width_px", 2}}},
    {"sensor",
     {{"gain_dn_per_e", 0.2}, {"bit_depth", 12}, {"camera_seed", 3}, {"input_unit", "photons"}}}};

TEST(NoiseConfig, ReadsEveryNativeField) {
  const NoiseConfig config = Read(kFullNative);
  EXPECT_FALSE(config.corto_form);
  EXPECT_EQ(config.seed, 12u);
  const NoiseOptions o = SampleNoiseOptions(config, 0).options;
  ASSERT_TRUE(o.gaussian_blur && o.motion_blur && o.generic_noise && o.gamma && o.brightness &&
              o.dead_pixels && o.dead_buckets && o.blooming && o.radiation_lines && o.sensor);
  EXPECT_EQ(o.gaussian_blur->sigma_vertical_px, 1.0);
  EXPECT_EQ(o.gaussian_blur->sigma_horizontal_px, 2.0);
  EXPECT_EQ(o.gaussian_blur->filter_rows, 7);
  EXPECT_EQ(o.gaussian_blur->filter_cols, 7);
  EXPECT_EQ(o.motion_blur->angle_deg, 30);
  EXPECT_EQ(o.generic_noise->type, GenericNoiseType::kSaltPepper);
  EXPECT_EQ(o.generic_noise->salt_fraction, 0.25);
  EXPECT_EQ(o.gamma->low_in, 0.1);
  EXPECT_EQ(o.brightness->gain, 1.17);
  EXPECT_EQ(o.dead_pixels->pixels.size(), 2u);
  EXPECT_EQ(o.dead_pixels->pixels[1], cv::Point(3, 4));
  EXPECT_EQ(o.dead_buckets->row_probability, 0.25);
  EXPECT_EQ(o.dead_buckets->value, 0.0);
  EXPECT_EQ(o.blooming->amplitude, 0.5);
  EXPECT_EQ(o.radiation_lines->intensity_min, 0.8);
  EXPECT_EQ(o.radiation_lines->intensity_max, 0.8);
  EXPECT_EQ(o.radiation_lines->length_max_px, 40);
  EXPECT_EQ(o.sensor->input_unit, EmvaSensorOptions::InputUnit::kPhotons);
  EXPECT_EQ(o.sensor->camera_seed, 3u);
  EXPECT_EQ(o.sensor->bit_depth, 12);
}

TEST(NoiseConfig, ToJsonRoundTrips) {
  const NoiseOptions o = Options(kFullNative);
  const Json written = NoiseOptionsToJson(o);
  const NoiseOptions back = ReadNoiseOptions(JsonReader(written, "written.json"));
  EXPECT_EQ(NoiseOptionsToJson(back), written);
  EXPECT_EQ(written["generic_noise"]["type"], "salt_pepper");
  EXPECT_EQ(written["gaussian_blur"]["filter_size_px"], Json({7, 7}));
}

TEST(NoiseConfig, DefaultsPerStep) {
  const NoiseOptions o =
      Options({{"generic_noise", {{"type", "speckle"}}}, {"gaussian_blur", Json::object()}});
  EXPECT_EQ(o.generic_noise->variance, 0.05);  // imnoise's speckle default
  EXPECT_EQ(Options({{"generic_noise", Json::object()}}).generic_noise->variance, 0.01);
  EXPECT_EQ(o.gaussian_blur->sigma_vertical_px, 0.5);
  EXPECT_FALSE(o.motion_blur);
}

TEST(NoiseConfig, DisabledStepsAreAbsentButChecked) {
  EXPECT_FALSE(Options({{"motion_blur", {{"enabled", false}, {"length_px", 5}}}}).motion_blur);
  ExpectError({{"motion_blur", {{"enabled", false}, {"lenght_px", 5}}}},
              "/motion_blur/lenght_px",
              "unknown field");
}

TEST(NoiseConfig, ErrorsNameFileFieldAndValue) {
  ExpectError({{"gaussian_blur", {{"sigma", 1}}}}, "/gaussian_blur/sigma", "unknown field");
  ExpectError({{"generic_noise", {{"variance", -1}}}}, "/generic_noise/variance", "(value: -1)");
  ExpectError({{"generic_noise", {{"type", "pink"}}}}, "/generic_noise/type", "unknown noise type");
  ExpectError({{"radiation_lines", {{"length_px", {30, 20}}}}},
              "/radiation_lines/length_px/1",
              "(value: 20)");
  ExpectError({{"dead_pixels", {{"pixels", {{1, 2, 3}}}}}}, "/dead_pixels/pixels/0");
  ExpectError({{"sensor", {{"bit_depth", 20}}}}, "/sensor/bit_depth");
  ExpectError({{"gamma", {{"gamma", 0}}}}, "/gamma/gamma");
  ExpectError({{"bluring", Json::object()}}, "/bluring", "unknown field");
  ExpectError({{"seed", -3}}, "/seed");
}

TEST(NoiseConfig, DistributionsAreCheckedAtTheirBounds) {
  // A normal variance can go negative: caught on loading, naming the drawable value.
  ExpectError(
      {{"generic_noise", {{"variance", {{"dist", "normal"}, {"mean", 0.01}, {"std", 0.01}}}}}},
      "/generic_noise/variance",
      "its distribution can draw");
  EXPECT_NO_THROW(
      Read({{"generic_noise",
             {{"variance", {{"dist", "normal"}, {"mean", 0.01}, {"std", 0.01}, {"min", 0}}}}}}));
  // An integer field needs "integer": true.
  ExpectError({{"dead_pixels", {{"count", {{"dist", "uniform"}, {"min", 0}, {"max", 10}}}}}},
              "/dead_pixels/count",
              "\"integer\": true");
  const NoiseConfig ok =
      Read({{"dead_pixels",
             {{"count", {{"dist", "uniform"}, {"min", 0}, {"max", 10}, {"integer", true}}}}}});
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const SampledNoiseOptions s = SampleNoiseOptions(ok, seed);
    ASSERT_EQ(s.sampled.size(), 1u);
    EXPECT_EQ(s.sampled[0].path, "/dead_pixels/count");
    EXPECT_EQ(s.options.dead_pixels->count, s.sampled[0].value.get<int>());
    EXPECT_TRUE(s.options.dead_pixels->count >= 0 && s.options.dead_pixels->count <= 10);
  }
  ExpectError(
      {{"gamma", {{"gamma", {{"dist", "uniform"}, {"min", 0.5}, {"max", 1.5}, {"step", 1}}}}}},
      "/gamma/gamma/step",
      "unknown field");
}

TEST(NoiseConfig, RandomEnableSwitch) {
  const NoiseConfig config =
      Read({{"motion_blur",
             {{"enabled", {{"dist", "choice"}, {"values", {true, false}}, {"weights", {1, 3}}}}}}});
  int on = 0;
  for (std::uint64_t seed = 0; seed < 4000; ++seed)
    on += SampleNoiseOptions(config, seed).options.motion_blur.has_value();
  EXPECT_NEAR(on / 4000.0, 0.25, 5 * std::sqrt(0.25 * 0.75 / 4000));
}

// CORTO's demo dictionary (corto-formats.md §7).
const Json kCortoDemo = {{"sigma_blur", 0.5},  {"motion_length", 1.2},
                         {"motion_theta", 30}, {"sensor_noise_type", "gaussian"},
                         {"mean", 0.1},        {"variance", 1e-4},
                         {"amount", 0.01},     {"ratio", 0.5},
                         {"bright", 1},        {"n_dead_px", 5},
                         {"n_sat_buckets", 2}, {"blooms", 1},
                         {"blooms_val", 255},  {"sigma_blooms", 10},
                         {"rad", 1},           {"n_rad_strides", 50},
                         {"L_min_s", 2},       {"L_max_s", 20},
                         {"I_min_s", 1.0},     {"I_max_s", 1.0},
                         {"rad_linewidth", 1}};

TEST(NoiseConfig, CortoParameterNames) {
  const NoiseConfig config = Read(kCortoDemo);
  EXPECT_TRUE(config.corto_form);
  const NoiseOptions o = SampleNoiseOptions(config, 0).options;
  EXPECT_EQ(o.gaussian_blur->sigma_vertical_px, 0.5);
  EXPECT_EQ(o.motion_blur->length_px, 1.2);
  EXPECT_EQ(o.motion_blur->angle_deg, 30);
  EXPECT_EQ(o.generic_noise->type, GenericNoiseType::kGaussian);
  EXPECT_EQ(o.generic_noise->mean, 0.1);
  EXPECT_EQ(o.generic_noise->variance, 1e-4);
  EXPECT_EQ(o.generic_noise->density, 0.01);
  EXPECT_EQ(o.gamma->gamma, 1);
  EXPECT_EQ(o.dead_pixels->count, 5);
  EXPECT_EQ(o.dead_pixels->value, 1.0);  // CORTO's dead pixels are hot
  EXPECT_EQ(o.dead_buckets->random, 2);
  EXPECT_EQ(o.dead_buckets->value, 1.0);
  EXPECT_EQ(o.blooming->threshold, 1.0);
  EXPECT_EQ(o.blooming->sigma_px, 10);
  EXPECT_EQ(o.radiation_lines->count, 50);
  EXPECT_EQ(o.radiation_lines->length_min_px, 2);
  EXPECT_EQ(o.radiation_lines->length_max_px, 20);
  EXPECT_EQ(o.radiation_lines->intensity_min, 1.0);
  EXPECT_EQ(o.radiation_lines->width_px, 1);
}

TEST(NoiseConfig, CortoSwitchesListsAndErrors) {
  Json corto = kCortoDemo;
  corto["rad"] = 0;
  corto["blooms"] = 0;
  corto["dead_px_x"] = {1, 2, 3};
  corto["dead_px_y"] = {4, 5, 6};
  corto["n_dead_px"] = 2;
  const NoiseOptions o = Options(corto);
  EXPECT_FALSE(o.radiation_lines);
  EXPECT_FALSE(o.blooming);
  EXPECT_EQ(o.dead_pixels->count, 0);
  ASSERT_EQ(o.dead_pixels->pixels.size(), 2u);
  EXPECT_EQ(o.dead_pixels->pixels[1], cv::Point(2, 5));

  ExpectError({{"sigma_blur", -1}}, "/sigma_blur", "(value: -1)");
  ExpectError(
      {{"sigma_blur", 1}, {"gaussian_blur", Json::object()}}, "/gaussian_blur", "unknown field");
  ExpectError({{"rad", 2}}, "/rad", "0 or 1");
  ExpectError({{"blooms_val", 300}}, "/blooms_val", "(as /blooming/threshold) (value: 300)");
  ExpectError({{"rad", 1}, {"L_min_s", 30}, {"L_max_s", 20}}, "/L_max_s", "(value: 20)");
  ExpectError({{"rad", 1}, {"I_min_s", -0.5}}, "/I_min_s", "(value: -0.5)");
  ExpectError({{"sensor_noise_type", "brown"}}, "/sensor_noise_type");
}

// CORTO lists dead pixels in a 2048² frame whatever the image size: on a 512² image they land at
// the same place in the image (x/4), and the record says they were scaled, instead of a refusal.
TEST(NoiseConfig, CortoDeadPixelListsAreScaledToTheImageWithANote) {
  const Json corto = {{"dead_px_x", {0, 1024, 2047}}, {"dead_px_y", {2047, 1024, 3}}};
  const NoiseOptions o = Options(corto);
  EXPECT_EQ(o.dead_pixels->pixels_frame, cv::Size(2048, 2048));
  const cv::Mat image(512, 256, CV_8UC1, cv::Scalar(10));
  const NoiseOutput out = ApplyNoise(image, o, 1);
  ASSERT_EQ(out.record.dead_pixels.size(), 3u);
  EXPECT_EQ(out.record.dead_pixels[0], cv::Point(0, 511));  // (x + 0.5) · 256 / 2048
  EXPECT_EQ(out.record.dead_pixels[1], cv::Point(128, 256));
  EXPECT_EQ(out.record.dead_pixels[2], cv::Point(255, 0));
  EXPECT_EQ(out.image.at<std::uint8_t>(511, 0), 255);  // hot, as CORTO sets them
  ASSERT_EQ(out.record.notes.size(), 1u);
  EXPECT_EQ(out.record.notes[0],
            "dead_pixels: 3 listed pixels of a 2048x2048 frame scaled to the 256x512 image");
  // On a 2048² image nothing is scaled and nothing is said.
  EXPECT_TRUE(ApplyNoise(cv::Mat(2048, 2048, CV_8UC1, cv::Scalar(10)), o, 1).record.notes.empty());
  // A pixel outside CORTO's frame is still an error naming the frame.
  EXPECT_THROW(ApplyNoise(image, Options({{"dead_px_x", {2048}}, {"dead_px_y", {0}}}), 1),
               InputError);
}

TEST(NoiseConfig, CortoRandomisedRangesReportCortoPaths) {
  // The ranges of CORTO's scripts/test_noise.py.
  const Json corto = {{"sigma_blur", {{"dist", "uniform"}, {"min", 0.5}, {"max", 2}}},
                      {"motion_length", {{"dist", "uniform"}, {"min", 1.2}, {"max", 3}}},
                      {"motion_theta", {{"dist", "uniform"}, {"min", 0}, {"max", 360}}},
                      {"sensor_noise_type", "gaussian"},
                      {"mean", {{"dist", "log_uniform"}, {"min", 1e-3}, {"max", 0.25}}},
                      {"variance", {{"dist", "log_uniform"}, {"min", 1e-5}, {"max", 1e-3}}},
                      {"bright", {{"dist", "uniform"}, {"min", 0.5}, {"max", 1.5}}},
                      {"blooms_val", {{"dist", "choice"}, {"values", {250, 255}}}}};
  const NoiseConfig config = Read(corto);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const SampledNoiseOptions s = SampleNoiseOptions(config, seed);
    ASSERT_EQ(s.sampled.size(), 7u);
    std::map<std::string, double> drawn;
    for (const SampledParameter& p : s.sampled) drawn[p.path] = p.value.get<double>();
    EXPECT_EQ(drawn.at("/sigma_blur"), s.options.gaussian_blur->sigma_vertical_px);
    EXPECT_EQ(drawn.at("/bright"), s.options.gamma->gamma);
    EXPECT_GE(s.options.generic_noise->variance, 1e-5 * (1 - 1e-9));
    EXPECT_LE(s.options.generic_noise->mean, 0.25 * (1 + 1e-9));
    EXPECT_TRUE(s.options.blooming->threshold == 1.0 ||
                s.options.blooming->threshold == 250.0 / 255);
    EXPECT_EQ(drawn.at("/blooms_val") / 255, s.options.blooming->threshold);
  }
  // A bad bound is reported at the CORTO key.
  ExpectError(
      {{"sigma_blur", {{"dist", "uniform"}, {"min", -1}, {"max", 2}}}}, "/sigma_blur", "can draw");
}

TEST(NoiseConfig, LoadsFiles) {
  const auto path = std::filesystem::temp_directory_path() / "celestim_noise_config_test.json";
  std::ofstream(path) << R"({"gaussian_blur": {"sigma_px": NaN}})";
  try {
    LoadNoiseConfig(path.string());
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.json_path(), "/gaussian_blur/sigma_px");
    EXPECT_EQ(e.file(), path.string());
  }
  std::filesystem::remove(path);
  EXPECT_THROW(LoadNoiseConfig("/nonexistent/noise.json"), InputError);
}

TEST(ImageSeed, DependsOnRunSeedAndName) {
  EXPECT_EQ(ImageSeed(1, "a.png"), ImageSeed(1, "a.png"));
  EXPECT_NE(ImageSeed(1, "a.png"), ImageSeed(2, "a.png"));
  EXPECT_NE(ImageSeed(1, "a.png"), ImageSeed(1, "b.png"));
}

}  // namespace
}  // namespace celestim
