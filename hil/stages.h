// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The stages of a HIL run, each behind a small interface so that a run builds only the ones it
// needs (hil/bench.h builds them from bench.json):
//
//   RenderStage ─► ImagePath ─► sink (hil/dataset_sink.h, or a TCP reply in hil/server.h)
//                  ├ NoiseOnlyPath:     the noise model of noise/ (no bench hardware)
//                  └ DisplayCameraPath: ScreenWarp (pre-warp) → Display::Show → Camera grab,
//                                       each grab verified by its frame marker
//                  then, when asked, PostprocStage (hil/postproc_stage.h): S0 → S2
//
// A RenderedImage carries the renderer's labels; an AcquiredImage carries the image the bench
// produced and the transform from rendered pixels to its pixels, so that every sample is
// image + labels + transform.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"
#include "core/camera_model.h"
#include "core/render_job.h"
#include "display/display.h"
#include "hil/timing.h"
#include "noise/noise_config.h"
#include "render/renderer.h"

namespace celestim {

// The homography that best maps rendered pixels to the pixels of an image seen through
// `output_camera` along the same directions (a calibrated bench: camera pixel c shows the render
// at render_camera.Project(output_camera.Unproject(c))). Exact, K_output · K_render⁻¹, when neither
// camera has distortion; otherwise a least-squares fit over a 33 × 33 grid of the rendered image,
// with its residuals against the exact map output_camera.Project(render_camera.Unproject(p)).
struct CameraHomography {
  cv::Matx33d image_from_rendered = cv::Matx33d::eye();
  bool exact = false;
  double rms_px = 0, max_px = 0;  // of the fit, over the grid points seen by both cameras
};
CameraHomography HomographyBetweenCameras(const CameraModel& render_camera,
                                          const CameraModel& output_camera);
// The transform record of such an image: "type": "homography" with the homography, the fit
// ("exact", "fit_rms_px", "fit_max_px") and both cameras' intrinsics ("render_camera",
// "image_camera") for the exact map.
nlohmann::json CameraHomographyTransform(const CameraHomography& homography,
                                         const CameraModel& render_camera,
                                         const CameraModel& output_camera);

struct RenderedImage {
  std::size_t index = 0;
  GeometrySample sample;
  cv::Mat image;      // CV_8UC1 / CV_16UC1 at the requested depth (radiance / full scale)
  cv::Mat radiance;   // CV_32FC1, W m⁻² sr⁻¹
  nlohmann::json l1;  // L1 record, null when labels were not asked
  std::map<std::string, cv::Mat> label_maps;  // L2 maps the scene asks for
  double render_s = 0;
};

struct AcquiredImage {
  cv::Mat image;  // CV_8UC1 / CV_16UC1 at the requested depth
  // Where a rendered pixel lands in `image`: {"type": "homography", "image_from_rendered":
  // 3×3 row-major, pixel centres at +0.5}. The identity for the noise-only path.
  nlohmann::json transform;
  std::map<std::string, double> timings_s;  // stage → seconds for this frame
  std::uint32_t frame_id = 0;
  int attempts = 1;       // grabs it took (1: the first was verified)
  nlohmann::json record;  // what the path did (noise steps, marker read-out, camera)
  // The screen image shown for it (after the pre-warp), for monitors; empty without a display.
  // May share its pixels with the path's buffers: valid until the path's next Acquire.
  cv::Mat shown;
  // Set by the post-processing stage (hil/postproc_stage.h): the S0 → S2 transform and the S2
  // point labels; null when the bench does not post-process.
  nlohmann::json postproc;
};

// A frame given up after every retry of the policy.
class FrameDropped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ---- render ---------------------------------------------------------------------------------

class RenderStage {
 public:
  virtual ~RenderStage() = default;
  virtual const SceneDesc& scene() const = 0;
  virtual std::size_t num_bodies() const = 0;
  // Renders one pose set; `labels`: compute the L1 record (and the scene's L2 maps).
  virtual RenderedImage Render(const GeometrySample& sample,
                               std::size_t index,
                               int bit_depth,
                               bool labels) = 0;
};

// The Embree renderer of render/ on a render job's scene and bodies (BVHs built once).
std::unique_ptr<RenderStage> MakeJobRenderStage(const RenderJob& job, int num_threads);

// ---- bench paths ----------------------------------------------------------------------------

// The camera whose images a path returns: what a closed-loop client needs to read them (its size
// and model, and where the frame marker sits in them, to be masked).
struct ReplyCamera {
  cv::Size size;
  std::optional<CameraModel> model;          // null: not known (no geometric calibration)
  std::optional<cv::Rect> marker_region_px;  // the frame marker's patch in these images
  std::string source;  // "render camera", "calibrated bench camera", "bench camera, uncalibrated"
  // The grabbed frames' pixel format (camera_drivers/camera.h names, "Mono12"), or "rendered"
  // when the images are the renderer's; replies are scaled to the bit depth each request asks.
  std::string pixel_format = "rendered";
  // {"source", "width", "height", "pixel_format", "intrinsics" (core/record_json.h, or null),
  //  "marker_region_px": [x, y, width, height] or null}
  nlohmann::json ToJson() const;
};

class ImagePath {
 public:
  virtual ~ImagePath() = default;
  virtual std::string Describe() const = 0;
  // The camera of the images Acquire returns.
  virtual ReplyCamera OutputCamera() const = 0;
  // Produces the bench's image of `rendered`, shown with `frame_id`. Throws FrameDropped when
  // the retry policy gives up, InputError for bad input.
  virtual AcquiredImage Acquire(const RenderedImage& rendered,
                                std::uint32_t frame_id,
                                int bit_depth,
                                FrameCounters& counters) = 0;
  // GLFW displays must be driven from the main thread.
  virtual bool NeedsMainThread() const { return false; }
  // The camera's settings as the device reports them now (exposure, gain, pixel format, ROI,
  // trigger, temperature where it has one, stream statistics), for monitors; null without a
  // camera. Call it from the thread that calls Acquire.
  virtual nlohmann::json CameraStatus() const { return nullptr; }
  // The render in the pixels of the images Acquire returns, on a grid of `grid`
  // (ScreenWarp::RenderedInOutput), for monitors; empty when the transform of AcquiredImage says
  // where it lands. Thread-safe.
  virtual cv::Mat RenderedInOutput(const cv::Mat& rendered, cv::Size grid) const {
    static_cast<void>(rendered);
    static_cast<void>(grid);
    return {};
  }
};

// The noise model only (no display, no camera): the noise chain of noise/ on the rendered image
// (or, when the Noise JSON has a sensor, on the electrons of the scene's sensor). Without a
// config the rendered image passes unchanged.
std::unique_ptr<ImagePath> MakeNoiseOnlyPath(std::optional<NoiseConfig> noise,
                                             const SceneDesc& scene,
                                             std::uint64_t run_seed);

// Converts a camera image of `bits` significant bits to `bit_depth` (8 or 16), scaling full
// scale to full scale.
cv::Mat ToBitDepth(const cv::Mat& image, int bits, int bit_depth);

// Rendered image → screen image. The calibration's pre-warp, or a plain placement.
class ScreenWarp {
 public:
  virtual ~ScreenWarp() = default;
  // The image to show (CV_8UC1 / CV_16UC1). May return `rendered` itself.
  virtual cv::Mat ToScreen(const cv::Mat& rendered) = 0;
  // Camera pixel of a screen point (pixel centres at +0.5): where to read frame markers.
  virtual cv::Point2d CameraFromScreen(const cv::Point2d& screen_px) const = 0;
  // The rendered → captured transform for the sample (AcquiredImage::transform).
  virtual nlohmann::json Transform() const = 0;
  // A grabbed frame (`bits` significant bits) as the image to save at `bit_depth`: scaled full
  // scale to full scale, or through the photometric calibration back to rendered levels.
  virtual cv::Mat ToOutput(const cv::Mat& frame, int bits, int bit_depth) const {
    return ToBitDepth(frame, bits, bit_depth);
  }
  virtual std::string Describe() const = 0;
  // The camera model of the images ToOutput gives, when the warp knows it (a geometric
  // calibration: the pre-warp makes the camera see the render as this model would).
  virtual std::optional<CameraModel> OutputCameraModel() const { return std::nullopt; }
  // The rendered image's corners in camera pixels when the warp places it on the screen as it
  // is (no pre-warp); empty when the warp resamples the render into the camera's own view.
  virtual std::vector<cv::Point2d> RenderedFieldInCamera() const { return {}; }
  // The render resampled into the pixels of the images ToOutput gives, on a grid of `grid` (the
  // output image scaled to that size, e.g. shrunk for a page), where Transform() cannot say it as
  // a homography (a calibrated camera other than the render camera), for monitors; empty:
  // Transform() says it. Thread-safe.
  virtual cv::Mat RenderedInOutput(const cv::Mat& rendered, cv::Size grid) const {
    static_cast<void>(rendered);
    static_cast<void>(grid);
    return {};
  }
};

// No resampling: the display places the rendered image (centred or at an offset, display/
// presentation.h), and the camera is taken to see the screen pixel for pixel through
// `camera_from_screen` (3×3, pixel centres at +0.5).
std::unique_ptr<ScreenWarp> MakePlacementWarp(const cv::Size& rendered_size,
                                              const Display& display,
                                              const cv::Matx33d& camera_from_screen);

// One precomputed remap: screen pixel s shows the rendered image at camera_from_screen · s
// (bilinear), so the camera sees the rendered image in its own pixels. `camera_from_screen`
// is the geometric calibration (pixel centres at +0.5).
std::unique_ptr<ScreenWarp> MakeHomographyWarp(const cv::Size& screen_size,
                                               const cv::Matx33d& camera_from_screen);

struct RetryPolicy {
  int grabs_per_show = 3;  // grabs of one shown frame before showing it again
  int shows = 2;           // shows of a frame before it is dropped
  double grab_timeout_s = 2.0;
  bool verify_markers = true;  // decode the frame marker of each grab (needs markers enabled)
  double settle_s = 0;         // wait after Show() before triggering (screen response time)
  // A camera that went away is opened again, with waits doubling from 0.2 s to 2 s, for at most
  // this long; then the run ends with a camera fault (resumable). 0: never reopened.
  double reconnect_timeout_s = 30;
};

// Opens the bench's camera again, configured as before, after it went away (unplugged, power cut,
// crashed). Throws when it is not there (yet).
using CameraReopener = std::function<std::unique_ptr<Camera>()>;

// Display → camera. Owns both. The display's presentation must have markers enabled when
// `policy.verify_markers`.
// `reopen` (may be empty: a simulated camera, which cannot go away) opens the camera again when
// a grab finds it gone; the frame is then shown again, so a reconnection drops no frame unless
// the retry policy runs out.
std::unique_ptr<ImagePath> MakeDisplayCameraPath(std::unique_ptr<Display> display,
                                                 std::unique_ptr<Camera> camera,
                                                 std::unique_ptr<ScreenWarp> warp,
                                                 const RetryPolicy& policy,
                                                 bool main_thread,
                                                 CameraReopener reopen = {});

// A camera that sees a display's drive codes pixel for pixel (Display::LastFrame(), which a GLFW
// display fills when opened with a capture source): the bench without optics, for checking a
// bench setup end to end. Mono16 when the display is deeper than 8 bits, else Mono8.
std::unique_ptr<Camera> MakeScreenCamera(const Display& display);

}  // namespace celestim
