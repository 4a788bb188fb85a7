// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// One band of a raster through GDAL, with GDAL's messages turned into InputError.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace celestim {

struct GdalBand {
  cv::Mat values;  // CV_64FC1, as stored (no scale/offset applied)
  double scale = 1, offset = 0;
  std::optional<double> nodata;
  std::string driver;  // the GDAL driver that opened it
  int bands = 1;
};

// Opens `path` with the named driver only (e.g. "ISIS3", "PDS", "PDS4", "FITS") and reads band
// `band` (1-based). Throws InputError with GDAL's message when the driver is missing or the file
// cannot be read.
GdalBand ReadGdalBand(const std::string& path, const std::string& driver_name, int band = 1);

// The metadata GDAL holds in a domain (e.g. "xml:PDS4"): the first string, "" when none.
std::string ReadGdalMetadataDomain(const std::string& path,
                                   const std::string& driver_name,
                                   const std::string& domain);

}  // namespace celestim
