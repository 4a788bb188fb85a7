// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/open_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "calibration/calibration_file.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "hil/dataset_sink.h"

namespace celestim {
namespace fs = std::filesystem;
namespace {

// A blocking queue of bounded size; Close() wakes every waiter (pop then drains and ends).
template <typename T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity) {}
  // False when the queue was closed.
  bool Push(T value) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return true;
  }
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    if (items_.empty()) return std::nullopt;
    T value = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return value;
  }
  void Close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::deque<T> items_;
  bool closed_ = false;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
};

// The first exception of any stage; the others stop when it is set.
class FirstError {
 public:
  void Set(std::exception_ptr error) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = error;
  }
  void RethrowIfSet() {
    std::lock_guard lock(mutex_);
    if (error_) std::rethrow_exception(error_);
  }
  // The error's message; "" when there is none.
  std::string Message() {
    std::lock_guard lock(mutex_);
    if (!error_) return "";
    try {
      std::rethrow_exception(error_);
    } catch (const std::exception& e) {
      return e.what();
    } catch (...) {
      return "unknown error";
    }
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
};

struct InFlight {
  RenderedImage rendered;
  AcquiredImage acquired;
  double start_s = 0;
};

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) {
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
  }
  return cells;
}

// Column prefix of body `b` ("body_" accepted for a single body).
std::string BodyPrefix(const std::map<std::string, std::size_t>& columns,
                       std::size_t b,
                       std::size_t num_bodies) {
  if (num_bodies == 1 && columns.count("body_x_m")) return "body_";
  return "body" + std::to_string(b) + "_";
}

}  // namespace

GeometryDesc LoadTrajectoryCsv(const std::string& path, std::size_t num_bodies) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the trajectory CSV");
  GeometryDesc geometry;
  geometry.source_file = path;
  std::map<std::string, std::size_t> columns;
  std::string line;
  int line_number = 0;
  const auto column = [&](const std::string& name) -> std::size_t {
    const auto it = columns.find(name);
    if (it == columns.end()) {
      throw InputError(path + ": header has no column '" + name + "'");
    }
    return it->second;
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (columns.empty()) {
      for (std::size_t i = 0; i < cells.size(); ++i) columns[cells[i]] = i;
      continue;
    }
    const auto number = [&](const std::string& name) {
      const std::size_t c = column(name);
      const std::string where = path + ":" + std::to_string(line_number) + ": column '" + name;
      if (c >= cells.size()) throw InputError(where + "' is missing");
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || !std::isfinite(v)) {
        throw InputError(where + "': '" + cells[c] + "' is not a finite number");
      }
      return v;
    };
    const auto pose = [&](const std::string& prefix) {
      Pose p;
      p.position_m = {number(prefix + "x_m"), number(prefix + "y_m"), number(prefix + "z_m")};
      Eigen::Quaterniond q(number(prefix + "qw"),
                           number(prefix + "qx"),
                           number(prefix + "qy"),
                           number(prefix + "qz"));
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        throw InputError(path + ":" + std::to_string(line_number) + ": quaternion " + prefix +
                         "q* has norm " + std::to_string(q.norm()) + " (must be 1)");
      }
      p.orientation = q.normalized();
      return p;
    };
    GeometrySample sample;
    sample.camera = pose("camera_");
    for (std::size_t b = 0; b < num_bodies; ++b) {
      sample.bodies.push_back(pose(BodyPrefix(columns, b, num_bodies)));
    }
    if (columns.count("sun_dx")) {
      const Eigen::Vector3d d(number("sun_dx"), number("sun_dy"), number("sun_dz"));
      if (d.norm() == 0) {
        throw InputError(path + ":" + std::to_string(line_number) + ": Sun direction is zero");
      }
      sample.sun.direction = d.normalized();
    } else {
      sample.sun.position_m =
          Eigen::Vector3d(number("sun_x_m"), number("sun_y_m"), number("sun_z_m"));
    }
    geometry.samples.push_back(std::move(sample));
  }
  if (geometry.samples.empty()) throw InputError(path + ": no pose sets");
  return geometry;
}

std::string TrajectoryCsv(const GeometryDesc& geometry) {
  const std::size_t num_bodies = geometry.samples.empty() ? 0 : geometry.samples[0].bodies.size();
  const bool sun_direction = geometry.samples.empty() || geometry.samples[0].sun.direction;
  std::string text = "camera_x_m,camera_y_m,camera_z_m,camera_qw,camera_qx,camera_qy,camera_qz";
  for (std::size_t b = 0; b < num_bodies; ++b) {
    const std::string p = "body" + std::to_string(b) + "_";
    for (const char* f : {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"}) text += "," + p + f;
  }
  text += sun_direction ? ",sun_dx,sun_dy,sun_dz\n" : ",sun_x_m,sun_y_m,sun_z_m\n";
  char cell[64];
  const auto add = [&](double v) {
    std::snprintf(cell, sizeof(cell), "%.17g", v);
    text += cell;
  };
  for (const GeometrySample& s : geometry.samples) {
    const auto pose = [&](const Pose& p) {
      for (int i = 0; i < 3; ++i) {
        add(p.position_m[i]);
        text += ",";
      }
      const Eigen::Quaterniond& q = p.orientation;
      for (double v : {q.w(), q.x(), q.y(), q.z()}) {
        add(v);
        text += ",";
      }
    };
    pose(s.camera);
    for (const Pose& b : s.bodies) pose(b);
    const Eigen::Vector3d sun = s.sun.direction ? *s.sun.direction : *s.sun.position_m;
    add(sun.x());
    text += ",";
    add(sun.y());
    text += ",";
    add(sun.z());
    text += "\n";
  }
  return text;
}

RenderJob LoadScenes(const std::string& path, const RenderJob& bench_job, double corto_unit_m) {
  if (fs::is_directory(path)) return LoadRenderJob(FindScenarioFiles(path, corto_unit_m));
  RenderJob job = bench_job;
  // A Geometry JSON (poses, CORTO's, or SPICE kernels and times), else a trajectory CSV.
  std::string extension = fs::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  job.geometry = extension == ".json" ? LoadGeometryFile(path, corto_unit_m)
                                      : LoadTrajectoryCsv(path, bench_job.bodies.size());
  CheckRenderJob(job);
  return job;
}

namespace {

// Why a frame was dropped, from the grabs it took: its marker never read, only other frames'
// markers, or the camera failing.
std::string DropKind(const FrameCounters& grabs) {
  if (grabs.camera_faults > 0 && grabs.unreadable == 0 && grabs.mismatched == 0) {
    return "camera_fault";
  }
  if (grabs.mismatched > 0 && grabs.unreadable == 0) return "other_frame";
  return "no_marker";
}

std::string ConsecutiveDropsAdvice(std::size_t count,
                                   const std::string& kind,
                                   const std::string& last) {
  const std::string seen = std::to_string(count) + " frames in a row dropped (" + last + ")";
  if (kind == "no_marker") {
    return seen +
           ": no frame marker could be read. The bench may have moved or the marker is outside "
           "the camera's view: run `celestim calibrate check`, or move the marker "
           "(display.frame_markers corner / margin_px); the run stopped and resumes "
           "where it stopped";
  }
  if (kind == "other_frame") {
    return seen +
           ": the camera keeps seeing other frames' markers (a free-running camera, or a "
           "latency longer than the retry policy allows): raise verification.grabs_per_show or "
           "use a software-triggered camera; the run stopped and resumes where it stopped";
  }
  return seen +
         ": the camera fails (timeouts, incomplete frames): check it with `celestim camera grab`; "
         "the run stopped and resumes where it stopped";
}

}  // namespace

OpenLoopResult RunOpenLoop(Bench& bench, const RenderJob& job, const OpenLoopOptions& options) {
  const BenchConfig& config = bench.config;
  const std::vector<GeometrySample>& samples = job.geometry.samples;
  DatasetSink sink(
      options.output_dir, ScenesFingerprint(job.geometry), samples.size(), config.png_compression);
  std::vector<std::size_t> todo;
  OpenLoopResult result;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (sink.Has(i)) {
      ++result.skipped;
    } else if (options.max_new_samples == 0 || todo.size() < options.max_new_samples) {
      todo.push_back(i);
    }
  }
  spdlog::info("hil run: {} samples, {} present, {} to do; bench: {}",
               samples.size(),
               result.skipped,
               todo.size(),
               bench.Describe());

  RunTiming timing;
  timing.counters().skipped = result.skipped;
  ProgressBar progress("hil run", todo.size(), options.progress && todo.size() > 1);
  const std::size_t depth = static_cast<std::size_t>(config.pipeline_depth);
  BoundedQueue<InFlight> rendered_queue(depth), save_queue(depth);
  FirstError error;
  timing.Start();

  RunMonitor* monitor = options.monitor;
  if (monitor) {
    monitor->BeginRun("hil run",
                      {{"scenes", job.geometry.source_file},
                       {"output", options.output_dir},
                       {"bench", bench.Describe()}},
                      samples.size(),
                      result.skipped);
    monitor->AttachTiming(&timing);
    if (config.calibration_folder)
      monitor->PublishCalibration(CalibrationStatus(*config.calibration_folder));
  }
  // Between frames: wait while paused; false once an interrupt or a stop asks the run to end.
  std::atomic<bool> interrupted{false};
  const auto may_go_on = [&] {
    const bool go_on = monitor ? monitor->control().WaitWhilePaused(options.stop)
                               : !(options.stop && options.stop->load());
    if (!go_on) interrupted = true;
    return go_on;
  };

  std::thread render_thread([&] {
    try {
      for (std::size_t index : todo) {
        if (!may_go_on()) break;
        InFlight item;
        item.start_s = SteadyNowS();
        try {
          item.rendered =
              bench.render->Render(samples[index], index, config.bit_depth, options.labels);
        } catch (const InputError& e) {
          // Name the pose set: the trajectory file and the sample.
          const std::string& file = job.geometry.source_file;
          throw InputError((file.empty() ? std::string("trajectory") : file) + ": sample " +
                           std::to_string(index) + ": " + e.what());
        }
        timing.Record("render", item.rendered.render_s);
        if (!rendered_queue.Push(std::move(item))) break;
      }
    } catch (...) {
      error.Set(std::current_exception());
    }
    rendered_queue.Close();
  });
  std::thread save_thread([&] {
    try {
      while (std::optional<InFlight> item = save_queue.Pop()) {
        const double save_s = sink.Write(item->rendered, item->acquired);
        timing.Record("save", save_s);
        timing.Record("end_to_end", SteadyNowS() - item->start_s);
        {
          std::lock_guard lock(timing.mutex());
          ++timing.counters().frames;
        }
        progress.Advance();
      }
    } catch (...) {
      error.Set(std::current_exception());
      rendered_queue.Close();
    }
    save_queue.Close();
  });

  // The bench stage on this thread.
  double last_camera_s = -1e300;
  std::size_t consecutive_drops = 0;
  std::string last_drop;
  try {
    while (std::optional<InFlight> item = rendered_queue.Pop()) {
      FrameCounters counters;
      const auto add_counters = [&] {
        std::lock_guard lock(timing.mutex());
        FrameCounters& total = timing.counters();
        total.mismatched += counters.mismatched;
        total.unreadable += counters.unreadable;
        total.camera_faults += counters.camera_faults;
        total.reconnects += counters.reconnects;
      };
      try {
        item->acquired = bench.path->Acquire(item->rendered,
                                             static_cast<std::uint32_t>(item->rendered.index),
                                             config.bit_depth,
                                             counters);
        if (bench.postproc) bench.postproc->Apply(item->rendered, item->acquired);
        add_counters();
        consecutive_drops = 0;
        if (monitor)
          PublishAcquired(*monitor, *bench.path, item->rendered, item->acquired, last_camera_s);
      } catch (const FrameDropped& dropped) {
        // The grabs of a dropped frame count too: they say why it was dropped.
        add_counters();
        const std::string kind = DropKind(counters);
        spdlog::warn("sample {}: {} ({})", item->rendered.index, dropped.what(), kind);
        {
          std::lock_guard lock(timing.mutex());
          ++timing.counters().dropped;
        }
        ++result.drops[kind];
        last_drop = dropped.what();
        if (monitor) {
          FrameReport report;
          report.index = item->rendered.index;
          report.frame_id = static_cast<std::uint32_t>(item->rendered.index);
          report.dropped = true;
          report.drop_reason = kind + ": " + last_drop;
          monitor->PublishFrame(report);
          monitor->Note("warn",
                        "sample " + std::to_string(report.index) + " dropped: " + last_drop);
        }
        if (options.max_consecutive_drops > 0 &&
            ++consecutive_drops == options.max_consecutive_drops) {
          result.stopped_because = ConsecutiveDropsAdvice(consecutive_drops, kind, last_drop);
          spdlog::error("{}", result.stopped_because);
          rendered_queue.Close();
          break;
        }
        continue;
      }
      for (const auto& [stage, seconds] : item->acquired.timings_s) timing.Record(stage, seconds);
      if (!save_queue.Push(std::move(*item))) break;
    }
  } catch (...) {
    error.Set(std::current_exception());
    rendered_queue.Close();
  }
  save_queue.Close();
  render_thread.join();
  save_thread.join();
  progress.Finish();
  timing.Stop();
  sink.WriteManifest();  // what is complete, also when the run failed
  result.written = timing.counters().frames;
  result.dropped = timing.counters().dropped;
  result.timing = timing.ToJson();
  result.timing["drops"] = result.drops;
  if (!result.stopped_because.empty()) result.timing["stopped_because"] = result.stopped_because;
  result.timing["bench"] = bench.Describe();
  result.timing["samples_total"] = samples.size();
  result.table = timing.Table();
  const std::string failure = error.Message();
  if (!failure.empty()) result.timing["stopped_by_error"] = failure;
  result.interrupted = interrupted && failure.empty() && result.stopped_because.empty();
  if (result.interrupted) {
    result.timing["interrupted"] = true;
    spdlog::warn(
        "hil run stopped after {} of {} samples; every sample written is complete and the "
        "same command resumes",
        result.written + result.skipped,
        samples.size());
  }
  if (monitor) {
    monitor->EndRun(!failure.empty()                  ? "failed: " + failure
                    : !result.stopped_because.empty() ? "stopped: " + result.stopped_because
                    : result.interrupted              ? std::string("stopped, resumable")
                    : result.dropped > 0              ? std::to_string(result.dropped) + " dropped"
                                                      : std::string("complete"));
  }
  // Also when the run failed (a camera gone for good): what was done, and why it stopped.
  WriteTextAtomically(
      (fs::path(options.output_dir) / "timing.json").string(),
      result.timing.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  error.RethrowIfSet();
  return result;
}

}  // namespace celestim
