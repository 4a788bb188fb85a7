// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Embree 3 ray tracer for scenes of rigid bodies lit by the Sun.
//
// Phases (as Embree's build → commit → query): AddBody() builds one BVH per mesh in the body
// frame (bodies sharing a mesh share its BVH: instancing; a generated body's boulders are
// instances of a few rock meshes, AddSurfaceFeatures()); Render() places every body (and
// boulder) as an instance in the CAMERA frame — camera at the origin, camera_from_body formed in
// double from the inertial poses (core/frames.h) — so precision depends only on camera-relative
// distances.
//
// Per pixel: k² stratified samples (RenderSettings), each a primary ray through the camera model,
// direct sunlight (a point Sun or samples over the solar disk) with a shadow ray, and optionally
// diffuse bounces between facets. Every random number depends on (seed, pixel, sample) only, so
// the image does not depend on the number of threads. Bodies smaller than
// min_resolved_diameter_px are not traced: their disk-integrated flux is deposited at their
// sub-pixel position.
//
// Thread safety: Render() parallelises internally over image tiles (TBB) and is const: calls
// from several threads on one Renderer run concurrently, each with a frame context of its own
// (instances placed in the camera frame, label records) from a pool, and give the images each
// gives alone. AddBody() and AddSurfaceFeatures() change the scene and must not overlap any
// other call. Embree handles are owned (render/embree_handles.h), never released by hand.

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/model_features.h"
#include "core/scene_description.h"

namespace celestim {

struct RenderStats {
  std::size_t primary_rays = 0;
  std::size_t shadow_rays = 0;
  std::size_t bounce_rays = 0;
  std::size_t hit_pixels = 0;    // pixels where at least one primary sample hit a body
  std::size_t point_bodies = 0;  // unresolved bodies deposited as point sources
  // Adaptive sampling (RenderSettings::error_target): pixels sampled beyond their centre, and
  // those that reached max_samples_per_pixel above the target.
  std::size_t refined_pixels = 0;
  std::size_t unconverged_pixels = 0;
  // Sub-facet detail: triangles of this frame's amplified surfaces, and the time building them
  // (tessellation, heights and BVH; part of `seconds`).
  std::size_t amplified_triangles = 0;
  double amplify_seconds = 0;
  double seconds = 0;  // wall time of Render()
  std::size_t TotalRays() const { return primary_rays + shadow_rays + bounce_rays; }
};

struct RenderedFrame {
  cv::Mat radiance;  // CV_32FC1, W m⁻² sr⁻¹ (pixel value × pixel solid angle = irradiance)
  RenderStats stats;
  // The L2 label maps the scene asked for (SceneDesc::outputs.labels), by output name: per-body
  // masks are "mask_lit/<body name>" and "mask_silhouette/<body name>"; longitude_latitude gives
  // "longitude" and "latitude". Integer maps are CV_8UC1/CV_16UC1, float maps CV_32FC1/CV_32FC3;
  // float maps are 0 on the background. Labels are evaluated on the ray through each pixel
  // centre, and lit means that ray's surface point sees the Sun's centre.
  std::map<std::string, cv::Mat> labels;
  nlohmann::json l1;  // the per-image L1 record when "l1" is asked, else null
};

class Renderer {
 public:
  // num_threads = 0: every core.
  explicit Renderer(int num_threads = 0);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Adds a body; builds its BVH unless `mesh` was added before. Returns its index, which is its
  // position in GeometrySample::bodies. Throws InputError for an unknown reflectance model.
  int AddBody(std::shared_ptr<const TriangleMesh> mesh,
              const ReflectanceDesc& material,
              int pass_index,
              const std::string& name = "body");
  // Adds a body with its material, pass index, name and albedo map (loaded here). Throws
  // InputError for an unreadable map or a UV map on a mesh without texture coordinates.
  int AddBody(std::shared_ptr<const TriangleMesh> mesh, const BodyDesc& body);
  // Adds a generated body's features to body `body` (an index from AddBody): each boulder
  // becomes an Embree instance of its shared rock mesh (one BVH per rock mesh, none per
  // boulder), placed with the body; craters feed the crater_rim label. Boulder pixels count as
  // the body in every per-body label (instance gives the body's pass index); the
  // boulder_instance label gives Boulder::id and class_hierarchy the boulder's class. Throws
  // InputError for an unknown body or a boulder naming a missing rock mesh.
  void AddSurfaceFeatures(int body,
                          const BoulderField& boulders,
                          const std::vector<Crater>& craters);
  int NumBoulders(int body) const;
  int NumBodies() const;
  // Radius of the sphere of the same volume as body `body`'s mesh, and of the sphere about its
  // origin that holds its surface and boulders.
  double BodyEquivalentRadiusM(int body) const;
  double BodyExtentRadiusM(int body) const;
  // Number of distinct BVHs (meshes shared by several bodies count once).
  int NumMeshes() const;

  // Tiles of 16² pixels whose rays cannot meet any body's bounding sphere are not traced (they
  // stay black and background in every label); on by default. Off traces every pixel: for tests
  // and benchmarks of what skipping saves.
  void SetSkipEmptyTiles(bool skip);
  // Frames with a fixed number of samples per pixel trace sample s of 16 pixels (4 × 4) in one
  // packet of primary rays, and the shadow rays of its hits on one surface in another — the
  // default; false traces each ray on its own. Both give the same image, labels and ray counts
  // (for tests and the floor probe, bench/floor_probe.cpp).
  void SetPacketRays(bool packets);

  // Renders one sample. Throws InputError when the sample has the wrong number of body poses or
  // the camera is inside a body.
  RenderedFrame Render(const SceneDesc& scene, const GeometrySample& sample) const;

  // Whether some body has sub-facet detail (BodyDesc::detail).
  bool HasDetail() const;
  // Builds every body's sub-facet detail once, for the view of `frame_scene`'s camera at
  // `frame_sample`, and makes each Render use it (instead of building its own for its view)
  // until ReleaseHeldDetail. Line-scan frames use it: their rows, each a one-pixel-high view,
  // share one surface built for the whole frame (RenderLineScan). Not to be called while
  // Render runs on another thread. Returns the triangles built and the seconds it took
  // (RenderStats::amplified_triangles, amplify_seconds; the rest zero).
  RenderStats HoldDetail(const SceneDesc& frame_scene, const GeometrySample& frame_sample);
  void ReleaseHeldDetail();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace celestim
