// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A render job: a scene, a geometry with N samples and the bodies, read from native or CORTO
// files and cross-checked, plus the body meshes built from their shape descriptions.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/scene_description.h"

namespace celestim {

struct RenderJob {
  SceneDesc scene;
  GeometryDesc geometry;
  std::vector<BodyDesc> bodies;
  std::vector<std::string> warnings;  // settings read but not reproduced (e.g. from CORTO files)
};

// A Geometry format of a higher module (SPICE kernels: spice/kernel_geometry.h): given the parsed
// JSON and its file, the geometry, or nothing when the JSON is not of its format.
using GeometryReader =
    std::function<std::optional<GeometryDesc>(const nlohmann::json&, const std::string&)>;

// Registers a format every Geometry file read through LoadGeometryFile / LoadRenderJob may be
// in (render, dataset trajectories, hil scenes alike). The celestim command registers the SPICE
// reader once at start, before any thread reads a file.
void RegisterGeometryReader(GeometryReader reader);

// A Geometry JSON file: a registered format, CORTO's (at `corto_unit_m` metres per unit) or
// celestim's. Throws InputError naming the file and field.
GeometryDesc LoadGeometryFile(const std::string& path, double corto_unit_m = 1.0);

struct RenderJobFiles {
  std::string scene;                // native or CORTO scene JSON
  std::string geometry;             // native or CORTO geometry JSON; empty: no samples (a bench's
                                    // scene, whose poses come from elsewhere)
  std::vector<std::string> bodies;  // native Body JSON, one per body in geometry order
  double corto_unit_m = 1.0;        // metres per Blender unit, for CORTO files
  // A geometry format tried before the registered ones (RegisterGeometryReader).
  GeometryReader geometry_reader;
};

// Reads and validates every file (format detected from the top-level keys), and checks that each
// geometry sample has one pose per body. Throws InputError / ConfigError.
RenderJob LoadRenderJob(const RenderJobFiles& files);

// One input of a job given as a file or as JSON already in memory (the Python module's dicts).
// `source` names it in messages; for JSON, relative paths in it resolve against its folder (none:
// the working directory).
struct JobInput {
  std::string source;
  std::optional<nlohmann::json> json;  // empty: read the file `source`
};
struct RenderJobInputs {
  JobInput scene;
  std::optional<JobInput> geometry;  // none: no samples
  std::vector<JobInput> bodies;      // Body JSON, or a shape file path (IsShapeFile)
  double corto_unit_m = 1.0;
  GeometryReader geometry_reader;
};
// LoadRenderJob for inputs that may be in memory: the same readers, checks and messages.
RenderJob MakeRenderJob(const RenderJobInputs& inputs);
// True for the shape files a body may be given as directly (OBJ, PLY, ICQ; any case).
bool IsShapeFile(const std::string& path);
// A shape file given where a Body JSON is expected (as CORTO takes a body): its mesh at `unit_m`
// metres per unit, named after the file, with the default material (Lambert, albedo 0.1) and
// shading normals chosen by facet size. Throws InputError when the file is missing.
BodyDesc BodyFromShapeFile(const std::string& path, double unit_m);

// Checks the parts of a job built in code (the number of bodies per sample).
void CheckRenderJob(const RenderJob& job);

// The files of a scenario folder, in either layout:
//   celestim: DIR/scene.json, DIR/geometry.json, DIR/body*.json (sorted);
//   CORTO:    DIR/scene/<one>.json, DIR/geometry/<one>.json, DIR/body/<shape files or Body JSON>
//             (sorted; CORTO's input/<scenario>/ folders).
// Throws InputError naming the folder and what is missing or ambiguous.
RenderJobFiles FindScenarioFiles(const std::string& dir, double corto_unit_m = 1.0);

// The mesh of a body in metres: loaded (and scaled) from its file, or generated. Throws
// InputError. `report` receives what mesh cleaning dropped.
std::shared_ptr<const TriangleMesh> BuildBodyMesh(const BodyDesc& body,
                                                  MeshCleanReport* report = nullptr);

}  // namespace celestim
