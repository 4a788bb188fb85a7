// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/renderer.h"

#include <embree3/rtcore.h>
#include <spdlog/spdlog.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "core/frames.h"
#include "render/photometry.h"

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

// Shadow-ray origins are offset along the normal by this fraction of the largest coordinate
// magnitude involved: float32 rounding of the hit point and of the instance transform is about
// 6e-8 of those magnitudes, so 2^-18 ≈ 3.8e-6 clears it with a wide margin.
constexpr double kRelativeRayOffset = 1.0 / (1 << 18);

struct MeshEntry {
  std::shared_ptr<const TriangleMesh> mesh;
  RTCScene scene = nullptr;
};

struct BodyEntry {
  std::size_t mesh_index = 0;
  std::unique_ptr<ReflectanceModel> model;
  int pass_index = 0;
  RTCGeometry instance = nullptr;
};

// Per-frame, per-body quantities in the camera frame.
struct BodyInCamera {
  RigidTransform camera_from_body;
  Eigen::Vector3d sun_dir_in_camera;
  double offset_scale_m = 0;  // magnitude used to scale ray offsets
};

}  // namespace

struct Renderer::Impl {
  EmbreeErrorSink errors;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<MeshEntry> meshes;
  std::vector<BodyEntry> bodies;
  tbb::task_arena arena;

  explicit Impl(int num_threads)
      : arena(num_threads > 0 ? num_threads : tbb::task_arena::automatic) {
    device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("cannot create Embree device");
    rtcSetDeviceErrorFunction(device, OnEmbreeError, &errors);
    top = rtcNewScene(device);
    Check("rtcNewScene");
  }

  ~Impl() {
    for (BodyEntry& body : bodies) rtcReleaseGeometry(body.instance);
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
    meshes.push_back({mesh, BuildMeshScene(*mesh)});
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
    RTCScene scene = rtcNewScene(device);
    // Robust traversal: no shortcuts that trade arithmetic accuracy for speed.
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);  // the scene holds its own reference
    arena.execute([&] { rtcCommitScene(scene); });
    Check("rtcCommitScene (mesh)");
    return scene;
  }
};

Renderer::Renderer(int num_threads) : impl_(std::make_unique<Impl>(num_threads)) {}
Renderer::~Renderer() = default;

int Renderer::NumBodies() const { return static_cast<int>(impl_->bodies.size()); }

int Renderer::AddBody(std::shared_ptr<const TriangleMesh> mesh,
                      const ReflectanceDesc& material,
                      int pass_index) {
  if (!mesh || mesh->NumFaces() == 0) throw InputError("Renderer::AddBody: empty mesh");
  BodyEntry body;
  body.mesh_index = impl_->MeshIndex(mesh);
  body.model = CreateReflectanceModel(material);
  body.pass_index = pass_index;
  body.instance = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
  impl_->Check("rtcNewGeometry (instance)");
  rtcSetGeometryInstancedScene(body.instance, impl_->meshes[body.mesh_index].scene);
  const unsigned id = static_cast<unsigned>(impl_->bodies.size());
  rtcAttachGeometryByID(impl_->top, body.instance, id);
  impl_->Check("rtcAttachGeometryByID");
  impl_->bodies.push_back(std::move(body));
  return static_cast<int>(id);
}

RenderedFrame Renderer::Render(const SceneDesc& scene, const GeometrySample& sample) {
  const auto start = std::chrono::steady_clock::now();
  Impl& impl = *impl_;
  if (sample.bodies.size() != impl.bodies.size()) {
    throw InputError("geometry sample has " + std::to_string(sample.bodies.size()) +
                     " body poses for " + std::to_string(impl.bodies.size()) + " bodies");
  }
  // Place each body in the camera frame (double), then hand Embree the float transform.
  const Eigen::Matrix3d camera_from_inertial =
      sample.camera.orientation.toRotationMatrix().transpose();
  std::vector<BodyInCamera> placed(impl.bodies.size());
  for (std::size_t b = 0; b < impl.bodies.size(); ++b) {
    BodyInCamera& p = placed[b];
    p.camera_from_body = CameraFromBody(sample.camera, sample.bodies[b]);
    p.sun_dir_in_camera =
        camera_from_inertial * sample.sun.DirectionFrom(sample.bodies[b].position_m);
    const double body_radius_m = impl.meshes[impl.bodies[b].mesh_index].mesh->BoundingRadius();
    p.offset_scale_m = p.camera_from_body.translation.norm() + body_radius_m;
    float xfm[12];  // column-major 3×4: three rotation columns, then the translation
    for (int col = 0; col < 3; ++col) {
      for (int row = 0; row < 3; ++row) {
        xfm[3 * col + row] = static_cast<float>(p.camera_from_body.rotation(row, col));
      }
    }
    for (int row = 0; row < 3; ++row)
      xfm[9 + row] = static_cast<float>(p.camera_from_body.translation[row]);
    rtcSetGeometryTransform(impl.bodies[b].instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(impl.bodies[b].instance);
  }
  impl.arena.execute([&] { rtcCommitScene(impl.top); });
  impl.Check("rtcCommitScene (instances)");

  const CameraModel& camera = scene.camera;
  RenderedFrame frame;
  frame.radiance = cv::Mat::zeros(camera.height(), camera.width(), CV_32FC1);
  const double radiance_per_radiance_factor = scene.sun.irradiance_W_m2 / std::numbers::pi;
  std::atomic<std::size_t> shadow_rays{0}, hit_pixels{0};

  constexpr int kTile = 16;
  impl.arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, camera.height(), kTile, 0, camera.width(), kTile),
        [&](const tbb::blocked_range2d<int>& tile) {
          RTCIntersectContext primary_context;
          rtcInitIntersectContext(&primary_context);
          primary_context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          RTCIntersectContext shadow_context;
          rtcInitIntersectContext(&shadow_context);
          std::size_t tile_shadow_rays = 0, tile_hits = 0;
          for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
            float* out = frame.radiance.ptr<float>(row);
            for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
              const Eigen::Vector3d dir = camera.Unproject({col + 0.5, row + 0.5});
              RTCRayHit ray_hit{};
              ray_hit.ray.org_x = ray_hit.ray.org_y = ray_hit.ray.org_z = 0.0f;
              ray_hit.ray.dir_x = static_cast<float>(dir.x());
              ray_hit.ray.dir_y = static_cast<float>(dir.y());
              ray_hit.ray.dir_z = static_cast<float>(dir.z());
              ray_hit.ray.tnear = 0.0f;
              ray_hit.ray.tfar = std::numeric_limits<float>::infinity();
              ray_hit.ray.mask = 0xFFFFFFFFu;
              ray_hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
              ray_hit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
              rtcIntersect1(impl.top, &primary_context, &ray_hit);
              if (ray_hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
              ++tile_hits;
              const unsigned body_index = ray_hit.hit.instID[0];
              const BodyEntry& body = impl.bodies[body_index];
              const BodyInCamera& p = placed[body_index];
              const TriangleMesh& mesh = *impl.meshes[body.mesh_index].mesh;
              // Face normal from the body-frame vertices, in double, rotated to the camera frame.
              const Eigen::Vector3i& face = mesh.faces[ray_hit.hit.primID];
              const Eigen::Vector3d v0 = mesh.vertices_m[face[0]].cast<double>();
              const Eigen::Vector3d n_in_body =
                  (mesh.vertices_m[face[1]].cast<double>() - v0)
                      .cross(mesh.vertices_m[face[2]].cast<double>() - v0)
                      .normalized();
              const Eigen::Vector3d n = p.camera_from_body.RotateDirection(n_in_body);
              const Eigen::Vector3d& s = p.sun_dir_in_camera;
              const double mu0 = n.dot(s);
              const double mu = -n.dot(dir);
              if (mu0 <= 0 || mu <= 0) continue;  // unlit, or the inside of the surface
              if (scene.render.shadows) {
                const Eigen::Vector3d hit_point = static_cast<double>(ray_hit.ray.tfar) * dir;
                const double offset_m = kRelativeRayOffset * (p.offset_scale_m + hit_point.norm());
                const Eigen::Vector3d origin = hit_point + offset_m * n;
                RTCRay shadow{};
                shadow.org_x = static_cast<float>(origin.x());
                shadow.org_y = static_cast<float>(origin.y());
                shadow.org_z = static_cast<float>(origin.z());
                shadow.dir_x = static_cast<float>(s.x());
                shadow.dir_y = static_cast<float>(s.y());
                shadow.dir_z = static_cast<float>(s.z());
                shadow.tnear = 0.0f;
                shadow.tfar = std::numeric_limits<float>::infinity();
                shadow.mask = 0xFFFFFFFFu;
                rtcOccluded1(impl.top, &shadow_context, &shadow);
                ++tile_shadow_rays;
                if (shadow.tfar < 0) continue;  // Embree sets tfar = −inf when occluded
              }
              const double cos_phase = -s.dot(dir);
              out[col] = static_cast<float>(body.model->RadianceFactor(mu0, mu, cos_phase) *
                                            radiance_per_radiance_factor);
            }
          }
          shadow_rays += tile_shadow_rays;
          hit_pixels += tile_hits;
        });
  });

  frame.stats.primary_rays = static_cast<std::size_t>(camera.width()) * camera.height();
  frame.stats.shadow_rays = shadow_rays;
  frame.stats.hit_pixels = hit_pixels;
  frame.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return frame;
}

}  // namespace celestim
