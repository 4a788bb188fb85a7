// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The eight steps of the paper's noise block (CORTO paper, Section 2.3 and Figure 8), each a
// function on a grayscale cv::Mat (CV_8UC1, CV_16UC1 or CV_32FC1) that returns the same type,
// with the semantics of the MATLAB functions the paper used (shared/reference/matlab-noise.md):
//   (1) Gaussian blur    imgaussfilt          (5) dead pixels
//   (2) motion blur      fspecial('motion')   (6) dead buckets (whole rows and columns)
//   (3) generic noise    imnoise              (7) blooming
//   (4) gamma            imadjust             (8) radiation lines
// plus the brightness gain of the paper's Table 1 (applied after gamma by the pipeline).
//
// Intensity convention (MATLAB's im2double): an integer image stands for DN / (2^bits − 1), a
// float image holds intensities directly, and every parameter (noise mean and variance, pixel
// values, thresholds) is on that [0, 1] scale whatever the type. Integer results are rounded half
// away from zero and saturated (im2uint8 / im2uint16) after each step, as MATLAB's functions do;
// float results are clipped to [0, 1] only where MATLAB clips (imnoise, imadjust, the gain).
//
// Random steps take a seed and draw from counter-based streams keyed by (seed, step, row or item),
// so their output is the same on any number of threads. Every options struct has Check(), which
// throws OptionError naming the field as the Noise JSON spells it (docs/noise.md).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/errors.h"

namespace celestim {

// A bad option value. field() is the Noise JSON field name, problem() the text without the value.
class OptionError : public InputError {
 public:
  OptionError(const std::string& step,
              std::string field,
              std::string problem,
              const std::string& value_text);
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string field_;
  std::string problem_;
};

// True for CV_8UC1, CV_16UC1 and CV_32FC1.
bool IsNoiseImageType(int type);
// Throws InputError (naming `what`) unless `image` is non-empty and of such a type.
void CheckNoiseImage(const cv::Mat& image, const std::string& what);
// The value that stands for intensity 1: 255, 65535, or 1 for float images.
double FullScaleOfType(int type);

// ---- (1) Gaussian blur: imgaussfilt(I, [σ_v σ_h], 'FilterSize', [rows cols]) ---------------
// Separable, replicate padding. Float images are not clipped (a linear filter).
struct GaussianBlurOptions {
  double sigma_vertical_px = 0.5;    // σ across rows (MATLAB's sigma(1)); 0 on both: skipped
  double sigma_horizontal_px = 0.5;  // σ across columns (sigma(2))
  int filter_rows = 0;               // odd kernel height; 0: 2·ceil(2σ_v) + 1
  int filter_cols = 0;               // odd kernel width; 0: 2·ceil(2σ_h) + 1
  int Rows() const;                  // the kernel height used
  int Cols() const;
  bool IsIdentity() const { return sigma_vertical_px == 0 && sigma_horizontal_px == 0; }
  void Check() const;
};
cv::Mat ApplyGaussianBlur(const cv::Mat& image, const GaussianBlurOptions& options);

// ---- (2) Motion blur: imfilter(I, fspecial('motion', len, theta), 'replicate') -------------
struct MotionBlurOptions {
  double length_px = 9;  // len; ≤ 1 is the identity kernel: skipped
  double angle_deg = 0;  // theta, counter-clockwise from +x (towards the top-right)
  bool IsIdentity() const { return length_px <= 1; }
  void Check() const;
};
cv::Mat ApplyMotionBlur(const cv::Mat& image, const MotionBlurOptions& options);

// ---- (3) Generic noise: imnoise ---------------------------------------------------------
enum class GenericNoiseType {
  kGaussian,    // clip(I + mean + √variance · N(0, 1), 0, 1)
  kSaltPepper,  // with probability density a pixel becomes 1 (salt) or 0 (pepper)
  kSpeckle,     // clip(I + I · n, 0, 1), n uniform with mean 0 and the given variance
  kPoisson,     // Poisson(I · counts) / counts, clipped to [0, 1]
};
struct GenericNoiseOptions {
  GenericNoiseType type = GenericNoiseType::kGaussian;
  double mean = 0;             // gaussian: m, intensity units
  double variance = 0.01;      // gaussian and speckle: v, intensity² (MATLAB's defaults 0.01 and
                               // 0.05; the Noise JSON picks the one of its type)
  double density = 0.05;       // salt_pepper: d, fraction of pixels affected
  double salt_fraction = 0.5;  // salt_pepper: share of the affected pixels set to 1 (MATLAB 0.5)
  // poisson: counts standing for intensity 1; 0 is MATLAB's rule: the DN themselves for integer
  // images (2^bits − 1), 1e6 for float images (MATLAB's single-precision rule; scale to counts
  // yourself, or use the sensor model, noise/sensor_model.h).
  double counts_at_full_scale = 0;
  // gaussian with m = v = 0, speckle with v = 0, salt_pepper with d = 0. Poisson always runs.
  bool IsIdentity() const;
  void Check() const;
};
cv::Mat ApplyGenericNoise(const cv::Mat& image,
                          const GenericNoiseOptions& options,
                          std::uint64_t seed);

// ---- (4) Gamma: imadjust(I, [low_in high_in], [low_out high_out], gamma) -------------------
// low_out + (high_out − low_out) · ((clip(I, low_in, high_in) − low_in)/(high_in − low_in))^γ.
struct GammaOptions {
  double gamma = 1;  // > 0; < 1 brightens, > 1 darkens
  double low_in = 0;
  double high_in = 1;  // > low_in
  double low_out = 0;
  double high_out = 1;  // < low_out inverts
  bool IsIdentity() const;
  void Check() const;
};
cv::Mat ApplyGamma(const cv::Mat& image, const GammaOptions& options);

// ---- Brightness (the paper's Table 1: 1.00, 1.17, 1.33, 1.50): clip(gain · I, 0, 1) --------
struct BrightnessOptions {
  double gain = 1;  // ≥ 0; 1: skipped
  bool IsIdentity() const { return gain == 1; }
  void Check() const;
};
cv::Mat ApplyBrightness(const cv::Mat& image, const BrightnessOptions& options);

// ---- (5) Dead pixels: single pixels stuck at a value -----------------------------------------
struct DeadPixelsOptions {
  int count = 0;                  // distinct pixels drawn at random (per seed), besides `pixels`
  std::vector<cv::Point> pixels;  // given pixels, x = column, y = row, 0-based
  double value = 0;               // intensity they show: 0 dead (black), 1 hot (CORTO)
  // The frame `pixels` are given in; empty: the image itself. Another frame is scaled to the
  // image (pixel centres mapped, NoiseRecord::notes says so): CORTO's dictionaries list pixels
  // of a 2048×2048 frame whatever the image size.
  cv::Size pixels_frame;
  bool IsIdentity() const { return count == 0 && pixels.empty(); }
  void Check() const;
};
struct DeadPixelsOutput {
  cv::Mat image;
  std::vector<cv::Point> pixels;  // every pixel set, given ones first, then the random ones
};
// Throws InputError when a given pixel lies outside the image or count exceeds its pixels.
DeadPixelsOutput ApplyDeadPixels(const cv::Mat& image,
                                 const DeadPixelsOptions& options,
                                 std::uint64_t seed);

// ---- (6) Dead buckets: whole rows and columns stuck at a value -------------------------------
struct DeadBucketsOptions {
  int rows = 0;     // distinct random rows
  int columns = 0;  // distinct random columns
  // More buckets, each a row with probability row_probability, else a column (CORTO's
  // n_sat_buckets); every bucket is a different line, so exactly rows + columns + random are set.
  int random = 0;
  double row_probability = 0.5;
  double value = 0;  // 0: removed (black); 1: saturated (CORTO)
  bool IsIdentity() const { return rows == 0 && columns == 0 && random == 0; }
  void Check() const;
};
struct DeadBucketsOutput {
  cv::Mat image;
  std::vector<int> rows;     // sorted
  std::vector<int> columns;  // sorted
};
// Throws InputError when more rows (columns) are asked for than the image has.
DeadBucketsOutput ApplyDeadBuckets(const cv::Mat& image,
                                   const DeadBucketsOptions& options,
                                   std::uint64_t seed);

// ---- (7) Blooming: charge spilling from saturated pixels ------------------------------------
// M = [I ≥ threshold]; B = imgaussfilt(M, σ) rescaled so that max B = 1;
// I' = min(1, I + amplitude · B) (CORTO's rule, on this step's input).
struct BloomingOptions {
  double sigma_px = 10;  // halo spread; 0: skipped
  double threshold = 1;  // intensity at and above which a pixel blooms, in (0, 1]
  double amplitude = 1;  // halo peak, intensity; 0: skipped
  bool IsIdentity() const { return sigma_px == 0 || amplitude == 0; }
  void Check() const;
};
struct BloomingOutput {
  cv::Mat image;
  int blooming_pixels = 0;  // pixels at or above the threshold (no halo when 0)
};
BloomingOutput ApplyBlooming(const cv::Mat& image, const BloomingOptions& options);

// ---- (8) Radiation lines: random straight tracks set to a high value ------------------------
struct RadiationOptions {
  int count = 1;             // lines per image; 0: skipped
  double length_min_px = 2;  // length uniform in [min, max]
  double length_max_px = 20;
  double intensity_min = 1;  // value uniform in [min, max]; 1 saturates
  double intensity_max = 1;
  double width_px = 1;  // pixels whose centre is within width/2 of the segment are set
  bool IsIdentity() const { return count == 0; }
  void Check() const;
};
// A drawn line, in celestim's pixel coordinates: pixel (c, r) has its centre at (c + ½, r + ½).
struct RadiationLine {
  cv::Point2d start_px;  // uniform over the image
  cv::Point2d end_px;    // start + length · (cos a, −sin a), a uniform in [0°, 360°); may be
                         // outside the image (the line is clipped)
  double intensity = 1;
  double width_px = 1;
};
struct RadiationOutput {
  cv::Mat image;
  std::vector<RadiationLine> lines;
};
RadiationOutput ApplyRadiationLines(const cv::Mat& image,
                                    const RadiationOptions& options,
                                    std::uint64_t seed);

// ---- Cosmic-ray hits: charge deposited on the detector during the exposure -------------------
// Runs on electrons, before the sensor (the pipeline needs its "sensor" block, whose exposure_s
// it takes). Hits per frame ~ Poisson(rate · A · t), A = width · height · pitch², t the exposure;
// each hit is a straight track from a uniform point of the detector, in a uniform direction, of
// a length uniform in [min, max] px (0: a single pixel), laying charge_e_per_px along its path
// (so a hit deposits charge_e_per_px · max(length, 1) e⁻, split over the pixels it crosses).
// Unlike radiation_lines (CORTO's saturated strokes on the final image), the charge then goes
// through the sensor: its full well, gain and noise.
struct CosmicRayOptions {
  double rate_per_cm2_s = 5;  // hits per cm² per s (of the order of the galactic flux in space)
  double pixel_pitch_um = 10;
  double length_min_px = 0;
  double length_max_px = 10;
  double charge_e_per_px = 1000;
  bool IsIdentity() const { return rate_per_cm2_s == 0; }
  void Check() const;
  // Mean number of hits on a width × height detector in exposure_s.
  double MeanHits(cv::Size size, double exposure_s) const;
};
// ---- Pixel defect maps: a camera's dead and hot pixels, on electrons before the sensor --------
// dead_map: an 8/16-bit image, nonzero where a pixel has no photo-response (its charge is set to
// 0; the sensor still adds its offset, dark signal and read noise). hot_map: a single-channel
// image of each pixel's extra dark current in e⁻/s (a float TIFF, or integer DN read as e⁻/s),
// whose mean charge hot · exposure_s is added (its shot noise comes from the sensor). Both the
// image's size. Maps measured on a camera (or drawn once) stay the same in every frame.
struct PixelDefectOptions {
  std::string dead_map_file, hot_map_file;  // as resolved, for the record
  cv::Mat dead;                             // CV_8UC1 (nonzero: dead) or empty
  cv::Mat hot_e_per_s;                      // CV_32FC1 or empty
  bool IsIdentity() const { return dead.empty() && hot_e_per_s.empty(); }
  void Check() const;
};
struct PixelDefectCounts {
  int dead = 0;
  int hot = 0;  // pixels with hot_e_per_s > 0
};

struct CosmicRayHit {
  cv::Point2d start_px;
  cv::Point2d end_px;
  double charge_e = 0;  // total deposited
};

}  // namespace celestim
