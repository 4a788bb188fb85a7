// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The `celestim` command: the common flags, then every subcommand group registered by its own
// apps/<group>_commands.cpp (apps/command_registry.h). Exit codes: 0 success, 2 bad input
// (config, mesh, arguments), 1 internal error, 4 camera fault, 130 interrupted (output left
// consistent); calibration adds its own (docs/calibration.md).

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <exception>

#include "apps/command_registry.h"
#include "camera_drivers/camera.h"
#include "core/errors.h"
#include "core/render_job.h"
#include "hil/monitored_devices.h"
#include "spice/kernel_geometry.h"

namespace celestim {
namespace {

int Main(int argc, char** argv) {
  // Beyond RLIMIT_FSIZE a write fails with EFBIG (reported with the file's path, temporaries
  // removed) instead of the process dying of SIGXFSZ mid-file.
  std::signal(SIGXFSZ, SIG_IGN);
  // Geometry files may name SPICE kernels wherever they are read (render, validate, dataset
  // trajectories, hil scenes).
  RegisterGeometryReader(spice::KernelGeometryIfAny);
  CLI::App app{"celestim: synthetic images of celestial bodies with exact labels"};
  app.require_subcommand(1);
  // Options a subcommand does not know fall through to here, so the common flags may follow the
  // subcommand (`celestim render ... -q`) as well as precede it.
  app.fallthrough();
  CommonOptions common;
  app.add_flag("-v,--verbose", common.verbose, "Log debug messages");
  app.add_flag("-q,--quiet", common.quiet, "Log warnings and errors only; no summary");
  app.add_option("-j,--threads", common.threads, "Worker threads (0: every core)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-progress", common.no_progress, "No progress bar");

  CommandTable table;
  for (CommandGroup group : CommandGroups()) group(app, common, table);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  auto logger = spdlog::stderr_color_mt("celestim");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%l] %v");
  spdlog::set_level(common.verbose ? spdlog::level::debug
                                   : (common.quiet ? spdlog::level::warn : spdlog::level::info));
  try {
    if (const auto run = table.Selected()) return run();
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const CameraError& e) {
    spdlog::error("camera fault: {}", e.what());
    return kExitDeviceFault;
  } catch (const StoppedByOperator& e) {
    spdlog::warn("{}", e.what());
    return kExitInterrupted;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return kExitInternalError;
  }
  return kExitInternalError;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) { return celestim::Main(argc, argv); }
