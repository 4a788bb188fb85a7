// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Frame markers: a coded patch drawn in a corner of the screen so that the camera side can tell
// which frame an exposure saw.
//
// Layout: kMarkerCols × kMarkerRows square cells. The outer ring alternates white and black
// (white at the top-left cell); it gives the decoder the white and black levels in the camera
// image, whatever the exposure, gain, black level or vignetting. The inner 12 × 8 cells hold 48
// bits, row by row, each bit as a horizontal pair of complementary cells (white-black = 1,
// black-white = 0): a bit is read by comparing two neighbouring cells, not by a global
// threshold, and a pair that is neither (blur, an exposure straddling two frames, an occluded
// patch) is reported as ambiguous instead of being guessed. Bits 0–31 are the frame id (most
// significant first), bits 32–47 its CRC-16/CCITT-FALSE, so a misread is detected.

#include <array>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "display/presentation.h"

namespace celestim {

constexpr int kMarkerCols = 14;
constexpr int kMarkerRows = 10;
constexpr int kMarkerCells = kMarkerCols * kMarkerRows;

// Cells of the marker of `frame_id`, row-major from the top-left cell; true = white.
std::array<bool, kMarkerCells> MarkerCells(std::uint32_t frame_id);

// The patch on a screen of `screen_size` pixels (throws InputError when it does not fit).
cv::Rect MarkerRect(const cv::Size& screen_size, const FrameMarkerOptions& options);

// Draws the marker of `frame_id` into `screen` (CV_8UC1, CV_16UC1 or CV_32FC1) with cell values
// `white` and `black`.
void DrawFrameMarker(cv::Mat& screen,
                     const cv::Rect& patch,
                     std::uint32_t frame_id,
                     double white,
                     double black = 0.0);

enum class MarkerStatus {
  kOk,
  kNoMarker,          // the ring is not there (or too little contrast)
  kAmbiguousBit,      // a bit pair has no clear order: blur, straddled exposure, occlusion
  kChecksumMismatch,  // every bit read, but the CRC does not match: a misread
};

struct MarkerDecodeResult {
  MarkerStatus status = MarkerStatus::kNoMarker;
  std::uint32_t frame_id = 0;  // valid when status == kOk
  double white_level = 0;      // mean of the white ring cells, in image units
  double black_level = 0;
  // Smallest |difference| of a bit pair as a fraction of white − black (1 for a perfect image).
  double min_bit_contrast = 0;

  bool ok() const { return status == MarkerStatus::kOk; }
  std::string Describe() const;
};

// Decodes a marker in a single-channel image (CV_8U, CV_16U or CV_32F). `marker_to_image` maps
// marker coordinates in cell units — (0, 0) the patch's top-left corner, (kMarkerCols,
// kMarkerRows) its bottom-right corner — to image pixel coordinates (pixel centres at +0.5), e.g.
// through the screen → camera homography of the bench. Each cell is the mean of 3 × 3 bilinear
// samples spread over ±`sample_spread` of a cell around its centre.
MarkerDecodeResult DecodeFrameMarker(const cv::Mat& image,
                                     const std::function<cv::Point2d(cv::Point2d)>& marker_to_image,
                                     double sample_spread = 0.25);

// The same for an axis-aligned patch: `patch` in image pixels (e.g. MarkerRect() on a read-back
// screen, or scaled to a camera image).
MarkerDecodeResult DecodeFrameMarker(const cv::Mat& image,
                                     const cv::Rect2d& patch,
                                     double sample_spread = 0.25);

}  // namespace celestim
