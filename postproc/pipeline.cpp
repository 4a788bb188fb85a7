// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/pipeline.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numeric>
#include <string>

#include "core/errors.h"
#include "core/random.h"

namespace celestim {
namespace {

constexpr int kMaxOutputPx = 1 << 15;
constexpr std::int64_t kMaxWindowPx = 1 << 20;

// Saturates and rounds a value to what an integer image can hold.
double RepresentableValue(double value, int depth) {
  if (depth == CV_8U) return std::clamp(std::round(value), 0.0, 255.0);
  if (depth == CV_16U) return std::clamp(std::round(value), 0.0, 65535.0);
  return value;
}

// Smallest integer t ≥ 1 with t · unit ≥ margin · length.
std::int64_t UnitsToHold(int length_px, double margin, int unit) {
  // The small tolerance keeps margin = 1 exact against rounding in margin · length.
  const double units = std::ceil(margin * length_px / unit - 1e-9);
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(units));
}

// The α that the padding policy allows along one axis: [lo, hi] with 0 ≤ lo ≤ hi ≤ γ − length.
std::pair<int, int> PaddingRange(
    int start, int length, int gamma, int image_size, PaddingPolicy policy) {
  if (policy == PaddingPolicy::kUniform) return {0, gamma - length};
  // Window origins o = start − α that overlap the image the most: inside it when γ ≤ N,
  // covering it when γ > N; intersected with the origins that keep Γ in the window.
  const int origin_lo = std::max(start + length - gamma, std::min(0, image_size - gamma));
  const int origin_hi = std::min(start, std::max(0, image_size - gamma));
  return {start - origin_hi, start - origin_lo};
}

// Uniform integer in [lo, hi].
int DrawInteger(SampleStream& stream, int lo, int hi) {
  const double span = static_cast<double>(hi - lo) + 1.0;
  const int offset = static_cast<int>(std::floor(stream.Next() * span));
  return lo + std::min(offset, hi - lo);
}

template <typename Enum>
Enum ParseName(const std::string& name,
               const std::string& field,
               std::initializer_list<Enum> values,
               std::string (*to_name)(Enum)) {
  std::string accepted;
  for (Enum value : values) {
    if (to_name(value) == name) return value;
    accepted += (accepted.empty() ? "" : ", ") + to_name(value);
  }
  throw InputError(field + ": unknown value '" + name + "' (expected " + accepted + ")");
}

}  // namespace

std::string ThresholdMethodName(ThresholdMethod method) {
  return method == ThresholdMethod::kOtsu ? "otsu" : "fixed";
}

std::string GammaPolicyName(GammaPolicy policy) {
  return policy == GammaPolicy::kTight ? "tight" : "multiple_of_output";
}

std::string PaddingPolicyName(PaddingPolicy policy) {
  return policy == PaddingPolicy::kWithinImage ? "within_image" : "uniform";
}

std::string BackgroundModeName(BackgroundMode mode) {
  return mode == BackgroundMode::kFixed ? "fixed" : "median_below_threshold";
}

ThresholdMethod ParseThresholdMethod(const std::string& name, const std::string& field) {
  return ParseName(
      name, field, {ThresholdMethod::kOtsu, ThresholdMethod::kFixed}, &ThresholdMethodName);
}

GammaPolicy ParseGammaPolicy(const std::string& name, const std::string& field) {
  return ParseName(
      name, field, {GammaPolicy::kTight, GammaPolicy::kMultipleOfOutput}, &GammaPolicyName);
}

PaddingPolicy ParsePaddingPolicy(const std::string& name, const std::string& field) {
  return ParseName(
      name, field, {PaddingPolicy::kWithinImage, PaddingPolicy::kUniform}, &PaddingPolicyName);
}

BackgroundMode ParseBackgroundMode(const std::string& name, const std::string& field) {
  return ParseName(name,
                   field,
                   {BackgroundMode::kFixed, BackgroundMode::kMedianBelowThreshold},
                   &BackgroundModeName);
}

void PipelineOptions::Check() const {
  blobs.Check();
  if (output_width_px < 1 || output_width_px > kMaxOutputPx) {
    throw InputError("postproc: output_width_px: must be in [1, 32768]");
  }
  if (output_height_px < 1 || output_height_px > kMaxOutputPx) {
    throw InputError("postproc: output_height_px: must be in [1, 32768]");
  }
  if (!(box_margin >= 1.0 && box_margin <= 100.0)) {
    throw InputError("postproc: box_margin: must be in [1, 100]");
  }
  if (!std::isfinite(background_value)) {
    throw InputError("postproc: background_value: must be finite");
  }
}

BodyDetection DetectBody(const cv::Mat& image,
                         const PipelineOptions& options,
                         PipelineWorkspace& ws) {
  options.Check();
  CheckPostprocImage(image, "postproc input");
  BodyDetection detection;
  detection.width_px = image.cols;
  detection.height_px = image.rows;
  const bool otsu = options.blobs.threshold_method == ThresholdMethod::kOtsu;
  const bool median = options.background == BackgroundMode::kMedianBelowThreshold;
  if (otsu || median) ws.blobs.histogram.Build(image);
  detection.threshold = otsu ? ws.blobs.histogram.OtsuThreshold() : options.blobs.fixed_threshold;
  const double background =
      median ? ws.blobs.histogram.MedianAtOrBelow(detection.threshold, options.background_value)
             : options.background_value;
  detection.background_value = RepresentableValue(background, image.depth());
  detection.blobs =
      FindBlobs(image, detection.threshold, detection.background_value, options.blobs, ws.blobs);
  return detection;
}

std::pair<int, int> WindowSize(const PixelBox& box, const PipelineOptions& options) {
  const int g = std::gcd(options.output_width_px, options.output_height_px);
  const int unit_u = options.output_width_px / g, unit_v = options.output_height_px / g;
  std::int64_t t = std::max(UnitsToHold(box.width_px, options.box_margin, unit_u),
                            UnitsToHold(box.height_px, options.box_margin, unit_v));
  if (options.gamma_policy == GammaPolicy::kMultipleOfOutput) t = (t + g - 1) / g * g;
  const std::int64_t gamma_u = unit_u * t, gamma_v = unit_v * t;
  if (gamma_u > kMaxWindowPx || gamma_v > kMaxWindowPx) {
    throw InputError("postproc: box_margin: the S1 window would exceed 2^20 pixels (" +
                     std::to_string(gamma_u) + " × " + std::to_string(gamma_v) + ")");
  }
  return {static_cast<int>(gamma_u), static_cast<int>(gamma_v)};
}

PostprocTransform PlanTransform(const BodyDetection& detection,
                                const PipelineOptions& options,
                                const PaddingKey& key) {
  options.Check();
  if (detection.Empty()) {
    throw InputError("postproc: no pixel above the threshold " +
                     std::to_string(detection.threshold) +
                     ": the image is all background, there is no body to crop");
  }
  PostprocTransform t;
  t.source_width_px = detection.width_px;
  t.source_height_px = detection.height_px;
  t.box = detection.blobs.box;
  std::tie(t.gamma_u_px, t.gamma_v_px) = WindowSize(t.box, options);
  t.output_width_px = options.output_width_px;
  t.output_height_px = options.output_height_px;
  const auto [lo_u, hi_u] =
      PaddingRange(t.box.u_px, t.box.width_px, t.gamma_u_px, t.source_width_px, options.padding);
  const auto [lo_v, hi_v] =
      PaddingRange(t.box.v_px, t.box.height_px, t.gamma_v_px, t.source_height_px, options.padding);
  SampleStream stream(key.seed, key.sample, static_cast<std::uint64_t>(key.repeat));
  t.alpha_u_px = DrawInteger(stream, lo_u, hi_u);
  t.alpha_v_px = DrawInteger(stream, lo_v, hi_v);
  t.cob_s0_px = detection.blobs.cob_px;
  t.background_value = detection.background_value;
  t.padded = t.OriginUPx() < 0 || t.OriginVPx() < 0 ||
             t.OriginUPx() + t.gamma_u_px > t.source_width_px ||
             t.OriginVPx() + t.gamma_v_px > t.source_height_px;
  t.interpolation = options.image_interpolation;
  t.threshold = detection.threshold;
  t.seed = key.seed;
  t.sample = key.sample;
  t.repeat = key.repeat;
  t.Check();
  return t;
}

void TransformImage(const cv::Mat& image_s0,
                    const PostprocTransform& transform,
                    PipelineWorkspace& ws,
                    cv::Mat& image_s2) {
  if (image_s0.cols != transform.source_width_px || image_s0.rows != transform.source_height_px) {
    throw InputError("postproc: image is " + std::to_string(image_s0.cols) + " × " +
                     std::to_string(image_s0.rows) + " px, the transform was made for " +
                     std::to_string(transform.source_width_px) + " × " +
                     std::to_string(transform.source_height_px));
  }
  const cv::Mat s1 = CropS1(image_s0, transform, transform.background_value, ws.s1);
  ResizeS1ToS2(s1,
               {transform.output_width_px, transform.output_height_px},
               transform.interpolation,
               image_s2);
}

ProcessedImage ProcessImage(const cv::Mat& image_s0,
                            const PipelineOptions& options,
                            const PaddingKey& key) {
  PipelineWorkspace workspace;
  const BodyDetection detection = DetectBody(image_s0, options, workspace);
  ProcessedImage result;
  result.transform = PlanTransform(detection, options, key);
  TransformImage(image_s0, result.transform, workspace, result.image_s2);
  return result;
}

}  // namespace celestim
