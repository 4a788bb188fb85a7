// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Frames per second and grab latency of the Aravis backend over loopback, against the fake
// GigE Vision camera in this process (mocks/fake_gige_camera.h), for 1024^2 Mono8 and Mono16.
// Prints a table. Latency = the moment Grab returns the frame minus the fake's timestamp of
// the frame (the fake stamps a frame with CLOCK_REALTIME when it starts filling it, so latency
// is fill + send + reassembly + hand-over); "arrival" is when the first packet arrived (the
// frame's host timestamp) minus that stamp. "CPU/fr" is the process's CPU time per complete
// frame (fake camera and driver together); the "no frame pool" rows allocate every frame's image
// anew (CameraOpenOptions::frame_pool_images = 0), the others reuse them (frame_pool.h).
//
//   celestim_camera_bench [frames per case, default 300]
//
// Runs in a private network namespace when it may (root), else on this host's 127.0.0.1.

#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "camera_drivers/aravis_camera.h"
#include "mocks/fake_gige_camera.h"

namespace {

using celestim::Camera;
using celestim::CameraSettings;
using celestim::Frame;
using celestim::GrabStatus;
using celestim::PixelFormat;

bool EnterPrivateNetwork() {
  if (::unshare(CLONE_NEWNET) != 0) return false;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ifreq request{};
  std::memcpy(request.ifr_name, "lo", 3);
  bool up = ::ioctl(fd, SIOCGIFFLAGS, &request) == 0;
  request.ifr_flags = static_cast<short>(request.ifr_flags | IFF_UP);
  up = up && ::ioctl(fd, SIOCSIFFLAGS, &request) == 0;
  ::close(fd);
  return up;
}

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double RealNowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double CpuS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

struct Row {
  std::string name;
  double requested_hz = 0;
  int complete = 0;
  int incomplete = 0;
  double fps = 0;
  double mb_per_s = 0;
  double cpu_ms_per_frame = 0;
  std::vector<double> latency_ms;
  std::vector<double> arrival_ms;
  unsigned long long missing_packets = 0;
};

Row RunCase(const std::string& name,
            PixelFormat format,
            double frame_rate_hz,
            int frames,
            int frame_pool_images = celestim::CameraOpenOptions{}.frame_pool_images) {
  celestim::FakeGigeCamera fake({});
  celestim::CameraOpenOptions options;
  options.frame_pool_images = frame_pool_images;
  std::unique_ptr<Camera> camera = celestim::OpenAravisCamera("127.0.0.1", options);
  CameraSettings settings;
  settings.pixel_format = format;
  settings.roi = cv::Rect(0, 0, 1024, 1024);
  settings.frame_rate_hz = frame_rate_hz;
  camera->Configure(settings);
  camera->Start();
  for (int i = 0; i < 5; ++i) camera->Grab(2.0);  // the stream settles
  Row row;
  row.name = name;
  row.requested_hz = frame_rate_hz;
  const double start = NowS();
  const double cpu_start = CpuS();
  for (int i = 0; i < frames; ++i) {
    const Frame frame = camera->Grab(2.0);
    const double returned_real = RealNowS();
    const double returned_steady = NowS();
    if (frame.status == GrabStatus::kComplete) {
      ++row.complete;
      row.latency_ms.push_back((returned_real - frame.device_timestamp_s) * 1e3);
      // host_timestamp_s is steady clock: the time between arrival and return, taken off.
      const double arrival_real = returned_real - (returned_steady - frame.host_timestamp_s);
      row.arrival_ms.push_back((arrival_real - frame.device_timestamp_s) * 1e3);
    } else if (frame.status == GrabStatus::kIncomplete) {
      ++row.incomplete;
    }
  }
  const double elapsed = NowS() - start;
  row.fps = row.complete / elapsed;
  row.cpu_ms_per_frame = (CpuS() - cpu_start) * 1e3 / std::max(row.complete, 1);
  row.mb_per_s = row.fps * 1024.0 * 1024.0 * (format == PixelFormat::kMono8 ? 1 : 2) / 1e6;
  row.missing_packets = camera->statistics().missing_packets;
  camera->Stop();
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 300;
  const bool isolated = EnterPrivateNetwork();
  std::printf(
      "camera bench: fake GigE Vision camera at 127.0.0.1 (%s), %d frames per case, "
      "packet size 9000, %d cores\n",
      isolated ? "private network namespace" : "host loopback",
      frames,
      static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  std::vector<Row> rows;
  rows.push_back(RunCase("Mono8 1024^2", PixelFormat::kMono8, 1000, frames));
  rows.push_back(RunCase("Mono16 1024^2", PixelFormat::kMono16, 1000, frames));
  rows.push_back(RunCase("Mono16 1024^2, no frame pool", PixelFormat::kMono16, 1000, frames, 0));
  rows.push_back(RunCase("Mono16 1024^2", PixelFormat::kMono16, 1000, frames));
  rows.push_back(RunCase("Mono8 1024^2", PixelFormat::kMono8, 100, frames / 3));
  rows.push_back(RunCase("Mono16 1024^2", PixelFormat::kMono16, 100, frames / 3));
  rows.push_back(RunCase("Mono16 1024^2, no frame pool", PixelFormat::kMono16, 100, frames / 3, 0));
  std::printf(
      "\n| case | requested Hz | complete frames/s | MB/s | complete | incomplete | "
      "missing packets | CPU/fr ms | latency p50 ms | p95 ms | max ms | arrival p50 ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    std::printf("| %s | %.0f | %.1f | %.0f | %d | %d | %llu | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                row.name.c_str(),
                row.requested_hz,
                row.fps,
                row.mb_per_s,
                row.complete,
                row.incomplete,
                row.missing_packets,
                row.cpu_ms_per_frame,
                Percentile(row.latency_ms, 0.5),
                Percentile(row.latency_ms, 0.95),
                Percentile(row.latency_ms, 1.0),
                Percentile(row.arrival_ms, 0.5));
  }
  return 0;
}
