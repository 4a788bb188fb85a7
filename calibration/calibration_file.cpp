// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/calibration_file.h"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "celestim-calibration-1";

json CameraJson(const CameraModel& c) {
  const BrownConrady& d = c.distortion();
  return {{"width_px", c.width()},
          {"height_px", c.height()},
          {"fx_px", c.fx()},
          {"fy_px", c.fy()},
          {"cx_px", c.cx()},
          {"cy_px", c.cy()},
          {"distortion", {{"k1", d.k1}, {"k2", d.k2}, {"k3", d.k3}, {"p1", d.p1}, {"p2", d.p2}}}};
}

CameraModel ParseCamera(const JsonReader& j) {
  BrownConrady d;
  const JsonReader dj = j.Child("distortion");
  d.k1 = dj.Number("k1");
  d.k2 = dj.Number("k2");
  d.k3 = dj.Number("k3");
  d.p1 = dj.Number("p1");
  d.p2 = dj.Number("p2");
  dj.CheckAllKeysRead();
  CameraModel c(j.Int("width_px"),
                j.Int("height_px"),
                j.Number("fx_px"),
                j.Number("fy_px"),
                j.Number("cx_px"),
                j.Number("cy_px"),
                d);
  j.CheckAllKeysRead();
  return c;
}

json ResidualsJson(const Residuals& r) {
  return {{"rms_px", r.rms_px}, {"max_px", r.max_px}, {"count", r.count}};
}

Residuals ParseResiduals(const JsonReader& j) {
  Residuals r;
  r.rms_px = j.Number("rms_px");
  r.max_px = j.Number("max_px");
  r.count = j.Int("count");
  j.CheckAllKeysRead();
  return r;
}

json PointsJson(const std::vector<cv::Point2d>& points) {
  json a = json::array();
  for (const cv::Point2d& p : points) a.push_back({p.x, p.y});
  return a;
}

std::vector<cv::Point2d> ParsePoints(const JsonReader& j) {
  std::vector<cv::Point2d> points;
  for (std::size_t i = 0; i < j.ArraySize(); ++i) {
    const std::vector<double> v = j.Element(i).AsNumbers(2);
    points.emplace_back(v[0], v[1]);
  }
  return points;
}

cv::Mat ReadMap(const fs::path& folder, const JsonReader& j, cv::Size expected) {
  const std::string name = j.AsString();
  const cv::Mat map = ReadImage((folder / name).string());
  if (map.type() != CV_32FC1 || map.size() != expected) {
    j.Fail("map " + name + " must be a " + std::to_string(expected.width) + "x" +
           std::to_string(expected.height) + " float32 image");
  }
  return map;
}

json GeometricJson(const GeometricCalibration& g) {
  const ParametricMapping& p = g.parametric;
  json h = json::array();
  for (int i = 0; i < 9; ++i) h.push_back(p.homography(i / 3, i % 3));
  json j = {{"views", g.views},
            {"pattern_frames", g.pattern_frames},
            {"camera", CameraJson(g.camera)},
            {"intrinsics_rms_px", g.intrinsics_rms_px},
            {"parametric",
             {{"homography", h},
              {"kc1", p.kc1},
              {"kc2", p.kc2},
              {"screen_focal_px", p.screen_focal_px},
              {"screen_centre_px", {p.screen_centre_px.x(), p.screen_centre_px.y()}}}},
            {"parametric_residuals", ResidualsJson(g.parametric_residuals)},
            {"corners_screen_px", PointsJson(g.corners_screen_px)},
            {"corners_camera_px", PointsJson(g.corners_camera_px)}};
  if (!g.screen_to_camera_x.empty()) {
    j["dense_residuals"] = ResidualsJson(g.dense_residuals);
    j["screen_to_camera"] = {"screen_to_camera_x.tiff", "screen_to_camera_y.tiff"};
    j["camera_to_screen"] = {"camera_to_screen_x.tiff", "camera_to_screen_y.tiff"};
  }
  return j;
}

GeometricCalibration ParseGeometric(const JsonReader& j,
                                    const fs::path& folder,
                                    const BenchDevices& devices) {
  GeometricCalibration g;
  g.views = j.Int("views");
  g.pattern_frames = j.Int("pattern_frames");
  g.camera = ParseCamera(j.Child("camera"));
  g.intrinsics_rms_px = j.Number("intrinsics_rms_px");
  const JsonReader p = j.Child("parametric");
  const std::vector<double> h = p.Child("homography").AsNumbers(9);
  for (int i = 0; i < 9; ++i) g.parametric.homography(i / 3, i % 3) = h[i];
  g.parametric.kc1 = p.Number("kc1");
  g.parametric.kc2 = p.Number("kc2");
  g.parametric.screen_focal_px = p.Number("screen_focal_px");
  const std::vector<double> c = p.Child("screen_centre_px").AsNumbers(2);
  g.parametric.screen_centre_px = {c[0], c[1]};
  g.parametric.camera = g.camera;
  p.CheckAllKeysRead();
  g.parametric_residuals = ParseResiduals(j.Child("parametric_residuals"));
  g.corners_screen_px = ParsePoints(j.Child("corners_screen_px"));
  g.corners_camera_px = ParsePoints(j.Child("corners_camera_px"));
  if (j.Has("screen_to_camera")) {
    g.dense_residuals = ParseResiduals(j.Child("dense_residuals"));
    const JsonReader s2c = j.Child("screen_to_camera");
    const JsonReader c2s = j.Child("camera_to_screen");
    g.screen_to_camera_x = ReadMap(folder, s2c.Element(0), devices.screen_size);
    g.screen_to_camera_y = ReadMap(folder, s2c.Element(1), devices.screen_size);
    g.camera_to_screen_x = ReadMap(folder, c2s.Element(0), devices.camera_size);
    g.camera_to_screen_y = ReadMap(folder, c2s.Element(1), devices.camera_size);
  }
  j.CheckAllKeysRead();
  return g;
}

json PhotometricJson(const PhotometricCalibration& p) {
  return {{"drive_levels", p.drive_levels},
          {"response", p.response},
          {"lut", p.lut.levels},
          {"black_dn", "black_dn.tiff"},
          {"flat", "flat.tiff"},
          {"white_minus_black_dn", p.white_minus_black_dn},
          {"flat_floor", p.flat_floor},
          {"dn_per_level", p.dn_per_level}};
}

std::vector<double> ParseNumberArray(const JsonReader& j) {
  std::vector<double> v;
  for (std::size_t i = 0; i < j.ArraySize(); ++i) v.push_back(j.Element(i).AsFiniteNumber());
  return v;
}

PhotometricCalibration ParsePhotometric(const JsonReader& j,
                                        const fs::path& folder,
                                        const BenchDevices& devices) {
  PhotometricCalibration p;
  p.drive_levels = ParseNumberArray(j.Child("drive_levels"));
  p.response = ParseNumberArray(j.Child("response"));
  p.lut.levels = ParseNumberArray(j.Child("lut"));
  try {
    p.lut.Check();
  } catch (const InputError& e) {
    j.FailMember("lut", e.what());
  }
  p.black_dn = ReadMap(folder, j.Child("black_dn"), devices.camera_size);
  p.flat = ReadMap(folder, j.Child("flat"), devices.camera_size);
  p.white_minus_black_dn = j.Number("white_minus_black_dn");
  p.flat_floor = j.Number("flat_floor");
  p.dn_per_level = j.Number("dn_per_level");
  if (!(p.dn_per_level > 0)) j.FailMember("dn_per_level", "must be > 0");
  j.CheckAllKeysRead();
  return p;
}

std::string SizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// "below_quality_gates": the gates a part failed when it was accepted anyway.
std::vector<std::string> BelowGates(const JsonReader& part) {
  std::vector<std::string> failures;
  if (const auto list = part.OptionalChild("below_quality_gates")) {
    for (std::size_t i = 0; i < list->ArraySize(); ++i)
      failures.push_back(list->Element(i).AsString());
  }
  return failures;
}

}  // namespace

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

void SaveCalibration(const std::string& folder, const Calibration& c) {
  const fs::path dir(folder);
  fs::create_directories(dir);
  json j = {{"format", kFormat},
            {"display",
             {{"id", c.devices.display_id},
              {"width_px", c.devices.screen_size.width},
              {"height_px", c.devices.screen_size.height},
              {"bit_depth", c.devices.screen_bits}}},
            {"camera",
             {{"id", c.devices.camera_id},
              {"width_px", c.devices.camera_size.width},
              {"height_px", c.devices.camera_size.height}}}};
  if (c.geometric) {
    const GeometricCalibration& g = *c.geometric;
    j["geometric"] = GeometricJson(g);
    j["geometric"]["date_utc"] = c.geometric_date_utc;
    if (!c.geometric_below_gates.empty()) {
      j["geometric"]["below_quality_gates"] = c.geometric_below_gates;
    }
    if (!g.screen_to_camera_x.empty()) {
      WriteFloatTiff((dir / "screen_to_camera_x.tiff").string(), g.screen_to_camera_x);
      WriteFloatTiff((dir / "screen_to_camera_y.tiff").string(), g.screen_to_camera_y);
      WriteFloatTiff((dir / "camera_to_screen_x.tiff").string(), g.camera_to_screen_x);
      WriteFloatTiff((dir / "camera_to_screen_y.tiff").string(), g.camera_to_screen_y);
    }
  }
  if (c.photometric) {
    j["photometric"] = PhotometricJson(*c.photometric);
    j["photometric"]["date_utc"] = c.photometric_date_utc;
    if (!c.photometric_below_gates.empty()) {
      j["photometric"]["below_quality_gates"] = c.photometric_below_gates;
    }
    WriteFloatTiff((dir / "black_dn.tiff").string(), c.photometric->black_dn);
    WriteFloatTiff((dir / "flat.tiff").string(), c.photometric->flat);
  }
  // The JSON last: a reader never sees it pointing at maps that are not there yet.
  WriteTextAtomically((dir / "calibration.json").string(), j.dump(2) + "\n");
}

Calibration LoadCalibration(const std::string& folder) {
  const fs::path dir(folder);
  const std::string path = (dir / "calibration.json").string();
  if (!fs::exists(path))
    throw InputError("no calibration in " + folder + " (" + path + " missing)");
  const json root_json = ParseJsonFile(path);
  const JsonReader root(root_json, path);
  if (root.String("format") != kFormat) {
    root.FailMember("format", "must be \"" + std::string(kFormat) + "\"");
  }
  Calibration c;
  const JsonReader d = root.Child("display");
  c.devices.display_id = d.String("id");
  c.devices.screen_size = {d.Int("width_px"), d.Int("height_px")};
  c.devices.screen_bits = d.Int("bit_depth");
  d.CheckAllKeysRead();
  const JsonReader cam = root.Child("camera");
  c.devices.camera_id = cam.String("id");
  c.devices.camera_size = {cam.Int("width_px"), cam.Int("height_px")};
  cam.CheckAllKeysRead();
  if (auto g = root.OptionalChild("geometric")) {
    c.geometric_date_utc = g->String("date_utc");
    c.geometric_below_gates = BelowGates(*g);
    c.geometric = ParseGeometric(*g, dir, c.devices);
  }
  if (auto p = root.OptionalChild("photometric")) {
    c.photometric_date_utc = p->String("date_utc");
    c.photometric_below_gates = BelowGates(*p);
    c.photometric = ParsePhotometric(*p, dir, c.devices);
  }
  root.CheckAllKeysRead();
  return c;
}

void CheckCalibrationDevices(const Calibration& c, const BenchDevices& now) {
  auto refuse = [&](const std::string& what, const std::string& made, const std::string& current) {
    throw InputError("calibration was made for " + what + " " + made + ", but the bench now has " +
                     current + ": recalibrate (celestim calibrate geometric|photometric)");
  };
  const BenchDevices& m = c.devices;
  if (m.display_id != now.display_id)
    refuse("display", "'" + m.display_id + "'", "'" + now.display_id + "'");
  if (m.screen_size != now.screen_size) {
    refuse("screen resolution", SizeText(m.screen_size), SizeText(now.screen_size));
  }
  if (m.screen_bits != now.screen_bits) {
    refuse("screen depth",
           std::to_string(m.screen_bits) + " bits",
           std::to_string(now.screen_bits) + " bits");
  }
  if (m.camera_id != now.camera_id)
    refuse("camera", "'" + m.camera_id + "'", "'" + now.camera_id + "'");
  if (m.camera_size != now.camera_size) {
    refuse("camera resolution", SizeText(m.camera_size), SizeText(now.camera_size));
  }
}

Calibration LoadCalibrationFor(const std::string& folder,
                               const BenchDevices& now,
                               bool need_photometric) {
  Calibration c = LoadCalibration(folder);
  CheckCalibrationDevices(c, now);
  if (!c.geometric || c.geometric->screen_to_camera_x.empty()) {
    throw InputError("calibration in " + folder + " has no dense geometric part");
  }
  if (need_photometric && !c.photometric) {
    throw InputError("calibration in " + folder + " has no photometric part");
  }
  return c;
}

}  // namespace celestim

namespace celestim {

void SaveCheckRecord(const std::string& folder, const CheckRecord& r) {
  const json j = {{"date_utc", r.date_utc},
                  {"rms_px", r.rms_px},
                  {"max_px", r.max_px},
                  {"count", r.count},
                  {"tolerance_rms_px", r.tolerance_rms_px},
                  {"passed", r.passed}};
  WriteTextAtomically((fs::path(folder) / "last_check.json").string(), j.dump(2) + "\n");
}

json CalibrationStatus(const std::string& folder) {
  json status = {{"folder", folder}};
  try {
    const fs::path dir(folder);
    const json c = ParseJsonFile((dir / "calibration.json").string());
    json below = json::array();
    for (const char* part : {"geometric", "photometric"}) {
      if (!c.contains(part)) continue;
      status[std::string(part) + "_date_utc"] = c[part].value("date_utc", "");
      for (const auto& failure : c[part].value("below_quality_gates", json::array())) {
        below.push_back(std::string(part) + ": " + failure.get<std::string>());
      }
    }
    status["below_gates"] = below;
    const fs::path residuals = dir / "geometric_residuals.png";
    status["geometric_residuals_png"] =
        fs::exists(residuals) ? json(fs::absolute(residuals).string()) : json();
    const fs::path check = dir / "last_check.json";
    status["last_check"] = fs::exists(check) ? ParseJsonFile(check.string()) : json();
  } catch (const std::exception& e) {
    status["error"] = e.what();
  }
  return status;
}

}  // namespace celestim
