// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/mission_image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <regex>

#include "core/errors.h"
#include "core/image_io.h"
#include "mission/gdal_raster.h"
#include "mission/isis_cube.h"
#include "mission/keyword_geometry.h"
#include "mission/pvl.h"

namespace celestim {
namespace {

std::string Lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Extension(const std::string& path) {
  return Lowercase(std::filesystem::path(path).extension().string());
}

// Every keyword of a label, flattened to "Object/Group/Name" → text, for the record.
void FlattenKeywords(const PvlNode& node, std::map<std::string, std::string>* out) {
  for (const PvlKeyword& keyword : node.keywords) {
    std::string text;
    for (std::size_t i = 0; i < keyword.value.elements.size(); ++i)
      text += (i ? ", " : "") + keyword.value.elements[i];
    if (keyword.value.is_array) text = "(" + text + ")";
    if (!keyword.value.unit.empty()) text += " <" + keyword.value.unit + ">";
    (*out)[node.path.empty() ? keyword.name : node.path + "/" + keyword.name] = text;
  }
  for (const PvlNode& child : node.children) FlattenKeywords(child, out);
}

// Seconds from a value with a PVL unit (Sec, Millisec, ms, s).
double Seconds(const PvlNode& node, const std::string& name) {
  const double value = node.Number(name);
  const PvlKeyword* keyword = node.FindKeyword(name);
  const std::string unit = Lowercase(keyword->value.unit);
  if (unit.empty() || unit == "sec" || unit == "s" || unit == "seconds" || unit == "second")
    return value;
  if (unit == "millisec" || unit == "ms" || unit == "msec" || unit == "milliseconds")
    return value * 1e-3;
  throw InputError(node.Where() + ": keyword " + name + " has unit <" + keyword->value.unit +
                   ">, expected seconds or milliseconds");
}

// ---- ISIS ----------------------------------------------------------------------------------

Eigen::Matrix3d RowMajor3x3(const std::vector<double>& v,
                            const PvlNode& where,
                            const std::string& name) {
  if (v.size() != 9)
    throw InputError(where.Where() + ": keyword " + name + " has " + std::to_string(v.size()) +
                     " values, expected 9 (a 3×3 matrix, row-major)");
  Eigen::Matrix3d m;
  m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return m;
}

// The record of a table at `et` (linear interpolation of positions, slerp of quaternions
// between the bracketing records; the one record of a single-record table).
std::vector<double> RecordAt(const IsisTable& table, double et, bool quaternion) {
  if (table.records.empty()) throw InputError(table.label.Where() + ": table has no records");
  const std::size_t et_column = table.Column("ET");
  if (table.records.size() == 1) return table.records[0];
  std::size_t after = 0;
  while (after < table.records.size() && table.records[after][et_column] < et) ++after;
  if (after == 0) return table.records.front();
  if (after == table.records.size()) return table.records.back();
  const std::vector<double>& a = table.records[after - 1];
  const std::vector<double>& b = table.records[after];
  const double t = (et - a[et_column]) / (b[et_column] - a[et_column]);
  std::vector<double> result = a;
  if (quaternion) {
    const Eigen::Quaterniond qa(a[0], a[1], a[2], a[3]), qb(b[0], b[1], b[2], b[3]);
    const Eigen::Quaterniond q = qa.slerp(t, qb);
    result[0] = q.w(), result[1] = q.x(), result[2] = q.y(), result[3] = q.z();
  } else {
    for (std::size_t k = 0; k < result.size(); ++k) result[k] = a[k] + t * (b[k] - a[k]);
  }
  return result;
}

const IsisTable* FindTable(const IsisCube& cube, const std::string& name) {
  const auto it = cube.tables.find(name);
  return it == cube.tables.end() ? nullptr : &it->second;
}

// SPICE's q2m: the matrix of a scalar-first quaternion, as Eigen builds it.
Eigen::Matrix3d RotationOfQuaternionRecord(const IsisTable& table, const std::vector<double>& r) {
  const Eigen::Quaterniond q(r[table.Column("J2000Q0")],
                             r[table.Column("J2000Q1")],
                             r[table.Column("J2000Q2")],
                             r[table.Column("J2000Q3")]);
  return q.normalized().toRotationMatrix();
}

// to_from_j2000 of a rotation table: ConstantRotation · q2m(q) when the table has one.
Eigen::Matrix3d FrameFromJ2000(const IsisTable& table, double et) {
  const std::vector<double> record = RecordAt(table, et, true);
  Eigen::Matrix3d rotation = RotationOfQuaternionRecord(table, record);
  if (table.label.Has("ConstantRotation"))
    rotation =
        RowMajor3x3(table.label.Numbers("ConstantRotation"), table.label, "ConstantRotation") *
        rotation;
  return rotation;
}

Eigen::Vector3d PositionAt(const IsisTable& table, double et) {
  const std::vector<double> record = RecordAt(table, et, false);
  return {record[table.Column("J2000X")],
          record[table.Column("J2000Y")],
          record[table.Column("J2000Z")]};
}

std::optional<ObservationGeometry> IsisGeometry(const IsisCube& cube, double et) {
  const IsisTable* pointing = FindTable(cube, "InstrumentPointing");
  const IsisTable* position = FindTable(cube, "InstrumentPosition");
  const IsisTable* rotation = FindTable(cube, "BodyRotation");
  const IsisTable* sun = FindTable(cube, "SunPosition");
  if (!pointing || !position || !rotation || !sun) return std::nullopt;
  ObservationGeometry geometry;
  geometry.ephemeris_time_s = et;
  geometry.camera_from_j2000 = FrameFromJ2000(*pointing, et);
  geometry.body_from_j2000 = FrameFromJ2000(*rotation, et);
  geometry.spacecraft_from_body_km = PositionAt(*position, et);
  geometry.sun_from_body_km = PositionAt(*sun, et);
  // The frame the pointing gives: the first of ConstantFrames when the table has a constant
  // rotation, else the first of TimeDependentFrames.
  for (const char* key : {"ConstantFrames", "TimeDependentFrames"}) {
    if (std::string(key) == "ConstantFrames" && !pointing->label.Has("ConstantRotation")) continue;
    if (pointing->label.Has(key)) {
      const std::vector<double> frames = pointing->label.Numbers(key);
      if (!frames.empty()) geometry.camera_frame = static_cast<int>(frames.front());
      break;
    }
  }
  geometry.provenance = {
      "body orientation: BodyRotation table (J2000 → body-fixed, SPICE q2m), transposed to "
      "body → J2000",
      "camera: instrument frame from InstrumentPointing (J2000 → spacecraft) and "
      "ConstantRotation (spacecraft → instrument); +X samples, +Y lines, +Z boresight = "
      "celestim camera frame",
      "spacecraft: InstrumentPosition table (target → spacecraft)",
      "Sun: SunPosition table (target → Sun); positions as stored by spiceinit (no further "
      "light-time or aberration correction)"};
  return geometry;
}

// Focal length, pixel pitch, principal point and distortion from the NaifKeywords of a cube
// (the instrument kernel values spiceinit copies), mapped to the stored image through the
// AlphaCube group when the cube is a reduction.
std::optional<CameraIntrinsics> IsisCamera(const PvlNode& label, int width, int height) {
  const PvlNode* naif = label.FindChild("NaifKeywords");
  const PvlNode* kernels = label.Child("IsisCube").FindChild("Kernels");
  if (!naif || !kernels || !kernels->Has("NaifFrameCode")) return std::nullopt;
  const std::string ins = "INS" + std::to_string(kernels->Integer("NaifFrameCode")) + "_";
  if (!naif->Has(ins + "FOCAL_LENGTH")) return std::nullopt;
  CameraIntrinsics camera;
  camera.width_px = width, camera.height_px = height;
  // Most instrument kernels give mm; a value below 0.1 can only be metres (TAGCAMS).
  double focal = naif->Number(ins + "FOCAL_LENGTH");
  camera.focal_length_mm = focal < 0.1 ? focal * 1000.0 : focal;
  // Focal-plane mm per pixel: x = TRANSX·(1, sample, line), y = TRANSY·(1, sample, line).
  const std::vector<double> transx = naif->Numbers(ins + "TRANSX");
  const std::vector<double> transy = naif->Numbers(ins + "TRANSY");
  if (transx.size() != 3 || transy.size() != 3)
    throw InputError(naif->Where() + ": keywords " + ins + "TRANSX/TRANSY need 3 values");
  // Focal-plane x, y per sample and per line: samples along x (most cameras), or along y with
  // lines along x (LRO NAC): celestim's +X follows the samples, +Y the lines, in either case.
  const bool samples_along_x = transx[1] != 0 && transy[2] != 0 && transx[2] == 0 && transy[1] == 0;
  const bool samples_along_y = transy[1] != 0 && transx[2] != 0 && transx[1] == 0 && transy[2] == 0;
  if (!samples_along_x && !samples_along_y)
    throw InputError(naif->Where() + ": keywords " + ins +
                     "TRANSX/TRANSY describe a detector rotated off the focal-plane axes (only "
                     "axis-aligned or swapped axes are supported)");
  const double per_sample = samples_along_x ? transx[1] : transy[1];
  const double per_line = samples_along_x ? transy[2] : transx[2];
  camera.pixel_pitch_mm = std::abs(per_sample);
  if (samples_along_x) {
    camera.columns_reversed = per_sample < 0;
    camera.rows_reversed = per_line < 0;
  } else {
    // +X_camera = sign · Y_instrument, +Y_camera = sign · X_instrument would be a mirror
    // (left-handed with +Z kept): the rows are taken against the instrument's X, i.e. mirrored.
    const double sx = per_sample > 0 ? 1.0 : -1.0;
    camera.camera_from_instrument << 0, sx, 0, -sx, 0, 0, 0, 0, 1;
    camera.columns_reversed = false;
    camera.rows_reversed = (per_line > 0) == (per_sample > 0);
  }
  // Rows and columns may have different pitches (non-square pixels): fx ≠ fy.
  double fx = camera.focal_length_mm / camera.pixel_pitch_mm;
  double fy = camera.focal_length_mm / std::abs(per_line);
  // ISIS sample/line coordinates put the first pixel's centre at 1.0: celestim = ISIS − 0.5.
  double cx_isis = 0, cy_isis = 0;
  camera.source = "NaifKeywords " + ins + "FOCAL_LENGTH, TRANSX, TRANSY, CCD_CENTER";
  if (naif->Has(ins + "OPENCV_OD_F")) {
    const std::vector<double> f = naif->Numbers(ins + "OPENCV_OD_F");
    const std::vector<double> c = naif->Numbers(ins + "OPENCV_OD_C");
    const std::vector<double> k = naif->Numbers(ins + "OPENCV_OD_K");
    const std::vector<double> p = naif->Numbers(ins + "OPENCV_OD_P");
    if (f.size() != 2 || c.size() != 2 || k.size() < 3 || p.size() != 2)
      throw InputError(naif->Where() + ": OPENCV_OD_F/C/K/P need 2/2/≥3/2 values");
    for (std::size_t i = 3; i < k.size(); ++i) {
      if (k[i] != 0)
        throw InputError(naif->Where() + ": keyword " + ins +
                         "OPENCV_OD_K has rational terms (k4..k6 ≠ 0), not supported");
    }
    fx = f[0], fy = f[1];
    cx_isis = c[0], cy_isis = c[1];
    camera.distortion = {k[0], k[1], k[2], p[0], p[1]};
    camera.source = "NaifKeywords " + ins + "OPENCV_OD_F, OPENCV_OD_C, OPENCV_OD_K, OPENCV_OD_P";
  } else if (naif->Has(ins + "CCD_CENTER")) {
    const std::vector<double> centre = naif->Numbers(ins + "CCD_CENTER");
    if (centre.size() != 2)
      throw InputError(naif->Where() + ": " + ins + "CCD_CENTER needs 2 values");
    cx_isis = centre[0], cy_isis = centre[1];
  } else if (naif->Has(ins + "BORESIGHT_SAMPLE")) {
    // Line-scan detectors (LRO NAC) give the boresight's sample; the line is the detector's.
    cx_isis = naif->Number(ins + "BORESIGHT_SAMPLE");
    cy_isis = 0.5 * (height + 1);
    camera.source = "NaifKeywords " + ins + "FOCAL_LENGTH, TRANSX, TRANSY, BORESIGHT_SAMPLE";
  } else {
    throw InputError(naif->Where() + ": no " + ins + "CCD_CENTER or " + ins +
                     "BORESIGHT_SAMPLE: the principal point is not known");
  }
  camera.source +=
      "; ISIS pixel coordinates (first centre at 1.0) − 0.5 = celestim; scaled to the stored "
      "image by the AlphaCube reduction";
  double alpha_start_s = 0.5, alpha_start_l = 0.5;
  if (const PvlNode* alpha = label.Child("IsisCube").FindChild("AlphaCube")) {
    alpha_start_s = alpha->Number("AlphaStartingSample");
    alpha_start_l = alpha->Number("AlphaStartingLine");
    camera.reduction_x =
        (alpha->Number("AlphaEndingSample") - alpha_start_s) / alpha->Number("BetaSamples");
    camera.reduction_y =
        (alpha->Number("AlphaEndingLine") - alpha_start_l) / alpha->Number("BetaLines");
  }
  camera.fx_px = fx / camera.reduction_x;
  camera.fy_px = fy / camera.reduction_y;
  camera.cx_px = (cx_isis - 0.5 - (alpha_start_s - 0.5)) / camera.reduction_x;
  camera.cy_px = (cy_isis - 0.5 - (alpha_start_l - 0.5)) / camera.reduction_y;
  // A mirrored axis: the camera's view is the stored frame flipped, where the principal point
  // sits at (size − c) and the tangential term of that axis changes sign.
  if (camera.columns_reversed) {
    camera.cx_px = width - camera.cx_px;
    camera.distortion.p2 = -camera.distortion.p2;
  }
  if (camera.rows_reversed) {
    camera.cy_px = height - camera.cy_px;
    camera.distortion.p1 = -camera.distortion.p1;
  }
  return camera;
}

// A line-scan cube (its Instrument group gives LineExposureDuration): the timing of its rows.
// LRO NAC (ISIS's LroNarrowAngleCamera): the clock's preroll count, plus CONSTANT_TIME_OFFSET
// and ADDITIONAL_PREROLL lines, at LineExposureDuration × (1 + MULTIPLI_LINE_ERROR) +
// ADDITIVE_LINE_ERROR per line. Other line-scan cubes: the clock's start count and
// LineExposureDuration per line.
std::optional<LineScan> IsisLineScan(const PvlNode& label,
                                     std::optional<CameraIntrinsics>& camera) {
  const PvlNode& isis_cube = label.Child("IsisCube");
  const PvlNode* instrument = isis_cube.FindChild("Instrument");
  if (!instrument || !instrument->Has("LineExposureDuration")) return std::nullopt;
  LineScan scan;
  scan.line_period_s = Seconds(*instrument, "LineExposureDuration");
  const PvlNode* naif = label.FindChild("NaifKeywords");
  const PvlNode* kernels = isis_cube.FindChild("Kernels");
  const int frame_code = kernels && kernels->Has("NaifFrameCode")
                             ? static_cast<int>(kernels->Integer("NaifFrameCode"))
                             : 0;
  scan.clock_id = frame_code < -1000 ? frame_code / 1000 : frame_code;
  const std::string ins = "INS" + std::to_string(frame_code) + "_";
  const auto naif_number = [&](const std::string& name) {
    return naif && naif->Has(ins + name) ? naif->Number(ins + name) : 0.0;
  };
  if (instrument->Has("SpacecraftClockPrerollCount") && naif &&
      naif->Has(ins + "ADDITIONAL_PREROLL")) {
    scan.line_period_s = scan.line_period_s * (1.0 + naif_number("MULTIPLI_LINE_ERROR")) +
                         naif_number("ADDITIVE_LINE_ERROR");
    scan.clock_start = instrument->String("SpacecraftClockPrerollCount");
    scan.clock_offset_s = naif_number("CONSTANT_TIME_OFFSET") +
                          naif_number("ADDITIONAL_PREROLL") * scan.line_period_s;
    scan.rule = "LRO NAC: SpacecraftClockPrerollCount + " + ins + "CONSTANT_TIME_OFFSET + " + ins +
                "ADDITIONAL_PREROLL lines; LineExposureDuration × (1 + " + ins +
                "MULTIPLI_LINE_ERROR) + ADDITIVE_LINE_ERROR per line";
  } else {
    scan.clock_start = instrument->String("SpacecraftClockStartCount");
    scan.rule = "SpacecraftClockStartCount; LineExposureDuration per line";
  }
  if (const PvlNode* alpha = isis_cube.FindChild("AlphaCube")) {
    scan.lines_per_row = (alpha->Number("AlphaEndingLine") - alpha->Number("AlphaStartingLine")) /
                         alpha->Number("BetaLines");
    scan.first_line = alpha->Number("AlphaStartingLine") + 0.5 * scan.lines_per_row;
  }
  if (camera) {
    // Rows are times, not detector lines: nothing to flip; the detector line is on the optical
    // axis along track (v = 0.5 of a one-row camera), as ISIS's line-scan models put it.
    camera->rows_reversed = false;
    camera->cy_px = 0.5;
    camera->fy_px = camera->fx_px;
    scan.line_camera = CameraModel(
        camera->width_px, 1, camera->fx_px, camera->fy_px, camera->cx_px, 0.5, camera->distortion);
    camera->source += "; line-scan: one detector line, on the optical axis along track";
  }
  return scan;
}

}  // namespace

const char* PixelUnitName(PixelUnit unit) {
  switch (unit) {
    case PixelUnit::kDn:
      return "DN";
    case PixelUnit::kIOverF:
      return "I/F";
    case PixelUnit::kRadiance:
      return "radiance";
    case PixelUnit::kUnknown:
      break;
  }
  return "unknown";
}

CameraModel CameraIntrinsics::Model() const {
  return CameraModel(width_px, height_px, fx_px, fy_px, cx_px, cy_px, distortion);
}

MissionImage ReadIsisImage(const std::string& path) {
  IsisCube cube = ReadIsisCube(path);
  MissionImage image;
  image.path = path;
  image.pixels = cube.band;
  image.unit = PixelUnit::kDn;
  MissionMetadata& meta = image.metadata;
  meta.format = "ISIS3";
  FlattenKeywords(cube.label, &meta.keywords);
  const PvlNode& isis_cube = cube.label.Child("IsisCube");
  const PvlNode& pixels = isis_cube.Child("Core").Child("Pixels");
  if (pixels.String("Type") == "SignedWord" || pixels.String("Type") == "UnsignedWord" ||
      pixels.String("Type") == "UnsignedByte") {
    // The largest DN: 12-bit detectors store up to 4095 in 16-bit words. Without a bit depth in
    // the label the brightest valid value rounded up to a power of two minus one is used.
    double max_value = 0;
    cv::Mat finite = cube.band == cube.band;
    cv::minMaxLoc(cube.band, nullptr, &max_value, nullptr, nullptr, finite);
    image.full_scale = std::exp2(std::ceil(std::log2(std::max(max_value, 1.0) + 1))) - 1;
  }
  if (const PvlNode* radiometry = isis_cube.FindChild("Radiometry")) {
    if (radiometry->Has("Units")) {
      const std::string units = Lowercase(radiometry->String("Units"));
      image.unit =
          units.find("i/f") != std::string::npos ? PixelUnit::kIOverF : PixelUnit::kRadiance;
      image.full_scale.reset();
    }
  }
  if (const PvlNode* instrument = isis_cube.FindChild("Instrument")) {
    meta.spacecraft = instrument->OptionalString("SpacecraftName").value_or("");
    meta.mission = instrument->OptionalString("MissionName").value_or(meta.spacecraft);
    meta.instrument = instrument->OptionalString("InstrumentId").value_or("");
    meta.target = instrument->OptionalString("TargetName").value_or("");
    meta.utc = instrument->OptionalString("StartTime");
    if (meta.utc) meta.utc_source = "label";
    meta.ephemeris_time_s = instrument->OptionalNumber("EphemerisTime");
    if (instrument->Has("ExposureDuration"))
      meta.exposure_s = Seconds(*instrument, "ExposureDuration");
  }
  if (const PvlNode* archive = isis_cube.FindChild("Archive")) {
    meta.reference_ra_deg = archive->OptionalNumber("RAAtReferencePixel");
    meta.reference_dec_deg = archive->OptionalNumber("DecAtReferencePixel");
  }
  if (const PvlNode* naif = cube.label.FindChild("NaifKeywords"); naif && naif->Has("BODY_CODE")) {
    const std::string radii = "BODY" + std::to_string(naif->Integer("BODY_CODE")) + "_RADII";
    if (naif->Has(radii)) {
      const std::vector<double> r = naif->Numbers(radii);
      if (r.size() == 3) meta.body_radii_km = Eigen::Vector3d(r[0], r[1], r[2]);
    }
  }
  meta.camera = IsisCamera(cube.label, image.pixels.cols, image.pixels.rows);
  if (const PvlNode* kernels = isis_cube.FindChild("Kernels");
      kernels && kernels->Has("NaifFrameCode"))
    meta.instrument_frame = static_cast<int>(kernels->Integer("NaifFrameCode"));
  meta.line_scan = IsisLineScan(cube.label, meta.camera);
  // Without Instrument/EphemerisTime, tables of one record each (a frame camera's spiceinit)
  // give the epoch.
  if (!meta.ephemeris_time_s && !meta.line_scan) {
    const IsisTable* pointing = FindTable(cube, "InstrumentPointing");
    const IsisTable* position = FindTable(cube, "InstrumentPosition");
    if (pointing && position && pointing->records.size() == 1 && position->records.size() == 1) {
      const double et = pointing->records[0][pointing->Column("ET")];
      if (position->records[0][position->Column("ET")] == et) meta.ephemeris_time_s = et;
    }
  }
  if (meta.ephemeris_time_s && !meta.line_scan)
    meta.geometry = IsisGeometry(cube, *meta.ephemeris_time_s);
  if (FindTable(cube, "InstrumentPointing")) {
    auto tables = std::make_shared<const IsisCube>(std::move(cube));
    image.geometry_at = [tables, path](double et) {
      // The tables are interpolated between their records, never extrapolated.
      for (const char* name : {"InstrumentPointing", "InstrumentPosition"}) {
        const IsisTable* table = FindTable(*tables, name);
        if (!table || table->records.size() < 2) continue;
        const std::size_t column = table->Column("ET");
        const double first = table->records.front()[column], last = table->records.back()[column];
        if (et < first - 1e-6 || et > last + 1e-6) {
          char text[200];
          std::snprintf(text,
                        sizeof text,
                        ": table %s covers ET %.6f to %.6f, not ET %.6f",
                        name,
                        first,
                        last,
                        et);
          throw InputError(path + text);
        }
      }
      return IsisGeometry(*tables, et);
    };
  }
  return image;
}

// ---- TIFF / PNG ------------------------------------------------------------------------------

namespace {

// Hayabusa2 ONC products: hyb2_onc_YYYYMMDD_HHMMSS_<camera><band><...>_<level>.
void MetadataFromFileName(const std::string& path, MissionMetadata* meta) {
  const std::string name = std::filesystem::path(path).filename().string();
  static const std::regex hayabusa2(
      R"(hyb2_onc_(\d{4})(\d{2})(\d{2})_(\d{2})(\d{2})(\d{2})_([twvx12])([a-z0-9])([a-z]?)_(l[0-9][a-z]?).*)",
      std::regex::icase);
  std::smatch m;
  if (std::regex_match(name, m, hayabusa2)) {
    meta->mission = "Hayabusa2";
    meta->spacecraft = "HAYABUSA2";
    const char camera = static_cast<char>(std::tolower(m[7].str()[0]));
    meta->instrument = camera == 't'                    ? "ONC-T"
                       : camera == 'w' || camera == '1' ? "ONC-W1"
                                                        : "ONC-W2";
    meta->utc = m[1].str() + "-" + m[2].str() + "-" + m[3].str() + "T" + m[4].str() + ":" +
                m[5].str() + ":" + m[6].str();
    meta->utc_source = "file name";
    meta->keywords["FileName/Band"] = m[8].str();
    meta->keywords["FileName/Level"] = m[10].str();
  }
}

}  // namespace

MissionImage ReadRasterImage(const std::string& path) {
  const cv::Mat raw = ReadImage(path);
  MissionImage image;
  image.path = path;
  image.metadata.format = Extension(path) == ".png" ? "PNG" : "TIFF";
  if (raw.channels() != 1)
    throw InputError(path + ": " + std::to_string(raw.channels()) +
                     " channels; a mission frame must be single-channel");
  raw.convertTo(image.pixels, CV_32F);
  if (raw.depth() == CV_8U) image.full_scale = 255.0;
  if (raw.depth() == CV_16U) image.full_scale = 65535.0;
  image.unit = raw.depth() == CV_32F ? PixelUnit::kUnknown : PixelUnit::kDn;
  MetadataFromFileName(path, &image.metadata);
  return image;
}

// ---- dispatch -------------------------------------------------------------------------------

namespace {

MissionImage ReadByFormat(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw MissingFileError(path + ": no such file");
  const std::string ext = Extension(path);
  if (ext == ".cub") return ReadIsisImage(path);
  if (ext == ".fits" || ext == ".fit" || ext == ".fts") return ReadFitsImage(path);
  if (ext == ".img" || ext == ".lbl") return ReadPds3Image(path);
  if (ext == ".xml") return ReadPds4Image(path);
  if (ext == ".tif" || ext == ".tiff" || ext == ".png") return ReadRasterImage(path);
  throw InputError(path + ": unknown image format '" + ext +
                   "' (expected .cub, .fits/.fit/.fts, .img/.lbl, .xml, .tif/.tiff, .png)");
}

}  // namespace

MissionImage ReadMissionImage(const std::string& path) { return ReadMissionImage(path, {}); }

MissionImage ReadMissionImage(const std::string& path, const std::vector<KeywordMap>& user_maps) {
  MissionImage image = ReadByFormat(path);
  ApplyKeywordGeometry(&image, user_maps);
  return image;
}

std::vector<std::string> MissingGeometry(const MissionImage& image) {
  const MissionMetadata& meta = image.metadata;
  std::vector<std::string> missing;
  if (meta.line_scan && meta.row_geometry.empty()) {
    missing.push_back("line times of this line-scan frame (" + meta.line_scan->rule +
                      "): the spacecraft clock kernel (SCLK, clock " +
                      std::to_string(meta.line_scan->clock_id) +
                      ") and the leap-seconds kernel (LSK), given with --kernels");
    if (!image.geometry_at)
      missing.push_back("the poses along the frame: an ISIS cube with spiceinit's tables");
    return missing;
  }
  if (meta.geometry) {
    const int frame = meta.geometry->camera_frame;
    if (frame != 0 && meta.instrument_frame != 0 && frame != meta.instrument_frame)
      missing.push_back("camera alignment: the pointing ends at frame " + std::to_string(frame) +
                        ", the instrument is frame " + std::to_string(meta.instrument_frame) +
                        " (the frames kernel and the instrument's alignment, with --kernels; "
                        "--constant-frame for an alignment CK of other dates)");
    if (!meta.camera)
      missing.push_back(
          "camera model: focal length and pixel pitch (instrument kernel IK, or "
          "NaifKeywords INS<code>_FOCAL_LENGTH / TRANSX)");
    return missing;
  }
  if (!meta.keyword_map.empty()) {
    missing = meta.keyword_missing;
    if (!meta.camera)
      missing.push_back("camera model: focal length, pixel pitch, principal point, distortion (" +
                        (meta.instrument.empty() ? std::string() : meta.instrument + " ") +
                        "instrument kernel IK, with --kernels)");
    for (std::string& line : missing) {
      if (line.find("--kernels") == std::string::npos) line += "; or give kernels (--kernels)";
    }
    return missing;
  }
  const std::string when = meta.utc ? " at " + *meta.utc : "";
  const std::string kernels = meta.spacecraft.empty() ? "the mission's" : meta.spacecraft;
  if (!meta.utc && !meta.ephemeris_time_s)
    missing.push_back("epoch of the exposure (START_TIME / DATE-OBS)");
  missing.push_back("spacecraft position relative to the target" + when + " (" + kernels +
                    " SPK kernel, or an ISIS InstrumentPosition table)");
  missing.push_back("camera attitude" + when + " (" + kernels +
                    " CK kernel and frame kernel FK, or an ISIS InstrumentPointing table)");
  missing.push_back("target body orientation" + when +
                    " (PCK kernel of the target, or an ISIS BodyRotation table)");
  missing.push_back("Sun position relative to the target" + when +
                    " (planetary and target SPK kernels, or an ISIS SunPosition table)");
  if (!meta.camera)
    missing.push_back("camera model: focal length, pixel pitch, principal point, distortion (" +
                      (meta.instrument.empty() ? std::string() : meta.instrument + " ") +
                      "instrument kernel IK)");
  if (meta.target.empty()) missing.push_back("target name (TARGET_NAME / OBJECT)");
  return missing;
}

cv::Mat CameraViewImage(const MissionImage& image, const cv::Mat& stored) {
  if (!image.metadata.camera) return stored.clone();
  const CameraIntrinsics& c = *image.metadata.camera;
  cv::Mat view = stored.clone();
  if (c.columns_reversed && c.rows_reversed) {
    cv::flip(stored, view, -1);
  } else if (c.rows_reversed) {
    cv::flip(stored, view, 0);
  } else if (c.columns_reversed) {
    cv::flip(stored, view, 1);
  }
  return view;
}

cv::Mat UnitImage(const MissionImage& image) {
  cv::Mat values = image.pixels.clone();
  cv::Mat special = values != values;
  values.setTo(0, special);
  double scale = 1.0;
  if (image.full_scale) {
    scale = *image.full_scale;
  } else {
    double max_value = 0;
    cv::minMaxLoc(values, nullptr, &max_value);
    scale = max_value > 0 ? max_value : 1.0;
  }
  cv::Mat unit = values / scale;
  return cv::min(cv::max(unit, 0.0), 1.0);
}

}  // namespace celestim
