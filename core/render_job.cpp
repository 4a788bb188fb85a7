// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/render_job.h"

#include <algorithm>

#include <cctype>
#include <cstdio>
#include <filesystem>

#include "core/config_io.h"
#include "core/corto_import.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "core/mesh_io.h"
#include "core/model_generator.h"
#include "core/procedural_body.h"

namespace celestim {
bool IsShapeFile(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension == ".obj" || extension == ".ply" || extension == ".icq" || IsGltfFile(path);
}

BodyDesc BodyFromShapeFile(const std::string& path, double unit_m) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw MissingFileError(path + ": shape file not found");
  BodyDesc body;
  body.name = std::filesystem::path(path).stem().string();
  body.shape.kind = ShapeDesc::Kind::kFile;
  body.shape.file = path;
  body.shape.scale_to_m = unit_m;
  body.shape.auto_smooth_normals = true;  // as a Body file's shape.file (docs/config.md)
  return body;
}

void CheckRenderJob(const RenderJob& job) {
  if (job.bodies.empty()) throw InputError("no body given");
  for (std::size_t i = 0; i < job.geometry.samples.size(); ++i) {
    const std::size_t poses = job.geometry.samples[i].bodies.size();
    if (poses != job.bodies.size()) {
      throw ConfigError(
          job.geometry.source_file,
          "/samples/" + std::to_string(i) + "/bodies",
          std::to_string(poses) + " poses",
          "expected one pose per body (" + std::to_string(job.bodies.size()) + " bodies given)");
    }
  }
}

namespace {

std::vector<GeometryReader>& GeometryReaders() {
  static std::vector<GeometryReader> readers;
  return readers;
}

GeometryDesc GeometryFromJson(const nlohmann::json& json,
                              const std::string& path,
                              double corto_unit_m,
                              const GeometryReader& first) {
  if (first) {
    if (std::optional<GeometryDesc> g = first(json, path)) return std::move(*g);
  }
  for (const GeometryReader& reader : GeometryReaders()) {
    if (std::optional<GeometryDesc> g = reader(json, path)) return std::move(*g);
  }
  return IsCortoGeometry(json) ? ImportCortoGeometry(json, path, corto_unit_m)
                               : ReadGeometry(json, path);
}

}  // namespace

void RegisterGeometryReader(GeometryReader reader) {
  GeometryReaders().push_back(std::move(reader));
}

GeometryDesc LoadGeometryFile(const std::string& path, double corto_unit_m) {
  return GeometryFromJson(ParseJsonFile(path), path, corto_unit_m, {});
}

namespace {

nlohmann::json JsonOf(const JobInput& input) {
  return input.json ? *input.json : ParseJsonFile(input.source);
}

}  // namespace

RenderJob LoadRenderJob(const RenderJobFiles& files) {
  RenderJobInputs inputs;
  inputs.scene.source = files.scene;
  if (!files.geometry.empty()) inputs.geometry = JobInput{files.geometry, std::nullopt};
  for (const std::string& path : files.bodies) inputs.bodies.push_back({path, std::nullopt});
  inputs.corto_unit_m = files.corto_unit_m;
  inputs.geometry_reader = files.geometry_reader;
  return MakeRenderJob(inputs);
}

RenderJob MakeRenderJob(const RenderJobInputs& inputs) {
  RenderJob job;
  const nlohmann::json scene_json = JsonOf(inputs.scene);
  const std::string& scene_source = inputs.scene.source;
  std::vector<int> corto_pass_indices;
  if (IsCortoScene(scene_json)) {
    CortoScene corto = ImportCortoScene(scene_json, scene_source);
    job.scene = std::move(corto.scene);
    job.warnings = std::move(corto.warnings);
    corto_pass_indices = std::move(corto.pass_indices);
  } else {
    job.scene = ReadScene(scene_json, scene_source);
  }
  if (inputs.geometry) {
    job.geometry = GeometryFromJson(JsonOf(*inputs.geometry),
                                    inputs.geometry->source,
                                    inputs.corto_unit_m,
                                    inputs.geometry_reader);
  }
  for (const JobInput& input : inputs.bodies) {
    const std::string& path = input.source;
    if (!input.json && IsShapeFile(path)) {
      // A shape model where a Body JSON is expected, as CORTO takes a body: a body with a default
      // material, said so.
      job.bodies.push_back(BodyFromShapeFile(path, inputs.corto_unit_m));
      char note[160];
      std::snprintf(note,
                    sizeof(note),
                    ": a shape file given as a body: Lambert albedo %g, %g m per mesh unit "
                    "(--corto-unit-m)",
                    job.bodies.back().material.Parameter("albedo"),
                    inputs.corto_unit_m);
      job.warnings.push_back(path + note +
                             "; write a Body JSON to choose the material (docs/config.md)");
      continue;
    }
    job.bodies.push_back(ReadBody(JsonOf(input), path));
  }
  // A CORTO scene's pass indices apply to bodies whose own file does not set one.
  for (std::size_t b = 0; b < job.bodies.size() && b < corto_pass_indices.size(); ++b) {
    if (corto_pass_indices[b] > 0 && !job.bodies[b].pass_index_given) {
      job.bodies[b].pass_index = corto_pass_indices[b];
    }
  }
  CheckRenderJob(job);
  return job;
}

namespace {

// The one *.json file of DIR/<sub>; "" when DIR/<sub> is not a folder.
std::string OnlyJsonIn(const std::filesystem::path& dir, const char* sub) {
  const std::filesystem::path folder = dir / sub;
  if (!std::filesystem::is_directory(folder)) return "";
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      found.push_back(entry.path().string());
    }
  }
  if (found.size() != 1) {
    throw InputError(folder.string() + ": expected one .json file (CORTO scenario layout), found " +
                     std::to_string(found.size()));
  }
  return found.front();
}

}  // namespace

RenderJobFiles FindScenarioFiles(const std::string& dir, double corto_unit_m) {
  namespace fs = std::filesystem;
  const fs::path root(dir);
  if (!fs::is_directory(root)) throw InputError(dir + ": not a folder");
  RenderJobFiles files;
  files.corto_unit_m = corto_unit_m;
  if (fs::exists(root / "scene.json")) {
    files.scene = (root / "scene.json").string();
    files.geometry = (root / "geometry.json").string();
    for (const auto& entry : fs::directory_iterator(root)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with("body") && name.ends_with(".json"))
        files.bodies.push_back(entry.path().string());
    }
    if (files.bodies.empty()) throw InputError(dir + ": no body*.json beside scene.json");
  } else {
    files.scene = OnlyJsonIn(root, "scene");
    files.geometry = OnlyJsonIn(root, "geometry");
    if (files.scene.empty()) {
      throw InputError(dir + ": neither scene.json (celestim layout) nor scene/ (CORTO layout)");
    }
    if (files.geometry.empty()) throw InputError(dir + ": scene/ but no geometry/ folder");
    if (fs::is_directory(root / "body")) {
      for (const auto& entry : fs::directory_iterator(root / "body")) {
        if (!entry.is_regular_file()) continue;
        const std::string path = entry.path().string();
        if (IsShapeFile(path) || entry.path().extension() == ".json") files.bodies.push_back(path);
      }
    }
    if (files.bodies.empty()) {
      throw InputError(dir + ": no shape file or Body JSON in body/ (CORTO layout)");
    }
  }
  std::sort(files.bodies.begin(), files.bodies.end());
  return files;
}

std::shared_ptr<const TriangleMesh> BuildBodyMesh(const BodyDesc& body, MeshCleanReport* report) {
  auto mesh = std::make_shared<TriangleMesh>();
  MeshCleanReport clean;
  switch (body.shape.kind) {
    case ShapeDesc::Kind::kFile: {
      LoadedMesh loaded = LoadMesh(body.shape.file);
      *mesh = std::move(loaded.mesh);
      clean = loaded.report;
      if (body.shape.scale_to_m != 1.0) mesh->Scale(body.shape.scale_to_m);
      break;
    }
    case ShapeDesc::Kind::kProcedural:
      *mesh = MakeProceduralAsteroid(body.shape.procedural);
      break;
    case ShapeDesc::Kind::kSphere:
      *mesh = MakeGeodesicSphere(body.shape.sphere_frequency, body.shape.sphere_radius_m);
      break;
    case ShapeDesc::Kind::kGenerated:  // the surface only; RunRenderJob adds the boulders
      if (!body.shape.model) throw InputError("body '" + body.name + "': no model");
      *mesh = GenerateBody(*body.shape.model).surface;
      break;
  }
  if (report) *report = clean;
  return mesh;
}

}  // namespace celestim
