// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim console`: the operator console for a run in another process (docs/console.md). It
// watches the run's dataset folder (samples as they are published, their per-stage timings,
// timing.json when the run ends) and a calibration folder, read-only: pause and stop need the
// console of the run itself (`--console` on hil run / hil serve / calibrate).
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "apps/command_registry.h"
#include "apps/console_flags.h"
#include "calibration/calibration_file.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/sample_layout.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

struct ConsoleCommandArgs {
  std::string dataset;
  std::string calibration;
  std::string listen = "127.0.0.1:8080";
  bool allow_remote = false;
  std::string port_file;
  double poll_s = 0.5;
};

// Follows a dataset folder that a `celestim hil run` in another process writes.
class DatasetWatcher {
 public:
  DatasetWatcher(std::string dataset, RunMonitor& monitor)
      : dataset_(std::move(dataset)), monitor_(monitor) {
    std::size_t total = 0;
    const fs::path run = fs::path(dataset_) / "run.json";
    if (fs::exists(run)) total = ParseJsonFile(run.string()).value("samples", std::size_t{0});
    monitor_.BeginRun("hil run (watched)", {{"dataset", dataset_}}, total, 0);
    timing_->Start();
    monitor_.AttachTiming(std::shared_ptr<const RunTiming>(timing_));
  }

  // Reads what is new; true once the run has ended (timing.json written after the last sample).
  bool Poll() {
    const fs::path samples = fs::path(dataset_) / "samples";
    std::error_code error;
    std::vector<std::string> fresh;
    for (const auto& entry : fs::directory_iterator(samples, error)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_directory() && seen_.insert(name).second) {
        fresh.push_back(name);
        newest_sample_ = std::max(newest_sample_, fs::last_write_time(entry.path(), error));
      }
    }
    std::sort(fresh.begin(), fresh.end());
    for (const std::string& name : fresh) Read(samples / name, name == fresh.back());
    // A run writes timing.json when it ends; an older one is a previous run's (resumed since).
    const fs::path timing = fs::path(dataset_) / "timing.json";
    if (!fs::exists(timing) || fs::last_write_time(timing, error) < newest_sample_) return false;
    const nlohmann::json t = ParseJsonFile(timing.string());
    monitor_.EndRun(t.contains("stopped_by_error")  ? "failed: " + t["stopped_by_error"].dump()
                    : t.value("interrupted", false) ? "stopped, resumable"
                                                    : "ended");
    return true;
  }

 private:
  void Read(const fs::path& sample, bool latest) {
    nlohmann::json transform;
    try {
      transform = ParseJsonFile((sample / "transform.json").string());
    } catch (const std::exception&) {
      return;  // a sample of another layout: counted, not shown
    }
    const nlohmann::json timings = transform.value("timings_s", nlohmann::json::object());
    for (const auto& [stage, seconds] : timings.items()) {
      if (seconds.is_number()) timing_->Record(stage, seconds.get<double>());
    }
    {
      std::lock_guard lock(timing_->mutex());
      ++timing_->counters().frames;
    }
    FrameReport report;
    report.index = transform.value("sample", std::size_t{0});
    report.frame_id = transform.value("frame_id", 0u);
    report.attempts = transform.value("attempts", 1);
    if (transform.contains("bench") && transform["bench"].is_object()) {
      report.marker = transform["bench"].value("marker", nlohmann::json());
    }
    if (latest && monitor_.WantsImages() && fs::exists(sample / "image.png")) {
      report.grabbed = ReadImage((sample / "image.png").string());
    }
    monitor_.PublishFrame(report);
  }

  std::string dataset_;
  RunMonitor& monitor_;
  std::shared_ptr<RunTiming> timing_ = std::make_shared<RunTiming>();
  std::set<std::string> seen_;
  fs::file_time_type newest_sample_ = fs::file_time_type::min();
};

int RunConsole(const ConsoleCommandArgs& args, const CommonOptions& common) {
  if (args.dataset.empty() && args.calibration.empty()) {
    throw InputError("celestim console: give --dataset (a run's folder) or --calibration");
  }
  RunMonitor monitor;
  ConsoleOptions options = ParseConsoleListen(args.listen, args.allow_remote);
  options.read_only = true;
  ConsoleServer console(options, monitor);
  if (!common.quiet) std::fprintf(stderr, "console: %s (read-only)\n", console.Url().c_str());
  if (!args.port_file.empty()) {
    WriteTextAtomically(args.port_file, std::to_string(console.port()) + " -\n");
  }
  std::unique_ptr<DatasetWatcher> watcher;
  if (!args.dataset.empty()) {
    if (!fs::is_directory(args.dataset)) {
      throw InputError("--dataset " + args.dataset + ": not a folder");
    }
    watcher = std::make_unique<DatasetWatcher>(args.dataset, monitor);
  } else {
    monitor.BeginRun("calibration (watched)", {{"calibration", args.calibration}}, 0, 0);
  }
  const std::atomic<bool>& stop = StopRequestedBySignal();
  bool ended = false;
  while (!stop) {
    if (!args.calibration.empty()) monitor.PublishCalibration(CalibrationStatus(args.calibration));
    try {
      if (watcher && !ended) ended = watcher->Poll();
    } catch (const std::exception& e) {
      // A file caught mid-write by a foreign tool, or of another layout: said, and looked at again.
      spdlog::warn("console: {}", e.what());
      monitor.Note("warn", e.what());
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(args.poll_s));
  }
  return kExitOk;
}

void AddConsoleCommand(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  auto args = std::make_shared<ConsoleCommandArgs>();
  CLI::App* console = app.add_subcommand(
      "console",
      "Operator console (read-only) for a run in another process: its dataset folder and the "
      "bench's calibration; stop with Ctrl-C");
  console->add_option("--dataset", args->dataset, "the run's dataset folder (hil run -o)");
  console->add_option("--calibration", args->calibration, "the bench's calibration folder");
  console->add_option("--listen", args->listen, "HOST:PORT (port 0: any free port)")
      ->capture_default_str();
  console->add_flag("--allow-remote", args->allow_remote, "Allow a non-loopback address");
  console->add_option("--port-file", args->port_file, "Write the bound port here");
  console->add_option("--poll", args->poll_s, "Seconds between looks at the folders")
      ->check(CLI::Range(0.05, 60.0))
      ->capture_default_str();
  table.Add(console, [args, &common] { return RunConsole(*args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddConsoleCommand);

}  // namespace
}  // namespace celestim
