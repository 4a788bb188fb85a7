// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The operator console in a real browser: headless Chromium (Debian chromium + chromium-driver,
// driven over WebDriver) opens the console of a `celestim hil run` on the mock bench, watches
// frames arrive, pauses, resumes and stops the run from the page's buttons. The dataset after
// the stop, completed by running the same command again, equals that of a run killed with
// SIGKILL and restarted. Screenshots go to console_screenshots/ in the test's working folder.
//
// The whole program runs in a private network namespace holding only loopback
// (tests/camera_drivers/private_network.h), so the browser cannot send a packet to any other
// host. Skips without chromium or the namespace, unless CELESTIM_REQUIRE_BROWSER is set.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/sample_layout.h"
#include "hil_test_scene.h"
#include "killed_run.h"
#include "tests/camera_drivers/private_network.h"
#include "tests/support/require.h"

// After Eigen (through the headers above): httplib.h includes <resolv.h>, whose `_res` macro
// breaks Eigen's parameter names.
#include <httplib.h>

namespace celestim {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Spawn;
using testing::TempDir;
using testing::Wait;

constexpr const char* kChromium = "/usr/bin/chromium";
constexpr const char* kChromeDriver = "/usr/bin/chromedriver";
constexpr int kDriverPort = 9515;
constexpr std::size_t kPoses = 300;
constexpr int kRenderPx = 448;  // frames of ~50 ms on 2 cores: a run of 15 s to watch
constexpr int kScreenPx = 480;

std::string DecodeBase64(const std::string& text) {
  std::string out;
  int bits = 0, value = 0;
  for (char c : text) {
    int v;
    if (c >= 'A' && c <= 'Z')
      v = c - 'A';
    else if (c >= 'a' && c <= 'z')
      v = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      v = c - '0' + 52;
    else if (c == '+')
      v = 62;
    else if (c == '/')
      v = 63;
    else
      continue;
    value = (value << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xff));
    }
  }
  return out;
}

// The few WebDriver commands the test needs (W3C WebDriver over HTTP to chromedriver).
class Browser {
 public:
  Browser() : driver_("127.0.0.1", kDriverPort) {
    driver_.set_read_timeout(60, 0);
    const nlohmann::json capabilities = {{"capabilities",
                                          {{"alwaysMatch",
                                            {{"goog:chromeOptions",
                                              {{"binary", kChromium},
                                               {"args",
                                                {"--headless=new",
                                                 "--no-sandbox",
                                                 "--disable-gpu",
                                                 "--disable-dev-shm-usage",
                                                 "--window-size=1500,1100",
                                                 "--no-first-run",
                                                 "--disable-background-networking",
                                                 // DevTools over a pipe, not a TCP port that
                                                 // chromedriver reaches as "localhost": a
                                                 // machine without /etc/hosts cannot resolve it.
                                                 "--remote-debugging-pipe"}}}}}}}}};
    const nlohmann::json reply = Call("POST", "/session", capabilities);
    session_ = reply["value"]["sessionId"];
  }
  ~Browser() {
    if (!session_.empty()) driver_.Delete("/session/" + session_);
  }

  void Open(const std::string& url) { Call("POST", Path("/url"), {{"url", url}}); }
  nlohmann::json Script(const std::string& body) {
    return Call("POST",
                Path("/execute/sync"),
                {{"script", body}, {"args", nlohmann::json::array()}})["value"];
  }
  void Click(const std::string& css) {
    const nlohmann::json found =
        Call("POST", Path("/element"), {{"using", "css selector"}, {"value", css}})["value"];
    const std::string element = found.begin().value();
    Call("POST", Path("/element/" + element + "/click"), nlohmann::json::object());
  }
  void AcceptAlert() { Call("POST", Path("/alert/accept"), nlohmann::json::object()); }
  void Screenshot(const fs::path& png) {
    const std::string bytes = DecodeBase64(Call("GET", Path("/screenshot"), nullptr)["value"]);
    fs::create_directories(png.parent_path());
    std::ofstream(png, std::ios::binary) << bytes;
  }
  // Polls `expression` (JavaScript returning a boolean) until it holds or `timeout` passes.
  bool WaitFor(const std::string& expression, std::chrono::duration<double> timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (Script("return Boolean(" + expression + ");") == true) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

 private:
  std::string Path(const std::string& command) const { return "/session/" + session_ + command; }
  nlohmann::json Call(const std::string& method,
                      const std::string& path,
                      const nlohmann::json& body) {
    httplib::Result res =
        method == "GET" ? driver_.Get(path) : driver_.Post(path, body.dump(), "application/json");
    if (!res) throw std::runtime_error("chromedriver: no answer to " + method + " " + path);
    nlohmann::json reply = nlohmann::json::parse(res->body);
    if (res->status != 200) throw std::runtime_error("chromedriver: " + path + ": " + res->body);
    return reply;
  }
  httplib::Client driver_;
  std::string session_;
};

// The state the page has shown last (window.celestimConsole.lastState), from JavaScript.
constexpr const char* kDone = "window.celestimConsole.lastState.progress.done";

nlohmann::json BenchJson() {
  return {{"display",
           {{"type", "mock"},
            {"width_px", kScreenPx},
            {"height_px", kScreenPx},
            {"frame_markers", {{"corner", "top_left"}, {"cell_px", 3}}}}},
          {"camera", {{"type", "screen"}}}};
}

TEST(ConsoleBrowser, WatchesPausesResumesAndStopsAMockBenchRun) {
  if (!fs::exists(kChromium) || !fs::exists(kChromeDriver)) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_BROWSER",
                                  "needs Debian's chromium and chromium-driver");
  }
  if (!testing::PrivateNetworkProblem().empty()) {
    CELESTIM_SKIP_UNLESS_REQUIRED("CELESTIM_REQUIRE_BROWSER",
                                  "the browser runs only inside a private network namespace: "
                                      << testing::PrivateNetworkProblem());
  }
  TempDir dir("console-browser");
  RenderJob job = testing::ApproachJob(kRenderPx, kPoses);
  testing::WriteSceneFiles(job, dir.path());
  nlohmann::json bench = BenchJson();
  bench["scene"] = {{"scene", "scene.json"}, {"bodies", {"body.json"}}};
  std::ofstream(dir / "bench.json") << bench.dump(2);

  const pid_t driver = Spawn({kChromeDriver, "--port=" + std::to_string(kDriverPort), "--silent"});
  testing::KillOnExit driver_guard{driver};
  httplib::Client status("127.0.0.1", kDriverPort);
  for (int i = 0; i < 200 && !status.Get("/status"); ++i) std::this_thread::sleep_for(50ms);

  const fs::path port_file = dir / "console.port";
  const std::vector<std::string> run = testing::HilRunCommand(dir.path(), dir / "stopped");
  const std::vector<std::string> with_console = testing::HilRunCommand(
      dir.path(),
      dir / "stopped",
      {"--console", "127.0.0.1:0", "--console-paused", "--console-port-file", port_file.string()});
  pid_t celestim = Spawn(with_console);
  testing::KillOnExit celestim_guard{celestim};
  const auto [port, token] = testing::ReadPortFile(port_file);
  ASSERT_GT(port, 0) << "the console did not start";
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  const fs::path shots = fs::current_path() / "console_screenshots";
  {
    Browser browser;
    browser.Open(url + "#token=" + token);
    ASSERT_TRUE(browser.WaitFor(
        "window.celestimConsole.lastState && window.celestimConsole.lastState.state === 'paused'",
        20s));
    EXPECT_EQ(browser.Script(std::string("return ") + kDone + ";"), 0)
        << "paused before the first frame";
    EXPECT_TRUE(browser.Script("return document.getElementById('pause').disabled;") == true);
    browser.Click("#resume");
    ASSERT_TRUE(browser.WaitFor(std::string(kDone) + " >= 20", 60s));
    // Every image decodes, the latency histograms have data, the counter advances.
    ASSERT_TRUE(
        browser.WaitFor("['rendered', 'shown', 'grabbed', 'difference'].every(n => "
                        "window.celestimConsole.decoded[n] >= 2)",
                        20s));
    const nlohmann::json sizes = browser.Script(
        "return ['rendered', 'shown', 'grabbed', 'difference'].map(n => "
        "document.getElementById('img-' + n).naturalWidth);");
    // The placement warp shows the render as it is (the display centres it on its screen).
    EXPECT_EQ(sizes, nlohmann::json({384, 384, 384, 384})) << "shrunk to the page's 384 px";
    const nlohmann::json stages = browser.Script("return window.celestimConsole.lastState.stages;");
    for (const char* stage :
         {"render", "warp", "present", "grab", "verify", "save", "end_to_end"}) {
      ASSERT_TRUE(stages.contains(stage)) << stage;
      std::size_t in_bins = 0;
      for (std::size_t count : stages[stage]["histogram"].get<std::vector<std::size_t>>())
        in_bins += count;
      EXPECT_EQ(in_bins, stages[stage]["count"].get<std::size_t>()) << stage;
      EXPECT_GT(stages[stage]["p99_s"].get<double>(), 0) << stage;
    }
    EXPECT_EQ(browser.Script("return document.querySelectorAll('#stages canvas').length;"),
              stages.size());
    // Control without the token, an oversized and a malformed request: refused with 4xx, and the
    // run goes on (the counter below still advances).
    httplib::Client anonymous("127.0.0.1", port);
    EXPECT_EQ(anonymous.Post("/api/control", R"({"action": "stop"})", "application/json")->status,
              403);
    EXPECT_EQ(anonymous
                  .Post("/api/control",
                        {{"X-Celestim-Token", token}},
                        std::string(100000, 'x'),
                        "application/json")
                  ->status,
              413);
    EXPECT_EQ(testing::RawHttpStatus(port, "NONSENSE /\r\n\r\n") / 100, 4);
    const int before = browser.Script(std::string("return ") + kDone + ";");
    std::this_thread::sleep_for(600ms);
    EXPECT_GT(browser.Script(std::string("return ") + kDone + ";").get<int>(), before);
    browser.Screenshot(shots / "running.png");

    browser.Click("#pause");
    ASSERT_TRUE(browser.WaitFor("window.celestimConsole.lastState.state === 'paused'", 10s));
    std::this_thread::sleep_for(700ms);  // the frames in flight are finished and saved
    const int paused_at = browser.Script(std::string("return ") + kDone + ";");
    std::this_thread::sleep_for(800ms);
    EXPECT_EQ(browser.Script(std::string("return ") + kDone + ";").get<int>(), paused_at);
    EXPECT_EQ(testing::CountSamples(dir / "stopped"), static_cast<std::size_t>(paused_at));
    browser.Screenshot(shots / "paused.png");

    browser.Click("#resume");
    ASSERT_TRUE(browser.WaitFor(std::string(kDone) + " > " + std::to_string(paused_at + 10), 30s));
    browser.Click("#stop");
    browser.AcceptAlert();  // "Stop the run? …"
    EXPECT_EQ(Wait(celestim), 130) << "a stop ends the run as an interrupt does";
    celestim_guard.pid = 0;
    EXPECT_EQ(browser.Script("return window.celestimConsole.controls.map(c => c[1]);"),
              nlohmann::json({200, 200, 200, 200}));
  }
  kill(driver, SIGTERM);
  Wait(driver);
  driver_guard.pid = 0;

  const std::size_t after_stop = testing::CountSamples(dir / "stopped");
  std::printf("stopped from the console with %zu of %zu samples\n", after_stop, kPoses);
  EXPECT_LT(after_stop, kPoses);
  EXPECT_TRUE(fs::is_empty(dir / "stopped" / ".partial"));
  const nlohmann::json timing = ParseJsonFile((dir / "stopped" / "timing.json").string());
  EXPECT_EQ(timing["interrupted"], true);
  EXPECT_EQ(timing["dropped"], 0);
  // The same command completes it …
  ASSERT_EQ(Wait(Spawn(run)), 0);
  // … into the dataset of a run killed with SIGKILL and restarted.
  testing::RunKilledAndRestarted(dir.path(), dir / "killed", kPoses / 3, kPoses);
  for (std::size_t i = 0; i < kPoses; ++i) {
    const fs::path a = dir / "stopped" / "samples" / SampleName(i);
    const fs::path b = dir / "killed" / "samples" / SampleName(i);
    ASSERT_EQ(cv::norm(ReadImage((a / "image.png").string()),
                       ReadImage((b / "image.png").string()),
                       cv::NORM_INF),
              0.0)
        << SampleName(i);
    ASSERT_EQ(ParseJsonFile((a / "l1.json").string()), ParseJsonFile((b / "l1.json").string()))
        << SampleName(i);
    ASSERT_EQ(ParseJsonFile((a / "transform.json").string())["bench"]["marker"],
              ParseJsonFile((b / "transform.json").string())["bench"]["marker"]);
  }
}

}  // namespace
}  // namespace celestim
