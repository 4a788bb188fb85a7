// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_steps.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/random.h"
#include "noise/kernels.h"
#include "noise/random_variates.h"
#include "noise/working_image.h"

namespace celestim {
namespace {

std::string NumberText(double value) {
  std::ostringstream text;
  text << std::setprecision(10) << value;
  return text.str();
}

// Written as `lo <= v && v <= hi` so that NaN fails.
bool InClosed(double v, double lo, double hi) { return lo <= v && v <= hi; }

void Require(bool ok, const char* step, const char* field, const std::string& problem, double v) {
  if (!ok) throw OptionError(step, field, problem, NumberText(v));
}

// A track length range [min, max] in px, its ends named by their JSON Pointer below the field.
void RequireLengthRange(const char* step, double min_px, double max_px) {
  Require(InClosed(min_px, 0, 1e5), step, "length_px/0", "must be in [0, 1e5]", min_px);
  Require(InClosed(max_px, min_px, 1e5),
          step,
          "length_px/1",
          "must be in [minimum length, 1e5]",
          max_px);
}

// Largest blur σ and motion length accepted: kernels stay below ~4000 taps.
constexpr double kMaxSigmaPx = 1000;
constexpr double kMaxMotionLengthPx = 1000;
constexpr int kMaxFilterSize = 4001;

bool IsValidFilterSize(int size) { return size == 0 || (size % 2 == 1 && size <= kMaxFilterSize); }

// ---- Generic noise bodies, one per type: a row at a time, its own stream ----------------

void GaussianRow(
    float* row, int cols, SampleStream& stream, double offset, double scale, double fs) {
  for (int c = 0; c < cols; ++c) {
    const double v = row[c] + offset + scale * StandardNormal(stream);
    row[c] = static_cast<float>(std::clamp(v, 0.0, fs));
  }
}

void SaltPepperRow(
    float* row, int cols, SampleStream& stream, double pepper, double any, double fs) {
  for (int c = 0; c < cols; ++c) {
    // MATLAB: u < d/2 → 0, d/2 ≤ u < d → 1, with one uniform per pixel.
    const double u = stream.Next();
    if (u < pepper) {
      row[c] = 0;
    } else if (u < any) {
      row[c] = static_cast<float>(fs);
    }
  }
}

void SpeckleRow(float* row, int cols, SampleStream& stream, double spread, double fs) {
  for (int c = 0; c < cols; ++c) {
    const double v = row[c] + spread * row[c] * (stream.Next() - 0.5);
    row[c] = static_cast<float>(std::clamp(v, 0.0, fs));
  }
}

void PoissonRow(float* row, int cols, SampleStream& stream, double counts_per_value, double fs) {
  for (int c = 0; c < cols; ++c) {
    const double k = Poisson(stream, std::max(0.0, double(row[c])) * counts_per_value);
    row[c] = static_cast<float>(std::clamp(k / counts_per_value, 0.0, fs));
  }
}

double PoissonCountsAtFullScale(const WorkingImage& image, const GenericNoiseOptions& options) {
  if (options.counts_at_full_scale > 0) return options.counts_at_full_scale;
  // MATLAB's imnoise scales a floating-point image to counts before drawing: 1e12 for double,
  // 1e6 for single. celestim's float images are single precision (CV_32F).
  return image.IsInteger() ? image.full_scale : 1e6;
}

// ---- Gamma ------------------------------------------------------------------------------

double Adjust(double x, const GammaOptions& o) {
  const double t = (std::clamp(x, o.low_in, o.high_in) - o.low_in) / (o.high_in - o.low_in);
  return o.low_out + (o.high_out - o.low_out) * std::pow(t, o.gamma);
}

// ---- Radiation lines: capsule rasteriser ------------------------------------------------

struct Interval {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool Empty() const { return !(lo <= hi); }
  void Unite(double l, double h) {
    if (!(l <= h)) return;
    lo = std::min(lo, l);
    hi = std::max(hi, h);
  }
};

// The x for which lower ≤ coef·x + constant ≤ upper.
Interval SolveLinear(double coef, double constant, double lower, double upper) {
  Interval result;
  if (std::abs(coef) < 1e-12) {
    if (lower <= constant && constant <= upper) {
      result.lo = -std::numeric_limits<double>::infinity();
      result.hi = std::numeric_limits<double>::infinity();
    }
    return result;
  }
  const double a = (lower - constant) / coef;
  const double b = (upper - constant) / coef;
  result.lo = std::min(a, b);
  result.hi = std::max(a, b);
  return result;
}

// x range of the capsule {p : distance(p, segment ab) ≤ h} on the horizontal line at height y.
// The capsule is convex, so the union of its body and end disks there is one interval.
Interval CapsuleSpan(const cv::Point2d& a, const cv::Point2d& b, double h, double y) {
  Interval span;
  for (const cv::Point2d& end : {a, b}) {
    const double dy = y - end.y;
    if (std::abs(dy) <= h) {
      const double w = std::sqrt(h * h - dy * dy);
      span.Unite(end.x - w, end.x + w);
    }
  }
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  if (length > 0) {
    const double ux = (b.x - a.x) / length;
    const double uy = (b.y - a.y) / length;
    // along = (x − a.x)·ux + (y − a.y)·uy ∈ [0, L]; across = −(x − a.x)·uy + (y − a.y)·ux ∈ [−h, h]
    const Interval along = SolveLinear(ux, -a.x * ux + (y - a.y) * uy, 0, length);
    const Interval across = SolveLinear(-uy, a.x * uy + (y - a.y) * ux, -h, h);
    span.Unite(std::max(along.lo, across.lo), std::min(along.hi, across.hi));
  }
  return span;
}

// Sets every pixel whose centre (c + ½, r + ½) lies within h of segment ab.
void DrawCapsule(cv::Mat& values, const cv::Point2d& a, const cv::Point2d& b, double h, float v) {
  const double y_min = std::min(a.y, b.y) - h;
  const double y_max = std::max(a.y, b.y) + h;
  const int r_begin = std::max(0, static_cast<int>(std::ceil(y_min - 0.5)));
  const int r_end = std::min(values.rows - 1, static_cast<int>(std::floor(y_max - 0.5)));
  for (int r = r_begin; r <= r_end; ++r) {
    const Interval span = CapsuleSpan(a, b, h, r + 0.5);
    if (span.Empty()) continue;
    const double c_lo = std::max(0.0, std::ceil(span.lo - 0.5));
    const double c_hi = std::min(values.cols - 1.0, std::floor(span.hi - 0.5));
    float* row = values.ptr<float>(r);
    for (int c = static_cast<int>(c_lo); c <= static_cast<int>(c_hi); ++c) row[c] = v;
  }
}

float ValueInUnits(const WorkingImage& image, double intensity) {
  const double v = intensity * image.full_scale;
  return image.IsInteger() ? RoundAndSaturate(v, image.full_scale) : static_cast<float>(v);
}

std::vector<int> DistinctLines(std::uint64_t seed, std::uint64_t tag, int k, int n) {
  SampleStream stream(seed, tag, 0);
  std::vector<int> lines;
  for (const std::uint64_t i : DistinctIndices(stream, k, n)) lines.push_back(static_cast<int>(i));
  return lines;
}

template <typename Body>
cv::Mat RunOnCopy(const cv::Mat& image, const char* step, Body body) {
  CheckNoiseImage(image, step);
  WorkingImage working = ToWorking(image);
  body(working);
  return FromWorking(working);
}

}  // namespace

OptionError::OptionError(const std::string& step,
                         std::string field,
                         std::string problem,
                         const std::string& value_text)
    : InputError(step + "." + field + ": " + problem + " (value: " + value_text + ")"),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

bool IsNoiseImageType(int type) { return type == CV_8UC1 || type == CV_16UC1 || type == CV_32FC1; }

void CheckNoiseImage(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw InputError(what + ": empty image");
  if (!IsNoiseImageType(image.type())) {
    throw InputError(what + ": expected a grayscale 8-bit, 16-bit or float32 image, got " +
                     std::to_string(image.channels()) + " channel(s) of depth " +
                     std::to_string(image.depth()) + " (OpenCV type " +
                     std::to_string(image.type()) + ")");
  }
}

double FullScaleOfType(int type) {
  if (type == CV_8UC1) return 255.0;
  if (type == CV_16UC1) return 65535.0;
  return 1.0;
}

// ---- Working image ----------------------------------------------------------------------

WorkingImage ToWorking(const cv::Mat& image) {
  WorkingImage working;
  working.type = image.type();
  working.full_scale = FullScaleOfType(image.type());
  image.convertTo(working.values, CV_32F);
  return working;
}

cv::Mat FromWorking(const WorkingImage& image) {
  cv::Mat result;
  image.values.convertTo(result, image.type);
  return result;
}

void QuantizeInPlace(WorkingImage& image) {
  if (!image.IsInteger()) return;
  const double fs = image.full_scale;
  ParallelRows(image.values.rows, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      float* row = image.values.ptr<float>(r);
      for (int c = 0; c < image.values.cols; ++c) row[c] = RoundAndSaturate(row[c], fs);
    }
  });
}

void ParallelRows(int rows, const std::function<void(int, int)>& body) {
  tbb::parallel_for(
      tbb::blocked_range<int>(0, rows, 16),
      [&](const tbb::blocked_range<int>& range) { body(range.begin(), range.end()); });
}

// ---- Options ----------------------------------------------------------------------------

int GaussianBlurOptions::Rows() const {
  return filter_rows > 0 ? filter_rows : DefaultGaussianFilterSize(sigma_vertical_px);
}

int GaussianBlurOptions::Cols() const {
  return filter_cols > 0 ? filter_cols : DefaultGaussianFilterSize(sigma_horizontal_px);
}

void GaussianBlurOptions::Check() const {
  for (const double sigma : {sigma_vertical_px, sigma_horizontal_px}) {
    Require(InClosed(sigma, 0, kMaxSigmaPx),
            "gaussian_blur",
            "sigma_px",
            "must be in [0, 1000]",
            sigma);
  }
  for (const int size : {filter_rows, filter_cols}) {
    Require(IsValidFilterSize(size),
            "gaussian_blur",
            "filter_size_px",
            "must be an odd number of pixels up to 4001 (0: 2·ceil(2σ) + 1)",
            size);
  }
}

void MotionBlurOptions::Check() const {
  Require(InClosed(length_px, 0, kMaxMotionLengthPx),
          "motion_blur",
          "length_px",
          "must be in [0, 1000]",
          length_px);
  Require(std::isfinite(angle_deg), "motion_blur", "angle_deg", "must be finite", angle_deg);
}

bool GenericNoiseOptions::IsIdentity() const {
  switch (type) {
    case GenericNoiseType::kGaussian:
      return mean == 0 && variance == 0;
    case GenericNoiseType::kSaltPepper:
      return density == 0;
    case GenericNoiseType::kSpeckle:
      return variance == 0;
    case GenericNoiseType::kPoisson:
      return false;
  }
  return false;
}

void GenericNoiseOptions::Check() const {
  const char* step = "generic_noise";
  Require(InClosed(mean, -1, 1), step, "mean", "must be in [-1, 1]", mean);
  Require(InClosed(variance, 0, 1), step, "variance", "must be in [0, 1]", variance);
  Require(InClosed(density, 0, 1), step, "density", "must be in [0, 1]", density);
  Require(InClosed(salt_fraction, 0, 1), step, "salt_fraction", "must be in [0, 1]", salt_fraction);
  Require(InClosed(counts_at_full_scale, 0, 1e15),
          step,
          "counts_at_full_scale",
          "must be in [0, 1e15] (0: MATLAB's rule)",
          counts_at_full_scale);
}

bool GammaOptions::IsIdentity() const {
  return gamma == 1 && low_in == 0 && high_in == 1 && low_out == 0 && high_out == 1;
}

void GammaOptions::Check() const {
  Require(gamma > 0 && gamma <= 100, "gamma", "gamma", "must be in (0, 100]", gamma);
  Require(InClosed(low_in, 0, 1) && InClosed(high_in, 0, 1),
          "gamma",
          "input_range",
          "must lie in [0, 1]",
          InClosed(low_in, 0, 1) ? high_in : low_in);
  Require(low_in < high_in, "gamma", "input_range", "needs low < high", high_in);
  Require(InClosed(low_out, 0, 1) && InClosed(high_out, 0, 1),
          "gamma",
          "output_range",
          "must lie in [0, 1]",
          InClosed(low_out, 0, 1) ? high_out : low_out);
}

void BrightnessOptions::Check() const {
  Require(InClosed(gain, 0, 1e6), "brightness", "gain", "must be in [0, 1e6]", gain);
}

void DeadPixelsOptions::Check() const {
  Require(count >= 0, "dead_pixels", "count", "must be ≥ 0", count);
  for (const cv::Point& p : pixels) {
    Require(p.x >= 0 && p.y >= 0,
            "dead_pixels",
            "pixels",
            "coordinates must be ≥ 0",
            std::min(p.x, p.y));
  }
  Require(InClosed(value, 0, 1), "dead_pixels", "value", "must be in [0, 1]", value);
}

void DeadBucketsOptions::Check() const {
  Require(rows >= 0, "dead_buckets", "rows", "must be ≥ 0", rows);
  Require(columns >= 0, "dead_buckets", "columns", "must be ≥ 0", columns);
  Require(random >= 0, "dead_buckets", "random", "must be ≥ 0", random);
  Require(InClosed(row_probability, 0, 1),
          "dead_buckets",
          "row_probability",
          "must be in [0, 1]",
          row_probability);
  Require(InClosed(value, 0, 1), "dead_buckets", "value", "must be in [0, 1]", value);
}

void BloomingOptions::Check() const {
  Require(
      InClosed(sigma_px, 0, kMaxSigmaPx), "blooming", "sigma_px", "must be in [0, 1000]", sigma_px);
  Require(threshold > 0 && threshold <= 1, "blooming", "threshold", "must be in (0, 1]", threshold);
  Require(InClosed(amplitude, 0, 1), "blooming", "amplitude", "must be in [0, 1]", amplitude);
}

void CosmicRayOptions::Check() const {
  const char* step = "cosmic_rays";
  Require(InClosed(rate_per_cm2_s, 0, 1e9),
          step,
          "rate_per_cm2_s",
          "must be in [0, 1e9]",
          rate_per_cm2_s);
  Require(pixel_pitch_um > 0 && pixel_pitch_um <= 1e4,
          step,
          "pixel_pitch_um",
          "must be in (0, 1e4]",
          pixel_pitch_um);
  RequireLengthRange(step, length_min_px, length_max_px);
  Require(InClosed(charge_e_per_px, 0, 1e9),
          step,
          "charge_e_per_px",
          "must be in [0, 1e9]",
          charge_e_per_px);
}

void PixelDefectOptions::Check() const {
  if (!dead.empty() && dead.type() != CV_8UC1) {
    throw OptionError(
        "pixel_defects", "dead_map", "must be an 8-bit single-channel mask", dead_map_file);
  }
  if (!hot_e_per_s.empty()) {
    if (hot_e_per_s.type() != CV_32FC1) {
      throw OptionError("pixel_defects", "hot_map", "must be a single-channel map", hot_map_file);
    }
    double lo = 0, hi = 0;
    cv::minMaxLoc(hot_e_per_s, &lo, &hi);
    if (!(lo >= 0) || !std::isfinite(hi)) {
      throw OptionError(
          "pixel_defects", "hot_map", "must hold finite values ≥ 0 (e⁻/s)", hot_map_file);
    }
  }
  if (!dead.empty() && !hot_e_per_s.empty() && dead.size() != hot_e_per_s.size()) {
    throw OptionError("pixel_defects", "hot_map", "must have the dead map's size", hot_map_file);
  }
}

double CosmicRayOptions::MeanHits(cv::Size size, double exposure_s) const {
  const double pitch_cm = pixel_pitch_um * 1e-4;
  return rate_per_cm2_s * size.area() * pitch_cm * pitch_cm * exposure_s;
}

void RadiationOptions::Check() const {
  const char* step = "radiation_lines";
  Require(count >= 0 && count <= 1000000, step, "count", "must be in [0, 1e6]", count);
  // Range ends are named by their JSON Pointer below the field ([min, max]).
  RequireLengthRange(step, length_min_px, length_max_px);
  Require(InClosed(intensity_min, 0, 1), step, "intensity/0", "must be in [0, 1]", intensity_min);
  Require(InClosed(intensity_max, intensity_min, 1),
          step,
          "intensity/1",
          "must be in [minimum intensity, 1]",
          intensity_max);
  Require(width_px > 0 && width_px <= 1000, step, "width_px", "must be in (0, 1000]", width_px);
}

// ---- Step bodies ------------------------------------------------------------------------

void GaussianBlurInPlace(WorkingImage& image, const GaussianBlurOptions& options) {
  cv::Mat kernel_x;
  cv::Mat kernel_y;
  GaussianKernel1D(options.sigma_horizontal_px, options.Cols()).convertTo(kernel_x, CV_32F);
  GaussianKernel1D(options.sigma_vertical_px, options.Rows()).convertTo(kernel_y, CV_32F);
  cv::Mat blurred;
  cv::sepFilter2D(image.values,
                  blurred,
                  CV_32F,
                  kernel_x,
                  kernel_y,
                  cv::Point(-1, -1),
                  0,
                  cv::BORDER_REPLICATE);
  image.values = blurred;
  QuantizeInPlace(image);
}

void MotionBlurInPlace(WorkingImage& image, const MotionBlurOptions& options) {
  cv::Mat kernel;
  MotionKernel(options.length_px, options.angle_deg).convertTo(kernel, CV_32F);
  cv::Mat blurred;
  // Correlation, as imfilter; the kernel is point-symmetric, so it equals convolution too.
  cv::filter2D(image.values, blurred, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  image.values = blurred;
  QuantizeInPlace(image);
}

void GenericNoiseInPlace(WorkingImage& image,
                         const GenericNoiseOptions& options,
                         std::uint64_t seed) {
  const double fs = image.full_scale;
  const int cols = image.values.cols;
  const double poisson_counts = PoissonCountsAtFullScale(image, options);
  ParallelRows(image.values.rows, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      SampleStream stream(seed, kGenericNoiseStream, static_cast<std::uint64_t>(r));
      float* row = image.values.ptr<float>(r);
      switch (options.type) {
        case GenericNoiseType::kGaussian:
          GaussianRow(row, cols, stream, fs * options.mean, fs * std::sqrt(options.variance), fs);
          break;
        case GenericNoiseType::kSaltPepper:
          SaltPepperRow(row,
                        cols,
                        stream,
                        options.density * (1 - options.salt_fraction),
                        options.density,
                        fs);
          break;
        case GenericNoiseType::kSpeckle:
          SpeckleRow(row, cols, stream, std::sqrt(12 * options.variance), fs);
          break;
        case GenericNoiseType::kPoisson:
          PoissonRow(row, cols, stream, poisson_counts / fs, fs);
          break;
      }
    }
  });
  QuantizeInPlace(image);
}

void GammaInPlace(WorkingImage& image, const GammaOptions& options) {
  const double fs = image.full_scale;
  if (image.IsInteger()) {
    // One value per code, as MATLAB's imadjust builds a lookup table for integer classes.
    const int codes = static_cast<int>(fs) + 1;
    std::vector<float> table(static_cast<std::size_t>(codes));
    for (int i = 0; i < codes; ++i) table[i] = RoundAndSaturate(fs * Adjust(i / fs, options), fs);
    ParallelRows(image.values.rows, [&](int begin, int end) {
      for (int r = begin; r < end; ++r) {
        float* row = image.values.ptr<float>(r);
        for (int c = 0; c < image.values.cols; ++c) {
          row[c] = table[std::clamp(static_cast<int>(row[c]), 0, codes - 1)];
        }
      }
    });
    return;
  }
  ParallelRows(image.values.rows, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      float* row = image.values.ptr<float>(r);
      for (int c = 0; c < image.values.cols; ++c) {
        row[c] = static_cast<float>(Adjust(row[c], options));
      }
    }
  });
}

void BrightnessInPlace(WorkingImage& image, const BrightnessOptions& options) {
  const double fs = image.full_scale;
  ParallelRows(image.values.rows, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      float* row = image.values.ptr<float>(r);
      for (int c = 0; c < image.values.cols; ++c) {
        row[c] = static_cast<float>(std::clamp(options.gain * row[c], 0.0, fs));
      }
    }
  });
  QuantizeInPlace(image);
}

std::vector<cv::Point> DeadPixelsInPlace(WorkingImage& image,
                                         const DeadPixelsOptions& options,
                                         std::uint64_t seed) {
  cv::Mat& values = image.values;
  const std::uint64_t total = static_cast<std::uint64_t>(values.rows) * values.cols;
  if (static_cast<std::uint64_t>(options.count) > total) {
    throw InputError("dead_pixels.count: " + std::to_string(options.count) +
                     " pixels asked for in a " + std::to_string(values.cols) + "x" +
                     std::to_string(values.rows) + " image");
  }
  std::vector<cv::Point> pixels;
  const cv::Size frame = options.pixels_frame.empty() ? values.size() : options.pixels_frame;
  for (const cv::Point& p : options.pixels) {
    if (p.x >= frame.width || p.y >= frame.height) {
      throw InputError(
          "dead_pixels.pixels: pixel [" + std::to_string(p.x) + ", " + std::to_string(p.y) +
          "] is outside the " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
          (options.pixels_frame.empty() ? " image" : " frame the pixels are given in"));
    }
    // The pixel whose area holds the given pixel's centre, in the image.
    pixels.emplace_back(static_cast<int>((p.x + 0.5) * values.cols / frame.width),
                        static_cast<int>((p.y + 0.5) * values.rows / frame.height));
  }
  SampleStream stream(seed, kDeadPixelStream, 0);
  for (const std::uint64_t index : DistinctIndices(stream, options.count, total)) {
    pixels.emplace_back(static_cast<int>(index % values.cols),
                        static_cast<int>(index / values.cols));
  }
  const float v = ValueInUnits(image, options.value);
  for (const cv::Point& p : pixels) values.at<float>(p) = v;
  return pixels;
}

DeadLines DeadBucketsInPlace(WorkingImage& image,
                             const DeadBucketsOptions& options,
                             std::uint64_t seed) {
  int rows = options.rows;
  int columns = options.columns;
  SampleStream kinds(seed, kBucketKindStream, 0);
  for (int i = 0; i < options.random; ++i) {
    if (kinds.Next() < options.row_probability) {
      ++rows;
    } else {
      ++columns;
    }
  }
  cv::Mat& values = image.values;
  if (rows > values.rows || columns > values.cols) {
    throw InputError("dead_buckets: " + std::to_string(rows) + " rows and " +
                     std::to_string(columns) + " columns asked for in a " +
                     std::to_string(values.cols) + "x" + std::to_string(values.rows) + " image");
  }
  DeadLines lines;
  lines.rows = DistinctLines(seed, kDeadRowStream, rows, values.rows);
  lines.columns = DistinctLines(seed, kDeadColumnStream, columns, values.cols);
  const float v = ValueInUnits(image, options.value);
  for (const int r : lines.rows) values.row(r).setTo(v);
  for (const int c : lines.columns) values.col(c).setTo(v);
  return lines;
}

int BloomingInPlace(WorkingImage& image, const BloomingOptions& options) {
  cv::Mat& values = image.values;
  // The threshold in the image's units; integer images compare with integral DN.
  const double threshold = options.threshold * image.full_scale - (image.IsInteger() ? 1e-3 : 0);
  const cv::Mat mask = values >= threshold;
  const int blooming = cv::countNonZero(mask);
  if (blooming == 0) return 0;
  // The halo is zero farther than the kernel radius from every blooming pixel, so only that
  // region is filtered (replicate padding gives the same values there as on the whole image).
  const int radius_y = DefaultGaussianFilterSize(options.sigma_px) / 2;
  const int radius_x = radius_y;
  const cv::Rect box = cv::boundingRect(mask);
  const cv::Rect region =
      cv::Rect(
          box.x - radius_x, box.y - radius_y, box.width + 2 * radius_x, box.height + 2 * radius_y) &
      cv::Rect(0, 0, values.cols, values.rows);
  cv::Mat halo;
  mask(region).convertTo(halo, CV_32F, 1.0 / 255);
  WorkingImage halo_image{halo, CV_32FC1, 1.0};
  GaussianBlurOptions blur;
  blur.sigma_vertical_px = options.sigma_px;
  blur.sigma_horizontal_px = options.sigma_px;
  GaussianBlurInPlace(halo_image, blur);
  double peak = 0;
  cv::minMaxLoc(halo_image.values, nullptr, &peak);
  cv::Mat target = values(region);
  const double scale = options.amplitude * image.full_scale / peak;
  cv::scaleAdd(halo_image.values, scale, target, target);
  // min(1, I + B) everywhere, as written: float images above 1 are clipped outside the halo too.
  cv::min(values, image.full_scale, values);
  QuantizeInPlace(image);
  return blooming;
}

std::vector<RadiationLine> RadiationLinesInPlace(WorkingImage& image,
                                                 const RadiationOptions& options,
                                                 std::uint64_t seed) {
  std::vector<RadiationLine> lines;
  lines.reserve(static_cast<std::size_t>(options.count));
  for (int i = 0; i < options.count; ++i) {
    SampleStream stream(seed, kRadiationStream, static_cast<std::uint64_t>(i));
    RadiationLine line;
    line.start_px = {image.values.cols * stream.Next(), image.values.rows * stream.Next()};
    const double length =
        options.length_min_px + (options.length_max_px - options.length_min_px) * stream.Next();
    const double angle = 2 * std::numbers::pi * stream.Next();
    line.intensity =
        options.intensity_min + (options.intensity_max - options.intensity_min) * stream.Next();
    line.width_px = options.width_px;
    // Counter-clockwise on screen: rows grow downwards.
    line.end_px = line.start_px + length * cv::Point2d(std::cos(angle), -std::sin(angle));
    DrawCapsule(image.values,
                line.start_px,
                line.end_px,
                line.width_px / 2,
                ValueInUnits(image, line.intensity));
    lines.push_back(line);
  }
  return lines;
}

std::vector<CosmicRayHit> CosmicRaysInPlace(WorkingImage& image,
                                            const CosmicRayOptions& options,
                                            double exposure_s,
                                            std::uint64_t seed) {
  cv::Mat& e = image.values;
  SampleStream count_stream(seed, kCosmicRayStream, 0);
  const auto hits =
      static_cast<std::uint64_t>(Poisson(count_stream, options.MeanHits(e.size(), exposure_s)));
  std::vector<CosmicRayHit> out;
  out.reserve(hits);
  for (std::uint64_t i = 0; i < hits; ++i) {
    SampleStream stream(seed, kCosmicRayStream, i + 1);
    CosmicRayHit hit;
    hit.start_px = {e.cols * stream.Next(), e.rows * stream.Next()};
    const double length =
        options.length_min_px + (options.length_max_px - options.length_min_px) * stream.Next();
    const double angle = 2 * std::numbers::pi * stream.Next();
    hit.end_px = hit.start_px + length * cv::Point2d(std::cos(angle), -std::sin(angle));
    hit.charge_e = options.charge_e_per_px * std::max(length, 1.0);
    // The charge in equal parts at points 1/8 px apart along the track, each in the pixel that
    // holds it: a pixel gets its share of the path (to 1/8 px).
    const int points = std::max(1, static_cast<int>(std::ceil(8 * length)));
    const double share = hit.charge_e / points;
    for (int k = 0; k < points; ++k) {
      const cv::Point2d p = hit.start_px + (k + 0.5) / points * (hit.end_px - hit.start_px);
      const int c = static_cast<int>(std::floor(p.x)), r = static_cast<int>(std::floor(p.y));
      if (c >= 0 && r >= 0 && c < e.cols && r < e.rows)
        e.at<float>(r, c) += static_cast<float>(share);
    }
    out.push_back(hit);
  }
  return out;
}

PixelDefectCounts PixelDefectsInPlace(WorkingImage& image,
                                      const PixelDefectOptions& options,
                                      double exposure_s) {
  cv::Mat& e = image.values;
  PixelDefectCounts counts;
  for (const auto& [map, name] :
       {std::pair{&options.dead, "dead_map"}, std::pair{&options.hot_e_per_s, "hot_map"}}) {
    if (!map->empty() && map->size() != e.size()) {
      throw InputError(std::string("pixel_defects.") + name + ": a " + std::to_string(map->cols) +
                       "x" + std::to_string(map->rows) + " map for a " + std::to_string(e.cols) +
                       "x" + std::to_string(e.rows) + " image");
    }
  }
  if (!options.hot_e_per_s.empty()) {
    cv::scaleAdd(options.hot_e_per_s, exposure_s, e, e);
    counts.hot = cv::countNonZero(options.hot_e_per_s > 0);
  }
  if (!options.dead.empty()) {
    e.setTo(0.0f, options.dead);
    counts.dead = cv::countNonZero(options.dead);
  }
  return counts;
}

// ---- Public steps -----------------------------------------------------------------------

cv::Mat ApplyGaussianBlur(const cv::Mat& image, const GaussianBlurOptions& options) {
  options.Check();
  return RunOnCopy(image, "gaussian_blur", [&](WorkingImage& w) {
    if (!options.IsIdentity()) GaussianBlurInPlace(w, options);
  });
}

cv::Mat ApplyMotionBlur(const cv::Mat& image, const MotionBlurOptions& options) {
  options.Check();
  return RunOnCopy(image, "motion_blur", [&](WorkingImage& w) {
    if (!options.IsIdentity()) MotionBlurInPlace(w, options);
  });
}

cv::Mat ApplyGenericNoise(const cv::Mat& image,
                          const GenericNoiseOptions& options,
                          std::uint64_t seed) {
  options.Check();
  return RunOnCopy(image, "generic_noise", [&](WorkingImage& w) {
    if (!options.IsIdentity()) GenericNoiseInPlace(w, options, seed);
  });
}

cv::Mat ApplyGamma(const cv::Mat& image, const GammaOptions& options) {
  options.Check();
  return RunOnCopy(image, "gamma", [&](WorkingImage& w) {
    if (!options.IsIdentity()) GammaInPlace(w, options);
  });
}

cv::Mat ApplyBrightness(const cv::Mat& image, const BrightnessOptions& options) {
  options.Check();
  return RunOnCopy(image, "brightness", [&](WorkingImage& w) {
    if (!options.IsIdentity()) BrightnessInPlace(w, options);
  });
}

DeadPixelsOutput ApplyDeadPixels(const cv::Mat& image,
                                 const DeadPixelsOptions& options,
                                 std::uint64_t seed) {
  options.Check();
  DeadPixelsOutput output;
  output.image = RunOnCopy(image, "dead_pixels", [&](WorkingImage& w) {
    output.pixels = DeadPixelsInPlace(w, options, seed);
  });
  return output;
}

DeadBucketsOutput ApplyDeadBuckets(const cv::Mat& image,
                                   const DeadBucketsOptions& options,
                                   std::uint64_t seed) {
  options.Check();
  DeadBucketsOutput output;
  output.image = RunOnCopy(image, "dead_buckets", [&](WorkingImage& w) {
    DeadLines lines = DeadBucketsInPlace(w, options, seed);
    output.rows = std::move(lines.rows);
    output.columns = std::move(lines.columns);
  });
  return output;
}

BloomingOutput ApplyBlooming(const cv::Mat& image, const BloomingOptions& options) {
  options.Check();
  BloomingOutput output;
  output.image = RunOnCopy(image, "blooming", [&](WorkingImage& w) {
    if (!options.IsIdentity()) output.blooming_pixels = BloomingInPlace(w, options);
  });
  return output;
}

RadiationOutput ApplyRadiationLines(const cv::Mat& image,
                                    const RadiationOptions& options,
                                    std::uint64_t seed) {
  options.Check();
  RadiationOutput output;
  output.image = RunOnCopy(image, "radiation_lines", [&](WorkingImage& w) {
    output.lines = RadiationLinesInPlace(w, options, seed);
  });
  return output;
}

}  // namespace celestim
