// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

#include "core/errors.h"

namespace celestim {
namespace {

// A face this much smaller than the body's squared size is a numerical sliver, not a feature:
// it adds nothing to the image and breaks normals, so it is dropped. Real shape models have
// faces ~1e-7 of the squared radius even at 100 million faces.
constexpr double kDegenerateAreaFraction = 1e-12;

bool IsFinite(const Eigen::Vector3f& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

void CheckVerticesFinite(const TriangleMesh& mesh, const std::string& source) {
  for (std::size_t i = 0; i < mesh.vertices_m.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices_m[i];
    if (IsFinite(v)) continue;
    std::ostringstream message;
    message << source << ": vertex " << i << " has a non-finite coordinate (" << v.x() << ", "
            << v.y() << ", " << v.z() << ")";
    throw InputError(message.str());
  }
}

void CheckFaceIndices(const TriangleMesh& mesh, const std::string& source) {
  const auto num_vertices = static_cast<long long>(mesh.vertices_m.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const long long index = mesh.faces[f][k];
      if (index >= 0 && index < num_vertices) continue;
      std::ostringstream message;
      message << source << ": face " << f << " has vertex index " << index << " outside [0, "
              << num_vertices << ")";
      throw InputError(message.str());
    }
  }
}

void CheckTexcoordIndices(const TriangleMesh& mesh, const std::string& source) {
  if (!mesh.HasTexcoords()) return;
  if (mesh.face_texcoords.size() != mesh.faces.size()) {
    throw InputError(source + ": " + std::to_string(mesh.face_texcoords.size()) +
                     " faces have texture coordinates, but the mesh has " +
                     std::to_string(mesh.faces.size()) + " faces");
  }
  const auto num_texcoords = static_cast<long long>(mesh.texcoords.size());
  for (std::size_t f = 0; f < mesh.face_texcoords.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const long long index = mesh.face_texcoords[f][k];
      if (index >= -1 && index < num_texcoords) continue;
      throw InputError(source + ": face " + std::to_string(f) + " has texture coordinate index " +
                       std::to_string(index) + " outside [0, " + std::to_string(num_texcoords) +
                       ")");
    }
  }
  for (std::size_t t = 0; t < mesh.texcoords.size(); ++t) {
    if (!std::isfinite(mesh.texcoords[t].x()) || !std::isfinite(mesh.texcoords[t].y())) {
      throw InputError(source + ": texture coordinate " + std::to_string(t) + " is not finite");
    }
  }
}

bool IsDegenerate(const TriangleMesh& mesh, const Eigen::Vector3i& face, double min_area) {
  if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0]) return true;
  // Double precision: the cross product of float edges of a small face loses the area otherwise.
  const Eigen::Vector3d v0 = mesh.vertices_m[face[0]].cast<double>();
  const Eigen::Vector3d v1 = mesh.vertices_m[face[1]].cast<double>();
  const Eigen::Vector3d v2 = mesh.vertices_m[face[2]].cast<double>();
  // `<=` so that a zero-area face is dropped even when every vertex sits at the origin.
  return 0.5 * (v1 - v0).cross(v2 - v0).norm() <= min_area;
}

// True when every undirected edge is shared by exactly two faces (a closed 2-manifold).
bool IsClosed(const TriangleMesh& mesh) {
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * mesh.faces.size());
  for (const Eigen::Vector3i& face : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t>(face[k]);
      const auto b = static_cast<std::uint64_t>(face[(k + 1) % 3]);
      edges.push_back(std::min(a, b) << 32 | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size(); i += 2) {
    if (i + 1 >= edges.size() || edges[i] != edges[i + 1]) return false;
    if (i + 2 < edges.size() && edges[i + 2] == edges[i]) return false;
  }
  return true;
}

// Six times the signed volume (divergence theorem); positive for outward (CCW) winding.
double SignedVolumeTimesSix(const TriangleMesh& mesh) {
  double sum = 0;
  for (const Eigen::Vector3i& face : mesh.faces) {
    const Eigen::Vector3d v0 = mesh.vertices_m[face[0]].cast<double>();
    const Eigen::Vector3d v1 = mesh.vertices_m[face[1]].cast<double>();
    const Eigen::Vector3d v2 = mesh.vertices_m[face[2]].cast<double>();
    sum += v0.dot(v1.cross(v2));
  }
  return sum;
}

}  // namespace

double TriangleMesh::BoundingRadius() const {
  double radius_squared = 0.0;
  for (const Eigen::Vector3f& v : vertices_m) {
    radius_squared = std::max(radius_squared, v.cast<double>().squaredNorm());
  }
  return std::sqrt(radius_squared);
}

void TriangleMesh::Scale(double factor) {
  for (Eigen::Vector3f& v : vertices_m) v = (v.cast<double>() * factor).cast<float>();
}

MeshCleanReport CheckAndCleanMesh(TriangleMesh& mesh, const std::string& source) {
  CheckVerticesFinite(mesh, source);
  CheckFaceIndices(mesh, source);

  const double radius = mesh.BoundingRadius();
  const double min_area = kDegenerateAreaFraction * radius * radius;
  CheckTexcoordIndices(mesh, source);
  if (mesh.HasGroups() && mesh.face_groups.size() != mesh.faces.size()) {
    throw InputError(source + ": face groups do not match the faces");
  }
  // Compact in place, keeping the per-face texture coordinates aligned with the faces.
  std::size_t kept = 0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (IsDegenerate(mesh, mesh.faces[f], min_area)) continue;
    mesh.faces[kept] = mesh.faces[f];
    if (mesh.HasTexcoords()) mesh.face_texcoords[kept] = mesh.face_texcoords[f];
    if (mesh.HasGroups()) mesh.face_groups[kept] = mesh.face_groups[f];
    ++kept;
  }
  MeshCleanReport report;
  report.degenerate_faces_dropped = mesh.faces.size() - kept;
  mesh.faces.resize(kept);
  if (mesh.HasTexcoords()) mesh.face_texcoords.resize(kept);
  if (mesh.HasGroups()) mesh.face_groups.resize(kept);

  if (mesh.faces.empty()) {
    std::ostringstream message;
    message << source << ": mesh has no faces";
    if (report.degenerate_faces_dropped > 0) {
      message << " left after dropping " << report.degenerate_faces_dropped << " degenerate faces";
    }
    throw InputError(message.str());
  }
  // A closed mesh with negative volume winds clockwise seen from outside: every normal would
  // point inwards and the body would render black, so turn every face around.
  if (IsClosed(mesh) && SignedVolumeTimesSix(mesh) < 0) {
    for (Eigen::Vector3i& face : mesh.faces) std::swap(face[1], face[2]);
    for (Eigen::Vector3i& corners : mesh.face_texcoords) std::swap(corners[1], corners[2]);
    report.winding_flipped = true;
  }
  return report;
}

}  // namespace celestim
