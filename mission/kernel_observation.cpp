// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/kernel_observation.h"

#include <Eigen/Geometry>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "spice/kernel_set.h"

namespace celestim {
namespace {

using spice::Aberration;
using spice::KernelSet;

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::string Name(const std::string& option,
                 const std::string& from_map,
                 const char* what,
                 const MissionImage& image,
                 const KeywordMap* map) {
  const std::string text = option.empty() ? from_map : option;
  if (text.empty())
    throw InputError(image.path + ": the " + std::string(what) +
                     "'s NAIF name is not known (no keyword map for this label names it); give "
                     "it (--" +
                     what + ")");
  if (!map || text.find('{') == std::string::npos) return text;
  return ExpandKeywordTemplate(text, image, *map);
}

// The kernel-pool keyword INS<id>_<name>, or nullptr.
const spice::PoolValues* Ins(const KernelSet& kernels, int instrument, const std::string& name) {
  return kernels.pool().Find("INS" + std::to_string(instrument) + "_" + name);
}

std::vector<double> InsNumbers(const KernelSet& kernels, int instrument, const std::string& name) {
  const spice::PoolValues* v = Ins(kernels, instrument, name);
  return v ? v->numbers : std::vector<double>{};
}

// The body-fixed frame of `body`: OBJECT_<id>_FRAME or OBJECT_<NAME>_FRAME of the text kernels
// (SPICE's CIDFRM), else IAU_<name>.
int BodyFrame(const KernelSet& kernels, int body, const std::string& source) {
  const std::string name = Upper(kernels.BodyName(body));
  for (const std::string& key :
       {"OBJECT_" + std::to_string(body) + "_FRAME", "OBJECT_" + name + "_FRAME"}) {
    if (const auto frame = kernels.pool().String(key)) return kernels.FrameId(*frame, source);
    if (const auto id = kernels.pool().Number(key))
      return kernels.FrameId(std::to_string(static_cast<long>(*id)), source);
  }
  return kernels.FrameId("IAU_" + name, source);
}

// Seconds the map adds to its epoch: the fixed offset, and half the exposure for "centre".
double MapOffset(const MissionImage& image, const KeywordMap& map) {
  double add_s = map.offset_s;
  if (map.at_centre) {
    if (const std::optional<double> exposure = ReadKeywordExposure(image, map))
      add_s += 0.5 * *exposure;
  }
  return add_s;
}

// The label's spacecraft clock count through the SCLK kernel, or nothing (with *why) when the
// map names no clock keyword, the label has none or the kernels give no clock.
std::optional<double> ClockEpoch(const MissionImage& image,
                                 const KeywordMap& map,
                                 const KernelSet& kernels,
                                 int spacecraft,
                                 std::string* why) {
  if (map.clock_keyword.empty()) return std::nullopt;
  const std::optional<std::string> count = LabelKeyword(image, map.clock_keyword);
  if (!count) return std::nullopt;
  std::string text = *count;
  for (char& c : text) {
    if (c == '"' || c == '\'') c = ' ';
  }
  const int clock_id = spacecraft < -1000 ? spacecraft / 1000 : spacecraft;
  try {
    const spice::SpacecraftClock& clock = kernels.Clock(clock_id);
    return clock.EtFromTicks(clock.TicksFromString(text));
  } catch (const InputError& e) {
    *why = map.clock_keyword + " = " + *count + " not used: " + e.what();
    return std::nullopt;
  }
}

double Epoch(const MissionImage& image,
             const KeywordMap* map,
             const KernelSet& kernels,
             int spacecraft,
             std::vector<std::string>* provenance) {
  std::string clock_problem;
  if (map) {
    if (const std::optional<double> start =
            ClockEpoch(image, *map, kernels, spacecraft, &clock_problem)) {
      const double add_s = MapOffset(image, *map);
      char line[256];
      std::snprintf(line,
                    sizeof line,
                    "epoch: %s (SCLK of %d) → ET %.6f, + %.6f s (map '%s': offset %.3f s%s)",
                    map->clock_keyword.c_str(),
                    spacecraft,
                    *start,
                    add_s,
                    map->name.c_str(),
                    map->offset_s,
                    map->at_centre ? ", half the exposure" : "");
      provenance->push_back(line);
      return *start + add_s;
    }
  }
  // The label's UTC (to its rounding) when there is no usable clock count, said so.
  std::string utc;
  std::string keyword = "START_TIME / DATE-OBS";
  double add_s = 0;
  if (map) {
    if (const std::optional<KeywordEpoch> epoch = ReadKeywordEpoch(image, *map)) {
      utc = epoch->utc, add_s = epoch->add_s, keyword = epoch->keyword;
    }
  }
  if (utc.empty() && image.metadata.utc) utc = *image.metadata.utc;
  if (utc.empty())
    throw InputError(image.path + ": the label gives no epoch (" + keyword +
                     " or a spacecraft clock count)" +
                     (clock_problem.empty() ? "" : "; " + clock_problem));
  const double et = kernels.EtFromText(utc, image.path + ": " + keyword);
  provenance->push_back("epoch: " + keyword + " = " + utc + " UTC → ET " + std::to_string(et) +
                        " (LSK), + " + std::to_string(add_s) + " s" +
                        (clock_problem.empty() ? "" : " (" + clock_problem + ")"));
  return et + add_s;
}

// The camera model from the instrument kernel, for a stored image of width × height pixels.
std::optional<CameraIntrinsics> IkCamera(const KernelSet& kernels,
                                         int instrument,
                                         int width,
                                         int height,
                                         int pixel_centre_origin,
                                         std::vector<std::string>* notes) {
  const std::vector<double> focal = InsNumbers(kernels, instrument, "FOCAL_LENGTH");
  if (focal.size() != 1 || !(focal[0] > 0)) return std::nullopt;
  const std::string ins = "INS" + std::to_string(instrument) + "_";
  CameraIntrinsics camera;
  camera.width_px = width, camera.height_px = height;
  camera.focal_length_mm = focal[0] < 0.1 ? focal[0] * 1000.0 : focal[0];
  double pitch_x_mm = 0, pitch_y_mm = 0;
  const std::vector<double> transx = InsNumbers(kernels, instrument, "TRANSX");
  const std::vector<double> transy = InsNumbers(kernels, instrument, "TRANSY");
  std::string pitch_source;
  if (transx.size() == 3 && transy.size() == 3) {
    if (transx[2] != 0 || transy[1] != 0 || transx[1] == 0 || transy[2] == 0)
      throw InputError(Ins(kernels, instrument, "TRANSX")->source + ": " + ins +
                       "TRANSX/TRANSY describe a rotated detector (only axis-aligned ones are "
                       "supported)");
    pitch_x_mm = std::abs(transx[1]), pitch_y_mm = std::abs(transy[2]);
    camera.columns_reversed = transx[1] < 0;
    camera.rows_reversed = transy[2] < 0;
    pitch_source = "TRANSX/TRANSY";
  } else {
    for (const char* key : {"PIXEL_PITCH", "PIXEL_SIZE"}) {
      const std::vector<double> p = InsNumbers(kernels, instrument, key);
      if (p.empty() || !(p[0] > 0)) continue;
      // Pitches are written in mm (0.014) or µm (14.0): no detector has 0.5 mm pixels.
      const double to_mm = p[0] > 0.5 ? 1e-3 : 1.0;
      pitch_x_mm = p[0] * to_mm;
      pitch_y_mm = (p.size() > 1 ? p[1] : p[0]) * to_mm;
      pitch_source = key;
      break;
    }
  }
  if (!(pitch_x_mm > 0)) return std::nullopt;
  camera.pixel_pitch_mm = pitch_x_mm;
  camera.fx_px = camera.focal_length_mm / pitch_x_mm;
  camera.fy_px = camera.focal_length_mm / pitch_y_mm;
  const std::vector<double> centre = InsNumbers(kernels, instrument, "CCD_CENTER");
  if (centre.size() == 2) {
    // celestim puts the first pixel's centre at 0.5.
    camera.cx_px = centre[0] + 0.5 - pixel_centre_origin;
    camera.cy_px = centre[1] + 0.5 - pixel_centre_origin;
  } else {
    camera.cx_px = 0.5 * width, camera.cy_px = 0.5 * height;
    notes->push_back("camera model: no " + ins + "CCD_CENTER, principal point at the centre");
  }
  const std::vector<double> samples = InsNumbers(kernels, instrument, "PIXEL_SAMPLES");
  const std::vector<double> lines = InsNumbers(kernels, instrument, "PIXEL_LINES");
  if (samples.size() == 1 && lines.size() == 1 && (samples[0] != width || lines[0] != height))
    notes->push_back("camera model: the detector is " + std::to_string(int(samples[0])) + " × " +
                     std::to_string(int(lines[0])) + " px (" + ins +
                     "PIXEL_SAMPLES/LINES), the image " + std::to_string(width) + " × " +
                     std::to_string(height) + ": taken as the full frame, unbinned");
  std::string distortion = "none";
  if (const std::vector<double> k = InsNumbers(kernels, instrument, "RAD_DIST_COEFF");
      k.size() == 1) {
    // x_d = x_u (1 + k r_u²) with r in focal-plane mm: k1 = k · f² in normalised coordinates.
    camera.distortion.k1 = k[0] * camera.focal_length_mm * camera.focal_length_mm;
    distortion = ins + "RAD_DIST_COEFF (k1 = k f²)";
  } else if (!InsNumbers(kernels, instrument, "OPENCV_OD_K").empty()) {
    const std::vector<double> kk = InsNumbers(kernels, instrument, "OPENCV_OD_K");
    const std::vector<double> p = InsNumbers(kernels, instrument, "OPENCV_OD_P");
    if (kk.size() < 3 || p.size() != 2)
      throw InputError(Ins(kernels, instrument, "OPENCV_OD_K")->source + ": " + ins +
                       "OPENCV_OD_K/P need ≥ 3 and 2 values");
    camera.distortion = {kk[0], kk[1], kk[2], p[0], p[1]};
    distortion = ins + "OPENCV_OD_K/P";
  } else if (!InsNumbers(kernels, instrument, "OD_K").empty()) {
    notes->push_back("camera model: " + ins +
                     "OD_K (ISIS's inverse radial polynomial) is not converted: the scene has "
                     "no distortion");
  }
  if (camera.columns_reversed) camera.cx_px = width - camera.cx_px;
  if (camera.rows_reversed) camera.cy_px = height - camera.cy_px;
  camera.source = "instrument kernel " + ins + "FOCAL_LENGTH, " + pitch_source +
                  ", CCD_CENTER (first pixel's centre at " + std::to_string(pixel_centre_origin) +
                  "); distortion " + distortion;
  return camera;
}

void ApplyKernels(MissionImage* image, const KeywordMap* map, const KernelImportOptions& options);

}  // namespace

void ApplyKernelGeometry(MissionImage* image,
                         const KeywordMap* map,
                         const KernelImportOptions& options) {
  if (options.kernels.empty()) return;
  try {
    ApplyKernels(image, map, options);
  } catch (const InputError& e) {
    const std::string text = e.what();
    if (text.rfind(image->path, 0) == 0) throw;
    throw InputError(image->path + ": geometry from kernels: " + text);
  }
}

namespace {

// A pointing that ends short of the instrument's frame (an ISIS table at the spacecraft's): the
// kernels' rotation from that frame to the instrument's, at each geometry's epoch.
void AlignCamera(MissionImage* image, const KernelSet& kernels) {
  MissionMetadata& meta = image->metadata;
  const auto align = [&](ObservationGeometry& g) {
    if (g.camera_frame == 0 || meta.instrument_frame == 0 ||
        g.camera_frame == meta.instrument_frame)
      return false;
    g.camera_from_j2000 =
        kernels.FrameFromFrame(meta.instrument_frame, g.camera_frame, g.ephemeris_time_s) *
        g.camera_from_j2000;
    return true;
  };
  for (ObservationGeometry& row : meta.row_geometry) align(row);
  if (!meta.geometry) return;
  const int from = meta.geometry->camera_frame;
  if (align(*meta.geometry)) {
    const Eigen::Matrix3d r =
        kernels.FrameFromFrame(meta.instrument_frame, from, meta.geometry->ephemeris_time_s);
    char line[240];
    std::snprintf(line,
                  sizeof line,
                  "camera alignment: frame %d → instrument frame %d from the kernels (%.6g rad)",
                  from,
                  meta.instrument_frame,
                  Eigen::AngleAxisd(r).angle());
    meta.geometry->provenance.push_back(line);
    meta.geometry->camera_frame = meta.instrument_frame;
    for (ObservationGeometry& row : meta.row_geometry) row.camera_frame = meta.instrument_frame;
  }
}

// A line-scan frame with its own pose tables: the kernels give the line times (SCLK, LSK), the
// tables the pose at each.
void ApplyLineTimes(MissionImage* image, const KernelSet& kernels) {
  MissionMetadata& meta = image->metadata;
  const LineScan& scan = *meta.line_scan;
  const spice::SpacecraftClock& clock = kernels.Clock(scan.clock_id);
  const double clock_et = clock.EtFromTicks(clock.TicksFromString(scan.clock_start));
  meta.row_geometry.clear();
  for (int row = 0; row < image->pixels.rows; ++row) {
    const std::optional<ObservationGeometry> g = image->geometry_at(scan.RowEt(clock_et, row));
    if (!g)
      throw InputError(image->path + ": the cube's tables give no pose at row " +
                       std::to_string(row));
    meta.row_geometry.push_back(*g);
  }
  const int middle = image->pixels.rows / 2;
  ObservationGeometry g = meta.row_geometry[middle];
  char line[400];
  std::snprintf(line,
                sizeof line,
                "line scan: %d rows, row r at ET %.6f + %.9f s × r (clock %s = ET %.6f; %s); "
                "row %d's pose below, every row's in geometry.json",
                image->pixels.rows,
                scan.RowEt(clock_et, 0),
                scan.line_period_s * scan.lines_per_row,
                scan.clock_start.c_str(),
                clock_et,
                scan.rule.c_str(),
                middle);
  g.provenance.insert(g.provenance.begin(), line);
  meta.geometry = g;
  meta.ephemeris_time_s = g.ephemeris_time_s;
}

void ApplyKernels(MissionImage* image, const KeywordMap* map, const KernelImportOptions& options) {
  KernelSet kernels;
  for (const std::string& path : options.kernels) kernels.Load(path);
  for (const std::string& name : options.constant_frames)
    kernels.HoldFrameConstant(kernels.FrameId(name, "--constant-frame"));
  if (image->metadata.line_scan && image->geometry_at) {
    ApplyLineTimes(image, kernels);
    AlignCamera(image, kernels);
    return;
  }
  if (image->metadata.geometry && image->metadata.geometry->camera_frame != 0) {
    // The file's own geometry (an ISIS cube's tables): the kernels add what it lacks.
    AlignCamera(image, kernels);
    return;
  }
  const KeywordMap empty;
  const KeywordMap& m = map ? *map : empty;
  const std::string where = image->path + ": ";
  const int spacecraft = kernels.BodyId(
      Name(options.spacecraft, m.spacecraft, "spacecraft", *image, map), where + "spacecraft");
  std::string target_name = Name(options.target, m.target, "target", *image, map);
  int target = 0;
  try {
    target = kernels.BodyId(target_name, where + "target");
  } catch (const InputError&) {
    // Labels write "1 CERES" or "(101955) BENNU": try the last word.
    const auto space = target_name.find_last_of(" )");
    if (space == std::string::npos) throw;
    target = kernels.BodyId(target_name.substr(space + 1), where + "target '" + target_name + "'");
  }
  const std::string instrument_name =
      Name(options.instrument, m.instrument, "instrument", *image, map);
  const int instrument = kernels.BodyId(instrument_name, where + "instrument");

  ObservationGeometry g;
  std::vector<std::string>& provenance = g.provenance;
  const double et = Epoch(*image, map, kernels, spacecraft, &provenance);
  g.ephemeris_time_s = et;

  // The instrument's aberration rule, as ISIS and ALE read it from the IK.
  Aberration correction = Aberration::kLtS;
  std::string rule = "LT+S (default)";
  if (const spice::PoolValues* v = Ins(kernels, instrument, "LIGHTTIME_CORRECTION");
      v && !v->strings.empty()) {
    correction = spice::ParseAberration(v->strings[0], v->source);
    rule = v->strings[0] + " (INS" + std::to_string(instrument) + "_LIGHTTIME_CORRECTION)";
  }
  bool swap = false;
  if (const spice::PoolValues* v = Ins(kernels, instrument, "SWAP_OBSERVER_TARGET");
      v && !v->strings.empty())
    swap = Upper(v->strings[0]) == "TRUE";
  double light_time_s = 0;
  if (swap) {
    g.spacecraft_from_body_km =
        -kernels.ephemeris().State(target, spacecraft, et, correction, &light_time_s).position_km;
  } else {
    g.spacecraft_from_body_km =
        kernels.ephemeris().State(spacecraft, target, et, correction, &light_time_s).position_km;
  }
  g.sun_from_body_km = kernels.ephemeris().State(10, target, et, correction).position_km;
  const int body_frame = BodyFrame(kernels, target, where + "target body frame");
  g.body_from_j2000 =
      kernels.FrameFromJ2000(body_frame, correction == Aberration::kNone ? et : et - light_time_s);
  int camera_frame = 0;
  try {
    camera_frame = kernels.FrameId(std::to_string(instrument), where + "instrument frame");
    kernels.FrameFromJ2000(camera_frame, et);
  } catch (const InputError&) {
    const spice::PoolValues* fov = Ins(kernels, instrument, "FOV_FRAME");
    if (!fov || fov->strings.empty()) throw;
    camera_frame = kernels.FrameId(fov->strings[0], fov->source);
  }
  // The kernels' attitude; without a CK for it, the label's own when its map reads one.
  std::string attitude_source =
      "camera attitude: frame " + std::to_string(camera_frame) + " at the epoch";
  bool attitude_from_label = false;
  try {
    g.camera_from_j2000 = kernels.FrameFromJ2000(camera_frame, et);
  } catch (const InputError& e) {
    const KeywordGeometry label =
        map && map->camera_attitude ? ReadKeywordGeometry(*image, *map) : KeywordGeometry{};
    if (!label.camera_from_j2000) throw;
    g.camera_from_j2000 = *label.camera_from_j2000;
    attitude_from_label = true;
    attitude_source = "camera attitude: the label's (keyword map '" + map->name +
                      "'); the kernels give none: " + e.what();
  }
  const auto named = [&](const std::string& name, int id) {
    return name + " (" + std::to_string(id) + ")";
  };
  provenance.push_back("kernels: spacecraft " + named(kernels.BodyName(spacecraft), spacecraft) +
                       ", target " + named(kernels.BodyName(target), target) + ", instrument " +
                       named(instrument_name, instrument) + "; " + rule +
                       (swap ? ", the target seen from the spacecraft (SWAP_OBSERVER_TARGET)"
                             : ", the spacecraft seen from the target") +
                       "; loaded " + kernels.LoadedText());
  char line[320];
  provenance.push_back("body orientation: frame " + std::to_string(body_frame) +
                       " at the epoch minus the light time (" + std::to_string(light_time_s) +
                       " s)");
  provenance.push_back(attitude_source);
  provenance.push_back("Sun: seen from the target, same correction");

  MissionMetadata& meta = image->metadata;
  if (!meta.camera) {
    if (const auto camera = IkCamera(kernels,
                                     instrument,
                                     image->pixels.cols,
                                     image->pixels.rows,
                                     m.pixel_centre_origin,
                                     &provenance)) {
      meta.camera = camera;
    }
  }
  // The label's own attitude, when its map reads one, against the kernels'.
  if (map && map->camera_attitude && !attitude_from_label) {
    const KeywordGeometry label = ReadKeywordGeometry(*image, *map);
    if (label.camera_from_j2000) {
      const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(*label.camera_from_j2000 *
                                                             g.camera_from_j2000.transpose()))
                               .angle();
      std::snprintf(line,
                    sizeof line,
                    "check: the label's camera attitude is %.3g rad (%.3g px at the focal "
                    "length) from the kernels'",
                    angle,
                    meta.camera ? angle * meta.camera->fx_px : 0.0);
      provenance.push_back(line);
    }
  }
  meta.ephemeris_time_s = et;
  meta.keyword_missing.clear();
  meta.geometry = g;
}

}  // namespace

MissionImage ReadMissionImageWithGeometry(const std::string& path, const GeometrySources& sources) {
  std::vector<KeywordMap> maps;
  for (const std::string& file : sources.keyword_map_files) maps.push_back(ReadKeywordMap(file));
  MissionImage image = ReadMissionImage(path, maps);
  if (!sources.kernels.kernels.empty())
    ApplyKernelGeometry(&image, FindKeywordMap(image, maps), sources.kernels);
  return image;
}

}  // namespace celestim
