// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Sub-facet detail: a body's shape model amplified, per frame, where the camera resolves finer
// than its facets (docs/config.md, "Sub-facet detail").
//
//   SurfaceHeight   the height added along the surface normal at a point of the model's surface:
//                   fractal relief, craters and half-buried angular rocks. A function of the body,
//                   the seed and the point alone (hashes of lattice cells of the body frame), so
//                   a surface point gets the same detail in every frame, shard, run and view.
//                   The view only decides which scales are left out: those under twice the
//                   vertex spacing at that point, faded in between two and four.
//   AmplifySurface  splits each face, recursively, where an edge is longer than 1.4 vertex
//                   spacings at its range (edges then average one spacing) and in view (an edge
//                   split in two, three or four pieces), then displaces the vertices. Whether a
//                   segment of a model edge is split depends on that segment alone, and both faces
//                   place its points from the edge's endpoints, so the surface has no crack where
//                   refinement changes.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/surface_detail_desc.h"

namespace celestim {

// Which feature lies under a surface point (for labels): none, or a rock or crater by id.
struct DetailFeature {
  enum class Kind : std::uint8_t { kNone, kBoulder, kCrater };
  Kind kind = Kind::kNone;
  bool prominent = false;    // a rock of at least half its population's largest diameter
  std::uint64_t id = 0;      // the same for every point of the feature, in every frame
  std::uint64_t rim_id = 0;  // the smallest crater whose rim band (±10 % of its radius) holds it
};

// The 16-bit label value of an amplified rock or crater: 32768 + (id mod 32767), so they never
// meet a generated body's numbering (which starts at 1); two features may share one (1 in 32767).
inline std::uint16_t DetailLabelValue(std::uint64_t id) {
  return static_cast<std::uint16_t>(32768u + id % 32767u);
}

class SurfaceHeight {
 public:
  // `body_key` names the body (its name); `mean_facet_m` is the model's facet size, the default
  // longest scale of detail.
  SurfaceHeight(const SurfaceDetailDesc& desc, const std::string& body_key, double mean_facet_m);

  // Height (metres, along `normal`) at `point` of the model's surface (body frame), keeping the
  // scales of at least twice `spacing_m`. `feature`, when given, receives the rock or crater the
  // point lies on.
  double Height(const Eigen::Vector3d& point,
                const Eigen::Vector3d& normal,
                double spacing_m,
                DetailFeature* feature = nullptr) const;
  // A generous estimate of |Height| (three standard deviations of each relief octave, the
  // largest crater and rock), for view margins; not a strict bound.
  double MaxAbsHeight() const { return max_abs_height_m_; }
  // The factor on I/F at `point` (AlbedoVariationDesc), keeping the scales of at least two
  // `footprint_m` (the pixel's footprint there); `feature` is the point's rock, if any.
  double AlbedoFactor(const Eigen::Vector3d& point,
                      double footprint_m,
                      const DetailFeature* feature) const;
  bool VariesAlbedo() const { return desc_.albedo.rms > 0 || desc_.albedo.rock_rms > 0; }
  // The smallest scale any component has (relief octave or feature diameter), metres; the
  // tessellation need not go finer than half of it.
  double FinestScale() const { return finest_scale_m_; }
  const SurfaceDetailDesc& desc() const { return desc_; }

 private:
  struct Octave {
    double wavelength_m;
    double rms_m;
    Eigen::Matrix3d rotation;  // decorrelates the lattices of successive octaves
    std::uint64_t key;
  };
  struct SizeBin {
    double min_diameter_m, max_diameter_m;
    double cell_m;         // lattice cell edge of the candidate centres
    double mean_per_cell;  // Poisson mean of candidates per cell
    double exp_minus_mean;
    std::uint64_t key;
    double min_pow = 1, max_pow = 1;  // the diameter bounds to the power −slope
  };
  struct CraterState {
    double height = 0;
    DetailFeature* feature = nullptr;
    double inner_diameter = std::numeric_limits<double>::infinity();
    double rim_diameter = std::numeric_limits<double>::infinity();
  };
  double Relief(const Eigen::Vector3d& point, double spacing_m) const;
  void AddCrater(std::uint64_t id,
                 const Eigen::Vector3d& centre,
                 const SizeBin& bin,
                 const Eigen::Vector3d& point,
                 const Eigen::Vector3d& normal,
                 double spacing_m,
                 CraterState& state) const;
  double RockHeight(std::uint64_t id,
                    const Eigen::Vector3d& centre,
                    const SizeBin& bin,
                    const Eigen::Vector3d& point,
                    const Eigen::Vector3d& normal,
                    double* diameter_out) const;
  double Craters(const Eigen::Vector3d& point,
                 const Eigen::Vector3d& normal,
                 double spacing_m,
                 DetailFeature* feature) const;
  double Rocks(const Eigen::Vector3d& point,
               const Eigen::Vector3d& normal,
               double spacing_m,
               DetailFeature* feature) const;

  SurfaceDetailDesc desc_;
  std::uint64_t body_seed_ = 0;
  std::vector<Octave> octaves_;         // longest first
  std::vector<Octave> albedo_octaves_;  // longest first, rms_m relative (sum of squares 1)
  std::vector<SizeBin> crater_bins_, rock_bins_;
  double max_abs_height_m_ = 0;
  double finest_scale_m_ = 0;
};

// What decides the level of detail: the camera in the body frame and the field of view, a
// pyramid of planes through the camera (inward unit normals, each widened by an angle whose sine
// is its margin: a distorted image edge bulges past its plane), or, without planes, a cone.
struct DetailView {
  Eigen::Vector3d camera_in_body = Eigen::Vector3d::Zero();
  double pixel_angle_rad = 1e-3;  // angular size of a pixel
  std::vector<Eigen::Vector3d> side_normals;
  std::vector<double> side_margins;
  Eigen::Vector3d axis_in_body = Eigen::Vector3d::UnitZ();  // the cone, without planes
  double half_angle_rad = 0.5;
  // Whether the sphere (centre, radius) meets the field of view.
  bool SeesSphere(const Eigen::Vector3d& centre, double radius) const;
};

// Per body, once: the mesh's edges, and each face's three edges (AB, AC, BC).
struct MeshEdges {
  std::vector<std::array<int, 2>> edges;       // (lower, higher) vertex index
  std::vector<std::array<int, 3>> face_edges;  // edge of (v0, v1), (v0, v2), (v1, v2)
};
MeshEdges BuildMeshEdges(const TriangleMesh& mesh);

// The amplified surface of one frame. Vertices are relative to `origin_m` (body frame), a
// surface point near the camera, so that float vertices keep their precision close up.
struct AmplifiedSurface {
  std::shared_ptr<TriangleMesh> mesh;
  std::vector<Eigen::Vector3f> vertex_normals;  // area-weighted, over the whole surface
  std::vector<unsigned> base_face;              // the model's face each face lies on
  std::vector<DetailFeature> vertex_features;   // what each vertex lies on (labels)
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  double bounding_radius_m = 0;  // about the body origin, of the displaced vertices
  double spacing_scale = 1.0;    // > 1 when max_triangles made the spacing coarser
  bool refined = false;          // some face was split
  double triangles_per_face = 1.0;
};

// Tessellates and displaces `base` (with its vertex normals) for `view`.
AmplifiedSurface AmplifySurface(const TriangleMesh& base,
                                const std::vector<Eigen::Vector3f>& base_normals,
                                const MeshEdges& edges,
                                const SurfaceHeight& height,
                                const DetailView& view);

}  // namespace celestim
