// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// One image through the S0 → S1 → S2 pipeline of the CORTO paper (Section 2.5, Figure 12):
//   DetectBody     binarise, blob analysis, Γ and the CoB (once per image);
//   PlanTransform  γ and a random padding α → the PostprocTransform (once per repeat);
//   TransformImage crop S1 from S0 (background outside S0) and resize to M_u × M_v.
// The detection does not depend on the padding, so K repeats of one image detect once.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <utility>

#include "postproc/blobs.h"
#include "postproc/resample.h"
#include "postproc/transform.h"

namespace celestim {

// How γ follows from Γ. With g = gcd(M_u, M_v), the window is (M_u/g · t) × (M_v/g · t) for the
// smallest integer t that holds box_margin · Γ (t = γ for square outputs).
enum class GammaPolicy {
  kTight,             // that smallest t
  kMultipleOfOutput,  // t rounded up to a multiple of g: γ is a multiple of M, the resize an
                      // integer box filter
};

// Where the random padding may put Γ in the window.
enum class PaddingPolicy {
  // α is drawn only among the paddings whose window overlaps S0 the most: inside S0 whenever
  // γ ≤ N, so no background pixels are invented unless the window is larger than the image.
  kWithinImage,
  // The paper's literal range, α ~ U{0 … γ − Γ3} (and Γ4); the window may leave S0 near a border,
  // where it is filled with the background value.
  kUniform,
};

enum class BackgroundMode {
  kFixed,                // background_value
  kMedianBelowThreshold  // median of the pixels at or below the threshold (background_value if
                         // there are none)
};

// Names as written in the run record and accepted on the command line: "otsu"/"fixed",
// "tight"/"multiple_of_output", "within_image"/"uniform", "fixed"/"median_below_threshold".
// The parsers throw InputError naming `field` and the accepted names.
std::string ThresholdMethodName(ThresholdMethod method);
std::string GammaPolicyName(GammaPolicy policy);
std::string PaddingPolicyName(PaddingPolicy policy);
std::string BackgroundModeName(BackgroundMode mode);
ThresholdMethod ParseThresholdMethod(const std::string& name, const std::string& field);
GammaPolicy ParseGammaPolicy(const std::string& name, const std::string& field);
PaddingPolicy ParsePaddingPolicy(const std::string& name, const std::string& field);
BackgroundMode ParseBackgroundMode(const std::string& name, const std::string& field);

struct PipelineOptions {
  BlobOptions blobs;
  int output_width_px = 128;   // M_u
  int output_height_px = 128;  // M_v
  GammaPolicy gamma_policy = GammaPolicy::kTight;
  double box_margin = 1.0;  // γ ≥ box_margin × Γ, ≥ 1: room for padding along the long side too
  PaddingPolicy padding = PaddingPolicy::kWithinImage;
  BackgroundMode background = BackgroundMode::kFixed;
  double background_value = 0;  // image units
  Interpolation image_interpolation = Interpolation::kArea;
  // Throws InputError naming the field.
  void Check() const;
};

// What DetectBody found in an S0 image.
struct BodyDetection {
  int width_px = 0, height_px = 0;  // N_u, N_v
  double threshold = 0;
  double background_value = 0;  // as used for the CoB and the padding (rounded for integers)
  BlobGroup blobs;
  bool Empty() const { return blobs.Empty(); }
};

// The random stream of one padding draw (core/random.h), so that each repeat of each sample has
// its own reproducible α.
struct PaddingKey {
  std::uint64_t seed = 0;
  std::uint64_t sample = 0;
  int repeat = 0;
};

// Reusable buffers for a stream of images.
struct PipelineWorkspace {
  BlobWorkspace blobs;
  cv::Mat s1;  // padded S1 window when it leaves S0
  ResampleScratch resample;
  cv::Mat coverage_s1;  // label maps: pixels on a body
};

// Throws InputError for an unusable image (postproc/blobs.h: CheckPostprocImage) or options.
// An image without foreground gives an empty detection.
BodyDetection DetectBody(const cv::Mat& image,
                         const PipelineOptions& options,
                         PipelineWorkspace& workspace);

// γ_u, γ_v for a box Γ (GammaPolicy). Throws InputError when it would exceed 2^20 pixels.
std::pair<int, int> WindowSize(const PixelBox& box, const PipelineOptions& options);

// γ and α for a detection. Throws InputError when the detection is empty.
PostprocTransform PlanTransform(const BodyDetection& detection,
                                const PipelineOptions& options,
                                const PaddingKey& key);

// S0 image → S2 image (same type as the input).
void TransformImage(const cv::Mat& image_s0,
                    const PostprocTransform& transform,
                    PipelineWorkspace& workspace,
                    cv::Mat& image_s2);

// The three steps at once, for one repeat.
struct ProcessedImage {
  PostprocTransform transform;
  cv::Mat image_s2;
};
ProcessedImage ProcessImage(const cv::Mat& image_s0,
                            const PipelineOptions& options,
                            const PaddingKey& key);

}  // namespace celestim
