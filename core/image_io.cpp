// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace celestim {

void WriteFileAtomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code error;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), error);
  if (error) throw InputError(path + ": cannot create directory: " + error.message());
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      const std::string reason = std::strerror(errno);
      fs::remove(temporary, error);
      throw InputError(path + ": cannot write file: " + reason);
    }
  }
  fs::rename(temporary, target, error);
  if (error) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError(path + ": cannot rename temporary file: " + error.message());
  }
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomically(path, std::vector<unsigned char>(text.begin(), text.end()));
}

cv::Mat QuantizeRadiance(const cv::Mat& radiance, double radiance_full_scale, int bit_depth) {
  CV_Assert(radiance.type() == CV_32FC1);
  CV_Assert(bit_depth >= 1 && bit_depth <= 16);
  CV_Assert(radiance_full_scale > 0);
  const double max_dn = std::ldexp(1.0, bit_depth) - 1.0;
  // Clamped before scaling: convertTo goes through int32, so a value above 2³¹ / scale would wrap
  // to 0 instead of saturating (an overexposed body turned black). Values in range are untouched,
  // so the rounding below is the same as without the clamp; NaN becomes 0.
  cv::Mat bounded(radiance.size(), CV_32FC1);
  const float cap = static_cast<float>(2.0 * radiance_full_scale);
  for (int r = 0; r < radiance.rows; ++r) {
    const float* in = radiance.ptr<float>(r);
    float* out = bounded.ptr<float>(r);
    for (int c = 0; c < radiance.cols; ++c) {
      const float v = in[c];
      out[c] = v == v ? std::min(v, cap) : 0.0f;  // v != v: NaN
    }
  }
  cv::Mat dn;
  // convertTo rounds to nearest and saturates at 0 and the type's maximum.
  bounded.convertTo(dn, bit_depth <= 8 ? CV_8U : CV_16U, max_dn / radiance_full_scale);
  if (bit_depth != 8 && bit_depth != 16) cv::min(dn, max_dn, dn);
  return dn;
}

namespace {

void EncodeAndWrite(const std::string& path,
                    const std::string& extension,
                    const cv::Mat& image,
                    const std::vector<int>& params) {
  std::vector<unsigned char> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(extension, image, bytes, params);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot encode image: " + e.what());
  }
  if (!ok) throw InputError(path + ": cannot encode image as " + extension);
  WriteFileAtomically(path, bytes);
}

}  // namespace

void WritePng(const std::string& path, const cv::Mat& image) {
  CV_Assert(image.type() == CV_8UC1 || image.type() == CV_16UC1);
  EncodeAndWrite(path, ".png", image, {cv::IMWRITE_PNG_COMPRESSION, 3});
}

void WriteFloatTiff(const std::string& path, const cv::Mat& image) {
  CV_Assert(image.type() == CV_32FC1 || image.type() == CV_32FC3);
  // Lossless LZW named explicitly: without a compression parameter OpenCV (4.6) writes 3-channel
  // float images as SGILOG (LogLuv HDR), which moves normals and body_xyz by up to a few
  // percent. 5 is COMPRESSION_LZW (tiff.h).
  EncodeAndWrite(path, ".tiff", image, {cv::IMWRITE_TIFF_COMPRESSION, 5});
}

std::optional<double> UnitScaleOfDepth(int depth) {
  switch (depth) {
    case CV_8U:
      return 1.0 / 255.0;
    case CV_16U:
      return 1.0 / 65535.0;
    case CV_32F:
    case CV_64F:
      return 1.0;
    default:
      return std::nullopt;
  }
}

cv::Mat ReadImage(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw MissingFileError(path + ": image file not found");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    // OpenCV refuses headers it will not allocate for (e.g. a PNG declaring 10⁹ × 10⁹ pixels)
    // with an exception: bad input, not an internal error.
    throw InputError(path + ": cannot decode image: " + e.err);
  }
  if (image.empty()) throw InputError(path + ": cannot decode image");
  return image;
}

}  // namespace celestim
