// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/run_monitor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

namespace celestim {

// ---- RunControl -------------------------------------------------------------------------------

void RunControl::Pause() {
  std::lock_guard lock(mutex_);
  if (state_ == State::kRunning) state_ = State::kPaused;
  changed_.notify_all();
}

void RunControl::Resume() {
  std::lock_guard lock(mutex_);
  if (state_ == State::kPaused) state_ = State::kRunning;
  changed_.notify_all();
}

void RunControl::Stop() {
  std::lock_guard lock(mutex_);
  state_ = State::kStopping;
  stop_ = true;
  changed_.notify_all();
}

RunControl::State RunControl::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

bool RunControl::WaitWhilePaused(const std::atomic<bool>* also_stop) {
  std::unique_lock lock(mutex_);
  while (true) {
    if (state_ == State::kStopping || (also_stop && also_stop->load())) return false;
    if (state_ == State::kRunning) return true;
    // The interrupt flag is set from a signal handler, which cannot notify: poll it.
    changed_.wait_for(lock, std::chrono::milliseconds(50));
  }
}

std::string_view StateName(RunControl::State state) {
  switch (state) {
    case RunControl::State::kRunning:
      return "running";
    case RunControl::State::kPaused:
      return "paused";
    case RunControl::State::kStopping:
      return "stopping";
  }
  return "unknown";
}

// ---- RunMonitor -------------------------------------------------------------------------------

int LatencyBin(double seconds) {
  if (!(seconds > kLatencyFirstEdgeS)) return 0;
  const int bin = static_cast<int>(std::floor(10 * std::log10(seconds / kLatencyFirstEdgeS)));
  return std::clamp(bin, 0, kLatencyBins - 1);
}

RunMonitor::RunMonitor() : RunMonitor(Options{}) {}
RunMonitor::RunMonitor(const Options& options) : options_(options) {}

void RunMonitor::BeginRun(std::string kind,
                          nlohmann::json about,
                          std::size_t total,
                          std::size_t already_done) {
  std::lock_guard lock(mutex_);
  kind_ = std::move(kind);
  about_ = std::move(about);
  total_ = total;
  already_done_ = already_done;
  progress_ = 0;
  outcome_.clear();
  begin_s_ = SteadyNowS();
  end_s_ = 0;
  timing_ = nullptr;
  counters_ = {};
  stages_.clear();
  frame_times_s_.clear();
  frames_published_ = frames_dropped_ = 0;
  last_frame_ = nullptr;
}

void RunMonitor::AttachTiming(const RunTiming* timing) {
  std::lock_guard lock(mutex_);
  if (timing_) PullTimingLocked();
  timing_ = timing;
  for (auto& [stage, samples] : stages_) samples.read = 0;
}

void RunMonitor::AttachTiming(std::shared_ptr<const RunTiming> timing) {
  AttachTiming(timing.get());
  std::lock_guard lock(mutex_);
  owned_timing_ = std::move(timing);
}

bool RunMonitor::WantsImages() const {
  if (!watched_) return false;
  return SteadyNowS() - last_image_s_.load() >= 1.0 / options_.image_rate_hz;
}

void RunMonitor::PublishFrame(const FrameReport& frame) {
  const bool copy_images = (!frame.rendered.empty() || !frame.grabbed.empty()) && WantsImages();
  MonitorImages images;
  if (copy_images) {
    // Copies, made before the lock: the run reuses its buffers for the next frame.
    images.index = frame.index;
    images.rendered = frame.rendered.clone();
    images.shown = frame.shown.clone();
    images.grabbed = frame.grabbed.clone();
    images.rendered_to_grabbed = frame.rendered_to_grabbed;
    images.transform = frame.transform;
    last_image_s_ = SteadyNowS();
  }
  std::lock_guard lock(mutex_);
  const double now_s = SteadyNowS();
  ++frames_published_;
  if (frame.dropped) ++frames_dropped_;
  frame_times_s_.push_back(now_s);
  while (frame_times_s_.size() > 64) frame_times_s_.pop_front();
  last_frame_ = {{"index", frame.index},
                 {"frame_id", frame.frame_id},
                 {"attempts", frame.attempts},
                 {"dropped", frame.dropped},
                 {"marker", frame.marker}};
  if (frame.dropped) last_frame_["drop_reason"] = frame.drop_reason;
  if (copy_images) {
    images.version = images_.version + 1;
    images_ = std::move(images);
  }
}

void RunMonitor::AddProgress(std::size_t done) {
  std::lock_guard lock(mutex_);
  progress_ += done;
}

void RunMonitor::PublishCamera(nlohmann::json camera) {
  std::lock_guard lock(mutex_);
  camera_ = std::move(camera);
}

void RunMonitor::PublishCalibration(nlohmann::json calibration) {
  std::lock_guard lock(mutex_);
  calibration_ = std::move(calibration);
}

void RunMonitor::Note(std::string level, std::string message) {
  std::lock_guard lock(mutex_);
  notes_.push_back({{"level", std::move(level)},
                    {"message", std::move(message)},
                    {"t_s", SteadyNowS() - begin_s_}});
  while (notes_.size() > 50) notes_.pop_front();
}

void RunMonitor::EndRun(std::string outcome) {
  std::lock_guard lock(mutex_);
  if (timing_) PullTimingLocked();
  timing_ = nullptr;
  outcome_ = std::move(outcome);
  end_s_ = SteadyNowS();
}

void RunMonitor::PullTimingLocked() {
  if (!timing_) return;
  std::map<std::string, std::size_t> first;
  for (const auto& [stage, samples] : stages_) first[stage] = samples.read;
  for (auto& [stage, fresh] : timing_->SamplesFrom(first)) {
    StageSamples& s = stages_[stage];
    s.read += fresh.size();
    for (double v : fresh) {
      ++s.histogram[static_cast<std::size_t>(LatencyBin(v))];
      s.recent.push_back(v);
    }
    while (s.recent.size() > options_.recent_frames) s.recent.pop_front();
  }
  counters_ = timing_->CountersSnapshot();
}

namespace {

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double rank = p * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (rank - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

nlohmann::json CountersJson(const FrameCounters& c) {
  return {{"frames", c.frames},
          {"skipped", c.skipped},
          {"dropped", c.dropped},
          {"mismatched", c.mismatched},
          {"unreadable", c.unreadable},
          {"camera_faults", c.camera_faults},
          {"reconnects", c.reconnects}};
}

}  // namespace

nlohmann::json RunMonitor::State() {
  std::lock_guard lock(mutex_);
  PullTimingLocked();
  const double now_s = SteadyNowS();
  const bool ended = end_s_ > 0;
  const double elapsed_s = begin_s_ > 0 ? (ended ? end_s_ : now_s) - begin_s_ : 0;
  // The rate of the latest frames (a pause shows as the rate falling to zero).
  double rate_hz = 0;
  if (frame_times_s_.size() >= 2 && !ended) {
    const double span_s = now_s - frame_times_s_.front();
    rate_hz = span_s > 0 ? static_cast<double>(frame_times_s_.size() - 1) / span_s : 0;
  }
  const std::size_t done = std::max(counters_.frames, progress_);
  nlohmann::json progress = {{"done", done},
                             {"already_done", already_done_},
                             {"total", total_},
                             {"published", frames_published_},
                             {"elapsed_s", elapsed_s},
                             {"rate_hz", rate_hz},
                             {"eta_s", nullptr}};
  if (total_ > 0) {
    const std::size_t remaining = total_ > already_done_ + done + counters_.dropped
                                      ? total_ - already_done_ - done - counters_.dropped
                                      : 0;
    if (remaining == 0) {
      progress["eta_s"] = 0.0;
    } else if (rate_hz > 0) {
      progress["eta_s"] = static_cast<double>(remaining) / rate_hz;
    }
  }
  nlohmann::json stages = nlohmann::json::object();
  nlohmann::json stage_order = nlohmann::json::array();
  for (const std::string& stage : RunTiming::StageOrder()) {
    const auto it = stages_.find(stage);
    if (it == stages_.end() || it->second.read == 0) continue;
    const StageSamples& s = it->second;
    const std::vector<double> recent(s.recent.begin(), s.recent.end());
    stage_order.push_back(stage);
    stages[stage] = {{"count", s.read},
                     {"p50_s", Percentile(recent, 0.5)},
                     {"p99_s", Percentile(recent, 0.99)},
                     {"histogram", s.histogram}};
  }
  nlohmann::json state = {
      {"kind", kind_},
      {"about", about_},
      {"state", ended ? std::string("ended") : std::string(StateName(control_.state()))},
      {"outcome", outcome_},
      {"progress", progress},
      {"counters", CountersJson(counters_)},
      {"frames_dropped_seen", frames_dropped_},
      {"last_frame", last_frame_},
      {"camera", camera_},
      {"calibration", calibration_},
      {"stages", stages},
      {"stage_order", stage_order},
      {"latency_bins",
       {{"first_edge_s", kLatencyFirstEdgeS}, {"per_decade", 10}, {"count", kLatencyBins}}},
      {"recent_frames", options_.recent_frames},
      {"image_version", images_.version},
      {"notes", nlohmann::json(std::vector<nlohmann::json>(notes_.begin(), notes_.end()))}};
  return state;
}

MonitorImages RunMonitor::Images() const {
  std::lock_guard lock(mutex_);
  return images_;
}

std::string RunMonitor::ResidualMapPng() const {
  std::string path;
  {
    std::lock_guard lock(mutex_);
    if (calibration_.is_object() && calibration_.contains("geometric_residuals_png") &&
        calibration_["geometric_residuals_png"].is_string()) {
      path = calibration_["geometric_residuals_png"].get<std::string>();
    }
  }
  if (path.empty()) return {};
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Shows a finished frame on the monitor, and the camera's read-back at most once a second (a
// real camera answers feature reads over the network).
void PublishAcquired(RunMonitor& monitor,
                     const ImagePath& path,
                     const RenderedImage& rendered,
                     const AcquiredImage& acquired,
                     double& last_camera_s) {
  FrameReport report;
  report.index = rendered.index;
  report.frame_id = acquired.frame_id;
  report.attempts = acquired.attempts;
  report.marker = acquired.record.is_object() && acquired.record.contains("marker")
                      ? acquired.record["marker"]
                      : nlohmann::json();
  if (monitor.WantsImages()) {
    report.rendered = rendered.image;
    report.shown = acquired.shown;
    report.grabbed = acquired.image;
    report.transform = acquired.transform;
    const ImagePath* bench_path = &path;
    report.rendered_to_grabbed = [bench_path](const cv::Mat& r, cv::Size grid) {
      return bench_path->RenderedInOutput(r, grid);
    };
  }
  monitor.PublishFrame(report);
  const double now_s = SteadyNowS();
  if (now_s - last_camera_s >= 1.0) {
    last_camera_s = now_s;
    monitor.PublishCamera(path.CameraStatus());
  }
}

}  // namespace celestim
