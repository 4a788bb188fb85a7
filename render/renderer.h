// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Embree 3 ray tracer for scenes of rigid bodies lit by a directional Sun.
//
// Phases (as Embree's build → commit → query): AddBody() builds one BVH per mesh (bodies sharing
// a mesh share it) in the body frame; Render() places every body as an instance in the CAMERA
// frame — camera at the origin, camera_from_body formed in double from the inertial poses
// (core/frames.h) — so precision depends only on camera-relative distances. One primary ray per
// pixel through the pixel centre (core/camera_model.h), a shadow ray to the Sun from each lit
// hit, the body's reflectance model for the radiance.
//
// Thread safety: Render() parallelises internally over image tiles (TBB); calls to AddBody() and
// Render() on one Renderer must not overlap.

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "core/mesh.h"
#include "core/scene_description.h"

namespace celestim {

struct RenderStats {
  std::size_t primary_rays = 0;
  std::size_t shadow_rays = 0;
  std::size_t hit_pixels = 0;  // pixels whose primary ray hit a body
  double seconds = 0;          // wall time of Render()
};

struct RenderedFrame {
  cv::Mat radiance;  // CV_32FC1, W m⁻² sr⁻¹, one value per pixel
  RenderStats stats;
};

class Renderer {
 public:
  // num_threads = 0: every core.
  explicit Renderer(int num_threads = 0);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Adds a body; builds its BVH unless `mesh` was added before. Returns its index, which is its
  // position in GeometrySample::bodies.
  int AddBody(std::shared_ptr<const TriangleMesh> mesh,
              const ReflectanceDesc& material,
              int pass_index);
  int NumBodies() const;

  // Renders one sample. Throws InputError when the sample has the wrong number of body poses.
  RenderedFrame Render(const SceneDesc& scene, const GeometrySample& sample);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace celestim
