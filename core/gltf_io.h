// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// glTF 2.0 shapes (.gltf with its buffers and images, or a binary .glb) through tinygltf (Debian
// libtinygltf-dev). docs/config.md, "glTF shapes", has the rules:
//   - every triangle primitive (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) of the default
//     scene, or of every root node when the file names no default, with its nodes' transforms
//     applied (a matrix, or translation · rotation · scale, parent before child) in double
//     precision; points and lines are left out, each with a note in the report;
//   - units and axes as stored: glTF is in metres with +Y up, and the body-fixed frame is the
//     file's own frame (no axis swap; a model exported from Blender's +Z-up frame has its +Z on
//     the file's +Y, as the exporter wrote it);
//   - TEXCOORD_0 (float, or normalised unsigned byte / short) become the mesh's texture
//     coordinates, with v flipped to celestim's v = 0 at the bottom row (glTF's v = 0 is the top);
//   - each glTF mesh is a face group, named by the mesh (else by its node, else "mesh N"), for the
//     class_group label;
//   - vertices at bit-identical positions are joined (exporters split them where texture
//     coordinates or normals differ), so a closed surface stays closed; the texture coordinates
//     stay per corner.
// Errors are InputError naming the file and the element (accessor, primitive, image).

#include <opencv2/core.hpp>
#include <string>

#include "core/mesh_io.h"

namespace celestim {

LoadedMesh LoadGltf(const std::string& path);

// The base-colour texture of the file's first material that has one, as an albedo factor map:
// 8- or 16-bit sRGB texels decoded to linear values, then the luminance of the linear colour
// (Rec. 709 weights), times the luminance of the material's baseColorFactor. CV_32FC1. Empty when
// no material has a base-colour texture.
cv::Mat LoadGltfBaseColor(const std::string& path);

// Writes `mesh` (positions, triangles, texture coordinates where it has them, one glTF mesh per
// face group) as .gltf (JSON with the buffer embedded) or .glb, by extension; with a base-colour
// texture when `base_color_png` names a PNG file (embedded). Through a temporary file renamed
// when complete. Throws InputError when the file cannot be written.
void SaveGltf(const TriangleMesh& mesh,
              const std::string& path,
              const std::string& base_color_png = "");

}  // namespace celestim
