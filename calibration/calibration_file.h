// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The calibration folder: calibration.json (format in docs/calibration.md: date, device ids,
// resolutions, models, residuals) and float32 TIFF maps beside it (dense screen ↔ camera maps,
// black frame, flat field). Every file is written atomically. The geometric and photometric
// parts are written by separate runs into the same folder; each keeps the other's part when
// the devices match.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/geometric.h"
#include "calibration/photometric.h"

namespace celestim {

struct BenchDevices {
  std::string display_id;  // Display::Describe() or a mock's id
  cv::Size screen_size;
  int screen_bits = 8;
  std::string camera_id;  // CameraInfo::id
  cv::Size camera_size;   // ROI size the calibration was made at
};

struct Calibration {
  BenchDevices devices;
  std::string geometric_date_utc;  // ISO 8601, empty when absent
  std::string photometric_date_utc;
  std::optional<GeometricCalibration> geometric;
  std::optional<PhotometricCalibration> photometric;
  // The quality gates (calibration/quality.h) each part failed when it was kept anyway
  // (`celestim calibrate … --accept-poor`); empty for a part that passed. Every run that uses the
  // calibration says so.
  std::vector<std::string> geometric_below_gates;
  std::vector<std::string> photometric_below_gates;
};

// "2026-12-13T01:23:45Z".
std::string UtcNow();

void SaveCalibration(const std::string& folder, const Calibration& calibration);
// Throws InputError (ConfigError for JSON fields) naming the file and field.
Calibration LoadCalibration(const std::string& folder);

// Throws InputError unless the calibration was made for these devices and resolutions; the
// message names what differs (made for … / now …).
void CheckCalibrationDevices(const Calibration& calibration, const BenchDevices& now);

// Loads and checks in one step (what the HIL runner calls); `need_photometric` also requires
// the photometric part.
Calibration LoadCalibrationFor(const std::string& folder,
                               const BenchDevices& now,
                               bool need_photometric);

// The result of `celestim calibrate check`, kept in the folder as last_check.json, so that a
// run's console shows when the bench was last checked and whether it had moved.
struct CheckRecord {
  std::string date_utc;
  double rms_px = 0, max_px = 0;
  int count = 0;
  double tolerance_rms_px = 0;
  bool passed = false;
};
void SaveCheckRecord(const std::string& folder, const CheckRecord& record);

// What a monitor shows of a calibration folder: {"folder", "geometric_date_utc",
// "photometric_date_utc", "geometric_residuals_png" (its path, or null), "below_gates": [...],
// "last_check": {"date_utc", "rms_px", "max_px", "count", "tolerance_rms_px", "passed"} or null}.
// Never throws: a folder it cannot read gives {"folder", "error"}.
nlohmann::json CalibrationStatus(const std::string& folder);

}  // namespace celestim
