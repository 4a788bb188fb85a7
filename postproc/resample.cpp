// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/resample.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr float kMinValidWeight = 1e-3f;

int OpenCvFlag(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::kBilinear:
      return cv::INTER_LINEAR;
    case Interpolation::kCubic:
      return cv::INTER_CUBIC;
    default:
      return cv::INTER_AREA;
  }
}

// The source index of each destination index along one axis, ⌊(2 i + 1) n_src / (2 n_dst)⌋.
void NearestIndices(int n_src, int n_dst, std::vector<int>& indices) {
  indices.resize(static_cast<std::size_t>(n_dst));
  for (int i = 0; i < n_dst; ++i) {
    indices[static_cast<std::size_t>(i)] = static_cast<int>(
        (static_cast<std::int64_t>(2 * i + 1) * n_src) / (2 * static_cast<std::int64_t>(n_dst)));
  }
}

// value · valid in the first channels and valid in the last (a cos, sin pair for angles).
void PremultiplyByValid(const cv::Mat& src, const cv::Mat& valid, ValueKind kind, cv::Mat& work) {
  const int cn = src.channels();
  const int work_cn = kind == ValueKind::kAngle ? 3 : cn + 1;
  work.create(src.size(), CV_32FC(work_cn));
  for (int row = 0; row < src.rows; ++row) {
    const float* in = src.ptr<float>(row);
    const unsigned char* ok = valid.ptr<unsigned char>(row);
    float* out = work.ptr<float>(row);
    for (int col = 0; col < src.cols; ++col, in += cn, out += work_cn) {
      const float w = ok[col] ? 1.0f : 0.0f;
      if (kind == ValueKind::kAngle) {
        out[0] = w * std::cos(in[0]);
        out[1] = w * std::sin(in[0]);
      } else {
        for (int c = 0; c < cn; ++c) out[c] = w * in[c];
      }
      out[work_cn - 1] = w;
    }
  }
}

// Divides the resampled sums by the resampled weight (or sets 0 where there is none).
void NormaliseByWeight(const cv::Mat& work, ValueKind kind, int cn, cv::Mat& dst) {
  const int work_cn = work.channels();
  dst.create(work.size(), CV_32FC(cn));
  for (int row = 0; row < work.rows; ++row) {
    const float* in = work.ptr<float>(row);
    float* out = dst.ptr<float>(row);
    for (int col = 0; col < work.cols; ++col, in += work_cn, out += cn) {
      const float w = in[work_cn - 1];
      if (!(w >= kMinValidWeight)) {
        for (int c = 0; c < cn; ++c) out[c] = 0.0f;
        continue;
      }
      if (kind == ValueKind::kAngle) {
        out[0] = std::atan2(in[1], in[0]);  // circular mean: the weight cancels
        continue;
      }
      for (int c = 0; c < cn; ++c) out[c] = in[c] / w;
      if (kind == ValueKind::kUnitVector) {
        const float norm = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
        if (norm > 0) {
          for (int c = 0; c < 3; ++c) out[c] /= norm;
        }
      }
    }
  }
}

}  // namespace

cv::Mat CropS1(const cv::Mat& source,
               const PostprocTransform& transform,
               double pad_value,
               cv::Mat& storage) {
  const cv::Rect window(
      transform.OriginUPx(), transform.OriginVPx(), transform.gamma_u_px, transform.gamma_v_px);
  const cv::Rect inside = window & cv::Rect(0, 0, source.cols, source.rows);
  if (inside == window) return source(window);
  storage.create(window.size(), source.type());
  storage.setTo(cv::Scalar::all(pad_value));
  if (!inside.empty()) {
    source(inside).copyTo(storage(inside - window.tl()));
  }
  return storage;
}

void ResizeNearest(const cv::Mat& src, cv::Size size, cv::Mat& dst) {
  std::vector<int> cols, rows;
  NearestIndices(src.cols, size.width, cols);
  NearestIndices(src.rows, size.height, rows);
  dst.create(size, src.type());
  const std::size_t pixel_bytes = src.elemSize();
  for (int row = 0; row < size.height; ++row) {
    const unsigned char* in = src.ptr<unsigned char>(rows[static_cast<std::size_t>(row)]);
    unsigned char* out = dst.ptr<unsigned char>(row);
    for (int col = 0; col < size.width; ++col) {
      std::memcpy(out + static_cast<std::size_t>(col) * pixel_bytes,
                  in + static_cast<std::size_t>(cols[static_cast<std::size_t>(col)]) * pixel_bytes,
                  pixel_bytes);
    }
  }
}

void ResizeS1ToS2(const cv::Mat& s1, cv::Size size, Interpolation interpolation, cv::Mat& s2) {
  if (s1.size() == size) {
    s1.copyTo(s2);  // s = 1: every method is the identity
  } else if (interpolation == Interpolation::kNearest) {
    ResizeNearest(s1, size, s2);
  } else {
    cv::resize(s1, s2, size, 0, 0, OpenCvFlag(interpolation));
  }
}

void ResizeValid(const cv::Mat& src,
                 const cv::Mat& valid,
                 cv::Size size,
                 Interpolation interpolation,
                 ValueKind kind,
                 cv::Mat& dst,
                 ResampleScratch& scratch) {
  CV_Assert(src.depth() == CV_32F && valid.type() == CV_8UC1 && valid.size() == src.size());
  if (kind == ValueKind::kAngle && src.channels() != 1) {
    throw InputError("postproc: an angle map must have one channel");
  }
  if (kind == ValueKind::kUnitVector && src.channels() != 3) {
    throw InputError("postproc: a unit-vector map must have three channels");
  }
  if (interpolation == Interpolation::kCubic) {
    // Negative cubic weights can make the valid weight vanish while the sums do not.
    throw InputError("postproc: float maps are resampled with area, bilinear or nearest");
  }
  if (interpolation == Interpolation::kNearest) {
    ResizeNearest(src, size, dst);
    return;
  }
  PremultiplyByValid(src, valid, kind, scratch.weighted);
  ResizeS1ToS2(scratch.weighted, size, interpolation, scratch.resized);
  NormaliseByWeight(scratch.resized, kind, src.channels(), dst);
}

}  // namespace celestim
