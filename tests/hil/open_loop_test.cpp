// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Open-loop runs on the noise-only bench and on the mock display seen by the screen camera:
// every sample complete, images and labels equal to render/'s own job runner (an independent
// path through the renderer), resumption without duplicates, frame markers verified, retries
// counted, bad input named.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/sample_layout.h"
#include "display/frame_marker.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "killed_run.h"
#include "postproc/runner.h"
#include "render/job_runner.h"
#include "tests/support/error_message.h"
#include "tests/support/generated_body.h"
#include "validation/pipeline.h"
#include "validation/template_sources.h"

namespace celestim {
namespace {
namespace fs = std::filesystem;
using testing::ApproachJob;
using testing::TempDir;

// Reference renders through render/job_runner (img/NNNNNN.png, l1/NNNNNN.json).
std::string RenderReference(const RenderJob& job, const TempDir& dir) {
  JobRunOptions options;
  options.output_dir = (dir / "reference").string();
  options.progress = false;
  RunRenderJob(job, options);
  return options.output_dir;
}

std::size_t CountSamples(const std::string& dataset) {
  std::size_t n = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(dataset) / "samples")) {
    n += entry.is_directory();
  }
  return n;
}

void ExpectComplete(const std::string& sample_dir) {
  for (const char* f : {"image.png", "l1.json", "transform.json"}) {
    EXPECT_TRUE(fs::exists(fs::path(sample_dir) / f)) << sample_dir << "/" << f;
  }
}

TEST(OpenLoop, NoiseOnlyBenchMatchesDirectRendersAndResumes) {
  TempDir dir("noise-only");
  const RenderJob job = ApproachJob(96, 12);
  const std::string reference = RenderReference(job, dir);
  BenchConfig config;  // no display: the noise-only path, and no noise block: the render as is
  Bench bench = BuildBench(config, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  options.max_new_samples = 5;
  OpenLoopResult first = RunOpenLoop(bench, job, options);
  EXPECT_EQ(first.written, 5u);
  EXPECT_EQ(CountSamples(options.output_dir), 5u);
  options.max_new_samples = 0;
  OpenLoopResult second = RunOpenLoop(bench, job, options);
  EXPECT_EQ(second.skipped, 5u);
  EXPECT_EQ(second.written, 7u);
  EXPECT_EQ(CountSamples(options.output_dir), 12u);
  for (std::size_t i = 0; i < job.geometry.samples.size(); ++i) {
    const std::string sample = options.output_dir + "/samples/" + SampleName(i);
    ExpectComplete(sample);
    const cv::Mat image = ReadImage(sample + "/image.png");
    const cv::Mat expected = ReadImage(reference + "/img/" + SampleName(i) + ".png");
    EXPECT_EQ(cv::norm(image, expected, cv::NORM_INF), 0.0) << "sample " << i;
    EXPECT_EQ(ParseJsonFile(sample + "/l1.json"),
              ParseJsonFile(reference + "/l1/" + SampleName(i) + ".json"))
        << "sample " << i;
    const nlohmann::json transform = ParseJsonFile(sample + "/transform.json");
    EXPECT_EQ(transform["image_from_rendered"], nlohmann::json({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}));
    EXPECT_EQ(transform["sample"], i);
  }
  EXPECT_TRUE(fs::is_empty(fs::path(options.output_dir) / ".partial"));
  const nlohmann::json timing = ParseJsonFile(options.output_dir + "/timing.json");
  EXPECT_EQ(timing["frames"], 7);
  EXPECT_EQ(timing["stages"]["render"]["count"], 7);
  EXPECT_GT(timing["end_to_end_hz"].get<double>(), 0.0);
  // Another trajectory into the same dataset is refused.
  RenderJob other = ApproachJob(96, 13);
  EXPECT_THROW(RunOpenLoop(bench, other, options), InputError);
}

TEST(OpenLoop, NoiseModelIsAppliedAndReproducible) {
  TempDir dir("noise");
  const RenderJob job = ApproachJob(64, 3);
  const nlohmann::json noise = {
      {"generic_noise", {{"type", "gaussian"}, {"mean", 0.0}, {"variance", 0.0025}}}};
  const fs::path noise_file = dir / "noise.json";
  std::ofstream(noise_file) << noise.dump();
  BenchConfig config = ParseBenchConfig({{"noise", noise_file.filename().string()}, {"seed", 5}},
                                        (dir / "bench.json").string());
  for (const char* name : {"a", "b"}) {
    Bench bench = BuildBench(config, job);
    OpenLoopOptions options;
    options.output_dir = (dir / name).string();
    options.progress = false;
    options.labels = false;
    RunOpenLoop(bench, job, options);
    EXPECT_FALSE(fs::exists(options.output_dir + "/samples/000000/l1.json"));
  }
  const std::string reference = RenderReference(job, dir);
  for (std::size_t i = 0; i < 3; ++i) {
    const cv::Mat a = ReadImage((dir / "a").string() + "/samples/" + SampleName(i) + "/image.png");
    const cv::Mat b = ReadImage((dir / "b").string() + "/samples/" + SampleName(i) + "/image.png");
    const cv::Mat clean = ReadImage(reference + "/img/" + SampleName(i) + ".png");
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);  // same seed, same noise
    cv::Mat difference;
    cv::absdiff(a, clean, difference);
    // σ = 0.05 of full scale ≈ 12.75 DN: the rms difference is near it (clipping lowers it).
    const double rms = std::sqrt(cv::mean(difference.mul(difference))[0]);
    EXPECT_GT(rms, 6.0);
    EXPECT_LT(rms, 14.0);
  }
}

nlohmann::json ScreenBenchJson(int screen_px) {
  return {{"display",
           {{"type", "mock"},
            {"width_px", screen_px},
            {"height_px", screen_px},
            {"frame_markers", {{"corner", "top_left"}, {"cell_px", 3}}}}},
          {"camera", {{"type", "screen"}}}};
}

// A camera that sees the screen 100 px to the left of where the bench assumes cannot read a
// marker in the top-left corner: the bench is refused before the first frame, with the margin
// that would work (cell centres 0.5 cell inside the view: 102 px for 6-px cells).
TEST(OpenLoop, AMarkerOutsideTheCameraViewIsRefusedBeforeTheFirstFrame) {
  TempDir dir("marker-outside");
  const RenderJob job = ApproachJob(128, 3);
  nlohmann::json json = ScreenBenchJson(240);
  json["display"]["frame_markers"] = {{"corner", "top_left"}, {"cell_px", 6}};
  json["calibration"] = {{"camera_from_screen", {{1, 0, -100}, {0, 1, 0}, {0, 0, 1}}}};
  const BenchConfig config = ParseBenchConfig(json, (dir / "bench.json").string());
  const std::string message = testing::InputErrorMessage([&] { BuildBench(config, job); });
  EXPECT_NE(message.find("cannot see the frame marker"), std::string::npos) << message;
  EXPECT_NE(message.find("outside the camera's 240x240 view"), std::string::npos) << message;
  EXPECT_NE(
      message.find(R"(set display.frame_markers to {"corner": "top_left", "margin_px": 102})"),
      std::string::npos)
      << message;
  // With that setting the check passes (the screen camera here does not really see the shifted
  // view, so the run itself is tested on the mock bench of the docs' example).
  json["display"]["frame_markers"]["margin_px"] = 102;
  EXPECT_NO_THROW(BuildBench(ParseBenchConfig(json, (dir / "bench.json").string()), job));
}

// A bench without a calibration shows the render pixel for pixel; when it does not fit, the
// error says that the calibration is what is missing, and how to make one.
TEST(OpenLoop, ARenderLargerThanTheScreenWithoutACalibrationSaysWhatIsMissing) {
  TempDir dir("no-calibration");
  const RenderJob job = ApproachJob(256, 1);
  const BenchConfig config = ParseBenchConfig(ScreenBenchJson(160), (dir / "bench.json").string());
  const std::string message = testing::InputErrorMessage([&] { BuildBench(config, job); });
  EXPECT_NE(message.find("bench.json: the bench has no \"calibration\""), std::string::npos)
      << message;
  EXPECT_NE(message.find("256x256 render is shown pixel for pixel"), std::string::npos) << message;
  EXPECT_NE(message.find("does not fit on the 160x160 screen"), std::string::npos) << message;
  EXPECT_NE(message.find("celestim calibrate geometric --bench"), std::string::npos) << message;
}

// Without a calibration the camera is taken to see the screen pixel for pixel: a 384² camera
// cannot see a render placed at (500, 500) of a 640² screen. Refused before the first frame.
TEST(OpenLoop, ARenderedImageOutsideTheCameraViewIsRefusedBeforeTheFirstFrame) {
  TempDir dir("field-outside");
  const RenderJob job = ApproachJob(128, 1);
  fs::copy_file(fs::path(CELESTIM_SOURCE_DIR) / "docs/examples/mock-bench/optics.json",
                dir / "optics.json");
  nlohmann::json json = {{"display", {{"type", "mock"}, {"offset_px", {500, 500}}}},
                         {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
                         {"verification", {{"markers", false}}}};
  const std::string message = testing::InputErrorMessage(
      [&] { BuildBench(ParseBenchConfig(json, (dir / "bench.json").string()), job); });
  EXPECT_NE(message.find("the camera does not see the rendered image"), std::string::npos)
      << message;
  EXPECT_NE(message.find("lands at camera pixels (500, 500)"), std::string::npos) << message;
  EXPECT_NE(message.find("outside its 384x384 view"), std::string::npos) << message;
  json["display"]["offset_px"] = {100, 100};
  EXPECT_NO_THROW(BuildBench(ParseBenchConfig(json, (dir / "bench.json").string()), job));
}

TEST(OpenLoop, MockDisplayThroughScreenCameraIsVerifiedFrameByFrame) {
  TempDir dir("screen");
  const RenderJob job = ApproachJob(128, 6);
  const std::string reference = RenderReference(job, dir);
  // A 160² screen: the 128² render is centred at (16, 16); the marker (42 × 30 px) sits in the
  // top-left corner and overlaps the image's corner by 26 × 14 px.
  const BenchConfig config = ParseBenchConfig(ScreenBenchJson(160), (dir / "bench.json").string());
  Bench bench = BuildBench(config, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  EXPECT_EQ(result.written, 6u);
  EXPECT_EQ(result.dropped, 0u);
  EXPECT_EQ(result.timing["mismatched"], 0);
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string sample = options.output_dir + "/samples/" + SampleName(i);
    const nlohmann::json transform = ParseJsonFile(sample + "/transform.json");
    EXPECT_EQ(transform["bench"]["marker"]["frame_id"], i);
    // Rendered pixel (c, r) lands at screen (c + 16, r + 16).
    EXPECT_EQ(transform["image_from_rendered"][0][2], 16.0);
    const cv::Mat image = ReadImage(sample + "/image.png");
    ASSERT_EQ(image.size(), cv::Size(160, 160));
    const cv::Mat expected = ReadImage(reference + "/img/" + SampleName(i) + ".png");
    cv::Mat shown = image(cv::Rect(16, 16, 128, 128)).clone();
    cv::Mat expected_outside_marker = expected.clone();
    shown(cv::Rect(0, 0, 26, 14)).setTo(0);
    expected_outside_marker(cv::Rect(0, 0, 26, 14)).setTo(0);
    EXPECT_EQ(cv::norm(shown, expected_outside_marker, cv::NORM_INF), 0.0) << "sample " << i;
  }
  const nlohmann::json timing = ParseJsonFile(options.output_dir + "/timing.json");
  for (const char* stage : {"render", "warp", "present", "grab", "verify", "save", "end_to_end"}) {
    EXPECT_EQ(timing["stages"][stage]["count"], 6) << stage;
  }
}

// A camera that always delivers the previous frame first (a free-running camera's stale
// buffer), to exercise the mismatch → grab again policy.
// A camera that forwards to another; tests override Grab to falsify what it sees.
class ForwardingCamera : public Camera {
 public:
  explicit ForwardingCamera(std::unique_ptr<Camera> inner) : inner_(std::move(inner)) {}
  CameraInfo info() const override { return inner_->info(); }
  AppliedCameraSettings Configure(const CameraSettings& s) override { return inner_->Configure(s); }
  AppliedCameraSettings applied() const override { return inner_->applied(); }
  std::vector<CameraFeature> Features() const override { return {}; }
  void Start() override { inner_->Start(); }
  void Stop() override { inner_->Stop(); }
  bool streaming() const override { return inner_->streaming(); }
  void SoftwareTrigger() override {}
  Frame Grab(double timeout_s) override { return inner_->Grab(timeout_s); }
  StreamStatistics statistics() const override { return {}; }

 private:
  std::unique_ptr<Camera> inner_;
};

class LaggingCamera final : public ForwardingCamera {
 public:
  using ForwardingCamera::ForwardingCamera;
  // After the screen changes, the first grab is the frame before the change.
  Frame Grab(double timeout_s) override {
    Frame now = ForwardingCamera::Grab(timeout_s);
    if (!last_.image.empty() && !served_stale_ &&
        cv::norm(now.image, last_.image, cv::NORM_INF) != 0) {
      served_stale_ = true;
      return last_;
    }
    served_stale_ = false;
    last_ = now;
    return now;
  }

 private:
  Frame last_;
  bool served_stale_ = false;
};

TEST(OpenLoop, StaleFramesAreDetectedAndRetried) {
  MockDisplayOptions screen;
  screen.width_px = screen.height_px = 96;
  screen.presentation.markers.enabled = true;
  screen.presentation.markers.cell_px = 3;
  auto display = std::make_unique<MockDisplay>(screen);
  auto camera = std::make_unique<LaggingCamera>(MakeScreenCamera(*display));
  auto warp = MakePlacementWarp({96, 96}, *display, cv::Matx33d::eye());
  RetryPolicy policy;
  auto path =
      MakeDisplayCameraPath(std::move(display), std::move(camera), std::move(warp), policy, false);
  RenderedImage rendered;
  rendered.image = cv::Mat(96, 96, CV_8UC1, cv::Scalar(40));
  FrameCounters counters;
  for (std::uint32_t id = 10; id < 14; ++id) {
    const AcquiredImage acquired = path->Acquire(rendered, id, 8, counters);
    EXPECT_EQ(acquired.frame_id, id);
    EXPECT_EQ(acquired.record["marker"]["frame_id"], id);
  }
  EXPECT_GE(counters.mismatched, 3u);  // every frame after the first saw a stale grab first
  // A policy of one grab per show, one show: the stale frame drops it.
  policy.grabs_per_show = 1;
  policy.shows = 1;
  MockDisplayOptions screen2 = screen;
  auto display2 = std::make_unique<MockDisplay>(screen2);
  auto camera2 = std::make_unique<LaggingCamera>(MakeScreenCamera(*display2));
  auto warp2 = MakePlacementWarp({96, 96}, *display2, cv::Matx33d::eye());
  auto strict = MakeDisplayCameraPath(
      std::move(display2), std::move(camera2), std::move(warp2), policy, false);
  strict->Acquire(rendered, 1, 8, counters);
  EXPECT_THROW(strict->Acquire(rendered, 2, 8, counters), FrameDropped);
}

TEST(OpenLoop, TrajectoryCsvRoundTripsAndErrorsNameTheLine) {
  TempDir dir("csv");
  const RenderJob job = ApproachJob(32, 4);
  const fs::path csv = dir / "trajectory.csv";
  std::ofstream(csv) << "# approach\n" << TrajectoryCsv(job.geometry);
  const GeometryDesc back = LoadTrajectoryCsv(csv.string(), 1);
  ASSERT_EQ(back.samples.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.samples[i].camera.position_m, job.geometry.samples[i].camera.position_m);
    EXPECT_NEAR(back.samples[i].camera.orientation.angularDistance(
                    job.geometry.samples[i].camera.orientation),
                0.0,
                1e-12);
  }
  std::ofstream(csv) << "camera_x_m,camera_y_m\n1,2\n";
  try {
    LoadTrajectoryCsv(csv.string(), 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_z_m"), std::string::npos) << e.what();
  }
  std::string text = TrajectoryCsv(job.geometry);
  text.replace(text.find('\n') + 1, 1, "x");
  std::ofstream(csv) << text;
  try {
    LoadTrajectoryCsv(csv.string(), 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: column 'camera_x_m'"), std::string::npos) << e.what();
  }
}

TEST(BenchConfigTest, ErrorsNameFieldAndValue) {
  const auto message = [](const nlohmann::json& json) {
    try {
      ParseBenchConfig(json, "bench.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({{"display", {{"type", "crt"}}}}).find("/display/type"), std::string::npos);
  EXPECT_NE(message({{"display", {{"type", "mock"}}}}).find("camera"), std::string::npos);
  EXPECT_NE(
      message({{"display", {{"type", "mock"}}}, {"camera", {{"type", "mock"}}}}).find("optics"),
      std::string::npos);
  EXPECT_NE(message({{"output", {{"bit_depth", 12}}}}).find("/output/bit_depth"),
            std::string::npos);
  EXPECT_NE(message({{"verification", {{"shows", 0}}}}).find("/verification/shows"),
            std::string::npos);
  EXPECT_NE(message({{"pipline_depth", 2}}).find("pipline_depth"), std::string::npos);
  const nlohmann::json fake_on_lan = {
      {"display", {{"type", "mock"}}},
      {"camera", {{"type", "fake-gige"}, {"optics", "o.json"}, {"address", "192.168.1.7"}}}};
  EXPECT_NE(message(fake_on_lan).find("/camera/address"), std::string::npos);
  const nlohmann::json address_for_mock = {
      {"display", {{"type", "mock"}}},
      {"camera", {{"type", "mock"}, {"optics", "o.json"}, {"address", "127.0.0.2"}}}};
  EXPECT_NE(message(address_for_mock).find("/camera/address"), std::string::npos);
  EXPECT_NE(message({{"display", {{"type", "glfw"}}}, {"camera", {{"type", "fake-gige"}}}})
                .find("/camera/optics"),
            std::string::npos);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// bench.json "postproc": every HIL sample is the S2 crop of postproc/'s own offline runner over
// the direct renders (same options, same seed: the same padding draws), pixel for pixel, with
// the same transform record and the same L1 point labels moved to S2.
TEST(OpenLoop, PostprocStageEqualsTheOfflinePostprocRunner) {
  testing::TempDir dir("postproc");
  const RenderJob job = testing::ApproachJob(160, 6);
  JobRunOptions render_options;
  render_options.output_dir = (dir / "reference").string();
  render_options.progress = false;
  RunRenderJob(job, render_options);
  PostprocOptions offline;
  offline.input_dir = render_options.output_dir;
  offline.output_dir = (dir / "offline").string();
  offline.pipeline.output_width_px = offline.pipeline.output_height_px = 64;
  offline.pipeline.box_margin = 1.3;
  offline.seed = 11;
  offline.progress = false;
  RunPostproc(offline);

  const BenchConfig config =
      ParseBenchConfig({{"postproc", {{"output_size_px", 64}, {"box_margin", 1.3}}}, {"seed", 11}},
                       (dir / "bench.json").string());
  Bench bench = BuildBench(config, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  EXPECT_EQ(result.written, 6u);
  EXPECT_TRUE(result.timing["stages"].contains("postproc"));
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string name = SampleName(i);
    const std::string sample = options.output_dir + "/samples/" + name;
    const cv::Mat image = ReadImage(sample + "/image.png");
    ASSERT_EQ(image.size(), cv::Size(64, 64));
    EXPECT_EQ(
        cv::norm(image, ReadImage(offline.output_dir + "/img/" + name + ".png"), cv::NORM_INF), 0.0)
        << name;
    const nlohmann::json transform = ParseJsonFile(sample + "/transform.json")["postproc"];
    const nlohmann::json expected_transform =
        ParseJsonFile(offline.output_dir + "/transform/" + name + ".json");
    ASSERT_TRUE(transform.contains("box_px")) << transform.dump();
    for (const auto& [key, value] : transform.items()) {
      EXPECT_EQ(value, expected_transform[key]) << name << " " << key;
    }
    EXPECT_EQ(ParseJsonFile(sample + "/labels_s2.json"),
              ParseJsonFile(offline.output_dir + "/l1_s2/" + name + ".json"))
        << name;
  }
}

TEST(OpenLoop, PostprocBlockErrorsNameTheField) {
  try {
    ParseBenchConfig({{"postproc", {{"output_size_px", 64}, {"padding", "sideways"}}}}, "b.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/postproc/padding"), std::string::npos) << e.what();
  }
  try {
    ParseBenchConfig({{"postproc", {{"output_size", 64}}}}, "b.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output_size"), std::string::npos) << e.what();
  }
  try {  // a display without a calibration: the images are not in rendered pixels
    ParseBenchConfig({{"display", {{"type", "mock"}}},
                      {"camera", {{"type", "screen"}}},
                      {"postproc", {{"output_size_px", 64}}}},
                     "b.json");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration folder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(OpenLoop, GeneratedBodyKeepsItsBouldersAndCraterRims) {
  testing::TempDir dir("generated");
  const RenderJob job = testing::GeneratedBodyJob(96, {"l1", "boulder_instance", "crater_rim"});
  Bench bench = BuildBench(BenchConfig{}, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  EXPECT_EQ(RunOpenLoop(bench, job, options).written, 1u);
  const fs::path sample = fs::path(options.output_dir) / "samples" / SampleName(0);
  EXPECT_GT(cv::countNonZero(ReadImage((sample / "labels/boulder_instance.png").string())), 50);
  EXPECT_GT(cv::countNonZero(ReadImage((sample / "labels/crater_rim.png").string())), 50);
  // The image is the body with its boulders (8-bit, so compared in DN).
  const double full_scale = job.scene.RadianceFullScale();
  const cv::Mat with = QuantizeRadiance(testing::DirectRadiance(job, true), full_scale, 8);
  const cv::Mat bare = QuantizeRadiance(testing::DirectRadiance(job, false), full_scale, 8);
  const cv::Mat image = ReadImage((sample / "image.png").string());
  EXPECT_EQ(cv::norm(image, with, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(cv::abs(image - bare) > 4), 50);
}

// The job as `celestim render` writes it into `render_dir` and as `hil run` on the noise-only
// bench (no noise) writes it into `hil_dir`.
void RenderAndRunOnTheNoiseOnlyBench(const RenderJob& job,
                                     const fs::path& render_dir,
                                     const fs::path& hil_dir) {
  JobRunOptions render_options;
  render_options.output_dir = render_dir.string();
  render_options.progress = false;
  RunRenderJob(job, render_options);
  Bench bench = BuildBench(BenchConfig{}, job);
  OpenLoopOptions hil_options;
  hil_options.output_dir = hil_dir.string();
  hil_options.progress = false;
  RunOpenLoop(bench, job, hil_options);
}

TEST(OpenLoop, PostprocReadsAHilDatasetAsItReadsTheRenderDataset) {
  testing::TempDir dir("postproc-hil");
  RenderJob job = testing::ApproachJob(120, 4);
  job.scene.outputs.labels = {"l1", "depth_range", "mask_lit"};
  RenderAndRunOnTheNoiseOnlyBench(job, dir / "render", dir / "hil");
  ASSERT_TRUE(fs::exists(dir / "hil" / "manifest.jsonl"));
  std::map<std::string, std::string> outputs;
  for (const char* input : {"render", "hil"}) {
    PostprocOptions options;
    options.input_dir = (dir / input).string();
    options.output_dir = (dir / (std::string(input) + "_s2")).string();
    options.pipeline.output_width_px = options.pipeline.output_height_px = 48;
    options.seed = 3;
    options.progress = false;
    RunPostproc(options);
    outputs[input] = options.output_dir;
  }
  std::size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(outputs["render"])) {
    const std::string relative = fs::relative(entry.path(), outputs["render"]).string();
    if (!entry.is_regular_file() || relative == "manifest.jsonl" ||
        relative == "postproc_run.json") {
      continue;
    }
    ++files;
    const fs::path other = fs::path(outputs["hil"]) / relative;
    ASSERT_TRUE(fs::exists(other)) << relative;
    if (relative.ends_with(".json")) {
      EXPECT_EQ(ParseJsonFile(entry.path().string()), ParseJsonFile(other.string())) << relative;
    } else {
      EXPECT_EQ(cv::norm(ReadImage(entry.path().string()), ReadImage(other.string()), cv::NORM_INF),
                0.0)
          << relative;
    }
  }
  // Per sample: the image, the transform, the S2 point labels and two maps.
  EXPECT_EQ(files, 4u * 5);
}

// `celestim validate --templates DATASET` takes a HIL dataset's samples as it takes a render
// dataset's: the same images, in sample order, and the real frame is found among them.
TEST(OpenLoop, ValidationReadsAHilDatasetAsItReadsTheRenderDataset) {
  testing::TempDir dir("validate-hil");
  const RenderJob job = testing::ApproachJob(96, 4);
  RenderAndRunOnTheNoiseOnlyBench(job, dir / "render", dir / "hil");
  const std::vector<TemplateSource> rendered = TemplatesFromFiles((dir / "render").string());
  const std::vector<TemplateSource> acquired = TemplatesFromFiles((dir / "hil").string());
  ASSERT_EQ(rendered.size(), 4u);
  ASSERT_EQ(acquired.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NE(acquired[i].id.find(SampleName(i)), std::string::npos) << acquired[i].id;
    EXPECT_EQ(cv::norm(rendered[i].load(), acquired[i].load(), cv::NORM_INF), 0.0) << i;
  }
  ValidationOptions options;
  options.gaussian_means = {0.01};
  options.gaussian_variances = {1e-5};
  options.blur_sigmas_px = {0.6};
  options.brightness_gains = {1.0};
  options.top_m = 4;
  options.top_l = 1;
  const ValidationReport report = RunValidation(rendered[2].load(), acquired, options);
  ASSERT_EQ(report.best.size(), 1u);
  EXPECT_EQ(report.best[0].id, acquired[2].id);
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

TEST(OpenLoop, ACameraInsideTheBodyNamesTheSampleAndSuggestsTheUnit) {
  testing::TempDir dir("inside");
  RenderJob job = testing::ApproachJob(48, 3);
  job.geometry.source_file = "trajectory.csv";
  job.geometry.samples[1].camera.position_m = {-10.2, 0, 0};  // 10.2 m into a 500 m sphere
  Bench bench = BuildBench(BenchConfig{}, job);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  try {
    RunOpenLoop(bench, job, options);
    FAIL() << "a camera inside the body was rendered";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("trajectory.csv: sample 1: camera is inside body 'sphere'"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("10.2 m from its centre"), std::string::npos) << message;
    EXPECT_NE(message.find("--corto-unit-m"), std::string::npos) << message;
  }
  // What completed before the error is in the manifest.
  EXPECT_TRUE(fs::exists(dir / "dataset" / "manifest.jsonl"));
}

}  // namespace
}  // namespace celestim

namespace celestim {
namespace {

// A camera that sees nothing (a bench that moved off the screen): every grab is black.
class BlindCamera final : public ForwardingCamera {
 public:
  using ForwardingCamera::ForwardingCamera;
  Frame Grab(double timeout_s) override {
    Frame frame = ForwardingCamera::Grab(timeout_s);
    frame.image.setTo(0);
    return frame;
  }
};

TEST(OpenLoop, ABenchThatDropsEveryFrameStopsAfterTenAndSaysWhy) {
  testing::TempDir dir("blind");
  const RenderJob job = testing::ApproachJob(96, 30);
  Bench bench = BuildBench(BenchConfig{}, job);
  MockDisplayOptions screen;
  screen.width_px = screen.height_px = 96;
  screen.presentation.markers.enabled = true;
  screen.presentation.markers.cell_px = 3;
  auto display = std::make_unique<MockDisplay>(screen);
  auto camera = std::make_unique<BlindCamera>(MakeScreenCamera(*display));
  auto warp = MakePlacementWarp({96, 96}, *display, cv::Matx33d::eye());
  RetryPolicy policy;
  policy.grabs_per_show = 2;
  policy.shows = 1;
  bench.path =
      MakeDisplayCameraPath(std::move(display), std::move(camera), std::move(warp), policy, false);
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  EXPECT_EQ(result.written, 0u);
  EXPECT_EQ(result.dropped, 10u);  // not 30: the run stopped at the tenth drop in a row
  EXPECT_EQ(result.drops.at("no_marker"), 10u);
  EXPECT_NE(result.stopped_because.find("10 frames in a row dropped"), std::string::npos)
      << result.stopped_because;
  EXPECT_NE(result.stopped_because.find("celestim calibrate check"), std::string::npos)
      << result.stopped_because;
  const nlohmann::json timing = ParseJsonFile(options.output_dir + "/timing.json");
  EXPECT_EQ(timing["drops"]["no_marker"], 10);
  EXPECT_EQ(timing["unreadable"], 20);  // two grabs per dropped frame, none readable
  EXPECT_TRUE(timing.contains("stopped_because"));
}

// A camera that goes away after 5 frames and never comes back: the run reopens it for
// reconnect_timeout_s, then ends as a camera fault with the 5 samples published, their manifest,
// and timing.json saying why it stopped.
class VanishingCamera final : public ForwardingCamera {
 public:
  using ForwardingCamera::ForwardingCamera;
  Frame Grab(double timeout_s) override {
    if (++grabs_ <= 5) return ForwardingCamera::Grab(timeout_s);
    Frame gone;
    gone.status = GrabStatus::kDisconnected;
    gone.detail = "unplugged";
    return gone;
  }

 private:
  int grabs_ = 0;
};

TEST(OpenLoop, ACameraGoneForGoodEndsAsACameraFaultWithTimingWritten) {
  testing::TempDir dir("vanished");
  const RenderJob job = testing::ApproachJob(96, 12);
  Bench bench = BuildBench(BenchConfig{}, job);
  MockDisplayOptions screen;
  screen.width_px = screen.height_px = 96;
  auto display = std::make_unique<MockDisplay>(screen);
  auto camera = std::make_unique<VanishingCamera>(MakeScreenCamera(*display));
  auto warp = MakePlacementWarp({96, 96}, *display, cv::Matx33d::eye());
  RetryPolicy policy;
  policy.verify_markers = false;
  policy.reconnect_timeout_s = 0.5;
  int attempts = 0;
  bench.path = MakeDisplayCameraPath(std::move(display),
                                     std::move(camera),
                                     std::move(warp),
                                     policy,
                                     false,
                                     [&attempts]() -> std::unique_ptr<Camera> {
                                       ++attempts;
                                       throw CameraError("camera 'screen': not there");
                                     });
  OpenLoopOptions options;
  options.output_dir = (dir / "dataset").string();
  options.progress = false;
  try {
    RunOpenLoop(bench, job, options);
    FAIL() << "the run went on without its camera";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("went away and was not back within 0.5 s"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("the same command resumes"), std::string::npos)
        << e.what();
  }
  EXPECT_GE(attempts, 2);  // tried again after a wait, not once
  const nlohmann::json timing = ParseJsonFile(options.output_dir + "/timing.json");
  EXPECT_EQ(timing["frames"], 5);
  EXPECT_NE(timing["stopped_by_error"].get<std::string>().find("was not back"), std::string::npos)
      << timing.dump(2);
  EXPECT_EQ(ReadManifest(options.output_dir).size(), 5u);
}

}  // namespace
}  // namespace celestim
