// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The --console options that `hil run`, `hil serve` and `calibrate` share (docs/console.md).

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "core/image_io.h"
#include "hil/console.h"
#include "hil/run_monitor.h"

namespace celestim {

struct ConsoleArgs {
  std::string listen;  // HOST:PORT; empty: no console
  bool allow_remote = false;
  bool start_paused = false;
  std::string port_file;
};

inline void AddConsoleOptions(CLI::App* command, ConsoleArgs& args, bool can_pause = true) {
  CLI::Option* listen = command->add_option(
      "--console",
      args.listen,
      "Serve the operator console on HOST:PORT (127.0.0.1:8080; port 0: any free port)");
  command
      ->add_flag("--console-allow-remote",
                 args.allow_remote,
                 "Let the console listen on a non-loopback address (control still needs "
                 "the token)")
      ->needs(listen);
  if (can_pause) {
    command
        ->add_flag("--console-paused",
                   args.start_paused,
                   "Start paused: the first frame waits for Resume on the console")
        ->needs(listen);
  }
  command
      ->add_option("--console-port-file",
                   args.port_file,
                   "Write \"PORT TOKEN\" here once the console listens")
      ->needs(listen);
}

// The console, when --console was given: listening before the run starts, its addresses printed
// (the control one carries the token), and "PORT TOKEN" in --console-port-file.
inline std::unique_ptr<ConsoleServer> StartConsole(const ConsoleArgs& args,
                                                   RunMonitor& monitor,
                                                   bool quiet) {
  if (args.listen.empty()) return nullptr;
  auto console =
      std::make_unique<ConsoleServer>(ParseConsoleListen(args.listen, args.allow_remote), monitor);
  if (args.start_paused) monitor.control().Pause();
  if (!quiet) {
    std::fprintf(stderr,
                 "console: %s (read-only)\nconsole control: %s\n",
                 console->Url().c_str(),
                 console->ControlUrl().c_str());
  }
  if (!args.port_file.empty()) {
    WriteTextAtomically(args.port_file,
                        std::to_string(console->port()) + " " + console->token() + "\n");
  }
  return console;
}

// Turns an interrupt (SIGINT / SIGTERM) into a stop of `control`, for loops that watch only the
// control's stop flag (the closed-loop servers with a console).
class StopOnSignal {
 public:
  StopOnSignal(const std::atomic<bool>& signal, RunControl& control)
      : thread_([this, &signal, &control] {
          while (!done_) {
            if (signal) control.Stop();
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
          }
        }) {}
  ~StopOnSignal() {
    done_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace celestim
