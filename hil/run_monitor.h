// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What a bench run shows to the operator console (hil/console.h) and takes from it: the run
// publishes into a RunMonitor, the console reads snapshots and sends pause / resume / stop
// through its RunControl. Nothing here knows HTTP.
//
// Publishing never waits for a reader and never slows the run:
//   - images are copied only when a console client is watching and the last copy is older than
//     1 / image_rate_hz (otherwise PublishFrame only counts the frame): the page loses images,
//     the run never loses frames;
//   - latency samples are read from the run's RunTiming by the reader, a few new samples at a
//     time, under RunTiming's own lock for no longer than a copy of them.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "hil/stages.h"
#include "hil/timing.h"

namespace celestim {

// Pause, resume and stop of a run, between frames. A pause takes effect before the next frame is
// rendered (the frames already in flight are finished and saved); a stop ends the run as an
// interrupt does: every sample written is complete, nothing is half-written, and the same command
// resumes.
class RunControl {
 public:
  enum class State { kRunning, kPaused, kStopping };

  void Pause();
  void Resume();
  void Stop();
  State state() const;
  bool stop_requested() const { return stop_.load(); }
  // Set by Stop(): for loops that already poll a stop flag (the closed-loop servers).
  const std::atomic<bool>& stop_flag() const { return stop_; }
  // Blocks while paused; true when the run may go on, false once a stop is asked for here or
  // `also_stop` (an interrupt) becomes true (checked every 50 ms).
  bool WaitWhilePaused(const std::atomic<bool>* also_stop = nullptr);

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  State state_ = State::kRunning;
  std::atomic<bool> stop_{false};
};
std::string_view StateName(RunControl::State state);

// One frame of a run, as the bench stage saw it. Images may be empty (a noise-only bench has
// no screen image); they are read only during PublishFrame.
struct FrameReport {
  std::size_t index = 0;  // sample index (hil run) or request number (hil serve)
  std::uint32_t frame_id = 0;
  int attempts = 1;
  nlohmann::json marker;  // the decoded frame marker, null when markers are not verified
  bool dropped = false;
  std::string drop_reason;
  cv::Mat rendered;  // the renderer's image
  cv::Mat shown;     // the screen image (pre-warped), empty without a display
  cv::Mat grabbed;   // the image the bench saved / returned
  // The render resampled into the grabbed image's pixels on a grid of the given size
  // (ImagePath::RenderedInOutput), called by the console on its own thread, never by the run;
  // returns empty where `transform` says it. Must stay callable while a console runs (the bench
  // outlives it).
  std::function<cv::Mat(const cv::Mat&, cv::Size)> rendered_to_grabbed;
  // rendered pixel → grabbed pixel (AcquiredImage::transform), for the difference image
  nlohmann::json transform;
};

// The latest images a console shows, with a version that changes whenever they do.
struct MonitorImages {
  std::uint64_t version = 0;
  std::size_t index = 0;
  cv::Mat rendered, shown, grabbed;
  nlohmann::json transform;
  std::function<cv::Mat(const cv::Mat&, cv::Size)> rendered_to_grabbed;  // as FrameReport's
};

// Log-spaced latency bins: 10 per decade from 0.1 ms to 10 s (values outside go to the end bins).
inline constexpr int kLatencyBins = 50;
inline constexpr double kLatencyFirstEdgeS = 1e-4;
int LatencyBin(double seconds);

class RunMonitor {
 public:
  struct Options {
    double image_rate_hz = 2;          // copies of images per second, at most
    std::size_t recent_frames = 1000;  // p50 / p99 over this many latest samples per stage
  };
  RunMonitor();
  explicit RunMonitor(const Options& options);
  RunControl& control() { return control_; }

  // ---- the run's side (any thread) ----
  // kind: "hil run", "hil serve", "calibrate geometric", …; `about`: what the page prints under
  // it (bench, scenes, output); `total` 0 when not known; `already_done` resumed samples.
  void BeginRun(std::string kind,
                nlohmann::json about,
                std::size_t total,
                std::size_t already_done);
  // The run's timing (stages and counters), read until EndRun or the next AttachTiming.
  void AttachTiming(const RunTiming* timing);
  // The same, for a timing the monitor keeps alive (a server's, which outlives no run).
  void AttachTiming(std::shared_ptr<const RunTiming> timing);
  // True when a PublishFrame now would copy images: cheap, to skip preparing them.
  bool WantsImages() const;
  void PublishFrame(const FrameReport& frame);
  // Counts a finished unit of work where frames are not the unit (calibration patterns).
  void AddProgress(std::size_t done = 1);
  // Camera settings read back from the device (exposure, gain, temperature, stream statistics).
  void PublishCamera(nlohmann::json camera);
  // {"folder", "geometric_residuals_png" (a path), "last_check": {...}} — what the page shows
  // of the bench's calibration.
  void PublishCalibration(nlohmann::json calibration);
  // A line the operator should see (kept: the last 50).
  void Note(std::string level, std::string message);
  // outcome: "complete", "stopped", "failed: …"
  void EndRun(std::string outcome);

  // ---- the console's side ----
  // Whether a console client is watching images (set by the console; images are copied only
  // then).
  void SetWatched(bool watched) { watched_ = watched; }
  // A snapshot for the page (docs/console.md lists the fields).
  nlohmann::json State();
  MonitorImages Images() const;
  // The calibration's residual map (PNG bytes), empty when none is known.
  std::string ResidualMapPng() const;

 private:
  void PullTimingLocked();

  Options options_;
  RunControl control_;
  std::atomic<bool> watched_{false};
  mutable std::mutex mutex_;
  std::string kind_ = "idle";
  nlohmann::json about_ = nlohmann::json::object();
  std::string outcome_;
  std::size_t total_ = 0, already_done_ = 0, progress_ = 0;
  double begin_s_ = 0, end_s_ = 0;
  const RunTiming* timing_ = nullptr;
  std::shared_ptr<const RunTiming> owned_timing_;
  FrameCounters counters_;
  // Per stage: samples read so far from the timing, their histogram and the latest ones.
  struct StageSamples {
    std::size_t read = 0;
    std::vector<std::size_t> histogram = std::vector<std::size_t>(kLatencyBins, 0);
    std::deque<double> recent;
  };
  std::map<std::string, StageSamples> stages_;
  std::deque<double> frame_times_s_;  // of the latest frames, for the rate
  std::size_t frames_published_ = 0, frames_dropped_ = 0;
  nlohmann::json last_frame_ = nullptr, camera_ = nullptr, calibration_ = nullptr;
  std::deque<nlohmann::json> notes_;
  MonitorImages images_;
  std::atomic<double> last_image_s_{-1e300};
};

// A frame the bench path acquired, shown on the monitor (its images only when the monitor wants
// them), and the camera's read-back at most once a second (a real camera answers feature reads
// over the network). On the thread that calls the path's Acquire.
void PublishAcquired(RunMonitor& monitor,
                     const ImagePath& path,
                     const RenderedImage& rendered,
                     const AcquiredImage& acquired,
                     double& last_camera_s);

}  // namespace celestim
