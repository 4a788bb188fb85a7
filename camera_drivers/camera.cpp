// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/camera.h"

#include <array>
#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

struct PixelFormatEntry {
  PixelFormat format;
  std::string_view name;
  int bits;
};

constexpr std::array<PixelFormatEntry, 6> kPixelFormats{{
    {PixelFormat::kMono8, "Mono8", 8},
    {PixelFormat::kMono10, "Mono10", 10},
    {PixelFormat::kMono10Packed, "Mono10Packed", 10},
    {PixelFormat::kMono12, "Mono12", 12},
    {PixelFormat::kMono12Packed, "Mono12Packed", 12},
    {PixelFormat::kMono16, "Mono16", 16},
}};

const PixelFormatEntry& Entry(PixelFormat format) {
  for (const PixelFormatEntry& entry : kPixelFormats) {
    if (entry.format == format) return entry;
  }
  return kPixelFormats[0];  // unreachable: every enumerator is in the table
}

}  // namespace

std::string_view PixelFormatName(PixelFormat format) { return Entry(format).name; }

int PixelFormatBits(PixelFormat format) { return Entry(format).bits; }

PixelFormat ParsePixelFormat(std::string_view name) {
  std::string accepted;
  for (const PixelFormatEntry& entry : kPixelFormats) {
    if (entry.name == name) return entry.format;
    accepted += (accepted.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw InputError("unknown pixel format '" + std::string(name) + "' (accepted: " + accepted + ")");
}

std::string_view GrabStatusName(GrabStatus status) {
  switch (status) {
    case GrabStatus::kComplete:
      return "complete";
    case GrabStatus::kIncomplete:
      return "incomplete";
    case GrabStatus::kTimeout:
      return "timeout";
    case GrabStatus::kDisconnected:
      return "disconnected";
  }
  return "unknown";
}

}  // namespace celestim
