// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The open loop end to end on the mock bench: mock display → synthetic optics (collimator
// distortion, defocus, vignetting, misalignment, camera distortion, EMVA sensor noise) → mock
// camera, calibrated by calibration/ (ChArUco + phase shift, photometric LUT and flat field),
// then `celestim hil run` over 200 poses of an approach, killed (SIGKILL) once 100 samples are
// in and restarted. Every sample must be complete, none duplicated, none partial; images must
// match the direct renders (SSIM ≥ 0.95) and labels equal the renderer's.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "calibration/calibration_file.h"
#include "calibration/geometric.h"
#include "calibration/photometric.h"
#include "core/config_io.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "hil/open_loop.h"
#include "hil_test_scene.h"
#include "mocks/mock_camera.h"
#include "mocks/synthetic_optics.h"
#include "render/job_runner.h"
#include "validation/metrics.h"

namespace celestim {
namespace {
namespace fs = std::filesystem;

constexpr int kCameraPx = 384;
constexpr double kPixelUm = 48.0;  // 384 px × 48 µm: the 1024 × 18 µm sensor's 18.4 mm side

// The bench: a 640² screen of 99.2 µm (TinyV3RSE's field at 1.45 screen px per camera px) behind
// a 180 mm collimator, with every defect on.
nlohmann::json OpticsJson() {
  return {{"screen", {{"width_px", 640}, {"height_px", 640}, {"pixel_pitch_um", 99.2}}},
          {"collimator",
           {{"focal_length_mm", 180},
            {"k1", 0.004},
            {"defocus_sigma_px", 0.4},
            {"vignetting_cos_power", 4}}},
          {"misalignment",
           {{"tilt_x_deg", 0.2}, {"tilt_y_deg", -0.15}, {"roll_deg", 0.4}, {"decentre_x_mm", 0.1}}},
          {"camera",
           {{"width_px", kCameraPx},
            {"height_px", kCameraPx},
            {"pixel_size_um", kPixelUm},
            {"focal_length_mm", 50.7},
            {"distortion", {{"k1", -0.06}, {"k2", 0.01}}}}},
          {"sensor",
           {{"exposure_s", 0.5e-3},
            {"gain_dn_per_e", 0.25},
            {"bit_depth", 12},
            {"dark_offset_dn", 40},
            {"dark_noise_e", 5},
            {"prnu_percent", 0.5},
            {"camera_seed", 7}}}};
}

// Calibrates the bench as calibration/ does on a real one, into `folder`.
void Calibrate(const SyntheticOpticsOptions& optics, const std::string& folder) {
  MockDisplay display(optics.screen);
  MockCamera camera(display, optics);
  camera.Start();
  GeometricOptions geometric;
  geometric.collimator_focal_length_mm = optics.collimator.focal_length_mm;
  geometric.screen_pitch_um = optics.screen.pixel_pitch_um;
  geometric.progress = false;
  Calibration calibration;
  calibration.devices = {display.Describe(),
                         display.size(),
                         display.bit_depth(),
                         camera.info().id,
                         camera.applied().roi.size()};
  calibration.geometric =
      CalibrateGeometry(display, camera, geometric, [&](int, const ViewAttitude& a) {
        camera.SetMount({a.pitch_rad, a.yaw_rad, 0});
      });
  camera.SetMount({});
  PhotometricOptions photometric;
  photometric.progress = false;
  calibration.photometric = CalibratePhotometry(display, camera, photometric);
  calibration.geometric_date_utc = calibration.photometric_date_utc = UtcNow();
  SaveCalibration(folder, calibration);
}

std::size_t CountSamples(const fs::path& dataset) {
  std::size_t n = 0;
  if (!fs::exists(dataset / "samples")) return 0;
  for (const auto& entry : fs::directory_iterator(dataset / "samples")) n += entry.is_directory();
  return n;
}

std::string Name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu", i);
  return name;
}

pid_t Spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(MockBench, KilledAndRestartedRunMatchesDirectRenders) {
  testing::TempDir dir("mock-bench");
  const std::size_t kPoses = 200;
  RenderJob job = testing::ApproachJob(kCameraPx, kPoses);
  // The mission camera the renders are made for: the ideal pinhole of the bench camera.
  job.scene.camera = CameraModel::FromFocalLength(kCameraPx, kCameraPx, 50.7e-3, kPixelUm * 1e-6);
  std::ofstream(dir / "optics.json") << OpticsJson().dump(2);
  std::ofstream(dir / "scene.json") << SceneToJson(job.scene).dump(2);
  std::ofstream(dir / "body.json") << BodyToJson(job.bodies[0]).dump(2);
  std::ofstream(dir / "trajectory.csv") << TrajectoryCsv(job.geometry);
  const SyntheticOpticsOptions optics = LoadSyntheticOptics((dir / "optics.json").string());
  const auto calibration_start = std::chrono::steady_clock::now();
  Calibrate(optics, (dir / "calibration").string());
  std::printf(
      "calibration: %.1f s\n",
      std::chrono::duration<double>(std::chrono::steady_clock::now() - calibration_start).count());
  const nlohmann::json bench = {
      {"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}},
      {"display",
       {{"type", "mock"},
        {"frame_markers", {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 24}}}}},
      {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
      {"calibration", "calibration"},
      {"output", {{"bit_depth", 8}}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);

  // Reference: render/'s own job runner on the same scene and the poses as the CSV holds them.
  job.geometry = LoadTrajectoryCsv((dir / "trajectory.csv").string(), 1);
  JobRunOptions reference_options;
  reference_options.output_dir = (dir / "reference").string();
  reference_options.progress = false;
  RunRenderJob(job, reference_options);

  const fs::path dataset = dir / "dataset";
  const std::vector<std::string> args = {CELESTIM_BINARY,
                                         "--no-progress",
                                         "-q",
                                         "hil",
                                         "run",
                                         "--scenes",
                                         (dir / "trajectory.csv").string(),
                                         "--bench",
                                         (dir / "bench.json").string(),
                                         "-o",
                                         dataset.string()};
  const pid_t first = Spawn(args);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (CountSamples(dataset) < 100 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(first, SIGKILL);
  EXPECT_EQ(Wait(first), 128 + SIGKILL);
  const std::size_t after_kill = CountSamples(dataset);
  std::printf("killed with %zu samples in\n", after_kill);
  ASSERT_GE(after_kill, 100u);
  ASSERT_LT(after_kill, kPoses) << "the run finished before it could be killed";
  const int status = Wait(Spawn(args));
  ASSERT_EQ(status, 0);
  EXPECT_EQ(CountSamples(dataset), kPoses);
  EXPECT_TRUE(fs::is_empty(dataset / ".partial"));
  const nlohmann::json timing = ParseJsonFile((dataset / "timing.json").string());
  EXPECT_EQ(timing["skipped"].get<std::size_t>(), after_kill);
  EXPECT_EQ(timing["frames"].get<std::size_t>(), kPoses - after_kill);
  EXPECT_EQ(timing["dropped"], 0);

  double worst_ssim = 1, sum_ssim = 0;
  for (std::size_t i = 0; i < kPoses; ++i) {
    const fs::path sample = dataset / "samples" / Name(i);
    for (const char* f : {"image.png", "l1.json", "transform.json"}) {
      ASSERT_TRUE(fs::exists(sample / f)) << sample / f;
    }
    EXPECT_EQ(ParseJsonFile((sample / "l1.json").string()),
              ParseJsonFile(reference_options.output_dir + "/l1/" + Name(i) + ".json"));
    const cv::Mat image = ReadImage((sample / "image.png").string());
    const cv::Mat expected = ReadImage(reference_options.output_dir + "/img/" + Name(i) + ".png");
    const double ssim = Ssim(ToUnitRange(image), ToUnitRange(expected));
    worst_ssim = std::min(worst_ssim, ssim);
    sum_ssim += ssim;
    EXPECT_GE(ssim, 0.95) << "sample " << i;
    EXPECT_EQ(ParseJsonFile((sample / "transform.json").string())["bench"]["marker"]["frame_id"],
              i);
  }
  std::printf("SSIM vs direct render over %zu samples: mean %.4f, worst %.4f\n",
              kPoses,
              sum_ssim / kPoses,
              worst_ssim);
  // One side by side for people: direct render | bench image.
  cv::Mat mosaic;
  cv::hconcat(ReadImage(reference_options.output_dir + "/img/" + Name(150) + ".png"),
              ReadImage((dataset / "samples" / Name(150) / "image.png").string()),
              mosaic);
  WritePng((dir / "mosaic.png").string(), mosaic);
  if (const char* keep = std::getenv("CELESTIM_HIL_KEEP")) {
    fs::copy_file(dir / "mosaic.png", keep, fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace celestim
