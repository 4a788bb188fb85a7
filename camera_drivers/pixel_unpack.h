// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Turning camera payloads into images of the native depth (camera.h: CV_8UC1, or CV_16UC1 with
// the value in the low bits). Packed layouts follow the GigE Vision pixel formats (GenICam PFNC,
// "GigE Vision packed"): Mono12Packed stores two pixels in three bytes as
//   byte 0 = p0[11:4], byte 1 = p1[3:0] << 4 | p0[3:0], byte 2 = p1[11:4];
// Mono10Packed likewise with byte 1 = p1[1:0] << 4 | p0[1:0], bytes 0 and 2 the upper 8 bits.
// Unpacked deeper formats are 16-bit little endian.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

#include "camera_drivers/camera.h"

namespace celestim {

// Bytes a `width` x `height` image of `format` occupies.
std::size_t PayloadBytes(PixelFormat format, int width, int height);

// Decodes `bytes` (at least PayloadBytes long; fewer bytes leave the rest of the image 0) into a
// new image of the native depth. Returns the number of payload bytes that were used.
std::size_t UnpackPixels(PixelFormat format,
                         const std::uint8_t* bytes,
                         std::size_t size,
                         int width,
                         int height,
                         cv::Mat& image);

// The inverse, for the fakes and the tests: `image` (CV_8UC1 for Mono8, CV_16UC1 otherwise, the
// value masked to the format's bits) into `bytes` (PayloadBytes long).
void PackPixels(PixelFormat format, const cv::Mat& image, std::uint8_t* bytes);

}  // namespace celestim
