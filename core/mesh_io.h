// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Shape model readers: Wavefront OBJ (through tinyobjloader), PLY (ASCII, binary little- and
// big-endian), Gaskell's ICQ (implicitly connected quadrilateral) and vertex/facet table pairs
// (e.g. CSV or PDS plate tables). Polygons with more than three vertices are fan-triangulated.
// Every mesh returned has passed CheckAndCleanMesh; errors are InputError naming the file.

#include <string>

#include "core/mesh.h"

namespace celestim {

// .gltf or .glb (case-insensitive): a glTF 2.0 file (core/gltf_io.h).
bool IsGltfFile(const std::string& path);

struct LoadedMesh {
  TriangleMesh mesh;
  MeshCleanReport report;
};

// Reads a shape model, picked by extension (case-insensitive): .obj, .ply, .icq, .gltf, .glb
// (core/gltf_io.h); .txt/.tab/.dat
// holding an ICQ grid (a lone integer q on the first line); otherwise .csv/.tab/.txt/.dat is a
// vertex table whose facet table is the sibling file with "vert..." in the name replaced by
// "facet" (Didymos_A_vert_met.csv -> Didymos_A_facet.csv). Coordinates are returned as stored
// (no unit scaling: the caller records the unit). Throws InputError for a missing or unreadable
// file, an unknown extension, a malformed file, out-of-range indices or non-finite vertices.
LoadedMesh LoadMesh(const std::string& path);

LoadedMesh LoadObj(const std::string& path);
LoadedMesh LoadPly(const std::string& path);

// ICQ: line 1 is q, then 6 (q+1)^2 lines "x y z", cube face by cube face, i fastest. Grid
// points repeated on cube edges are merged (copies within 5 % of the grid spacing, body size / q);
// each quad (i, j) – (i+1, j+1) becomes two triangles, each cube face wound outwards.
LoadedMesh LoadIcq(const std::string& path);

// A vertex table (rows "x,y,z" or "id,x,y,z"; commas, spaces or tabs) and a facet table (rows
// "i,j,k" or "id,i,j,k"; empty trailing fields ignored). Facet indices are 1-based unless a 0
// appears. Errors name the file and line.
LoadedMesh LoadVertexFacetTables(const std::string& vertex_path, const std::string& facet_path);

// Writes `mesh` as a binary little-endian PLY (float xyz, uchar count + int indices), through a
// temporary file renamed when complete. Throws InputError when the file cannot be written.
void SavePly(const TriangleMesh& mesh, const std::string& path);

}  // namespace celestim
