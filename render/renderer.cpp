// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The Renderer's interface: building the scene data (one BVH per mesh, bodies, boulders) and
// handing each Render call a frame context of its own from a pool, so that calls on one
// renderer from several threads do not share per-frame state (render/render_scene.h).
#include "render/renderer.h"

#include <embree3/rtcore.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/errors.h"
#include "core/gltf_io.h"
#include "core/image_io.h"
#include "core/mesh_io.h"
#include "render/exposure.h"
#include "render/psf.h"
#include "render/render_scene.h"

namespace celestim {
namespace render_detail {

// Embree reports errors through a callback; keep the last message so that the failing call can
// be turned into an exception at this boundary.
namespace {

void OnEmbreeError(void* user, RTCError code, const char* message) {
  auto* sink = static_cast<EmbreeErrorSink*>(user);
  std::lock_guard lock(sink->mutex);
  sink->last_message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                       (message ? message : "(no message)");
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

// Edge of the equilateral triangle whose area is the mesh's mean face area: a facet's size.
double MeanFacetSize(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) return 0;
  double area = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices_m[static_cast<std::size_t>(f[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[static_cast<std::size_t>(f[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[static_cast<std::size_t>(f[2])].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  area /= static_cast<double>(mesh.faces.size());
  return std::sqrt(4.0 * area / std::sqrt(3.0));
}

}  // namespace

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

SceneData::SceneData(int num_threads)
    : device(rtcNewDevice(nullptr)),
      arena(num_threads > 0 ? num_threads : tbb::task_arena::automatic) {
  if (!device) throw std::runtime_error("cannot create Embree device");
  rtcSetDeviceErrorFunction(device.get(), OnEmbreeError, &errors);
}

void SceneData::Check(const char* call) const {
  if (rtcGetDeviceError(device.get()) == RTC_ERROR_NONE) return;
  std::lock_guard lock(errors.mutex);
  throw std::runtime_error(std::string(call) + " failed: " + errors.last_message);
}

namespace {

// Each body's boulders in its body frame: (position, diameter · orientation) per boulder, in
// double, then float. The context filter lets a ray skip the boulder it leaves.
void BuildBoulderScenes(const SceneData& data, FrameContext& context) {
  context.boulder_scenes.resize(data.bodies.size());
  for (std::size_t b = 0; b < data.bodies.size(); ++b) {
    const BodyEntry& body = data.bodies[b];
    if (body.boulders.empty()) continue;
    EmbreeScene scene(rtcNewScene(data.device.get()));
    data.Check("rtcNewScene (boulders)");
    rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    for (std::size_t k = 0; k < body.boulders.size(); ++k) {
      const Boulder& boulder = body.boulders[k];
      const std::size_t mesh_index = data.instances[body.boulder_instance_ids[k]].mesh_index;
      EmbreeGeometry instance(rtcNewGeometry(data.device.get(), RTC_GEOMETRY_TYPE_INSTANCE));
      data.Check("rtcNewGeometry (boulder)");
      rtcSetGeometryInstancedScene(instance.get(), data.meshes[mesh_index].scene.get());
      const Eigen::Matrix3d linear = boulder.diameter_m * boulder.orientation.toRotationMatrix();
      float xfm[12];  // column-major 3×4
      for (int col = 0; col < 3; ++col) {
        for (int row = 0; row < 3; ++row) xfm[3 * col + row] = static_cast<float>(linear(row, col));
      }
      for (int row = 0; row < 3; ++row) xfm[9 + row] = static_cast<float>(boulder.position_m[row]);
      rtcSetGeometryTransform(instance.get(), 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(instance.get());
      rtcAttachGeometryByID(scene.get(), instance.get(), static_cast<unsigned>(k));
      data.Check("rtcAttachGeometryByID (boulder)");
      context.boulder_scene_instances.push_back(std::move(instance));
    }
    data.arena.execute([&] { rtcCommitScene(scene.get()); });
    data.Check("rtcCommitScene (boulders)");
    context.boulder_scenes[b] = std::move(scene);
  }
}

}  // namespace

RTCScene BuildTriangleScene(const SceneData& data,
                            const TriangleMesh& mesh,
                            RTCBuildQuality quality) {
  RTCGeometry geometry = rtcNewGeometry(data.device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  data.Check("rtcNewGeometry");
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry,
                                                               RTC_BUFFER_TYPE_VERTEX,
                                                               0,
                                                               RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float),
                                                               mesh.NumVertices()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.NumFaces()));
  data.Check("rtcSetNewGeometryBuffer");
  for (std::size_t v = 0; v < mesh.NumVertices(); ++v) {
    for (int k = 0; k < 3; ++k) vertices[3 * v + k] = mesh.vertices_m[v][k];
  }
  for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(mesh.faces[f][k]);
  }
  rtcCommitGeometry(geometry);
  RTCScene mesh_scene = rtcNewScene(data.device.get());
  // Robust traversal: no shortcuts that trade arithmetic accuracy for speed. Context filters:
  // a shadow ray leaving a boulder skips that boulder (BuildBoulderScenes), and Embree runs a
  // context filter only where every scene on the instance path allows it.
  rtcSetSceneFlags(mesh_scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(mesh_scene, quality);
  rtcAttachGeometry(mesh_scene, geometry);
  rtcReleaseGeometry(geometry);  // the scene holds its own reference
  data.arena.execute([&] { rtcCommitScene(mesh_scene); });
  data.Check("rtcCommitScene (mesh)");
  return mesh_scene;
}

FrameContext::FrameContext(const SceneData& data) : top(rtcNewScene(data.device.get())) {
  data.Check("rtcNewScene");
  instances.reserve(data.instances.size());
  for (std::size_t id = 0; id < data.instances.size(); ++id) {
    EmbreeGeometry instance(rtcNewGeometry(data.device.get(), RTC_GEOMETRY_TYPE_INSTANCE));
    data.Check("rtcNewGeometry (instance)");
    rtcSetGeometryInstancedScene(instance.get(),
                                 data.meshes[data.instances[id].mesh_index].scene.get());
    rtcAttachGeometryByID(top.get(), instance.get(), static_cast<unsigned>(id));
    data.Check("rtcAttachGeometryByID");
    instances.push_back(std::move(instance));
  }
  BuildBoulderScenes(data, *this);
  amplified.resize(data.bodies.size());
  amplified_features.resize(data.bodies.size());
}

}  // namespace render_detail

using namespace render_detail;

struct Renderer::Impl {
  explicit Impl(int num_threads) : data(num_threads) {}

  // The scene data, for a change: frame contexts built for the old data are dropped.
  SceneData& Changing() {
    std::lock_guard lock(pool_mutex);
    pool.clear();
    data.holding_detail = false;
    data.held_detail.clear();
    data.held_detail_features.clear();
    return data;
  }

  // A frame context for one Render call: a free one from the pool, else a new one.
  std::unique_ptr<FrameContext> Acquire() const {
    {
      std::lock_guard lock(pool_mutex);
      if (!pool.empty()) {
        std::unique_ptr<FrameContext> context = std::move(pool.back());
        pool.pop_back();
        return context;
      }
    }
    return std::make_unique<FrameContext>(data);
  }
  void Release(std::unique_ptr<FrameContext> context) const {
    std::lock_guard lock(pool_mutex);
    pool.push_back(std::move(context));
  }

  std::size_t MeshIndex(const std::shared_ptr<const TriangleMesh>& mesh) {
    for (std::size_t i = 0; i < data.meshes.size(); ++i) {
      if (data.meshes[i].mesh == mesh) return i;
    }
    MeshEntry entry{mesh,
                    EmbreeScene(BuildTriangleScene(data, *mesh, RTC_BUILD_QUALITY_HIGH)),
                    mesh->BoundingRadius(),
                    0,
                    {},
                    Eigen::Vector3d::Zero(),
                    FaceNormals(*mesh)};
    const double volume = MeshVolume(*mesh);
    entry.equivalent_radius_m =
        volume > 0 ? std::cbrt(3.0 * volume / (4.0 * std::numbers::pi)) : entry.bounding_radius_m;
    data.meshes.push_back(std::move(entry));
    return data.meshes.size() - 1;
  }

  SceneData data;
  mutable std::mutex pool_mutex;
  mutable std::vector<std::unique_ptr<FrameContext>> pool;
};

Renderer::Renderer(int num_threads) : impl_(std::make_unique<Impl>(num_threads)) {}
Renderer::~Renderer() = default;

int Renderer::NumBodies() const { return static_cast<int>(impl_->data.bodies.size()); }

double Renderer::BodyEquivalentRadiusM(int body) const {
  const SceneData& data = impl_->data;
  return data.meshes[data.bodies.at(static_cast<std::size_t>(body)).mesh_index].equivalent_radius_m;
}

double Renderer::BodyExtentRadiusM(int body) const {
  return impl_->data.bodies.at(static_cast<std::size_t>(body)).extent_radius_m;
}
int Renderer::NumMeshes() const { return static_cast<int>(impl_->data.meshes.size()); }
void Renderer::SetSkipEmptyTiles(bool skip) { impl_->data.skip_empty_tiles = skip; }
void Renderer::SetPacketRays(bool packets) { impl_->data.packet_rays = packets; }

int Renderer::AddBody(std::shared_ptr<const TriangleMesh> mesh,
                      const ReflectanceDesc& material,
                      int pass_index,
                      const std::string& name) {
  if (!mesh || mesh->NumFaces() == 0) throw InputError("body '" + name + "': empty mesh");
  SceneData& data = impl_->Changing();
  BodyEntry body;
  body.name = name;
  body.model = CreateReflectanceModel(material);
  body.mesh_index = impl_->MeshIndex(mesh);
  body.extent_radius_m = data.meshes[body.mesh_index].bounding_radius_m;
  body.pass_index = pass_index;
  const unsigned id = static_cast<unsigned>(data.bodies.size());
  body.instance_id = static_cast<unsigned>(data.instances.size());
  data.instances.push_back(InstanceRef{static_cast<int>(id), -1, body.mesh_index});
  data.bodies.push_back(std::move(body));
  return static_cast<int>(id);
}

int Renderer::AddBody(std::shared_ptr<const TriangleMesh> mesh, const BodyDesc& body) {
  std::optional<Texture> texture;
  double mean_factor = 1.0;
  std::optional<TextureDesc> albedo_map = body.albedo_map;
  // A glTF shape's base-colour texture, unless the Body names its own map or declines it.
  if (!albedo_map && body.shape.kind == ShapeDesc::Kind::kFile && IsGltfFile(body.shape.file) &&
      body.shape.gltf_base_color && mesh->HasTexcoords()) {
    cv::Mat base_color = LoadGltfBaseColor(body.shape.file);
    if (!base_color.empty()) {
      texture = Texture(std::move(base_color));
      albedo_map = TextureDesc{body.shape.file, TextureDesc::Mapping::kUv, 1.0, true};
    }
  }
  if (albedo_map) {
    const TextureDesc& map = *albedo_map;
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
    if (!texture) texture = Texture::Load(map.file);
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
  BodyEntry& entry = impl_->data.bodies[static_cast<std::size_t>(id)];
  MeshEntry& mesh_entry = impl_->data.meshes[entry.mesh_index];
  entry.texture = std::move(texture);
  if (albedo_map) entry.texture_desc = *albedo_map;
  entry.mean_texture_factor = mean_factor;
  entry.smooth_normals = body.shape.smooth_normals || body.shape.auto_smooth_normals;
  entry.auto_smooth_normals = body.shape.auto_smooth_normals;
  entry.smooth_above_facet_px = body.shape.smooth_above_facet_px;
  entry.mean_facet_m = MeanFacetSize(*mesh_entry.mesh);
  if (entry.smooth_normals && mesh_entry.vertex_normals.empty()) {
    mesh_entry.vertex_normals = VertexNormals(*mesh_entry.mesh);
  }
  if (body.detail) {
    entry.detail = std::make_unique<SurfaceHeight>(*body.detail, body.name, entry.mean_facet_m);
    entry.detail_edges = BuildMeshEdges(*mesh_entry.mesh);
    if (mesh_entry.vertex_normals.empty())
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
  SceneData& data = impl.Changing();
  BodyEntry& body = data.bodies[static_cast<std::size_t>(body_index)];
  std::vector<std::size_t> rock_meshes;
  for (const auto& rock : boulders.rocks) {
    if (!rock || rock->NumFaces() == 0) throw InputError("body '" + body.name + "': empty rock");
    rock_meshes.push_back(impl.MeshIndex(rock));
    MeshEntry& entry = data.meshes[rock_meshes.back()];
    if ((body.smooth_normals || body.detail) && entry.vertex_normals.empty())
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
        boulder.position_m.norm() + boulder.diameter_m * data.meshes[mesh_index].bounding_radius_m);
    body.boulder_instance_ids.push_back(static_cast<unsigned>(data.instances.size()));
    data.instances.push_back(
        InstanceRef{body_index, static_cast<int>(body.boulders.size()), mesh_index});
    body.boulders.push_back(boulder);
  }
  for (const Crater& crater : craters) {
    body.crater_index.Insert(static_cast<int>(body.craters.size()),
                             crater.centre_m,
                             0.5 * crater.diameter_m * (1.0 + kRimHalfWidth));
    body.craters.push_back(crater);
  }
}

int Renderer::NumBoulders(int body) const {
  return static_cast<int>(impl_->data.bodies.at(static_cast<std::size_t>(body)).boulders.size());
}

RenderedFrame Renderer::Render(const SceneDesc& scene, const GeometrySample& sample) const {
  const InstantRender instant = [this](const SceneDesc& at, const GeometrySample& poses) {
    std::unique_ptr<FrameContext> context = impl_->Acquire();
    RenderedFrame frame = FrameTracer(impl_->data, *context).Render(at, poses);
    impl_->Release(std::move(context));  // not on an exception: a context mid-frame is dropped
    return frame;
  };
  RenderedFrame frame;
  if (NeedsTimeIntegration(scene, sample)) {
    std::vector<double> body_radii_m;
    for (const BodyEntry& body : impl_->data.bodies) body_radii_m.push_back(body.extent_radius_m);
    frame = RenderExposure(scene, sample, body_radii_m, instant);
  } else {
    frame = instant(scene, sample);
  }
  if (scene.optics.HasPsf()) {
    // After the point sources are deposited: a sub-pixel body or star is spread like the rest.
    const auto start = std::chrono::steady_clock::now();
    frame.radiance = PsfOperator(scene.optics, scene.camera).Apply(frame.radiance);
    frame.stats.seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // Readout after the optics: the smear of the image the focal plane holds.
  if (scene.exposure) AddFrameTransferSmear(*scene.exposure, frame.radiance);
  return frame;
}

bool Renderer::HasDetail() const {
  for (const BodyEntry& body : impl_->data.bodies)
    if (body.detail) return true;
  return false;
}

RenderStats Renderer::HoldDetail(const SceneDesc& frame_scene, const GeometrySample& frame_sample) {
  ReleaseHeldDetail();
  std::unique_ptr<FrameContext> context = impl_->Acquire();
  const auto [triangles, seconds] =
      FrameTracer(impl_->data, *context).Place(frame_scene, frame_sample);
  SceneData& data = impl_->data;
  data.held_detail = context->amplified;
  data.held_detail_features = context->amplified_features;
  data.holding_detail = true;
  impl_->Release(std::move(context));
  RenderStats stats;
  stats.amplified_triangles = triangles;
  stats.amplify_seconds = seconds;
  return stats;
}

void Renderer::ReleaseHeldDetail() {
  SceneData& data = impl_->data;
  data.holding_detail = false;
  data.held_detail.clear();
  data.held_detail_features.clear();
}

}  // namespace celestim
