// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Images as missions publish them, read into one record: the pixels in the physical unit the
// file states (DN, I/F, radiance) and the metadata as typed fields.
//
// Formats (picked by extension, then by content):
//   .cub                 ISIS3 cube: label (PVL), band 1 through GDAL's ISIS3 driver, and the
//                        tables spiceinit attaches (mission/isis_cube.h), read by celestim
//   .fits .fit .fts      FITS through cfitsio (BSCALE/BZERO applied, header keywords)
//   .img .lbl            PDS3 through GDAL's PDS driver, attached or detached label (PVL)
//   .xml                 PDS4 through GDAL's PDS4 driver (every element of the label as a
//                        keyword "PDS4/<path of element names>", via libxml2)
//   .tif .tiff .png      processed frames (8/16-bit DN or float), through OpenCV
// Geometry (ObservationGeometry) is filled only when the file carries all of it: an ISIS cube
// after spiceinit, or a label whose keywords a keyword map reads (mission/keyword_geometry.h);
// MissingGeometry() names what is absent. Kernels fill the rest (mission/kernel_observation.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera_model.h"

namespace celestim {

enum class PixelUnit { kDn, kIOverF, kRadiance, kUnknown };
const char* PixelUnitName(PixelUnit unit);

// The detector as the label describes it, for the image as stored (after any reduction).
struct CameraIntrinsics {
  int width_px = 0, height_px = 0;  // the stored image
  double fx_px = 0, fy_px = 0;      // focal length in stored pixels
  double cx_px = 0, cy_px = 0;      // principal point, celestim convention (pixel centres +0.5)
  BrownConrady distortion;
  double focal_length_mm = 0, pixel_pitch_mm = 0;  // of the full-resolution detector
  double reduction_x = 1, reduction_y = 1;         // full-resolution pixels per stored pixel
  std::string source;                              // where the values came from
  // The stored frame is the mirror image of the camera's view (ISIS TRANSX/TRANSY < 0: samples
  // or lines run against the instrument's +X/+Y). cx/cy/distortion above are for the view, the
  // stored frame flipped back (CameraViewImage).
  bool columns_reversed = false, rows_reversed = false;
  // celestim's camera frame (+X along samples, +Y along lines) in the instrument frame's axes:
  // the identity unless the detector's samples run along the instrument's Y (TRANSY's sample
  // term, as LRO NAC's), where rows/columns swap axes.
  Eigen::Matrix3d camera_from_instrument = Eigen::Matrix3d::Identity();
  CameraModel Model() const;
};

// A line-scan (push-broom) frame: every stored row is its own exposure, at its own time and pose.
// Row r (0-based) is exposed at
//   ET(clock_start) + clock_offset_s + (first_line + r · lines_per_row − 0.5) · line_period_s
// with first_line the full image's line (ISIS numbering, first line's centre at 1) of row 0's
// centre.
struct LineScan {
  double line_period_s = 0;
  double first_line = 1;
  double lines_per_row = 1;
  std::string clock_start;  // spacecraft clock count (needs the SCLK kernel)
  int clock_id = 0;         // NAIF clock id
  double clock_offset_s = 0;
  std::string rule;  // the timing rule, in words
  // The detector line's camera: width × 1 px, its row at the line (v = 0.5).
  CameraModel line_camera;
  double RowEt(double clock_et, int row) const {
    return clock_et + clock_offset_s + (first_line + row * lines_per_row - 0.5) * line_period_s;
  }
};

// Everything in J2000 (EME2000), km, at the image epoch, as a spiceinit'ed cube stores it.
struct ObservationGeometry {
  double ephemeris_time_s = 0;              // TDB seconds past J2000
  Eigen::Vector3d spacecraft_from_body_km;  // target centre → spacecraft
  Eigen::Vector3d sun_from_body_km;         // target centre → Sun
  Eigen::Matrix3d camera_from_j2000;        // instrument frame (+Z boresight, +X samples, +Y lines)
  Eigen::Matrix3d body_from_j2000;          // target body-fixed frame
  // Where each item came from and how it was converted, in words (for import.json).
  std::vector<std::string> provenance;
  // NAIF id of the frame camera_from_j2000 is of (0: the instrument's own). An ISIS pointing
  // table may end at the spacecraft's frame (OSIRIS-REx MapCam's), short of the instrument's.
  int camera_frame = 0;
};

struct MissionMetadata {
  std::string format;  // "ISIS3", "FITS", "PDS3", "PDS4", "TIFF", "PNG"
  std::string mission, spacecraft, instrument, target;
  std::optional<std::string> utc;  // start of exposure, ISO 8601
  std::string utc_source;          // "label" or "file name"
  std::optional<double> ephemeris_time_s;
  std::optional<double> exposure_s;
  std::optional<CameraIntrinsics> camera;
  std::optional<ObservationGeometry> geometry;
  std::optional<Eigen::Vector3d> body_radii_km;  // triaxial radii the label gives
  // Right ascension / declination the label states for its reference pixel (degrees, J2000;
  // for TAGCAMS it is the boresight).
  std::optional<double> reference_ra_deg, reference_dec_deg;
  std::map<std::string, std::string> keywords;  // every label keyword, "Group/Name" → text
  // The keyword map (mission/keyword_geometry.h) that matched the label, and what it could not
  // find there (one line each); empty when none matched.
  std::string keyword_map;
  std::vector<std::string> keyword_missing;
  int instrument_frame = 0;  // NAIF id of the instrument's frame, when the label gives it
  // Line-scan frames: the timing, and once the times are known (kernels) one geometry per stored
  // row; `geometry` is then the middle row's.
  std::optional<LineScan> line_scan;
  std::vector<ObservationGeometry> row_geometry;
};

struct MissionImage {
  std::string path;
  cv::Mat pixels;  // CV_32FC1 in `unit`; NaN where the file marks a pixel as special/missing
  PixelUnit unit = PixelUnit::kUnknown;
  // The largest value the detector/format can hold in `unit` (4095 for 12-bit DN, 255 for an
  // 8-bit frame); nullopt when unknown (physical units). Used to map the image to [0, 1].
  std::optional<double> full_scale;
  MissionMetadata metadata;
  // The file's geometry at any ephemeris time (an ISIS cube's tables, interpolated); empty when
  // the file has none.
  std::function<std::optional<ObservationGeometry>(double et)> geometry_at;
};

struct KeywordMap;

// Reads any supported file, then the label's geometry keywords through the first keyword map
// that matches it (`user_maps` first, then the built-in ones). Throws InputError naming the file
// and, for a missing or bad label entry, the keyword.
MissionImage ReadMissionImage(const std::string& path);
MissionImage ReadMissionImage(const std::string& path, const std::vector<KeywordMap>& user_maps);

MissionImage ReadIsisImage(const std::string& path);
MissionImage ReadFitsImage(const std::string& path);
MissionImage ReadPds3Image(const std::string& path);
MissionImage ReadPds4Image(const std::string& path);
MissionImage ReadRasterImage(const std::string& path);

// What is missing to reproduce the image: one line per absent item, naming what would supply
// it. Empty when the geometry and camera are complete.
std::vector<std::string> MissingGeometry(const MissionImage& image);

// The image on [0, 1] for validation: pixels / full_scale (or / max when unknown), special
// pixels set to 0.
cv::Mat UnitImage(const MissionImage& image);
// `stored` (an image of the stored frame's size) flipped as the camera model asks, so that it
// is what celestim's camera (+X right, +Y down) sees; unchanged without a camera or a mirror.
cv::Mat CameraViewImage(const MissionImage& image, const cv::Mat& stored);

}  // namespace celestim
