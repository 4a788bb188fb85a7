// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// ISIS3 cubes: the PVL label, band 1 of the core (through GDAL's ISIS3 driver, after celestim
// has checked the label and the file size), and the binary tables (InstrumentPointing,
// InstrumentPosition, BodyRotation, SunPosition, ...) that GDAL does not expose.
//
// Pixels: value = Base + Multiplier · stored; ISIS special pixels (NULL, LRS, LIS, HIS, HRS)
// become NaN.

#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mission/pvl.h"

namespace celestim {

struct IsisTable {
  std::string name;
  std::vector<std::string> fields;           // field names, in record order (arrays flattened
                                             // as NAME[0], NAME[1], ...)
  std::vector<std::vector<double>> records;  // numeric fields (Text fields are skipped)
  PvlNode label;                             // the Table object

  // Column of a field in each record; throws InputError naming the table and field.
  std::size_t Column(const std::string& field) const;
};

struct IsisCube {
  std::string path;
  PvlNode label;
  cv::Mat band;  // CV_32FC1, band 1
  std::map<std::string, IsisTable> tables;
};

// Throws InputError naming the file and the keyword (missing Samples, unknown pixel Type, ...)
// or the size problem (data shorter than the label says).
IsisCube ReadIsisCube(const std::string& path);

// Only the label and tables (no pixels).
std::map<std::string, IsisTable> ReadIsisTables(const std::string& path, const PvlNode& label);

}  // namespace celestim
