// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/pixel_unpack.h"

#include <algorithm>
#include <cstring>

namespace celestim {
namespace {

bool IsPacked(PixelFormat format) {
  return format == PixelFormat::kMono10Packed || format == PixelFormat::kMono12Packed;
}

// Two pixels from three bytes of a GigE Vision packed format with `bits` (10 or 12) per pixel.
void UnpackPair(const std::uint8_t* in, int bits, std::uint16_t& p0, std::uint16_t& p1) {
  const int low_bits = bits - 8;
  const std::uint8_t low_mask = static_cast<std::uint8_t>((1u << low_bits) - 1);
  p0 = static_cast<std::uint16_t>((in[0] << low_bits) | (in[1] & low_mask));
  p1 = static_cast<std::uint16_t>((in[2] << low_bits) | ((in[1] >> 4) & low_mask));
}

void PackPair(std::uint16_t p0, std::uint16_t p1, int bits, std::uint8_t* out) {
  const int low_bits = bits - 8;
  const std::uint16_t low_mask = static_cast<std::uint16_t>((1u << low_bits) - 1);
  out[0] = static_cast<std::uint8_t>(p0 >> low_bits);
  out[1] = static_cast<std::uint8_t>(((p1 & low_mask) << 4) | (p0 & low_mask));
  out[2] = static_cast<std::uint8_t>(p1 >> low_bits);
}

}  // namespace

std::size_t PayloadBytes(PixelFormat format, int width, int height) {
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (format == PixelFormat::kMono8) return pixels;
  if (IsPacked(format)) return (pixels * 3 + 1) / 2;
  return pixels * 2;
}

std::size_t UnpackPixels(PixelFormat format,
                         const std::uint8_t* bytes,
                         std::size_t size,
                         int width,
                         int height,
                         cv::Mat& image) {
  const int type = format == PixelFormat::kMono8 ? CV_8UC1 : CV_16UC1;
  image.create(height, width, type);
  const std::size_t needed = PayloadBytes(format, width, height);
  const std::size_t used = std::min(needed, size);
  if (used < needed) image.setTo(0);
  if (!IsPacked(format)) {
    // Mono8 and 16-bit little endian (this host is little endian too): a plain copy.
    std::memcpy(image.data, bytes, used);
    return used;
  }
  const int bits = PixelFormatBits(format);
  const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  auto* out = reinterpret_cast<std::uint16_t*>(image.data);
  std::size_t pixel = 0;
  std::size_t offset = 0;
  for (; offset + 3 <= used && pixel + 1 < pixels; offset += 3, pixel += 2) {
    std::uint16_t p0 = 0;
    std::uint16_t p1 = 0;
    UnpackPair(bytes + offset, bits, p0, p1);
    out[pixel] = p0;
    out[pixel + 1] = p1;
  }
  if (pixel + 1 == pixels && offset + 2 <= used) {
    // An odd pixel count ends with a lone pixel in two bytes.
    const std::uint8_t last[3] = {bytes[offset], bytes[offset + 1], 0};
    std::uint16_t p1 = 0;
    UnpackPair(last, bits, out[pixel], p1);
  }
  return used;
}

void PackPixels(PixelFormat format, const cv::Mat& image, std::uint8_t* bytes) {
  const cv::Mat continuous = image.isContinuous() ? image : image.clone();
  const std::size_t pixels = continuous.total();
  if (!IsPacked(format)) {
    std::memcpy(bytes, continuous.data, PayloadBytes(format, image.cols, image.rows));
    return;
  }
  const int bits = PixelFormatBits(format);
  const auto* in = reinterpret_cast<const std::uint16_t*>(continuous.data);
  std::size_t pixel = 0;
  std::size_t offset = 0;
  for (; pixel + 1 < pixels; pixel += 2, offset += 3) {
    PackPair(in[pixel], in[pixel + 1], bits, bytes + offset);
  }
  if (pixel + 1 == pixels) {
    std::uint8_t last[3];
    PackPair(in[pixel], 0, bits, last);
    bytes[offset] = last[0];
    bytes[offset + 1] = last[1];
  }
}

}  // namespace celestim
