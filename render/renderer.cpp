// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/renderer.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "core/frames.h"
#include "core/image_io.h"
#include "core/model_spatial.h"
#include "render/photometry.h"
#include "render/radiometry.h"
#include "render/sampling.h"
#include "render/texture.h"

namespace celestim {
namespace {

// Embree reports errors through a callback; keep the last message so that the failing call can
// be turned into an exception at this boundary.
struct EmbreeErrorSink {
  std::mutex mutex;
  std::string last_message;
};

void OnEmbreeError(void* user, RTCError code, const char* message) {
  auto* sink = static_cast<EmbreeErrorSink*>(user);
  std::lock_guard lock(sink->mutex);
  sink->last_message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                       (message ? message : "(no message)");
}

// Secondary-ray origins are offset along the normal by this fraction of the largest coordinate
// magnitude involved: float32 rounding of the hit point and of the instance transform is about
// 6e-8 of those magnitudes, so 2^-18 ≈ 3.8e-6 clears it with a wide margin.
constexpr double kRelativeRayOffset = 1.0 / (1 << 18);

struct MeshEntry {
  std::shared_ptr<const TriangleMesh> mesh;
  RTCScene scene = nullptr;
  double bounding_radius_m = 0;
  double equivalent_radius_m = 0;               // radius of the sphere of the same volume
  std::vector<Eigen::Vector3f> vertex_normals;  // built when a body shades smoothly
};

// Area-weighted sum of the faces' normals at each vertex, normalised.
std::vector<Eigen::Vector3f> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> sums(mesh.NumVertices(), Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d v0 = mesh.vertices_m[f[0]].cast<double>();
    const Eigen::Vector3d area_normal = (mesh.vertices_m[f[1]].cast<double>() - v0)
                                            .cross(mesh.vertices_m[f[2]].cast<double>() - v0);
    for (int k = 0; k < 3; ++k) sums[f[k]] += area_normal;
  }
  std::vector<Eigen::Vector3f> normals(sums.size());
  for (std::size_t v = 0; v < sums.size(); ++v) {
    normals[v] = sums[v].norm() > 0 ? Eigen::Vector3f(sums[v].normalized().cast<float>())
                                    : Eigen::Vector3f::UnitZ();
  }
  return normals;
}

struct BodyEntry {
  std::string name;
  std::size_t mesh_index = 0;
  std::unique_ptr<ReflectanceModel> model;
  std::unique_ptr<SphereIntensityTable> sphere_intensity;  // built when first needed
  int pass_index = 0;
  RTCGeometry instance = nullptr;
  bool smooth_normals = false;
  std::optional<Texture> texture;  // albedo map, when the body has one
  cv::Mat label_map;               // class_texture label source (CV_32SC1), when given
  bool label_map_longitude_from_zero = true;
  std::vector<int> group_classes;  // class value per mesh group, for the class_group label
  TextureDesc texture_desc;
  double mean_texture_factor = 1.0;  // what a point source uses in place of the map
  // Generated bodies: boulders (one Embree instance each, of a shared rock mesh) and craters.
  std::vector<Boulder> boulders;
  std::vector<RTCGeometry> boulder_instances;
  std::vector<Crater> craters;
  SphereIndex crater_index;  // craters by rim radius, for the crater_rim label
  // Radius about the body origin of a sphere holding its surface and every boulder: camera rays
  // outside the cone it subtends cannot hit the body.
  double extent_radius_m = 0;
};

// What an instance of the top-level scene is: a body's surface (boulder −1) or one boulder.
// Instance ids of the top scene index this table.
struct InstanceRef {
  int body = 0;
  int boulder = -1;
  std::size_t mesh_index = 0;
};

// Rim pixels: within this fraction of the rim radius of the rim crest.
constexpr double kRimHalfWidth = 0.1;

// Per-frame, per-body quantities in the camera frame.
struct BodyInCamera {
  RigidTransform camera_from_body;
  Eigen::Vector3d sun_dir;        // unit vector towards the Sun's centre
  double irradiance_W_m2 = 0;     // solar irradiance at the body
  double sun_angular_radius = 0;  // > 0: sample the solar disk
  double offset_scale_m = 0;      // magnitude used to scale ray offsets
  bool resolved = true;           // ray traced (else a point source)
};

struct SurfaceHit {
  unsigned body = 0;
  unsigned instance = 0;  // top-scene instance id (InstanceRef)
  unsigned face = 0;
  double bu = 0, bv = 0;   // barycentric coordinates of the hit in the face (Embree's u, v)
  double t = 0;            // distance along the (unit) ray, metres
  Eigen::Vector3d point;   // camera frame, metres
  Eigen::Vector3d normal;  // camera frame, unit, outward: the shading normal
  Eigen::Vector3d geometric_normal;  // camera frame, unit, outward: the facet's normal
};

// What the centre ray of a pixel met.
struct PixelRecord {
  int body = -1;  // −1: background
  unsigned instance = 0;
  unsigned face = 0;
  float bu = 0, bv = 0, t = 0;
  bool lit = false;  // the point sees the Sun's centre (μ₀ > 0 and no shadow)
};

// Which sample of a pixel is being traced: sample in [0, side²).
struct SampleIndex {
  int sample = 0;
  int side = 1;
};

// Image tiles of the parallel loops, in pixels a side; also the unit of empty-tile culling.
constexpr int kTilePx = 16;

// Directions within half_angle of the unit axis.
struct DirectionCone {
  Eigen::Vector3d axis;
  double half_angle = 0;
};

struct RayCounts {
  std::size_t primary = 0, shadow = 0, bounce = 0;
};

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

// Volume of a closed mesh by the divergence theorem (≤ 0 for open or inward meshes).
double MeshVolume(const TriangleMesh& mesh) {
  double six_volume = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    six_volume += mesh.vertices_m[f[0]].cast<double>().dot(
        mesh.vertices_m[f[1]].cast<double>().cross(mesh.vertices_m[f[2]].cast<double>()));
  }
  return six_volume / 6.0;
}

// Mean of a map over the surface it covers: area-weighted (cos latitude) for an equirectangular
// map, the plain mean for a UV map. A point-source body uses it in place of the map.
double MeanTexel(const Texture& texture, TextureDesc::Mapping mapping) {
  double sum = 0, weight_sum = 0;
  for (int row = 0; row < texture.height(); ++row) {
    const double latitude = std::numbers::pi * (0.5 - (row + 0.5) / texture.height());
    const double weight =
        mapping == TextureDesc::Mapping::kEquirectangular ? std::cos(latitude) : 1.0;
    for (int col = 0; col < texture.width(); ++col) {
      sum += weight * texture.Bilinear(col + 0.5, row + 0.5, false, false);
      weight_sum += weight;
    }
  }
  return sum / weight_sum;
}

}  // namespace

struct Renderer::Impl {
  EmbreeErrorSink errors;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<MeshEntry> meshes;
  std::vector<BodyEntry> bodies;
  std::vector<InstanceRef> instances;
  tbb::task_arena arena;

  bool skip_empty_tiles = true;

  // Frame state, valid during one Render() call.
  const SceneDesc* scene = nullptr;
  std::vector<BodyInCamera> placed;
  std::vector<DirectionCone> body_cones;
  std::vector<PixelRecord> record_buffer;  // what each pixel's centre ray met (labels)
  bool cull_tiles = false;                 // body_cones bound every body this frame

  explicit Impl(int num_threads)
      : arena(num_threads > 0 ? num_threads : tbb::task_arena::automatic) {
    device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("cannot create Embree device");
    rtcSetDeviceErrorFunction(device, OnEmbreeError, &errors);
    top = rtcNewScene(device);
    Check("rtcNewScene");
  }

  ~Impl() {
    for (BodyEntry& body : bodies) {
      rtcReleaseGeometry(body.instance);
      for (RTCGeometry boulder : body.boulder_instances) rtcReleaseGeometry(boulder);
    }
    if (top) rtcReleaseScene(top);
    for (MeshEntry& mesh : meshes) rtcReleaseScene(mesh.scene);
    if (device) rtcReleaseDevice(device);
  }

  void Check(const char* call) {
    if (rtcGetDeviceError(device) == RTC_ERROR_NONE) return;
    std::lock_guard lock(errors.mutex);
    throw std::runtime_error(std::string(call) + " failed: " + errors.last_message);
  }

  std::size_t MeshIndex(const std::shared_ptr<const TriangleMesh>& mesh) {
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      if (meshes[i].mesh == mesh) return i;
    }
    MeshEntry entry{mesh, BuildMeshScene(*mesh), mesh->BoundingRadius(), 0, {}};
    const double volume = MeshVolume(*mesh);
    entry.equivalent_radius_m =
        volume > 0 ? std::cbrt(3.0 * volume / (4.0 * std::numbers::pi)) : entry.bounding_radius_m;
    meshes.push_back(std::move(entry));
    return meshes.size() - 1;
  }

  RTCScene BuildMeshScene(const TriangleMesh& mesh) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    Check("rtcNewGeometry");
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry,
                                                                 RTC_BUFFER_TYPE_VERTEX,
                                                                 0,
                                                                 RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float),
                                                                 mesh.NumVertices()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry,
                                                                   RTC_BUFFER_TYPE_INDEX,
                                                                   0,
                                                                   RTC_FORMAT_UINT3,
                                                                   3 * sizeof(unsigned),
                                                                   mesh.NumFaces()));
    Check("rtcSetNewGeometryBuffer");
    for (std::size_t v = 0; v < mesh.NumVertices(); ++v) {
      for (int k = 0; k < 3; ++k) vertices[3 * v + k] = mesh.vertices_m[v][k];
    }
    for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
      for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(mesh.faces[f][k]);
    }
    rtcCommitGeometry(geometry);
    RTCScene mesh_scene = rtcNewScene(device);
    // Robust traversal: no shortcuts that trade arithmetic accuracy for speed.
    rtcSetSceneFlags(mesh_scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(mesh_scene, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(mesh_scene, geometry);
    rtcReleaseGeometry(geometry);  // the scene holds its own reference
    arena.execute([&] { rtcCommitScene(mesh_scene); });
    Check("rtcCommitScene (mesh)");
    return mesh_scene;
  }

  // ---- Frame set-up --------------------------------------------------------------------------

  void PlaceBodies(const SceneDesc& frame_scene, const GeometrySample& sample) {
    scene = &frame_scene;
    const Eigen::Matrix3d camera_from_inertial =
        sample.camera.orientation.toRotationMatrix().transpose();
    placed.assign(bodies.size(), BodyInCamera{});
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      BodyInCamera& p = placed[b];
      const MeshEntry& mesh = meshes[bodies[b].mesh_index];
      p.camera_from_body = CameraFromBody(sample.camera, sample.bodies[b]);
      p.sun_dir = camera_from_inertial * sample.sun.DirectionFrom(sample.bodies[b].position_m);
      const double sun_distance_m =
          sample.sun.position_m ? (*sample.sun.position_m - sample.bodies[b].position_m).norm()
                                : frame_scene.sun.distance_au.value_or(1.0) * kAstronomicalUnit_m;
      p.irradiance_W_m2 =
          frame_scene.sun.irradiance_W_m2.value_or(SolarIrradianceAt(sun_distance_m));
      p.sun_angular_radius =
          frame_scene.sun.extended_disk ? SolarAngularRadius(sun_distance_m) : 0.0;
      const double range_m = p.camera_from_body.translation.norm();
      p.offset_scale_m = range_m + mesh.bounding_radius_m;
      p.resolved = ProjectedDiameterPx(frame_scene.camera, range_m, mesh.bounding_radius_m) >=
                   frame_scene.render.min_resolved_diameter_px;
      if (p.resolved && range_m <= mesh.bounding_radius_m) CheckCameraOutside(b);
      SetInstance(b, p);
      SetBoulderInstances(b, p);
    }
    arena.execute([&] { rtcCommitScene(top); });
    Check("rtcCommitScene (instances)");
    cull_tiles = skip_empty_tiles && ResolvedBodyCones(body_cones);
  }

  // Whether the rays of pixels [col0, col1) × [row0, row1), with samples reaching `reach_px`
  // beyond the pixel, may meet a body.
  bool TileMayHit(int col0, int row0, int col1, int row1, double reach_px) const {
    return !cull_tiles || RectMayHit(scene->camera,
                                     body_cones,
                                     col0 - reach_px,
                                     row0 - reach_px,
                                     col1 + reach_px,
                                     row1 + reach_px);
  }

  // ---- Empty tiles ---------------------------------------------------------------------------
  // Most pixels of a far body's image see only sky; a tile whose rays cannot meet any body's
  // bounding sphere is left black without tracing a ray (its label records stay background).

  // The directions of the rays that can hit each resolved body: the cone around its centre
  // whose half-angle is asin(R / d). Empty when some body's sphere holds the camera (every
  // direction may then hit), which ResolvedBodyCones reports by returning false.
  bool ResolvedBodyCones(std::vector<DirectionCone>& cones) const {
    cones.clear();
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (!placed[b].resolved) continue;
      const Eigen::Vector3d& centre = placed[b].camera_from_body.translation;
      const double range_m = centre.norm();
      // The BVH holds float32 vertices placed by a float32 transform: 1e-5 of the radius and
      // 1e-6 of the range cover their rounding with a wide margin.
      const double radius_m = bodies[b].extent_radius_m * (1.0 + 1e-5) + 1e-6 * range_m;
      if (range_m <= radius_m) return false;
      cones.push_back({centre / range_m, std::asin(radius_m / range_m)});
    }
    return true;
  }

  // Whether a ray through the pixel rectangle [x0, x1] × [y0, y1] can meet a body of `cones`.
  // The rectangle's directions lie within the largest angle, from the direction of its centre,
  // of its boundary (the camera map is continuous and one-to-one), sampled every pixel; two
  // pixels' angle more covers the boundary between samples.
  static bool RectMayHit(const CameraModel& camera,
                         const std::vector<DirectionCone>& cones,
                         double x0,
                         double y0,
                         double x1,
                         double y1) {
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
    for (const DirectionCone& cone : cones) {
      // Written so that a NaN (a direction the lens model cannot give) keeps the tile.
      if (!(AngleBetween(axis, cone.axis) > half_angle + cone.half_angle)) return true;
    }
    return false;
  }

  static double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
  }

  static double ProjectedDiameterPx(const CameraModel& camera, double range_m, double radius_m) {
    if (range_m <= radius_m) return std::numeric_limits<double>::infinity();
    const double f_px = std::max(camera.fx(), camera.fy());
    return 2.0 * f_px * radius_m / std::sqrt(range_m * range_m - radius_m * radius_m);
  }

  void SetInstance(std::size_t b, const BodyInCamera& p) {
    RTCGeometry instance = bodies[b].instance;
    if (!p.resolved) {
      rtcDisableGeometry(instance);
      return;
    }
    rtcEnableGeometry(instance);
    SetTransform(instance, p.camera_from_body.rotation, p.camera_from_body.translation);
  }

  static void SetTransform(RTCGeometry instance,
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
  void SetBoulderInstances(std::size_t b, const BodyInCamera& p) {
    const BodyEntry& body = bodies[b];
    for (std::size_t k = 0; k < body.boulders.size(); ++k) {
      RTCGeometry instance = body.boulder_instances[k];
      if (!p.resolved) {
        rtcDisableGeometry(instance);
        continue;
      }
      rtcEnableGeometry(instance);
      const Boulder& boulder = body.boulders[k];
      SetTransform(instance,
                   p.camera_from_body.rotation *
                       (boulder.diameter_m * boulder.orientation.toRotationMatrix()),
                   p.camera_from_body * boulder.position_m);
    }
  }

  // Rotation from an instance's mesh frame to the body frame (identity for a surface).
  Eigen::Matrix3d BodyFromMeshRotation(const SurfaceHit& hit) const {
    const InstanceRef& ref = instances[hit.instance];
    if (ref.boulder < 0) return Eigen::Matrix3d::Identity();
    return bodies[hit.body]
        .boulders[static_cast<std::size_t>(ref.boulder)]
        .orientation.toRotationMatrix();
  }
  const TriangleMesh& HitMesh(const SurfaceHit& hit) const {
    return *meshes[instances[hit.instance].mesh_index].mesh;
  }
  // Geometric and shading normals of a hit in the camera frame.
  void SetHitNormals(SurfaceHit& hit) const {
    const Eigen::Matrix3d camera_from_mesh =
        placed[hit.body].camera_from_body.rotation * BodyFromMeshRotation(hit);
    hit.geometric_normal = camera_from_mesh * FaceNormalInBody(HitMesh(hit), hit.face);
    hit.normal = bodies[hit.body].smooth_normals
                     ? Eigen::Vector3d((camera_from_mesh * ShadingNormalInMesh(hit)).normalized())
                     : hit.geometric_normal;
  }

  // The camera is inside a closed body when rays from it leave through the inside of the
  // surface; three directions vote so that a ray grazing an edge cannot decide alone.
  void CheckCameraOutside(std::size_t b) {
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
      rtcIntersect1(mesh.scene, &context, &ray_hit);
      if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      inside_votes += FaceNormalInBody(*mesh.mesh, ray_hit.hit.primID).dot(d) > 0;
    }
    if (inside_votes >= 2) {
      throw InputError("camera is inside body '" + bodies[b].name + "' (" +
                       std::to_string(origin.norm()) + " m from its centre)");
    }
  }

  static Eigen::Vector3d FaceNormalInBody(const TriangleMesh& mesh, unsigned face_index) {
    const Eigen::Vector3i& face = mesh.faces[face_index];
    const Eigen::Vector3d v0 = mesh.vertices_m[face[0]].cast<double>();
    return (mesh.vertices_m[face[1]].cast<double>() - v0)
        .cross(mesh.vertices_m[face[2]].cast<double>() - v0)
        .normalized();
  }

  // ---- Tracing -------------------------------------------------------------------------------

  bool Intersect(const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& dir,
                 RTCIntersectContext& context,
                 SurfaceHit& hit) const {
    RTCRayHit ray_hit = MakeRayHit(origin, dir);
    rtcIntersect1(top, &context, &ray_hit);
    if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.instance = ray_hit.hit.instID[0];
    hit.body = static_cast<unsigned>(instances[hit.instance].body);
    hit.face = ray_hit.hit.primID;
    hit.bu = ray_hit.hit.u;
    hit.bv = ray_hit.hit.v;
    // Normals from the mesh, in double, rotated to the camera frame.
    SetHitNormals(hit);
    hit.t = static_cast<double>(ray_hit.ray.tfar);
    hit.point = origin + hit.t * dir;
    return true;
  }

  bool Occluded(const Eigen::Vector3d& origin,
                const Eigen::Vector3d& dir,
                RTCIntersectContext& context) const {
    RTCRayHit ray_hit = MakeRayHit(origin, dir);
    rtcOccluded1(top, &context, &ray_hit.ray);
    return ray_hit.ray.tfar < 0;  // Embree sets tfar = −inf when occluded
  }

  // The albedo map's factor on I/F at a hit (1 without a map).
  double TextureFactor(const SurfaceHit& hit) const {
    const BodyEntry& body = bodies[hit.body];
    if (!body.texture) return 1.0;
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

  // The one place where secondary rays leave a surface.
  Eigen::Vector3d OffsetOrigin(const SurfaceHit& hit) const {
    const double offset_m =
        kRelativeRayOffset * (placed[hit.body].offset_scale_m + hit.point.norm());
    return hit.point + offset_m * hit.geometric_normal;
  }

  // Vertex normals interpolated at the hit (bodies with smooth_normals), in the mesh's frame.
  Eigen::Vector3d ShadingNormalInMesh(const SurfaceHit& hit) const {
    const MeshEntry& mesh = meshes[instances[hit.instance].mesh_index];
    const Eigen::Vector3i& f = mesh.mesh->faces[hit.face];
    const double w0 = 1.0 - hit.bu - hit.bv;
    return (w0 * mesh.vertex_normals[f[0]].cast<double>() +
            hit.bu * mesh.vertex_normals[f[1]].cast<double>() +
            hit.bv * mesh.vertex_normals[f[2]].cast<double>())
        .normalized();
  }

  // The hit point in the body frame, from the barycentric coordinates (exact, double).
  Eigen::Vector3d PointInBody(const SurfaceHit& hit) const {
    const TriangleMesh& mesh = HitMesh(hit);
    const Eigen::Vector3i& f = mesh.faces[hit.face];
    const double w0 = 1.0 - hit.bu - hit.bv;
    const Eigen::Vector3d point = w0 * mesh.vertices_m[f[0]].cast<double>() +
                                  hit.bu * mesh.vertices_m[f[1]].cast<double>() +
                                  hit.bv * mesh.vertices_m[f[2]].cast<double>();
    const InstanceRef& ref = instances[hit.instance];
    if (ref.boulder < 0) return point;
    const Boulder& boulder = bodies[hit.body].boulders[static_cast<std::size_t>(ref.boulder)];
    return boulder.position_m + boulder.diameter_m * (boulder.orientation * point);
  }

  // Radiance scattered by `hit` towards unit `to_viewer` under direct sunlight.
  // `depth` numbers the path vertex (0: the camera ray's hit), so each gets its own strata.
  double DirectRadiance(const SurfaceHit& hit,
                        const Eigen::Vector3d& to_viewer,
                        const SampleIndex& index,
                        int depth,
                        SampleStream& stream,
                        RTCIntersectContext& shadow_context,
                        RayCounts& counts,
                        bool* sun_visible = nullptr) const {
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
      if (Occluded(OffsetOrigin(hit), sun, shadow_context)) return 0.0;
    }
    if (sun_visible) *sun_visible = true;
    const double radiance_factor =
        bodies[hit.body].model->RadianceFactor(mu0, mu, sun.dot(to_viewer)) * TextureFactor(hit);
    return radiance_factor / std::numbers::pi * p.irradiance_W_m2;
  }

  // Radiance along one camera ray (direct light plus `bounces` diffuse inter-reflections).
  double TraceCameraRay(const Eigen::Vector3d& dir,
                        const SampleIndex& index,
                        SampleStream& stream,
                        RTCIntersectContext& primary_context,
                        RTCIntersectContext& context,
                        RayCounts& counts,
                        bool& hit_any,
                        PixelRecord* record = nullptr) const {
    ++counts.primary;
    SurfaceHit hit;
    if (!Intersect(Eigen::Vector3d::Zero(), dir, primary_context, hit)) return 0.0;
    hit_any = true;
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
        DirectRadiance(hit, to_viewer, index, 0, stream, context, counts, sun_visible);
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
      radiance +=
          throughput * DirectRadiance(hit, to_viewer, index, bounce + 1, stream, context, counts);
    }
    return radiance;
  }

  // ---- Labels --------------------------------------------------------------------------------

  SurfaceHit HitFromRecord(const PixelRecord& r, const Eigen::Vector3d& dir) const {
    SurfaceHit hit;
    hit.body = static_cast<unsigned>(r.body);
    hit.instance = r.instance;
    hit.face = r.face;
    hit.bu = r.bu;
    hit.bv = r.bv;
    hit.t = r.t;
    hit.point = hit.t * dir;
    SetHitNormals(hit);
    return hit;
  }

  // One centre ray per pixel (and a shadow ray where `need_lit`), in parallel.
  void TraceLabelRays(bool need_lit, RayCounts& counts, std::vector<PixelRecord>& records) {
    const CameraModel& camera = scene->camera;
    std::atomic<std::size_t> primary{0}, shadow{0};
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range2d<int>(0, camera.height(), kTilePx, 0, camera.width(), kTilePx),
          [&](const tbb::blocked_range2d<int>& tile) {
            ResetRecords(tile, camera.width(), records);
            if (!TileMayHit(tile.cols().begin(),
                            tile.rows().begin(),
                            tile.cols().end(),
                            tile.rows().end(),
                            0.0)) {
              return;
            }
            RTCIntersectContext context;
            rtcInitIntersectContext(&context);
            std::size_t local_primary = 0, local_shadow = 0;
            for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
              for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
                const Eigen::Vector3d dir = camera.Unproject({col + 0.5, row + 0.5});
                SurfaceHit hit;
                ++local_primary;
                if (!Intersect(Eigen::Vector3d::Zero(), dir, context, hit)) continue;
                PixelRecord& r = records[static_cast<std::size_t>(row) * camera.width() + col];
                r.body = static_cast<int>(hit.body);
                r.instance = hit.instance;
                r.face = hit.face;
                r.bu = static_cast<float>(hit.bu);
                r.bv = static_cast<float>(hit.bv);
                r.t = static_cast<float>(hit.t);
                if (need_lit && hit.normal.dot(placed[hit.body].sun_dir) > 0) {
                  ++local_shadow;
                  r.lit = !Occluded(OffsetOrigin(hit), placed[hit.body].sun_dir, context);
                }
              }
            }
            primary += local_primary;
            shadow += local_shadow;
          });
    });
    counts.primary += primary;
    counts.shadow += shadow;
  }

  // Sizes the per-pixel record buffer, kept from frame to frame: allocating 28 bytes a pixel
  // anew would page-fault tens of megabytes per frame. Each tile resets its own part.
  void SizeRecords(std::size_t pixels) {
    if (record_buffer.size() != pixels) record_buffer.assign(pixels, PixelRecord{});
  }

  static void ResetRecords(const tbb::blocked_range2d<int>& tile,
                           int width,
                           std::vector<PixelRecord>& records) {
    for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
      const auto first = records.begin() + static_cast<std::ptrdiff_t>(row) * width;
      std::fill(first + tile.cols().begin(), first + tile.cols().end(), PixelRecord{});
    }
  }

  static void Put3(cv::Mat& map, int row, int col, const Eigen::Vector3d& v) {
    map.at<cv::Vec3f>(row, col) =
        cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  }

  void ComputeLabelMaps(const std::set<std::string>& wanted,
                        const std::vector<PixelRecord>& records,
                        RenderedFrame& frame) {
    const CameraModel& camera = scene->camera;
    const int w = camera.width(), h = camera.height();
    auto want = [&](const char* name) { return wanted.count(name) > 0; };
    std::map<std::string, cv::Mat>& out = frame.labels;
    auto make = [&](const std::string& name, int type) -> cv::Mat& {
      return out[name] = cv::Mat::zeros(h, w, type);
    };
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (want("mask_lit")) make("mask_lit/" + bodies[b].name, CV_8UC1);
      if (want("mask_silhouette")) make("mask_silhouette/" + bodies[b].name, CV_8UC1);
    }
    cv::Mat* instance = want("instance") ? &make("instance", CV_16UC1) : nullptr;
    cv::Mat* range = want("depth_range") ? &make("depth_range", CV_32FC1) : nullptr;
    cv::Mat* depth_z = want("depth_z") ? &make("depth_z", CV_32FC1) : nullptr;
    cv::Mat* normal_camera = want("normal_camera") ? &make("normal_camera", CV_32FC3) : nullptr;
    cv::Mat* normal_body = want("normal_body") ? &make("normal_body", CV_32FC3) : nullptr;
    cv::Mat* slope = want("slope") ? &make("slope", CV_32FC1) : nullptr;
    cv::Mat* incidence = want("incidence") ? &make("incidence", CV_32FC1) : nullptr;
    cv::Mat* emission = want("emission") ? &make("emission", CV_32FC1) : nullptr;
    cv::Mat* phase = want("phase") ? &make("phase", CV_32FC1) : nullptr;
    cv::Mat* longitude = want("longitude_latitude") ? &make("longitude", CV_32FC1) : nullptr;
    cv::Mat* latitude = want("longitude_latitude") ? &make("latitude", CV_32FC1) : nullptr;
    cv::Mat* xyz = want("body_xyz") ? &make("body_xyz", CV_32FC3) : nullptr;
    cv::Mat* class_texture = want("class_texture") ? &make("class_texture", CV_16UC1) : nullptr;
    cv::Mat* class_group = want("class_group") ? &make("class_group", CV_16UC1) : nullptr;
    cv::Mat* boulder_instance =
        want("boulder_instance") ? &make("boulder_instance", CV_16UC1) : nullptr;
    cv::Mat* crater_rim = want("crater_rim") ? &make("crater_rim", CV_16UC1) : nullptr;
    cv::Mat* class_hierarchy =
        want("class_hierarchy") ? &make("class_hierarchy", CV_8UC1) : nullptr;
    cv::Mat cos_incidence;  // for the terminator
    if (want("terminator")) cos_incidence = cv::Mat::zeros(h, w, CV_32FC1);
    std::vector<cv::Mat*> lit_masks, silhouette_masks;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      lit_masks.push_back(want("mask_lit") ? &out["mask_lit/" + bodies[b].name] : nullptr);
      silhouette_masks.push_back(want("mask_silhouette") ? &out["mask_silhouette/" + bodies[b].name]
                                                         : nullptr);
    }
    const bool need_geometry = range || depth_z || normal_camera || normal_body || slope ||
                               incidence || emission || phase || longitude || xyz ||
                               class_texture || crater_rim || !cos_incidence.empty();
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
        for (int row = rows.begin(); row < rows.end(); ++row) {
          for (int col = 0; col < w; ++col) {
            const PixelRecord& r = records[static_cast<std::size_t>(row) * w + col];
            if (r.body < 0) continue;
            const BodyEntry& body = bodies[static_cast<std::size_t>(r.body)];
            if (silhouette_masks[r.body]) silhouette_masks[r.body]->at<uint8_t>(row, col) = 255;
            if (lit_masks[r.body] && r.lit) lit_masks[r.body]->at<uint8_t>(row, col) = 255;
            if (instance) instance->at<uint16_t>(row, col) = static_cast<uint16_t>(body.pass_index);
            const int boulder = instances[r.instance].boulder;
            if (boulder_instance && boulder >= 0) {
              boulder_instance->at<uint16_t>(row, col) =
                  static_cast<uint16_t>(body.boulders[static_cast<std::size_t>(boulder)].id);
            }
            if (class_hierarchy) {
              class_hierarchy->at<uint8_t>(row, col) =
                  boulder < 0 ? 1
                              : static_cast<uint8_t>(
                                    body.boulders[static_cast<std::size_t>(boulder)].boulder_class);
            }
            if (class_group && !body.group_classes.empty() && boulder < 0) {
              const TriangleMesh& mesh = *meshes[body.mesh_index].mesh;
              class_group->at<uint16_t>(row, col) =
                  static_cast<uint16_t>(body.group_classes[mesh.face_groups[r.face]]);
            }
            if (!need_geometry) continue;
            const Eigen::Vector3d dir = camera.Unproject({col + 0.5, row + 0.5});
            const SurfaceHit hit = HitFromRecord(r, dir);
            const BodyInCamera& p = placed[hit.body];
            const Eigen::Vector3d point_in_body = PointInBody(hit);
            if (range) range->at<float>(row, col) = r.t;
            // z from the body-frame point, so that it does not inherit the float ray distance.
            if (depth_z)
              depth_z->at<float>(row, col) =
                  static_cast<float>((p.camera_from_body * point_in_body).z());
            if (normal_camera) Put3(*normal_camera, row, col, hit.normal);
            if (normal_body)
              Put3(*normal_body, row, col, p.camera_from_body.rotation.transpose() * hit.normal);
            if (slope) {
              const Eigen::Vector3d n_body =
                  p.camera_from_body.rotation.transpose() * hit.geometric_normal;
              slope->at<float>(row, col) = static_cast<float>(
                  std::acos(std::clamp(n_body.dot(point_in_body.normalized()), -1.0, 1.0)));
            }
            const double mu0 = hit.normal.dot(p.sun_dir);
            if (incidence)
              incidence->at<float>(row, col) =
                  static_cast<float>(std::acos(std::clamp(mu0, -1.0, 1.0)));
            if (emission) {
              emission->at<float>(row, col) =
                  static_cast<float>(std::acos(std::clamp(-hit.normal.dot(dir), -1.0, 1.0)));
            }
            if (phase)
              phase->at<float>(row, col) =
                  static_cast<float>(std::acos(std::clamp(-p.sun_dir.dot(dir), -1.0, 1.0)));
            if (longitude) {
              longitude->at<float>(row, col) =
                  static_cast<float>(std::atan2(point_in_body.y(), point_in_body.x()));
              latitude->at<float>(row, col) = static_cast<float>(
                  std::asin(std::clamp(point_in_body.z() / point_in_body.norm(), -1.0, 1.0)));
            }
            if (xyz) Put3(*xyz, row, col, point_in_body);
            if (class_texture && !body.label_map.empty()) {
              class_texture->at<uint16_t>(row, col) = static_cast<uint16_t>(
                  NearestLabel(body.label_map, point_in_body, body.label_map_longitude_from_zero));
            }
            if (crater_rim && boulder < 0 && !body.craters.empty()) {
              crater_rim->at<uint16_t>(row, col) =
                  static_cast<uint16_t>(RimCrater(body, point_in_body));
            }
            if (!cos_incidence.empty()) cos_incidence.at<float>(row, col) = static_cast<float>(mu0);
          }
        }
      });
    });
    if (!cos_incidence.empty())
      ComputeTerminator(records, cos_incidence, make("terminator", CV_8UC1));
  }

  // The smallest crater whose rim band holds `p` (tangential distance from the centre within
  // kRimHalfWidth of the rim radius), 0 for none.
  static int RimCrater(const BodyEntry& body, const Eigen::Vector3d& p) {
    int id = 0;
    double smallest = std::numeric_limits<double>::infinity();
    body.crater_index.ForEachNear(p, 0.0, [&](int c, const Eigen::Vector3d&, double) {
      const Crater& crater = body.craters[static_cast<std::size_t>(c)];
      const Eigen::Vector3d q = p - crater.centre_m;
      const double along = q.dot(crater.normal);
      const double radius = 0.5 * crater.diameter_m;
      if (std::abs(along) > radius) return;
      const double x = std::sqrt(std::max(0.0, q.squaredNorm() - along * along)) / radius;
      if (std::abs(x - 1.0) <= kRimHalfWidth && crater.diameter_m < smallest) {
        smallest = crater.diameter_m;
        id = crater.id;
      }
    });
    return id;
  }

  // Nearest texel of an equirectangular class map.
  static int NearestLabel(const cv::Mat& map, const Eigen::Vector3d& p, bool longitude_from_zero) {
    double longitude = std::atan2(p.y(), p.x());
    if (longitude_from_zero) {
      if (longitude < 0) longitude += 2.0 * std::numbers::pi;
    } else {
      longitude += std::numbers::pi;
    }
    const double latitude = std::asin(std::clamp(p.z() / p.norm(), -1.0, 1.0));
    int col = static_cast<int>(std::floor(longitude / (2.0 * std::numbers::pi) * map.cols));
    int row = static_cast<int>(
        std::floor((0.5 * std::numbers::pi - latitude) / std::numbers::pi * map.rows));
    col = std::clamp(col, 0, map.cols - 1);
    row = std::clamp(row, 0, map.rows - 1);
    return map.at<int>(row, col);
  }

  // Pixels on a body where the sign of cos(incidence) differs from a 4-neighbour on the same
  // body: the attached-shadow boundary (cast-shadow edges are not terminator).
  static void ComputeTerminator(const std::vector<PixelRecord>& records,
                                const cv::Mat& cos_incidence,
                                cv::Mat& terminator) {
    const int w = cos_incidence.cols, h = cos_incidence.rows;
    for (int row = 0; row < h; ++row) {
      for (int col = 0; col < w; ++col) {
        const PixelRecord& r = records[static_cast<std::size_t>(row) * w + col];
        if (r.body < 0) continue;
        const bool lit_side = cos_incidence.at<float>(row, col) > 0;
        for (const auto& [dr, dc] : {std::pair{0, 1}, {1, 0}, {0, -1}, {-1, 0}}) {
          const int nr = row + dr, nc = col + dc;
          if (nr < 0 || nc < 0 || nr >= h || nc >= w) continue;
          if (records[static_cast<std::size_t>(nr) * w + nc].body != r.body) continue;
          if ((cos_incidence.at<float>(nr, nc) > 0) != lit_side) {
            terminator.at<uint8_t>(row, col) = 255;
            break;
          }
        }
      }
    }
  }

  static nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
  static nlohmann::json Quat(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
  static nlohmann::json Angle(double rad) {
    return {{"rad", rad}, {"deg", rad * 180.0 / std::numbers::pi}};
  }

  nlohmann::json CameraJson(const Pose& camera_pose) const {
    const CameraModel& c = scene->camera;
    const BrownConrady& d = c.distortion();
    return {
        {"position_m", Vec(camera_pose.position_m)},
        {"orientation", Quat(camera_pose.orientation)},
        {"intrinsics",
         {{"width_px", c.width()},
          {"height_px", c.height()},
          {"fx_px", c.fx()},
          {"fy_px", c.fy()},
          {"cx_px", c.cx()},
          {"cy_px", c.cy()},
          {"distortion", {{"k1", d.k1}, {"k2", d.k2}, {"k3", d.k3}, {"p1", d.p1}, {"p2", d.p2}}},
          {"pixel_centre", "pixel (col, row) is centred at (col + 0.5, row + 0.5)"},
          {"K_opencv",
           {{c.fx(), 0.0, c.cx() - 0.5}, {0.0, c.fy(), c.cy() - 0.5}, {0.0, 0.0, 1.0}}}}}};
  }

  // Per-body L1 record; `records` gives the bounding boxes and pixel counts.
  nlohmann::json BodyL1(std::size_t b,
                        const Pose& body_pose,
                        const std::vector<PixelRecord>& records) {
    const BodyInCamera& p = placed[b];
    const CameraModel& camera = scene->camera;
    const Eigen::Vector3d t = p.camera_from_body.translation;
    const double range_m = t.norm();
    const Eigen::Vector3d to_camera = -t / range_m;
    nlohmann::json body = {
        {"name", bodies[b].name},
        {"pass_index", bodies[b].pass_index},
        {"position_m", Vec(body_pose.position_m)},
        {"orientation", Quat(body_pose.orientation)},
        {"position_in_camera_m", Vec(t)},
        {"orientation_camera_from_body", Quat(Eigen::Quaterniond(p.camera_from_body.rotation))},
        {"camera_position_in_body_m", Vec(p.camera_from_body.Inverse().translation)},
        {"range_m", range_m},
        {"sun_direction_camera", Vec(p.sun_dir)},
        {"sun_direction_body", Vec(p.camera_from_body.rotation.transpose() * p.sun_dir)},
        {"solar_irradiance_W_m2", p.irradiance_W_m2},
        {"phase_angle", Angle(std::acos(std::clamp(p.sun_dir.dot(to_camera), -1.0, 1.0)))},
        {"resolved", p.resolved}};
    // Centre of figure: the projection of the centre of mass (the body frame's origin).
    const auto cof = camera.Project(t);
    if (cof) {
      const bool in_image = cof->x() >= 0 && cof->y() >= 0 && cof->x() <= camera.width() &&
                            cof->y() <= camera.height();
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      SurfaceHit first;
      bool occluded = false;
      if (Intersect(Eigen::Vector3d::Zero(), t / range_m, context, first)) {
        occluded = first.body != b && first.t < range_m;
      }
      body["centre_of_figure_px"] = {cof->x(), cof->y()};
      body["centre_of_figure_visible"] = in_image && !occluded;
      body["centre_of_figure_in_image"] = in_image;
    } else {
      body["centre_of_figure_px"] = nullptr;
      body["centre_of_figure_visible"] = false;
      body["centre_of_figure_in_image"] = false;
    }
    // Bounding boxes [x, y, width, height] of the body's pixels, without and with shadows.
    int min_c[2] = {INT32_MAX, INT32_MAX}, min_r[2] = {INT32_MAX, INT32_MAX};
    int max_c[2] = {-1, -1}, max_r[2] = {-1, -1};
    std::size_t count[2] = {0, 0};
    for (int row = 0; row < camera.height(); ++row) {
      for (int col = 0; col < camera.width(); ++col) {
        const PixelRecord& r = records[static_cast<std::size_t>(row) * camera.width() + col];
        if (r.body != static_cast<int>(b)) continue;
        for (int k = 0; k < (r.lit ? 2 : 1); ++k) {
          min_c[k] = std::min(min_c[k], col);
          max_c[k] = std::max(max_c[k], col);
          min_r[k] = std::min(min_r[k], row);
          max_r[k] = std::max(max_r[k], row);
          ++count[k];
        }
      }
    }
    const char* names[2] = {"silhouette", "lit"};
    for (int k = 0; k < 2; ++k) {
      body[std::string("bbox_") + names[k] + "_px"] =
          count[k]
              ? nlohmann::json{min_c[k], min_r[k], max_c[k] - min_c[k] + 1, max_r[k] - min_r[k] + 1}
              : nlohmann::json(nullptr);
      body[std::string("pixels_") + names[k]] = count[k];
    }
    return body;
  }

  nlohmann::json ComputeL1(const GeometrySample& sample,
                           const cv::Mat& radiance,
                           const std::vector<PixelRecord>& records) {
    nlohmann::json l1 = {{"camera", CameraJson(sample.camera)}};
    nlohmann::json body_list = nlohmann::json::array();
    for (std::size_t b = 0; b < bodies.size(); ++b)
      body_list.push_back(BodyL1(b, sample.bodies[b], records));
    l1["bodies"] = body_list;
    // The surface point on the boresight (the ray through the principal point).
    const Eigen::Vector3d boresight =
        scene->camera.Unproject({scene->camera.cx(), scene->camera.cy()});
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    SurfaceHit hit;
    if (Intersect(Eigen::Vector3d::Zero(), boresight, context, hit)) {
      const Eigen::Vector3d& s = placed[hit.body].sun_dir;
      l1["boresight"] = {
          {"body", bodies[hit.body].name},
          {"range_m", hit.t},
          {"solar_incidence", Angle(std::acos(std::clamp(hit.normal.dot(s), -1.0, 1.0)))},
          {"emission", Angle(std::acos(std::clamp(-hit.normal.dot(boresight), -1.0, 1.0)))},
          {"phase", Angle(std::acos(std::clamp(-s.dot(boresight), -1.0, 1.0)))}};
    } else {
      l1["boresight"] = nullptr;
    }
    // Centre of brightness: the radiance-weighted centroid of the image.
    double sum = 0, sum_u = 0, sum_v = 0;
    for (int row = 0; row < radiance.rows; ++row) {
      const float* line = radiance.ptr<float>(row);
      for (int col = 0; col < radiance.cols; ++col) {
        sum += line[col];
        sum_u += line[col] * (col + 0.5);
        sum_v += line[col] * (row + 0.5);
      }
    }
    l1["centre_of_brightness_px"] =
        sum > 0 ? nlohmann::json{sum_u / sum, sum_v / sum} : nlohmann::json(nullptr);
    return l1;
  }

  // ---- Point sources -------------------------------------------------------------------------

  // Deposits an unresolved body's flux at its projected centre, split bilinearly over the four
  // nearest pixel centres; a resolved body in front of it hides it.
  void DepositPointSource(std::size_t b, cv::Mat& radiance) {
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
    BodyEntry& body = bodies[b];
    if (!body.sphere_intensity)
      body.sphere_intensity = std::make_unique<SphereIntensityTable>(*body.model);
    const double phase_rad = std::acos(std::clamp(p.sun_dir.dot(to_camera), -1.0, 1.0));
    const double radius_m = meshes[body.mesh_index].equivalent_radius_m;
    // Irradiance at the aperture: E · R² · I(g) / d², with I the intensity of a unit sphere.
    const double irradiance_at_camera = p.irradiance_W_m2 * radius_m * radius_m *
                                        (*body.sphere_intensity)(phase_rad) / (range_m * range_m);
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
};

Renderer::Renderer(int num_threads) : impl_(std::make_unique<Impl>(num_threads)) {}
Renderer::~Renderer() = default;

int Renderer::NumBodies() const { return static_cast<int>(impl_->bodies.size()); }
int Renderer::NumMeshes() const { return static_cast<int>(impl_->meshes.size()); }
void Renderer::SetSkipEmptyTiles(bool skip) { impl_->skip_empty_tiles = skip; }

int Renderer::AddBody(std::shared_ptr<const TriangleMesh> mesh,
                      const ReflectanceDesc& material,
                      int pass_index,
                      const std::string& name) {
  if (!mesh || mesh->NumFaces() == 0) throw InputError("body '" + name + "': empty mesh");
  BodyEntry body;
  body.name = name;
  body.model = CreateReflectanceModel(material);
  body.mesh_index = impl_->MeshIndex(mesh);
  body.extent_radius_m = impl_->meshes[body.mesh_index].bounding_radius_m;
  body.pass_index = pass_index;
  body.instance = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  impl_->Check("rtcNewGeometry (instance)");
  rtcSetGeometryInstancedScene(body.instance, impl_->meshes[body.mesh_index].scene);
  const unsigned id = static_cast<unsigned>(impl_->bodies.size());
  rtcAttachGeometryByID(impl_->top, body.instance, static_cast<unsigned>(impl_->instances.size()));
  impl_->Check("rtcAttachGeometryByID");
  impl_->instances.push_back(InstanceRef{static_cast<int>(id), -1, body.mesh_index});
  impl_->bodies.push_back(std::move(body));
  return static_cast<int>(id);
}

int Renderer::AddBody(std::shared_ptr<const TriangleMesh> mesh, const BodyDesc& body) {
  std::optional<Texture> texture;
  double mean_factor = 1.0;
  if (body.albedo_map) {
    const TextureDesc& map = *body.albedo_map;
    if (map.mapping == TextureDesc::Mapping::kUv) {
      if (!mesh->HasTexcoords()) {
        throw InputError("body '" + body.name + "': albedo_map uses texture coordinates, but " +
                         "the mesh has none");
      }
      for (std::size_t f = 0; f < mesh->face_texcoords.size(); ++f) {
        if (mesh->face_texcoords[f].minCoeff() < 0) {
          throw InputError("body '" + body.name + "': albedo_map uses texture coordinates, but " +
                           "face " + std::to_string(f) + " has none");
        }
      }
    }
    texture = Texture::Load(map.file);
    mean_factor = map.scale * MeanTexel(*texture, map.mapping);
  }
  cv::Mat label_map;
  if (body.label_map) {
    const cv::Mat image = ReadImage(body.label_map->file);
    if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
      throw InputError(body.label_map->file +
                       ": label map must be an 8- or 16-bit single-channel image");
    }
    image.convertTo(label_map, CV_32S);
  }
  const int id = AddBody(std::move(mesh), body.material, body.pass_index, body.name);
  BodyEntry& entry = impl_->bodies[static_cast<std::size_t>(id)];
  MeshEntry& mesh_entry = impl_->meshes[entry.mesh_index];
  entry.texture = std::move(texture);
  if (body.albedo_map) entry.texture_desc = *body.albedo_map;
  entry.mean_texture_factor = mean_factor;
  entry.smooth_normals = body.shape.smooth_normals;
  if (entry.smooth_normals && mesh_entry.vertex_normals.empty()) {
    mesh_entry.vertex_normals = VertexNormals(*mesh_entry.mesh);
  }
  entry.label_map = label_map;
  if (body.label_map) entry.label_map_longitude_from_zero = body.label_map->longitude_from_zero;
  const std::vector<std::string>& groups = mesh_entry.mesh->group_names;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto mapped = body.group_classes.find(groups[g]);
    entry.group_classes.push_back(mapped != body.group_classes.end() ? mapped->second
                                                                     : static_cast<int>(g) + 1);
  }
  return id;
}

void Renderer::AddSurfaceFeatures(int body_index,
                                  const BoulderField& boulders,
                                  const std::vector<Crater>& craters) {
  if (body_index < 0 || body_index >= NumBodies()) {
    throw InputError("AddSurfaceFeatures: no body " + std::to_string(body_index));
  }
  Impl& impl = *impl_;
  BodyEntry& body = impl.bodies[static_cast<std::size_t>(body_index)];
  std::vector<std::size_t> rock_meshes;
  for (const auto& rock : boulders.rocks) {
    if (!rock || rock->NumFaces() == 0) throw InputError("body '" + body.name + "': empty rock");
    rock_meshes.push_back(impl.MeshIndex(rock));
    MeshEntry& entry = impl.meshes[rock_meshes.back()];
    if (body.smooth_normals && entry.vertex_normals.empty())
      entry.vertex_normals = VertexNormals(*entry.mesh);
  }
  for (const Boulder& boulder : boulders.boulders) {
    if (boulder.mesh < 0 || static_cast<std::size_t>(boulder.mesh) >= rock_meshes.size()) {
      throw InputError("body '" + body.name + "': boulder " + std::to_string(boulder.id) +
                       " names rock mesh " + std::to_string(boulder.mesh) + " of " +
                       std::to_string(rock_meshes.size()));
    }
    const std::size_t mesh_index = rock_meshes[static_cast<std::size_t>(boulder.mesh)];
    body.extent_radius_m = std::max(
        body.extent_radius_m,
        boulder.position_m.norm() + boulder.diameter_m * impl.meshes[mesh_index].bounding_radius_m);
    RTCGeometry instance = rtcNewGeometry(impl.device, RTC_GEOMETRY_TYPE_INSTANCE);
    impl.Check("rtcNewGeometry (boulder)");
    rtcSetGeometryInstancedScene(instance, impl.meshes[mesh_index].scene);
    rtcAttachGeometryByID(impl.top, instance, static_cast<unsigned>(impl.instances.size()));
    impl.Check("rtcAttachGeometryByID (boulder)");
    impl.instances.push_back(
        InstanceRef{body_index, static_cast<int>(body.boulders.size()), mesh_index});
    body.boulders.push_back(boulder);
    body.boulder_instances.push_back(instance);
  }
  for (const Crater& crater : craters) {
    body.crater_index.Insert(static_cast<int>(body.craters.size()),
                             crater.centre_m,
                             0.5 * crater.diameter_m * (1.0 + kRimHalfWidth));
    body.craters.push_back(crater);
  }
}

int Renderer::NumBoulders(int body) const {
  return static_cast<int>(impl_->bodies.at(static_cast<std::size_t>(body)).boulders.size());
}

RenderedFrame Renderer::Render(const SceneDesc& scene, const GeometrySample& sample) {
  const auto start = std::chrono::steady_clock::now();
  Impl& impl = *impl_;
  if (sample.bodies.size() != impl.bodies.size()) {
    throw InputError("geometry sample has " + std::to_string(sample.bodies.size()) +
                     " body poses for " + std::to_string(impl.bodies.size()) + " bodies");
  }
  impl.PlaceBodies(scene, sample);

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
  for (const BodyInCamera& p : impl.placed) point_sun &= p.sun_angular_radius == 0;
  const bool reuse_rays = !wanted.empty() && centre_only && point_sun && settings.shadows;
  std::vector<PixelRecord>& records = impl.record_buffer;
  if (!wanted.empty()) impl.SizeRecords(static_cast<std::size_t>(camera.width()) * camera.height());

  impl.arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, camera.height(), kTilePx, 0, camera.width(), kTilePx),
        [&](const tbb::blocked_range2d<int>& tile) {
          if (reuse_rays) impl.ResetRecords(tile, camera.width(), records);
          if (!impl.TileMayHit(tile.cols().begin(),
                               tile.rows().begin(),
                               tile.cols().end(),
                               tile.rows().end(),
                               sample_reach_px)) {
            return;
          }
          RTCIntersectContext primary_context, context;
          rtcInitIntersectContext(&primary_context);
          primary_context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          rtcInitIntersectContext(&context);
          RayCounts counts;
          std::size_t tile_hits = 0;
          for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
            float* out = frame.radiance.ptr<float>(row);
            for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
              const std::uint64_t pixel_index =
                  static_cast<std::uint64_t>(row) * camera.width() + col;
              double sum = 0, weight_sum = 0;
              bool hit_any = false;
              for (int s = 0; s < side * side; ++s) {
                SampleStream stream(settings.seed, pixel_index, s);
                // Stratum (s mod k, s div k), jittered; one sample is the pixel centre.
                double ox = 0.5, oy = 0.5;
                if (!centre_only) {
                  ox = ((s % side) + stream.Next()) / side;
                  oy = ((s / side) + stream.Next()) / side;
                }
                const double dx = (ox - 0.5) * footprint_px, dy = (oy - 0.5) * footprint_px;
                const double weight = settings.gaussian_filter
                                          ? std::exp(-(dx * dx + dy * dy) * inv_two_sigma2)
                                          : 1.0;
                const Eigen::Vector3d dir = camera.Unproject({col + 0.5 + dx, row + 0.5 + dy});
                sum += weight * impl.TraceCameraRay(dir,
                                                    SampleIndex{s, side},
                                                    stream,
                                                    primary_context,
                                                    context,
                                                    counts,
                                                    hit_any,
                                                    reuse_rays ? &records[pixel_index] : nullptr);
                weight_sum += weight;
              }
              out[col] = static_cast<float>(sum / weight_sum);
              tile_hits += hit_any;
            }
          }
          primary += counts.primary;
          shadow += counts.shadow;
          bounce += counts.bounce;
          hit_pixels += tile_hits;
        });
  });

  for (std::size_t b = 0; b < impl.bodies.size(); ++b) {
    if (impl.placed[b].resolved) continue;
    impl.DepositPointSource(b, frame.radiance);
    ++frame.stats.point_bodies;
  }
  // Labels: only the maps asked for, from the pixel-centre rays.
  if (!wanted.empty()) {
    if (!reuse_rays) {
      RayCounts label_counts;
      const bool need_lit = wanted.count("mask_lit") || wanted.count("l1");
      impl.TraceLabelRays(need_lit, label_counts, records);
      primary += label_counts.primary;
      shadow += label_counts.shadow;
    }
    impl.ComputeLabelMaps(wanted, records, frame);
    if (wanted.count("l1")) frame.l1 = impl.ComputeL1(sample, frame.radiance, records);
  }
  frame.stats.primary_rays = primary;
  frame.stats.shadow_rays = shadow;
  frame.stats.bounce_rays = bounce;
  frame.stats.hit_pixels = hit_pixels;
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  impl.scene = nullptr;
  return frame;
}

}  // namespace celestim
