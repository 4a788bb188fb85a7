// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The operator console without a browser: the run's control, the monitor's numbers, and the
// HTTP server's answers (the page, the snapshot, the feed, images, control with and without the
// token, bad requests), and a mock-bench run paused, resumed and stopped through it.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/sample_layout.h"
#include "hil/client.h"
#include "hil/console.h"
#include "hil/net.h"
#include "hil/open_loop.h"
#include "hil/run_monitor.h"
#include "hil_test_scene.h"
#include "killed_run.h"

// After Eigen (through the headers above): httplib.h includes <resolv.h>, whose `_res` macro
// breaks Eigen's parameter names.
#include <httplib.h>

namespace celestim {
namespace {

using namespace std::chrono_literals;
using testing::ApproachJob;
using testing::TempDir;

TEST(RunControl, PauseHoldsTheRunUntilResumeAndStopReleasesIt) {
  RunControl control;
  EXPECT_TRUE(control.WaitWhilePaused());
  control.Pause();
  std::atomic<int> outcome{-1};
  std::thread waiter([&] { outcome = control.WaitWhilePaused() ? 1 : 0; });
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(outcome, -1) << "a paused run must wait";
  control.Resume();
  waiter.join();
  EXPECT_EQ(outcome, 1);

  control.Pause();
  std::thread stopped([&] { outcome = control.WaitWhilePaused() ? 1 : 0; });
  std::this_thread::sleep_for(50ms);
  control.Stop();
  stopped.join();
  EXPECT_EQ(outcome, 0);
  EXPECT_EQ(StateName(control.state()), "stopping");
  control.Resume();  // a stop is final
  EXPECT_FALSE(control.WaitWhilePaused());

  RunControl interrupted;
  std::atomic<bool> signal{true};
  EXPECT_FALSE(interrupted.WaitWhilePaused(&signal));
}

TEST(RunMonitor, LatencyBinsAreTenPerDecadeFromATenthOfAMillisecond) {
  EXPECT_EQ(LatencyBin(0.0), 0);
  EXPECT_EQ(LatencyBin(5e-5), 0);
  EXPECT_EQ(LatencyBin(1.01e-4), 0);
  EXPECT_EQ(LatencyBin(1.01e-3), 10);
  EXPECT_EQ(LatencyBin(0.0101), 20);
  EXPECT_EQ(LatencyBin(1.01), 40);
  EXPECT_EQ(LatencyBin(9.9), 49);
  EXPECT_EQ(LatencyBin(1e6), kLatencyBins - 1);
  EXPECT_EQ(LatencyBin(std::nan("")), 0);
}

TEST(RunMonitor, StageNumbersComeFromTheRunTiming) {
  RunMonitor::Options options;
  options.recent_frames = 100;
  RunMonitor monitor(options);
  RunTiming timing;
  monitor.BeginRun("hil run", {}, 500, 20);
  monitor.AttachTiming(&timing);
  // 300 render samples of 1..300 ms: the recent 100 are 201..300 ms.
  for (int i = 1; i <= 300; ++i) timing.Record("render", i * 1e-3);
  {
    std::lock_guard lock(timing.mutex());
    timing.counters().frames = 300;
    timing.counters().dropped = 2;
  }
  const nlohmann::json state = monitor.State();
  const nlohmann::json& render = state["stages"]["render"];
  EXPECT_EQ(render["count"], 300);
  // numpy.percentile(range(201, 301), [50, 99]) = 250.5, 299.01
  EXPECT_NEAR(render["p50_s"].get<double>(), 0.2505, 1e-12);
  EXPECT_NEAR(render["p99_s"].get<double>(), 0.29901, 1e-12);
  const std::vector<std::size_t> histogram = render["histogram"];
  EXPECT_EQ(std::accumulate(histogram.begin(), histogram.end(), std::size_t{0}), 300u);
  // 1 ms … 300 ms: bin 10 is [1, 1.259) ms (the 1 ms sample), bin 34 [251.19, 316.23) ms
  // (252 … 300 ms), bin 33 [199.53, 251.19) ms (200 … 251 ms).
  EXPECT_EQ(histogram[10], 1u);
  EXPECT_EQ(histogram[34], 49u);
  EXPECT_EQ(histogram[33], 52u);
  EXPECT_EQ(state["counters"]["frames"], 300);
  EXPECT_EQ(state["progress"]["total"], 500);
  EXPECT_EQ(state["progress"]["already_done"], 20);
  // Samples recorded later are read once, not twice.
  timing.Record("render", 0.5);
  EXPECT_EQ(monitor.State()["stages"]["render"]["count"], 301);
  monitor.EndRun("complete");
  EXPECT_EQ(monitor.State()["state"], "ended");
}

TEST(RunMonitor, ImagesAreCopiedOnlyWhenWatchedAndAtTheImageRate) {
  RunMonitor::Options options;
  options.image_rate_hz = 5;
  RunMonitor monitor(options);
  monitor.BeginRun("hil run", {}, 0, 0);
  FrameReport frame;
  frame.rendered = cv::Mat(8, 8, CV_8UC1, cv::Scalar(7));
  frame.grabbed = frame.rendered;
  for (int i = 0; i < 50; ++i) monitor.PublishFrame(frame);
  EXPECT_EQ(monitor.Images().version, 0u) << "nobody watches: no copies";
  monitor.SetWatched(true);
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 1s) {
    monitor.PublishFrame(frame);
    std::this_thread::sleep_for(1ms);
  }
  // 5 Hz for 1 s: 5 or 6 copies (the first at once), out of ~900 frames.
  EXPECT_GE(monitor.Images().version, 5u);
  EXPECT_LE(monitor.Images().version, 6u);
  frame.rendered.setTo(9);  // the copy is the monitor's own
  EXPECT_EQ(monitor.Images().rendered.at<std::uint8_t>(0, 0), 7);
  EXPECT_GT(monitor.State()["progress"]["published"].get<int>(), 500);
}

// ---- the HTTP server ------------------------------------------------------------------------

struct Console {
  explicit Console(ConsoleOptions options = {})
      : server(options, monitor), client("127.0.0.1", server.port()) {
    client.set_read_timeout(5, 0);
  }
  RunMonitor monitor;
  ConsoleServer server;
  httplib::Client client;

  httplib::Result Control(const std::string& action, const std::string& token) {
    httplib::Headers headers;
    if (!token.empty()) headers.emplace("X-Celestim-Token", token);
    return client.Post(
        "/api/control", headers, nlohmann::json{{"action", action}}.dump(), "application/json");
  }
};

TEST(ConsoleServer, ServesThePageTheSnapshotAndTheFeed) {
  Console c;
  c.monitor.BeginRun("hil run", {{"scenes", "approach.csv"}}, 10, 0);
  auto page = c.client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("celestim console"), std::string::npos);
  for (const char* file : {"/console.js", "/console.css"}) {
    auto res = c.client.Get(file);
    ASSERT_TRUE(res) << file;
    EXPECT_EQ(res->status, 200) << file;
    EXPECT_GT(res->body.size(), 1000u) << file;
  }
  auto state = c.client.Get("/api/state");
  ASSERT_TRUE(state);
  const nlohmann::json json = nlohmann::json::parse(state->body);
  EXPECT_EQ(json["kind"], "hil run");
  EXPECT_EQ(json["about"]["scenes"], "approach.csv");
  EXPECT_EQ(json["state"], "running");
  EXPECT_EQ(c.client.Get("/nothing")->status, 404);
  EXPECT_EQ(c.client.Get("/image/grabbed.png")->status, 404) << "no image yet";

  // The feed: the first event at once, as "data: {json}\n\n".
  std::string received;
  httplib::Client feed("127.0.0.1", c.server.port());
  feed.set_read_timeout(5, 0);
  feed.Get("/events", [&](const char* data, std::size_t length) {
    received.append(data, length);
    return received.find("\n\n") == std::string::npos;  // stop after one event
  });
  ASSERT_EQ(received.rfind("data: ", 0), 0u) << received;
  const nlohmann::json event = nlohmann::json::parse(received.substr(6, received.find("\n\n") - 6));
  EXPECT_EQ(event["kind"], "hil run");
  EXPECT_EQ(event["console"]["max_feeds"], 8);
}

TEST(ConsoleServer, ControlNeedsTheTokenAndBadRequestsChangeNothing) {
  Console c;
  const std::string token = c.server.token();
  EXPECT_EQ(token.size(), 32u);
  EXPECT_NE(c.server.ControlUrl().find("#token=" + token), std::string::npos);
  EXPECT_EQ(c.Control("pause", "")->status, 403);
  EXPECT_EQ(c.Control("pause", "0123456789abcdef0123456789abcdef")->status, 403);
  EXPECT_EQ(c.Control("stop", token.substr(0, 31))->status, 403);
  EXPECT_EQ(c.monitor.control().state(), RunControl::State::kRunning);
  EXPECT_EQ(c.Control("explode", token)->status, 400);
  EXPECT_EQ(
      c.client.Post("/api/control", {{"X-Celestim-Token", token}}, "{not json", "application/json")
          ->status,
      400);
  // Oversized, malformed and absurd requests: 4xx, the server goes on.
  EXPECT_EQ(c.client
                .Post("/api/control",
                      {{"X-Celestim-Token", token}},
                      std::string(100000, 'x'),
                      "application/json")
                ->status,
            413);
  EXPECT_EQ(testing::RawHttpStatus(c.server.port(), "NONSENSE\r\n\r\n") / 100, 4);
  EXPECT_EQ(testing::RawHttpStatus(c.server.port(),
                                   "GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n") /
                100,
            4);
  EXPECT_EQ(testing::RawHttpStatus(c.server.port(),
                                   "GET / HTTP/1.1\r\nX: " + std::string(20000, 'b') + "\r\n\r\n") /
                100,
            4);
  EXPECT_EQ(c.monitor.control().state(), RunControl::State::kRunning);
  EXPECT_EQ(c.client.Get("/api/state")->status, 200);

  EXPECT_EQ(c.Control("pause", token)->status, 200);
  EXPECT_EQ(c.monitor.control().state(), RunControl::State::kPaused);
  EXPECT_EQ(c.Control("resume", token)->status, 200);
  EXPECT_EQ(c.monitor.control().state(), RunControl::State::kRunning);
  EXPECT_EQ(c.Control("stop", token)->status, 200);
  EXPECT_TRUE(c.monitor.control().stop_requested());
}

TEST(ConsoleServer, ARemoteAddressNeedsAllowRemoteAndAWatcherTakesNoControl) {
  ConsoleOptions remote;
  remote.listen = {"0.0.0.0", 0};
  RunMonitor monitor;
  EXPECT_THROW(ConsoleServer(remote, monitor), InputError);

  ConsoleOptions read_only;
  read_only.read_only = true;
  Console c(read_only);
  EXPECT_EQ(c.Control("stop", c.server.token())->status, 409);
  EXPECT_FALSE(c.monitor.control().stop_requested());
}

TEST(ConsoleServer, FeedsAreBoundedAndSlowClientsCostNoQueue) {
  ConsoleOptions options;
  options.max_feeds = 2;
  options.state_rate_hz = 20;
  Console c(options);
  std::atomic<bool> done{false};
  std::atomic<int> events_fast{0};
  std::vector<std::thread> feeds;
  // Two feeds held open: one reading, one never reading (a client that went to sleep).
  feeds.emplace_back([&] {
    httplib::Client client("127.0.0.1", c.server.port());
    client.Get("/events", [&](const char*, std::size_t) {
      ++events_fast;
      return !done;
    });
  });
  Fd sleeper = ConnectTcp({"127.0.0.1", c.server.port()}, 2);
  const std::string request = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
  WriteAll(sleeper.get(), request.data(), request.size(), 2);
  std::this_thread::sleep_for(500ms);
  // A third feed is refused; the page and control still answer.
  httplib::Client third("127.0.0.1", c.server.port());
  auto refused = third.Get("/events");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(c.client.Get("/api/state")->status, 200);
  EXPECT_GT(events_fast.load(), 3);
  done = true;
  for (std::thread& t : feeds) t.join();
}

// The difference image: a render placed at a known offset in the grabbed image (homography a
// translation) gives no difference inside the placed field.
TEST(ConsoleServer, DifferenceImageCarriesTheRenderThroughTheTransform) {
  Console c;
  c.monitor.SetWatched(true);
  FrameReport frame;
  frame.rendered = cv::Mat(64, 64, CV_8UC1);
  for (int r = 0; r < 64; ++r) {
    for (int col = 0; col < 64; ++col)
      frame.rendered.at<std::uint8_t>(r, col) = static_cast<std::uint8_t>(3 * r + col);
  }
  frame.grabbed = cv::Mat(96, 96, CV_8UC1, cv::Scalar(0));
  frame.rendered.copyTo(frame.grabbed(cv::Rect(16, 8, 64, 64)));
  frame.transform = {{"type", "homography"},
                     {"image_from_rendered", {{1, 0, 16}, {0, 1, 8}, {0, 0, 1}}}};
  c.monitor.PublishFrame(frame);
  httplib::Result res = c.client.Get("/image/difference.png");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const cv::Mat difference =
      cv::imdecode(std::vector<std::uint8_t>(res->body.begin(), res->body.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(difference.size(), cv::Size(96, 96));
  // Black inside the placed field (no difference); outside it the grabbed image is black and
  // the render absent, so black too; the render's own gradient never shows.
  for (int r = 9; r < 71; ++r) {
    for (int col = 17; col < 79; ++col) {
      ASSERT_EQ(difference.at<cv::Vec3b>(r, col), cv::Vec3b(0, 0, 0)) << r << "," << col;
    }
  }
  // A grabbed image 1/8 of full scale brighter everywhere: half the red of full colour.
  frame.grabbed += cv::Scalar(32);
  std::this_thread::sleep_for(600ms);  // the monitor copies images at 2 Hz at most
  c.monitor.PublishFrame(frame);
  res = c.client.Get("/image/difference.png");
  ASSERT_TRUE(res);
  const cv::Mat brighter =
      cv::imdecode(std::vector<std::uint8_t>(res->body.begin(), res->body.end()), cv::IMREAD_COLOR);
  EXPECT_NEAR(brighter.at<cv::Vec3b>(40, 40)[2], 255 * 4 * 32 / 255.0, 1.0);  // red
  EXPECT_EQ(brighter.at<cv::Vec3b>(40, 40)[0], 0);                            // no blue
  auto grabbed = c.client.Get("/image/grabbed.png");
  ASSERT_TRUE(grabbed);
  const cv::Mat page = cv::imdecode(
      std::vector<std::uint8_t>(grabbed->body.begin(), grabbed->body.end()), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(page, frame.grabbed, cv::NORM_INF), 0.0);
}

// ---- a run under a monitor ------------------------------------------------------------------

std::size_t Samples(const std::filesystem::path& dataset) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dataset / "samples"))
    n += e.is_directory();
  return n;
}

TEST(OpenLoopMonitor, PausedRunWaitsAndAStopLeavesAResumableDataset) {
  TempDir dir("monitor");
  const RenderJob job = ApproachJob(96, 60);
  const nlohmann::json bench_json = {
      {"display",
       {{"type", "mock"},
        {"width_px", 128},
        {"height_px", 128},
        {"frame_markers", {{"corner", "top_left"}, {"cell_px", 3}}}}},
      {"camera", {{"type", "screen"}}}};
  const BenchConfig config = ParseBenchConfig(bench_json, (dir / "bench.json").string());

  // Reference: one uninterrupted run.
  {
    Bench bench = BuildBench(config, job);
    OpenLoopOptions options;
    options.output_dir = (dir / "whole").string();
    options.progress = false;
    ASSERT_EQ(RunOpenLoop(bench, job, options).written, 60u);
  }
  Bench bench = BuildBench(config, job);
  RunMonitor monitor;
  monitor.control().Pause();
  OpenLoopOptions options;
  options.output_dir = (dir / "stopped").string();
  options.progress = false;
  options.monitor = &monitor;
  OpenLoopResult result;
  std::thread run([&] { result = RunOpenLoop(bench, job, options); });
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(monitor.State()["state"], "paused");
  EXPECT_EQ(monitor.State()["counters"]["frames"], 0) << "paused before the first frame";
  monitor.control().Resume();
  while (monitor.State()["counters"]["frames"].get<int>() < 10) std::this_thread::sleep_for(1ms);
  monitor.control().Stop();
  run.join();
  EXPECT_TRUE(result.interrupted);
  EXPECT_GE(result.written, 10u);
  EXPECT_LT(result.written, 60u);
  EXPECT_EQ(Samples(dir / "stopped"), result.written);
  EXPECT_TRUE(std::filesystem::is_empty(dir / "stopped" / ".partial"));
  const nlohmann::json timing = ParseJsonFile((dir / "stopped" / "timing.json").string());
  EXPECT_EQ(timing["interrupted"], true);
  const nlohmann::json state = monitor.State();
  EXPECT_EQ(state["state"], "ended");
  EXPECT_EQ(state["outcome"], "stopped, resumable");
  EXPECT_GT(state["stages"]["render"]["count"].get<int>(), 0);
  EXPECT_GT(state["stages"]["present"]["count"].get<int>(), 0);

  // Resumed without a monitor: the same samples as the uninterrupted run.
  Bench again = BuildBench(config, job);
  OpenLoopOptions resume;
  resume.output_dir = options.output_dir;
  resume.progress = false;
  const OpenLoopResult rest = RunOpenLoop(again, job, resume);
  EXPECT_EQ(rest.skipped, result.written);
  EXPECT_EQ(rest.written + rest.skipped, 60u);
  for (std::size_t i = 0; i < 60; ++i) {
    const std::string name = SampleName(i);
    const cv::Mat a = ReadImage((dir / "stopped" / "samples" / name / "image.png").string());
    const cv::Mat b = ReadImage((dir / "whole" / "samples" / name / "image.png").string());
    ASSERT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << name;
    EXPECT_EQ(ParseJsonFile((dir / "stopped" / "samples" / name / "l1.json").string()),
              ParseJsonFile((dir / "whole" / "samples" / name / "l1.json").string()));
  }
}

// ---- the command line -----------------------------------------------------------------------

// A noise-only bench with the test sphere (no display), for the command-line runs below.
RenderJob WriteSphereBench(const TempDir& dir, std::size_t poses) {
  RenderJob job = ApproachJob(64, poses);
  testing::WriteSceneFiles(job, dir.path());
  std::ofstream(dir / "bench.json")
      << nlohmann::json{{"scene", {{"scene", "scene.json"}, {"bodies", {"body.json"}}}}}.dump(2);
  return job;
}

TEST(ConsoleCli, ANonLoopbackConsoleIsRefusedBeforeAnythingIsWritten) {
  TempDir dir("console-remote");
  WriteSphereBench(dir, 3);
  const int status = testing::Wait(testing::Spawn(
      testing::HilRunCommand(dir.path(), dir / "dataset", {"--console", "0.0.0.0:0"})));
  EXPECT_EQ(status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "dataset"));
}

TEST(ConsoleCli, HilServeShowsEveryRequestAndStopsFromTheConsole) {
  TempDir dir("console-serve");
  const RenderJob job = WriteSphereBench(dir, 3);
  const pid_t serve = testing::Spawn({CELESTIM_BINARY,
                                      "-q",
                                      "hil",
                                      "serve",
                                      "--bench",
                                      (dir / "bench.json").string(),
                                      "--listen",
                                      "127.0.0.1:0",
                                      "--port-file",
                                      (dir / "serve.port").string(),
                                      "--console",
                                      "127.0.0.1:0",
                                      "--console-port-file",
                                      (dir / "console.port").string()});
  testing::KillOnExit guard{serve};
  const auto [console_port, token] = testing::ReadPortFile(dir / "console.port");
  const int serve_port = testing::ReadPortFile(dir / "serve.port").first;
  ASSERT_GT(console_port, 0);
  ASSERT_GT(serve_port, 0);
  {
    HilClient client({"127.0.0.1", serve_port});
    for (const GeometrySample& sample : job.geometry.samples) {
      ASSERT_EQ(client.Render(sample).status, ReplyStatus::kOk);
    }
  }
  httplib::Client console("127.0.0.1", console_port);
  const nlohmann::json state = nlohmann::json::parse(console.Get("/api/state")->body);
  ASSERT_TRUE(state["stages"].contains("render")) << state.dump(1);
  EXPECT_EQ(state["kind"], "hil serve");
  EXPECT_EQ(state["counters"]["frames"], 3);
  EXPECT_EQ(state["stages"]["render"]["count"], 3);
  EXPECT_EQ(state["last_frame"]["frame_id"], 2);
  EXPECT_EQ(console.Post("/api/control", R"({"action": "stop"})", "application/json")->status, 403);
  const auto stopped_at = std::chrono::steady_clock::now();
  ASSERT_EQ(console
                .Post("/api/control",
                      {{"X-Celestim-Token", token}},
                      R"({"action": "stop"})",
                      "application/json")
                ->status,
            200);
  EXPECT_EQ(testing::Wait(serve), 0);
  guard.pid = 0;
  EXPECT_LT(std::chrono::steady_clock::now() - stopped_at, 2s);
}

// `celestim console --dataset`: a run in another process, watched read-only from its folder.
TEST(ConsoleCli, AWatcherFollowsADatasetFolderAndTakesNoControl) {
  TempDir dir("console-watch");
  WriteSphereBench(dir, 12);
  ASSERT_EQ(testing::Wait(testing::Spawn(testing::HilRunCommand(dir.path(), dir / "dataset"))), 0);
  const pid_t watcher = testing::Spawn({CELESTIM_BINARY,
                                        "-q",
                                        "console",
                                        "--dataset",
                                        (dir / "dataset").string(),
                                        "--listen",
                                        "127.0.0.1:0",
                                        "--port-file",
                                        (dir / "console.port").string(),
                                        "--poll",
                                        "0.05"});
  testing::KillOnExit guard{watcher};
  const int port = testing::ReadPortFile(dir / "console.port").first;
  ASSERT_GT(port, 0);
  httplib::Client console("127.0.0.1", port);
  nlohmann::json state;
  for (int i = 0; i < 200; ++i) {
    const httplib::Result res = console.Get("/api/state");
    ASSERT_TRUE(res) << "console on port " << port << ": " << httplib::to_string(res.error());
    state = nlohmann::json::parse(res->body);
    if (state["state"] == "ended") break;
    std::this_thread::sleep_for(25ms);
  }
  EXPECT_EQ(state["state"], "ended") << state.dump(1);
  EXPECT_EQ(state["kind"], "hil run (watched)");
  EXPECT_EQ(state["progress"]["total"], 12);
  EXPECT_EQ(state["counters"]["frames"], 12);
  EXPECT_EQ(state["stages"]["render"]["count"], 12);
  EXPECT_EQ(state["outcome"], "ended");
  EXPECT_EQ(console.Post("/api/control", R"({"action": "stop"})", "application/json")->status, 403);
  kill(watcher, SIGTERM);
  EXPECT_EQ(testing::Wait(watcher), 0);
  guard.pid = 0;
}

}  // namespace
}  // namespace celestim
