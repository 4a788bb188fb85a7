// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/console.h"

#include <httplib.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "core/errors.h"
#include "hil/console_page.h"

namespace celestim {
namespace {

std::string RandomToken() {
  std::random_device device;
  std::string token;
  char hex[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(hex, sizeof(hex), "%08x", device());
    token += hex;
  }
  return token;
}

// Compares without returning early, so that the time taken does not tell how much matched.
bool SameToken(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned diff = 0;
  for (std::size_t i = 0; i < token.size(); ++i) {
    diff |= static_cast<unsigned>(given[i] ^ token[i]);
  }
  return diff == 0;
}

// An image as 8 bits for the page: full scale to 255 (16-bit images scaled by their bit depth,
// float radiance by its maximum), shrunk to fit `max_px`.
cv::Mat ForPage(const cv::Mat& image, int max_px) {
  cv::Mat eight;
  if (image.depth() == CV_8U) {
    eight = image;
  } else if (image.depth() == CV_16U) {
    image.convertTo(eight, CV_8U, 1.0 / 257.0);
  } else {
    double peak = 0;
    cv::minMaxLoc(image, nullptr, &peak);
    image.convertTo(eight, CV_8U, peak > 0 ? 255.0 / peak : 1.0);
  }
  const double scale =
      std::min(1.0, static_cast<double>(max_px) / std::max(eight.cols, eight.rows));
  if (scale < 1.0) {
    cv::Mat small;
    cv::resize(eight, small, cv::Size(), scale, scale, cv::INTER_AREA);
    return small;
  }
  return eight;
}

cv::Mat UnitRange(const cv::Mat& image) {
  cv::Mat unit;
  const double full = image.depth() == CV_8U ? 255.0 : image.depth() == CV_16U ? 65535.0 : 1.0;
  image.convertTo(unit, CV_32F, 1.0 / full);
  return unit;
}

// grabbed − rendered on the page's grid, from the two images already shrunk for the page (of
// full sizes `rendered_size`, `grabbed_size`), the render carried into the grabbed image's pixels
// by the sample's homography: black where they agree, red where the grabbed image is brighter,
// blue where it is darker, full colour at ±1/4 of full scale. Shrunk first, so that it costs the
// console a fraction of a full-size warp.
cv::Mat Difference(const cv::Mat& rendered_small,
                   cv::Size rendered_size,
                   const cv::Mat& grabbed_small,
                   cv::Size grabbed_size,
                   const nlohmann::json& transform) {
  if (rendered_small.empty() || grabbed_small.empty()) return {};
  cv::Matx33d image_from_rendered = cv::Matx33d::eye();
  if (transform.is_object() && transform.contains("image_from_rendered")) {
    const nlohmann::json& h = transform["image_from_rendered"];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) image_from_rendered(r, c) = h[r][c].get<double>();
    }
  }
  // Pixel centres at +0.5 throughout (a scale then keeps the corners), then OpenCV's centre-at-0.
  const double page_scale = static_cast<double>(grabbed_small.cols) / grabbed_size.width;
  const double rendered_scale = static_cast<double>(rendered_small.cols) / rendered_size.width;
  const cv::Matx33d page_from_image(page_scale, 0, 0, 0, page_scale, 0, 0, 0, 1);
  const cv::Matx33d rendered_from_small(
      1 / rendered_scale, 0, 0, 0, 1 / rendered_scale, 0, 0, 0, 1);
  const cv::Matx33d shift(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1), unshift(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1);
  cv::Mat rendered_on_page;
  cv::warpPerspective(
      UnitRange(rendered_small),
      rendered_on_page,
      cv::Mat(unshift * page_from_image * image_from_rendered * rendered_from_small * shift),
      grabbed_small.size(),
      cv::INTER_LINEAR);
  const cv::Mat difference = 4 * (UnitRange(grabbed_small) - rendered_on_page);
  cv::Mat brighter, darker;
  cv::max(difference, 0, brighter);
  cv::max(-difference, 0, darker);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{darker, 0.4 * (brighter + darker), brighter}, bgr);
  cv::Mat codes;
  bgr.convertTo(codes, CV_8UC3, 255.0);
  return codes;
}

std::string EncodePng(const cv::Mat& image) {
  if (image.empty()) return {};
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 1});
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

ConsoleOptions ParseConsoleListen(const std::string& text, bool allow_remote) {
  ConsoleOptions options;
  options.listen = ParseEndpoint(text, "--console");
  options.allow_remote = allow_remote;
  return options;
}

struct ConsoleServer::Impl {
  ConsoleOptions options;
  RunMonitor& monitor;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  std::atomic<std::size_t> feeds{0};
  std::atomic<bool> stopping{false};

  // The images of one version, encoded once for every client.
  std::mutex encode_mutex;
  std::uint64_t encoded_version = 0;
  std::map<std::string, std::string> encoded;

  Impl(const ConsoleOptions& o, RunMonitor& m) : options(o), monitor(m) {}

  const std::string* Image(const std::string& name) {
    std::lock_guard lock(encode_mutex);
    if (name == "residuals") {
      encoded["residuals"] = monitor.ResidualMapPng();
    } else {
      const MonitorImages images = monitor.Images();
      if (images.version != encoded_version) {
        const int max_px = options.image_max_px;
        const auto small = [max_px](const cv::Mat& image) {
          return image.empty() ? cv::Mat() : ForPage(image, max_px);
        };
        const cv::Mat rendered = small(images.rendered), grabbed = small(images.grabbed);
        encoded["rendered"] = EncodePng(rendered);
        encoded["shown"] = EncodePng(small(images.shown));
        encoded["grabbed"] = EncodePng(grabbed);
        // The render where the grabbed image has it: resampled by the bench when the transform
        // cannot say it (identity then), else carried by the transform's homography.
        // On the page's grid directly: a fraction of a full-size remap.
        const cv::Mat in_grabbed =
            images.rendered_to_grabbed && !images.rendered.empty() && !grabbed.empty()
                ? images.rendered_to_grabbed(images.rendered, grabbed.size())
                : cv::Mat();
        const bool resampled = !in_grabbed.empty();
        const cv::Mat reference = resampled ? in_grabbed : rendered;
        encoded["difference"] =
            EncodePng(Difference(reference,
                                 resampled ? images.grabbed.size() : images.rendered.size(),
                                 grabbed,
                                 images.grabbed.size(),
                                 resampled ? nlohmann::json() : images.transform));
        encoded_version = images.version;
      }
    }
    const auto it = encoded.find(name);
    return it == encoded.end() || it->second.empty() ? nullptr : &it->second;
  }

  void Routes() {
    server.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_content(std::string(ConsolePageFile("console.html")), "text/html; charset=utf-8");
    });
    for (const auto& [file, type] :
         {std::pair<const char*, const char*>{"console.js", "text/javascript"},
          {"console.css", "text/css"}}) {
      const std::string name = file, content_type = type;
      server.Get("/" + name, [name, content_type](const httplib::Request&, httplib::Response& res) {
        res.set_content(std::string(ConsolePageFile(name)), content_type + "; charset=utf-8");
      });
    }
    server.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_content(StateText(), "application/json");
    });
    server.Get("/events", [this](const httplib::Request&, httplib::Response& res) { Feed(res); });
    server.Get(R"(/image/(rendered|shown|grabbed|difference|residuals)\.png)",
               [this](const httplib::Request& req, httplib::Response& res) {
                 const std::string* png = Image(req.matches[1]);
                 res.set_header("Cache-Control", "no-store");
                 if (!png) {
                   res.status = 404;
                   res.set_content("no such image yet\n", "text/plain");
                   return;
                 }
                 res.set_content(*png, "image/png");
               });
    server.Post("/api/control",
                [this](const httplib::Request& req, httplib::Response& res) { Control(req, res); });
    server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
      if (res.body.empty()) {
        res.set_content("HTTP " + std::to_string(res.status) + "\n", "text/plain");
      }
    });
  }

  // The snapshot, made at most state_rate_hz times a second however many clients read it.
  std::mutex state_mutex;
  std::string state_text;
  double state_made_s = -1e300;
  std::string StateText() {
    std::lock_guard lock(state_mutex);
    const double now_s = SteadyNowS();
    if (now_s - state_made_s >= 0.9 / options.state_rate_hz) {
      nlohmann::json state = monitor.State();
      state["console"] = {{"feeds", feeds.load()}, {"max_feeds", options.max_feeds}};
      state_text = state.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      state_made_s = now_s;
    }
    return state_text;
  }

  void Feed(httplib::Response& res) {
    if (feeds.fetch_add(1) >= options.max_feeds) {
      feeds.fetch_sub(1);
      res.status = 503;
      res.set_content("too many live feeds; close a console tab\n", "text/plain");
      return;
    }
    monitor.SetWatched(true);
    res.set_header("Cache-Control", "no-store");
    const auto period = std::chrono::duration<double>(1.0 / options.state_rate_hz);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, period, sent = false](std::size_t, httplib::DataSink& sink) mutable {
          if (stopping) return false;
          if (sent) std::this_thread::sleep_for(period);
          sent = true;
          const std::string event = "data: " + StateText() + "\n\n";
          return !stopping && sink.write(event.data(), event.size());
        },
        [this](bool) {
          if (feeds.fetch_sub(1) == 1) monitor.SetWatched(false);
        });
  }

  void Control(const httplib::Request& req, httplib::Response& res) {
    if (!SameToken(req.get_header_value("X-Celestim-Token"), options.token)) {
      res.status = 403;
      res.set_content("control needs the token printed when the console started\n", "text/plain");
      return;
    }
    if (options.read_only) {
      res.status = 409;
      res.set_content(
          "this console watches a run in another process: pause and stop need the "
          "console of the run itself (--console)\n",
          "text/plain");
      return;
    }
    nlohmann::json body = nlohmann::json::parse(req.body, nullptr, false);
    const std::string action =
        body.is_object() && body.contains("action") && body["action"].is_string()
            ? body["action"].get<std::string>()
            : "";
    RunControl& control = monitor.control();
    if (action == "pause") {
      control.Pause();
    } else if (action == "resume") {
      control.Resume();
    } else if (action == "stop") {
      control.Stop();
    } else {
      res.status = 400;
      res.set_content(
          R"({"error": "body must be {\"action\": \"pause\" | \"resume\" | \"stop\"}"})",
          "application/json");
      return;
    }
    spdlog::info("console: {} by the operator", action);
    monitor.Note("info", action + " from the console");
    res.set_content(nlohmann::json{{"state", StateName(control.state())}}.dump(),
                    "application/json");
  }
};

ConsoleServer::ConsoleServer(const ConsoleOptions& options, RunMonitor& monitor)
    : impl_(std::make_unique<Impl>(options, monitor)) {
  Impl& s = *impl_;
  if (!options.listen.IsLoopback() && !options.allow_remote) {
    throw InputError("console address " + options.listen.ToString() +
                     " is not a loopback address; pass --console-allow-remote to listen on it "
                     "(control still needs the token)");
  }
  if (!(options.state_rate_hz > 0) || options.max_feeds == 0 || options.image_max_px < 16) {
    throw InputError("console: state rate, feeds and image size must be positive");
  }
  if (s.options.token.empty()) s.options.token = RandomToken();
  // The feeds hold a thread each; four more serve the page, the images and control meanwhile.
  const std::size_t threads = options.max_feeds + 4;
  s.server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  s.server.set_payload_max_length(options.max_request_bytes);
  const auto timeout = std::chrono::duration<double>(options.io_timeout_s);
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const auto micro = std::chrono::duration_cast<std::chrono::microseconds>(timeout - seconds);
  s.server.set_read_timeout(seconds.count(), micro.count());
  s.server.set_write_timeout(seconds.count(), micro.count());
  s.server.set_keep_alive_max_count(100);
  s.Routes();
  if (options.listen.port == 0) {
    s.port = s.server.bind_to_any_port(options.listen.host);
  } else {
    s.port =
        s.server.bind_to_port(options.listen.host, options.listen.port) ? options.listen.port : -1;
  }
  if (s.port <= 0) {
    throw InputError("console: cannot listen on " + options.listen.ToString() +
                     " (in use, or not an address of this machine)");
  }
  s.thread = std::thread([&s] { s.server.listen_after_bind(); });
}

ConsoleServer::~ConsoleServer() {
  // Pages that are open get the run's last snapshot (its outcome) before the server goes.
  if (impl_->feeds > 0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(2.0 / impl_->options.state_rate_hz));
  }
  impl_->stopping = true;
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->monitor.SetWatched(false);
}

int ConsoleServer::port() const { return impl_->port; }
const std::string& ConsoleServer::token() const { return impl_->options.token; }

std::string ConsoleServer::Url() const {
  return "http://" + impl_->options.listen.host + ":" + std::to_string(impl_->port) + "/";
}

std::string ConsoleServer::ControlUrl() const { return Url() + "#token=" + impl_->options.token; }

}  // namespace celestim
