// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/stages.h"

#include "hil/monitored_devices.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/record_json.h"
#include "core/sample_layout.h"
#include "display/frame_marker.h"
#include "render/film.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

nlohmann::json MatxJson(const cv::Matx33d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

nlohmann::json HomographyTransform(const cv::Matx33d& image_from_rendered) {
  return {{"type", "homography"},
          {"image_from_rendered", MatxJson(image_from_rendered)},
          {"convention", "pixel centres at +0.5"}};
}

cv::Point2d Apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

// ---- render ---------------------------------------------------------------------------------

class JobRenderStage final : public RenderStage {
 public:
  JobRenderStage(const RenderJob& job, int num_threads)
      : job_(job), renderer_(BuildRenderer(job_, num_threads)) {
    with_labels_ = job_.scene;
    with_labels_.outputs.labels.insert("l1");
    without_labels_ = job_.scene;
    without_labels_.outputs.labels.clear();
  }

  const SceneDesc& scene() const override { return job_.scene; }
  std::size_t num_bodies() const override { return job_.bodies.size(); }

  RenderedImage Render(const GeometrySample& sample,
                       std::size_t index,
                       int bit_depth,
                       bool labels) override {
    const double start_s = SteadyNowS();
    const SceneDesc& scene = labels ? with_labels_ : without_labels_;
    RenderedFrame frame = renderer_->Render(scene, sample);
    RenderedImage out;
    out.index = index;
    out.sample = sample;
    out.image = Film(scene, bit_depth).Digital(frame.radiance);
    out.radiance = std::move(frame.radiance);
    out.l1 = std::move(frame.l1);
    out.label_maps = std::move(frame.labels);
    out.render_s = SteadyNowS() - start_s;
    return out;
  }

 private:
  RenderJob job_;
  std::unique_ptr<Renderer> renderer_;
  SceneDesc with_labels_, without_labels_;
};

// ---- noise only -----------------------------------------------------------------------------

class NoiseOnlyPath final : public ImagePath {
 public:
  NoiseOnlyPath(std::optional<NoiseConfig> noise, const SceneDesc& scene, std::uint64_t run_seed)
      : noise_(std::move(noise)), scene_(scene), run_seed_(run_seed) {}

  std::string Describe() const override {
    return noise_ ? "noise model (" + noise_->source_file + ")" : "rendered image (no noise)";
  }
  ReplyCamera OutputCamera() const override {
    return {{scene_.camera.width(), scene_.camera.height()}, scene_.camera, {}, "render camera"};
  }

  AcquiredImage Acquire(const RenderedImage& rendered,
                        std::uint32_t frame_id,
                        int bit_depth,
                        FrameCounters&) override {
    AcquiredImage out;
    out.frame_id = frame_id;
    out.transform = HomographyTransform(cv::Matx33d::eye());
    if (!noise_) {
      out.image = rendered.image;
      return out;
    }
    const double start_s = SteadyNowS();
    const std::uint64_t seed = ImageSeed(run_seed_, SampleName(rendered.index));
    const SampledNoiseOptions sampled = SampleNoiseOptions(*noise_, seed);
    NoiseOutput noisy;
    if (sampled.options.sensor) {
      if (!scene_.sensor) {
        throw InputError(noise_->source_file +
                         ": a \"sensor\" block needs electrons, so the scene needs a sensor (" +
                         scene_.source_file + ": /sensor)");
      }
      const cv::Mat electrons = Film(scene_, bit_depth).Electrons(rendered.radiance);
      noisy = ApplyNoise(electrons, sampled.options, seed);
      out.image = ToBitDepth(noisy.image, sampled.options.sensor->bit_depth, bit_depth);
    } else {
      noisy = ApplyNoise(rendered.image, sampled.options, seed);
      out.image = noisy.image;
    }
    out.record = {{"noise", NoiseRecordToJson(noisy.record)}, {"noise_seed", seed}};
    out.timings_s["noise"] = SteadyNowS() - start_s;
    return out;
  }

 private:
  std::optional<NoiseConfig> noise_;
  SceneDesc scene_;
  std::uint64_t run_seed_;
};

// ---- warps ----------------------------------------------------------------------------------

class PlacementWarp final : public ScreenWarp {
 public:
  PlacementWarp(const cv::Size& rendered_size,
                const Display& display,
                const cv::Matx33d& camera_from_screen)
      : camera_from_screen_(camera_from_screen), rendered_size_(rendered_size) {
    const cv::Point origin = ImageOrigin(rendered_size, display.size(), display.presentation());
    const cv::Matx33d screen_from_rendered(1, 0, origin.x, 0, 1, origin.y, 0, 0, 1);
    image_from_rendered_ = camera_from_screen_ * screen_from_rendered;
  }
  std::vector<cv::Point2d> RenderedFieldInCamera() const override {
    const double w = rendered_size_.width, h = rendered_size_.height;
    std::vector<cv::Point2d> corners;
    for (const cv::Point2d& c :
         {cv::Point2d(0, 0), cv::Point2d(w, 0), cv::Point2d(w, h), cv::Point2d(0, h)}) {
      corners.push_back(Apply(image_from_rendered_, c));
    }
    return corners;
  }
  cv::Mat ToScreen(const cv::Mat& rendered) override { return rendered; }
  cv::Point2d CameraFromScreen(const cv::Point2d& screen_px) const override {
    return Apply(camera_from_screen_, screen_px);
  }
  nlohmann::json Transform() const override { return HomographyTransform(image_from_rendered_); }
  std::string Describe() const override { return "placement (no resampling)"; }

 private:
  cv::Matx33d camera_from_screen_;
  cv::Size rendered_size_;
  cv::Matx33d image_from_rendered_;
};

class HomographyWarp final : public ScreenWarp {
 public:
  HomographyWarp(const cv::Size& screen_size, const cv::Matx33d& camera_from_screen)
      : screen_size_(screen_size), camera_from_screen_(camera_from_screen) {
    // Screen pixel index (x, y) has its centre at (x + ½, y + ½); the rendered pixel index of a
    // camera point c is c − ½.
    cv::Mat map_x(screen_size, CV_32FC1), map_y(screen_size, CV_32FC1);
    for (int y = 0; y < screen_size.height; ++y) {
      float* mx = map_x.ptr<float>(y);
      float* my = map_y.ptr<float>(y);
      for (int x = 0; x < screen_size.width; ++x) {
        const cv::Point2d c = Apply(camera_from_screen_, {x + 0.5, y + 0.5});
        mx[x] = static_cast<float>(c.x - 0.5);
        my[x] = static_cast<float>(c.y - 0.5);
      }
    }
    // Fixed-point maps: the fastest remap OpenCV has (1/32-pixel positions).
    cv::convertMaps(map_x, map_y, map_fixed_, map_fraction_, CV_16SC2);
  }
  cv::Mat ToScreen(const cv::Mat& rendered) override {
    cv::Mat screen;
    cv::remap(rendered,
              screen,
              map_fixed_,
              map_fraction_,
              cv::INTER_LINEAR,
              cv::BORDER_CONSTANT,
              cv::Scalar(0));
    return screen;
  }
  cv::Point2d CameraFromScreen(const cv::Point2d& screen_px) const override {
    return Apply(camera_from_screen_, screen_px);
  }
  nlohmann::json Transform() const override {
    nlohmann::json t = HomographyTransform(cv::Matx33d::eye());
    t["camera_from_screen"] = MatxJson(camera_from_screen_);
    return t;
  }
  std::string Describe() const override { return "homography pre-warp (one remap)"; }

 private:
  cv::Size screen_size_;
  cv::Matx33d camera_from_screen_;
  cv::Mat map_fixed_, map_fraction_;
};

// ---- display → camera -----------------------------------------------------------------------

const char* CornerJsonName(Corner corner) {
  switch (corner) {
    case Corner::kTopLeft:
      return "top_left";
    case Corner::kTopRight:
      return "top_right";
    case Corner::kBottomLeft:
      return "bottom_left";
    case Corner::kBottomRight:
      return "bottom_right";
  }
  return "top_left";
}

// Why the camera cannot read a marker `patch` on the screen through `warp`, or "" when it can:
// every cell centre must land in the camera image with half a cell (in camera pixels) to spare.
std::string MarkerViewProblem(const cv::Rect& patch,
                              const ScreenWarp& warp,
                              const cv::Size& camera_size) {
  const double cell_px = static_cast<double>(patch.width) / kMarkerCols;
  const auto camera_of = [&](double col, double row) {
    return warp.CameraFromScreen(
        {patch.x + (col + 0.5) * cell_px, patch.y + (row + 0.5) * cell_px});
  };
  for (int row = 0; row < kMarkerRows; ++row) {
    for (int col = 0; col < kMarkerCols; ++col) {
      const cv::Point2d c = camera_of(col, row);
      const cv::Point2d right = camera_of(col + 1, row), below = camera_of(col, row + 1);
      const double half_cell = 0.5 * std::max(cv::norm(right - c), cv::norm(below - c));
      const bool inside = std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(half_cell) &&
                          c.x - half_cell >= 0 && c.y - half_cell >= 0 &&
                          c.x + half_cell <= camera_size.width &&
                          c.y + half_cell <= camera_size.height;
      if (!inside) {
        char text[160];
        std::snprintf(text,
                      sizeof(text),
                      "cell (row %d, column %d) lands at camera pixel (%.1f, %.1f)",
                      row,
                      col,
                      c.x,
                      c.y);
        return text;
      }
    }
  }
  return "";
}

// Refuses, before the first frame, a bench whose camera does not see the rendered image at all
// (every grab would be blank), and warns when it sees it over less than a quarter of its view.
void CheckRenderedFieldInView(const ScreenWarp& warp, const cv::Size& camera_size) {
  const std::vector<cv::Point2d> corners = warp.RenderedFieldInCamera();
  if (corners.empty()) return;  // resampled into the camera's view by construction
  std::vector<cv::Point2f> field,
      view = {{0, 0},
              {static_cast<float>(camera_size.width), 0},
              {static_cast<float>(camera_size.width), static_cast<float>(camera_size.height)},
              {0, static_cast<float>(camera_size.height)}};
  for (const cv::Point2d& c : corners) field.emplace_back(c);
  std::vector<cv::Point2f> overlap;
  const double area = cv::intersectConvexConvex(field, view, overlap);
  const double fraction = area / (static_cast<double>(camera_size.width) * camera_size.height);
  char where[160];
  std::snprintf(where,
                sizeof(where),
                "the rendered image lands at camera pixels (%.0f, %.0f) … (%.0f, %.0f)",
                corners[0].x,
                corners[0].y,
                corners[2].x,
                corners[2].y);
  if (!(fraction > 0)) {
    throw InputError("the camera does not see the rendered image, so every grab would be blank: " +
                     std::string(where) + ", outside its " + std::to_string(camera_size.width) +
                     "x" + std::to_string(camera_size.height) +
                     " view; centre the image on the screen (display.offset_px) or give the "
                     "bench a calibration");
  }
  if (fraction < 0.25) {
    spdlog::warn(
        "the rendered image covers {:.0f} % of the camera's view ({}): the rest of each "
        "grab is the screen's background",
        100 * fraction,
        where);
  }
}

// Refuses, before the first frame, a bench whose camera cannot see its frame markers (every frame
// would be dropped), naming the setting to change and a value that works where one exists.
void CheckMarkersInView(const cv::Size& screen_size,
                        const FrameMarkerOptions& markers,
                        const ScreenWarp& warp,
                        const cv::Size& camera_size) {
  const cv::Rect patch = MarkerRect(screen_size, markers);
  const std::string problem = MarkerViewProblem(patch, warp, camera_size);
  if (problem.empty()) return;
  std::string advice;
  // The same corner first, then the others; the smallest margin that works.
  std::vector<Corner> corners = {markers.corner};
  for (Corner c :
       {Corner::kTopLeft, Corner::kTopRight, Corner::kBottomLeft, Corner::kBottomRight}) {
    if (c != markers.corner) corners.push_back(c);
  }
  for (Corner corner : corners) {
    for (int margin = 0;
         margin <= std::min(screen_size.width, screen_size.height) / 2 && advice.empty();
         margin += markers.cell_px) {
      FrameMarkerOptions candidate = markers;
      candidate.corner = corner;
      candidate.margin_px = margin;
      cv::Rect moved;
      try {
        moved = MarkerRect(screen_size, candidate);
      } catch (const InputError&) {
        break;
      }
      if (MarkerViewProblem(moved, warp, camera_size).empty()) {
        advice = "set display.frame_markers to {\"corner\": \"" +
                 std::string(CornerJsonName(corner)) +
                 "\", \"margin_px\": " + std::to_string(margin) + "}, which the camera sees";
      }
    }
    if (!advice.empty()) break;
  }
  if (advice.empty()) {
    advice =
        "no corner and margin puts the marker in the camera's view: check the calibration "
        "(`celestim calibrate check`: the bench may have moved) or the optics";
  }
  throw InputError("the camera cannot see the frame marker, so every frame would be dropped: the " +
                   std::to_string(patch.width) + "x" + std::to_string(patch.height) +
                   " px patch at screen (" + std::to_string(patch.x) + ", " +
                   std::to_string(patch.y) + ") (display.frame_markers corner \"" +
                   CornerJsonName(markers.corner) + "\", margin_px " +
                   std::to_string(markers.margin_px) + ") is outside the camera's " +
                   std::to_string(camera_size.width) + "x" + std::to_string(camera_size.height) +
                   " view (" + problem + "); " + advice);
}

class DisplayCameraPath final : public ImagePath {
 public:
  DisplayCameraPath(std::unique_ptr<Display> display,
                    std::unique_ptr<Camera> camera,
                    std::unique_ptr<ScreenWarp> warp,
                    const RetryPolicy& policy,
                    bool main_thread,
                    CameraReopener reopen)
      : display_(std::move(display)),
        camera_(std::move(camera)),
        warp_(std::move(warp)),
        policy_(policy),
        main_thread_(main_thread),
        reopen_(std::move(reopen)) {
    if (policy_.verify_markers && !display_->presentation().markers.enabled) {
      throw InputError("frame verification needs frame markers: enable display markers");
    }
    if (policy_.verify_markers) {
      marker_patch_ = MarkerRect(display_->size(), display_->presentation().markers);
      CheckMarkersInView(display_->size(),
                         display_->presentation().markers,
                         *warp_,
                         camera_->applied().roi.size());
    }
    CheckRenderedFieldInView(*warp_, camera_->applied().roi.size());
    camera_id_ = camera_->info().id;
    last_applied_ = camera_->applied();
    if (!camera_->streaming()) camera_->Start();
  }
  ~DisplayCameraPath() override {
    try {
      if (camera_ && camera_->streaming()) camera_->Stop();
      display_->Close();
    } catch (...) {
    }
  }

  std::string Describe() const override {
    if (!camera_) return display_->Describe() + " → " + warp_->Describe() + " → no camera (gone)";
    const CameraInfo info = camera_->info();
    return display_->Describe() + " → " + warp_->Describe() + " → camera " + info.id + " (" +
           info.model + ")";
  }
  bool NeedsMainThread() const override { return main_thread_; }

  ReplyCamera OutputCamera() const override {
    ReplyCamera reply;
    const AppliedCameraSettings applied = camera_ ? camera_->applied() : last_applied_;
    reply.size = applied.roi.size();
    reply.model = warp_->OutputCameraModel();
    reply.source = reply.model ? "calibrated bench camera" : "bench camera, uncalibrated";
    reply.pixel_format = std::string(PixelFormatName(applied.pixel_format));
    if (policy_.verify_markers) {
      // The patch's corners through the warp, grown by a cell for the marker's blur.
      std::vector<cv::Point2f> corners;
      for (const cv::Point2d& s :
           {cv::Point2d(marker_patch_.tl()),
            cv::Point2d(marker_patch_.x + marker_patch_.width, marker_patch_.y),
            cv::Point2d(marker_patch_.br()),
            cv::Point2d(marker_patch_.x, marker_patch_.y + marker_patch_.height)}) {
        corners.emplace_back(warp_->CameraFromScreen(s));
      }
      const cv::Rect box = cv::boundingRect(corners);
      const int grow = std::max(1, box.width / kMarkerCols);
      reply.marker_region_px = (box + cv::Size(2 * grow, 2 * grow) - cv::Point(grow, grow)) &
                               cv::Rect(cv::Point(0, 0), reply.size);
    }
    return reply;
  }

  cv::Mat RenderedInOutput(const cv::Mat& rendered, cv::Size grid) const override {
    return warp_->RenderedInOutput(rendered, grid);
  }

  nlohmann::json CameraStatus() const override {
    if (!camera_) return {{"id", camera_id_}, {"connected", false}};
    return CameraStatusJson(*camera_);
  }

  AcquiredImage Acquire(const RenderedImage& rendered,
                        std::uint32_t frame_id,
                        int bit_depth,
                        FrameCounters& counters) override {
    AcquiredImage out;
    out.frame_id = frame_id;
    out.attempts = 0;
    double start_s = SteadyNowS();
    const cv::Mat screen = warp_->ToScreen(rendered.image);
    out.timings_s["warp"] = SteadyNowS() - start_s;
    out.shown = screen;
    // A camera that an earlier request found gone for good (hil serve keeps answering).
    if (!camera_) {
      if (!reopen_) throw CameraError("camera " + camera_id_ + " is gone");
      Reconnect("gone since an earlier frame", counters);
    }
    std::string last_problem = "no grab";
    int reconnects_this_frame = 0;
    for (int show = 0; show < policy_.shows; ++show) {
      const AppliedCameraSettings applied = camera_->applied();
      const bool software_trigger = applied.trigger.mode == TriggerMode::kSoftware;
      start_s = SteadyNowS();
      display_->Show(screen, frame_id);
      if (policy_.settle_s > 0) display_->Hold(policy_.settle_s);
      const double shown_s = SteadyNowS();
      out.timings_s["present"] = shown_s - start_s;
      for (int grab = 0; grab < policy_.grabs_per_show; ++grab) {
        ++out.attempts;
        Frame frame;
        try {
          if (software_trigger) camera_->SoftwareTrigger();
          frame = camera_->Grab(policy_.grab_timeout_s);
        } catch (const CameraError& e) {
          // A camera that went away can fail the trigger before a grab reports it.
          frame.status = GrabStatus::kDisconnected;
          frame.detail = e.what();
        }
        const double grabbed_s = SteadyNowS();
        if (frame.status == GrabStatus::kDisconnected && reopen_ &&
            policy_.reconnect_timeout_s > 0) {
          ++counters.camera_faults;
          Reconnect(frame.detail, counters);
          // Show the frame again to the camera that is back: this show does not count, unless
          // the camera keeps going away.
          if (++reconnects_this_frame <= 3) --show;
          break;
        }
        if (frame.status != GrabStatus::kComplete) {
          ++counters.camera_faults;
          last_problem = std::string(GrabStatusName(frame.status)) +
                         (frame.detail.empty() ? "" : ": " + frame.detail);
          continue;
        }
        nlohmann::json marker = nullptr;
        if (policy_.verify_markers) {
          const double verify_start_s = SteadyNowS();
          const MarkerDecodeResult result = DecodeFrameMarker(frame.image, [&](cv::Point2d cell) {
            const cv::Point2d screen_px(
                marker_patch_.x + cell.x * marker_patch_.width / kMarkerCols,
                marker_patch_.y + cell.y * marker_patch_.height / kMarkerRows);
            return warp_->CameraFromScreen(screen_px);
          });
          out.timings_s["verify"] = SteadyNowS() - verify_start_s;
          if (!result.ok()) {
            ++counters.unreadable;
            last_problem = "marker: " + result.Describe();
            continue;
          }
          if (result.frame_id != frame_id) {
            ++counters.mismatched;
            last_problem = "marker shows frame " + std::to_string(result.frame_id);
            continue;
          }
          marker = {{"frame_id", result.frame_id},
                    {"min_bit_contrast", result.min_bit_contrast},
                    {"white_level", result.white_level},
                    {"black_level", result.black_level}};
        }
        out.timings_s["exposure"] = std::max(0.0, frame.host_timestamp_s - shown_s);
        out.timings_s["grab"] = grabbed_s - shown_s;
        out.image = warp_->ToOutput(frame.image, PixelFormatBits(applied.pixel_format), bit_depth);
        out.transform = warp_->Transform();
        out.record = {{"camera_frame_id", frame.frame_id},
                      {"marker", marker},
                      {"shows", show + 1},
                      {"exposure_s", applied.exposure_s}};
        return out;
      }
    }
    throw FrameDropped("frame " + std::to_string(frame_id) + ": no verified grab after " +
                       std::to_string(policy_.shows) + " shows × " +
                       std::to_string(policy_.grabs_per_show) + " grabs (last: " + last_problem +
                       ")");
  }

 private:
  std::unique_ptr<Display> display_;
  std::unique_ptr<Camera> camera_;
  std::unique_ptr<ScreenWarp> warp_;
  // Opens the camera again after `why` (a grab found it gone), waiting 0.2 s, 0.4 s, … 2 s
  // between tries for at most policy_.reconnect_timeout_s; then a CameraError, which ends the
  // run as a camera fault (the dataset is complete-or-absent, so it resumes).
  void Reconnect(const std::string& why, FrameCounters& counters) {
    const std::string& id = camera_id_;
    spdlog::warn("camera {} went away ({}); opening it again", id, why);
    try {
      if (camera_ && camera_->streaming()) camera_->Stop();
    } catch (...) {
    }
    camera_.reset();  // release the device (a GigE camera's control channel) before reopening
    const double start_s = SteadyNowS();
    double wait_s = 0.2;
    std::string last = why;
    while (true) {
      try {
        camera_ = reopen_();
        if (!camera_->streaming()) camera_->Start();
        ++counters.reconnects;
        last_applied_ = camera_->applied();
        spdlog::warn("camera {} is back after {:.1f} s", id, SteadyNowS() - start_s);
        return;
      } catch (const std::exception& e) {
        last = e.what();
        camera_.reset();
      }
      if (SteadyNowS() - start_s + wait_s > policy_.reconnect_timeout_s) break;
      std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
      wait_s = std::min(2.0, 2 * wait_s);
    }
    char waited[32];
    std::snprintf(waited, sizeof(waited), "%.3g s", policy_.reconnect_timeout_s);
    throw CameraError("camera " + id + " went away and was not back within " + waited +
                      " (last: " + last +
                      "): the run stopped; every sample written so far is complete and the same "
                      "command resumes");
  }

  RetryPolicy policy_;
  bool main_thread_;
  CameraReopener reopen_;
  std::string camera_id_;               // for messages, also while the camera is gone
  AppliedCameraSettings last_applied_;  // what the camera applied, also while it is gone
  cv::Rect marker_patch_;
};

// ---- screen camera --------------------------------------------------------------------------

class ScreenCamera final : public Camera {
 public:
  explicit ScreenCamera(const Display& display) : display_(display) {
    applied_.sensor_size = display.size();
    applied_.roi = cv::Rect(cv::Point(0, 0), display.size());
    applied_.pixel_format = display.bit_depth() > 8 ? PixelFormat::kMono16 : PixelFormat::kMono8;
  }
  CameraInfo info() const override {
    CameraInfo info;
    info.backend = "screen";
    info.id = "screen";
    info.transport = "display read-back";
    info.model = "screen camera";
    return info;
  }
  AppliedCameraSettings Configure(const CameraSettings& settings) override {
    if (settings.roi || settings.binning || settings.pixel_format || settings.trigger) {
      throw InputError("screen camera: ROI, binning, pixel format and trigger are fixed");
    }
    if (settings.exposure_s) applied_.exposure_s = *settings.exposure_s;
    return applied_;
  }
  AppliedCameraSettings applied() const override { return applied_; }
  std::vector<CameraFeature> Features() const override { return {}; }
  void Start() override { streaming_ = true; }
  void Stop() override { streaming_ = false; }
  bool streaming() const override { return streaming_; }
  void SoftwareTrigger() override {
    throw InputError("screen camera: free-running, no software trigger");
  }
  Frame Grab(double) override {
    Frame frame;
    const cv::Mat codes = display_.LastFrame();
    if (!streaming_ || codes.empty()) {
      frame.status = GrabStatus::kTimeout;
      frame.detail = streaming_ ? "nothing shown (or the display captures nothing)" : "stopped";
      return frame;
    }
    const int bits = display_.bit_depth();
    frame.image = applied_.pixel_format == PixelFormat::kMono8 ? ToBitDepth(codes, bits, 8)
                                                               : ToBitDepth(codes, bits, 16);
    frame.status = GrabStatus::kComplete;
    frame.frame_id = ++frames_;
    frame.host_timestamp_s = SteadyNowS();
    frame.device_timestamp_s = std::nan("");
    return frame;
  }
  StreamStatistics statistics() const override {
    StreamStatistics s;
    s.completed = frames_;
    return s;
  }

 private:
  const Display& display_;
  AppliedCameraSettings applied_;
  bool streaming_ = false;
  std::uint64_t frames_ = 0;
};

}  // namespace

CameraHomography HomographyBetweenCameras(const CameraModel& render_camera,
                                          const CameraModel& output_camera) {
  CameraHomography result;
  if (render_camera.distortion().IsZero() && output_camera.distortion().IsZero()) {
    // Both pinholes along the same directions: x_out = K_out · K_render⁻¹ · x_render.
    const cv::Matx33d k_render(render_camera.fx(),
                               0,
                               render_camera.cx(),
                               0,
                               render_camera.fy(),
                               render_camera.cy(),
                               0,
                               0,
                               1);
    const cv::Matx33d k_output(output_camera.fx(),
                               0,
                               output_camera.cx(),
                               0,
                               output_camera.fy(),
                               output_camera.cy(),
                               0,
                               0,
                               1);
    result.image_from_rendered = k_output * k_render.inv();
    result.exact = true;
    return result;
  }
  std::vector<cv::Point2d> rendered, seen;
  constexpr int kGrid = 33;
  for (int j = 0; j < kGrid; ++j) {
    for (int i = 0; i < kGrid; ++i) {
      const Eigen::Vector2d p(render_camera.width() * i / (kGrid - 1.0),
                              render_camera.height() * j / (kGrid - 1.0));
      const auto q = output_camera.Project(render_camera.Unproject(p));
      if (!q) continue;
      rendered.emplace_back(p.x(), p.y());
      seen.emplace_back(q->x(), q->y());
    }
  }
  if (rendered.size() < 4) {
    throw InputError(
        "the rendered image and the camera share no field of view: no transform "
        "between their pixels");
  }
  const cv::Mat h = cv::findHomography(rendered, seen, 0);
  if (h.empty()) throw InputError("no homography between the rendered image and the camera");
  result.image_from_rendered = cv::Matx33d(h);
  double sum_sq = 0;
  for (std::size_t k = 0; k < rendered.size(); ++k) {
    const double error = cv::norm(Apply(result.image_from_rendered, rendered[k]) - seen[k]);
    sum_sq += error * error;
    result.max_px = std::max(result.max_px, error);
  }
  result.rms_px = std::sqrt(sum_sq / rendered.size());
  return result;
}

nlohmann::json CameraHomographyTransform(const CameraHomography& homography,
                                         const CameraModel& render_camera,
                                         const CameraModel& output_camera) {
  nlohmann::json t = HomographyTransform(homography.image_from_rendered);
  t["exact"] = homography.exact;
  t["fit_rms_px"] = homography.rms_px;
  t["fit_max_px"] = homography.max_px;
  t["render_camera"] = CameraIntrinsicsToJson(render_camera);
  t["image_camera"] = CameraIntrinsicsToJson(output_camera);
  t["exact_map"] = "p_image = image_camera.Project(render_camera.Unproject(p_render))";
  return t;
}

cv::Mat ToBitDepth(const cv::Mat& image, int bits, int bit_depth) {
  const int type = bit_depth == 16 ? CV_16UC1 : CV_8UC1;
  const int native_bits = image.depth() == CV_8U ? 8 : 16;
  if (image.type() == type && bits == native_bits) return image;
  const double in_max = std::ldexp(1.0, bits) - 1.0;
  const double out_max = bit_depth == 16 ? 65535.0 : 255.0;
  cv::Mat out;
  image.convertTo(out, type, out_max / in_max);
  return out;
}

std::unique_ptr<RenderStage> MakeJobRenderStage(const RenderJob& job, int num_threads) {
  return std::make_unique<JobRenderStage>(job, num_threads);
}

std::unique_ptr<ImagePath> MakeNoiseOnlyPath(std::optional<NoiseConfig> noise,
                                             const SceneDesc& scene,
                                             std::uint64_t run_seed) {
  return std::make_unique<NoiseOnlyPath>(std::move(noise), scene, run_seed);
}

std::unique_ptr<ScreenWarp> MakePlacementWarp(const cv::Size& rendered_size,
                                              const Display& display,
                                              const cv::Matx33d& camera_from_screen) {
  return std::make_unique<PlacementWarp>(rendered_size, display, camera_from_screen);
}

std::unique_ptr<ScreenWarp> MakeHomographyWarp(const cv::Size& screen_size,
                                               const cv::Matx33d& camera_from_screen) {
  return std::make_unique<HomographyWarp>(screen_size, camera_from_screen);
}

std::unique_ptr<ImagePath> MakeDisplayCameraPath(std::unique_ptr<Display> display,
                                                 std::unique_ptr<Camera> camera,
                                                 std::unique_ptr<ScreenWarp> warp,
                                                 const RetryPolicy& policy,
                                                 bool main_thread,
                                                 CameraReopener reopen) {
  return std::make_unique<DisplayCameraPath>(std::move(display),
                                             std::move(camera),
                                             std::move(warp),
                                             policy,
                                             main_thread,
                                             std::move(reopen));
}

nlohmann::json ReplyCamera::ToJson() const {
  nlohmann::json json = {{"source", source},
                         {"width", size.width},
                         {"height", size.height},
                         {"pixel_format", pixel_format},
                         {"intrinsics", model ? CameraIntrinsicsToJson(*model) : nlohmann::json()},
                         {"marker_region_px", nullptr}};
  if (marker_region_px) {
    const cv::Rect& r = *marker_region_px;
    json["marker_region_px"] = {r.x, r.y, r.width, r.height};
  }
  return json;
}

std::unique_ptr<Camera> MakeScreenCamera(const Display& display) {
  return std::make_unique<ScreenCamera>(display);
}

}  // namespace celestim
