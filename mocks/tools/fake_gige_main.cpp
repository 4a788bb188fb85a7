// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// celestim-fake-gige: a GigE Vision camera on a loopback address (mocks/fake_gige_camera.h),
// serving the test pattern or the images of a folder, until SIGINT / SIGTERM. Used by the
// disconnect tests (they kill it mid-stream) and by bench/camera_bench.
//
//   celestim-fake-gige --address 127.0.0.2 [--serial S] [--images DIR] [--lost-ratio R]
//
// Prints "ready <address>" on standard output once it listens. Exit code 2 for bad arguments
// or an address it cannot listen on.

#include <signal.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "core/errors.h"
#include "mocks/fake_gige_camera.h"

namespace {

std::vector<std::string> ImagesIn(const std::string& folder) {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string extension = entry.path().extension().string();
    if (extension == ".png" || extension == ".tif" || extension == ".tiff") {
      paths.push_back(entry.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) throw celestim::InputError("no .png/.tif images in '" + folder + "'");
  return paths;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A fake GigE Vision camera on a loopback address"};
  celestim::FakeGigeOptions options;
  std::string images;
  app.add_option("--address", options.address, "IPv4 address to listen on (one of this host's)")
      ->capture_default_str();
  app.add_option("--serial", options.serial, "serial number (< 16 characters)")
      ->capture_default_str();
  app.add_option("--images", images, "serve the .png/.tif images of this folder in turn");
  app.add_option("--lost-ratio", options.lost_packet_ratio, "fraction of packets dropped")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--trigger-poll-hz",
                 options.trigger_poll_hz,
                 "how often a software trigger is looked for (a triggered frame starts at the "
                 "next tick)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  // Signals are taken by sigwait below; blocked before the fake starts its thread.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  try {
    if (!images.empty()) options.fill = celestim::ServeImages(ImagesIn(images));
    celestim::FakeGigeCamera camera(options);
    std::printf("ready %s\n", options.address.c_str());
    std::fflush(stdout);
    int signal_number = 0;
    sigwait(&stop_signals, &signal_number);
    std::printf("stopping after %llu frames\n",
                static_cast<unsigned long long>(camera.frames_served()));
  } catch (const celestim::InputError& error) {
    std::fprintf(stderr, "celestim-fake-gige: %s\n", error.what());
    return 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "celestim-fake-gige: %s\n", error.what());
    return 1;
  }
  return 0;
}
