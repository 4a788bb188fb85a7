// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// One Render call: bodies placed in the camera frame, empty tiles culled, camera / shadow /
// bounce rays traced, point sources deposited (render/render_scene.h).

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "core/errors.h"
#include "core/label_catalog.h"
#include "render/radiometry.h"
#include "render/render_scene.h"
#include "render/stars.h"

namespace celestim::render_detail {

RTCRayHit MakeRayHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  RTCRayHit ray_hit{};
  ray_hit.ray.org_x = static_cast<float>(origin.x());
  ray_hit.ray.org_y = static_cast<float>(origin.y());
  ray_hit.ray.org_z = static_cast<float>(origin.z());
  ray_hit.ray.dir_x = static_cast<float>(dir.x());
  ray_hit.ray.dir_y = static_cast<float>(dir.y());
  ray_hit.ray.dir_z = static_cast<float>(dir.z());
  ray_hit.ray.tnear = 0.0f;
  ray_hit.ray.tfar = std::numeric_limits<float>::infinity();
  ray_hit.ray.mask = 0xFFFFFFFFu;
  ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return ray_hit;
}

FrameTracer::FrameTracer(const SceneData& data, FrameContext& context)
    : data_(data),
      context_(context),
      meshes(data.meshes),
      bodies(data.bodies),
      instances(data.instances),
      arena(data.arena),
      top(context.top.get()),
      record_buffer(context.record_buffer) {}

RenderedFrame FrameTracer::Render(const SceneDesc& scene, const GeometrySample& sample) {
  const auto start = std::chrono::steady_clock::now();
  if (sample.bodies.size() != bodies.size()) {
    throw InputError("geometry sample has " + std::to_string(sample.bodies.size()) +
                     " body poses for " + std::to_string(bodies.size()) + " bodies");
  }
  PlaceBodies(scene, sample);

  const CameraModel& camera = scene.camera;
  const RenderSettings& settings = scene.render;
  RenderedFrame frame;
  frame.radiance = cv::Mat::zeros(camera.height(), camera.width(), CV_32FC1);
  const int side = static_cast<int>(std::lround(std::sqrt(settings.samples_per_pixel)));
  const bool centre_only = side == 1 && !settings.gaussian_filter;
  const double footprint_px = settings.gaussian_filter ? 6.0 * settings.filter_sigma_px : 1.0;
  const double inv_two_sigma2 = 0.5 / (settings.filter_sigma_px * settings.filter_sigma_px);
  // How far beyond its pixel a sample may land (the Gaussian footprint is ±footprint/2).
  const double sample_reach_px = settings.gaussian_filter ? 0.5 * footprint_px : 0.0;
  std::atomic<std::size_t> primary{0}, shadow{0}, bounce{0}, hit_pixels{0};
  // Labels reuse the image's rays when those are exactly the pixel-centre rays with a shadow ray
  // to the Sun's centre; otherwise they trace their own (TraceLabelRays).
  const std::set<std::string>& wanted = scene.outputs.labels;
  bool point_sun = true;
  for (const BodyInCamera& p : placed) point_sun &= p.sun_angular_radius == 0;
  const bool adaptive = settings.error_target.has_value();
  const bool reuse_rays =
      !wanted.empty() && centre_only && point_sun && settings.shadows && !adaptive;
  std::vector<PixelRecord>& records = record_buffer;
  if (!wanted.empty()) SizeRecords(static_cast<std::size_t>(camera.width()) * camera.height());

  if (adaptive) {
    RayCounts counts;
    AdaptiveCounts adaptive_counts;
    TraceAdaptive(frame.radiance, counts, adaptive_counts);
    primary += counts.primary;
    shadow += counts.shadow;
    bounce += counts.bounce;
    hit_pixels += adaptive_counts.hit_pixels;
    frame.stats.refined_pixels = adaptive_counts.refined_pixels;
    frame.stats.unconverged_pixels = adaptive_counts.not_converged;
  } else {
    // Packets of 16 pixels' rays, sample by sample (the same rays, hits and image).
    const bool packets = data_.packet_rays;
    const PixelSampling sampling{side, centre_only, footprint_px, inv_two_sigma2};
    if (packets && centre_only) CacheCentreDirections();
    if (cull_tiles) CacheTileCones(sample_reach_px);
    arena.execute([&] {
      ForEachTile([&](std::size_t tile_index, const tbb::blocked_range2d<int>& tile) {
        if (reuse_rays) ResetRecords(tile, camera.width(), records);
        if (!TileMayHit(tile_index, sample_reach_px)) {
          return;
        }
        TileContexts contexts;
        RayCounts counts;
        std::size_t tile_hits = 0;
        if (packets) {
          TracePixelPackets(tile,
                            sampling,
                            frame.radiance,
                            contexts,
                            counts,
                            tile_hits,
                            reuse_rays ? &records : nullptr);
        } else {
          TracePixelsOneByOne(tile,
                              sampling,
                              frame.radiance,
                              contexts,
                              counts,
                              tile_hits,
                              reuse_rays ? &records : nullptr);
        }
        primary += counts.primary;
        shadow += counts.shadow;
        bounce += counts.bounce;
        hit_pixels += tile_hits;
      });
    });
  }

  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (placed[b].resolved) continue;
    DepositPointSource(b, frame.radiance);
    ++frame.stats.point_bodies;
  }
  nlohmann::json stars_record;
  if (scene.stars)
    DepositStars(sample, frame.radiance, wanted.count("l1") ? &stars_record : nullptr);
  // Labels: only the maps asked for, from the pixel-centre rays.
  if (!wanted.empty()) {
    if (!reuse_rays) {
      RayCounts label_counts;
      bool need_lit = wanted.count("l1") > 0;
      for (const std::string& name : wanted) {
        const LabelSpec* spec = FindLabel(name);
        need_lit |= spec && spec->needs_lit;
      }
      TraceLabelRays(need_lit, label_counts, records);
      primary += label_counts.primary;
      shadow += label_counts.shadow;
    }
    ComputeLabelMaps(wanted, records, frame);
    if (wanted.count("l1")) {
      frame.l1 = ComputeL1(sample, frame.radiance, records);
      if (scene.stars) frame.l1["stars"] = std::move(stars_record);
    }
  }
  frame.stats.primary_rays = primary;
  frame.stats.shadow_rays = shadow;
  frame.stats.bounce_rays = bounce;
  frame.stats.hit_pixels = hit_pixels;
  frame.stats.amplified_triangles = amplified_triangles;
  frame.stats.amplify_seconds = amplify_seconds;
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

namespace {

// Distance to the nearest vertex of `mesh` in front of the camera that projects into the image
// (where the body's facets look largest); the bounding-sphere estimate fails for a camera close
// to an elongated body, whose bounding sphere may hold the camera. Without such a vertex (facets
// larger than the view), the nearest vertex in front; without one, 0.
double NearestVisibleVertexM(const TriangleMesh& mesh,
                             const RigidTransform& camera_from_body,
                             const CameraModel& camera) {
  double visible = std::numeric_limits<double>::infinity(), in_front = visible;
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    const Eigen::Vector3d x =
        camera_from_body.rotation * v.cast<double>() + camera_from_body.translation;
    if (!(x.z() > 0)) continue;
    const double range = x.norm();
    in_front = std::min(in_front, range);
    if (!(range < visible)) continue;
    const std::optional<Eigen::Vector2d> px = camera.Project(x);
    if (px && px->x() >= 0 && px->y() >= 0 && px->x() <= camera.width() &&
        px->y() <= camera.height()) {
      visible = range;
    }
  }
  if (std::isfinite(visible)) return visible;
  return std::isfinite(in_front) ? in_front : 0.0;
}

}  // namespace

void FrameTracer::PlaceBodies(const SceneDesc& frame_scene, const GeometrySample& sample) {
  scene = &frame_scene;
  const Eigen::Matrix3d camera_from_inertial =
      sample.camera.orientation.toRotationMatrix().transpose();
  placed.assign(bodies.size(), BodyInCamera{});
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    BodyInCamera& p = placed[b];
    const MeshEntry& mesh = meshes[bodies[b].mesh_index];
    p.camera_from_body = CameraFromBody(sample.camera, sample.bodies[b]);
    const double sun_distance_m =
        sample.sun.position_m ? (*sample.sun.position_m - sample.bodies[b].position_m).norm()
                              : frame_scene.sun.distance_au.value_or(1.0) * kAstronomicalUnit_m;
    // A body at (or inside) the Sun has no direction to it and no finite solar disk.
    if (!(sun_distance_m > kSolarRadius_m)) {
      char distance[64];
      std::snprintf(distance, sizeof(distance), "%.6g m", sun_distance_m);
      throw InputError("body '" + bodies[b].name + "' is " + distance +
                       " from the Sun's centre, inside the Sun (radius 6.957e8 m): check the "
                       "Sun position and its unit");
    }
    p.sun_dir = camera_from_inertial * sample.sun.DirectionFrom(sample.bodies[b].position_m);
    const double sun_distance_au = sun_distance_m / kAstronomicalUnit_m;
    p.irradiance_W_m2 = frame_scene.sun.irradiance_W_m2.value_or(
        frame_scene.SolarConstant_W_m2() / (sun_distance_au * sun_distance_au));
    p.sun_angular_radius = frame_scene.sun.extended_disk ? SolarAngularRadius(sun_distance_m) : 0.0;
    const double range_m = p.camera_from_body.translation.norm();
    p.offset_scale_m = range_m + mesh.bounding_radius_m;
    p.resolved = ProjectedDiameterPx(frame_scene.camera, range_m, mesh.bounding_radius_m) >=
                 frame_scene.render.min_resolved_diameter_px;
    if (p.resolved && range_m <= mesh.bounding_radius_m) CheckCameraOutside(b);
    p.smooth_normals = bodies[b].smooth_normals;
    p.extent_radius_m = bodies[b].extent_radius_m;
    if (bodies[b].auto_smooth_normals && p.resolved) {
      const CameraModel& camera = frame_scene.camera;
      const double nearest_m = NearestVisibleVertexM(*mesh.mesh, p.camera_from_body, camera);
      const double facet_px =
          bodies[b].mean_facet_m * std::sqrt(camera.fx() * camera.fy()) / nearest_m;
      p.smooth_normals = facet_px > bodies[b].smooth_above_facet_px;
    }
    AmplifyBody(b, p);
    SetInstance(b, p);
    SetBoulderInstances(b, p);
  }
  arena.execute([&] { rtcCommitScene(top); });
  data_.Check("rtcCommitScene (instances)");
  cull_tiles = data_.skip_empty_tiles && ResolvedBodyCones(body_cones);
}

// Whether the rays of pixels [col0, col1) × [row0, row1), with samples reaching `reach_px`
// beyond the pixel, may meet a body.
bool FrameTracer::TileMayHit(std::size_t tile_index, double reach_px) const {
  if (!cull_tiles) return true;
  const auto cones = context_.tile_cones.find(reach_px);
  if (cones == context_.tile_cones.end() || tile_index >= cones->second.size())
    throw std::logic_error("TileMayHit: the tile cones were not cached for this reach");
  return ConeMayHit(cones->second[tile_index], body_cones);
}

void FrameTracer::CacheTileCones(double reach_px) {
  const CameraModel& camera = scene->camera;
  if (!context_.tile_cones_camera || !(*context_.tile_cones_camera == camera)) {
    context_.tile_cones.clear();
    context_.tile_cones_camera = camera;
  }
  if (context_.tile_cones.count(reach_px)) return;
  const int tiles_x = (camera.width() + kTilePx - 1) / kTilePx;
  const int tiles_y = (camera.height() + kTilePx - 1) / kTilePx;
  std::vector<DirectionCone>& cones = context_.tile_cones[reach_px];
  cones.assign(static_cast<std::size_t>(tiles_x) * tiles_y, DirectionCone{});
  arena.execute([&] {
    ForEachTile([&](std::size_t t, const tbb::blocked_range2d<int>& tile) {
      cones[t] = RectCone(camera,
                          tile.cols().begin() - reach_px,
                          tile.rows().begin() - reach_px,
                          tile.cols().end() + reach_px,
                          tile.rows().end() + reach_px);
    });
  });
}

// Most pixels of a far body's image see only sky; a tile whose rays cannot meet any body's
// bounding sphere is left black without tracing a ray (its label records stay background).
// The directions of the rays that can hit each resolved body: the cone around its centre
// whose half-angle is asin(R / d). Empty when some body's sphere holds the camera (every
// direction may then hit), which ResolvedBodyCones reports by returning false.
bool FrameTracer::ResolvedBodyCones(std::vector<DirectionCone>& cones) const {
  cones.clear();
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (!placed[b].resolved) continue;
    const Eigen::Vector3d& centre = placed[b].camera_from_body.translation;
    const double range_m = centre.norm();
    // The BVH holds float32 vertices placed by a float32 transform: 1e-5 of the radius and
    // 1e-6 of the range cover their rounding with a wide margin.
    const double radius_m = placed[b].extent_radius_m * (1.0 + 1e-5) + 1e-6 * range_m;
    if (range_m <= radius_m) return false;
    cones.push_back({centre / range_m, std::asin(radius_m / range_m)});
  }
  return true;
}

// Whether a ray through the pixel rectangle [x0, x1] × [y0, y1] can meet a body of `cones`.
// The rectangle's directions lie within the largest angle, from the direction of its centre,
// of its boundary (the camera map is continuous and one-to-one), sampled every pixel; two
// pixels' angle more covers the boundary between samples.
DirectionCone FrameTracer::RectCone(
    const CameraModel& camera, double x0, double y0, double x1, double y1) {
  const Eigen::Vector2d centre(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  const Eigen::Vector3d axis = camera.Unproject(centre);
  double half_angle = 2.0 * AngleBetween(axis, camera.Unproject(centre + Eigen::Vector2d(1, 0)));
  const int steps_x = std::max(1, static_cast<int>(std::ceil(x1 - x0)));
  const int steps_y = std::max(1, static_cast<int>(std::ceil(y1 - y0)));
  double boundary_angle = 0;
  for (int i = 0; i <= steps_x; ++i) {
    const double x = x0 + (x1 - x0) * i / steps_x;
    boundary_angle = std::max({boundary_angle,
                               AngleBetween(axis, camera.Unproject({x, y0})),
                               AngleBetween(axis, camera.Unproject({x, y1}))});
  }
  for (int j = 1; j < steps_y; ++j) {
    const double y = y0 + (y1 - y0) * j / steps_y;
    boundary_angle = std::max({boundary_angle,
                               AngleBetween(axis, camera.Unproject({x0, y})),
                               AngleBetween(axis, camera.Unproject({x1, y}))});
  }
  half_angle += boundary_angle;
  return {axis, half_angle};
}

bool FrameTracer::ConeMayHit(const DirectionCone& rect, const std::vector<DirectionCone>& cones) {
  for (const DirectionCone& cone : cones) {
    // Written so that a NaN (a direction the lens model cannot give) keeps the tile.
    if (!(AngleBetween(rect.axis, cone.axis) > rect.half_angle + cone.half_angle)) return true;
  }
  return false;
}

double FrameTracer::AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

double FrameTracer::ProjectedDiameterPx(const CameraModel& camera,
                                        double range_m,
                                        double radius_m) {
  if (range_m <= radius_m) return std::numeric_limits<double>::infinity();
  const double f_px = std::max(camera.fx(), camera.fy());
  return 2.0 * f_px * radius_m / std::sqrt(range_m * range_m - radius_m * radius_m);
}

void FrameTracer::SetInstance(std::size_t b, const BodyInCamera& p) {
  RTCGeometry instance = context_.instances[bodies[b].instance_id].get();
  if (!p.resolved) {
    rtcDisableGeometry(instance);
    return;
  }
  rtcEnableGeometry(instance);
  const MeshEntry& surface = SurfaceOf(b);
  rtcSetGeometryInstancedScene(instance, surface.scene.get());
  // camera_from_body ∘ (translation by the surface's origin), formed in double.
  SetTransform(instance,
               p.camera_from_body.rotation,
               p.camera_from_body.translation + p.camera_from_body.rotation * surface.origin_m);
}

const MeshEntry& FrameTracer::SurfaceOf(std::size_t b) const {
  const std::shared_ptr<const MeshEntry>& amplified = context_.amplified[b];
  return amplified ? *amplified : meshes[bodies[b].mesh_index];
}

const MeshEntry& FrameTracer::InstanceMesh(const SurfaceHit& hit) const {
  const InstanceRef& ref = instances[hit.instance];
  return ref.boulder < 0 ? SurfaceOf(hit.body) : meshes[ref.mesh_index];
}

// The field of view in the body frame: the planes through the camera and each pair of adjacent
// image corners, widened by how far the image edge between them bulges outside (distortion)
// plus four pixels.
DetailView FrameTracer::DetailViewOf(const CameraModel& camera,
                                     const RigidTransform& body_from_camera) {
  DetailView view;
  view.camera_in_body = body_from_camera.translation;
  view.pixel_angle_rad = 1.0 / std::max(camera.fx(), camera.fy());
  const double w = camera.width(), h = camera.height();
  const Eigen::Vector2d corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  const Eigen::Vector3d inside = camera.Unproject({0.5 * w, 0.5 * h});
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& from = corners[i];
    const Eigen::Vector2d& to = corners[(i + 1) % 4];
    Eigen::Vector3d normal = camera.Unproject(from).cross(camera.Unproject(to)).normalized();
    if (normal.dot(inside) < 0) normal = -normal;
    double margin = 4.0 * view.pixel_angle_rad;
    for (int k = 1; k < 32; ++k) {
      const Eigen::Vector3d d = camera.Unproject(from + (k / 32.0) * (to - from));
      margin = std::max(margin, -normal.dot(d) + 4.0 * view.pixel_angle_rad);
    }
    view.side_normals.push_back(body_from_camera.rotation * normal);
    view.side_margins.push_back(margin);
  }
  return view;
}

void FrameTracer::AmplifyBody(std::size_t b, BodyInCamera& p) {
  std::shared_ptr<const MeshEntry>& amplified = context_.amplified[b];
  amplified.reset();
  context_.amplified_features[b].reset();
  const BodyEntry& body = bodies[b];
  if (!body.detail || !p.resolved) return;
  if (data_.holding_detail) {
    // A line-scan frame's rows share the surface built once for the frame's view.
    amplified = data_.held_detail[b];
    if (!amplified) return;
    context_.amplified_features[b] = data_.held_detail_features[b];
    p.extent_radius_m = std::max(p.extent_radius_m, amplified->bounding_radius_m);
    p.smooth_normals = true;
    return;
  }
  const CameraModel& camera = scene->camera;
  const MeshEntry& model = meshes[body.mesh_index];
  const RigidTransform body_from_camera = p.camera_from_body.Inverse();
  const DetailView view = DetailViewOf(camera, body_from_camera);
  // Nothing to add when even the nearest point of the body resolves no scale finer than a facet.
  const double nearest_m = std::max(
      p.camera_from_body.translation.norm() - model.bounding_radius_m - body.detail->MaxAbsHeight(),
      0.0);
  if (2.0 * body.detail->desc().spacing_px * view.pixel_angle_rad * nearest_m >= body.mean_facet_m)
    return;
  const auto start = std::chrono::steady_clock::now();
  AmplifiedSurface surface =
      AmplifySurface(*model.mesh, model.vertex_normals, body.detail_edges, *body.detail, view);
  if (!surface.refined && surface.bounding_radius_m <= model.bounding_radius_m) {
    // Nothing was subdivided; displaced corners still change the shape, so keep it unless the
    // heights were all zero (then the model's own BVH is exact).
    bool moved = false;
    for (std::size_t v = 0; v < model.mesh->NumVertices() && !moved; ++v) {
      moved = (surface.mesh->vertices_m[v].cast<double>() + surface.origin_m -
               model.mesh->vertices_m[v].cast<double>())
                  .squaredNorm() > 0;
    }
    if (!moved) return;
  }
  MeshEntry entry{surface.mesh,
                  EmbreeScene(BuildTriangleScene(data_, *surface.mesh, RTC_BUILD_QUALITY_MEDIUM)),
                  surface.bounding_radius_m,
                  model.equivalent_radius_m,
                  std::move(surface.vertex_normals),
                  surface.origin_m,
                  {}};
  p.extent_radius_m = std::max(p.extent_radius_m, surface.bounding_radius_m);
  p.smooth_normals = true;  // the amplified facets are a pixel or two: shade them smoothly
  amplified = std::make_shared<const MeshEntry>(std::move(entry));
  context_.amplified_features[b] =
      std::make_shared<const std::vector<DetailFeature>>(std::move(surface.vertex_features));
  amplified_triangles += amplified->mesh->NumFaces();
  amplify_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void FrameTracer::SetTransform(RTCGeometry instance,
                               const Eigen::Matrix3d& rotation,
                               const Eigen::Vector3d& translation) {
  float xfm[12];  // column-major 3×4: three rotation columns, then the translation
  for (int col = 0; col < 3; ++col) {
    for (int row = 0; row < 3; ++row) xfm[3 * col + row] = static_cast<float>(rotation(row, col));
  }
  for (int row = 0; row < 3; ++row) xfm[9 + row] = static_cast<float>(translation[row]);
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(instance);
}

// Each boulder: camera_from_body ∘ (position, diameter · orientation), formed in double.
void FrameTracer::SetBoulderInstances(std::size_t b, const BodyInCamera& p) {
  const BodyEntry& body = bodies[b];
  for (std::size_t k = 0; k < body.boulders.size(); ++k) {
    RTCGeometry instance = context_.instances[body.boulder_instance_ids[k]].get();
    if (!p.resolved) {
      rtcDisableGeometry(instance);
      continue;
    }
    rtcEnableGeometry(instance);
    const Boulder& boulder = body.boulders[k];
    SetTransform(
        instance,
        p.camera_from_body.rotation * (boulder.diameter_m * boulder.orientation.toRotationMatrix()),
        p.camera_from_body * boulder.position_m);
  }
}

// Rotation from an instance's mesh frame to the body frame (identity for a surface).
Eigen::Matrix3d FrameTracer::BodyFromMeshRotation(const SurfaceHit& hit) const {
  const InstanceRef& ref = instances[hit.instance];
  if (ref.boulder < 0) return Eigen::Matrix3d::Identity();
  return bodies[hit.body]
      .boulders[static_cast<std::size_t>(ref.boulder)]
      .orientation.toRotationMatrix();
}

const TriangleMesh& FrameTracer::HitMesh(const SurfaceHit& hit) const {
  return *InstanceMesh(hit).mesh;
}

// Geometric and shading normals of a hit in the camera frame.
void FrameTracer::SetHitNormals(SurfaceHit& hit) const {
  const Eigen::Matrix3d& camera_from_body = placed[hit.body].camera_from_body.rotation;
  const Eigen::Matrix3d camera_from_mesh = instances[hit.instance].boulder < 0
                                               ? camera_from_body
                                               : camera_from_body * BodyFromMeshRotation(hit);
  hit.geometric_normal = camera_from_mesh * FaceNormal(InstanceMesh(hit), hit.face);
  hit.normal = placed[hit.body].smooth_normals
                   ? Eigen::Vector3d((camera_from_mesh * ShadingNormalInMesh(hit)).normalized())
                   : hit.geometric_normal;
}

// The camera is inside a closed body when rays from it leave through the inside of the
// surface; three directions vote so that a ray grazing an edge cannot decide alone.
void FrameTracer::CheckCameraOutside(std::size_t b) {
  const MeshEntry& mesh = meshes[bodies[b].mesh_index];
  const RigidTransform body_from_camera = placed[b].camera_from_body.Inverse();
  const Eigen::Vector3d origin = body_from_camera.translation;
  int inside_votes = 0;
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(0.267, 0.535, 0.802),
                                     Eigen::Vector3d(-0.707, 0.1, -0.7),
                                     Eigen::Vector3d(0.3, -0.9, 0.316)}) {
    const Eigen::Vector3d d = dir.normalized();
    RTCRayHit ray_hit = MakeRayHit(origin, d);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(mesh.scene.get(), &context, &ray_hit);
    if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    inside_votes += FaceNormalInMesh(*mesh.mesh, ray_hit.hit.primID).dot(d) > 0;
  }
  if (inside_votes >= 2) {
    char where[160];
    std::snprintf(where,
                  sizeof(where),
                  " (%.6g m from its centre; the body reaches %.6g m from it)",
                  origin.norm(),
                  mesh.bounding_radius_m);
    // A camera far inside a large body is most often a unit mix-up (kilometres or Blender units
    // read as metres, or the other way round).
    const bool looks_like_units = origin.norm() < 0.1 * mesh.bounding_radius_m;
    throw InputError("camera is inside body '" + bodies[b].name + "'" + where +
                     (looks_like_units
                          ? ": are the positions and the shape in the same unit? (the shape's "
                            "scale_to_m, or --corto-unit-m for CORTO files)"
                          : ""));
  }
}

Eigen::Vector3d FaceNormalInMesh(const TriangleMesh& mesh, unsigned face_index) {
  const Eigen::Vector3i& face = mesh.faces[face_index];
  const Eigen::Vector3d v0 = mesh.vertices_m[face[0]].cast<double>();
  return (mesh.vertices_m[face[1]].cast<double>() - v0)
      .cross(mesh.vertices_m[face[2]].cast<double>() - v0)
      .normalized();
}

Eigen::Vector3d FrameTracer::FaceNormal(const MeshEntry& mesh, unsigned face_index) {
  if (!mesh.face_normals.empty()) return mesh.face_normals[face_index];
  return FaceNormalInMesh(*mesh.mesh, face_index);
}

std::vector<Eigen::Vector3d> FaceNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> normals(mesh.faces.size());
  for (std::size_t f = 0; f < normals.size(); ++f) {
    normals[f] = FaceNormalInMesh(mesh, static_cast<unsigned>(f));
  }
  return normals;
}

void FrameTracer::CompleteHit(unsigned instance,
                              unsigned face,
                              float u,
                              float v,
                              float tfar,
                              const Eigen::Vector3d& origin,
                              const Eigen::Vector3d& dir,
                              SurfaceHit& hit) const {
  hit.instance = instance;
  hit.body = static_cast<unsigned>(instances[hit.instance].body);
  hit.face = face;
  hit.bu = u;
  hit.bv = v;
  // Normals from the mesh, in double, rotated to the camera frame.
  SetHitNormals(hit);
  hit.t = static_cast<double>(tfar);
  hit.point = origin + hit.t * dir;
}

bool FrameTracer::Intersect(const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& dir,
                            RTCIntersectContext& context,
                            SurfaceHit& hit) const {
  RTCRayHit ray_hit = MakeRayHit(origin, dir);
  rtcIntersect1(top, &context, &ray_hit);
  if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  CompleteHit(ray_hit.hit.instID[0],
              ray_hit.hit.primID,
              ray_hit.hit.u,
              ray_hit.hit.v,
              ray_hit.ray.tfar,
              origin,
              dir,
              hit);
  return true;
}

bool FrameTracer::Occluded(const Eigen::Vector3d& origin,
                           const Eigen::Vector3d& dir,
                           RTCIntersectContext& context) const {
  RTCRayHit ray_hit = MakeRayHit(origin, dir);
  rtcOccluded1(top, &context, &ray_hit.ray);
  return ray_hit.ray.tfar < 0;  // Embree sets tfar = −inf when occluded
}

// The albedo map's factor on I/F at a hit (1 without a map).
double FrameTracer::TextureFactor(const SurfaceHit& hit) const {
  const BodyEntry& body = bodies[hit.body];
  const double detail = DetailAlbedoFactor(hit);
  if (!body.texture) return detail;
  return detail * MapFactor(hit);
}

// Sub-facet albedo variation at a hit on an amplified surface (1 elsewhere).
double FrameTracer::DetailAlbedoFactor(const SurfaceHit& hit) const {
  const BodyEntry& body = bodies[hit.body];
  if (!body.detail || !body.detail->VariesAlbedo() || !context_.amplified[hit.body] ||
      instances[hit.instance].boulder >= 0) {
    return 1.0;
  }
  const Eigen::Vector3i& f = context_.amplified[hit.body]->mesh->faces[hit.face];
  const double w0 = 1.0 - hit.bu - hit.bv;
  const int corner = w0 >= hit.bu && w0 >= hit.bv ? f[0] : (hit.bu >= hit.bv ? f[1] : f[2]);
  const DetailFeature& feature =
      (*context_.amplified_features[hit.body])[static_cast<std::size_t>(corner)];
  const double footprint_m = hit.point.norm() / std::max(scene->camera.fx(), scene->camera.fy());
  return body.detail->AlbedoFactor(PointInBody(hit), footprint_m, &feature);
}

// The albedo map's factor at a hit.
double FrameTracer::MapFactor(const SurfaceHit& hit) const {
  const BodyEntry& body = bodies[hit.body];
  const TriangleMesh& mesh = HitMesh(hit);
  const double w0 = 1.0 - hit.bu - hit.bv;
  double texel = 0;
  if (body.texture_desc.mapping == TextureDesc::Mapping::kUv) {
    // Boulders have no texture coordinates: they take the map's mean.
    if (instances[hit.instance].boulder >= 0) return body.mean_texture_factor;
    const Eigen::Vector3i& c = mesh.face_texcoords[hit.face];
    const Eigen::Vector2d uv = w0 * mesh.texcoords[c[0]].cast<double>() +
                               hit.bu * mesh.texcoords[c[1]].cast<double>() +
                               hit.bv * mesh.texcoords[c[2]].cast<double>();
    texel = body.texture->SampleUv(uv.x(), uv.y());
  } else {
    const Eigen::Vector3d point_in_body = PointInBody(hit);
    texel =
        body.texture->SampleEquirectangular(point_in_body, body.texture_desc.longitude_from_zero);
  }
  return body.texture_desc.scale * texel;
}

// Where bounce rays leave a surface (camera frame).
Eigen::Vector3d FrameTracer::OffsetOrigin(const SurfaceHit& hit) const {
  const double offset_m = kRelativeRayOffset * (placed[hit.body].offset_scale_m + hit.point.norm());
  return hit.point + offset_m * hit.geometric_normal;
}

namespace {

// An intersect context that skips one instance: a ray leaving a boulder may not meet that boulder
// in the body frame, where its float placement is coarser than in its own frame.
struct SkipInstanceContext {
  RTCIntersectContext base;
  unsigned skipped_instance = RTC_INVALID_GEOMETRY_ID;
};

void SkipInstanceFilter(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const SkipInstanceContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != 0 &&
        RTCHitN_instID(args->hit, args->N, i, 0) == context->skipped_instance) {
      args->valid[i] = 0;
    }
  }
}

bool OccludedIn(RTCScene scene,
                const Eigen::Vector3d& origin,
                const Eigen::Vector3d& dir,
                RTCIntersectContext& context) {
  RTCRayHit ray_hit = MakeRayHit(origin, dir);
  rtcOccluded1(scene, &context, &ray_hit.ray);
  return ray_hit.ray.tfar < 0;
}

// Float rounding moves a point of coordinates up to `extent_m` by at most half a float step per
// coordinate; four steps along the normal clear the face it lies on.
double RaiseOffFaceM(double extent_m) {
  const float extent = static_cast<float>(extent_m);
  return 4.0 * static_cast<double>(std::nextafter(extent, std::numeric_limits<float>::infinity()) -
                                   extent);
}

// Whether the ray from `origin` along unit `dir` meets the sphere (centre, radius) ahead of it.
bool RayMeetsSphere(const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& dir,
                    const Eigen::Vector3d& centre,
                    double radius_m) {
  const Eigen::Vector3d to_centre = centre - origin;
  const double along = to_centre.dot(dir);
  const double r2 = radius_m * radius_m;
  if (along < 0) return to_centre.squaredNorm() < r2;
  return (to_centre - along * dir).squaredNorm() < r2;
}

}  // namespace

bool FrameTracer::OccludedInBody(std::size_t b,
                                 const Eigen::Vector3d& point_in_body,
                                 const Eigen::Vector3d& dir_in_body,
                                 const Eigen::Vector3d& normal_in_body,
                                 double raise_m,
                                 int skipped_boulder,
                                 std::optional<bool> surface_occluded) const {
  RTCIntersectContext plain;
  rtcInitIntersectContext(&plain);
  if (surface_occluded) {
    if (*surface_occluded) return true;
  } else {
    const MeshEntry& surface = SurfaceOf(b);
    if (OccludedIn(surface.scene.get(),
                   point_in_body - surface.origin_m + raise_m * normal_in_body,
                   dir_in_body,
                   plain)) {
      return true;
    }
  }
  const RTCScene boulders = context_.boulder_scenes[b].get();
  if (boulders == nullptr) return false;
  // From the exact point: the boulders are other geometry than the face the point lies on.
  SkipInstanceContext skip;
  rtcInitIntersectContext(&skip.base);
  skip.base.filter = SkipInstanceFilter;
  if (skipped_boulder >= 0) skip.skipped_instance = static_cast<unsigned>(skipped_boulder);
  return OccludedIn(boulders, point_in_body, dir_in_body, skip.base);
}

FrameTracer::ShadowRay FrameTracer::SurfaceShadowRay(const SurfaceHit& hit,
                                                     const Eigen::Vector3d& sun) const {
  const std::size_t b = hit.body;
  const Eigen::Matrix3d body_from_camera = placed[b].camera_from_body.rotation.transpose();
  const Eigen::Vector3d point = PointInBody(hit);
  const MeshEntry& surface = SurfaceOf(b);
  const double raise_m =
      RaiseOffFaceM(context_.amplified[b] ? 2.0 * (point - surface.origin_m).norm() + 1e-6
                                          : surface.bounding_radius_m);
  return {surface.scene.get(),
          point - surface.origin_m + raise_m * (body_from_camera * hit.geometric_normal),
          body_from_camera * sun};
}

bool FrameTracer::SunHidden(const SurfaceHit& hit,
                            const Eigen::Vector3d& sun,
                            std::optional<bool> surface_occluded) const {
  const std::size_t b = hit.body;
  const InstanceRef& ref = instances[hit.instance];
  // A surface hit whose surface test is done: with no boulders and no other body, that is all.
  if (surface_occluded && ref.boulder < 0) {
    if (*surface_occluded) return true;
    if (context_.boulder_scenes[b].get() == nullptr && bodies.size() < 2) return false;
  }
  const BodyEntry& body = bodies[b];
  const RigidTransform& camera_from_body = placed[b].camera_from_body;
  const Eigen::Matrix3d body_from_camera = camera_from_body.rotation.transpose();
  const Eigen::Vector3d point = PointInBody(hit);
  const Eigen::Vector3d sun_in_body = body_from_camera * sun;
  const Eigen::Vector3d normal_in_body = body_from_camera * hit.geometric_normal;
  if (ref.boulder >= 0) {
    // Its own boulder, in the rock mesh's frame (coordinates of order 1).
    const Boulder& boulder = body.boulders[static_cast<std::size_t>(ref.boulder)];
    const Eigen::Matrix3d mesh_from_body = boulder.orientation.conjugate().toRotationMatrix();
    const MeshEntry& rock = meshes[ref.mesh_index];
    const Eigen::Vector3d origin =
        mesh_from_body * (point - boulder.position_m) / boulder.diameter_m +
        RaiseOffFaceM(rock.bounding_radius_m) * (mesh_from_body * normal_in_body);
    RTCIntersectContext plain;
    rtcInitIntersectContext(&plain);
    if (OccludedIn(rock.scene.get(), origin, mesh_from_body * sun_in_body, plain)) return true;
  }
  // Float steps of the surface's coordinates near the point: an amplified surface's are relative
  // to its origin near the camera.
  const MeshEntry& surface = SurfaceOf(b);
  const double raise_m =
      RaiseOffFaceM(context_.amplified[b] ? 2.0 * (point - surface.origin_m).norm() + 1e-6
                                          : surface.bounding_radius_m);
  if (OccludedInBody(b, point, sun_in_body, normal_in_body, raise_m, ref.boulder, surface_occluded))
    return true;
  if (bodies.size() < 2) return false;
  // Other bodies, each in its own frame, where the ray meets its extent sphere.
  const Eigen::Vector3d point_in_camera = camera_from_body * point;
  for (std::size_t c = 0; c < bodies.size(); ++c) {
    if (c == b) continue;
    const BodyInCamera& other = placed[c];
    const Eigen::Vector3d& centre = other.camera_from_body.translation;
    if (!other.resolved) {  // not ray traced: the sphere of its volume
      const double radius_m = meshes[bodies[c].mesh_index].equivalent_radius_m;
      if (RayMeetsSphere(point_in_camera, sun, centre, radius_m)) return true;
      continue;
    }
    if (!RayMeetsSphere(point_in_camera, sun, centre, other.extent_radius_m)) continue;
    const Eigen::Matrix3d c_from_camera = other.camera_from_body.rotation.transpose();
    const Eigen::Vector3d origin = c_from_camera * (point_in_camera - centre);
    if (OccludedInBody(c, origin, c_from_camera * sun, Eigen::Vector3d::Zero(), 0.0, -1)) {
      return true;
    }
  }
  return false;
}

// Vertex normals interpolated at the hit (bodies with smooth_normals), in the mesh's frame.
Eigen::Vector3d FrameTracer::ShadingNormalInMesh(const SurfaceHit& hit) const {
  const MeshEntry& mesh = InstanceMesh(hit);
  const Eigen::Vector3i& f = mesh.mesh->faces[hit.face];
  const double w0 = 1.0 - hit.bu - hit.bv;
  return (w0 * mesh.vertex_normals[f[0]].cast<double>() +
          hit.bu * mesh.vertex_normals[f[1]].cast<double>() +
          hit.bv * mesh.vertex_normals[f[2]].cast<double>())
      .normalized();
}

// The hit point in the body frame, from the barycentric coordinates (exact, double).
Eigen::Vector3d FrameTracer::PointInBody(const SurfaceHit& hit) const {
  const TriangleMesh& mesh = HitMesh(hit);
  const Eigen::Vector3i& f = mesh.faces[hit.face];
  const double w0 = 1.0 - hit.bu - hit.bv;
  const Eigen::Vector3d point = w0 * mesh.vertices_m[f[0]].cast<double>() +
                                hit.bu * mesh.vertices_m[f[1]].cast<double>() +
                                hit.bv * mesh.vertices_m[f[2]].cast<double>();
  const InstanceRef& ref = instances[hit.instance];
  if (ref.boulder < 0) return point + SurfaceOf(hit.body).origin_m;
  const Boulder& boulder = bodies[hit.body].boulders[static_cast<std::size_t>(ref.boulder)];
  return boulder.position_m + boulder.diameter_m * (boulder.orientation * point);
}

// Radiance scattered by `hit` towards unit `to_viewer` under direct sunlight.
// `depth` numbers the path vertex (0: the camera ray's hit), so each gets its own strata.
double FrameTracer::DirectRadiance(const SurfaceHit& hit,
                                   const Eigen::Vector3d& to_viewer,
                                   const SampleIndex& index,
                                   int depth,
                                   SampleStream& stream,
                                   RayCounts& counts,
                                   bool* sun_visible,
                                   std::optional<bool> surface_occluded) const {
  const BodyInCamera& p = placed[hit.body];
  Eigen::Vector3d sun = p.sun_dir;
  if (p.sun_angular_radius > 0) {
    const Eigen::Vector2d u = StratifiedPair(index.sample, index.side, 2 * depth + 1, stream);
    sun = UniformCone(p.sun_dir, p.sun_angular_radius, u.x(), u.y());
  }
  const double mu0 = hit.normal.dot(sun);
  const double mu = hit.normal.dot(to_viewer);
  if (mu0 <= 0 || mu <= 0) return 0.0;  // unlit, or seen from inside the surface
  if (scene->render.shadows) {
    ++counts.shadow;
    if (SunHidden(hit, sun, surface_occluded)) return 0.0;
  }
  if (sun_visible) *sun_visible = true;
  const double radiance_factor =
      bodies[hit.body].model->RadianceFactor(mu0, mu, sun.dot(to_viewer)) * TextureFactor(hit);
  return radiance_factor / std::numbers::pi * p.irradiance_W_m2;
}

// Radiance along one camera ray (direct light plus `bounces` diffuse inter-reflections).
double FrameTracer::TraceCameraRay(const Eigen::Vector3d& dir,
                                   const SampleIndex& index,
                                   SampleStream& stream,
                                   RTCIntersectContext& primary_context,
                                   RTCIntersectContext& context,
                                   RayCounts& counts,
                                   bool& hit_any,
                                   PixelRecord* record) const {
  ++counts.primary;
  SurfaceHit hit;
  if (!Intersect(Eigen::Vector3d::Zero(), dir, primary_context, hit)) return 0.0;
  hit_any = true;
  return ShadeCameraHit(hit, dir, index, stream, context, counts, record, std::nullopt);
}

double FrameTracer::ShadeCameraHit(SurfaceHit hit,
                                   const Eigen::Vector3d& dir,
                                   const SampleIndex& index,
                                   SampleStream& stream,
                                   RTCIntersectContext& context,
                                   RayCounts& counts,
                                   PixelRecord* record,
                                   std::optional<bool> surface_occluded) const {
  Eigen::Vector3d to_viewer = -dir;
  bool* sun_visible = nullptr;
  if (record) {  // the labels reuse this ray (one centre sample, point Sun, shadows on)
    record->body = static_cast<int>(hit.body);
    record->instance = hit.instance;
    record->face = hit.face;
    record->bu = static_cast<float>(hit.bu);
    record->bv = static_cast<float>(hit.bv);
    record->t = static_cast<float>(hit.t);
    sun_visible = &record->lit;
  }
  double radiance =
      DirectRadiance(hit, to_viewer, index, 0, stream, counts, sun_visible, surface_occluded);
  double throughput = 1.0;
  for (int bounce = 0; bounce < scene->render.bounces; ++bounce) {
    // Cosine-weighted incoming direction: the estimator weight is BRDF·cos/pdf = (I/F)/μᵢ.
    Eigen::Vector3d t1, t2;
    OrthonormalBasis(hit.normal, t1, t2);
    const Eigen::Vector2d u = StratifiedPair(index.sample, index.side, 2 * bounce + 2, stream);
    const Eigen::Vector3d local = CosineHemisphere(u.x(), u.y());
    const Eigen::Vector3d incoming = local.x() * t1 + local.y() * t2 + local.z() * hit.normal;
    const double mu_i = local.z();
    const double mu_v = hit.normal.dot(to_viewer);
    if (mu_i <= 1e-9 || mu_v <= 0) break;
    throughput *= bodies[hit.body].model->RadianceFactor(mu_i, mu_v, incoming.dot(to_viewer)) *
                  TextureFactor(hit) / mu_i;
    if (!(throughput > 0)) break;
    ++counts.bounce;
    SurfaceHit next;
    if (!Intersect(OffsetOrigin(hit), incoming, context, next)) break;
    to_viewer = -incoming;
    hit = next;
    radiance += throughput * DirectRadiance(hit, to_viewer, index, bounce + 1, stream, counts);
  }
  return radiance;
}

void FrameTracer::CacheCentreDirections() {
  const CameraModel& camera = scene->camera;
  if (context_.directions_camera && *context_.directions_camera == camera) return;
  const int width = camera.width();
  context_.centre_directions.resize(static_cast<std::size_t>(width) * camera.height());
  arena.execute([&] {
    tbb::parallel_for(0, camera.height(), [&](int row) {
      for (int col = 0; col < width; ++col) {
        context_.centre_directions[static_cast<std::size_t>(row) * width + col] =
            camera.Unproject({col + 0.5, row + 0.5});
      }
    });
  });
  context_.directions_camera = camera;
}

namespace {

constexpr int kPacketSide = 4;  // 4 × 4 pixels: Embree's 16-wide packets

// A packet lane as MakeRayHit sets a single ray.
void SetPacketRay(RTCRay16& rays,
                  int k,
                  const Eigen::Vector3d& origin,
                  const Eigen::Vector3d& dir) {
  rays.org_x[k] = static_cast<float>(origin.x());
  rays.org_y[k] = static_cast<float>(origin.y());
  rays.org_z[k] = static_cast<float>(origin.z());
  rays.dir_x[k] = static_cast<float>(dir.x());
  rays.dir_y[k] = static_cast<float>(dir.y());
  rays.dir_z[k] = static_cast<float>(dir.z());
  rays.tnear[k] = 0.0f;
  rays.tfar[k] = std::numeric_limits<float>::infinity();
  rays.time[k] = 0.0f;
  rays.mask[k] = 0xFFFFFFFFu;
  rays.id[k] = 0;
  rays.flags[k] = 0;
}

}  // namespace

// The shadow test against the hit bodies' surfaces of the lanes in `candidate` that face the
// (point) Sun and the camera, in one packet where they share one surface scene; a lane without
// an answer (extended Sun, other surface) is left to SunHidden.
void FrameTracer::SurfaceShadowPacket(const SurfaceHit (&hits)[16],
                                      const bool (&candidate)[16],
                                      const Eigen::Vector3d (&dirs)[16],
                                      std::optional<bool> (&surface_occluded)[16]) const {
  alignas(64) int lit[16] = {};
  RTCRay16 shadow;
  RTCScene shadow_scene = nullptr;
  for (int k = 0; k < 16; ++k) {
    if (!candidate[k]) continue;  // Embree reads only the lanes marked in `lit`
    const BodyInCamera& p = placed[hits[k].body];
    if (p.sun_angular_radius > 0) continue;  // its Sun direction is sampled per ray
    if (hits[k].normal.dot(p.sun_dir) <= 0 || hits[k].normal.dot(-dirs[k]) <= 0) continue;
    const ShadowRay ray = SurfaceShadowRay(hits[k], p.sun_dir);
    if (shadow_scene != nullptr && ray.scene != shadow_scene) return;  // two surfaces: per ray
    shadow_scene = ray.scene;
    SetPacketRay(shadow, k, ray.origin, ray.dir);
    lit[k] = -1;
  }
  if (shadow_scene == nullptr) return;
  RTCIntersectContext plain;
  rtcInitIntersectContext(&plain);
  rtcOccluded16(lit, shadow_scene, &plain, &shadow);
  for (int k = 0; k < 16; ++k) {
    if (lit[k]) surface_occluded[k] = shadow.tfar[k] < 0;
  }
}

void FrameTracer::TraceCameraPacket(CameraRayLane* lanes,
                                    int count,
                                    TileContexts& contexts,
                                    RayCounts& counts) const {
  alignas(64) int valid[16];
  RTCRayHit16 primary;
  Eigen::Vector3d dirs[16];
  for (int k = 0; k < 16; ++k) {
    valid[k] = k < count ? -1 : 0;
    dirs[k] = k < count ? lanes[k].dir : Eigen::Vector3d::UnitZ();
    SetPacketRay(primary.ray, k, Eigen::Vector3d::Zero(), dirs[k]);
    primary.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    primary.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, top, &contexts.primary, &primary);
  SurfaceHit hits[16];
  bool hit[16] = {};
  int num_hits = 0;
  for (int k = 0; k < count; ++k) {
    ++counts.primary;
    lanes[k].value = 0;
    lanes[k].hit = primary.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    if (!lanes[k].hit) continue;
    hit[k] = true;
    ++num_hits;
    CompleteHit(primary.hit.instID[0][k],
                primary.hit.primID[k],
                primary.hit.u[k],
                primary.hit.v[k],
                primary.ray.tfar[k],
                Eigen::Vector3d::Zero(),
                dirs[k],
                hits[k]);
  }
  if (num_hits == 0) return;
  std::optional<bool> surface_occluded[16];
  if (scene->render.shadows) SurfaceShadowPacket(hits, hit, dirs, surface_occluded);
  for (int k = 0; k < count; ++k) {
    if (!hit[k]) continue;
    std::optional<SampleStream> own;
    if (lanes[k].stream == nullptr)
      own.emplace(scene->render.seed, lanes[k].pixel_index, lanes[k].index.sample);
    lanes[k].value = ShadeCameraHit(hits[k],
                                    dirs[k],
                                    lanes[k].index,
                                    lanes[k].stream ? *lanes[k].stream : *own,
                                    contexts.secondary,
                                    counts,
                                    lanes[k].record,
                                    surface_occluded[k]);
  }
}

void FrameTracer::StratifiedSample(int col,
                                   int row,
                                   int s,
                                   const PixelSampling& sampling,
                                   SampleStream& stream,
                                   Eigen::Vector3d& dir,
                                   double& weight) const {
  const int side = sampling.side;
  // Stratum (s mod k, s div k), jittered.
  const double ox = ((s % side) + stream.Next()) / side;
  const double oy = ((s / side) + stream.Next()) / side;
  const double dx = (ox - 0.5) * sampling.footprint_px;
  const double dy = (oy - 0.5) * sampling.footprint_px;
  weight = scene->render.gaussian_filter ? std::exp(-(dx * dx + dy * dy) * sampling.inv_two_sigma2)
                                         : 1.0;
  dir = scene->camera.Unproject({col + 0.5 + dx, row + 0.5 + dy});
}

void FrameTracer::TracePixelsOneByOne(const tbb::blocked_range2d<int>& tile,
                                      const PixelSampling& sampling,
                                      cv::Mat& radiance,
                                      TileContexts& contexts,
                                      RayCounts& counts,
                                      std::size_t& tile_hits,
                                      std::vector<PixelRecord>* records) const {
  const CameraModel& camera = scene->camera;
  const RenderSettings& settings = scene->render;
  const int side = sampling.side;
  for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
    float* out = radiance.ptr<float>(row);
    for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
      const std::uint64_t pixel_index = static_cast<std::uint64_t>(row) * camera.width() + col;
      double sum = 0, weight_sum = 0;
      bool hit_any = false;
      for (int s = 0; s < side * side; ++s) {
        SampleStream stream(settings.seed, pixel_index, s);
        Eigen::Vector3d dir;
        double weight = 1.0;
        if (sampling.centre_only) {
          dir = camera.Unproject({col + 0.5, row + 0.5});
        } else {
          StratifiedSample(col, row, s, sampling, stream, dir, weight);
        }
        sum += weight * TraceCameraRay(dir,
                                       SampleIndex{s, side},
                                       stream,
                                       contexts.primary,
                                       contexts.secondary,
                                       counts,
                                       hit_any,
                                       records ? &(*records)[pixel_index] : nullptr);
        weight_sum += weight;
      }
      out[col] = static_cast<float>(sum / weight_sum);
      tile_hits += hit_any;
    }
  }
}

void FrameTracer::TracePixelPackets(const tbb::blocked_range2d<int>& tile,
                                    const PixelSampling& sampling,
                                    cv::Mat& radiance,
                                    TileContexts& contexts,
                                    RayCounts& counts,
                                    std::size_t& tile_hits,
                                    std::vector<PixelRecord>* records) const {
  const CameraModel& camera = scene->camera;
  const int width = camera.width();
  const RenderSettings& settings = scene->render;
  const int side = sampling.side;
  for (int block_row = tile.rows().begin(); block_row < tile.rows().end();
       block_row += kPacketSide) {
    for (int block_col = tile.cols().begin(); block_col < tile.cols().end();
         block_col += kPacketSide) {
      // The block's pixels inside the tile, as packet lanes.
      int cols[16], rows[16], count = 0;
      for (int k = 0; k < 16; ++k) {
        const int col = block_col + k % kPacketSide, row = block_row + k / kPacketSide;
        if (col >= tile.cols().end() || row >= tile.rows().end()) continue;
        cols[count] = col;
        rows[count] = row;
        ++count;
      }
      double sum[16] = {}, weight_sum[16] = {};
      bool hit_any[16] = {};
      // Sample s of every pixel of the block, in the order (and with the streams) of the
      // single-ray loop in Render, so that each pixel sums the same values in the same order.
      for (int s = 0; s < side * side; ++s) {
        CameraRayLane lanes[16];
        std::optional<SampleStream> streams[16];
        double weights[16];
        for (int k = 0; k < count; ++k) {
          const std::size_t pixel_index = static_cast<std::size_t>(rows[k]) * width + cols[k];
          weights[k] = 1.0;
          lanes[k].pixel_index = pixel_index;
          lanes[k].stream = nullptr;  // a centre ray's stream is made if it hits
          if (sampling.centre_only) {
            lanes[k].dir = CentreDirection(cols[k], rows[k]);
          } else {
            lanes[k].stream = &streams[k].emplace(settings.seed, pixel_index, s);
            StratifiedSample(
                cols[k], rows[k], s, sampling, *lanes[k].stream, lanes[k].dir, weights[k]);
          }
          lanes[k].index = SampleIndex{s, side};
          lanes[k].record = records ? &(*records)[pixel_index] : nullptr;
        }
        TraceCameraPacket(lanes, count, contexts, counts);
        for (int k = 0; k < count; ++k) {
          sum[k] += weights[k] * lanes[k].value;
          weight_sum[k] += weights[k];
          hit_any[k] |= lanes[k].hit;
        }
      }
      for (int k = 0; k < count; ++k) {
        radiance.ptr<float>(rows[k])[cols[k]] = static_cast<float>(sum[k] / weight_sum[k]);
        tile_hits += hit_any[k];
      }
    }
  }
}

// Unresolved bodies are not in the ray-traced scene: as casters of shadows they are spheres of
// their volume-equivalent radius.
bool FrameTracer::ShadowedByAPointBody(std::size_t b,
                                       const Eigen::Vector3d& origin,
                                       const Eigen::Vector3d& sun) const {
  for (std::size_t c = 0; c < bodies.size(); ++c) {
    if (c == b || placed[c].resolved) continue;
    const Eigen::Vector3d to_centre = placed[c].camera_from_body.translation - origin;
    const double along = to_centre.dot(sun);
    if (along <= 0) continue;  // behind the origin, away from the Sun
    const double radius_m = meshes[bodies[c].mesh_index].equivalent_radius_m;
    if ((to_centre - along * sun).squaredNorm() < radius_m * radius_m) return true;
  }
  return false;
}

// The body as the sphere of its volume, integrated over its cross-section towards the Sun: 256
// points of a Vogel spiral (equal areas), each the sphere point above it. A point's share of the
// flux towards the camera is (I/F)(μ₀, μ, g) · μ / μ₀ (its projected area is the same for every
// point) times the albedo map there; it counts where the camera sees it (μ > 0) and where a shadow
// ray, started beyond the body's bounding sphere so that the body itself is behind it, reaches the
// Sun. The ratio to the same sum over a uniform, unshadowed sphere scales the exact
// disk-integrated intensity (SphereIntensityTable): so an eclipse dims the point as the shadow
// crosses the disk, and a map that is darker on the side in view dims it as the resolved body
// would, where a binary centre test or the map's global mean would jump at
// min_resolved_diameter_px.
double FrameTracer::PointSourceFactor(std::size_t b) const {
  const BodyInCamera& p = placed[b];
  const BodyEntry& body = bodies[b];
  const MeshEntry& mesh = meshes[body.mesh_index];
  const bool mapped =
      body.texture && body.texture_desc.mapping == TextureDesc::Mapping::kEquirectangular;
  if (bodies.size() < 2 && !mapped) return body.mean_texture_factor;
  const Eigen::Vector3d& sun = p.sun_dir;
  const Eigen::Vector3d& centre = p.camera_from_body.translation;
  const Eigen::Vector3d to_camera = -centre.normalized();
  const double cos_phase = sun.dot(to_camera);
  const Eigen::Vector3d u = sun.unitOrthogonal(), v = sun.cross(u);
  const Eigen::Matrix3d body_from_camera = p.camera_from_body.rotation.transpose();
  const double shadow_start_m = 1.01 * mesh.bounding_radius_m;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  constexpr int kSamples = 256;
  const double golden_rad = std::numbers::pi * (3.0 - std::sqrt(5.0));
  double uniform = 0, seen = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double r = std::sqrt((i + 0.5) / kSamples);  // in units of the radius
    const double a = golden_rad * i;
    const Eigen::Vector3d across = r * (std::cos(a) * u + std::sin(a) * v);
    const Eigen::Vector3d normal = across + std::sqrt(1.0 - r * r) * sun;
    const double mu0 = normal.dot(sun), mu = normal.dot(to_camera);
    if (mu <= 0) continue;
    const double weight = body.model->RadianceFactor(mu0, mu, cos_phase) * mu / mu0;
    uniform += weight;
    const Eigen::Vector3d origin =
        centre + mesh.equivalent_radius_m * across + shadow_start_m * sun;
    if (bodies.size() > 1 &&
        (Occluded(origin, sun, context) || ShadowedByAPointBody(b, origin, sun))) {
      continue;
    }
    const double texture =
        mapped ? body.texture_desc.scale *
                     body.texture->SampleEquirectangular(body_from_camera * normal,
                                                         body.texture_desc.longitude_from_zero)
               : body.mean_texture_factor;
    seen += weight * texture;
  }
  return uniform > 0 ? seen / uniform : 0.0;
}

// Deposits an unresolved body's flux at its projected centre, split bilinearly over the four
// nearest pixel centres; a resolved body in front of it hides it.
void FrameTracer::DepositPointSource(std::size_t b, cv::Mat& radiance) {
  const BodyInCamera& p = placed[b];
  const CameraModel& camera = scene->camera;
  const Eigen::Vector3d centre = p.camera_from_body.translation;
  const auto pixel = camera.Project(centre);
  if (!pixel) return;
  const double range_m = centre.norm();
  const Eigen::Vector3d to_camera = -centre / range_m;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  SurfaceHit blocker;
  if (Intersect(Eigen::Vector3d::Zero(), centre / range_m, context, blocker) &&
      blocker.point.norm() < range_m) {
    return;
  }
  const double factor = PointSourceFactor(b);
  if (factor <= 0) return;  // in another body's shadow: eclipsed
  const BodyEntry& body = bodies[b];
  BodyEntry::LazySphereIntensity& intensity = *body.sphere_intensity;
  std::call_once(intensity.once,
                 [&] { intensity.table = std::make_unique<SphereIntensityTable>(*body.model); });
  const double phase_rad = std::acos(std::clamp(p.sun_dir.dot(to_camera), -1.0, 1.0));
  const double radius_m = meshes[body.mesh_index].equivalent_radius_m;
  // Irradiance at the aperture: E · R² · I(g) / d², with I the intensity of a unit sphere, times
  // the share of it that the albedo map and other bodies' shadows leave (PointSourceFactor).
  const double irradiance_at_camera = p.irradiance_W_m2 * radius_m * radius_m *
                                      (*intensity.table)(phase_rad)*factor / (range_m * range_m);
  const double x = pixel->x() - 0.5, y = pixel->y() - 0.5;  // pixel-centre coordinates
  const int col0 = static_cast<int>(std::floor(x)), row0 = static_cast<int>(std::floor(y));
  const double fx = x - col0, fy = y - row0;
  for (int dr = 0; dr <= 1; ++dr) {
    for (int dc = 0; dc <= 1; ++dc) {
      const int row = row0 + dr, col = col0 + dc;
      if (row < 0 || col < 0 || row >= radiance.rows || col >= radiance.cols) continue;
      const double weight = (dc ? fx : 1 - fx) * (dr ? fy : 1 - fy);
      const double solid_angle = PixelSolidAngle(camera, {col + 0.5, row + 0.5});
      radiance.at<float>(row, col) +=
          static_cast<float>(weight * irradiance_at_camera / solid_angle);
    }
  }
}

void FrameTracer::DepositStars(const GeometrySample& sample,
                               cv::Mat& radiance,
                               nlohmann::json* l1) {
  const StarsDesc& desc = *scene->stars;
  const std::shared_ptr<const StarCatalog> catalog =
      StarCatalog::Shared({desc.catalog_directory, desc.magnitude_limit});
  const auto occluded = [&](const Eigen::Vector3d& direction_in_camera) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    SurfaceHit blocker;
    return Intersect(Eigen::Vector3d::Zero(), direction_in_camera.normalized(), context, blocker);
  };
  const StarField field = StarsInField(*catalog, *scene, sample, occluded);
  // With an optical PSF the deposit is a point (split bilinearly) that the PSF then spreads.
  const double sigma_px = scene->optics.HasPsf() ? 0.0 : desc.psf_sigma_px;
  for (const StarImage& star : field.stars) {
    if (!star.occluded)
      DepositStar(scene->camera, star.pixel, star.irradiance_W_m2, sigma_px, radiance);
  }
  for (const std::string& warning : field.warnings) WarnOnce(warning);
  if (l1) *l1 = StarsRecord(field, *scene);
}

}  // namespace celestim::render_detail
