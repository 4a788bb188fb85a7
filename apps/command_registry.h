// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Subcommand groups of the `celestim` command register themselves here, one file each
// (apps/<group>_commands.cpp), so that main.cpp stays a table and groups do not touch each other.
//
//   namespace {
//   void AddCameraCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
//     auto args = std::make_shared<GrabArgs>();           // must outlive parsing
//     CLI::App* grab = app.add_subcommand("camera", ...)->add_subcommand("grab", ...);
//     grab->add_option("--id", args->id, ...);
//     table.Add(grab, [args, &common] { return RunGrab(*args, common); });
//   }
//   CELESTIM_REGISTER_COMMANDS(AddCameraCommands);
//   }  // namespace
//
// The run function returns the exit code (kExitOk); InputError thrown from it becomes exit code
// 2 with its message, any other exception exit code 1.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <functional>
#include <utility>
#include <vector>

namespace celestim {

constexpr int kExitOk = 0;
constexpr int kExitInternalError = 1;
constexpr int kExitBadInput = 2;
// A result outside its criterion: a calibration check out of tolerance, a fit that did not
// converge.
constexpr int kExitOutOfTolerance = 3;
constexpr int kExitDeviceFault = 4;   // a camera failed or vanished (CameraError)
constexpr int kExitBenchStopped = 5;  // hil run: frames dropped one after another, run stopped
constexpr int kExitPoorCalibration =
    6;                                 // calibrate: below a quality gate, not kept (--accept-poor)
constexpr int kExitInterrupted = 130;  // stopped by SIGINT/SIGTERM, output left consistent

// A flag that SIGINT and SIGTERM set (handlers installed on the first call; SIGPIPE ignored), for
// long commands that stop between units of work and leave their output complete-or-absent.
inline const std::atomic<bool>& StopRequestedBySignal() {
  static std::atomic<bool> stop{false};
  static const bool installed = [] {
    std::signal(SIGINT, [](int) { stop = true; });
    std::signal(SIGTERM, [](int) { stop = true; });
    std::signal(SIGPIPE, SIG_IGN);
    return true;
  }();
  (void)installed;
  return stop;
}

struct CommonOptions {
  bool verbose = false;
  bool quiet = false;
  int threads = 0;  // 0: every core
  bool no_progress = false;
};

class CommandTable {
 public:
  // `run` is called when `subcommand` (a leaf) was given on the command line.
  void Add(CLI::App* subcommand, std::function<int()> run) {
    entries_.emplace_back(subcommand, std::move(run));
  }
  // The run function of the subcommand that was parsed, or an empty function.
  std::function<int()> Selected() const {
    for (const auto& [subcommand, run] : entries_) {
      if (subcommand->parsed()) return run;
    }
    return {};
  }

 private:
  std::vector<std::pair<CLI::App*, std::function<int()>>> entries_;
};

using CommandGroup = void (*)(CLI::App& app, const CommonOptions& common, CommandTable& table);

// Groups in registration order (static initialisation of the apps/ objects).
inline std::vector<CommandGroup>& CommandGroups() {
  static std::vector<CommandGroup> groups;
  return groups;
}

struct CommandGroupRegistrar {
  explicit CommandGroupRegistrar(CommandGroup group) { CommandGroups().push_back(group); }
};

#define CELESTIM_REGISTER_COMMANDS(function) \
  const ::celestim::CommandGroupRegistrar celestim_command_registrar_##function { function }

}  // namespace celestim
