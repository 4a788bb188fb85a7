// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/label_catalog.h"

#include <opencv2/core.hpp>

namespace celestim {

bool LabelMapSpec::IsInteger() const { return CV_MAT_DEPTH(cv_type) != CV_32F; }

namespace {

LabelMapSpec Map(const char* key, int cv_type, LabelValueKind kind = LabelValueKind::kScalar) {
  LabelMapSpec map;
  map.key = key;
  map.cv_type = cv_type;
  map.value_kind = kind;
  return map;
}

}  // namespace

const std::vector<LabelSpec>& LabelCatalog() {
  using K = LabelValueKind;
  static const std::vector<LabelSpec> catalog = {
      {"mask_lit",
       {Map("mask_lit", CV_8UC1)},
       true,
       false,
       true,
       "255 where the body is seen and its surface point sees the Sun's centre (mask with "
       "shadows), else 0"},
      {"mask_silhouette",
       {Map("mask_silhouette", CV_8UC1)},
       true,
       false,
       false,
       "255 where the body is seen, lit or not (mask without shadows)"},
      {"instance",
       {Map("instance", CV_16UC1)},
       false,
       false,
       false,
       "the `pass_index` of the body seen, 0 on the background"},
      {"depth_range",
       {Map("depth_range", CV_32FC1)},
       false,
       true,
       false,
       "distance from the camera centre to the surface point along the ray, m"},
      {"depth_z",
       {Map("depth_z", CV_32FC1)},
       false,
       true,
       false,
       "camera-frame z of the surface point, m"},
      {"normal_camera",
       {Map("normal_camera", CV_32FC3, K::kUnitVector)},
       false,
       true,
       false,
       "unit shading normal in the camera frame (x, y, z as OpenCV reads the channels)"},
      {"normal_body",
       {Map("normal_body", CV_32FC3, K::kUnitVector)},
       false,
       true,
       false,
       "unit shading normal in the body frame (x, y, z as OpenCV reads the channels)"},
      {"slope",
       {Map("slope", CV_32FC1)},
       false,
       true,
       false,
       "angle between the facet normal and the radial direction of the point, rad"},
      {"incidence",
       {Map("incidence", CV_32FC1)},
       false,
       true,
       false,
       "solar incidence angle i at the point, rad"},
      {"emission",
       {Map("emission", CV_32FC1)},
       false,
       true,
       false,
       "emission angle e at the point, rad"},
      {"phase",
       {Map("phase", CV_32FC1)},
       false,
       true,
       false,
       "phase angle g at the point (cos g = s·v), rad"},
      {"longitude_latitude",
       {Map("longitude", CV_32FC1, K::kAngle), Map("latitude", CV_32FC1)},
       false,
       true,
       false,
       "body-fixed planetocentric longitude atan2(y, x) in (−π, π] and latitude of the point, rad"},
      {"body_xyz",
       {Map("body_xyz", CV_32FC3)},
       false,
       true,
       false,
       "the surface point in the body frame, m"},
      {"class_texture",
       {Map("class_texture", CV_16UC1)},
       false,
       true,
       false,
       "nearest value of the body's `label_map` at the point (an equirectangular 8/16-bit class "
       "image: `{\"file\": …, \"longitude_range\": \"0_360\"}` in the Body file)"},
      {"class_group",
       {Map("class_group", CV_16UC1)},
       false,
       false,
       false,
       "the OBJ group (`g`/`o`) of the face seen: `group_classes` in the Body file maps group "
       "names to values, other groups get their index + 1"},
      {"terminator",
       {Map("terminator", CV_8UC1)},
       false,
       true,
       false,
       "255 where cos i changes sign between 4-neighbours on the same body (attached-shadow "
       "boundary)"},
      {"boulder_instance",
       {Map("boulder_instance", CV_16UC1)},
       false,
       false,
       false,
       "the id of the boulder seen (boulders.json of a generated body, docs/model.md), 0 "
       "elsewhere"},
      {"crater_rim",
       {Map("crater_rim", CV_16UC1)},
       false,
       true,
       false,
       "the id of the crater whose rim band holds the point (tangential distance within ±10 % of "
       "the rim radius; the smallest crater where bands overlap), 0 elsewhere"},
      {"class_hierarchy",
       {Map("class_hierarchy", CV_8UC1)},
       false,
       false,
       false,
       "Figure 6 of the paper: 0 background, 1 surface, 2 small boulder, 3 prominent boulder"},
  };
  return catalog;
}

const LabelSpec* FindLabel(const std::string& name) {
  for (const LabelSpec& spec : LabelCatalog()) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

const LabelMapSpec* FindLabelMap(const std::string& key) {
  const std::string base = key.substr(0, key.find('/'));
  for (const LabelSpec& spec : LabelCatalog()) {
    for (const LabelMapSpec& map : spec.maps) {
      if (map.key == base && (spec.per_body == (base.size() != key.size()))) return &map;
    }
  }
  return nullptr;
}

namespace {

std::string FileKind(int cv_type) {
  switch (cv_type) {
    case CV_8UC1:
      return "PNG, 8-bit";
    case CV_16UC1:
      return "PNG, 16-bit";
    case CV_32FC1:
      return "TIFF, float32";
    case CV_32FC3:
      return "TIFF, float32, 3 channels";
    default:
      return "type " + std::to_string(cv_type);
  }
}

}  // namespace

std::string LabelCatalogMarkdown() {
  std::string table = "| label | file(s) | content |\n|---|---|---|\n";
  for (const LabelSpec& spec : LabelCatalog()) {
    std::string files;
    for (const LabelMapSpec& map : spec.maps) {
      if (!files.empty()) files += ", ";
      files += "`labels/" + map.key + (spec.per_body ? "/<body>" : "") + "/NNNNNN." +
               (map.IsInteger() ? "png" : "tiff") + "` (" + FileKind(map.cv_type) + ")";
    }
    table += "| `" + spec.name + "` | " + files + " | " + spec.description + " |\n";
  }
  table += "| `l1` | `l1/NNNNNN.json` | the per-image L1 record below |\n";
  return table;
}

std::vector<std::string> LabelOutputKeys(const std::vector<std::string>& labels,
                                         const std::vector<std::string>& body_names) {
  std::vector<std::string> keys;
  for (const std::string& name : labels) {
    const LabelSpec* spec = FindLabel(name);
    if (!spec) continue;  // "l1" and names validated elsewhere
    for (const LabelMapSpec& map : spec->maps) {
      if (spec->per_body) {
        for (const std::string& body : body_names) keys.push_back(map.key + "/" + body);
      } else {
        keys.push_back(map.key);
      }
    }
  }
  return keys;
}

}  // namespace celestim
