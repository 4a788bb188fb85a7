// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Image and file output. Every writer goes through WriteFileAtomically: the bytes land in a
// temporary file in the target directory, which is renamed over the target only when complete,
// so a crash or an error never leaves a half-written file under the final name.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace celestim {

// Writes `bytes` to `path` through "<path>.tmp-<pid>" and rename(2). Creates missing parent
// directories. Throws InputError naming the path on failure (and removes the temporary file).
void WriteFileAtomically(const std::string& path, const std::vector<unsigned char>& bytes);
void WriteTextAtomically(const std::string& path, const std::string& text);

// Radiance (CV_32FC1) to digital numbers: dn = round(clamp(L / full_scale, 0, 1) · (2^bits − 1)),
// as CV_8UC1 (bits ≤ 8) or CV_16UC1 (9 to 16 bits). Saturates at any radiance (never wraps); NaN
// gives 0.
cv::Mat QuantizeRadiance(const cv::Mat& radiance, double radiance_full_scale, int bit_depth);

// PNG of a CV_8UC1/CV_16UC1 image; float32 TIFF of a CV_32FC1 or CV_32FC3 image (exact round
// trip through ReadImage; channel 0 of a 3-channel map reads back as channel 0).
void WritePng(const std::string& path, const cv::Mat& image);
void WriteFloatTiff(const std::string& path, const cv::Mat& image);

// The factor that maps an image depth to [0, 1]: 1/255 for CV_8U, 1/65535 for CV_16U, 1 for
// float; nullopt for other depths.
std::optional<double> UnitScaleOfDepth(int depth);

// Reads any image OpenCV can decode, unchanged in depth and channels. Throws InputError.
cv::Mat ReadImage(const std::string& path);

}  // namespace celestim
