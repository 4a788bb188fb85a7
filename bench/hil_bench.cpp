// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// End-to-end rate and per-stage latency (p50 / p99) of open-loop HIL runs at 1024², printed as
// a table and written as JSON:
//   noise-only  render → noise chain → save
//   mock        render → pre-warp → mock display (TinyV3RSE 1440² screen) → synthetic optics →
//               mock camera (1024², 12 bit, noise) → marker check → photometric correction → save,
//               calibrated first by calibration/ (the calibration time is printed too)
//   mock 512²   the same with a 512² camera (36 µm pixels, the same field) and a 1020² screen
//   fake-gige   the mock bench's optics on real protocols: render → pre-warp → GLFW display (a
//               1440² window under Xvfb, read back from the X screen) → fake GigE Vision camera
//               serving the synthetic optics' view of it (1024² Mono16) → Aravis over loopback →
//               marker check → photometric correction → save, calibrated first through those
//               devices; only with a DISPLAY and as root (it enters a private network namespace)
// for a smooth 500 m sphere and for the embedded 200 000-face procedural asteroid; then the cost
// of each step of the mock bench alone (wall and CPU time, one thread unless said): where the
// time of a frame goes; then the operator console's cost: the mock bench on the sphere in
// interleaved pairs of runs without and with the console and five clients that each read the
// live feed and fetch every new image, as the page does (rates, their ratio, the process's peak
// memory).
//   celestim_hil_bench [frames=60] [output.json] [only]
// where `only` (e.g. "mock, sphere" or "mock"; "console" for the console rows alone) runs only the
// rows whose name starts with it: for profiling one bench.

#include <arpa/inet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "calibration/calibration_file.h"
#include "calibration/geometric.h"
#include "calibration/photometric.h"
#include "core/default_scene.h"
#include "core/frames.h"
#include "core/render_job.h"
#include "hil/console.h"
#include "hil/open_loop.h"
#include "mocks/mock_camera.h"
#include "mocks/synthetic_optics.h"
#include "noise/sensor_model.h"
#include "tests/hil/hil_test_scene.h"

// After Eigen (through the headers above): httplib.h includes <resolv.h>, whose `_res` macro
// breaks Eigen's parameter names.
#include <httplib.h>
#include <sys/resource.h>

#include <atomic>
#include <thread>

namespace celestim {
namespace {
namespace fs = std::filesystem;

// The bench's optics for a `camera_px`² camera (1024: the TinyV3RSE layout); smaller cameras keep
// the field of view (larger pixels) and a screen of the same size in millimetres.
nlohmann::json TinyV3rseOptics(int camera_px = 1024) {
  const double scale = 1024.0 / camera_px;
  const int screen_px = 1440 * camera_px / 1024;
  return {
      {"screen",
       {{"width_px", screen_px}, {"height_px", screen_px}, {"pixel_pitch_um", 44.1 * scale}}},
      {"collimator",
       {{"focal_length_mm", 180},
        {"k1", 0.004},
        {"defocus_sigma_px", 0.4},
        {"vignetting_cos_power", 4}}},
      {"misalignment", {{"tilt_x_deg", 0.2}, {"tilt_y_deg", -0.15}, {"roll_deg", 0.4}}},
      {"camera",
       {{"width_px", camera_px},
        {"height_px", camera_px},
        {"pixel_size_um", 18 * scale},
        {"focal_length_mm", 50.7},
        {"distortion", {{"k1", -0.06}, {"k2", 0.01}}}}},
      {"sensor",
       {{"exposure_s", 2e-3}, {"gain_dn_per_e", 0.25}, {"bit_depth", 12}, {"dark_offset_dn", 40}}}};
}

// Calibrates the devices of `config` (geometry, then photometry) into its calibration folder, as
// `celestim calibrate --bench` does. Returns the seconds it took.
double Calibrate(const BenchConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  OpenedBench opened = OpenBenchDevices(config);
  Display& display = *opened.display;
  Camera& camera = *opened.camera;
  camera.Start();
  GeometricOptions geometric;
  geometric.collimator_focal_length_mm = opened.optics->collimator.focal_length_mm;
  geometric.screen_pitch_um = opened.optics->screen.pixel_pitch_um;
  geometric.progress = false;
  Calibration calibration;
  calibration.devices = {display.Describe(),
                         display.size(),
                         display.bit_depth(),
                         camera.info().id,
                         camera.applied().roi.size()};
  calibration.geometric =
      CalibrateGeometry(display, camera, geometric, [&](int, const ViewAttitude& a) {
        opened.set_mount({a.pitch_rad, a.yaw_rad, 0});
      });
  opened.set_mount({});
  PhotometricOptions photometric;
  photometric.progress = false;
  calibration.photometric = CalibratePhotometry(display, camera, photometric);
  SaveCalibration(*config.calibration_folder, calibration);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// An approach: 9 km → 4.5 km towards the body at the origin.
GeometryDesc Approach(std::size_t frames, double start_m, double end_m) {
  GeometryDesc geometry;
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = frames > 1 ? static_cast<double>(i) / static_cast<double>(frames - 1) : 0.0;
    GeometrySample s;
    s.camera.position_m = {-(start_m + (end_m - start_m) * t), 100.0 * std::sin(t), 50.0};
    s.camera.orientation =
        LookAt(s.camera.position_m, Eigen::Vector3d(0, 50, -30), Eigen::Vector3d::UnitZ());
    s.bodies.emplace_back();
    s.sun.direction = Eigen::Vector3d(-0.6, 0.7, 0.3).normalized();
    geometry.samples.push_back(s);
  }
  return geometry;
}

// The camera of a `size_px`² bench (TinyV3rseOptics).
CameraModel BenchCamera(int size_px) {
  return CameraModel::FromFocalLength(size_px, size_px, 50.7e-3, 18e-6 * 1024.0 / size_px);
}

RenderJob SphereJob(std::size_t frames, int size_px = 1024) {
  RenderJob job = testing::SphereJob(BenchCamera(size_px), 40);
  job.geometry = Approach(frames, 9000, 4500);
  return job;
}

RenderJob AsteroidJob(std::size_t frames, int size_px = 1024) {
  RenderJob job = MakeDemoJob();  // 1 km procedural asteroid, 200 000 faces
  job.scene.camera = BenchCamera(size_px);
  job.scene.image.bit_depth = 8;
  job.scene.outputs.labels = {"l1"};
  job.geometry = Approach(frames, 9000, 4500);
  return job;
}

// The fake GigE Vision camera needs an address nobody else uses: a private network namespace
// with only its own loopback (as the tests do). "" when entered, else why not.
std::string EnterPrivateNetwork() {
  if (::unshare(CLONE_NEWNET) != 0) return "unshare(CLONE_NEWNET) failed (needs root)";
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ifreq request{};
  std::snprintf(request.ifr_name, sizeof(request.ifr_name), "lo");
  bool up = fd >= 0 && ::ioctl(fd, SIOCGIFFLAGS, &request) == 0;
  request.ifr_flags = static_cast<short>(request.ifr_flags | IFF_UP);
  up = up && ::ioctl(fd, SIOCSIFFLAGS, &request) == 0;
  if (fd >= 0) ::close(fd);
  return up ? "" : "cannot bring the private loopback up";
}

// Adds 127.0.0.`last_byte` to the private loopback (an alias, as ifconfig lo:N does).
bool AddLoopbackAddress(int last_byte) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq request{};
  std::snprintf(request.ifr_name, sizeof(request.ifr_name), "lo:%d", last_byte);
  auto* address = reinterpret_cast<sockaddr_in*>(&request.ifr_addr);
  address->sin_family = AF_INET;
  address->sin_addr.s_addr = htonl((127u << 24) | static_cast<unsigned>(last_byte));
  bool ok = ::ioctl(fd, SIOCSIFADDR, &request) == 0;
  auto* mask = reinterpret_cast<sockaddr_in*>(&request.ifr_netmask);
  mask->sin_family = AF_INET;
  mask->sin_addr.s_addr = 0xffffffffu;
  ok = ok && ::ioctl(fd, SIOCSIFNETMASK, &request) == 0;
  ::close(fd);
  return ok;
}

double ProcessCpuS() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Mean wall and CPU milliseconds of `step` over `repeats` runs (CPU: the whole process, so that
// a multi-threaded step counts every core it uses).
template <typename Step>
void ProfileStep(const std::string& name, int repeats, nlohmann::json& out, Step&& step) {
  step();  // warm-up: lazily built maps and allocations
  const double cpu0 = ProcessCpuS();
  const auto wall0 = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) step();
  const double wall_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() /
      repeats;
  const double cpu_ms = 1e3 * (ProcessCpuS() - cpu0) / repeats;
  std::printf("%-58s %9.1f %9.1f\n", name.c_str(), wall_ms, cpu_ms);
  out[name] = {{"wall_ms", wall_ms}, {"cpu_ms", cpu_ms}};
}

// Where the time of a mock-bench frame at 1024² goes, step by step.
nlohmann::json ProfileMockBench(const SyntheticOpticsOptions& optics, const RenderJob& job) {
  std::printf(
      "\n%-58s %9s %9s\n", "step (mock bench, 1024² camera, 1440² screen)", "wall ms", "CPU ms");
  nlohmann::json out = nlohmann::json::object();
  const int repeats = 5;
  auto render = MakeJobRenderStage(job, 0);
  RenderedImage rendered;
  ProfileStep("render 1024², labels on (every core)", repeats, out, [&] {
    rendered = render->Render(job.geometry.samples[0], 0, 8, true);
  });
  ProfileStep("render 1024², labels off (every core)", repeats, out, [&] {
    render->Render(job.geometry.samples[0], 0, 8, false);
  });
  MockDisplay display(optics.screen);
  cv::Mat screen(optics.screen.height_px, optics.screen.width_px, CV_8UC1, cv::Scalar(0));
  rendered.image.copyTo(screen(cv::Rect(208, 208, 1024, 1024)));
  ProfileStep("MockDisplay::Show 1440² (codes → radiance screen)", repeats, out, [&] {
    display.Show(screen, 1);
  });
  const SyntheticOptics synthetic(optics);
  cv::Mat photons;
  ProfileStep("SyntheticOptics::Photons (filter + bilinear, 1440² → 1024²)", repeats, out, [&] {
    photons = synthetic.Photons(display.radiance(), optics.screen.oversampling, 2e-3);
  });
  SensorFixedPatterns patterns;
  for (const bool noise : {true, false}) {
    ProfileStep(std::string("SensorFrame 1024², 12 bit, noise ") + (noise ? "on" : "off"),
                repeats,
                out,
                [&] { SensorFrame(photons, optics.sensor, noise, patterns, 7); });
  }
  MockCamera camera(display, optics);
  camera.Start();
  ProfileStep(
      "MockCamera::Grab (free run: Photons + SensorFrame)", repeats, out, [&] { camera.Grab(1); });
  for (const int level : {1, 3, 6}) {
    std::vector<std::uint8_t> png;
    ProfileStep("PNG encode 1024² 8 bit, compression " + std::to_string(level), repeats, out, [&] {
      cv::imencode(".png", rendered.image, png, {cv::IMWRITE_PNG_COMPRESSION, level});
    });
  }
  return out;
}

void PrintRow(const std::string& name, const nlohmann::json& timing, double cpu_ms_per_frame) {
  std::printf("%-26s %6.2f Hz %6.0f",
              name.c_str(),
              timing["end_to_end_hz"].get<double>(),
              cpu_ms_per_frame);
  for (const char* stage : {"render", "warp", "present", "grab", "verify", "save", "end_to_end"}) {
    if (timing["stages"].contains(stage)) {
      const auto& s = timing["stages"][stage];
      std::printf(" | %6.1f %6.1f", 1e3 * s["p50_s"].get<double>(), 1e3 * s["p99_s"].get<double>());
    } else {
      std::printf(" |      -      -");
    }
  }
  std::printf(" | %zu/%zu/%zu\n",
              timing["dropped"].get<std::size_t>(),
              timing["mismatched"].get<std::size_t>(),
              timing["unreadable"].get<std::size_t>());
}

// A console client as the page is one: the live feed, and the four images whenever their version
// changes. Counts what it received.
struct PageClient {
  std::atomic<std::size_t> events{0}, images{0}, image_bytes{0};
  std::thread thread;
  PageClient(int port, const std::atomic<bool>& done) {
    thread = std::thread([this, port, &done] {
      httplib::Client feed("127.0.0.1", port), fetch("127.0.0.1", port);
      std::string buffer;
      std::uint64_t shown_version = 0;
      feed.Get("/events", [&](const char* data, std::size_t length) {
        buffer.append(data, length);
        std::size_t end;
        while ((end = buffer.find("\n\n")) != std::string::npos) {
          const nlohmann::json state = nlohmann::json::parse(buffer.substr(6, end - 6));
          buffer.erase(0, end + 2);
          ++events;
          const std::uint64_t version = state["image_version"];
          if (version != shown_version) {
            shown_version = version;
            for (const char* name : {"rendered", "shown", "grabbed", "difference"}) {
              if (auto res = fetch.Get(std::string("/image/") + name +
                                       ".png?v=" + std::to_string(version))) {
                ++images;
                image_bytes += res->body.size();
              }
            }
          }
        }
        return !done.load();
      });
    });
  }
};

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// The open-loop rate of the mock bench without and with the console (and `clients` page clients),
// in interleaved pairs.
nlohmann::json ConsoleCost(
    const BenchConfig& mock, const fs::path& dir, std::size_t frames, int pairs, int clients) {
  const RenderJob job = SphereJob(frames);
  std::vector<double> without_hz, with_hz;
  double cpu_ms[2] = {0, 0};  // process CPU per frame, mean over the runs
  std::size_t events = 0, images = 0, image_bytes = 0;
  std::printf(
      "\noperator console on the mock bench, sphere: %zu frames per run, %d interleaved pairs, "
      "%d page clients\n",
      frames,
      pairs,
      clients);
  std::printf("%-6s %14s %24s\n", "pair", "without (Hz)", "console + clients (Hz)");
  const double rss_before_mb = PeakRssMb();
  for (int pair = 0; pair < pairs; ++pair) {
    double rates[2] = {0, 0};
    // Alternate which runs first, so that a drift of the machine falls on both.
    for (int k = 0; k < 2; ++k) {
      const bool console_run = (k == 0) == (pair % 2 == 1);
      Bench bench = BuildBench(mock, job);
      OpenLoopOptions options;
      options.output_dir =
          (dir / ("console-" + std::to_string(pair) + "-" + std::to_string(console_run))).string();
      options.progress = false;
      RunMonitor monitor;
      std::unique_ptr<ConsoleServer> console;
      std::atomic<bool> done{false};
      std::vector<std::unique_ptr<PageClient>> page_clients;
      if (console_run) {
        console = std::make_unique<ConsoleServer>(ConsoleOptions{}, monitor);
        options.monitor = &monitor;
        for (int c = 0; c < clients; ++c)
          page_clients.push_back(std::make_unique<PageClient>(console->port(), done));
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // connected before the run
      }
      const double cpu0_s = ProcessCpuS();
      const OpenLoopResult result = RunOpenLoop(bench, job, options);
      cpu_ms[console_run ? 1 : 0] +=
          1e3 * (ProcessCpuS() - cpu0_s) / static_cast<double>(frames * pairs);
      done = true;
      for (auto& c : page_clients) {
        c->thread.join();
        events += c->events;
        images += c->images;
        image_bytes += c->image_bytes;
      }
      console.reset();
      rates[console_run ? 1 : 0] = result.timing["end_to_end_hz"].get<double>();
      fs::remove_all(options.output_dir);
    }
    without_hz.push_back(rates[0]);
    with_hz.push_back(rates[1]);
    std::printf("%-6d %14.2f %24.2f\n", pair, rates[0], rates[1]);
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const double ratio = median(with_hz) / median(without_hz);
  std::printf("%-6s %14.2f %24.2f   ratio %.3f (criterion ≥ 0.97)\n",
              "median",
              median(without_hz),
              median(with_hz),
              ratio);
  std::printf("process CPU per frame: %.1f ms without, %.1f ms with the console and its clients\n",
              cpu_ms[0],
              cpu_ms[1]);
  std::printf(
      "clients received %zu feed events and %zu images (%.1f MB) in all; peak RSS %.0f MB "
      "(%.0f MB before these runs)\n",
      events,
      images,
      image_bytes / 1e6,
      PeakRssMb(),
      rss_before_mb);
  return {{"frames", frames},
          {"pairs", pairs},
          {"clients", clients},
          {"without_hz", without_hz},
          {"with_console_hz", with_hz},
          {"ratio_of_medians", ratio},
          {"cpu_ms_per_frame_without", cpu_ms[0]},
          {"cpu_ms_per_frame_with", cpu_ms[1]},
          {"feed_events", events},
          {"images_served", images},
          {"peak_rss_mb", PeakRssMb()}};
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  using namespace celestim;
  const std::size_t frames = argc > 1 ? std::stoul(argv[1]) : 60;
  const std::string json_out = argc > 2 ? argv[2] : "";
  const std::string only = argc > 3 ? argv[3] : "";
  // Before any thread starts: a namespace entered later would hold only the calling thread.
  std::string fake_gige_problem = std::getenv("DISPLAY") ? EnterPrivateNetwork() : "no DISPLAY";
  const fs::path dir =
      fs::temp_directory_path() / ("celestim-hil-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "optics.json") << TinyV3rseOptics().dump(2);
  std::ofstream(dir / "optics-512.json") << TinyV3rseOptics(512).dump(2);
  const nlohmann::json markers = {{"corner", "top_left"}, {"cell_px", 6}, {"margin_px", 40}};
  BenchConfig noise_only;
  noise_only.noise =
      ReadNoiseConfig({{"gaussian_blur", {{"sigma_px", 0.8}}},
                       {"generic_noise", {{"type", "gaussian"}, {"variance", 1e-4}}}},
                      "bench noise");
  const BenchConfig mock =
      ParseBenchConfig({{"display", {{"type", "mock"}, {"frame_markers", markers}}},
                        {"camera", {{"type", "mock"}, {"optics", "optics.json"}}},
                        {"calibration", "calibration"}},
                       (dir / "bench.json").string());
  // The same bench with a 512² camera (and a 1020² screen; marker cells of 8 screen pixels, 4 of
  // the camera's).
  const nlohmann::json markers_512 = {{"corner", "top_left"}, {"cell_px", 8}, {"margin_px", 40}};
  const BenchConfig mock_512 =
      ParseBenchConfig({{"display", {{"type", "mock"}, {"frame_markers", markers_512}}},
                        {"camera", {{"type", "mock"}, {"optics", "optics-512.json"}}},
                        {"calibration", "calibration-512"}},
                       (dir / "bench.json").string());
  BenchConfig fake_gige;
  if (fake_gige_problem.empty() && !AddLoopbackAddress(11)) {
    fake_gige_problem = "cannot add 127.0.0.11 to the private loopback";
  }
  if (fake_gige_problem.empty()) {
    fake_gige = ParseBenchConfig({{"display",
                                   {{"type", "glfw"},
                                    {"fullscreen", false},
                                    {"window_size_px", {1440, 1440}},
                                    {"frame_markers", markers}}},
                                  {"camera",
                                   {{"type", "fake-gige"},
                                    {"optics", "optics.json"},
                                    {"address", "127.0.0.11"},
                                    {"exposure_s", 2e-3},
                                    {"pixel_format", "Mono16"}}},
                                  {"calibration", "calibration-fake-gige"}},
                                 (dir / "bench.json").string());
  }
  const bool want_mock =
      std::string("mock").rfind(only, 0) == 0 || only.rfind("mock", 0) == 0 || only == "console";
  const bool want_fake =
      std::string("fake-gige").rfind(only, 0) == 0 || only.rfind("fake-gige", 0) == 0;
  nlohmann::json calibration_s = nlohmann::json::object();
  if (want_mock) {
    calibration_s["mock"] = Calibrate(mock);
    std::printf("calibration of the 1440² → 1024² mock bench: %.1f s\n",
                calibration_s["mock"].get<double>());
    calibration_s["mock 512²"] = Calibrate(mock_512);
    std::printf("calibration of the 720² → 512² mock bench: %.1f s\n",
                calibration_s["mock 512²"].get<double>());
  }
  if (want_fake && fake_gige_problem.empty()) {
    calibration_s["fake-gige"] = Calibrate(fake_gige);
    std::printf("calibration of the same bench through Xvfb and the fake GigE camera: %.1f s\n",
                calibration_s["fake-gige"].get<double>());
  }
  std::printf("\n");

  nlohmann::json results = nlohmann::json::object();
  std::printf("%-26s %9s %6s | %-13s | %-13s | %-13s | %-13s | %-13s | %-13s | %-13s | %s\n",
              "bench, scene",
              "rate",
              "CPU/fr",
              "render p50/99",
              "warp p50/99",
              "present",
              "grab",
              "verify",
              "save",
              "end to end",
              "drop/mism/unread");
  std::printf("%-26s %9s %6s | (ms; CPU/fr: process CPU ms per frame, every thread)\n", "", "", "");
  for (const auto& [scene_name, make_job] :
       std::vector<std::pair<std::string, RenderJob (*)(std::size_t, int)>>{
           {"sphere", SphereJob}, {"asteroid 200k", AsteroidJob}}) {
    for (const auto& [bench_name, config] :
         std::vector<std::pair<std::string, const BenchConfig*>>{{"noise-only", &noise_only},
                                                                 {"mock", &mock},
                                                                 {"mock 512²", &mock_512},
                                                                 {"fake-gige", &fake_gige}}) {
      if (config == &fake_gige && !fake_gige_problem.empty()) continue;
      if ((bench_name + ", " + scene_name).rfind(only, 0) != 0) continue;
      const RenderJob job = make_job(frames, config == &mock_512 ? 512 : 1024);
      const BenchConfig& run_config = *config;
      Bench bench = BuildBench(run_config, job);
      OpenLoopOptions options;
      options.output_dir = (dir / (bench_name + "-" + scene_name)).string();
      options.progress = false;
      const double cpu0_s = ProcessCpuS();
      const OpenLoopResult result = RunOpenLoop(bench, job, options);
      const double cpu_ms_per_frame =
          1e3 * (ProcessCpuS() - cpu0_s) / static_cast<double>(std::max<std::size_t>(frames, 1));
      PrintRow(bench_name + ", " + scene_name, result.timing, cpu_ms_per_frame);
      results[bench_name + ", " + scene_name] = result.timing;
      results[bench_name + ", " + scene_name]["cpu_ms_per_frame"] = cpu_ms_per_frame;
    }
  }
  if (!fake_gige_problem.empty()) {
    std::printf("fake-gige bench skipped: %s\n", fake_gige_problem.c_str());
  }
  results["steps"] =
      ProfileMockBench(LoadSyntheticOptics((dir / "optics.json").string()), SphereJob(1));
  if (want_mock) {
    results["console"] = ConsoleCost(mock, dir, frames, 5, 5);
  }
  results["calibration_s"] = calibration_s;
  results["frames"] = frames;
  if (!json_out.empty()) std::ofstream(json_out) << results.dump(2) << "\n";
  fs::remove_all(dir);
  return 0;
}
