// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// `celestim camera list|info|grab`: the bench camera from the command line (docs/cameras.md).
// Units at this edge: exposure in microseconds (--exposure), frame rate in Hz, timeout in s.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/command_registry.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "hil/device_registry.h"

namespace celestim {
namespace {

struct CameraIdArgs {
  std::string id;
};

struct CameraGrabArgs {
  std::string id;
  int count = 1;
  std::string output_dir;
  std::optional<double> exposure_us;
  std::optional<double> gain;
  std::optional<double> frame_rate_hz;
  std::string pixel_format;
  std::vector<int> roi;  // x y width height
  double timeout_s = 2.0;
};

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

int RunList() {
  const std::vector<CameraInfo> cameras = ListCameras();
  std::printf("%zu camera(s)\n", cameras.size());
  for (const CameraInfo& camera : cameras) {
    std::printf("  %-40s %-12s %s %s, serial %s, %s\n",
                camera.id.c_str(),
                camera.transport.c_str(),
                camera.vendor.c_str(),
                camera.model.c_str(),
                camera.serial.c_str(),
                camera.address.c_str());
  }
  return kExitOk;
}

void PrintApplied(const AppliedCameraSettings& applied) {
  std::printf("  sensor %dx%d, roi x=%d y=%d %dx%d, binning %d, %s\n",
              applied.sensor_size.width,
              applied.sensor_size.height,
              applied.roi.x,
              applied.roi.y,
              applied.roi.width,
              applied.roi.height,
              applied.binning,
              std::string(PixelFormatName(applied.pixel_format)).c_str());
  std::printf("  exposure %s us, gain %s %s, black level %s, frame rate %s Hz\n",
              Number(applied.exposure_s * 1e6).c_str(),
              Number(applied.gain).c_str(),
              applied.gain_unit.c_str(),
              Number(applied.black_level).c_str(),
              Number(applied.frame_rate_hz).c_str());
}

int RunInfo(const CameraIdArgs& args) {
  const std::unique_ptr<Camera> camera = OpenCamera(args.id);
  const CameraInfo info = camera->info();
  std::printf("%s: %s %s %s, serial %s, %s\n",
              info.id.c_str(),
              info.transport.c_str(),
              info.vendor.c_str(),
              info.model.c_str(),
              info.serial.c_str(),
              info.address.c_str());
  PrintApplied(camera->applied());
  std::printf("features:\n");
  for (const CameraFeature& feature : camera->Features()) {
    std::string range;
    if (feature.min && feature.max)
      range = " [" + Number(*feature.min) + ", " + Number(*feature.max) + "]";
    if (feature.increment && *feature.increment > 1) range += " step " + Number(*feature.increment);
    std::string choices;
    for (const std::string& choice : feature.choices)
      choices += (choices.empty() ? " {" : ", ") + choice;
    if (!choices.empty()) choices += "}";
    const std::string unit = feature.unit.empty() ? "" : " " + feature.unit;
    std::printf("  %-32s %-11s %s%s%s%s%s\n",
                feature.name.c_str(),
                feature.type.c_str(),
                feature.value.c_str(),
                unit.c_str(),
                range.c_str(),
                choices.c_str(),
                feature.writable ? "" : " (read-only)");
  }
  return kExitOk;
}

CameraSettings SettingsFrom(const CameraGrabArgs& args) {
  CameraSettings settings;
  if (args.exposure_us) settings.exposure_s = *args.exposure_us * 1e-6;
  settings.gain = args.gain;
  settings.frame_rate_hz = args.frame_rate_hz;
  if (!args.pixel_format.empty()) settings.pixel_format = ParsePixelFormat(args.pixel_format);
  if (!args.roi.empty())
    settings.roi = cv::Rect(args.roi[0], args.roi[1], args.roi[2], args.roi[3]);
  return settings;
}

int RunGrab(const CameraGrabArgs& args, const CommonOptions& common) {
  if (args.count < 1)
    throw InputError("camera grab: -n must be >= 1 (got " + std::to_string(args.count) + ")");
  const std::unique_ptr<Camera> camera = OpenCamera(args.id);
  const AppliedCameraSettings applied = camera->Configure(SettingsFrom(args));
  if (!common.quiet) {
    std::printf("%s applied:\n", camera->info().id.c_str());
    PrintApplied(applied);
  }
  std::error_code created;
  std::filesystem::create_directories(args.output_dir, created);
  if (created)
    throw InputError(args.output_dir + ": cannot create directory: " + created.message());
  const std::string frames_csv = (std::filesystem::path(args.output_dir) / "frames.csv").string();
  std::string table = "index,frame_id,status,device_timestamp_s,host_timestamp_s,file,detail\n";
  // frames.csv describes the frames kept, however the grab ends (a full disk included).
  const auto write_table_then_rethrow = [&] {
    try {
      WriteTextAtomically(frames_csv, table);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
    }
    throw;
  };
  ProgressBar progress(
      "grab", static_cast<std::size_t>(args.count), !common.no_progress && !common.quiet);
  camera->Start();
  int saved = 0;
  int timeouts = 0;
  for (int index = 0; index < args.count; ++index) {
    const Frame frame = camera->Grab(args.timeout_s);
    if (frame.status == GrabStatus::kDisconnected) {
      WriteTextAtomically(frames_csv, table);
      throw CameraError(frame.detail + " after " + std::to_string(saved) + " frames");
    }
    std::string file;
    if (frame.status == GrabStatus::kTimeout) {
      ++timeouts;
    } else {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%06d.png", index);
      file = name;
      try {
        WritePng((std::filesystem::path(args.output_dir) / file).string(), frame.image);
      } catch (...) {
        write_table_then_rethrow();
      }
      ++saved;
    }
    char row[160];
    std::snprintf(row,
                  sizeof(row),
                  "%d,%llu,%s,%.9f,%.9f,",
                  index,
                  static_cast<unsigned long long>(frame.frame_id),
                  std::string(GrabStatusName(frame.status)).c_str(),
                  frame.device_timestamp_s,
                  frame.host_timestamp_s);
    table += row + file + ",\"" + frame.detail + "\"\n";
    progress.Advance();
  }
  camera->Stop();
  progress.Finish();
  WriteTextAtomically(frames_csv, table);
  const StreamStatistics statistics = camera->statistics();
  std::printf(
      "celestim: %d of %d frames saved into %s (%llu complete, %llu incomplete, %d "
      "timeouts, %llu missing packets)\n",
      saved,
      args.count,
      args.output_dir.c_str(),
      static_cast<unsigned long long>(statistics.completed),
      static_cast<unsigned long long>(statistics.incomplete),
      timeouts,
      static_cast<unsigned long long>(statistics.missing_packets));
  if (saved == 0) {
    throw CameraError("no frame arrived in " + std::to_string(args.count) + " grabs (" +
                      std::to_string(timeouts) + " timeouts of " + std::to_string(args.timeout_s) +
                      " s): is the camera streaming and triggered? (frames.csv lists each grab)");
  }
  return kExitOk;
}

void AddCameraCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* camera =
      app.add_subcommand("camera", "The bench camera (GigE Vision, USB3 Vision, V4L2)");
  camera->require_subcommand(1);

  CLI::App* list = camera->add_subcommand(
      "list", "List cameras (GigE Vision discovery broadcasts on every interface)");
  table.Add(list, [] { return RunList(); });

  auto info_args = std::make_shared<CameraIdArgs>();
  CLI::App* info = camera->add_subcommand("info", "A camera's identity, settings and features");
  info->add_option("--id", info_args->id, "aravis:<address or device id> | v4l2:/dev/videoN")
      ->required();
  table.Add(info, [info_args] { return RunInfo(*info_args); });

  auto grab_args = std::make_shared<CameraGrabArgs>();
  CLI::App* grab = camera->add_subcommand("grab", "Grab frames into PNG files and frames.csv");
  grab->add_option("--id", grab_args->id, "aravis:<address or device id> | v4l2:/dev/videoN")
      ->required();
  grab->add_option("-n", grab_args->count, "frames to grab")->capture_default_str();
  grab->add_option("-o,--output", grab_args->output_dir, "output folder")->required();
  grab->add_option("--exposure", grab_args->exposure_us, "exposure time, microseconds");
  grab->add_option("--gain", grab_args->gain, "gain in the camera's unit (dB or raw)");
  grab->add_option("--frame-rate", grab_args->frame_rate_hz, "frame rate, Hz");
  grab->add_option("--format", grab_args->pixel_format, "Mono8, Mono10, Mono12, Mono16, ...");
  grab->add_option("--roi", grab_args->roi, "x y width height, sensor pixels")->expected(4);
  grab->add_option("--timeout", grab_args->timeout_s, "seconds to wait for each frame")
      ->capture_default_str();
  table.Add(grab, [grab_args, &common] { return RunGrab(*grab_args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddCameraCommands);

}  // namespace
}  // namespace celestim
