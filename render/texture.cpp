// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/texture.h"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/gltf_io.h"
#include "core/image_io.h"

namespace celestim {
namespace {

int WrapIndex(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

int ClampIndex(int i, int n) { return std::clamp(i, 0, n - 1); }

}  // namespace

Texture::Texture(cv::Mat image) : image_(std::move(image)) {
  CV_Assert(image_.type() == CV_32FC1 && !image_.empty());
}

Texture Texture::Load(const std::string& path) {
  if (IsGltfFile(path)) {
    // A glTF file's base-colour texture, already linear albedo factors.
    cv::Mat values = LoadGltfBaseColor(path);
    if (values.empty()) throw InputError(path + ": no material with a base-colour texture");
    return Texture(values);
  }
  cv::Mat image = ReadImage(path);
  if (image.channels() == 3) {
    cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, image, cv::COLOR_BGRA2GRAY);
  } else if (image.channels() != 1) {
    throw InputError(path + ": texture must have 1, 3 or 4 channels, not " +
                     std::to_string(image.channels()));
  }
  const std::optional<double> scale = UnitScaleOfDepth(image.depth());
  if (!scale) throw InputError(path + ": unsupported texture pixel type");
  cv::Mat values;
  image.convertTo(values, CV_32F, *scale);
  if (!cv::checkRange(values, /*quiet=*/true, nullptr, 0.0, 1e30)) {
    throw InputError(path + ": texture has negative or non-finite values");
  }
  return Texture(values);
}

double Texture::Bilinear(double x, double y, bool wrap_x, bool wrap_y) const {
  const double fx = x - 0.5, fy = y - 0.5;  // texel centres at integers
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  const double tx = fx - x0, ty = fy - y0;
  auto at = [&](int col, int row) {
    col = wrap_x ? WrapIndex(col, image_.cols) : ClampIndex(col, image_.cols);
    row = wrap_y ? WrapIndex(row, image_.rows) : ClampIndex(row, image_.rows);
    return static_cast<double>(image_.at<float>(row, col));
  };
  return (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) +
         ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
}

double Texture::SampleEquirectangular(const Eigen::Vector3d& p, bool longitude_from_zero) const {
  const double r = p.norm();
  if (!(r > 0)) return Bilinear(0.5 * image_.cols, 0.5 * image_.rows, true, false);
  double longitude = std::atan2(p.y(), p.x());  // (−π, π]
  if (longitude_from_zero) {
    if (longitude < 0) longitude += 2.0 * std::numbers::pi;
  } else {
    longitude += std::numbers::pi;
  }
  const double latitude = std::asin(std::clamp(p.z() / r, -1.0, 1.0));
  const double x = longitude / (2.0 * std::numbers::pi) * image_.cols;
  const double y = (0.5 * std::numbers::pi - latitude) / std::numbers::pi * image_.rows;
  return Bilinear(x, y, /*wrap_x=*/true, /*wrap_y=*/false);
}

double Texture::SampleUv(double u, double v) const {
  return Bilinear(u * image_.cols, (1.0 - v) * image_.rows, /*wrap_x=*/true, /*wrap_y=*/true);
}

}  // namespace celestim
