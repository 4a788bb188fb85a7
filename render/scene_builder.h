// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The one way bodies become a Renderer. Every caller that renders a job's bodies (render, hil,
// dataset, mission reproduce, template validation, model previews) goes through here, so a
// generated body always brings its boulders and craters, and bodies with the same shape share
// one mesh (and so one BVH).

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/model_generator.h"
#include "core/render_job.h"
#include "render/renderer.h"

namespace celestim {

// A body's geometry in its own frame, metres: the surface mesh and, for a generated shape, the
// craters and boulders placed on it (`generated` is null otherwise; `mesh` then points into it).
struct BodyGeometry {
  std::shared_ptr<const TriangleMesh> mesh;
  std::shared_ptr<const GeneratedBody> generated;
};

// The geometry of a generated body, sharing ownership with it.
BodyGeometry GeometryOf(std::shared_ptr<const GeneratedBody> generated);

// Body geometries built once per distinct shape (keyed by the shape's JSON value, so two bodies
// naming the same file or the same model share it). Thread-safe.
class BodyGeometryCache {
 public:
  // Builds (loading, generating, cleaning, with a log line) or returns the geometry of `body`'s
  // shape. Throws InputError for an unreadable shape.
  BodyGeometry Get(const BodyDesc& body);
  // Faces of every distinct mesh built so far.
  std::size_t TotalFaces() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, BodyGeometry> by_shape_;
};

// Adds `body` with `geometry` to `renderer`: its mesh, then a generated body's boulders and
// craters. Returns the body's index.
int AddBody(Renderer& renderer, const BodyGeometry& geometry, const BodyDesc& body);

// A Renderer holding every body of `job` in geometry order (the job is checked first). Meshes
// come from `cache` when given (so several renderers share them), else from a cache of its own.
std::unique_ptr<Renderer> BuildRenderer(const RenderJob& job,
                                        int num_threads,
                                        BodyGeometryCache* cache = nullptr);

}  // namespace celestim
