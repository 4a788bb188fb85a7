// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// celestim's native Scene, Geometry and Body JSON files (field by field in docs/config.md).
// Every reader throws ConfigError naming the file, the JSON path and the bad value, and rejects
// unknown keys. Angles are degrees in the files (fields end in _deg), radians inside.

#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/scene_description.h"

namespace celestim {

SceneDesc ReadScene(const nlohmann::json& json, const std::string& file);
GeometryDesc ReadGeometry(const nlohmann::json& json, const std::string& file);
// Relative mesh paths are resolved against the directory of `file`.
BodyDesc ReadBody(const nlohmann::json& json, const std::string& file);

// Label names from "a,b,c" (the --labels option); throws ConfigError naming `source` for an
// unknown name.
std::set<std::string> ParseLabelList(const std::string& comma_separated, const std::string& source);

SceneDesc ReadSceneFile(const std::string& path);
GeometryDesc ReadGeometryFile(const std::string& path);
BodyDesc ReadBodyFile(const std::string& path);
// A file holding one `detail` block of a Body file (docs/config.md, "Sub-facet detail").
SurfaceDetailDesc ReadSurfaceDetailFile(const std::string& path);

// Native JSON for a description (what the Read* functions accept back).
nlohmann::json SceneToJson(const SceneDesc& scene);
nlohmann::json GeometryToJson(const GeometryDesc& geometry);
nlohmann::json BodyToJson(const BodyDesc& body);

}  // namespace celestim
