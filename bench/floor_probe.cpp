// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// How close celestim's tracer is to Embree's own floor: a bare Embree loop over the same mesh
// and the same pixel-centre rays, in the same process, against celestim's Renderer on the same
// scene, at 1024² and 1 spp.
//
//   celestim_floor_probe [SHARED_DIR]
//
// The floor has everything celestim needs and nothing more: the mesh in the camera frame (one
// scene, no instance level, no robust mode, celestim's build quality), ray directions precomputed,
// the same 16-px tiles over the same threads, and a Lambert shade from Embree's geometric normal.
// It runs single rays (rtcIntersect1 / rtcOccluded1) and 16-wide packets (4 × 4 pixels). Frames: a
// 327 680-face sphere, Bennu's 196 608-face model (when the shared data is there), the demo
// asteroid. Times are medians of interleaved runs. celestim runs as it renders (packets, tiles
// that cannot meet the body skipped) and on the floor's rays (every tile: SetSkipEmptyTiles
// false), with packets and with single rays (SetPacketRays false); the ratios are celestim ms /
// floor ms on the same rays. A second table adds celestim's Embree set-up to the floor (robust
// mode, the instance level, both) to show how much of the gap that set-up is.

#include <embree3/rtcore.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/default_scene.h"
#include "core/frames.h"
#include "core/procedural_body.h"
#include "core/render_job.h"
#include "render/renderer.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim {
namespace {

constexpr int kTile = 16;

struct ProbeFrame {
  std::string name;
  std::shared_ptr<const TriangleMesh> mesh;
  RenderJob job;  // one body, one sample
};

// The body fills about 60 % of a 20° field at 1024².
ProbeFrame Frame(const std::string& name, std::shared_ptr<const TriangleMesh> mesh) {
  ProbeFrame frame;
  frame.name = name;
  frame.job = MakeDemoJob();
  frame.job.scene.camera =
      CameraModel::FromFieldOfView(1024, 1024, 20.0 * 3.14159265358979323846 / 180.0);
  frame.job.scene.render.samples_per_pixel = 1;
  frame.job.scene.outputs.labels.clear();
  double radius = 0;
  for (const Eigen::Vector3f& v : mesh->vertices_m) radius = std::max(radius, double(v.norm()));
  const double distance = radius / (0.6 * std::tan(10.0 * 3.14159265358979323846 / 180.0));
  GeometrySample sample;
  sample.bodies = {Pose{}};
  sample.camera.position_m = Eigen::Vector3d(0.3, -0.2, -1).normalized() * distance;
  sample.camera.orientation =
      LookAt(sample.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  sample.sun.direction = Eigen::Vector3d(0.9, 0.3, -0.6).normalized();
  frame.job.geometry.samples = {sample};
  frame.job.bodies.resize(1);
  frame.mesh = std::move(mesh);
  return frame;
}

// What the bare loop adds of celestim's Embree set-up: by default nothing (the mesh in the camera
// frame, one scene, no robust mode); `instanced` puts the mesh in its own frame under an
// instance (celestim's top scene), `robust` sets RTC_SCENE_FLAG_ROBUST on the mesh scene.
struct FloorSetup {
  bool instanced = false;
  bool robust = false;
};

// The bare loop: one Embree scene (or an instance of one), camera rays, Lambert shading.
class Floor {
 public:
  explicit Floor(const ProbeFrame& frame, FloorSetup setup = {}) : device_(rtcNewDevice(nullptr)) {
    const GeometrySample& sample = frame.job.geometry.samples[0];
    const Eigen::Matrix3d camera_from_world =
        sample.camera.orientation.toRotationMatrix().transpose();
    camera_from_mesh_ = Eigen::Matrix3f::Identity();
    if (setup.instanced) camera_from_mesh_ = camera_from_world.cast<float>();
    mesh_scene_ = rtcNewScene(device_);
    // The BVH quality celestim builds its model meshes with.
    rtcSetSceneBuildQuality(mesh_scene_, RTC_BUILD_QUALITY_HIGH);
    if (setup.robust) rtcSetSceneFlags(mesh_scene_, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry,
                                                                 RTC_BUFFER_TYPE_VERTEX,
                                                                 0,
                                                                 RTC_FORMAT_FLOAT3,
                                                                 3 * sizeof(float),
                                                                 frame.mesh->vertices_m.size()));
    for (std::size_t i = 0; i < frame.mesh->vertices_m.size(); ++i) {
      const Eigen::Vector3d world = frame.mesh->vertices_m[i].cast<double>();
      const Eigen::Vector3d v =
          setup.instanced ? world : camera_from_world * (world - sample.camera.position_m);
      for (int k = 0; k < 3; ++k) vertices[3 * i + k] = static_cast<float>(v[k]);
    }
    auto* faces = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry,
                                                                 RTC_BUFFER_TYPE_INDEX,
                                                                 0,
                                                                 RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned),
                                                                 frame.mesh->faces.size()));
    for (std::size_t i = 0; i < frame.mesh->faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) faces[3 * i + k] = static_cast<unsigned>(frame.mesh->faces[i][k]);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(mesh_scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(mesh_scene_);
    if (setup.instanced) {
      // camera ← mesh: x_camera = R (x_world − camera position), as celestim's instances.
      scene_ = rtcNewScene(device_);
      RTCGeometry instance = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(instance, mesh_scene_);
      const Eigen::Vector3d t = -(camera_from_world * sample.camera.position_m);
      float xfm[12];  // RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR
      for (int c = 0; c < 3; ++c) {
        for (int r = 0; r < 3; ++r) xfm[3 * c + r] = static_cast<float>(camera_from_world(r, c));
      }
      for (int r = 0; r < 3; ++r) xfm[9 + r] = static_cast<float>(t[r]);
      rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(instance);
      rtcAttachGeometry(scene_, instance);
      rtcReleaseGeometry(instance);
      rtcCommitScene(scene_);
    } else {
      scene_ = mesh_scene_;
      rtcRetainScene(scene_);
    }
    const Eigen::Vector3d sun = camera_from_world * *sample.sun.direction;
    sun_ = sun.cast<float>();
    const CameraModel& camera = frame.job.scene.camera;
    width_ = camera.width();
    height_ = camera.height();
    directions_.resize(static_cast<std::size_t>(width_) * height_);
    for (int row = 0; row < height_; ++row) {
      for (int col = 0; col < width_; ++col) {
        directions_[static_cast<std::size_t>(row) * width_ + col] =
            camera.Unproject({col + 0.5, row + 0.5}).normalized().cast<float>();
      }
    }
    image_.assign(directions_.size(), 0.0f);
  }
  ~Floor() {
    rtcReleaseScene(scene_);
    rtcReleaseScene(mesh_scene_);
    rtcReleaseDevice(device_);
  }
  Floor(const Floor&) = delete;
  Floor& operator=(const Floor&) = delete;

  void Single(bool shadows) {
    Tiles([&](int row0, int row1, int col0, int col1) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (int row = row0; row < row1; ++row) {
        for (int col = col0; col < col1; ++col) {
          const std::size_t i = static_cast<std::size_t>(row) * width_ + col;
          RTCRayHit ray{};
          SetRay(ray.ray, {0, 0, 0}, directions_[i]);
          ray.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene_, &context, &ray);
          image_[i] = 0;
          if (ray.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          const Eigen::Vector3f normal =
              (camera_from_mesh_ * Eigen::Vector3f(ray.hit.Ng_x, ray.hit.Ng_y, ray.hit.Ng_z))
                  .normalized();
          const float cos_sun = normal.dot(sun_);
          if (cos_sun <= 0) continue;
          if (shadows) {
            RTCRay shadow{};
            SetRay(shadow, directions_[i] * ray.ray.tfar + normal * 1e-4f * ray.ray.tfar, sun_);
            rtcOccluded1(scene_, &context, &shadow);
            if (shadow.tfar < 0) continue;
          }
          image_[i] = cos_sun;
        }
      }
    });
  }

  void Packets(bool shadows) {
    Tiles([&](int row0, int row1, int col0, int col1) {
      RTCIntersectContext context, coherent;
      rtcInitIntersectContext(&context);
      rtcInitIntersectContext(&coherent);
      coherent.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      for (int by = row0; by < row1; by += 4) {
        for (int bx = col0; bx < col1; bx += 4) {
          alignas(64) int valid[16];
          RTCRayHit16 rays;
          std::size_t index[16];
          for (int k = 0; k < 16; ++k) {
            const int row = by + k / 4, col = bx + k % 4;
            valid[k] = row < row1 && col < col1 ? -1 : 0;
            index[k] = valid[k] ? static_cast<std::size_t>(row) * width_ + col : 0;
            const Eigen::Vector3f& d = directions_[index[k]];
            rays.ray.org_x[k] = rays.ray.org_y[k] = rays.ray.org_z[k] = 0;
            rays.ray.dir_x[k] = d.x();
            rays.ray.dir_y[k] = d.y();
            rays.ray.dir_z[k] = d.z();
            rays.ray.tnear[k] = 0;
            rays.ray.tfar[k] = std::numeric_limits<float>::infinity();
            rays.ray.time[k] = 0;
            rays.ray.mask[k] = ~0u;
            rays.ray.id[k] = 0;
            rays.ray.flags[k] = 0;
            rays.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          }
          rtcIntersect16(valid, scene_, &coherent, &rays);
          alignas(64) int lit[16];
          RTCRay16 shadow;
          float cos_sun[16];
          for (int k = 0; k < 16; ++k) {
            lit[k] = 0;
            cos_sun[k] = 0;
            if (!valid[k] || rays.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
            // Embree gives an instanced hit's normal in the instanced scene's frame.
            const Eigen::Vector3f normal =
                (camera_from_mesh_ *
                 Eigen::Vector3f(rays.hit.Ng_x[k], rays.hit.Ng_y[k], rays.hit.Ng_z[k]))
                    .normalized();
            cos_sun[k] = normal.dot(sun_);
            if (cos_sun[k] <= 0) continue;
            lit[k] = -1;
            const float t = rays.ray.tfar[k];
            const Eigen::Vector3f origin = directions_[index[k]] * t + normal * 1e-4f * t;
            shadow.org_x[k] = origin.x();
            shadow.org_y[k] = origin.y();
            shadow.org_z[k] = origin.z();
            shadow.dir_x[k] = sun_.x();
            shadow.dir_y[k] = sun_.y();
            shadow.dir_z[k] = sun_.z();
            shadow.tnear[k] = 0;
            shadow.tfar[k] = std::numeric_limits<float>::infinity();
            shadow.time[k] = 0;
            shadow.mask[k] = ~0u;
            shadow.id[k] = 0;
            shadow.flags[k] = 0;
          }
          if (shadows) rtcOccluded16(lit, scene_, &context, &shadow);
          for (int k = 0; k < 16; ++k) {
            if (!valid[k]) continue;
            const bool sunlit = lit[k] && (!shadows || shadow.tfar[k] >= 0);
            image_[index[k]] = sunlit ? cos_sun[k] : 0.0f;
          }
        }
      }
    });
  }

  double LitFraction() const {
    return static_cast<double>(
               std::count_if(image_.begin(), image_.end(), [](float v) { return v > 0; })) /
           static_cast<double>(image_.size());
  }

 private:
  static void SetRay(RTCRay& ray, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
    ray.org_x = origin.x();
    ray.org_y = origin.y();
    ray.org_z = origin.z();
    ray.dir_x = dir.x();
    ray.dir_y = dir.y();
    ray.dir_z = dir.z();
    ray.tnear = 0;
    ray.tfar = std::numeric_limits<float>::infinity();
    ray.mask = ~0u;
    ray.flags = 0;
    ray.time = 0;
    ray.id = 0;
  }
  void Tiles(const std::function<void(int, int, int, int)>& tile) const {
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, height_, kTile, 0, width_, kTile),
        [&](const tbb::blocked_range2d<int>& r) {
          tile(r.rows().begin(), r.rows().end(), r.cols().begin(), r.cols().end());
        },
        tbb::simple_partitioner());
  }

  RTCDevice device_;
  RTCScene mesh_scene_ = nullptr;
  RTCScene scene_ = nullptr;  // mesh_scene_, or the instance scene above it
  Eigen::Matrix3f camera_from_mesh_;
  Eigen::Vector3f sun_;
  int width_ = 0, height_ = 0;
  std::vector<Eigen::Vector3f> directions_;
  std::vector<float> image_;
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double Milliseconds(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

void Probe(const ProbeFrame& frame, int runs) {
  Renderer renderer(0);
  renderer.AddBody(frame.mesh, frame.job.bodies[0].material, 1);
  Floor floor(frame);
  const GeometrySample& sample = frame.job.geometry.samples[0];
  for (const bool shadows : {false, true}) {
    SceneDesc scene = frame.job.scene;
    scene.render.shadows = shadows;
    // celestim as it runs (packets, empty tiles skipped); then on the floor's rays (every
    // tile), with packets and with single rays.
    const auto render = [&](bool packets, bool skip) {
      renderer.SetPacketRays(packets);
      renderer.SetSkipEmptyTiles(skip);
      return Milliseconds([&] { renderer.Render(scene, sample); });
    };
    std::vector<double> as_run, packets_ms, single_ms, floor_packets, floor_single;
    render(true, true);  // warm-up
    floor.Single(shadows);
    floor.Packets(shadows);
    for (int run = 0; run < runs; ++run) {
      as_run.push_back(render(true, true));
      packets_ms.push_back(render(true, false));
      floor_packets.push_back(Milliseconds([&] { floor.Packets(shadows); }));
      single_ms.push_back(render(false, false));
      floor_single.push_back(Milliseconds([&] { floor.Single(shadows); }));
    }
    const double c = Median(as_run), cp = Median(packets_ms), cs = Median(single_ms);
    const double fp = Median(floor_packets), fs = Median(floor_single);
    std::printf("| %s | %zu | %s | %.1f | %.1f | %.1f | **%.2f** | %.1f | %.1f | %.2f | %.3f |\n",
                frame.name.c_str(),
                frame.mesh->faces.size(),
                shadows ? "primary + shadow" : "primary",
                c,
                cp,
                fp,
                cp / fp,
                cs,
                fs,
                cs / fs,
                floor.LitFraction());
    std::fflush(stdout);
  }
}

// Where the packet-loop gap goes: the floor with celestim's instance level and robust mode
// added one at a time, primary + shadow rays, against celestim on every tile.
void Attribute(const ProbeFrame& frame, int runs) {
  Renderer renderer(0);
  renderer.AddBody(frame.mesh, frame.job.bodies[0].material, 1);
  renderer.SetPacketRays(true);
  renderer.SetSkipEmptyTiles(false);
  const GeometrySample& sample = frame.job.geometry.samples[0];
  SceneDesc scene = frame.job.scene;
  scene.render.shadows = true;
  const FloorSetup setups[] = {{false, false}, {false, true}, {true, false}, {true, true}};
  std::vector<std::unique_ptr<Floor>> floors;
  for (const FloorSetup& setup : setups) floors.push_back(std::make_unique<Floor>(frame, setup));
  std::vector<std::vector<double>> floor_ms(floors.size());
  std::vector<double> celestim_ms;
  renderer.Render(scene, sample);  // warm-up
  for (auto& floor : floors) floor->Packets(true);
  for (int run = 0; run < runs; ++run) {
    celestim_ms.push_back(Milliseconds([&] { renderer.Render(scene, sample); }));
    for (std::size_t f = 0; f < floors.size(); ++f) {
      floor_ms[f].push_back(Milliseconds([&] { floors[f]->Packets(true); }));
    }
  }
  const double c = Median(celestim_ms);
  std::printf("| %s | %.1f |", frame.name.c_str(), c);
  for (std::size_t f = 0; f < floors.size(); ++f) {
    const double m = Median(floor_ms[f]);
    std::printf(" %.1f (%.2f) |", m, c / m);
  }
  std::printf(" %.3f |\n", floors.back()->LitFraction());
  std::fflush(stdout);
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  using namespace celestim;
  const std::string shared = argc > 1 ? argv[1] : CELESTIM_SHARED_DIR;
  std::printf(
      "| frame | faces | rays | celestim ms (as run) | celestim, packets, every tile ms | floor, "
      "packets ms | ratio | celestim, single rays, every tile ms | floor, single rays ms | ratio | "
      "lit fraction |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  constexpr int kRuns = 9;
  Probe(Frame("sphere", std::make_shared<const TriangleMesh>(MakeGeodesicSphere(128, 1.0))), kRuns);
  const std::string bennu = shared + "/data/bennu/bennu-osiris2019.ply";
  if (std::filesystem::exists(bennu)) {
    BodyDesc body;
    body.shape.kind = ShapeDesc::Kind::kFile;
    body.shape.file = bennu;
    Probe(Frame("Bennu", BuildBodyMesh(body)), kRuns);
  } else {
    std::printf("| Bennu | — | skipped: %s not found | | | | | | | | |\n", bennu.c_str());
  }
  Probe(Frame("demo asteroid", BuildBodyMesh(MakeDemoJob().bodies[0])), kRuns);

  std::printf(
      "\nWhere the gap goes (packets, primary + shadow, every tile): floor ms with celestim's "
      "Embree set-up added one part at a time, (celestim ms / that)\n\n"
      "| frame | celestim ms | floor | + robust | + instance | + instance + robust | lit "
      "fraction |\n|---|---|---|---|---|---|---|\n");
  Attribute(Frame("sphere", std::make_shared<const TriangleMesh>(MakeGeodesicSphere(128, 1.0))),
            kRuns);
  if (std::filesystem::exists(bennu)) {
    BodyDesc body;
    body.shape.kind = ShapeDesc::Kind::kFile;
    body.shape.file = bennu;
    Attribute(Frame("Bennu", BuildBodyMesh(body)), kRuns);
  }
  Attribute(Frame("demo asteroid", BuildBodyMesh(MakeDemoJob().bodies[0])), kRuns);
  return 0;
}
