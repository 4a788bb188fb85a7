// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/scene_builder.h"

#include <spdlog/spdlog.h>

#include "core/config_io.h"
#include "core/errors.h"

namespace celestim {
namespace {

BodyGeometry BuildGeometry(const BodyDesc& body) {
  if (body.shape.kind == ShapeDesc::Kind::kGenerated) {
    if (!body.shape.model) throw InputError("body '" + body.name + "': no model");
    BodyGeometry geometry =
        GeometryOf(std::make_shared<const GeneratedBody>(GenerateBody(*body.shape.model)));
    const ModelReport& r = geometry.generated->report;
    spdlog::info("body '{}': generated, {} craters, {} boulders, volume change {:.3g} %{}",
                 body.name,
                 r.craters_placed,
                 r.boulders_placed,
                 100.0 * r.volume_change,
                 r.volume_restored ? " (restored)" : "");
    return geometry;
  }
  MeshCleanReport report;
  BodyGeometry geometry;
  geometry.mesh = BuildBodyMesh(body, &report);
  if (report.degenerate_faces_dropped > 0) {
    spdlog::warn("{}: dropped {} degenerate triangles", body.name, report.degenerate_faces_dropped);
  }
  if (report.winding_flipped) {
    spdlog::warn("{}: faces wind clockwise seen from outside (negative volume); turned around",
                 body.name);
  }
  for (const std::string& note : report.notes) spdlog::warn("{}: {}", body.name, note);
  spdlog::info("body '{}': {} faces, {} vertices, bounding radius {:.6g} m",
               body.name,
               geometry.mesh->NumFaces(),
               geometry.mesh->NumVertices(),
               geometry.mesh->BoundingRadius());
  return geometry;
}

}  // namespace

BodyGeometry GeometryOf(std::shared_ptr<const GeneratedBody> generated) {
  BodyGeometry geometry;
  geometry.mesh = std::shared_ptr<const TriangleMesh>(generated, &generated->surface);
  geometry.generated = std::move(generated);
  return geometry;
}

BodyGeometry BodyGeometryCache::Get(const BodyDesc& body) {
  const std::string key = BodyToJson(body)["shape"].dump();
  {
    std::lock_guard lock(mutex_);
    if (const auto it = by_shape_.find(key); it != by_shape_.end()) return it->second;
  }
  // Built outside the lock (generation can take seconds); a racing duplicate is discarded.
  BodyGeometry built = BuildGeometry(body);
  std::lock_guard lock(mutex_);
  return by_shape_.emplace(key, std::move(built)).first->second;
}

std::size_t BodyGeometryCache::TotalFaces() const {
  std::lock_guard lock(mutex_);
  std::size_t faces = 0;
  for (const auto& [key, geometry] : by_shape_) faces += geometry.mesh->NumFaces();
  return faces;
}

int AddBody(Renderer& renderer, const BodyGeometry& geometry, const BodyDesc& body) {
  const int id = renderer.AddBody(geometry.mesh, body);
  if (geometry.generated) {
    renderer.AddSurfaceFeatures(id, geometry.generated->boulders, geometry.generated->craters);
  }
  return id;
}

std::unique_ptr<Renderer> BuildRenderer(const RenderJob& job,
                                        int num_threads,
                                        BodyGeometryCache* cache) {
  CheckRenderJob(job);
  BodyGeometryCache own_cache;
  BodyGeometryCache& meshes = cache ? *cache : own_cache;
  auto renderer = std::make_unique<Renderer>(num_threads);
  for (const BodyDesc& body : job.bodies) AddBody(*renderer, meshes.Get(body), body);
  return renderer;
}

}  // namespace celestim
