// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Internal to render/ (not a public header): the parts of the renderer and how they share work.
//
//   SceneData     what AddBody / AddSurfaceFeatures build: one BVH per mesh, the bodies, the
//                 table of instances. Read-only while rendering.
//   FrameContext  what one Render call writes: the top-level scene of camera-frame instances
//                 and the per-pixel label records. The renderer keeps a pool of them, so calls
//                 from several threads each trace their own (renderer.cpp).
//   FrameTracer   one Render call: places the bodies for the sample, culls empty tiles, traces
//                 camera, shadow and bounce rays, deposits point sources (frame_tracer.cpp), and
//                 resolves the label maps and the L1 record (label_writers.cpp).

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/frames.h"
#include "core/mesh.h"
#include "core/model_features.h"
#include "core/model_spatial.h"
#include "core/scene_description.h"
#include "render/embree_handles.h"
#include "render/photometry.h"
#include "render/renderer.h"
#include "render/sampling.h"
#include "render/surface_detail.h"
#include "render/texture.h"

namespace celestim::render_detail {

// Embree reports errors through a callback; keep the last message so that the failing call can
// be turned into an exception at this boundary.
struct EmbreeErrorSink {
  std::mutex mutex;
  std::string last_message;
};

// Bounce-ray origins (camera frame) are offset along the normal by this fraction of the largest
// coordinate magnitude involved: float32 rounding of the hit point and of the instance transform
// is about 6e-8 of those magnitudes, so 2^-18 ≈ 3.8e-6 clears it with a wide margin. Shadow rays
// do not use it: they are traced in the frame of each body they may meet (FrameTracer::SunHidden),
// where the offset is a few float steps of the body's size, whatever the range.
constexpr double kRelativeRayOffset = 1.0 / (1 << 18);

struct MeshEntry {
  std::shared_ptr<const TriangleMesh> mesh;
  EmbreeScene scene;  // the mesh's BVH, shared by every instance of it
  double bounding_radius_m = 0;
  double equivalent_radius_m = 0;               // radius of the sphere of the same volume
  std::vector<Eigen::Vector3f> vertex_normals;  // built when a body shades smoothly
  // Vertices are relative to this point of the body frame (an amplified surface's origin near
  // the camera; zero for a model's mesh).
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  // Each face's unit normal in the mesh frame, formed in double from the float vertices as
  // FaceNormalInMesh does (empty: formed per hit, as for an amplified surface,
  // which lives one frame).
  std::vector<Eigen::Vector3d> face_normals;
};

// The unit normal of face `face_index` of `mesh`, formed in double from its float vertices.
Eigen::Vector3d FaceNormalInMesh(const TriangleMesh& mesh, unsigned face_index);
// Every face's (MeshEntry::face_normals).
std::vector<Eigen::Vector3d> FaceNormals(const TriangleMesh& mesh);

// Area-weighted sum of the faces' normals at each vertex, normalised.
std::vector<Eigen::Vector3f> VertexNormals(const TriangleMesh& mesh);

struct BodyEntry {
  std::string name;
  std::size_t mesh_index = 0;
  std::unique_ptr<ReflectanceModel> model;
  // Disk-integrated intensity for point sources: built when first needed, once, by whichever
  // render call needs it first (renders may run concurrently).
  struct LazySphereIntensity {
    std::once_flag once;
    std::unique_ptr<SphereIntensityTable> table;
  };
  std::unique_ptr<LazySphereIntensity> sphere_intensity = std::make_unique<LazySphereIntensity>();
  int pass_index = 0;
  unsigned instance_id = 0;     // the surface's instance id in every frame context
  bool smooth_normals = false;  // vertex normals are built (always, or when auto chooses them)
  // Per frame: smooth when mean_facet_m projects larger than smooth_above_facet_px at the body's
  // nearest point (ShapeDesc::auto_smooth_normals).
  bool auto_smooth_normals = false;
  double smooth_above_facet_px = 0;
  double mean_facet_m = 0;         // edge of the equilateral triangle of the mean face area
  std::optional<Texture> texture;  // albedo map, when the body has one
  cv::Mat label_map;               // class_texture label source (CV_32SC1), when given
  bool label_map_longitude_from_zero = true;
  std::vector<int> group_classes;  // class value per mesh group, for the class_group label
  TextureDesc texture_desc;
  double mean_texture_factor = 1.0;  // what a point source uses in place of the map
  // Generated bodies: boulders (one Embree instance each, of a shared rock mesh) and craters.
  std::vector<Boulder> boulders;
  std::vector<unsigned> boulder_instance_ids;  // per boulder, its instance id
  std::vector<Crater> craters;
  SphereIndex crater_index;  // craters by rim radius, for the crater_rim label
  // Radius about the body origin of a sphere holding its surface and every boulder: camera rays
  // outside the cone it subtends cannot hit the body.
  double extent_radius_m = 0;
  // Sub-facet detail (BodyDesc::detail): the height function and the model's edges; the
  // amplified surface itself is built per frame (FrameContext::amplified).
  std::unique_ptr<SurfaceHeight> detail;
  MeshEdges detail_edges;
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
  bool smooth_normals = false;    // shade with interpolated normals in this frame
  double extent_radius_m = 0;     // BodyEntry::extent_radius_m, or the amplified surface's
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

// The intersect contexts of one image tile: coherent for its primary rays, plain for the rest.
struct TileContexts {
  TileContexts() {
    rtcInitIntersectContext(&primary);
    primary.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcInitIntersectContext(&secondary);
  }
  RTCIntersectContext primary, secondary;
};

// What adaptive sampling did in a frame (render/adaptive_sampling.cpp).
struct AdaptiveCounts {
  std::size_t hit_pixels = 0;
  std::size_t refined_pixels = 0;  // sampled beyond the pixel centre
  std::size_t not_converged = 0;   // stopped at max_samples_per_pixel above the target
  std::array<std::size_t, 16> pixels_stopping_at_level{};  // level L: (4 · 2^L)² samples
};

RTCRayHit MakeRayHit(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir);

// What AddBody / AddSurfaceFeatures build; read-only while rendering.
struct SceneData {
  explicit SceneData(int num_threads);
  SceneData(const SceneData&) = delete;
  SceneData& operator=(const SceneData&) = delete;

  // Throws with Embree's last message when the previous call failed.
  void Check(const char* call) const;

  mutable EmbreeErrorSink errors;  // written by Embree's callback from any thread
  EmbreeDevice device;
  std::vector<MeshEntry> meshes;
  std::vector<BodyEntry> bodies;
  std::vector<InstanceRef> instances;  // by instance id, the same in every frame context
  mutable tbb::task_arena arena;       // Render's parallel loops; shared by concurrent calls
  bool skip_empty_tiles = true;
  bool packet_rays = true;  // one-sample frames trace their centre rays 16 at a time
  // Sub-facet detail held for a line-scan frame (Renderer::HoldDetail): per body, the surface
  // built once for the whole frame (null: none) and its vertices' features, which every Render
  // uses instead of building its own while `holding_detail`.
  bool holding_detail = false;
  std::vector<std::shared_ptr<const MeshEntry>> held_detail;
  std::vector<std::shared_ptr<const std::vector<DetailFeature>>> held_detail_features;
};

// What one Render call writes: a top-level scene with one instance per InstanceRef (ids as in
// SceneData::instances) and the per-pixel label records, kept between the calls that reuse it.
struct FrameContext {
  explicit FrameContext(const SceneData& data);
  EmbreeScene top;
  std::vector<EmbreeGeometry> instances;
  std::vector<PixelRecord> record_buffer;
  // Per body: its boulders in the body frame (instance id = boulder index; null for a body
  // without), for shadow rays traced in that frame. Their transforms never change, so they are
  // built once with the context.
  std::vector<EmbreeScene> boulder_scenes;
  std::vector<EmbreeGeometry> boulder_scene_instances;
  // Per body: its amplified surface in this frame (sub-facet detail), or none; shared with
  // SceneData::held_detail while a line-scan frame holds one.
  std::vector<std::shared_ptr<const MeshEntry>> amplified;
  std::vector<std::shared_ptr<const std::vector<DetailFeature>>> amplified_features;  // per vertex
  // The pixel-centre ray directions (camera frame, unit, row-major) of `directions_camera`,
  // kept while frames use the same camera model.
  std::vector<Eigen::Vector3d> centre_directions;
  std::optional<CameraModel> directions_camera;
  // Per reach of the samples beyond their pixel, per tile of the fixed grid
  // (FrameTracer::ForEachTile): the cone of directions its rays take, for `tile_cones_camera`.
  std::map<double, std::vector<DirectionCone>> tile_cones;
  std::optional<CameraModel> tile_cones_camera;
};

// A BVH of `mesh`'s triangles on `data`'s device (robust traversal, context filters allowed).
RTCScene BuildTriangleScene(const SceneData& data,
                            const TriangleMesh& mesh,
                            RTCBuildQuality quality);

// One Render call (see the file comment).
class FrameTracer {
 public:
  FrameTracer(const SceneData& data, FrameContext& context);
  RenderedFrame Render(const SceneDesc& scene, const GeometrySample& sample);
  // Places the bodies for `sample` as Render does (building their sub-facet detail for the view
  // of `scene`'s camera) without tracing: the context's amplified surfaces are then that view's.
  // Returns the amplified triangles and the seconds building them.
  std::pair<std::size_t, double> Place(const SceneDesc& scene, const GeometrySample& sample) {
    PlaceBodies(scene, sample);
    return {amplified_triangles, amplify_seconds};
  }

 private:
  // ---- Frame set-up --------------------------------------------------------------------------
  void PlaceBodies(const SceneDesc& frame_scene, const GeometrySample& sample);
  // The image's kTilePx² tiles on a fixed grid (the last column and row of tiles may be
  // narrower), in parallel with a fixed partition: every run traces the same rays in the same
  // tiles (and packets). `work(tile_index, tile)`.
  template <typename Work>
  void ForEachTile(Work&& work) const {
    const int width = scene->camera.width(), height = scene->camera.height();
    const int tiles_x = (width + kTilePx - 1) / kTilePx, tiles_y = (height + kTilePx - 1) / kTilePx;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int t = range.begin(); t < range.end(); ++t) {
            const int row0 = (t / tiles_x) * kTilePx, col0 = (t % tiles_x) * kTilePx;
            work(static_cast<std::size_t>(t),
                 tbb::blocked_range2d<int>(row0,
                                           std::min(row0 + kTilePx, height),
                                           kTilePx,
                                           col0,
                                           std::min(col0 + kTilePx, width),
                                           kTilePx));
          }
        },
        tbb::simple_partitioner());
  }
  // Whether the rays of grid tile `tile_index`, with samples reaching `reach_px` beyond the
  // pixel, may meet a body: its cone (cached per camera model and reach, CacheTileCones) against
  // the bodies'.
  bool TileMayHit(std::size_t tile_index, double reach_px) const;
  // Fills FrameContext::tile_cones for this frame's camera and `reach_px` unless they are held.
  void CacheTileCones(double reach_px);

  // ---- Empty tiles ---------------------------------------------------------------------------
  // Most pixels of a far body's image see only sky; a tile whose rays cannot meet any body's
  // bounding sphere is left black without tracing a ray (its label records stay background).
  // The directions of the rays that can hit each resolved body: the cone around its centre
  // whose half-angle is asin(R / d). Empty when some body's sphere holds the camera (every
  // direction may then hit), which ResolvedBodyCones reports by returning false.
  bool ResolvedBodyCones(std::vector<DirectionCone>& cones) const;
  // Whether a ray through the pixel rectangle [x0, x1] × [y0, y1] can meet a body of `cones`.
  // The rectangle's directions lie within the largest angle, from the direction of its centre,
  // of its boundary (the camera map is continuous and one-to-one), sampled every pixel; two
  // pixels' angle more covers the boundary between samples.
  static DirectionCone RectCone(
      const CameraModel& camera, double x0, double y0, double x1, double y1);
  static bool ConeMayHit(const DirectionCone& rect, const std::vector<DirectionCone>& cones);
  static double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  static double ProjectedDiameterPx(const CameraModel& camera, double range_m, double radius_m);
  void SetInstance(std::size_t b, const BodyInCamera& p);
  static void SetTransform(RTCGeometry instance,
                           const Eigen::Matrix3d& rotation,
                           const Eigen::Vector3d& translation);
  // Each boulder: camera_from_body ∘ (position, diameter · orientation), formed in double.
  void SetBoulderInstances(std::size_t b, const BodyInCamera& p);
  // Rotation from an instance's mesh frame to the body frame (identity for a surface).
  Eigen::Matrix3d BodyFromMeshRotation(const SurfaceHit& hit) const;
  const TriangleMesh& HitMesh(const SurfaceHit& hit) const;
  // Body b's surface in this frame: its amplified surface, else its model's mesh.
  const MeshEntry& SurfaceOf(std::size_t b) const;
  // The mesh an instance traces: a boulder's rock, or its body's surface in this frame.
  const MeshEntry& InstanceMesh(const SurfaceHit& hit) const;
  // Builds body b's amplified surface for this frame (or drops last frame's when the camera
  // resolves nothing finer than its facets).
  void AmplifyBody(std::size_t b, BodyInCamera& p);
  static DetailView DetailViewOf(const CameraModel& camera, const RigidTransform& body_from_camera);
  // Geometric and shading normals of a hit in the camera frame.
  void SetHitNormals(SurfaceHit& hit) const;
  // The camera is inside a closed body when rays from it leave through the inside of the
  // surface; three directions vote so that a ray grazing an edge cannot decide alone.
  void CheckCameraOutside(std::size_t b);

  // ---- Tracing -------------------------------------------------------------------------------
  bool Intersect(const Eigen::Vector3d& origin,
                 const Eigen::Vector3d& dir,
                 RTCIntersectContext& context,
                 SurfaceHit& hit) const;
  bool Occluded(const Eigen::Vector3d& origin,
                const Eigen::Vector3d& dir,
                RTCIntersectContext& context) const;
  // The factor on I/F at a hit: the albedo map's and the sub-facet detail's (1 without either).
  double TextureFactor(const SurfaceHit& hit) const;
  double DetailAlbedoFactor(const SurfaceHit& hit) const;
  double MapFactor(const SurfaceHit& hit) const;
  // Where bounce rays leave a surface (camera frame).
  Eigen::Vector3d OffsetOrigin(const SurfaceHit& hit) const;
  // Whether the Sun in unit direction `sun` (camera frame) is hidden from `hit`. Every ray is
  // traced in the frame of the geometry it may meet, from the exact (double) hit point, so that
  // float rounding is relative to that geometry's size, never to the camera range: the hit's own
  // boulder in its mesh frame, its body's surface and other boulders in the body frame, and each
  // other body whose extent sphere the ray meets in that body's frame (an unresolved one as the
  // sphere of its volume).
  // `surface_occluded`: the body-surface test (SurfaceShadowRay) already traced, e.g. in a packet.
  bool SunHidden(const SurfaceHit& hit,
                 const Eigen::Vector3d& sun,
                 std::optional<bool> surface_occluded = std::nullopt) const;
  // The ray SunHidden traces against the hit's body surface: in the body frame, from the exact
  // point raised off its face (relative to the surface's origin).
  struct ShadowRay {
    RTCScene scene = nullptr;
    Eigen::Vector3d origin, dir;
  };
  ShadowRay SurfaceShadowRay(const SurfaceHit& hit, const Eigen::Vector3d& sun) const;
  // A ray from `point_in_body` (body frame of `b`, exact) along unit `dir_in_body` meets body b's
  // surface (origin raised by `raise_m` along `normal_in_body`) or one of its boulders other than
  // `skipped_boulder` (−1: none).
  bool OccludedInBody(std::size_t b,
                      const Eigen::Vector3d& point_in_body,
                      const Eigen::Vector3d& dir_in_body,
                      const Eigen::Vector3d& normal_in_body,
                      double raise_m,
                      int skipped_boulder,
                      std::optional<bool> surface_occluded = std::nullopt) const;
  // Vertex normals interpolated at the hit (bodies with smooth_normals), in the mesh's frame.
  Eigen::Vector3d ShadingNormalInMesh(const SurfaceHit& hit) const;
  // The hit point in the body frame, from the barycentric coordinates (exact, double).
  Eigen::Vector3d PointInBody(const SurfaceHit& hit) const;
  // Radiance scattered by `hit` towards unit `to_viewer` under direct sunlight.
  // `depth` numbers the path vertex (0: the camera ray's hit), so each gets its own strata.
  double DirectRadiance(const SurfaceHit& hit,
                        const Eigen::Vector3d& to_viewer,
                        const SampleIndex& index,
                        int depth,
                        SampleStream& stream,
                        RayCounts& counts,
                        bool* sun_visible = nullptr,
                        std::optional<bool> surface_occluded = std::nullopt) const;
  // Radiance along one camera ray (direct light plus `bounces` diffuse inter-reflections).
  double TraceCameraRay(const Eigen::Vector3d& dir,
                        const SampleIndex& index,
                        SampleStream& stream,
                        RTCIntersectContext& primary_context,
                        RTCIntersectContext& context,
                        RayCounts& counts,
                        bool& hit_any,
                        PixelRecord* record = nullptr) const;
  // The rest of TraceCameraRay once the camera ray (unit `dir`) has met `hit`.
  double ShadeCameraHit(SurfaceHit hit,
                        const Eigen::Vector3d& dir,
                        const SampleIndex& index,
                        SampleStream& stream,
                        RTCIntersectContext& context,
                        RayCounts& counts,
                        PixelRecord* record,
                        std::optional<bool> surface_occluded) const;
  // Fills `hit` from Embree's answer for a ray from `origin` along `dir`.
  void CompleteHit(unsigned instance,
                   unsigned face,
                   float u,
                   float v,
                   float tfar,
                   const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& dir,
                   SurfaceHit& hit) const;
  // How Render samples a pixel: side² stratified samples (the centre alone when centre_only),
  // spread over footprint_px, Gaussian weights exp(−r² · inv_two_sigma2) with a Gaussian filter.
  struct PixelSampling {
    int side = 1;
    bool centre_only = true;
    double footprint_px = 1, inv_two_sigma2 = 0;
  };
  // The samples of `tile`'s pixels, 16 pixels (4 × 4) at a time: sample s of each in a packet of
  // primary rays, then the body-surface shadow rays of their lit hits in a packet, the rest of
  // the shading per ray. Gives the image (and records, centre-only) of the single-ray loop.
  void TracePixelPackets(const tbb::blocked_range2d<int>& tile,
                         const PixelSampling& sampling,
                         cv::Mat& radiance,
                         TileContexts& contexts,
                         RayCounts& counts,
                         std::size_t& tile_hits,
                         std::vector<PixelRecord>* records) const;
  // Sample s (of sampling.side², not the centre-only case) of pixel (col, row): its jittered
  // position in its stratum, drawn from `stream`, gives its ray direction and filter weight.
  void StratifiedSample(int col,
                        int row,
                        int s,
                        const PixelSampling& sampling,
                        SampleStream& stream,
                        Eigen::Vector3d& dir,
                        double& weight) const;
  // What TracePixelPackets does, every ray on its own (Renderer::SetPacketRays(false)).
  void TracePixelsOneByOne(const tbb::blocked_range2d<int>& tile,
                           const PixelSampling& sampling,
                           cv::Mat& radiance,
                           TileContexts& contexts,
                           RayCounts& counts,
                           std::size_t& tile_hits,
                           std::vector<PixelRecord>* records) const;
  // One camera ray of a packet: its unit direction (from the camera), sample, stream and record
  // (may be null) as TraceCameraRay takes them; `value` (its radiance, 0 for a miss) and `hit`
  // are the packet's answers.
  // No default member values: a packet's lanes are declared per sample in the hot loop, and
  // zeroing them cost more than the misses' rays. The caller sets dir, index, stream (and
  // pixel_index where stream is null) and record; TraceCameraPacket sets value and hit.
  struct CameraRayLane {
    Eigen::Vector3d dir;
    SampleIndex index;
    // The sample's stream; null: SampleStream(seed, pixel_index, index.sample), made only when
    // the ray hits (a centre ray draws nothing before).
    SampleStream* stream;
    std::uint64_t pixel_index;
    PixelRecord* record;
    double value;
    bool hit;
  };
  // lanes[0, count) (count ≤ 16) as one packet: the primary rays, then the body-surface shadow
  // rays of their lit hits (SurfaceShadowPacket), the rest of each ray's shading on its own.
  // Each lane gets what TraceCameraRay would return.
  void TraceCameraPacket(CameraRayLane* lanes,
                         int count,
                         TileContexts& contexts,
                         RayCounts& counts) const;
  void SurfaceShadowPacket(const SurfaceHit (&hits)[16],
                           const bool (&candidate)[16],
                           const Eigen::Vector3d (&dirs)[16],
                           std::optional<bool> (&surface_occluded)[16]) const;
  // The centre direction of pixel (col, row), from the context's cache.
  const Eigen::Vector3d& CentreDirection(int col, int row) const {
    return context_.centre_directions[static_cast<std::size_t>(row) *
                                          static_cast<std::size_t>(scene->camera.width()) +
                                      static_cast<std::size_t>(col)];
  }
  void CacheCentreDirections();
  // A face's unit normal in its mesh's frame (precomputed where the mesh keeps them).
  static Eigen::Vector3d FaceNormal(const MeshEntry& mesh, unsigned face_index);

  // ---- Labels --------------------------------------------------------------------------------
  SurfaceHit HitFromRecord(const PixelRecord& r, const Eigen::Vector3d& dir) const;
  // The rock or crater under a record's hit on an amplified surface (its face's corner of
  // largest barycentric weight); null elsewhere.
  const DetailFeature* AmplifiedFeature(const PixelRecord& r) const;
  // One centre ray per pixel (and a shadow ray where `need_lit`), in parallel.
  void TraceLabelRays(bool need_lit, RayCounts& counts, std::vector<PixelRecord>& records);
  // Sizes the per-pixel record buffer, kept from frame to frame: allocating 28 bytes a pixel
  // anew would page-fault tens of megabytes per frame. Each tile resets its own part.
  void SizeRecords(std::size_t pixels);
  static void ResetRecords(const tbb::blocked_range2d<int>& tile,
                           int width,
                           std::vector<PixelRecord>& records);
  void ComputeLabelMaps(const std::set<std::string>& wanted,
                        const std::vector<PixelRecord>& records,
                        RenderedFrame& frame);
  static nlohmann::json Angle(double rad);
  nlohmann::json CameraJson(const Pose& camera_pose) const;
  // Per-body L1 record; `records` gives the bounding boxes and pixel counts.
  nlohmann::json BodyL1(std::size_t b,
                        const Pose& body_pose,
                        const std::vector<PixelRecord>& records);
  nlohmann::json ComputeL1(const GeometrySample& sample,
                           const cv::Mat& radiance,
                           const std::vector<PixelRecord>& records);

  // ---- Point sources -------------------------------------------------------------------------
  // Deposits an unresolved body's flux at its projected centre, split bilinearly over the four
  // nearest pixel centres; a resolved body in front of it hides it.
  // What multiplies an unresolved body's uniform, unshadowed disk-integrated flux: the share of
  // it, weighted by where the flux comes from, that the albedo map and other bodies' shadows
  // leave (the map's mean with neither).
  double PointSourceFactor(std::size_t b) const;
  bool ShadowedByAPointBody(std::size_t b,
                            const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& sun) const;
  void DepositPointSource(std::size_t b, cv::Mat& radiance);
  // Adaptive sampling (RenderSettings::error_target) of the whole image into `radiance`.
  void TraceAdaptive(cv::Mat& radiance, RayCounts& totals, AdaptiveCounts& adaptive);
  bool NeedsRefinement(const cv::Mat& centre,
                       const std::vector<int>& keys,
                       int col,
                       int row,
                       double threshold_scale) const;
  // The scene's stars on the image, hidden where a resolved body is in front; their L1 record
  // when `l1` is not null.
  void DepositStars(const GeometrySample& sample, cv::Mat& radiance, nlohmann::json* l1);

  const SceneData& data_;
  FrameContext& context_;
  // The scene data under the names the tracing code reads.
  const std::vector<MeshEntry>& meshes;
  const std::vector<BodyEntry>& bodies;
  const std::vector<InstanceRef>& instances;
  tbb::task_arena& arena;
  RTCScene top;
  std::vector<PixelRecord>& record_buffer;  // what each pixel's centre ray met (labels)

  // This call's frame.
  const SceneDesc* scene = nullptr;
  std::vector<BodyInCamera> placed;
  std::vector<DirectionCone> body_cones;
  bool cull_tiles = false;  // body_cones bound every body this frame
  std::size_t amplified_triangles = 0;
  double amplify_seconds = 0;
};

}  // namespace celestim::render_detail
