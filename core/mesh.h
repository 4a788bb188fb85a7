// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Triangle meshes in a body-fixed frame.
//
// Vertices are stored as float (Embree's vertex format) in metres, in the body-fixed frame, with
// the body's centre of mass near the origin; positions stay small whatever the scene's size, so
// float is exact enough (a 300 km body keeps ~2 cm resolution). Faces wind counter-clockwise seen
// from outside, so cross(v1 - v0, v2 - v0) is the outward normal.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace celestim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices_m;  // body-fixed frame, metres
  std::vector<Eigen::Vector3i> faces;       // 0-based vertex indices, CCW from outside
  // Optional texture coordinates (OBJ `vt`, u right, v up): face_texcoords[f][k] indexes
  // texcoords for corner k of face f, −1 where a corner has none. Both empty when the mesh has
  // no texture coordinates; otherwise face_texcoords has one entry per face.
  std::vector<Eigen::Vector2f> texcoords;
  std::vector<Eigen::Vector3i> face_texcoords;

  // Optional face groups (OBJ `o`/`g` shapes): face_groups[f] indexes group_names. Empty when the
  // file has no groups; otherwise one entry per face. Labels turn them into class maps.
  std::vector<int> face_groups;
  std::vector<std::string> group_names;

  bool HasTexcoords() const { return !face_texcoords.empty(); }
  bool HasGroups() const { return !face_groups.empty(); }

  std::size_t NumFaces() const { return faces.size(); }
  std::size_t NumVertices() const { return vertices_m.size(); }
  // Radius of the smallest origin-centred sphere holding every vertex, metres.
  double BoundingRadius() const;
  // Multiplies every vertex by `factor` (e.g. 1000 for a mesh in km).
  void Scale(double factor);
};

// What CheckAndCleanMesh found.
struct MeshCleanReport {
  std::size_t degenerate_faces_dropped = 0;  // zero-area faces or faces repeating a vertex
  bool winding_flipped = false;    // a closed mesh wound clockwise from outside was turned around
  std::vector<std::string> notes;  // what a reader left out (a glTF's points and lines)
};

// Validates `mesh` read from `source` (a file name used in messages):
// throws InputError naming the source and the face or vertex index for a face index outside
// [0, vertices), a NaN or infinite vertex coordinate, or a mesh with no faces left; drops
// degenerate (zero-area) triangles and counts them in the report; turns every face of a closed
// mesh with negative signed volume (clockwise winding) around, and says so in the report.
MeshCleanReport CheckAndCleanMesh(TriangleMesh& mesh, const std::string& source);

}  // namespace celestim
