// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Moving pixels S0 → S1 → S2. Every resize here maps pixel EDGES to pixel edges, X2 = s · X1 in
// celestim's continuous coordinates (OpenCV's x2 + 0.5 = (x1 + 0.5) · s for its resize modes), so
// the point transforms of PostprocTransform say exactly where content lands. OpenCV's own
// INTER_NEAREST is off by half a pixel (it takes floor(x2 / s)); ResizeNearest replaces it.

#include <opencv2/core.hpp>

#include "postproc/transform.h"

namespace celestim {

// The S1 window of `source` (origin o = Γ − α, size γ): a view into `source` when the window lies
// inside it, else `storage` filled with `pad_value` where the window leaves `source` (saturated
// to the type of integer images) and with the source pixels elsewhere.
cv::Mat CropS1(const cv::Mat& source,
               const PostprocTransform& transform,
               double pad_value,
               cv::Mat& storage);

// Resamples S1 (any type; γ_u × γ_v) to `size` (M_u × M_v) with `interpolation`.
void ResizeS1ToS2(const cv::Mat& s1, cv::Size size, Interpolation interpolation, cv::Mat& s2);

// The S1 pixel containing each S2 pixel centre: col1 = ⌊(col2 + ½) γ/M⌋ in integer arithmetic.
// Copies values unchanged (any type and channel count), so class maps keep only their classes.
void ResizeNearest(const cv::Mat& src, cv::Size size, cv::Mat& dst);

// What a float map's values are, for averaging.
enum class ValueKind {
  kScalar,      // plain average per channel (depth, angles that do not wrap, body_xyz)
  kAngle,       // single channel in radians that wraps at ±π (longitude): circular mean
  kUnitVector,  // three channels of a unit vector (normals): averaged, then renormalised
};

// Resamples a float map (CV_32FC1 or CV_32FC3) averaging only the pixels flagged nonzero in
// `valid` (CV_8UC1, same size): the weighted sum of valid values divided by the summed weight of
// valid pixels, with the area or bilinear weights of ResizeS1ToS2. So a depth map is never
// blended with the background's 0 along the limb. S2 pixels whose valid weight is below 1e-3 are
// 0 (the background value of celestim's float maps). `scratch` is reused between calls.
struct ResampleScratch {
  cv::Mat weighted;  // S1: values × valid, and valid
  cv::Mat resized;   // the same in S2
};
void ResizeValid(const cv::Mat& src,
                 const cv::Mat& valid,
                 cv::Size size,
                 Interpolation interpolation,
                 ValueKind kind,
                 cv::Mat& dst,
                 ResampleScratch& scratch);

}  // namespace celestim
