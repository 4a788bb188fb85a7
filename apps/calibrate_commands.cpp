// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim calibrate geometric|photometric|check` (docs/calibration.md). Units at this edge:
// the stage angle in degrees (--view-angle-deg), the collimator focal length in mm, the screen
// pitch in µm, periods in screen pixels.
//
// Devices: `--display mock --camera mock --optics bench.json` runs on the mock bench (the mock
// display seen through the synthetic optics; the views turn the mock's stage); otherwise
// --display is a monitor index or name (GLFW, full screen) and --camera a camera id or a camera
// type of the device registry (hil/device_registry.h), and the operator turns a real camera
// between views. Or
// `--bench bench.json` calibrates the devices of a HIL bench (docs/hil.md) exactly as
// `celestim hil run` opens them, so that the calibration matches the run's devices; a
// fake-gige bench's simulated camera is turned between views like the mock's.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <numbers>
#include <string>

#include "apps/command_registry.h"
#include "apps/console_flags.h"
#include "calibration/calibration_file.h"
#include "calibration/geometric.h"
#include "calibration/photometric.h"
#include "calibration/quality.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "display/display.h"
#include "hil/bench.h"
#include "hil/device_registry.h"
#include "hil/monitored_devices.h"
#include "mocks/mock_camera.h"
#include "mocks/synthetic_optics.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

struct DeviceArgs {
  std::string display = "mock";
  std::string camera = "mock";
  std::string optics;                     // bench JSON of the mock bench
  std::string bench_file;                 // or a HIL bench.json naming the devices
  double collimator_focal_length_mm = 0;  // 0: the optics JSON's, else 180
  double screen_pitch_um = 0;             // 0: the optics JSON's, else 44.1
  int settle_frames = -1;                 // -1: 0 on mocks, 2 on real devices
};

struct CalibrateArgs {
  DeviceArgs devices;
  std::string output_dir;
  int views = 5;
  double view_angle_deg = 4.0;
  int phase_steps = 8;
  double fine_period_px = 16;
  int frames = 1;
  int levels = 17;
  double max_rms_px = 0.1;
  CalibrationGates gates;
  bool accept_poor = false;
  ConsoleArgs console;
};

// The bench: mock (display and camera through the synthetic optics), real devices, or the
// devices a bench.json names (as `celestim hil run` opens them).
struct Bench {
  std::unique_ptr<Display> display_device;
  std::unique_ptr<Camera> camera_device;
  std::optional<SyntheticOpticsOptions> optics;
  // Turns a simulated camera between views; empty: the operator turns the camera.
  std::function<void(const MountAttitude&)> set_mount;

  Display& display() { return *display_device; }
  Camera& camera() { return *camera_device; }
  // Frames to discard after each pattern unless --settle says: none where each grab is exposed
  // after the Show (a mock, or a camera triggered per grab), else two.
  int DefaultSettleFrames() const {
    const bool exposed_after_show =
        dynamic_cast<const MockCamera*>(camera_device.get()) != nullptr ||
        camera_device->applied().trigger.mode == TriggerMode::kSoftware;
    return exposed_after_show ? 0 : 2;
  }
  BenchDevices Devices() {
    return {display().Describe(),
            display().size(),
            display().bit_depth(),
            camera().info().id,
            camera().applied().roi.size()};
  }
};

// The bench the device flags name, as bench.json would: "--display mock" is the mock display,
// anything else a monitor; "--camera" a camera type of the registry ("mock", "fake-gige") or the
// id of a camera (aravis:…, v4l2:…). Real cameras run free (no trigger per grab), as they do on
// the bench outside a calibration.
BenchConfig BenchFromFlags(const DeviceArgs& args) {
  BenchConfig config;
  config.source_file = "the command line";
  config.display = &FindDisplayBackend(args.display == "mock" ? "mock" : "glfw");
  if (config.display->presents_on_monitor) config.display_options.monitor = args.display;
  const CameraBackend* by_type = nullptr;
  for (const CameraBackend& row : CameraBackends()) {
    if (row.name == args.camera && row.id_example.empty()) by_type = &row;
  }
  config.camera = by_type ? by_type : ParseCameraId(args.camera).backend;
  config.camera_id = by_type ? "" : args.camera;
  config.software_trigger = false;
  const CameraBackend& camera = *config.camera;
  if (!camera.needs_display.empty() && camera.needs_display != config.display->name) {
    const DisplayBackend& needed = FindDisplayBackend(std::string(camera.needs_display));
    throw InputError("--camera " + args.camera + " needs --display " +
                     (needed.presents_on_monitor ? std::string("<monitor index or name>")
                                                 : std::string(needed.name)) +
                     ": it looks at " + std::string(needed.description));
  }
  if (camera.needs_optics && args.optics.empty()) {
    throw InputError("--camera " + args.camera +
                     " needs --optics bench.json (the synthetic optics JSON)");
  }
  if (!args.optics.empty()) config.optics_file = args.optics;
  return config;
}

Bench OpenBench(const DeviceArgs& args) {
  Bench bench;
  OpenedBench opened = OpenBenchDevices(args.bench_file.empty() ? BenchFromFlags(args)
                                                                : LoadBenchConfig(args.bench_file));
  bench.display_device = std::move(opened.display);
  bench.camera_device = std::move(opened.camera);
  bench.optics = std::move(opened.optics);
  bench.set_mount = std::move(opened.set_mount);
  bench.camera().Start();
  return bench;
}

// The devices a calibration drives: the bench's own, or, with --console, the same devices
// showing every pattern and grab on the console (which can pause and stop between grabs).
class CalibrationDevices {
 public:
  CalibrationDevices(Bench& bench,
                     const CalibrateArgs& args,
                     const std::string& kind,
                     const CommonOptions& common)
      : bench_(bench) {
    console_ = StartConsole(args.console, monitor_, common.quiet);
    if (!console_) return;
    monitor_.BeginRun(kind,
                      {{"display", bench.display().Describe()},
                       {"camera", bench.camera().info().id},
                       {"calibration", args.output_dir}},
                      0,
                      0);
    if (fs::exists(fs::path(args.output_dir) / "calibration.json")) {
      monitor_.PublishCalibration(CalibrationStatus(args.output_dir));
    }
    display_ = std::make_unique<MonitoredDisplay>(bench.display(), monitor_);
    camera_ = std::make_unique<MonitoredCamera>(bench.camera(), monitor_, display_.get());
    signal_ = std::make_unique<StopOnSignal>(StopRequestedBySignal(), monitor_.control());
  }
  ~CalibrationDevices() {
    if (console_) monitor_.EndRun(outcome_);
  }
  Display& display() { return display_ ? *display_ : bench_.display(); }
  Camera& camera() { return camera_ ? *camera_ : bench_.camera(); }
  // What the console shows when the command ends: the folder's calibration as written.
  void Finished(const std::string& folder, const std::string& outcome) {
    outcome_ = outcome;
    if (console_) monitor_.PublishCalibration(CalibrationStatus(folder));
  }

 private:
  Bench& bench_;
  RunMonitor monitor_;
  std::unique_ptr<ConsoleServer> console_;
  std::unique_ptr<MonitoredDisplay> display_;
  std::unique_ptr<MonitoredCamera> camera_;
  std::unique_ptr<StopOnSignal> signal_;
  std::string outcome_ = "stopped";
};

GeometricOptions MakeGeometricOptions(const CalibrateArgs& args,
                                      const Bench& bench,
                                      const CommonOptions& common) {
  GeometricOptions g;
  g.views = args.views;
  g.view_angle_rad = args.view_angle_deg * std::numbers::pi / 180;
  g.phase.steps = args.phase_steps;
  g.phase.fine_period_px = args.fine_period_px;
  g.frames_per_pattern = args.frames;
  g.settle_frames =
      args.devices.settle_frames >= 0 ? args.devices.settle_frames : bench.DefaultSettleFrames();
  g.collimator_focal_length_mm = args.devices.collimator_focal_length_mm > 0
                                     ? args.devices.collimator_focal_length_mm
                                 : bench.optics ? bench.optics->collimator.focal_length_mm
                                                : 180.0;
  g.screen_pitch_um = args.devices.screen_pitch_um > 0 ? args.devices.screen_pitch_um
                      : bench.optics                   ? bench.optics->screen.pixel_pitch_um
                                                       : 44.1;
  g.progress = !common.no_progress && !common.quiet;
  return g;
}

// Keeps the other part of an existing calibration made for the same devices.
Calibration ExistingFor(const std::string& dir, const BenchDevices& devices) {
  Calibration c;
  c.devices = devices;
  if (!fs::exists(fs::path(dir) / "calibration.json")) return c;
  try {
    Calibration old = LoadCalibration(dir);
    CheckCalibrationDevices(old, devices);
    return old;
  } catch (const InputError& e) {
    std::fprintf(stderr, "replacing the calibration in %s: %s\n", dir.c_str(), e.what());
    return c;
  }
}

void WriteFlatPng(const std::string& path, const cv::Mat& flat) {
  cv::Mat png;
  flat.convertTo(png, CV_8U, 255.0);
  WritePng(path, png);
}

// Prints the verdict of the quality gates. A calibration below them is kept only with
// --accept-poor (and says so wherever it is used); otherwise nothing is written.
bool KeepDespiteGates(const char* part,
                      const QualityVerdict& verdict,
                      const CalibrateArgs& args,
                      const CommonOptions& common) {
  if (!common.quiet) std::printf("%s calibration quality:\n%s", part, verdict.Describe().c_str());
  if (verdict.passed()) return true;
  if (args.accept_poor) {
    std::fprintf(stderr,
                 "celestim: the %s calibration is below its quality gates and is kept "
                 "(--accept-poor): every run that uses it will say so\n",
                 part);
    return true;
  }
  std::fprintf(stderr,
               "celestim: the %s calibration is below its quality gates and was not written to "
               "%s:\n",
               part,
               args.output_dir.c_str());
  for (const std::string& failure : verdict.Failures())
    std::fprintf(stderr, "  %s\n", failure.c_str());
  std::fprintf(stderr,
               "fix the bench and calibrate again, or keep it with --accept-poor (exit code %d)\n",
               kExitPoorCalibration);
  return false;
}

void AddGateOptions(CLI::App* command, CalibrateArgs& args, bool geometric) {
  CalibrationGates& g = args.gates;
  if (geometric) {
    command->add_option("--max-bench-rms-px", g.max_bench_rms_px, "gate: bench adjustment RMS, px")
        ->capture_default_str();
    command
        ->add_option(
            "--max-parametric-rms-px", g.max_parametric_rms_px, "gate: parametric model RMS, px")
        ->capture_default_str();
    command
        ->add_option(
            "--max-parametric-px", g.max_parametric_max_px, "gate: parametric model max, px")
        ->capture_default_str();
    command
        ->add_option(
            "--max-dense-rms-px", g.max_dense_rms_px, "gate: dense map vs ChArUco corners RMS, px")
        ->capture_default_str();
    command
        ->add_option("--min-corner-coverage",
                     g.min_corner_coverage,
                     "gate: fraction of the camera view inside the board's corners")
        ->capture_default_str();
  } else {
    command->add_option("--min-contrast-dn", g.min_contrast_dn, "gate: white - black, camera DN")
        ->capture_default_str();
    command->add_option("--min-flat-floor", g.min_flat_floor, "gate: darkest / brightest field")
        ->capture_default_str();
  }
  command->add_flag("--accept-poor",
                    args.accept_poor,
                    "keep a calibration below its quality gates (runs that use it say so)");
}

int RunGeometric(const CalibrateArgs& args, const CommonOptions& common) {
  Bench bench = OpenBench(args.devices);
  const GeometricOptions options = MakeGeometricOptions(args, bench, common);
  SetViewFunction set_view = [&](int view, const ViewAttitude& a) {
    if (bench.set_mount) {
      bench.set_mount({a.pitch_rad, a.yaw_rad, 0});
      return;
    }
    std::fprintf(stderr,
                 "view %d: turn the camera to pitch %.2f°, yaw %.2f° and press Enter\n",
                 view,
                 a.pitch_rad * 180 / std::numbers::pi,
                 a.yaw_rad * 180 / std::numbers::pi);
    std::string line;
    std::getline(std::cin, line);
  };
  CalibrationDevices devices(bench, args, "calibrate geometric", common);
  GeometricCalibration g =
      CalibrateGeometry(devices.display(), devices.camera(), options, set_view);
  const QualityVerdict verdict = CheckGeometricQuality(g, args.gates);
  if (!KeepDespiteGates("geometric", verdict, args, common)) return kExitPoorCalibration;
  Calibration c = ExistingFor(args.output_dir, bench.Devices());
  c.devices = bench.Devices();
  c.geometric = g;
  c.geometric_date_utc = UtcNow();
  c.geometric_below_gates = verdict.Failures();
  SaveCalibration(args.output_dir, c);
  // Residual plot of the parametric model at the phase-shift samples of the home view (4 px inside
  // the screen, as the reported residuals).
  const ViewCorners samples = SampleCorrespondences(g.camera_to_screen_x,
                                                    g.camera_to_screen_y,
                                                    std::max(8, g.camera.width() / 32),
                                                    2,
                                                    bench.display().size());
  const double magnification = std::max(10.0, 20.0 / std::max(1e-3, g.parametric_residuals.max_px));
  WriteResidualPlot((fs::path(args.output_dir) / "geometric_residuals.png").string(),
                    {g.camera.width(), g.camera.height()},
                    samples,
                    [&](Eigen::Vector2d s) { return g.parametric.ScreenToCamera(s); },
                    magnification);
  std::printf(
      "camera: fx %.3f fy %.3f cx %.3f cy %.3f px, k1 %.5f k2 %.5f p1 %.2e p2 %.2e "
      "(%d views, rms %.4f px)\n",
      g.camera.fx(),
      g.camera.fy(),
      g.camera.cx(),
      g.camera.cy(),
      g.camera.distortion().k1,
      g.camera.distortion().k2,
      g.camera.distortion().p1,
      g.camera.distortion().p2,
      g.views,
      g.intrinsics_rms_px);
  std::printf("parametric screen->camera: rms %.4f px, max %.4f px (%d samples)\n",
              g.parametric_residuals.rms_px,
              g.parametric_residuals.max_px,
              g.parametric_residuals.count);
  std::printf("dense map vs ChArUco corners: rms %.4f px, max %.4f px (%d corners)\n",
              g.dense_residuals.rms_px,
              g.dense_residuals.max_px,
              g.dense_residuals.count);
  std::printf(
      "%d pattern frames; calibration written to %s\n", g.pattern_frames, args.output_dir.c_str());
  devices.Finished(args.output_dir, "complete");
  return kExitOk;
}

int RunPhotometric(const CalibrateArgs& args, const CommonOptions& common) {
  Bench bench = OpenBench(args.devices);
  PhotometricOptions options;
  options.levels = args.levels;
  options.frames_per_level = args.frames;
  options.settle_frames =
      args.devices.settle_frames >= 0 ? args.devices.settle_frames : bench.DefaultSettleFrames();
  options.progress = !common.no_progress && !common.quiet;
  CalibrationDevices devices(bench, args, "calibrate photometric", common);
  PhotometricCalibration p = CalibratePhotometry(devices.display(), devices.camera(), options);
  const QualityVerdict verdict = CheckPhotometricQuality(p, args.gates);
  if (!KeepDespiteGates("photometric", verdict, args, common)) return kExitPoorCalibration;
  Calibration c = ExistingFor(args.output_dir, bench.Devices());
  c.devices = bench.Devices();
  c.photometric = p;
  c.photometric_date_utc = UtcNow();
  c.photometric_below_gates = verdict.Failures();
  SaveCalibration(args.output_dir, c);
  WriteResponsePlot((fs::path(args.output_dir) / "photometric_response.png").string(), p);
  WriteFlatPng((fs::path(args.output_dir) / "flat_field.png").string(), p.flat);
  std::printf(
      "black %.1f DN, white - black %.1f DN (centre), flat floor %.4f, %.2f DN per "
      "rendered level; %d levels\n",
      cv::mean(p.black_dn)[0],
      p.white_minus_black_dn,
      p.flat_floor,
      p.dn_per_level,
      static_cast<int>(p.drive_levels.size()));
  std::printf("calibration written to %s\n", args.output_dir.c_str());
  devices.Finished(args.output_dir, "complete");
  return kExitOk;
}

int RunCheck(const CalibrateArgs& args, const CommonOptions& common) {
  Bench bench = OpenBench(args.devices);
  const Calibration c = LoadCalibrationFor(args.output_dir, bench.Devices(), false);
  const GeometricOptions options = MakeGeometricOptions(args, bench, common);
  CalibrationDevices devices(bench, args, "calibrate check", common);
  const Residuals r = RecheckGeometry(devices.display(), devices.camera(), *c.geometric, options);
  std::printf(
      "calibration of %s (%s): camera -> screen map now vs then: rms %.4f px, max %.4f "
      "px over %d pixels (tolerance rms %.4f px)\n",
      args.output_dir.c_str(),
      c.geometric_date_utc.c_str(),
      r.rms_px,
      r.max_px,
      r.count,
      args.max_rms_px);
  CheckRecord record;
  record.date_utc = UtcNow();
  record.rms_px = r.rms_px;
  record.max_px = r.max_px;
  record.count = r.count;
  record.tolerance_rms_px = args.max_rms_px;
  record.passed = r.count > 0 && r.rms_px <= args.max_rms_px;
  SaveCheckRecord(args.output_dir, record);  // what a run's console shows of the bench
  devices.Finished(args.output_dir, record.passed ? "in tolerance" : "the bench moved");
  if (!record.passed) {
    std::printf("the bench moved: recalibrate (celestim calibrate geometric)\n");
    return kExitOutOfTolerance;
  }
  return kExitOk;
}

void AddDeviceOptions(CLI::App* command, DeviceArgs& d) {
  CLI::Option* display =
      command->add_option("--display", d.display, "\"mock\" or a monitor index/name")
          ->capture_default_str();
  CLI::Option* camera =
      command
          ->add_option(
              "--camera", d.camera, "\"mock\", \"fake-gige\" or a camera id (celestim camera list)")
          ->capture_default_str();
  CLI::Option* optics =
      command->add_option("--optics", d.optics, "bench JSON of the mock bench (synthetic optics)");
  command
      ->add_option("--bench",
                   d.bench_file,
                   "HIL bench.json: its display and camera, opened as `celestim hil run` opens "
                   "them (any fake-gige or mock camera is turned between views)")
      ->excludes(display)
      ->excludes(camera)
      ->excludes(optics);
  command->add_option("--collimator-focal-mm",
                      d.collimator_focal_length_mm,
                      "nominal collimator focal length, mm (default: the optics JSON's, or 180)");
  command->add_option("--screen-pitch-um",
                      d.screen_pitch_um,
                      "screen pixel pitch, µm (default: the optics JSON's, or 44.1)");
  command->add_option("--settle",
                      d.settle_frames,
                      "frames discarded after each pattern (default 0 on mocks, 2 otherwise)");
}

void AddGeometricOptions(CLI::App* command, CalibrateArgs& a) {
  command->add_option("--phase-steps", a.phase_steps, "phase shifts per period")
      ->capture_default_str();
  command->add_option("--fine-period-px", a.fine_period_px, "finest fringe period, screen px")
      ->capture_default_str();
  command->add_option("--frames", a.frames, "grabs averaged per pattern")->capture_default_str();
}

void AddCalibrateCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* calibrate =
      app.add_subcommand("calibrate", "Calibrate the bench: geometry, photometry, re-check");
  calibrate->require_subcommand(1);

  auto geo = std::make_shared<CalibrateArgs>();
  CLI::App* geometric = calibrate->add_subcommand(
      "geometric", "Camera intrinsics through the collimator and the screen -> camera mapping");
  AddDeviceOptions(geometric, geo->devices);
  AddGeometricOptions(geometric, *geo);
  geometric->add_option("-o,--output", geo->output_dir, "calibration folder")->required();
  geometric->add_option("--views", geo->views, "camera attitudes (>= 3; view 0 is home)")
      ->capture_default_str();
  geometric->add_option("--view-angle-deg", geo->view_angle_deg, "stage rotation of the views, °")
      ->capture_default_str();
  AddGateOptions(geometric, *geo, true);
  AddConsoleOptions(geometric, geo->console);
  table.Add(geometric, [geo, &common] { return RunGeometric(*geo, common); });

  auto photo = std::make_shared<CalibrateArgs>();
  photo->frames = 4;
  CLI::App* photometric = calibrate->add_subcommand(
      "photometric", "Screen transfer curve, black level, flat field: display LUT and gain");
  AddDeviceOptions(photometric, photo->devices);
  photometric->add_option("-o,--output", photo->output_dir, "calibration folder")->required();
  photometric->add_option("--levels", photo->levels, "gray levels shown")->capture_default_str();
  photometric->add_option("--frames", photo->frames, "grabs averaged per level")
      ->capture_default_str();
  AddGateOptions(photometric, *photo, false);
  AddConsoleOptions(photometric, photo->console);
  table.Add(photometric, [photo, &common] { return RunPhotometric(*photo, common); });

  auto chk = std::make_shared<CalibrateArgs>();
  CLI::App* check = calibrate->add_subcommand(
      "check",
      "Re-measure the screen -> camera mapping now against a calibration (exit 3 if "
      "it moved)");
  check->add_option("calibration", chk->output_dir, "calibration folder")->required();
  AddDeviceOptions(check, chk->devices);
  AddGeometricOptions(check, *chk);
  check->add_option("--max-rms-px", chk->max_rms_px, "tolerance on the RMS change, camera px")
      ->capture_default_str();
  AddConsoleOptions(check, chk->console);
  table.Add(check, [chk, &common] { return RunCheck(*chk, common); });
}

CELESTIM_REGISTER_COMMANDS(AddCalibrateCommands);

}  // namespace
}  // namespace celestim
