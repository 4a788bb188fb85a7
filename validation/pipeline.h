// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The validation pipeline of the CORTO paper (Section 3.1, Figure 15): N synthetic templates are
// matched to a real image by normalised cross-correlation (eq. 1) to absorb pose errors, both are
// cropped to the match, the M templates with the lowest NRMSE (eq. 2) get the J noise
// combinations of Table 1 (Gaussian mean × variance × blur σ × brightness), and the L noisy
// templates with the highest SSIM (eq. 3) are the best candidates.
//
// Templates are loaded on demand and dropped after use: stage 1 keeps only numbers, stage 2
// reloads the M best. Both stages run in parallel (TBB) and are deterministic for a seed.

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace celestim {

struct ValidationOptions {
  int top_m = 10;  // templates kept after NRMSE
  int top_l = 5;   // candidates kept after SSIM
  // A template is cropped to the bounding box of its pixels above this fraction of its maximum,
  // grown by crop_margin_px, before it is matched.
  double template_threshold = 0.02;
  int crop_margin_px = 4;
  // Table 1 of the paper; every combination is tried.
  std::vector<double> gaussian_means = {0.01, 0.09, 0.17, 0.25};
  std::vector<double> gaussian_variances = {1e-5, 1e-4, 1e-3};
  std::vector<double> blur_sigmas_px = {0.6, 0.8, 1.0, 1.2};
  std::vector<double> brightness_gains = {1.00, 1.17, 1.33, 1.50};
  std::uint64_t seed = 0;  // noise seed
  // SSIM cannot tell the Gaussian variance: a template's noise is independent of the real
  // image's, so any added noise only lowers SSIM and the smallest variance always wins. With
  // this on (the default), the variance is chosen by the noise level instead: of the
  // combinations that differ only in variance, the one whose noise σ (EstimateNoiseSigma) is
  // closest to the real crop's — in ratio — is kept, and SSIM ranks the rest. Off: the paper's
  // SSIM-only ranking.
  bool match_noise_level = true;
  bool progress = false;  // progress bars on standard error (templates, then the noise grid)
  // Throws InputError naming the field.
  void Check() const;
};

// Templates that are one image scaled (then clipped to [0, 1]): where a member has no clipped
// pixel its NCC match is its family's base image's (NCC does not see a scale), so the pipeline
// matches the base once per family instead of every member. The match is the base's, the same
// for every member whatever the order the threads take them in.
struct LinearFamily {
  std::string key;                  // the same for every member
  std::function<bool()> unclipped;  // this member: base × scale reached no pixel above 1
  std::function<cv::Mat()> load_base;
};

// A template: an id and a way to produce its image (single-channel, any depth).
struct TemplateSource {
  TemplateSource(std::string id_,
                 std::function<cv::Mat()> load_,
                 std::optional<LinearFamily> family_ = std::nullopt)
      : id(std::move(id_)), load(std::move(load_)), family(std::move(family_)) {}
  std::string id;
  std::function<cv::Mat()> load;
  std::optional<LinearFamily> family;
};

struct NoiseCombination {
  int index = 0;
  double gaussian_mean = 0, gaussian_variance = 0, blur_sigma_px = 0, brightness_gain = 1;
};

// All combinations of the options' noise values, in the order mean, variance, blur, brightness.
std::vector<NoiseCombination> NoiseGrid(const ValidationOptions& options);

struct TemplateScore {
  std::string id;
  bool shared_match = false;  // matched through its LinearFamily's base
  bool usable = false;        // false: blank or constant template, or larger than the real image
  std::string problem;        // why not usable
  cv::Rect template_crop;     // in the template image
  cv::Rect real_crop;         // in the real image, same size
  double ncc_peak = 0;
  double subpixel_x = 0, subpixel_y = 0;  // refined top-left of the match in the real image
  double nrmse = 0;
};

struct CandidateScore {
  std::string id;
  NoiseCombination noise;
  double ssim = 0;
  double nrmse = 0;        // of the noisy crop
  double noise_sigma = 0;  // EstimateNoiseSigma of the noisy crop, [0, 1] units
  // The variance of its (mean, blur, brightness) group whose noise σ is closest to the real
  // crop's (always true when ValidationOptions::match_noise_level is off).
  bool noise_level_match = true;
};

struct ValidationReport {
  std::vector<TemplateScore> templates;    // every template, in input order
  std::vector<CandidateScore> candidates;  // M × J, in evaluation order
  std::vector<CandidateScore> best;        // the L best, highest SSIM first
  // EstimateNoiseSigma of the real crop of each of the M templates (same order as the first
  // candidates of each block of J).
  std::vector<double> real_noise_sigma;
  // Wall time of each stage: every template loaded (rendered, for sources that render on
  // demand), matched by NCC and scored by NRMSE; then the noise grid and SSIM on the M best.
  double templates_seconds = 0, noise_grid_seconds = 0;
};

// Runs both stages. Throws InputError for bad options or an unusable real image.
ValidationReport RunValidation(const cv::Mat& real,
                               const std::vector<TemplateSource>& templates,
                               const ValidationOptions& options);

// The noisy crop of a template as stage 2 builds it (for reports and tests).
cv::Mat NoisyCrop(const cv::Mat& template_crop_unit,
                  const NoiseCombination& noise,
                  std::uint64_t seed,
                  const std::string& template_id);

// The real crop and the noisy synthetic crop (both CV_64FC1 on [0, 1]) whose SSIM `candidate`
// holds. Throws InputError when the report has no such template.
struct ComparedPair {
  cv::Mat real, synthetic;
};
ComparedPair CandidatePair(const ValidationReport& report,
                           const CandidateScore& candidate,
                           const cv::Mat& real,
                           const std::vector<TemplateSource>& templates,
                           const ValidationOptions& options);

// Writes REPORT_DIR/templates.csv, candidates.csv, best.md (the paper's Tables 3–4 layout),
// report.json, mosaic.png (real | best synthetic | |difference|, one row per best candidate) and
// histograms.png (real and best synthetic). Files are written atomically.
void WriteValidationReport(const ValidationReport& report,
                           const cv::Mat& real,
                           const std::vector<TemplateSource>& templates,
                           const ValidationOptions& options,
                           const std::string& report_dir);

}  // namespace celestim
