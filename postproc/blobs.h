// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Finding the body in an S0 image (CORTO paper, Section 2.5): binarise with Otsu's method or a
// fixed threshold, label connected components, and group the N largest into one bounding box Γ.
// The centre of brightness (CoB) stored in the Transform is measured here, over the grouped blobs.
//
// Components are found on runs of foreground pixels (one run per row for a compact body) joined
// by union-find, so no label image is written: a 2048² image costs one pass over its pixels.
//
// Images are single-channel CV_8U, CV_16U or CV_32F; values are used in the image's own units
// (digital numbers, or the float values). Foreground is value > threshold.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "postproc/transform.h"

namespace celestim {

enum class ThresholdMethod { kOtsu, kFixed };

struct BlobOptions {
  ThresholdMethod threshold_method = ThresholdMethod::kOtsu;
  double fixed_threshold = 0;  // kFixed: image units
  int num_blobs = 1;           // N: the largest components grouped into Γ
  int connectivity = 8;        // 4 or 8
  int min_blob_area_px = 1;    // smaller components (noise specks) are never grouped
  // Throws InputError naming the field.
  void Check() const;
};

// Throws InputError naming `what` unless `image` is a non-empty single-channel CV_8U, CV_16U or
// CV_32F image with finite values.
void CheckPostprocImage(const cv::Mat& image, const std::string& what);

// Grey-level histogram: one bin per value for 8/16-bit images, 4096 bins over [min, max] for
// float images. Build() reuses its storage.
class IntensityHistogram {
 public:
  void Build(const cv::Mat& image);
  // Otsu's threshold: maximises the between-class variance of {≤ t} and {> t}; over a run of
  // equal maxima (empty bins between two populations) the middle of the run is taken, so a clean
  // two-level image splits half-way. A constant image gives its value (no foreground).
  double OtsuThreshold() const;
  // Median of the pixels at or below `threshold` (exact for integer images, to a bin for float
  // ones); `fallback` when there are none.
  double MedianAtOrBelow(double threshold, double fallback) const;

 private:
  double ValueOfBin(std::size_t bin) const {
    return lower_ + bin_width_ * static_cast<double>(bin);
  }
  double lower_ = 0, bin_width_ = 1;
  bool integer_ = true;
  std::vector<std::uint64_t> counts_;
};

struct Blob {
  int id = 0;  // index of the component's first run in raster order
  PixelBox box;
  std::int64_t area_px = 0;
};

struct BlobGroup {
  double threshold = 0;
  double background_value = 0;  // subtracted from the CoB weights
  int num_components = 0;       // foreground components of at least min_blob_area_px
  std::vector<Blob> blobs;      // the grouped ones, largest first (ties: raster order)
  PixelBox box;                 // Γ, the union of their boxes; zero when empty
  std::int64_t area_px = 0;     // pixels of the grouped blobs
  // Centroid of the grouped blobs' pixels weighted by (value − background_value)⁺, pixel centres
  // at +0.5; the plain centroid of those pixels when every weight is zero.
  Eigen::Vector2d cob_px = Eigen::Vector2d::Zero();
  bool Empty() const { return blobs.empty(); }
};

// A horizontal run of foreground pixels, columns [begin, end) of one row.
struct ForegroundRun {
  int row = 0;
  int begin = 0;
  int end = 0;
};

// Per-component sums, indexed by the component's first run.
struct ComponentStats {
  std::int64_t area_px = 0;
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // inclusive pixel bounds
};

// Reusable buffers, so that processing a stream of same-size images allocates nothing.
struct BlobWorkspace {
  IntensityHistogram histogram;
  std::vector<ForegroundRun> runs;
  std::vector<int> parent;  // union-find over runs; the root is the smallest run index
  std::vector<ComponentStats> stats;
  std::vector<int> order;
  std::vector<unsigned char> grouped;
};

// Binarises `image` at `threshold`, labels components and groups the N largest. An image with
// no foreground gives an empty group (not an error: the caller decides).
BlobGroup FindBlobs(const cv::Mat& image,
                    double threshold,
                    double background_value,
                    const BlobOptions& options,
                    BlobWorkspace& workspace);

}  // namespace celestim
