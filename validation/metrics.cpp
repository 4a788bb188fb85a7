// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {

cv::Mat ToUnitRange(const cv::Mat& image) {
  if (image.channels() != 1) throw InputError("validation works on single-channel images");
  const std::optional<double> scale = UnitScaleOfDepth(image.depth());
  if (!scale) throw InputError("validation: unsupported image depth");
  cv::Mat unit;
  image.convertTo(unit, CV_64F, *scale);
  return unit;
}

double Nrmse(const cv::Mat& template_image, const cv::Mat& real_image) {
  if (template_image.size() != real_image.size()) {
    throw InputError("NRMSE needs images of the same size");
  }
  const cv::Mat t = ToUnitRange(template_image), f = ToUnitRange(real_image);
  const double d = static_cast<double>(t.total());
  const double squared_sum = cv::norm(t, f, cv::NORM_L2SQR);
  return std::sqrt(squared_sum / d) / d;
}

namespace {

// Σ over the window of w·x for every window fully inside the image ("valid" correlation). The
// Gaussian window is separable: two 1-D passes instead of one 2-D one.
cv::Mat WindowMean(const cv::Mat& x, const cv::Mat& kernel_1d, bool replicate_border) {
  cv::Mat full;
  if (replicate_border) {
    cv::sepFilter2D(
        x, full, CV_64F, kernel_1d, kernel_1d, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    return full;
  }
  cv::sepFilter2D(x, full, CV_64F, kernel_1d, kernel_1d, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  const int r = kernel_1d.rows / 2;
  return full(cv::Rect(r, r, x.cols - 2 * r, x.rows - 2 * r));
}

}  // namespace

double EstimateNoiseSigma(const cv::Mat& image) {
  if (image.rows < 3 || image.cols < 3) return 0;
  const cv::Mat unit = ToUnitRange(image);
  const cv::Mat kernel = (cv::Mat_<double>(3, 3) << 1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat response;
  cv::filter2D(unit, response, CV_64F, kernel);
  cv::Mat unclipped = (unit > 0.0) & (unit < 1.0);
  // A response is usable when its whole 3×3 neighbourhood is unclipped and inside the image.
  cv::erode(unclipped, unclipped, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  std::vector<double> magnitudes;
  magnitudes.reserve(unit.total());
  for (int y = 1; y + 1 < unit.rows; ++y) {
    const double* r = response.ptr<double>(y);
    const std::uint8_t* ok = unclipped.ptr<std::uint8_t>(y);
    for (int x = 1; x + 1 < unit.cols; ++x) {
      if (ok[x]) magnitudes.push_back(std::abs(r[x]));
    }
  }
  if (magnitudes.empty()) return 0;
  const auto middle = magnitudes.begin() + static_cast<std::ptrdiff_t>(magnitudes.size() / 2);
  std::nth_element(magnitudes.begin(), middle, magnitudes.end());
  // 1.4826 · median |x| is σ for a Gaussian; the kernel's squared weights sum to 36.
  return 1.4826 * *middle / 6.0;
}

double Ssim(const cv::Mat& a, const cv::Mat& b, const SsimOptions& options) {
  if (a.size() != b.size()) throw InputError("SSIM needs images of the same size");
  if (options.window_px % 2 == 0 || a.cols < options.window_px || a.rows < options.window_px) {
    throw InputError("SSIM: images must be at least one (odd-sized) window large");
  }
  const cv::Mat x = ToUnitRange(a), y = ToUnitRange(b);
  const cv::Mat kernel = cv::getGaussianKernel(options.window_px, options.sigma_px, CV_64F);
  const double c1 = std::pow(options.k1 * options.dynamic_range, 2);
  const double c2 = std::pow(options.k2 * options.dynamic_range, 2);
  const bool replicate = options.replicate_border;
  const cv::Mat mu_x = WindowMean(x, kernel, replicate), mu_y = WindowMean(y, kernel, replicate);
  const cv::Mat xx = WindowMean(x.mul(x), kernel, replicate);
  const cv::Mat yy = WindowMean(y.mul(y), kernel, replicate);
  const cv::Mat xy = WindowMean(x.mul(y), kernel, replicate);
  double sum = 0;
  for (int r = 0; r < mu_x.rows; ++r) {
    for (int c = 0; c < mu_x.cols; ++c) {
      const double mx = mu_x.at<double>(r, c), my = mu_y.at<double>(r, c);
      // Each term is formed symmetrically in x and y, so that SSIM(x, x) = 1 exactly.
      const double var_x = xx.at<double>(r, c) - mx * mx;
      const double var_y = yy.at<double>(r, c) - my * my;
      const double cov = xy.at<double>(r, c) - mx * my;
      sum +=
          ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (var_x + var_y + c2));
    }
  }
  return sum / static_cast<double>(mu_x.total());
}

NccMatch MatchNcc(const cv::Mat& image, const cv::Mat& templ) {
  if (templ.cols > image.cols || templ.rows > image.rows) {
    throw InputError("NCC: the template is larger than the image");
  }
  cv::Mat f, t;
  ToUnitRange(image).convertTo(f, CV_32F);
  ToUnitRange(templ).convertTo(t, CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(t, mean, stddev);
  if (!(stddev[0] > 0)) throw InputError("NCC: the template is constant");
  cv::Mat gamma;
  cv::matchTemplate(f, t, gamma, cv::TM_CCOEFF_NORMED);  // eq. 1
  cv::patchNaNs(gamma, -1.0);
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(gamma, nullptr, &peak, nullptr, &at);
  NccMatch match{peak, at.x, at.y, static_cast<double>(at.x), static_cast<double>(at.y)};
  // Sub-pixel: the vertex of the parabola through the peak and its two neighbours, per axis.
  auto refine = [&](float minus, float centre, float plus) {
    const double denominator = minus - 2.0 * centre + plus;
    return denominator < 0 ? 0.5 * (minus - plus) / denominator : 0.0;
  };
  if (at.x > 0 && at.x + 1 < gamma.cols) {
    match.subpixel_x += refine(
        gamma.at<float>(at.y, at.x - 1), gamma.at<float>(at), gamma.at<float>(at.y, at.x + 1));
  }
  if (at.y > 0 && at.y + 1 < gamma.rows) {
    match.subpixel_y += refine(
        gamma.at<float>(at.y - 1, at.x), gamma.at<float>(at), gamma.at<float>(at.y + 1, at.x));
  }
  return match;
}

}  // namespace celestim
