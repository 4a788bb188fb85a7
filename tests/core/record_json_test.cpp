// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The shared JSON records (poses, camera intrinsics) and the dataset manifest read back.
#include "core/record_json.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/errors.h"
#include "core/sample_layout.h"
#include "mesh_test_support.h"
#include "tests/support/error_message.h"

namespace celestim {
namespace {

using testing::InputErrorMessage;

TEST(RecordJson, PoseRoundTripsInTheSceneSpelling) {
  Pose pose;
  pose.position_m = {1e12, -2.5, 3.25e-3};
  pose.orientation = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);
  const nlohmann::json json = PoseToJson(pose);
  EXPECT_EQ(json["orientation"], nlohmann::json({0.5, -0.5, 0.5, -0.5}));
  const Pose back = ReadPoseJson(JsonReader(json, "pose.json"));
  EXPECT_EQ(back.position_m, pose.position_m);  // bit for bit: doubles survive the text
  EXPECT_EQ(back.orientation.coeffs(), pose.orientation.coeffs());
}

TEST(RecordJson, PoseRefusesTwoQuaternionsAndUnknownKeys) {
  const nlohmann::json both = {
      {"position_m", {0, 0, 0}}, {"orientation", {1, 0, 0, 0}}, {"orientation_wxyz", {1, 0, 0, 0}}};
  const std::string twice = InputErrorMessage([&] { ReadPoseJson(JsonReader(both, "a.json")); });
  EXPECT_NE(twice.find("a.json"), std::string::npos) << twice;
  EXPECT_NE(twice.find("/orientation_wxyz"), std::string::npos) << twice;
  const nlohmann::json extra = {{"position_m", {0, 0, 0}}, {"orientation", {1, 0, 0, 0}}, {"q", 1}};
  EXPECT_NE(InputErrorMessage([&] { ReadPoseJson(JsonReader(extra, "b.json")); }).find("/q"),
            std::string::npos);
}

TEST(RecordJson, IntrinsicsRoundTripAndStateBothPixelConventions) {
  BrownConrady d;
  d.k1 = -0.21;
  d.p2 = 1e-4;
  const CameraModel camera(640, 480, 800.5, 801.25, 320.25, 240.75, d);
  const nlohmann::json json = CameraIntrinsicsToJson(camera);
  // OpenCV puts pixel centres at integers: its principal point is 0.5 px less.
  EXPECT_DOUBLE_EQ(json["K_opencv"][0][2].get<double>(), 319.75);
  EXPECT_DOUBLE_EQ(json["K_opencv"][1][2].get<double>(), 240.25);
  const CameraModel back = ReadCameraIntrinsicsJson(JsonReader(json, "l1.json"));
  EXPECT_EQ(back.width(), 640);
  EXPECT_EQ(back.height(), 480);
  EXPECT_EQ(back.fx(), camera.fx());
  EXPECT_EQ(back.fy(), camera.fy());
  EXPECT_EQ(back.cx(), camera.cx());
  EXPECT_EQ(back.cy(), camera.cy());
  EXPECT_EQ(back.distortion().k1, d.k1);
  EXPECT_EQ(back.distortion().p2, d.p2);
  nlohmann::json bad = json;
  bad["fy_px"] = 0;
  const std::string message =
      InputErrorMessage([&] { ReadCameraIntrinsicsJson(JsonReader(bad, "l1.json")); });
  EXPECT_NE(message.find("/fy_px"), std::string::npos) << message;
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(SampleLayout, ManifestReadsRelativeAndMovedAbsolutePaths) {
  TempDir dir;
  fs::create_directories(dir.File("img"));
  fs::create_directories(dir.File("labels/mask_lit/Bennu_1"));
  WriteText(dir.File("img/000000.png"), "");
  WriteText(dir.File("labels/mask_lit/Bennu_1/000001.png"), "");
  // Line 2 was written where the dataset used to be: its paths are found by their tails.
  WriteText(dir.File("manifest.jsonl"),
            R"({"sample": 0, "image_png": "img/000000.png", "l1": "l1/000000.json"})"
            "\n\n"
            R"({"sample": 1, "radiance_tiff": "/old/place/radiance/000001.tiff",)"
            R"( "labels": {"mask_lit/Bennu 1": "/old/place/labels/mask_lit/Bennu_1/000001.png"}})"
            "\n");
  const std::vector<ManifestSample> samples = ReadManifest(dir.File(""));
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].sample, 0u);
  EXPECT_EQ(fs::path(samples[0].Image()), fs::path(dir.File("img/000000.png")));
  EXPECT_EQ(fs::path(samples[0].files.l1_json), fs::path(dir.File("l1/000000.json")));
  EXPECT_EQ(samples[1].sample, 1u);
  EXPECT_EQ(fs::path(samples[1].Image()), fs::path(dir.File("radiance/000001.tiff")));
  EXPECT_EQ(fs::path(samples[1].files.labels.at("mask_lit/Bennu 1")),
            fs::path(dir.File("labels/mask_lit/Bennu_1/000001.png")));
  EXPECT_TRUE(HasManifest(dir.File("")));
}

TEST(SampleLayout, AManifestLineWithoutAnImageNamesTheLine) {
  TempDir dir;
  WriteText(dir.File("manifest.jsonl"),
            R"({"sample": 0, "image_png": "img/000000.png"})"
            "\n"
            R"({"sample": 1, "l1": "l1/000001.json"})"
            "\n");
  const std::string message = InputErrorMessage([&] { ReadManifest(dir.File("")); });
  EXPECT_NE(message.find("manifest.jsonl:2"), std::string::npos) << message;
  EXPECT_NE(message.find("no image"), std::string::npos) << message;
  EXPECT_FALSE(HasManifest(dir.File("img")));
}

}  // namespace
}  // namespace celestim
