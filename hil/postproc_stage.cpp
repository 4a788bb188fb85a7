// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/postproc_stage.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/errors.h"
#include "core/json_reader.h"
#include "core/record_json.h"
#include "postproc/labels.h"
#include "postproc/transform.h"

namespace celestim {
namespace {

// Whether a path's transform says the acquired image is in rendered pixels.
bool IsIdentity(const nlohmann::json& transform) {
  if (!transform.is_object() || transform.value("type", "") != "homography") return false;
  const nlohmann::json& m = transform["image_from_rendered"];
  if (!m.is_array() || m.size() != 3) return false;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double expected = r == c ? 1.0 : 0.0;
      if (!m[r].is_array() || m[r].size() != 3 ||
          std::abs(m[r][c].get<double>() - expected) > 1e-12)
        return false;
    }
  }
  return true;
}

// The two cameras of a calibrated bench's transform (hil/stages.h, CameraHomographyTransform).
bool HasCameraModels(const nlohmann::json& transform) {
  return transform.is_object() && transform.contains("render_camera") &&
         transform.contains("image_camera");
}

}  // namespace

PipelineOptions ReadPostprocOptions(const JsonReader& node) {
  PipelineOptions o;
  if (const auto size = node.OptionalChild("output_size_px")) {
    if (size->value().is_array()) {
      const std::vector<double> wh = size->AsNumbers(2);
      o.output_width_px = static_cast<int>(wh[0]);
      o.output_height_px = static_cast<int>(wh[1]);
      if (wh[0] != o.output_width_px || wh[1] != o.output_height_px) {
        size->Fail("must be whole pixels");
      }
    } else {
      o.output_width_px = o.output_height_px = size->AsInt();
    }
  }
  if (const auto threshold = node.OptionalChild("threshold")) {
    o.blobs.threshold_method =
        ParseThresholdMethod(threshold->StringOr("method", "otsu"), threshold->ChildPath("method"));
    o.blobs.fixed_threshold = threshold->NumberOr("value", o.blobs.fixed_threshold);
    threshold->CheckAllKeysRead();
  }
  o.blobs.num_blobs = node.IntOr("num_blobs", o.blobs.num_blobs);
  o.blobs.connectivity = node.IntOr("connectivity", o.blobs.connectivity);
  o.blobs.min_blob_area_px = node.IntOr("min_blob_area_px", o.blobs.min_blob_area_px);
  o.gamma_policy = ParseGammaPolicy(node.StringOr("gamma_policy", GammaPolicyName(o.gamma_policy)),
                                    node.ChildPath("gamma_policy"));
  o.box_margin = node.NumberOr("box_margin", o.box_margin);
  o.padding = ParsePaddingPolicy(node.StringOr("padding", PaddingPolicyName(o.padding)),
                                 node.ChildPath("padding"));
  if (const auto background = node.OptionalChild("background")) {
    o.background =
        ParseBackgroundMode(background->StringOr("mode", BackgroundModeName(o.background)),
                            background->ChildPath("mode"));
    o.background_value = background->NumberOr("value", o.background_value);
    background->CheckAllKeysRead();
  }
  o.image_interpolation = ParseInterpolation(
      node.StringOr("image_interpolation", InterpolationName(o.image_interpolation)),
      node.ChildPath("image_interpolation"));
  node.CheckAllKeysRead();
  try {
    o.Check();
  } catch (const InputError& e) {
    node.Fail(e.what());
  }
  return o;
}

// A calibrated grab is the camera's view: rendered pixel p is at
// image_camera.Project(render_camera.Unproject(p)). Resampled there (bilinear), the image is in
// rendered pixels and the labels follow it; the transform says so.
void PostprocStage::ResampleIntoRenderedPixels(AcquiredImage& acquired) {
  const nlohmann::json& t = acquired.transform;
  const std::string key = t["render_camera"].dump() + t["image_camera"].dump();
  if (key != resample_key_) {
    const CameraModel render =
        ReadCameraIntrinsicsJson(JsonReader(t["render_camera"], "transform", "/render_camera"));
    const CameraModel image =
        ReadCameraIntrinsicsJson(JsonReader(t["image_camera"], "transform", "/image_camera"));
    resample_x_.create(render.height(), render.width(), CV_32FC1);
    resample_y_.create(render.height(), render.width(), CV_32FC1);
    for (int r = 0; r < render.height(); ++r) {
      for (int c = 0; c < render.width(); ++c) {
        const auto q = image.Project(render.Unproject({c + 0.5, r + 0.5}));
        resample_x_.at<float>(r, c) = q ? static_cast<float>(q->x() - 0.5) : -1e6f;
        resample_y_.at<float>(r, c) = q ? static_cast<float>(q->y() - 0.5) : -1e6f;
      }
    }
    resample_key_ = key;
  }
  cv::Mat resampled;
  cv::remap(acquired.image,
            resampled,
            resample_x_,
            resample_y_,
            cv::INTER_LINEAR,
            cv::BORDER_CONSTANT,
            0);
  acquired.image = resampled;
  nlohmann::json identity = {{"type", "homography"},
                             {"image_from_rendered", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                             {"convention", "pixel centres at +0.5"},
                             {"resampled_from_camera", t}};
  acquired.transform = std::move(identity);
}

PostprocStage::PostprocStage(const PipelineOptions& options, std::uint64_t seed)
    : options_(options), seed_(seed) {
  options_.Check();
}

void PostprocStage::Apply(const RenderedImage& rendered, AcquiredImage& acquired) {
  const double start_s = SteadyNowS();
  if (!IsIdentity(acquired.transform) && HasCameraModels(acquired.transform)) {
    ResampleIntoRenderedPixels(acquired);
  }
  if (!IsIdentity(acquired.transform)) {
    throw InputError(
        "postproc: the acquired image is not in rendered pixels (transform " +
        acquired.transform.dump() +
        "), so the labels cannot follow it; use a calibration folder or the noise model");
  }
  const BodyDetection detection = DetectBody(acquired.image, options_, workspace_);
  if (detection.Empty()) {
    throw FrameDropped("postproc: no body above the threshold " +
                       std::to_string(detection.threshold) + " in the acquired image");
  }
  const PostprocTransform transform =
      PlanTransform(detection, options_, PaddingKey{seed_, rendered.index, 0});
  cv::Mat image_s2;
  TransformImage(acquired.image, transform, workspace_, image_s2);
  nlohmann::json labels_s2;
  if (!rendered.l1.is_null()) {
    const PointLabels s0 = ReadL1PointLabels(
        rendered.l1, "L1 of sample " + std::to_string(rendered.index), transform.cob_s0_px);
    labels_s2 = PointLabelsToJson(PointLabelsS0ToS2(s0, transform));
  }
  acquired.image = image_s2;
  acquired.postproc = {{"transform", TransformToJson(transform)}, {"labels_s2", labels_s2}};
  acquired.timings_s["postproc"] = SteadyNowS() - start_s;
}

}  // namespace celestim
