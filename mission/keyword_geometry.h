// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Observation geometry from the keywords a mission writes into its labels (PDS3, FITS, PDS4),
// read through a keyword map: JSON data saying which keyword holds which quantity, in which unit,
// frame and quaternion convention (docs/mission.md, "Keyword maps"). Missions name these each
// their own way, so the mapping is data: built-in maps for the conventions celestim knows and
// tests, and a user's own file (`--keyword-map FILE`).
//
//   {"name": "dawn-fc-pds3", "format": "PDS3",
//    "match": {"INSTRUMENT_HOST_ID": ["DAWN"], "INSTRUMENT_ID": ["FC1", "FC2"]},
//    "epoch": {"utc": ["START_TIME"], "spacecraft_clock": "SPACECRAFT_CLOCK_START_COUNT",
//              "exposure": {"keyword": "EXPOSURE_DURATION", "unit": "ms"},
//              "offset_s": 0.193, "reference": "centre"},
//    "vectors": {"target_from_spacecraft": {"keyword": "SC_TARGET_POSITION_VECTOR",
//                                           "unit": "km", "frame": "J2000"}, …},
//    "range_check": {"keyword": "TARGET_CENTER_DISTANCE", "unit": "km"},
//    "require": {"frame_spice_name": ["J2000"]},
//    "camera_attitude": {"keyword": "QUATERNION", "order": "scalar_first",
//                        "rotation": "reference_to_camera", "frame": "J2000"},
//    "kernels": {"spacecraft": "DAWN", "instrument": "DAWN_{INSTRUMENT_ID}_FILTER_{FILTER_NUMBER}",
//                "target": "{TARGET_NAME}", "pixel_centre_origin": 0}}
//
// Vectors are named X_from_Y: the position of X relative to Y (from Y to X), X and Y among
// spacecraft, target (the target body's centre) and sun. Any two that connect the three points
// give the geometry. A value's own unit ("4375.7 <km>", a PDS4 unit attribute) takes precedence
// over the map's. Quaternions are turned into a rotation matrix with SPICE's q2m (Hamilton
// product, scalar first after reordering); "reference_to_camera" says that matrix maps vectors
// from the reference frame into the camera frame (v_camera = M · v_reference; SPICE's C-matrix),
// "camera_to_reference" the transpose. A JPL/Shuster ("left-handed") quaternion of the same
// rotation is the conjugate, i.e. the other rotation word with the same numbers.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mission/mission_image.h"

namespace celestim {

// Reference frames a keyword map may name for vectors and attitudes.
enum class KeywordFrame { kJ2000, kEclipJ2000, kBodyFixed };

struct KeywordVector {
  std::vector<std::string> keywords;  // one keyword holding 3 values, or 3 keywords
  double to_km = 1.0;
  KeywordFrame frame = KeywordFrame::kJ2000;
};

struct KeywordAttitude {
  std::vector<std::string> keywords;  // one keyword holding 4 values, or 4 keywords
  bool scalar_first = true;
  bool reference_to_target = true;  // q2m(q) maps reference → camera (or body) coordinates
  KeywordFrame frame = KeywordFrame::kJ2000;
};

struct KeywordMap {
  std::string name, description;
  std::string source;  // "built-in" or the file it was read from
  std::string format;  // "PDS3", "FITS", "PDS4" or "" (any)
  // Keyword → accepted values (case-insensitive, trimmed); every keyword must match.
  std::map<std::string, std::vector<std::string>> match;
  // Keyword → accepted values: when the label has the keyword, its value must be one of these
  // (e.g. the frame a PDS4 label states for its vectors); otherwise the import stops, naming it.
  std::map<std::string, std::vector<std::string>> require;

  // Epoch: the first UTC keyword present, or the spacecraft clock (with kernels), plus offset_s,
  // plus half the exposure when the reference is the exposure's centre.
  std::vector<std::string> utc_keywords;
  std::string clock_keyword;
  std::vector<std::string> exposure_keywords;
  double exposure_to_s = 1.0;  // unit of the exposure value when the label states none
  double offset_s = 0;
  bool at_centre = false;

  // X_from_Y → where it is.
  std::map<std::string, KeywordVector> vectors;
  std::optional<KeywordVector> range_check;  // one value: the target centre distance
  std::optional<KeywordAttitude> camera_attitude, body_attitude;

  // NAIF names for kernel geometry, with {KEYWORD} replaced by the keyword's value.
  std::string spacecraft, instrument, target, camera_frame, body_frame;
  int pixel_centre_origin = 0;  // IK CCD_CENTER convention: first pixel's centre at 0 or 1
};

// Reads and checks a keyword map. Throws InputError naming the file and the field.
KeywordMap ReadKeywordMap(const std::string& path);
KeywordMap ParseKeywordMap(const std::string& json_text, const std::string& source);
// The maps celestim ships (docs/mission.md lists them).
const std::vector<KeywordMap>& BuiltInKeywordMaps();

// The first of `user_maps`, then of the built-in maps, whose format and match fit the image;
// nullptr when none does.
const KeywordMap* FindKeywordMap(const MissionImage& image,
                                 const std::vector<KeywordMap>& user_maps);

// A keyword's text with {NAME} replaced by the label's value of NAME. Throws InputError naming
// the map and the keyword when the label has none.
std::string ExpandKeywordTemplate(const std::string& text,
                                  const MissionImage& image,
                                  const KeywordMap& map);

// The label's value of `keyword` (a FITS keyword without its "FITS/" prefix, a PDS4 element by
// the end of its path), or nullopt.
std::optional<std::string> LabelKeyword(const MissionImage& image, const std::string& keyword);

// What the map found in the label, and what it did not.
struct KeywordGeometry {
  std::optional<Eigen::Vector3d> spacecraft_from_target_km, sun_from_target_km;  // J2000
  std::optional<Eigen::Matrix3d> camera_from_j2000, body_from_j2000;
  std::vector<std::string> provenance;  // as ObservationGeometry::provenance
  std::vector<std::string> missing;     // one line per absent item, naming the keywords
};

// Reads the map's quantities from the label. Throws InputError naming the file and the keyword
// for a value that is there but malformed (wrong count, not a number, a zero quaternion).
KeywordGeometry ReadKeywordGeometry(const MissionImage& image, const KeywordMap& map);

// The exposure's reference epoch as the map defines it, in UTC text plus seconds to add (the
// offset and half the exposure), or nullopt when the label gives no UTC keyword of the map.
struct KeywordEpoch {
  std::string utc;      // the label's text
  std::string keyword;  // where it came from
  double add_s = 0;     // offset_s (+ exposure / 2)
};
std::optional<KeywordEpoch> ReadKeywordEpoch(const MissionImage& image, const KeywordMap& map);
// The exposure in seconds by the map's keywords, or nullopt.
std::optional<double> ReadKeywordExposure(const MissionImage& image, const KeywordMap& map);

// ReadMissionImage's last step: the first matching map's geometry goes into the metadata when it
// is complete (metadata.geometry), and metadata.keyword_map names the map either way.
void ApplyKeywordGeometry(MissionImage* image, const std::vector<KeywordMap>& user_maps);

}  // namespace celestim
