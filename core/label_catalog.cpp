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
       "255 where the body is seen and sunlit (its centre ray sees the Sun's centre), else 0"},
      {"mask_silhouette",
       {Map("mask_silhouette", CV_8UC1)},
       true,
       false,
       false,
       "255 where the body is seen, lit or not"},
      {"instance",
       {Map("instance", CV_16UC1)},
       false,
       false,
       false,
       "the pass index of the body seen, 0 on the background"},
      {"depth_range",
       {Map("depth_range", CV_32FC1)},
       false,
       true,
       false,
       "distance from the camera centre to the surface point, metres"},
      {"depth_z",
       {Map("depth_z", CV_32FC1)},
       false,
       true,
       false,
       "z of the surface point in the camera frame, metres"},
      {"normal_camera",
       {Map("normal_camera", CV_32FC3, K::kUnitVector)},
       false,
       true,
       false,
       "shading normal in the camera frame"},
      {"normal_body",
       {Map("normal_body", CV_32FC3, K::kUnitVector)},
       false,
       true,
       false,
       "shading normal in the body frame"},
      {"slope",
       {Map("slope", CV_32FC1)},
       false,
       true,
       false,
       "angle between the facet normal and the radial direction, radians"},
      {"incidence",
       {Map("incidence", CV_32FC1)},
       false,
       true,
       false,
       "solar incidence angle at the point, radians"},
      {"emission",
       {Map("emission", CV_32FC1)},
       false,
       true,
       false,
       "emission angle at the point, radians"},
      {"phase", {Map("phase", CV_32FC1)}, false, true, false, "phase angle at the point, radians"},
      {"longitude_latitude",
       {Map("longitude", CV_32FC1, K::kAngle), Map("latitude", CV_32FC1)},
       false,
       true,
       false,
       "planetocentric longitude and latitude of the point in the body frame, radians"},
      {"body_xyz",
       {Map("body_xyz", CV_32FC3)},
       false,
       true,
       false,
       "the surface point in the body frame, metres"},
      {"class_texture",
       {Map("class_texture", CV_16UC1)},
       false,
       true,
       false,
       "the body's label map (equirectangular) at the point"},
      {"class_group",
       {Map("class_group", CV_16UC1)},
       false,
       false,
       false,
       "the class of the mesh group of the face seen"},
      {"terminator",
       {Map("terminator", CV_8UC1)},
       false,
       true,
       false,
       "255 on the attached-shadow boundary (cos incidence changes sign between neighbours)"},
      {"boulder_instance",
       {Map("boulder_instance", CV_16UC1)},
       false,
       false,
       false,
       "the id of the boulder seen (a generated body's boulders.json), 0 elsewhere"},
      {"crater_rim",
       {Map("crater_rim", CV_16UC1)},
       false,
       true,
       false,
       "the id of the crater whose rim band holds the point, 0 elsewhere"},
      {"class_hierarchy",
       {Map("class_hierarchy", CV_8UC1)},
       false,
       false,
       false,
       "0 background, 1 surface, 2 small boulder, 3 prominent boulder"},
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
