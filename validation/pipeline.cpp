// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/pipeline.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "core/random.h"
#include "noise/noise_steps.h"
#include "validation/metrics.h"

namespace celestim {
namespace {

// FNV-1a: a stable hash of a template id for noise seeds (std::hash is not stable).
std::uint64_t StableHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  return h;
}

// The template's bounding box of bright pixels, grown by the margin and clipped.
std::optional<cv::Rect> TemplateCrop(const cv::Mat& unit, const ValidationOptions& options) {
  double peak = 0;
  cv::minMaxLoc(unit, nullptr, &peak);
  if (!(peak > 0)) return std::nullopt;
  const cv::Mat bright = unit > options.template_threshold * peak;
  cv::Rect box = cv::boundingRect(bright);
  box.x -= options.crop_margin_px;
  box.y -= options.crop_margin_px;
  box.width += 2 * options.crop_margin_px;
  box.height += 2 * options.crop_margin_px;
  return box & cv::Rect(0, 0, unit.cols, unit.rows);
}

// A crop and its NCC match in the real image (or why there is none).
struct CropMatch {
  std::optional<cv::Rect> crop;
  std::optional<NccMatch> match;
  std::string problem;
};

CropMatch MatchCrop(const cv::Mat& real_unit,
                    const cv::Mat& unit,
                    const ValidationOptions& options) {
  CropMatch result;
  result.crop = TemplateCrop(unit, options);
  if (!result.crop) {
    result.problem = "blank template";
    return result;
  }
  if (result.crop->width > real_unit.cols || result.crop->height > real_unit.rows) {
    result.problem = "template crop larger than the real image";
    return result;
  }
  try {
    result.match = MatchNcc(real_unit, unit(*result.crop));
  } catch (const InputError& e) {
    result.problem = e.what();
  }
  return result;
}

// Each LinearFamily's base matched once, by whichever template asks first.
class FamilyMatches {
 public:
  const CropMatch& Get(const cv::Mat& real_unit,
                       const LinearFamily& family,
                       const ValidationOptions& options) {
    Entry* entry = nullptr;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      std::unique_ptr<Entry>& slot = entries_[family.key];
      if (!slot) slot = std::make_unique<Entry>();
      entry = slot.get();
    }
    std::call_once(entry->once, [&] {
      entry->result = MatchCrop(real_unit, ToUnitRange(family.load_base()), options);
    });
    return entry->result;
  }

 private:
  struct Entry {
    std::once_flag once;
    CropMatch result;
  };
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Entry>> entries_;
};

TemplateScore ScoreTemplate(const cv::Mat& real_unit,
                            const TemplateSource& source,
                            const ValidationOptions& options,
                            FamilyMatches& families) {
  TemplateScore score;
  score.id = source.id;
  const cv::Mat unit = ToUnitRange(source.load());
  CropMatch own;
  const CropMatch* found = nullptr;
  if (source.family && source.family->unclipped()) {
    const CropMatch& shared = families.Get(real_unit, *source.family, options);
    // The bright-pixel crop does not see a scale either; where rounding at the threshold moves
    // it, the template is matched on its own.
    if (shared.crop && shared.crop == TemplateCrop(unit, options)) {
      found = &shared;
      score.shared_match = true;
    }
  }
  if (found == nullptr) {
    own = MatchCrop(real_unit, unit, options);
    found = &own;
  }
  if (!found->match) {
    score.problem = found->problem;
    return score;
  }
  const cv::Rect& crop = *found->crop;
  const NccMatch& match = *found->match;
  score.template_crop = crop;
  score.real_crop = cv::Rect(match.offset_x, match.offset_y, crop.width, crop.height);
  score.ncc_peak = match.peak;
  score.subpixel_x = match.subpixel_x;
  score.subpixel_y = match.subpixel_y;
  score.nrmse = Nrmse(unit(crop), real_unit(score.real_crop));
  score.usable = true;
  return score;
}

}  // namespace

void ValidationOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& problem) {
    throw InputError("validation options: " + field + " " + problem);
  };
  if (top_m < 1) fail("top_m", "must be at least 1 (value: " + std::to_string(top_m) + ")");
  if (top_l < 1) fail("top_l", "must be at least 1 (value: " + std::to_string(top_l) + ")");
  if (!(template_threshold >= 0 && template_threshold < 1))
    fail("template_threshold", "must be in [0, 1)");
  if (crop_margin_px < 0) fail("crop_margin_px", "must be non-negative");
  if (gaussian_means.empty() || gaussian_variances.empty() || blur_sigmas_px.empty() ||
      brightness_gains.empty()) {
    fail("noise grid", "needs at least one value per noise type");
  }
  for (double v : gaussian_variances) {
    if (!(v >= 0)) fail("gaussian_variances", "must be non-negative");
  }
  for (double s : blur_sigmas_px) {
    if (!(s >= 0)) fail("blur_sigmas_px", "must be non-negative");
  }
  for (double g : brightness_gains) {
    if (!(g >= 0)) fail("brightness_gains", "must be non-negative");
  }
}

std::vector<NoiseCombination> NoiseGrid(const ValidationOptions& options) {
  std::vector<NoiseCombination> grid;
  for (double mean : options.gaussian_means) {
    for (double variance : options.gaussian_variances) {
      for (double blur : options.blur_sigmas_px) {
        for (double gain : options.brightness_gains) {
          grid.push_back({static_cast<int>(grid.size()), mean, variance, blur, gain});
        }
      }
    }
  }
  return grid;
}

cv::Mat NoisyCrop(const cv::Mat& template_crop_unit,
                  const NoiseCombination& noise,
                  std::uint64_t seed,
                  const std::string& template_id) {
  cv::Mat image;
  template_crop_unit.convertTo(image, CV_32F);
  // The paper's chain order: blur, then sensor noise, then brightness.
  GaussianBlurOptions blur;
  blur.sigma_vertical_px = blur.sigma_horizontal_px = noise.blur_sigma_px;
  if (!blur.IsIdentity()) image = ApplyGaussianBlur(image, blur);
  GenericNoiseOptions gaussian;
  gaussian.type = GenericNoiseType::kGaussian;
  gaussian.mean = noise.gaussian_mean;
  gaussian.variance = noise.gaussian_variance;
  if (!gaussian.IsIdentity()) {
    image =
        ApplyGenericNoise(image, gaussian, MixBits(seed ^ StableHash(template_id)) + noise.index);
  }
  BrightnessOptions brightness;
  brightness.gain = noise.brightness_gain;
  if (!brightness.IsIdentity()) image = ApplyBrightness(image, brightness);
  return image;
}

namespace {

// Of the candidates of one template that differ only in Gaussian variance, keeps the one whose
// noise σ is closest in ratio to the real crop's (ties: the first in grid order).
void MarkNoiseLevelMatches(double real_sigma, CandidateScore* candidates, std::size_t count) {
  constexpr double kFloor = 1e-12;  // σ of a noise-free image
  const auto mismatch = [&](const CandidateScore& c) {
    return std::abs(std::log((c.noise_sigma + kFloor) / (real_sigma + kFloor)));
  };
  for (std::size_t a = 0; a < count; ++a) {
    CandidateScore& candidate = candidates[a];
    for (std::size_t b = 0; b < count && candidate.noise_level_match; ++b) {
      const CandidateScore& other = candidates[b];
      const bool same_group = other.noise.gaussian_mean == candidate.noise.gaussian_mean &&
                              other.noise.blur_sigma_px == candidate.noise.blur_sigma_px &&
                              other.noise.brightness_gain == candidate.noise.brightness_gain;
      if (b == a || !same_group) continue;
      const double d_other = mismatch(other), d_self = mismatch(candidate);
      if (d_other < d_self || (d_other == d_self && b < a)) candidate.noise_level_match = false;
    }
  }
}

}  // namespace

ValidationReport RunValidation(const cv::Mat& real,
                               const std::vector<TemplateSource>& templates,
                               const ValidationOptions& options) {
  options.Check();
  if (real.empty()) throw InputError("validation: the real image is empty");
  const cv::Mat real_unit = ToUnitRange(real);
  double lowest = 0, highest = 0;
  cv::minMaxLoc(real_unit, &lowest, &highest);
  if (!(highest > lowest)) {
    // Normalised cross-correlation divides by the image's spread: with none, every template
    // would "match" at (0, 0) with a score of 0, which is no result at all.
    char value[32];
    std::snprintf(value, sizeof(value), "%g", lowest);
    throw InputError(std::string("validation: the real image is uniform (every pixel ") + value +
                     " of full scale): NCC is undefined, there is nothing to match");
  }
  ValidationReport report;
  report.templates.resize(templates.size());
  auto stage_start = std::chrono::steady_clock::now();
  const auto seconds_since = [](std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  {
    ProgressBar progress("templates (NCC, NRMSE)", templates.size(), options.progress);
    FamilyMatches families;
    tbb::parallel_for(std::size_t{0}, templates.size(), [&](std::size_t i) {
      report.templates[i] = ScoreTemplate(real_unit, templates[i], options, families);
      progress.Advance();
    });
  }

  report.templates_seconds = seconds_since(stage_start);
  stage_start = std::chrono::steady_clock::now();

  // Stage 2: the M lowest NRMSE, each with every noise combination, ranked by SSIM.
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < report.templates.size(); ++i) {
    if (report.templates[i].usable) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return report.templates[a].nrmse < report.templates[b].nrmse;
  });
  order.resize(std::min(order.size(), static_cast<std::size_t>(options.top_m)));
  const std::vector<NoiseCombination> grid = NoiseGrid(options);
  report.candidates.resize(order.size() * grid.size());
  report.real_noise_sigma.resize(order.size());
  ProgressBar grid_progress("noise grid (SSIM)", order.size(), options.progress);
  tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t k) {
    const TemplateScore& score = report.templates[order[k]];
    const cv::Mat crop = ToUnitRange(templates[order[k]].load())(score.template_crop).clone();
    const cv::Mat real_crop = real_unit(score.real_crop);
    report.real_noise_sigma[k] = EstimateNoiseSigma(real_crop);
    tbb::parallel_for(std::size_t{0}, grid.size(), [&](std::size_t j) {
      const cv::Mat noisy = NoisyCrop(crop, grid[j], options.seed, score.id);
      CandidateScore& candidate = report.candidates[k * grid.size() + j];
      candidate.id = score.id;
      candidate.noise = grid[j];
      candidate.ssim = Ssim(noisy, real_crop);
      candidate.nrmse = Nrmse(noisy, real_crop);
      if (options.match_noise_level) candidate.noise_sigma = EstimateNoiseSigma(noisy);
    });
    if (options.match_noise_level) {
      MarkNoiseLevelMatches(
          report.real_noise_sigma[k], &report.candidates[k * grid.size()], grid.size());
    }
    grid_progress.Advance();
  });
  grid_progress.Finish();
  for (const CandidateScore& candidate : report.candidates) {
    if (candidate.noise_level_match) report.best.push_back(candidate);
  }
  std::stable_sort(
      report.best.begin(), report.best.end(), [](const CandidateScore& a, const CandidateScore& b) {
        return a.ssim > b.ssim;
      });
  report.best.resize(std::min(report.best.size(), static_cast<std::size_t>(options.top_l)));
  report.noise_grid_seconds = seconds_since(stage_start);
  return report;
}

namespace {

std::string Csv(const ValidationReport& report, bool templates) {
  std::string text;
  char line[512];
  if (templates) {
    text = "template,usable,ncc_peak,match_x,match_y,crop_width,crop_height,nrmse,problem\n";
    for (const TemplateScore& t : report.templates) {
      std::snprintf(line,
                    sizeof(line),
                    "%s,%d,%.6f,%.3f,%.3f,%d,%d,%.9g,%s\n",
                    t.id.c_str(),
                    t.usable,
                    t.ncc_peak,
                    t.subpixel_x,
                    t.subpixel_y,
                    t.template_crop.width,
                    t.template_crop.height,
                    t.nrmse,
                    t.problem.c_str());
      text += line;
    }
  } else {
    text =
        "template,combination,gaussian_mean,gaussian_variance,blur_sigma_px,brightness,ssim,"
        "nrmse,noise_sigma,noise_level_match\n";
    for (const CandidateScore& c : report.candidates) {
      std::snprintf(line,
                    sizeof(line),
                    "%s,%d,%g,%g,%g,%g,%.6f,%.9g,%.6g,%d\n",
                    c.id.c_str(),
                    c.noise.index,
                    c.noise.gaussian_mean,
                    c.noise.gaussian_variance,
                    c.noise.blur_sigma_px,
                    c.noise.brightness_gain,
                    c.ssim,
                    c.nrmse,
                    c.noise_sigma,
                    c.noise_level_match);
      text += line;
    }
  }
  return text;
}

std::string BestTable(const ValidationReport& report) {
  std::string text =
      "| rank | template | Gaussian mean | Gaussian variance | blur σ [px] | brightness | NRMSE | "
      "SSIM |\n|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (std::size_t r = 0; r < report.best.size(); ++r) {
    const CandidateScore& c = report.best[r];
    std::snprintf(line,
                  sizeof(line),
                  "| %zu | %s | %g | %g | %g | %g | %.3e | %.4f |\n",
                  r + 1,
                  c.id.c_str(),
                  c.noise.gaussian_mean,
                  c.noise.gaussian_variance,
                  c.noise.blur_sigma_px,
                  c.noise.brightness_gain,
                  c.nrmse,
                  c.ssim);
    text += line;
  }
  return text;
}

cv::Mat ToEightBit(const cv::Mat& unit) {
  cv::Mat eight;
  unit.convertTo(eight, CV_8U, 255.0);
  return eight;
}

// 256-bin histograms of two [0, 1] images drawn over each other (real white, synthetic grey).
cv::Mat HistogramPlot(const cv::Mat& real_unit, const cv::Mat& synthetic_unit) {
  constexpr int kBins = 256, kHeight = 200;
  cv::Mat plot(kHeight + 20, kBins * 2, CV_8UC1, cv::Scalar(0));
  auto histogram = [&](const cv::Mat& unit) {
    std::vector<double> counts(kBins, 0.0);
    for (int r = 0; r < unit.rows; ++r) {
      for (int c = 0; c < unit.cols; ++c) {
        const double v = std::clamp(static_cast<double>(unit.at<float>(r, c)), 0.0, 1.0);
        counts[std::min(kBins - 1, static_cast<int>(v * kBins))] += 1;
      }
    }
    return counts;
  };
  cv::Mat real_f, synthetic_f;
  real_unit.convertTo(real_f, CV_32F);
  synthetic_unit.convertTo(synthetic_f, CV_32F);
  const auto a = histogram(real_f), b = histogram(synthetic_f);
  // Log counts, so that the dark background does not flatten the body's part.
  double top = 1;
  for (int i = 0; i < kBins; ++i) top = std::max({top, std::log1p(a[i]), std::log1p(b[i])});
  for (int i = 0; i < kBins; ++i) {
    const int ha = static_cast<int>(kHeight * std::log1p(a[i]) / top);
    const int hb = static_cast<int>(kHeight * std::log1p(b[i]) / top);
    cv::line(plot, {2 * i, kHeight}, {2 * i, kHeight - hb}, cv::Scalar(120));
    cv::line(plot, {2 * i + 1, kHeight}, {2 * i + 1, kHeight - ha}, cv::Scalar(255));
  }
  cv::putText(plot,
              "white: real, grey: best synthetic (log counts)",
              {4, kHeight + 15},
              cv::FONT_HERSHEY_PLAIN,
              0.9,
              cv::Scalar(255));
  return plot;
}

}  // namespace

ComparedPair CandidatePair(const ValidationReport& report,
                           const CandidateScore& candidate,
                           const cv::Mat& real,
                           const std::vector<TemplateSource>& templates,
                           const ValidationOptions& options) {
  const auto score = std::find_if(report.templates.begin(),
                                  report.templates.end(),
                                  [&](const TemplateScore& s) { return s.id == candidate.id; });
  const auto source = std::find_if(templates.begin(),
                                   templates.end(),
                                   [&](const TemplateSource& s) { return s.id == candidate.id; });
  if (score == report.templates.end() || source == templates.end()) {
    throw InputError("validation report: no template " + candidate.id);
  }
  const cv::Mat crop = ToUnitRange(source->load())(score->template_crop).clone();
  ComparedPair pair;
  NoisyCrop(crop, candidate.noise, options.seed, candidate.id).convertTo(pair.synthetic, CV_64F);
  pair.real = ToUnitRange(real)(score->real_crop).clone();
  return pair;
}

void WriteValidationReport(const ValidationReport& report,
                           const cv::Mat& real,
                           const std::vector<TemplateSource>& templates,
                           const ValidationOptions& options,
                           const std::string& report_dir) {
  namespace fs = std::filesystem;
  const fs::path dir(report_dir);
  WriteTextAtomically((dir / "templates.csv").string(), Csv(report, true));
  WriteTextAtomically((dir / "candidates.csv").string(), Csv(report, false));
  WriteTextAtomically((dir / "best.md").string(), BestTable(report));
  nlohmann::json json = {{"best", nlohmann::json::array()}};
  for (const CandidateScore& c : report.best) {
    json["best"].push_back({{"template", c.id},
                            {"combination", c.noise.index},
                            {"gaussian_mean", c.noise.gaussian_mean},
                            {"gaussian_variance", c.noise.gaussian_variance},
                            {"blur_sigma_px", c.noise.blur_sigma_px},
                            {"brightness", c.noise.brightness_gain},
                            {"ssim", c.ssim},
                            {"nrmse", c.nrmse},
                            {"noise_sigma", c.noise_sigma}});
  }
  json["match_noise_level"] = options.match_noise_level;
  json["real_noise_sigma"] = report.real_noise_sigma;
  json["templates"] = report.templates.size();
  json["candidates"] = report.candidates.size();
  json["seconds"] = {{"templates", report.templates_seconds},
                     {"noise_grid", report.noise_grid_seconds}};
  WriteTextAtomically((dir / "report.json").string(), json.dump(2) + "\n");
  if (report.best.empty()) return;
  std::vector<cv::Mat> rows;
  cv::Mat first_real, first_synthetic;
  for (const CandidateScore& c : report.best) {
    const ComparedPair pair = CandidatePair(report, c, real, templates, options);
    const cv::Mat& synthetic = pair.synthetic;
    const cv::Mat& real_crop = pair.real;
    cv::Mat difference;
    cv::absdiff(real_crop, synthetic, difference);
    if (first_real.empty()) {
      first_real = real_crop.clone();
      first_synthetic = synthetic.clone();
    }
    cv::Mat row;
    cv::hconcat(
        std::vector<cv::Mat>{ToEightBit(real_crop), ToEightBit(synthetic), ToEightBit(difference)},
        row);
    // Rows of different widths: pad to the widest later.
    rows.push_back(row);
  }
  int width = 0;
  for (const cv::Mat& r : rows) width = std::max(width, r.cols);
  for (cv::Mat& r : rows) cv::copyMakeBorder(r, r, 0, 2, 0, width - r.cols, cv::BORDER_CONSTANT, 0);
  cv::Mat mosaic;
  cv::vconcat(rows, mosaic);
  WritePng((dir / "mosaic.png").string(), mosaic);
  WritePng((dir / "histograms.png").string(), HistogramPlot(first_real, first_synthetic));
}

}  // namespace celestim
