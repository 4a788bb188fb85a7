// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/psf.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
// Largest kernel half-width: 256 px (a 513² kernel; OpenCV convolves it through the DFT).
constexpr int kMaxKernelRadiusPx = 256;

double FocalLengthPx(const CameraModel& camera) { return std::sqrt(camera.fx() * camera.fy()); }

}  // namespace

cv::Mat PixelIntegratedGaussian(double sigma_px, int radius_px) {
  cv::Mat kernel(2 * radius_px + 1, 1, CV_64F);
  for (int i = -radius_px; i <= radius_px; ++i) {
    double value = i == 0 ? 1.0 : 0.0;
    if (sigma_px > 0) {
      const double scale = 1.0 / (sigma_px * std::numbers::sqrt2);
      value = 0.5 * (std::erf((i + 0.5) * scale) - std::erf((i - 0.5) * scale));
    }
    kernel.at<double>(i + radius_px) = value;
  }
  return kernel / cv::sum(kernel)[0];
}

namespace {

int GaussianRadiusPx(double sigma_px) {
  return std::clamp(static_cast<int>(std::ceil(4.0 * sigma_px)), 1, kMaxKernelRadiusPx);
}

cv::Mat GaussianSumKernel(const std::vector<GaussianComponent>& gaussians) {
  int radius = 1;
  for (const GaussianComponent& g : gaussians)
    radius = std::max(radius, GaussianRadiusPx(g.sigma_px));
  cv::Mat kernel = cv::Mat::zeros(2 * radius + 1, 2 * radius + 1, CV_64F);
  for (const GaussianComponent& g : gaussians) {
    const cv::Mat k = PixelIntegratedGaussian(g.sigma_px, radius);
    kernel += g.weight * (k * k.t());
  }
  return kernel / cv::sum(kernel)[0];
}

// Airy pattern integrated over each pixel. λ f / D is the pattern's scale in pixels; the profile
// is tabulated along the radius (1/64 of that scale per step) and each pixel averaged over an
// n × n sub-grid, n chosen so that a ring (about λ f / D wide) gets several samples.
cv::Mat AiryKernel(const PsfDesc& psf, const CameraModel& camera) {
  const double f_px = FocalLengthPx(camera);
  const double wavelength_m = psf.wavelength_nm * 1e-9;
  const double scale_px = wavelength_m * f_px / psf.aperture_diameter_m;  // λ f / D
  const int radius =
      std::clamp(static_cast<int>(std::ceil(10.25 * scale_px)), 2, kMaxKernelRadiusPx);
  const int sub = std::clamp(static_cast<int>(std::ceil(8.0 / scale_px)), 3, 33);
  // v(ρ) = π D sin θ / λ with tan θ = ρ / f.
  const auto v_of = [&](double rho_px) {
    return kPi * psf.aperture_diameter_m / wavelength_m * rho_px / std::hypot(rho_px, f_px);
  };
  const double step_px = scale_px / 64.0;
  const double max_rho = std::sqrt(2.0) * (radius + 1);
  const int table_size = static_cast<int>(std::ceil(max_rho / step_px)) + 2;
  std::vector<double> table(static_cast<std::size_t>(table_size));
  for (int i = 0; i < table_size; ++i) {
    table[static_cast<std::size_t>(i)] = AiryIntensity(v_of(i * step_px), psf.central_obscuration);
  }
  const auto profile = [&](double rho_px) {
    const double t = rho_px / step_px;
    const int i = std::min(static_cast<int>(t), table_size - 2);
    const double w = t - i;
    return (1 - w) * table[static_cast<std::size_t>(i)] +
           w * table[static_cast<std::size_t>(i + 1)];
  };
  cv::Mat kernel(2 * radius + 1, 2 * radius + 1, CV_64F);
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      double sum = 0;
      for (int j = 0; j < sub; ++j) {
        const double dy = y - 0.5 + (j + 0.5) / sub;
        for (int i = 0; i < sub; ++i) {
          const double dx = x - 0.5 + (i + 0.5) / sub;
          sum += profile(std::hypot(dx, dy));
        }
      }
      kernel.at<double>(y + radius, x + radius) = sum;
    }
  }
  return kernel / cv::sum(kernel)[0];
}

}  // namespace

double AiryIntensity(double v, double central_obscuration) {
  const double e = central_obscuration;
  // 2 J1(x) / x → 1 as x → 0.
  const auto jinc = [](double x) {
    return std::abs(x) < 1e-8 ? 1.0 - x * x / 8.0 : 2.0 * std::cyl_bessel_j(1.0, x) / x;
  };
  const double amplitude = (jinc(v) - e * e * jinc(e * v)) / (1.0 - e * e);
  return amplitude * amplitude;
}

OpticsDesc GaussianOptics(double sigma_px) {
  OpticsDesc optics;
  if (sigma_px > 0) {
    PsfDesc psf;
    psf.kind = PsfDesc::Kind::kGaussian;
    psf.gaussians.emplace_back(1.0, sigma_px);
    optics.psf.emplace_back(0.0, psf);
  }
  return optics;
}

cv::Mat PsfKernel(const PsfDesc& psf, const CameraModel& camera) {
  switch (psf.kind) {
    case PsfDesc::Kind::kGaussian:
    case PsfDesc::Kind::kGaussianSum:
      return GaussianSumKernel(psf.gaussians);
    case PsfDesc::Kind::kAiry:
      return AiryKernel(psf, camera);
    case PsfDesc::Kind::kImage:
      if (psf.kernel.empty()) throw InputError(psf.file + ": the PSF image was not loaded");
      return psf.kernel.clone();
  }
  throw InputError("unknown PSF kind");
}

PsfOperator::PsfOperator(const OpticsDesc& optics, const CameraModel& camera) : camera_(camera) {
  for (const FieldPsf& field : optics.psf) {
    cv::Mat kernel = PsfKernel(field.psf, camera);
    if (kernel.cols / 2 >= camera.width() || kernel.rows / 2 >= camera.height()) {
      throw InputError("the PSF kernel (" + std::to_string(kernel.cols) + " × " +
                       std::to_string(kernel.rows) + " px) is larger than the image (" +
                       std::to_string(camera.width()) + " × " + std::to_string(camera.height()) +
                       " px)");
    }
    // filter2D correlates; convolving with a PSF that is not symmetric needs it turned round.
    cv::flip(kernel, kernel, -1);
    cv::Mat kernel32;
    kernel.convertTo(kernel32, CV_32F);
    kernels_.push_back(kernel32);
    field_radii_.push_back(field.field_radius);
    const bool gaussian =
        field.psf.kind == PsfDesc::Kind::kGaussian || field.psf.kind == PsfDesc::Kind::kGaussianSum;
    gaussians_.push_back(gaussian ? field.psf.gaussians : std::vector<GaussianComponent>{});
  }
}

cv::Mat PsfOperator::FieldWeight(std::size_t i) const {
  const std::size_t n = field_radii_.size();
  double r_max = 0;
  for (const double u : {0.0, static_cast<double>(camera_.width())}) {
    for (const double v : {0.0, static_cast<double>(camera_.height())}) {
      r_max = std::max(r_max, std::hypot(u - camera_.cx(), v - camera_.cy()));
    }
  }
  cv::Mat weight(camera_.height(), camera_.width(), CV_32F);
  for (int row = 0; row < weight.rows; ++row) {
    float* out = weight.ptr<float>(row);
    for (int col = 0; col < weight.cols; ++col) {
      const double r = std::hypot(col + 0.5 - camera_.cx(), row + 0.5 - camera_.cy()) / r_max;
      // Hat function of PSF i over the sorted radii; flat beyond the first and the last.
      double w = 0;
      const double ri = field_radii_[i];
      if (r <= ri) {
        w = i == 0 ? 1.0
                   : std::clamp((r - field_radii_[i - 1]) / (ri - field_radii_[i - 1]), 0.0, 1.0);
      } else {
        w = i + 1 == n
                ? 1.0
                : std::clamp((field_radii_[i + 1] - r) / (field_radii_[i + 1] - ri), 0.0, 1.0);
      }
      out[col] = static_cast<float>(w);
    }
  }
  return weight;
}

cv::Mat PsfOperator::Convolve(std::size_t i, const cv::Mat& image) const {
  cv::Mat out;
  const std::vector<GaussianComponent>& gaussians = gaussians_[i];
  if (gaussians.empty()) {
    cv::filter2D(image, out, CV_32F, kernels_[i], cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    return out;
  }
  // A Gaussian sum is separable component by component: 2 (2R + 1) taps per pixel each
  // instead of (2R + 1)².
  out = cv::Mat::zeros(image.size(), CV_32F);
  cv::Mat component;
  for (const GaussianComponent& g : gaussians) {
    if (g.sigma_px == 0) {
      out += g.weight * image;
      continue;
    }
    cv::Mat k;
    PixelIntegratedGaussian(g.sigma_px, GaussianRadiusPx(g.sigma_px)).convertTo(k, CV_32F);
    cv::sepFilter2D(image, component, CV_32F, k, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    if (gaussians.size() == 1) return component;
    cv::scaleAdd(component, g.weight, out, out);
  }
  return out;
}

cv::Mat PsfOperator::Apply(const cv::Mat& radiance) const {
  if (radiance.type() != CV_32FC1 || radiance.cols != camera_.width() ||
      radiance.rows != camera_.height()) {
    throw InputError("PsfOperator::Apply: expected a CV_32FC1 image of " +
                     std::to_string(camera_.width()) + " × " + std::to_string(camera_.height()) +
                     " px");
  }
  if (kernels_.empty()) return radiance.clone();
  if (kernels_.size() == 1) return Convolve(0, radiance);
  cv::Mat out = cv::Mat::zeros(radiance.size(), CV_32F);
  for (std::size_t i = 0; i < kernels_.size(); ++i) {
    const cv::Mat weight = FieldWeight(i);
    if (cv::countNonZero(weight) == 0) continue;
    out += Convolve(i, radiance.mul(weight));
  }
  return out;
}

}  // namespace celestim
