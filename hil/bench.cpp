// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/bench.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "calibration/calibration_file.h"
#include "calibration/prewarp.h"
#include "core/config_io.h"
#include "core/default_scene.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "display/display_config.h"
#include "mocks/synthetic_optics.h"

namespace celestim {
namespace fs = std::filesystem;
namespace {

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(base_dir) / path).lexically_normal().string();
}

cv::Matx33d ReadMatrix3(const JsonReader& node) {
  if (node.ArraySize() != 3) node.Fail("must be 3 rows of 3 numbers");
  cv::Matx33d m;
  for (std::size_t r = 0; r < 3; ++r) {
    const std::vector<double> row = node.Element(r).AsNumbers(3);
    for (std::size_t c = 0; c < 3; ++c) m(static_cast<int>(r), static_cast<int>(c)) = row[c];
  }
  if (std::abs(cv::determinant(m)) < 1e-12) node.Fail("is singular");
  return m;
}

// "scene": a scenario folder (celestim's or CORTO's layout; its geometry is not used: the poses
// come from the scenes list or the clients), or {"scene": FILE, "bodies": [FILE, …],
// "corto_unit_m": M} with native or CORTO scene files and Body JSON or shape files as bodies.
RenderJobFiles ReadBenchScene(const JsonReader& scene, const std::string& base_dir) {
  if (scene.value().is_string()) {
    const std::string folder = Resolve(base_dir, scene.AsString());
    try {
      RenderJobFiles files = FindScenarioFiles(folder);
      files.geometry.clear();
      return files;
    } catch (const InputError& e) {
      scene.Fail(e.what());
    }
  }
  RenderJobFiles files;
  files.scene = Resolve(base_dir, scene.String("scene"));
  const JsonReader bodies = scene.Child("bodies");
  for (std::size_t i = 0; i < bodies.ArraySize(); ++i) {
    files.bodies.push_back(Resolve(base_dir, bodies.Element(i).AsString()));
  }
  if (files.bodies.empty()) bodies.Fail("needs at least one Body JSON or shape file");
  files.corto_unit_m = scene.NumberOr("corto_unit_m", files.corto_unit_m);
  if (!(files.corto_unit_m > 0)) scene.FailMember("corto_unit_m", "must be > 0 m");
  scene.CheckAllKeysRead();
  return files;
}

// True when `scheme` is the name of a camera backend opened by id ("aravis", "v4l2").
bool IsIdScheme(const std::string& scheme) {
  for (const CameraBackend& row : CameraBackends()) {
    if (row.name == scheme && row.open_by_id) return true;
  }
  return false;
}

// A row of the device registry named by a "type" member; null for a display that opens nothing.
const DisplayBackend* ParseDisplayType(const JsonReader& node) {
  const std::string type = node.AsString();
  for (const DisplayBackend& row : DisplayBackends()) {
    if (row.name == type) return row.open ? &row : nullptr;
  }
  node.Fail("must be " + DisplayBackendNames());
}

const CameraBackend* ParseCameraType(const JsonReader& node) {
  const std::string type = node.AsString();
  for (const CameraBackend& row : CameraBackends()) {
    if (row.name == type) return &row;
  }
  node.Fail("must be " + CameraBackendNames());
}

void ReadDisplay(const JsonReader& node, const std::string& base_dir, BenchConfig& config) {
  config.display = ParseDisplayType(node.Child("type"));
  // Everything else is the display config of docs/display.md (presentation, markers, GLFW),
  // plus the screen of a mock display without synthetic optics.
  nlohmann::json rest = node.value();
  rest.erase("type");
  MockDisplayOptions& mock = config.mock_display_options;
  for (const char* key : {"width_px", "height_px", "refresh_hz"}) {
    if (!rest.contains(key)) continue;
    const JsonReader child = node.Child(key);
    if (std::string(key) == "refresh_hz") {
      mock.refresh_hz = child.AsFiniteNumber();
    } else {
      (std::string(key) == "width_px" ? mock.width_px : mock.height_px) = child.AsInt();
    }
    rest.erase(key);
  }
  if (rest.contains("config")) {
    config.display_options = LoadDisplayConfig(Resolve(base_dir, node.String("config")));
    rest.erase("config");
    if (!rest.empty()) node.FailMember(rest.begin().key(), "cannot be set beside \"config\"");
  } else {
    config.display_options =
        ParseDisplayConfig(rest.dump(), node.file() + " (display" + node.path() + ")");
  }
  mock.presentation = config.display_options.presentation;
  if (config.display_options.requested_bits != 8) {
    mock.bit_depth = config.display_options.requested_bits;
  }
  try {
    mock.Check();
  } catch (const InputError& e) {
    node.Fail(e.what());
  }
}

void ReadCamera(const JsonReader& node, const std::string& base_dir, BenchConfig& config) {
  const CameraBackend& camera = *(config.camera = ParseCameraType(node.Child("type")));
  config.camera_id = node.StringOr("id", "");
  if (!camera.id_example.empty()) {
    if (config.camera_id.empty()) {
      node.FailMember(
          "id",
          "is required for this camera type (e.g. \"" + std::string(camera.id_example) + "\")");
    }
    const std::size_t colon = config.camera_id.find(':');
    if (colon != std::string::npos && config.camera_id.substr(0, colon) != camera.name &&
        IsIdScheme(config.camera_id.substr(0, colon))) {
      node.FailMember("id",
                      "names a camera of type \"" + config.camera_id.substr(0, colon) +
                          "\", not \"" + std::string(camera.name) + "\"");
    }
  } else if (node.Has("id")) {
    node.FailMember("id", "is for cameras opened by id (\"aravis\", \"v4l2\")");
  }
  if (node.Has("address")) {
    if (!camera.takes_address) {
      node.FailMember("address", "is for camera type \"fake-gige\" (others take \"id\")");
    }
    config.fake_gige_address = node.String("address");
    if (config.fake_gige_address.rfind("127.", 0) != 0) {
      node.FailMember("address", "must be a loopback address 127.x.y.z");
    }
  }
  if (node.Has("optics")) config.optics_file = Resolve(base_dir, node.String("optics"));
  if (camera.needs_optics && !config.optics_file) {
    node.FailMember("optics", "is required: the synthetic optics JSON (docs/calibration.md)");
  }
  if (node.Has("exposure_s")) {
    config.exposure_s = node.Number("exposure_s");
    if (*config.exposure_s <= 0) node.FailMember("exposure_s", "must be > 0 s");
  }
  if (node.Has("pixel_format")) {
    config.pixel_format = node.String("pixel_format");
    try {
      ParsePixelFormat(*config.pixel_format);
    } catch (const InputError& e) {
      node.FailMember("pixel_format", e.what());
    }
  }
  config.software_trigger = node.BoolOr("software_trigger", config.software_trigger);
  node.CheckAllKeysRead();
}

void ReadCalibration(const JsonReader& root, const std::string& base_dir, BenchConfig& config) {
  const JsonReader node = root.Child("calibration");
  if (node.value().is_string()) {
    config.calibration_folder = Resolve(base_dir, node.AsString());
    return;
  }
  config.camera_from_screen = ReadMatrix3(node.Child("camera_from_screen"));
  if (node.Has("lut")) {
    config.display_options.presentation.lut.levels =
        node.Child("lut").AsNumbers(node.Child("lut").ArraySize());
  }
  node.CheckAllKeysRead();
}

// The calibration's pre-warp (one remap per frame), its screen → camera map for reading the
// frame markers, and its photometric model to bring grabs back to rendered levels.
class CalibrationWarp final : public ScreenWarp {
 public:
  CalibrationWarp(Calibration calibration, const CameraModel& render_camera)
      : calibration_(std::move(calibration)),
        prewarp_(calibration_, render_camera),
        render_camera_(render_camera),
        homography_(HomographyBetweenCameras(render_camera, calibration_.geometric->camera)) {}

  // Camera pixel c sees the render at render_camera.Project(camera.Unproject(c)): the pre-warp's
  // own mapping, as one remap onto `grid` (the camera's pixels scaled to it). The maps of the
  // last grid are kept. Thread-safe: monitors call it on their own threads.
  cv::Mat RenderedInOutput(const cv::Mat& rendered, cv::Size grid) const override {
    std::lock_guard lock(output_maps_mutex_);
    if (output_map_x_.size() != grid) {
      const CameraModel& camera = calibration_.geometric->camera;
      const double sx = static_cast<double>(camera.width()) / grid.width;
      const double sy = static_cast<double>(camera.height()) / grid.height;
      output_map_x_.create(grid, CV_32FC1);
      output_map_y_.create(grid, CV_32FC1);
      for (int r = 0; r < grid.height; ++r) {
        for (int c = 0; c < grid.width; ++c) {
          const auto p = render_camera_.Project(camera.Unproject({(c + 0.5) * sx, (r + 0.5) * sy}));
          output_map_x_.at<float>(r, c) = p ? static_cast<float>(p->x() - 0.5) : -1e6f;
          output_map_y_.at<float>(r, c) = p ? static_cast<float>(p->y() - 0.5) : -1e6f;
        }
      }
    }
    cv::Mat out;
    cv::remap(
        rendered, out, output_map_x_, output_map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    return out;
  }

  PresentationOptions Presentation() const { return prewarp_.Presentation(); }
  cv::Mat ToScreen(const cv::Mat& rendered) override { return prewarp_.Apply(rendered); }
  cv::Point2d CameraFromScreen(const cv::Point2d& screen_px) const override {
    const GeometricCalibration& g = *calibration_.geometric;
    std::optional<Eigen::Vector2d> c = g.DenseScreenToCamera({screen_px.x, screen_px.y});
    if (!c) c = g.parametric.ScreenToCamera({screen_px.x, screen_px.y});
    if (!c) return {std::nan(""), std::nan("")};
    return {c->x(), c->y()};
  }
  nlohmann::json Transform() const override {
    const GeometricCalibration& g = *calibration_.geometric;
    // The grab is the camera's view of the pre-warped screen: rendered pixels land where the
    // calibrated camera sees their directions (not at the same pixel when the cameras differ).
    nlohmann::json t = CameraHomographyTransform(homography_, render_camera_, g.camera);
    t["calibration"] = {{"geometric_date_utc", calibration_.geometric_date_utc},
                        {"photometric_date_utc", calibration_.photometric_date_utc},
                        {"dense_rms_px", g.dense_residuals.rms_px},
                        {"parametric_rms_px", g.parametric_residuals.rms_px},
                        {"geometric_below_quality_gates", calibration_.geometric_below_gates},
                        {"photometric_below_quality_gates", calibration_.photometric_below_gates}};
    t["photometric_correction"] = calibration_.photometric.has_value();
    return t;
  }
  cv::Mat ToOutput(const cv::Mat& frame, int bits, int bit_depth) const override {
    if (!calibration_.photometric) return ToBitDepth(frame, bits, bit_depth);
    cv::Mat level = prewarp_.CameraToRenderLevel(frame);
    const double full_scale = bit_depth == 16 ? 65535.0 : 255.0;
    cv::Mat out;
    level.convertTo(out, bit_depth == 16 ? CV_16UC1 : CV_8UC1, full_scale);  // saturating
    return out;
  }
  std::string Describe() const override { return "calibrated pre-warp (one remap)"; }
  std::optional<CameraModel> OutputCameraModel() const override {
    return calibration_.geometric->camera;
  }

 private:
  Calibration calibration_;
  PreWarp prewarp_;
  CameraModel render_camera_;
  CameraHomography homography_;  // rendered pixel → camera pixel
  mutable std::mutex output_maps_mutex_;
  mutable cv::Mat output_map_x_, output_map_y_;
};

// A calibration kept below its quality gates, or without its photometric part, is used but said:
// the run's images are then less exact than the bench allows.
void WarnAboutCalibration(const std::string& folder, const Calibration& calibration) {
  for (const std::string& failure : calibration.geometric_below_gates) {
    spdlog::warn(
        "{}: the geometric calibration was kept below its quality gates: {}", folder, failure);
  }
  for (const std::string& failure : calibration.photometric_below_gates) {
    spdlog::warn(
        "{}: the photometric calibration was kept below its quality gates: {}", folder, failure);
  }
  if (!calibration.photometric) {
    spdlog::warn(
        "{}: geometric calibration only: grabs are saved as the camera's levels, not brought back "
        "to rendered levels (run `celestim calibrate photometric`)",
        folder);
  }
}

void ReadVerification(const JsonReader& node, RetryPolicy& retry) {
  retry.verify_markers = node.BoolOr("markers", retry.verify_markers);
  retry.grabs_per_show = node.IntOr("grabs_per_show", retry.grabs_per_show);
  retry.shows = node.IntOr("shows", retry.shows);
  retry.grab_timeout_s = node.NumberOr("grab_timeout_s", retry.grab_timeout_s);
  retry.settle_s = node.NumberOr("settle_s", retry.settle_s);
  retry.reconnect_timeout_s = node.NumberOr("reconnect_timeout_s", retry.reconnect_timeout_s);
  if (!(retry.reconnect_timeout_s >= 0) || retry.reconnect_timeout_s > 3600) {
    node.FailMember("reconnect_timeout_s", "must be 0 … 3600 s (0: never reopen the camera)");
  }
  if (retry.grabs_per_show < 1) node.FailMember("grabs_per_show", "must be ≥ 1");
  if (retry.shows < 1) node.FailMember("shows", "must be ≥ 1");
  if (retry.grab_timeout_s <= 0) node.FailMember("grab_timeout_s", "must be > 0 s");
  if (retry.settle_s < 0) node.FailMember("settle_s", "must be ≥ 0 s");
  node.CheckAllKeysRead();
}

void ConfigureCamera(Camera& camera,
                     const BenchConfig& config,
                     const SyntheticOpticsOptions* optics) {
  CameraSettings settings;
  if (config.camera->roi_from_optics && optics) {
    settings.roi = cv::Rect(0, 0, optics->camera.width(), optics->camera.height());
  }
  if (config.exposure_s) settings.exposure_s = config.exposure_s;
  if (config.pixel_format) settings.pixel_format = ParsePixelFormat(*config.pixel_format);
  if (config.software_trigger && config.camera->software_trigger) {
    TriggerSettings trigger;
    trigger.mode = TriggerMode::kSoftware;
    settings.trigger = trigger;
  }
  camera.Configure(settings);
}

}  // namespace

BenchConfig ParseBenchConfig(const nlohmann::json& json, const std::string& source_file) {
  BenchConfig config;
  config.source_file = source_file;
  const std::string base_dir = fs::path(source_file).parent_path().string();
  const JsonReader root(json, source_file);
  if (const auto scene = root.OptionalChild("scene"))
    config.scene_files = ReadBenchScene(*scene, base_dir);
  if (const auto display = root.OptionalChild("display")) ReadDisplay(*display, base_dir, config);
  if (const auto camera = root.OptionalChild("camera")) ReadCamera(*camera, base_dir, config);
  if (config.display && !config.camera) root.FailMember("camera", "is required with a display");
  if (!config.display && config.camera) {
    root.FailMember("display", "is required with a camera");
  }
  if (root.Has("calibration")) ReadCalibration(root, base_dir, config);
  if (const auto noise = root.OptionalChild("noise")) {
    if (config.display) {
      root.FailMember("noise", "is for the noise-only bench (no display): the camera is real");
    }
    config.noise = noise->value().is_string()
                       ? LoadNoiseConfig(Resolve(base_dir, noise->AsString()))
                       : ReadNoiseConfig(noise->value(), source_file + " (noise)");
  }
  if (const auto postproc = root.OptionalChild("postproc")) {
    config.postproc = ReadPostprocOptions(*postproc);
    // The L1 labels are in rendered pixels; only a calibrated bench (or the noise model) gives
    // images in those pixels.
    if (config.display && !config.calibration_folder) {
      root.FailMember("postproc",
                      "needs the bench's images in rendered pixels: give a calibration folder");
    }
  }
  if (const auto verification = root.OptionalChild("verification")) {
    ReadVerification(*verification, config.retry);
  }
  if (const auto output = root.OptionalChild("output")) {
    config.bit_depth = output->IntOr("bit_depth", config.bit_depth);
    if (config.bit_depth != 8 && config.bit_depth != 16) {
      output->FailMember("bit_depth", "must be 8 or 16");
    }
    config.png_compression = output->IntOr("png_compression", config.png_compression);
    if (config.png_compression < 0 || config.png_compression > 9) {
      output->FailMember("png_compression", "must be 0 … 9");
    }
    output->CheckAllKeysRead();
  }
  if (root.Has("seed")) {
    const double seed = root.Number("seed");
    if (seed < 0 || seed != std::floor(seed)) root.FailMember("seed", "must be an integer ≥ 0");
    config.seed = static_cast<std::uint64_t>(seed);
  }
  config.pipeline_depth = root.IntOr("pipeline_depth", config.pipeline_depth);
  if (config.pipeline_depth < 1 || config.pipeline_depth > 16) {
    root.FailMember("pipeline_depth", "must be 1 … 16");
  }
  config.render_threads = root.IntOr("render_threads", config.render_threads);
  if (config.display && config.retry.verify_markers &&
      !config.display_options.presentation.markers.enabled) {
    // Verification needs markers: enable them with their defaults rather than fail.
    config.display_options.presentation.markers.enabled = true;
    config.mock_display_options.presentation.markers.enabled = true;
  }
  root.CheckAllKeysRead();
  return config;
}

BenchConfig LoadBenchConfig(const std::string& path) {
  return ParseBenchConfig(ParseJsonFile(path), path);
}

RenderJob LoadBenchScene(const BenchConfig& config) {
  if (!config.scene_files) return MakeDemoJob();
  // The pose sets come from the scenes list (hil/open_loop.h LoadScenes) or the clients.
  RenderJobFiles files = *config.scene_files;
  files.geometry.clear();
  RenderJob job = LoadRenderJob(files);
  for (const std::string& warning : job.warnings) spdlog::warn("{}", warning);
  return job;
}

std::string Bench::Describe() const {
  return path ? path->Describe() : std::string("no bench path");
}

OpenedBench OpenBenchDevices(const BenchConfig& config) {
  if (!config.display || !config.camera) {
    throw InputError(config.source_file + ": the bench has no display (noise model only)");
  }
  const DisplayBackend& display_row = *config.display;
  const CameraBackend& camera_row = *config.camera;
  if (!camera_row.needs_display.empty() && camera_row.needs_display != display_row.name) {
    throw InputError(config.source_file + ": /camera/type: \"" + std::string(camera_row.name) +
                     "\" needs the " + std::string(camera_row.needs_display) +
                     " display (/display/type \"" + std::string(camera_row.needs_display) + "\")");
  }
  OpenedBench opened;
  if (config.optics_file) opened.optics = LoadSyntheticOptics(*config.optics_file);
  const SyntheticOpticsOptions* optics = opened.optics ? &*opened.optics : nullptr;
  if (camera_row.needs_optics && !optics) {
    throw InputError(config.source_file + ": /camera/optics: camera type \"" +
                     std::string(camera_row.name) + "\" needs the synthetic optics JSON");
  }
  opened.display = display_row.open({config, optics, camera_row.display_capture});
  CameraRequest request{
      config, optics, opened.display, dynamic_cast<const MockDisplay*>(opened.display.get())};
  OpenedCamera camera = camera_row.open(request);
  opened.camera = std::move(camera.camera);
  opened.set_mount = std::move(camera.set_mount);
  ConfigureCamera(*opened.camera, config, optics);
  if (camera_row.open_by_id) {
    const std::string scheme = std::string(camera_row.name) + ":";
    const std::string id =
        config.camera_id.starts_with(scheme) ? config.camera_id : scheme + config.camera_id;
    opened.reopen_camera = [id, config] {
      std::unique_ptr<Camera> camera = OpenCamera(id);
      ConfigureCamera(*camera, config, nullptr);
      return camera;
    };
  }
  return opened;
}

Bench BuildBench(const BenchConfig& config, const RenderJob& job) {
  Bench bench;
  bench.config = config;
  bench.render = MakeJobRenderStage(job, config.render_threads);
  if (config.postproc)
    bench.postproc = std::make_unique<PostprocStage>(*config.postproc, config.seed);
  if (!config.display) {
    bench.path = MakeNoiseOnlyPath(config.noise, job.scene, config.seed);
    return bench;
  }
  OpenedBench opened = OpenBenchDevices(config);
  std::unique_ptr<Display> display = std::move(opened.display);
  std::unique_ptr<Camera> camera = std::move(opened.camera);
  const cv::Size rendered_size(job.scene.camera.width(), job.scene.camera.height());
  std::unique_ptr<ScreenWarp> warp;
  if (config.calibration_folder) {
    const AppliedCameraSettings applied = camera->applied();
    BenchDevices devices;
    devices.display_id = display->Describe();
    devices.screen_size = display->size();
    devices.screen_bits = display->bit_depth();
    devices.camera_id = camera->info().id;
    devices.camera_size = applied.roi.size();
    Calibration calibration = LoadCalibrationFor(*config.calibration_folder, devices, false);
    WarnAboutCalibration(*config.calibration_folder, calibration);
    auto calibrated = std::make_unique<CalibrationWarp>(std::move(calibration), job.scene.camera);
    PresentationOptions presentation = calibrated->Presentation();
    presentation.markers = config.display_options.presentation.markers;
    display->SetPresentation(presentation);
    warp = std::move(calibrated);
  } else if (config.camera_from_screen) {
    warp = MakeHomographyWarp(display->size(), *config.camera_from_screen);
  } else {
    try {
      warp = MakePlacementWarp(rendered_size, *display, cv::Matx33d::eye());
    } catch (const InputError& e) {
      // Without a calibration the render is shown pixel for pixel: say what is missing.
      throw InputError(
          config.source_file + ": the bench has no \"calibration\", so the scene's " +
          std::to_string(rendered_size.width) + "x" + std::to_string(rendered_size.height) +
          " render is shown pixel for pixel, and " + e.what() +
          ": calibrate the bench (`celestim calibrate geometric --bench " + config.source_file +
          " -o calibration`, then photometric) and set "
          "\"calibration\": \"calibration\" in it, or render with a camera no "
          "larger than the screen");
    }
  }
  const bool main_thread = config.display->presents_on_monitor;
  bench.path = MakeDisplayCameraPath(std::move(display),
                                     std::move(camera),
                                     std::move(warp),
                                     config.retry,
                                     main_thread,
                                     std::move(opened.reopen_camera));
  return bench;
}

}  // namespace celestim
