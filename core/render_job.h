// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A render job: a scene, a geometry with N samples and the bodies, read from native or CORTO
// files and cross-checked, plus the body meshes built from their shape descriptions.

#include <memory>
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

struct RenderJobFiles {
  std::string scene;                // native or CORTO scene JSON
  std::string geometry;             // native or CORTO geometry JSON
  std::vector<std::string> bodies;  // native Body JSON, one per body in geometry order
  double corto_unit_m = 1.0;        // metres per Blender unit, for CORTO files
};

// Reads and validates every file (format detected from the top-level keys), and checks that each
// geometry sample has one pose per body. Throws InputError / ConfigError.
RenderJob LoadRenderJob(const RenderJobFiles& files);
// Checks the parts of a job built in code (the number of bodies per sample).
void CheckRenderJob(const RenderJob& job);

// The mesh of a body in metres: loaded (and scaled) from its file, or generated. Throws
// InputError. `report` receives what mesh cleaning dropped.
std::shared_ptr<const TriangleMesh> BuildBodyMesh(const BodyDesc& body,
                                                  MeshCleanReport* report = nullptr);

}  // namespace celestim
