// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Files of a generated body (docs/model.md, "Outputs"), every one written atomically:
//   DIR/surface.obj | surface.ply  the surface (OBJ keeps the terrain units as groups)
//   DIR/rocks/rock_NN.ply          the shared rock meshes (unit volume-equivalent diameter)
//   DIR/boulders.json              instances: id, rock mesh, pose, diameter, class
//   DIR/craters.json               catalogue: id, centre lon/lat (deg) and xyz, diameter, depth
//   DIR/model.json                 the Model JSON used (re-generates the same body)
//   DIR/body.json                  a Body JSON naming model.json, for `celestim render`
//   DIR/report.json                counts, volume change, timings

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/model_generator.h"

namespace celestim {

// Wavefront OBJ with one `g` line per run of faces of the same group. Throws InputError when
// the file cannot be written.
void SaveObj(const TriangleMesh& mesh, const std::string& path);

nlohmann::json CraterCatalogueToJson(const std::vector<Crater>& craters);
nlohmann::json BoulderListToJson(const BoulderField& field);
nlohmann::json ModelReportToJson(const ModelReport& report);

// Writes the files above; `surface_format` is "obj" or "ply". Returns the paths written.
std::vector<std::string> WriteGeneratedBody(const GeneratedBody& body,
                                            const ModelConfig& config,
                                            const std::string& output_dir,
                                            const std::string& surface_format);

}  // namespace celestim
