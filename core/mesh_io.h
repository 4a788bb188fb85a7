// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Shape model readers: Wavefront OBJ (through tinyobjloader) and PLY (ASCII, binary little- and
// big-endian). Polygons with more than three vertices are fan-triangulated. Every mesh returned
// has passed CheckAndCleanMesh; errors are InputError naming the file.

#include <string>

#include "core/mesh.h"

namespace celestim {

struct LoadedMesh {
  TriangleMesh mesh;
  MeshCleanReport report;
};

// Reads an OBJ or PLY file, picked by extension (.obj, .ply; case-insensitive). Coordinates are
// returned as stored (no unit scaling). Throws InputError for a missing or unreadable file, an
// unknown extension, a malformed file, out-of-range indices or non-finite vertices.
LoadedMesh LoadMesh(const std::string& path);

LoadedMesh LoadObj(const std::string& path);
LoadedMesh LoadPly(const std::string& path);

// Writes `mesh` as a binary little-endian PLY (float xyz, uchar count + int indices), through a
// temporary file renamed when complete. Throws InputError when the file cannot be written.
void SavePly(const TriangleMesh& mesh, const std::string& path);

}  // namespace celestim
