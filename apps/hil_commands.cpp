// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim hil run` (open-loop dataset through the bench) and `celestim hil serve` (closed-loop
// server: celestim's protocol, or CORTO's with --corto). docs/hil.md.
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "apps/command_registry.h"
#include "apps/console_flags.h"
#include "calibration/calibration_file.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "hil/bench.h"
#include "hil/open_loop.h"
#include "hil/server.h"

namespace celestim {
namespace {

struct HilRunArgs {
  std::string scenes;
  std::string bench;
  std::string output_dir;
  bool no_labels = false;
  std::size_t max_new_samples = 0;
  double corto_unit_m = 1.0;
  ConsoleArgs console;
};

struct HilServeArgs {
  std::string bench;
  std::string listen = "127.0.0.1:5555";
  bool allow_remote = false;
  std::size_t max_request_bytes = 64 * 1024;
  double max_requests_per_s = 100;
  double idle_timeout_s = 60;
  std::size_t max_requests = 0;
  std::string port_file;
  bool corto = false;
  std::string corto_udp = "127.0.0.1:51001";
  std::string corto_tcp = "127.0.0.1:30001";
  double corto_unit_m = 1.0;
  int corto_bit_depth = 8;
  ConsoleArgs console;
};

BenchConfig BenchConfigOrDefault(const std::string& path) {
  if (path.empty()) return BenchConfig{};
  return LoadBenchConfig(path);
}

int RunHilRun(const HilRunArgs& args, const CommonOptions& common) {
  BenchConfig config = BenchConfigOrDefault(args.bench);
  if (common.threads > 0) config.render_threads = common.threads;
  const RenderJob job = LoadScenes(args.scenes, LoadBenchScene(config), args.corto_unit_m);
  for (const std::string& warning : job.warnings) spdlog::warn("{}", warning);
  Bench bench = BuildBench(config, job);
  OpenLoopOptions options;
  options.output_dir = args.output_dir;
  options.labels = !args.no_labels;
  options.max_new_samples = args.max_new_samples;
  options.progress = !common.no_progress && !common.quiet;
  options.stop = &StopRequestedBySignal();
  RunMonitor monitor;
  const std::unique_ptr<ConsoleServer> console = StartConsole(args.console, monitor, common.quiet);
  if (console) options.monitor = &monitor;
  const OpenLoopResult result = RunOpenLoop(bench, job, options);
  if (!common.quiet) {
    std::printf("%s", result.table.c_str());
    std::printf("%zu written, %zu already present, %zu dropped → %s (timing.json)\n",
                result.written,
                result.skipped,
                result.dropped,
                args.output_dir.c_str());
  }
  if (!result.stopped_because.empty()) return kExitBenchStopped;  // said by RunOpenLoop
  if (result.interrupted) return kExitInterrupted;                // said by RunOpenLoop
  if (result.dropped > 0) {
    std::string kinds;
    for (const auto& [kind, count] : result.drops) {
      kinds += (kinds.empty() ? "" : ", ") + std::to_string(count) + " " + kind;
    }
    spdlog::error("{} samples dropped after every retry ({}); run again to complete them",
                  result.dropped,
                  kinds);
    return kExitInternalError;
  }
  return kExitOk;
}

int RunHilServe(const HilServeArgs& args, const CommonOptions& common) {
  BenchConfig config = BenchConfigOrDefault(args.bench);
  if (common.threads > 0) config.render_threads = common.threads;
  const RenderJob job = LoadBenchScene(config);
  Bench bench = BuildBench(config, job);
  RunMonitor monitor;
  const std::unique_ptr<ConsoleServer> console = StartConsole(args.console, monitor, common.quiet);
  if (console) {
    monitor.BeginRun(
        args.corto ? "hil serve (CORTO)" : "hil serve",
        {{"bench", bench.Describe()},
         {"listen", args.corto ? args.corto_udp + " / " + args.corto_tcp : args.listen}},
        args.max_requests,
        0);
    if (config.calibration_folder) {
      monitor.PublishCalibration(CalibrationStatus(*config.calibration_folder));
    }
  }
  const RequestHandler handler = MakeBenchHandler(bench, console ? &monitor : nullptr);
  // With a console, a stop from it or an interrupt ends the server.
  const std::unique_ptr<StopOnSignal> signal_to_console =
      console ? std::make_unique<StopOnSignal>(StopRequestedBySignal(), monitor.control())
              : nullptr;
  const std::atomic<bool>& stop = console ? monitor.control().stop_flag() : StopRequestedBySignal();
  ServerStats stats;
  const auto write_port_file = [&](const std::string& text) {
    if (!args.port_file.empty()) WriteTextAtomically(args.port_file, text + "\n");
  };
  if (args.corto) {
    CortoServerOptions options;
    options.udp = ParseEndpoint(args.corto_udp, "--corto-udp");
    options.tcp = ParseEndpoint(args.corto_tcp, "--corto-tcp");
    options.allow_remote = args.allow_remote;
    options.unit_m = args.corto_unit_m;
    options.bit_depth = args.corto_bit_depth;
    options.stop_after_requests = args.max_requests;
    CortoServer server(options, handler);
    write_port_file(std::to_string(server.udp_port()) + " " + std::to_string(server.tcp_port()));
    server.Serve(stop);
    stats = server.stats();
  } else {
    ServerOptions options;
    options.listen = ParseEndpoint(args.listen, "--listen");
    options.allow_remote = args.allow_remote;
    options.max_request_bytes = args.max_request_bytes;
    options.max_requests_per_s = args.max_requests_per_s;
    options.idle_timeout_s = args.idle_timeout_s;
    options.stop_after_requests = args.max_requests;
    HilServer server(
        options, handler, bench.render->num_bodies(), BenchDescription(bench, job.scene.camera));
    write_port_file(std::to_string(server.port()));
    server.Serve(stop);
    stats = server.stats();
  }
  if (console) monitor.EndRun(monitor.control().stop_requested() ? "stopped" : "complete");
  if (!common.quiet) std::printf("%s\n", stats.ToJson().dump().c_str());
  return kExitOk;
}

void AddHilCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* hil = app.add_subcommand("hil", "Hardware-in-the-loop: open-loop runs, closed loop");
  hil->require_subcommand(1);

  auto run_args = std::make_shared<HilRunArgs>();
  CLI::App* run = hil->add_subcommand(
      "run", "Render, show, grab and save every pose set of a scene list (resumable)");
  run->add_option("--scenes",
                  run_args->scenes,
                  "Trajectory CSV, a Geometry JSON (poses, or SPICE kernels and times), or a "
                  "scenario folder: scene.json, geometry.json and body*.json, or CORTO's scene/, "
                  "geometry/ and body/")
      ->required();
  run->add_option("--corto-unit-m",
                  run_args->corto_unit_m,
                  "Metres per Blender unit when reading CORTO files")
      ->check(CLI::PositiveNumber);
  run->add_option("--bench", run_args->bench, "bench.json (default: no display, no noise)");
  run->add_option("-o,--output", run_args->output_dir, "Dataset folder")->required();
  run->add_flag("--no-labels", run_args->no_labels, "Images and transforms only");
  run->add_option("--max-samples", run_args->max_new_samples, "Stop after N new samples");
  AddConsoleOptions(run, run_args->console);
  table.Add(run, [run_args, &common] { return RunHilRun(*run_args, common); });

  auto serve_args = std::make_shared<HilServeArgs>();
  CLI::App* serve = hil->add_subcommand("serve", "Closed-loop server (docs/hil.md, protocol v1)");
  serve->add_option("--bench", serve_args->bench, "bench.json (default: no display, no noise)");
  serve->add_option("--listen", serve_args->listen, "HOST:PORT (port 0: any free port)")
      ->capture_default_str();
  serve->add_flag("--allow-remote", serve_args->allow_remote, "Allow a non-loopback address");
  serve->add_option("--max-request-bytes", serve_args->max_request_bytes, "Request size limit")
      ->capture_default_str();
  serve->add_option("--max-rate", serve_args->max_requests_per_s, "Requests per second limit")
      ->capture_default_str();
  serve
      ->add_option("--idle-timeout",
                   serve_args->idle_timeout_s,
                   "Seconds before an idle client is closed (the next is served)")
      ->capture_default_str();
  serve->add_option("--max-requests", serve_args->max_requests, "Stop after N requests");
  serve->add_option("--port-file", serve_args->port_file, "Write the bound port(s) here");
  serve->add_flag("--corto", serve_args->corto, "Speak CORTO's closed-loop protocol instead");
  serve->add_option("--corto-udp", serve_args->corto_udp, "CORTO pose packets (UDP)")
      ->capture_default_str();
  serve->add_option("--corto-tcp", serve_args->corto_tcp, "CORTO image replies (TCP)")
      ->capture_default_str();
  serve->add_option("--corto-unit-m", serve_args->corto_unit_m, "Metres per Blender unit")
      ->capture_default_str();
  serve->add_option("--corto-bit-depth", serve_args->corto_bit_depth, "PNG depth (8 or 16)")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  AddConsoleOptions(serve, serve_args->console);
  table.Add(serve, [serve_args, &common] { return RunHilServe(*serve_args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddHilCommands);

}  // namespace
}  // namespace celestim
