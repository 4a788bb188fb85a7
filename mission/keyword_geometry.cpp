// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/keyword_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

std::string Uppercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

std::string Trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n'\"");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\n'\"");
  return text.substr(first, last - first + 1);
}

double UnitToKm(const JsonReader& reader, const std::string& key) {
  const std::string unit = reader.StringOr(key, "km");
  if (unit == "km") return 1.0;
  if (unit == "m") return 1e-3;
  if (unit == "au") return 149597870.7;
  reader.FailMember(key, "'" + unit + "' (expected km, m or au)");
}

double UnitToSeconds(const JsonReader& reader,
                     const std::string& key,
                     const std::string& fallback) {
  const std::string unit = reader.StringOr(key, fallback);
  if (unit == "s") return 1.0;
  if (unit == "ms") return 1e-3;
  if (unit == "us") return 1e-6;
  reader.FailMember(key, "'" + unit + "' (expected s, ms or us)");
}

KeywordFrame ReadFrame(const JsonReader& reader) {
  const std::string frame = reader.StringOr("frame", "J2000");
  if (frame == "J2000") return KeywordFrame::kJ2000;
  if (frame == "ECLIPJ2000") return KeywordFrame::kEclipJ2000;
  if (frame == "body_fixed") return KeywordFrame::kBodyFixed;
  reader.FailMember("frame", "'" + frame + "' (expected J2000, ECLIPJ2000 or body_fixed)");
}

std::vector<std::string> ReadKeywordList(const JsonReader& reader,
                                         std::size_t components,
                                         bool allow_one) {
  std::vector<std::string> keywords;
  if (reader.Has("keyword")) {
    if (reader.Has("keywords")) reader.Fail("give keyword or keywords, not both");
    if (!allow_one) reader.FailMember("keyword", "this quantity needs keywords (a list)");
    keywords.push_back(reader.String("keyword"));
    return keywords;
  }
  const JsonReader list = reader.Child("keywords");
  if (list.ArraySize() != components)
    list.Fail("needs " + std::to_string(components) + " keyword names (or one \"keyword\")");
  for (std::size_t i = 0; i < components; ++i) keywords.push_back(list.Element(i).AsString());
  return keywords;
}

KeywordVector ReadVector(const JsonReader& reader, std::size_t components) {
  KeywordVector v;
  v.keywords = ReadKeywordList(reader, components, true);
  v.to_km = UnitToKm(reader, "unit");
  v.frame = ReadFrame(reader);
  reader.CheckAllKeysRead();
  return v;
}

KeywordAttitude ReadAttitude(const JsonReader& reader) {
  KeywordAttitude a;
  a.keywords = ReadKeywordList(reader, 4, true);
  const std::string order = reader.StringOr("order", "scalar_first");
  if (order != "scalar_first" && order != "scalar_last")
    reader.FailMember("order", "'" + order + "' (expected scalar_first or scalar_last)");
  a.scalar_first = order == "scalar_first";
  const std::string rotation = reader.String("rotation");
  if (rotation != "reference_to_camera" && rotation != "camera_to_reference" &&
      rotation != "reference_to_body" && rotation != "body_to_reference")
    reader.FailMember("rotation",
                      "'" + rotation +
                          "' (expected reference_to_camera, camera_to_reference, "
                          "reference_to_body or body_to_reference)");
  a.reference_to_target = rotation.rfind("reference_to_", 0) == 0;
  a.frame = ReadFrame(reader);
  if (a.frame == KeywordFrame::kBodyFixed) reader.FailMember("frame", "must be inertial here");
  reader.CheckAllKeysRead();
  return a;
}

// {"KEYWORD": ["value", …], …} → keyword → upper-case values, each list non-empty.
void ReadAcceptedValues(const JsonReader& root,
                        const std::string& field,
                        std::map<std::string, std::vector<std::string>>* out) {
  const auto block = root.OptionalChild(field);
  if (!block) return;
  for (const auto& item : block->value().items()) {
    const JsonReader list = block->Child(item.key());
    std::vector<std::string>& accepted = (*out)[item.key()];
    for (std::size_t i = 0; i < list.ArraySize(); ++i)
      accepted.push_back(Uppercase(list.Element(i).AsString()));
    if (accepted.empty()) list.Fail("lists no value");
  }
}

const char* const kPoints[] = {"spacecraft", "target", "sun"};

KeywordMap ParseMap(const nlohmann::json& json, const std::string& source) {
  const JsonReader root(json, source);
  KeywordMap map;
  map.source = source;
  map.name = root.String("name");
  map.description = root.StringOr("description", "");
  map.format = root.StringOr("format", "");
  if (!map.format.empty() && map.format != "PDS3" && map.format != "FITS" && map.format != "PDS4" &&
      map.format != "ISIS3")
    root.FailMember("format", "'" + map.format + "' (expected PDS3, FITS, PDS4 or ISIS3)");
  ReadAcceptedValues(root, "match", &map.match);
  ReadAcceptedValues(root, "require", &map.require);
  if (const auto epoch = root.OptionalChild("epoch")) {
    if (const auto utc = epoch->OptionalChild("utc")) {
      for (std::size_t i = 0; i < utc->ArraySize(); ++i)
        map.utc_keywords.push_back(utc->Element(i).AsString());
    }
    map.clock_keyword = epoch->StringOr("spacecraft_clock", "");
    if (const auto exposure = epoch->OptionalChild("exposure")) {
      map.exposure_keywords = {exposure->String("keyword")};
      map.exposure_to_s = UnitToSeconds(*exposure, "unit", "s");
      exposure->CheckAllKeysRead();
    }
    map.offset_s = epoch->NumberOr("offset_s", 0.0);
    const std::string reference = epoch->StringOr("reference", "start");
    if (reference != "start" && reference != "centre")
      epoch->FailMember("reference", "'" + reference + "' (expected start or centre)");
    map.at_centre = reference == "centre";
    epoch->CheckAllKeysRead();
  }
  if (const auto vectors = root.OptionalChild("vectors")) {
    for (const auto& [name, value] : vectors->value().items()) {
      bool known = false;
      for (const char* to : kPoints) {
        for (const char* from : kPoints) {
          known |= std::string(to) != from && name == std::string(to) + "_from_" + from;
        }
      }
      if (!known)
        vectors->FailMember(name,
                            "unknown vector (expected X_from_Y with X, Y among spacecraft, "
                            "target, sun)");
      map.vectors[name] = ReadVector(vectors->Child(name), 3);
      (void)value;
    }
  }
  if (const auto range = root.OptionalChild("range_check")) {
    KeywordVector r;
    r.keywords = {range->String("keyword")};
    r.to_km = UnitToKm(*range, "unit");
    range->CheckAllKeysRead();
    map.range_check = r;
  }
  if (const auto camera = root.OptionalChild("camera_attitude")) {
    map.camera_attitude = ReadAttitude(*camera);
    if (camera->String("rotation").find("body") != std::string::npos)
      camera->FailMember("rotation", "a camera attitude rotates to or from the camera");
  }
  if (const auto body = root.OptionalChild("body_attitude")) {
    map.body_attitude = ReadAttitude(*body);
    if (body->String("rotation").find("camera") != std::string::npos)
      body->FailMember("rotation", "a body attitude rotates to or from the body");
  }
  if (const auto kernels = root.OptionalChild("kernels")) {
    map.spacecraft = kernels->StringOr("spacecraft", "");
    map.instrument = kernels->StringOr("instrument", "");
    map.target = kernels->StringOr("target", "");
    map.camera_frame = kernels->StringOr("camera_frame", "");
    map.body_frame = kernels->StringOr("body_frame", "");
    map.pixel_centre_origin = kernels->IntOr("pixel_centre_origin", 0);
    if (map.pixel_centre_origin != 0 && map.pixel_centre_origin != 1)
      kernels->FailMember("pixel_centre_origin", "must be 0 or 1");
    kernels->CheckAllKeysRead();
  }
  root.CheckAllKeysRead();
  return map;
}

// Built-in maps: each is what a mission's documentation and its labels show (docs/mission.md
// cites the source of each).
const char* const kBuiltInMaps[] = {
    // Dawn Framing Camera EDR labels: QUATERNION is the J2000 → DAWN_FCn rotation at the image
    // epoch (SPICE convention, scalar first; it agrees with the CK to 2e-6). The geometry
    // keywords are "N/A" in the EDRs. The exposure's epoch as ISIS and ALE take it: the clock's
    // start count + 193 ms (the CCD's clearing before the shutter opens), then half the exposure.
    R"json({"name": "dawn-fc-pds3", "format": "PDS3",
        "description": "Dawn Framing Camera EDR (PDS3)",
        "match": {"INSTRUMENT_HOST_ID": ["DAWN"], "INSTRUMENT_ID": ["FC1", "FC2"]},
        "epoch": {"utc": ["START_TIME"], "spacecraft_clock": "SPACECRAFT_CLOCK_START_COUNT",
                  "exposure": {"keyword": "EXPOSURE_DURATION", "unit": "ms"},
                  "offset_s": 0.193, "reference": "centre"},
        "vectors": {
          "target_from_spacecraft": {"keyword": "SC_TARGET_POSITION_VECTOR", "frame": "J2000"},
          "sun_from_spacecraft": {"keyword": "SC_SUN_POSITION_VECTOR", "frame": "J2000"}},
        "camera_attitude": {"keyword": "QUATERNION", "order": "scalar_first",
                            "rotation": "reference_to_camera", "frame": "J2000"},
        "kernels": {"spacecraft": "DAWN",
                    "instrument": "DAWN_{INSTRUMENT_ID}_FILTER_{FILTER_NUMBER}",
                    "target": "{TARGET_NAME}", "pixel_centre_origin": 0}})json",
    // The PDS3 data dictionary's geometry elements: SC_TARGET_POSITION_VECTOR runs from the
    // spacecraft to the target's centre, SC_SUN_POSITION_VECTOR from the spacecraft to the Sun,
    // both in km and, unless the label says otherwise, in J2000.
    R"json({"name": "pds3", "format": "PDS3",
        "description": "PDS3 data dictionary geometry elements",
        "epoch": {"utc": ["START_TIME", "IMAGE_TIME"],
                  "spacecraft_clock": "SPACECRAFT_CLOCK_START_COUNT",
                  "exposure": {"keyword": "EXPOSURE_DURATION", "unit": "ms"},
                  "reference": "centre"},
        "vectors": {
          "target_from_spacecraft": {"keyword": "SC_TARGET_POSITION_VECTOR", "frame": "J2000"},
          "sun_from_spacecraft": {"keyword": "SC_SUN_POSITION_VECTOR", "frame": "J2000"}},
        "range_check": {"keyword": "TARGET_CENTER_DISTANCE"},
        "kernels": {"spacecraft": "{INSTRUMENT_HOST_NAME}", "target": "{TARGET_NAME}"}})json",
    // The PDS4 geometry dictionary (geom, ldd-geom 1.9.5.0): Geometry_Orbiter/Vectors/
    // Vectors_Cartesian_Specific/Vector_Cartesian_Position_<From>_To_<To>, components
    // x_position, y_position, z_position with a unit attribute. The dictionary leaves a
    // quaternion's direction to the enclosing class (Quaternion_Plus_To_From names the frames but
    // not whether the numbers rotate vectors or axes), so attitude comes from kernels or a user's
    // map. Vectors are read in J2000 only: a label that states another frame is refused.
    R"json({"name": "pds4-geometry", "format": "PDS4",
        "description": "PDS4 geometry dictionary (geom) Cartesian position vectors",
        "epoch": {"utc": ["start_date_time"], "reference": "start"},
        "vectors": {
          "target_from_spacecraft": {"keywords": [
            "Vector_Cartesian_Position_Spacecraft_To_Target/x_position",
            "Vector_Cartesian_Position_Spacecraft_To_Target/y_position",
            "Vector_Cartesian_Position_Spacecraft_To_Target/z_position"]},
          "target_from_sun": {"keywords": [
            "Vector_Cartesian_Position_Sun_To_Target/x_position",
            "Vector_Cartesian_Position_Sun_To_Target/y_position",
            "Vector_Cartesian_Position_Sun_To_Target/z_position"]},
          "spacecraft_from_sun": {"keywords": [
            "Vector_Cartesian_Position_Sun_To_Spacecraft/x_position",
            "Vector_Cartesian_Position_Sun_To_Spacecraft/y_position",
            "Vector_Cartesian_Position_Sun_To_Spacecraft/z_position"]}},
        "require": {"Reference_Frame_Identification/frame_spice_name": ["J2000", "EME2000"]}})json",
};

}  // namespace

KeywordMap ParseKeywordMap(const std::string& json_text, const std::string& source) {
  return ParseMap(ParseJsonText(json_text, source), source);
}

KeywordMap ReadKeywordMap(const std::string& path) { return ParseMap(ParseJsonFile(path), path); }

const std::vector<KeywordMap>& BuiltInKeywordMaps() {
  static const std::vector<KeywordMap> maps = [] {
    std::vector<KeywordMap> out;
    for (const char* text : kBuiltInMaps) {
      out.push_back(ParseKeywordMap(text, "built-in keyword map"));
      out.back().source = "built-in";
    }
    return out;
  }();
  return maps;
}

std::optional<std::string> LabelKeyword(const MissionImage& image, const std::string& keyword) {
  const auto& keys = image.metadata.keywords;
  const std::string& format = image.metadata.format;
  if (format == "FITS") {
    const auto it = keys.find("FITS/" + keyword);
    if (it != keys.end()) return it->second;
    return std::nullopt;
  }
  if (const auto it = keys.find(keyword); it != keys.end()) return it->second;
  // PDS4 elements and ISIS groups by the end of their path ("…/Group/Name").
  const std::string suffix = "/" + keyword;
  for (const auto& [key, value] : keys) {
    if (key.size() > suffix.size() &&
        key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0)
      return value;
  }
  return std::nullopt;
}

namespace {

bool Matches(const MissionImage& image, const KeywordMap& map) {
  if (!map.format.empty() && map.format != image.metadata.format) return false;
  for (const auto& [keyword, accepted] : map.match) {
    const std::optional<std::string> value = LabelKeyword(image, keyword);
    if (!value) return false;
    if (std::find(accepted.begin(), accepted.end(), Uppercase(Trimmed(*value))) == accepted.end())
      return false;
  }
  return true;
}

// The unit a value states ("4375.7 <km>" → "km"), lower case; "" when none.
std::string StatedUnit(const std::string& text) {
  const auto open = text.rfind('<');
  const auto close = text.rfind('>');
  if (open == std::string::npos || close == std::string::npos || close < open) return "";
  std::string unit = text.substr(open + 1, close - open - 1);
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return unit;
}

// The numbers of a keyword's value: "(1, 2, 3)", "1, 2, 3", "1 2 3", with a trailing unit
// "<km>" allowed. nullopt for "N/A" and other non-numbers (a label's way of saying "not
// computed").
std::optional<std::vector<double>> Numbers(std::string text) {
  if (const auto open = text.find('<'); open != std::string::npos) {
    const auto close = text.find('>', open);
    if (close != std::string::npos) text.erase(open, close - open + 1);
  }
  std::vector<double> values;
  std::string token;
  auto flush = [&]() -> bool {
    const std::string t = Trimmed(token);
    token.clear();
    if (t.empty()) return true;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v)) return false;
    values.push_back(v);
    return true;
  };
  for (const char c : text) {
    if (c == '(' || c == ')' || c == ',' || c == ' ' || c == '\t' || c == '\n') {
      if (!flush()) return std::nullopt;
    } else {
      token += c;
    }
  }
  if (!flush() || values.empty()) return std::nullopt;
  return values;
}

std::string KeywordNames(const std::vector<std::string>& keywords) {
  std::string text;
  for (std::size_t i = 0; i < keywords.size(); ++i) text += (i ? ", " : "") + keywords[i];
  return text;
}

// The values of a vector or quaternion: nullopt when a keyword is absent or not numeric ("N/A");
// an InputError when present with the wrong number of values.
// `to_km`, when given, becomes the factor of the unit the values state (km, m, au), if they
// state one.
std::optional<std::vector<double>> Components(const MissionImage& image,
                                              const KeywordMap& map,
                                              const std::vector<std::string>& keywords,
                                              std::size_t count,
                                              double* to_km = nullptr) {
  std::vector<double> values;
  for (const std::string& keyword : keywords) {
    const std::optional<std::string> text = LabelKeyword(image, keyword);
    if (!text) return std::nullopt;
    const std::optional<std::vector<double>> numbers = Numbers(*text);
    if (!numbers) return std::nullopt;
    values.insert(values.end(), numbers->begin(), numbers->end());
    const std::string unit = StatedUnit(*text);
    if (to_km && !unit.empty()) {
      if (unit == "km") {
        *to_km = 1.0;
      } else if (unit == "m") {
        *to_km = 1e-3;
      } else if (unit == "au") {
        *to_km = 149597870.7;
      } else {
        throw InputError(image.path + ": keyword " + keyword + " = " + *text + ": unit '" + unit +
                         "' is not a length (km, m, au)");
      }
    }
  }
  if (values.size() != count)
    throw InputError(image.path + ": keyword " + KeywordNames(keywords) + " has " +
                     std::to_string(values.size()) + " values, keyword map '" + map.name +
                     "' expects " + std::to_string(count));
  return values;
}

// J2000 from ECLIPJ2000: the IAU 1976 obliquity at J2000, 84381.448″, as SPICE's ECLIPJ2000.
Eigen::Matrix3d J2000FromEcliptic() {
  const double obliquity = 84381.448 / 3600.0 * std::numbers::pi / 180.0;
  return Eigen::AngleAxisd(obliquity, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

Eigen::Matrix3d AttitudeMatrix(const std::vector<double>& v, const KeywordAttitude& a) {
  const Eigen::Quaterniond q = a.scalar_first ? Eigen::Quaterniond(v[0], v[1], v[2], v[3])
                                              : Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
  // q2m of the quaternion: maps reference → target coordinates when reference_to_target.
  const Eigen::Matrix3d m = q.normalized().toRotationMatrix();
  Eigen::Matrix3d target_from_reference =
      a.reference_to_target ? m : Eigen::Matrix3d(m.transpose());
  if (a.frame == KeywordFrame::kEclipJ2000)
    target_from_reference *= J2000FromEcliptic().transpose();
  return target_from_reference;
}

const char* FrameName(KeywordFrame frame) {
  switch (frame) {
    case KeywordFrame::kJ2000:
      return "J2000";
    case KeywordFrame::kEclipJ2000:
      return "ECLIPJ2000";
    case KeywordFrame::kBodyFixed:
      return "the target's body-fixed frame";
  }
  return "?";
}

}  // namespace

const KeywordMap* FindKeywordMap(const MissionImage& image,
                                 const std::vector<KeywordMap>& user_maps) {
  for (const KeywordMap& map : user_maps) {
    if (Matches(image, map)) return &map;
  }
  for (const KeywordMap& map : BuiltInKeywordMaps()) {
    if (Matches(image, map)) return &map;
  }
  return nullptr;
}

std::string ExpandKeywordTemplate(const std::string& text,
                                  const MissionImage& image,
                                  const KeywordMap& map) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{') {
      out += text[i];
      continue;
    }
    const std::size_t close = text.find('}', i);
    if (close == std::string::npos)
      throw InputError("keyword map '" + map.name + "' (" + map.source + "): unclosed '{' in '" +
                       text + "'");
    const std::string keyword = text.substr(i + 1, close - i - 1);
    const std::optional<std::string> value = LabelKeyword(image, keyword);
    if (!value || Trimmed(*value).empty())
      throw InputError(image.path + ": keyword " + keyword + " (named by keyword map '" + map.name +
                       "' in '" + text + "') is not in the label");
    out += Trimmed(*value);
    i = close;
  }
  return out;
}

std::optional<double> ReadKeywordExposure(const MissionImage& image, const KeywordMap& map) {
  for (const std::string& keyword : map.exposure_keywords) {
    const std::optional<std::string> text = LabelKeyword(image, keyword);
    if (!text) continue;
    // The reader already applied the label's own unit (PDS3 <ms>, FITS seconds).
    if (image.metadata.exposure_s) return image.metadata.exposure_s;
    const auto numbers = Numbers(*text);
    if (numbers && numbers->size() == 1) return numbers->front() * map.exposure_to_s;
  }
  return image.metadata.exposure_s;
}

std::optional<KeywordEpoch> ReadKeywordEpoch(const MissionImage& image, const KeywordMap& map) {
  for (const std::string& keyword : map.utc_keywords) {
    const std::optional<std::string> text = LabelKeyword(image, keyword);
    if (!text || Trimmed(*text).empty() || Trimmed(*text) == "N/A") continue;
    KeywordEpoch epoch{Trimmed(*text), keyword, map.offset_s};
    if (map.at_centre) {
      const std::optional<double> exposure = ReadKeywordExposure(image, map);
      if (exposure) epoch.add_s += 0.5 * *exposure;
    }
    return epoch;
  }
  return std::nullopt;
}

KeywordGeometry ReadKeywordGeometry(const MissionImage& image, const KeywordMap& map) {
  KeywordGeometry out;
  const std::string by = " (keyword map '" + map.name + "')";
  for (const auto& [keyword, accepted] : map.require) {
    const std::optional<std::string> value = LabelKeyword(image, keyword);
    if (value &&
        std::find(accepted.begin(), accepted.end(), Uppercase(Trimmed(*value))) == accepted.end())
      throw InputError(image.path + ": keyword " + keyword + " = '" + Trimmed(*value) + "'" + by +
                       " is not one the map reads (" + KeywordNames(accepted) + ")");
  }
  if (map.body_attitude) {
    if (const auto q = Components(image, map, map.body_attitude->keywords, 4)) {
      out.body_from_j2000 = AttitudeMatrix(*q, *map.body_attitude);
      out.provenance.push_back("body orientation: keyword " +
                               KeywordNames(map.body_attitude->keywords) + by);
    }
  }
  if (map.camera_attitude) {
    if (const auto q = Components(image, map, map.camera_attitude->keywords, 4)) {
      out.camera_from_j2000 = AttitudeMatrix(*q, *map.camera_attitude);
      out.provenance.push_back(
          "camera attitude: keyword " + KeywordNames(map.camera_attitude->keywords) + ", " +
          (map.camera_attitude->scalar_first ? "scalar first" : "scalar last") + ", q2m = " +
          (map.camera_attitude->reference_to_target ? "reference → camera" : "camera → reference") +
          ", reference " + FrameName(map.camera_attitude->frame) + by);
    }
  }
  // Positions of the three points relative to the target, through the vectors the label has.
  std::map<std::string, Eigen::Vector3d> relative_to_target = {{"target", Eigen::Vector3d::Zero()}};
  std::map<std::string, Eigen::Vector3d> given;  // X_from_Y → J2000 km
  for (const auto& [name, vector] : map.vectors) {
    double to_km = vector.to_km;
    const auto values = Components(image, map, vector.keywords, 3, &to_km);
    if (!values) continue;
    Eigen::Vector3d v(values->at(0), values->at(1), values->at(2));
    v *= to_km;
    if (vector.frame == KeywordFrame::kEclipJ2000) v = J2000FromEcliptic() * v;
    if (vector.frame == KeywordFrame::kBodyFixed) {
      if (!out.body_from_j2000)
        throw InputError(image.path + ": keyword " + KeywordNames(vector.keywords) + by +
                         " is in the body-fixed frame, but the label gives no body orientation");
      v = out.body_from_j2000->transpose() * v;
    }
    given[name] = v;
    out.provenance.push_back(name + ": keyword " + KeywordNames(vector.keywords) + " (" +
                             FrameName(vector.frame) + ")" + by);
  }
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [name, v] : given) {
      const std::size_t at = name.find("_from_");
      const std::string to = name.substr(0, at), from = name.substr(at + 6);
      if (relative_to_target.count(from) && !relative_to_target.count(to))
        relative_to_target[to] = relative_to_target[from] + v;
      if (relative_to_target.count(to) && !relative_to_target.count(from))
        relative_to_target[from] = relative_to_target[to] - v;
    }
  }
  const auto vector_keywords = [&]() {
    std::string names;
    for (const auto& [name, vector] : map.vectors)
      names += (names.empty() ? "" : "; ") + name + " " + KeywordNames(vector.keywords);
    return names.empty() ? std::string("none in the map") : names;
  };
  if (relative_to_target.count("spacecraft")) {
    out.spacecraft_from_target_km = relative_to_target["spacecraft"];
  } else {
    out.missing.push_back("spacecraft position relative to the target: no usable vector among " +
                          vector_keywords() + by);
  }
  if (relative_to_target.count("sun")) {
    out.sun_from_target_km = relative_to_target["sun"];
  } else {
    out.missing.push_back("Sun position relative to the target: no usable vector among " +
                          vector_keywords() + by);
  }
  if (!out.camera_from_j2000)
    out.missing.push_back(
        "camera attitude: " +
        (map.camera_attitude
             ? "keyword " + KeywordNames(map.camera_attitude->keywords) + " absent or not numeric"
             : std::string("the map names no attitude keyword")) +
        by);
  if (!out.body_from_j2000)
    out.missing.push_back(
        "target body orientation: " +
        (map.body_attitude
             ? "keyword " + KeywordNames(map.body_attitude->keywords) + " absent or not numeric"
             : std::string("the map names no body attitude keyword")) +
        by + "; give the target's PCK with --kernels");
  if (map.range_check && out.spacecraft_from_target_km) {
    double to_km = map.range_check->to_km;
    if (const auto r = Components(image, map, map.range_check->keywords, 1, &to_km)) {
      const double stated_km = r->front() * to_km;
      const double vector_km = out.spacecraft_from_target_km->norm();
      if (std::abs(stated_km - vector_km) > 1e-3 * vector_km)
        throw InputError(image.path + ": keyword " + map.range_check->keywords[0] + " = " +
                         std::to_string(stated_km) + " km disagrees with the position vectors (" +
                         std::to_string(vector_km) + " km)" + by);
      out.provenance.push_back("range check: " + map.range_check->keywords[0] +
                               " agrees with the vectors within 0.1 %");
    }
  }
  return out;
}

void ApplyKeywordGeometry(MissionImage* image, const std::vector<KeywordMap>& user_maps) {
  MissionMetadata& meta = image->metadata;
  if (meta.geometry) return;  // a cube's tables are the geometry
  const KeywordMap* map = FindKeywordMap(*image, user_maps);
  if (!map) return;
  meta.keyword_map = map->name;
  const KeywordGeometry found = ReadKeywordGeometry(*image, *map);
  meta.keyword_missing = found.missing;
  if (!found.missing.empty()) return;
  ObservationGeometry g;
  g.spacecraft_from_body_km = *found.spacecraft_from_target_km;
  g.sun_from_body_km = *found.sun_from_target_km;
  g.camera_from_j2000 = *found.camera_from_j2000;
  g.body_from_j2000 = *found.body_from_j2000;
  g.provenance = found.provenance;
  meta.geometry = g;
}

}  // namespace celestim
