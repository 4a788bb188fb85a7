// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/mesh_io.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "mesh_test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void ExpectContains(const std::string& text, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in '" << text << "'";
  }
}

// Expects loading `path` to fail with a message naming the file and containing `parts`.
void ExpectLoadError(const std::string& path, std::initializer_list<std::string> parts) {
  const std::string message = InputErrorMessage([&] { LoadMesh(path); });
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  ExpectContains(message, parts);
}

std::size_t CountUsedVertices(const TriangleMesh& mesh) {
  std::vector<bool> used(mesh.NumVertices(), false);
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) used[f[k]] = true;
  }
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), true));
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST(LoadObj, ReadsVerticesAndFanTriangulatesPolygons) {
  TempDir dir;
  const std::string path = dir.File("shapes.obj");
  WriteFile(path,
            "# a comment\n"
            "mtllib missing.mtl\n"
            "o thing\n"
            "v 0 0 0\n"
            "v 1 0 0\n"
            "v 1 1 0\n"
            "v 0 1 0\n"
            "v 0.5 1.5 0.25\n"
            "vt 0 0\nvt 1 0\nvt 1 1\n"
            "vn 0 0 1\n"
            "g first\n"
            "usemtl rock\n"
            "f 1/1/1 2/2/1 3/3/1\n"
            "f 1 2 3 4\n"
            "g second\n"
            "f 1//1 2//1 3//1 5//1 4//1\n"
            "f -5 -3 -1\n"
            "v -2.5e3 +4 1e-3\r\n"
            "f 6 1 2\r\n");
  const LoadedMesh loaded = LoadMesh(path);
  const std::vector<Eigen::Vector3f> vertices = {
      {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 1.5f, 0.25f}, {-2500, 4, 0.001f}};
  EXPECT_EQ(loaded.mesh.vertices_m, vertices);
  const std::vector<Eigen::Vector3i> faces = {{0, 1, 2},  // triangle
                                              {0, 1, 2},
                                              {0, 2, 3},  // quad
                                              {0, 1, 2},
                                              {0, 2, 4},
                                              {0, 4, 3},  // pentagon
                                              {0, 2, 4},  // relative indices
                                              {5, 0, 1}};
  EXPECT_EQ(loaded.mesh.faces, faces);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 0u);
}

TEST(LoadObj, RejectsAnIndexBeyondTheVertexCount) {
  TempDir dir;
  const std::string path = dir.File("bad_index.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  ExpectLoadError(path, {"face 1", "vertex index 9", "[1, 3]"});
}

TEST(LoadObj, RejectsARelativeIndexBeforeTheFirstVertex) {
  TempDir dir;
  const std::string path = dir.File("bad_relative.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -7\n");
  ExpectLoadError(path, {"face 0", "before the first vertex"});
}

TEST(LoadObj, RejectsANonIntegerFaceIndex) {
  TempDir dir;
  for (const char* face : {"f 1.5 2 3", "f 1 2x 3", "f 1/ 2 3", "f 1//2.0 2 3", "f 1 2 3/1/1/1"}) {
    const std::string path = dir.File("non_integer.obj");
    WriteFile(path, std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n") + face + "\n");
    ExpectLoadError(path, {"line 6", "face corner", "integer indices"});
  }
  // The legal corner forms still read.
  const std::string path = dir.File("forms.obj");
  WriteFile(path,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1 2/1 3/1\nf 1//1 2//1 3//1\n"
            "f 1/1/1 2/1/1 -1/1/1\nf 1 2 3\n");
  EXPECT_EQ(LoadObj(path).mesh.faces.size(), 4u);
}

TEST(LoadObj, RejectsAFileCutInsideAStatement) {
  TempDir dir;
  const std::string path = dir.File("cut.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3");
  ExpectLoadError(path, {"line 6", "truncated"});
}

TEST(LoadObj, RejectsAZeroIndex) {
  TempDir dir;
  const std::string path = dir.File("zero_index.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  ExpectLoadError(path, {"malformed OBJ", "line 4"});
}

TEST(LoadObj, RejectsANanCoordinate) {
  // tinyobjloader alone would read "nan" as 0.
  TempDir dir;
  const std::string path = dir.File("nan.obj");
  WriteFile(path, "v 0 0 0\nv nan 1 2\nv 0 1 0\nf 1 2 3\n");
  ExpectLoadError(path, {"line 2", "vertex 1", "non-finite", "(nan, 1, 2)"});
}

TEST(LoadObj, RejectsAnOverflowingCoordinate) {
  TempDir dir;
  const std::string path = dir.File("huge.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 1e999\nf 1 2 3\n");
  ExpectLoadError(path, {"line 3", "vertex 2", "1e999"});
}

TEST(LoadObj, RejectsAMalformedCoordinate) {
  TempDir dir;
  const std::string path = dir.File("garbage.obj");
  WriteFile(path, "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
  ExpectLoadError(path, {"line 2", "vertex 1", "'zero'"});
}

TEST(LoadObj, RejectsAVertexWithTwoCoordinates) {
  TempDir dir;
  const std::string path = dir.File("short.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n");
  ExpectLoadError(path, {"line 3", "vertex 2", "2 coordinates"});
}

TEST(LoadObj, DropsAndCountsDegenerateFaces) {
  TempDir dir;
  const std::string path = dir.File("degenerate.obj");
  WriteFile(path,
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\n"
            "f 1 2\n"      // two vertices (dropped by tinyobjloader)
            "f 1 2 3\n"    // kept
            "f 1 1 3\n"    // repeated index
            "f 1 2 4\n");  // collinear
  const LoadedMesh loaded = LoadMesh(path);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 3u);
  ASSERT_EQ(loaded.mesh.NumFaces(), 1u);
  EXPECT_EQ(loaded.mesh.faces[0], Eigen::Vector3i(0, 1, 2));
}

TEST(LoadObj, RejectsAPolygonTooLargeForTinyobjloader) {
  // tinyobjloader stores polygon sizes in an unsigned char.
  TempDir dir;
  const std::string path = dir.File("big_polygon.obj");
  std::string text;
  std::string face = "f";
  for (int i = 0; i < 300; ++i) {
    const double angle = 2 * std::numbers::pi * i / 300;
    text += "v " + std::to_string(std::cos(angle)) + " " + std::to_string(std::sin(angle)) + " 0\n";
    face += " " + std::to_string(i + 1);
  }
  WriteFile(path, text + face + "\n");
  ExpectLoadError(path, {"256 or more vertices"});
}

TEST(LoadObj, RejectsAFileWithoutFaces) {
  TempDir dir;
  const std::string path = dir.File("points.obj");
  WriteFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectLoadError(path, {"no faces"});
}

// ---------------------------------------------------------------------------------------------
// LoadMesh dispatch

TEST(LoadMesh, ReportsAMissingFile) {
  TempDir dir;
  for (const std::string name : {"absent.obj", "absent.ply"}) {
    const std::string path = dir.File(name);
    EXPECT_EQ(InputErrorMessage([&] { LoadMesh(path); }), path + ": cannot open");
  }
}

TEST(LoadMesh, ReportsADirectory) {
  TempDir dir;
  const std::string path = dir.File("folder.ply");
  fs::create_directory(path);
  ExpectLoadError(path, {"cannot open"});
}

TEST(LoadMesh, RejectsAnUnknownExtension) {
  TempDir dir;
  const std::string path = dir.File("shape.stl");
  WriteFile(path, "solid x\n");
  ExpectLoadError(path, {"unknown mesh format", "'.stl'"});
  const std::string bare = dir.File("shape");
  WriteFile(bare, "ply\n");
  ExpectLoadError(bare, {"unknown mesh format", "no extension"});
}

TEST(LoadMesh, ExtensionIsCaseInsensitive) {
  TempDir dir;
  const std::string obj = dir.File("UPPER.OBJ");
  WriteFile(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(LoadMesh(obj).mesh.NumFaces(), 1u);
  const std::string ply = dir.File("Mixed.PlY");
  WriteFile(ply,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(LoadMesh(ply).mesh.NumFaces(), 1u);
}

// ---------------------------------------------------------------------------------------------
// PLY

// The mesh the PLY tests below write in each encoding: a square pyramid, base a quad.
const std::vector<Eigen::Vector3f> kPyramidVertices = {
    {0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {1, 1, 1.5f}};
const std::vector<Eigen::Vector3i> kPyramidFaces = {{0, 3, 2},
                                                    {0, 2, 1},  // base quad, fanned
                                                    {0, 1, 4},
                                                    {1, 2, 4},
                                                    {2, 3, 4},
                                                    {3, 0, 4}};

// The ASCII rendering, with extra properties and elements the reader must step over.
std::string PyramidAsciiPly() {
  return "ply\n"
         "format ascii 1.0\n"
         "comment made by hand\n"
         "obj_info nothing useful\n"
         "element camera 1\n"
         "property float focal\n"
         "property list uchar float distortion\n"
         "element vertex 5\n"
         "property uchar red\n"
         "property float x\n"
         "property list uchar int neighbours\n"
         "property double y\n"
         "property float z\n"
         "property float confidence\n"
         "element face 5\n"
         "property list uint8 float32 texcoord\n"
         "property list uchar int vertex_indices\n"
         "property int flags\n"
         "element edge 2\n"
         "property int vertex1\n"
         "property int vertex2\n"
         "end_header\n"
         "35.5 2 0.1 -0.2\n"
         "255 0 0 0 0 0.9\n"
         "7 2 3 0 2 1 0 0 0.8\n"
         "0 +2 1 2 2 0 0.7\n"
         "1 0 0 2 0 0.6\n"
         "9 1 2 2 3 1 1.5 0.5\n"
         "0 4 0 3 2 1 -1\n"
         "2 0.5 0.5 3 0 1 4 0\n"
         "0 3 1 2 4 0\n"
         "0 3 2 3 4 0\n"
         "0\n3 3 0 4\n0\n"
         "0 1\n1 2\n";
}

// Appends values in a chosen byte order.
class ByteWriter {
 public:
  explicit ByteWriter(bool big_endian)
      : swap_((std::endian::native == std::endian::big) != big_endian) {}

  template <class T>
  ByteWriter& Put(T value) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if (swap_) std::reverse(bytes, bytes + sizeof(T));
    data_.append(bytes, sizeof(T));
    return *this;
  }

  const std::string& data() const { return data_; }

 private:
  bool swap_;
  std::string data_;
};

// The binary rendering: every scalar type appears, lists with various count types are skipped,
// and elements come before and after the mesh's.
std::string PyramidBinaryPly(bool big_endian) {
  std::string header = std::string("ply\nformat ") +
                       (big_endian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\n"
                       "comment every type\n"
                       "element camera 1\n"
                       "property char c\n"
                       "property ushort u16\n"
                       "property list int16 uint32 stuff\n"
                       "element vertex 5\n"
                       "property double x\n"
                       "property int8 i8\n"
                       "property float32 y\n"
                       "property uint16 w\n"
                       "property list ushort uint8 junk\n"
                       "property float64 z\n"
                       "property uint u32\n"
                       "property short s16\n"
                       "element face 5\n"
                       "property uchar flags\n"
                       "property list int8 uint32 vertex_index\n"
                       "property list uint double weights\n"
                       "element material 1\n"
                       "property int32 id\n"
                       "property float shininess\n"
                       "end_header\n";
  ByteWriter w(big_endian);
  w.Put<std::int8_t>(-5)
      .Put<std::uint16_t>(65535)
      .Put<std::int16_t>(2)
      .Put<std::uint32_t>(7)
      .Put<std::uint32_t>(8);
  for (const Eigen::Vector3f& v : kPyramidVertices) {
    w.Put<double>(v.x()).Put<std::int8_t>(-1).Put<float>(v.y()).Put<std::uint16_t>(4);
    w.Put<std::uint16_t>(2).Put<std::uint8_t>(1).Put<std::uint8_t>(2);
    w.Put<double>(v.z()).Put<std::uint32_t>(4000000000u).Put<std::int16_t>(-300);
  }
  const std::vector<std::vector<std::uint32_t>> polygons = {
      {0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  for (const auto& polygon : polygons) {
    w.Put<std::uint8_t>(0xAB).Put<std::int8_t>(static_cast<std::int8_t>(polygon.size()));
    for (const std::uint32_t index : polygon) w.Put<std::uint32_t>(index);
    w.Put<std::uint32_t>(1).Put<double>(0.25);
  }
  w.Put<std::int32_t>(3).Put<float>(0.5f);
  return header + w.data();
}

void ExpectPyramid(const LoadedMesh& loaded) {
  EXPECT_EQ(loaded.mesh.vertices_m, kPyramidVertices);
  EXPECT_EQ(loaded.mesh.faces, kPyramidFaces);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 0u);
}

TEST(LoadPly, ReadsAscii) {
  TempDir dir;
  const std::string path = dir.File("pyramid_ascii.ply");
  WriteFile(path, PyramidAsciiPly());
  ExpectPyramid(LoadPly(path));
}

TEST(LoadPly, ReadsAsciiWithCrLfLineEnds) {
  TempDir dir;
  const std::string path = dir.File("pyramid_crlf.ply");
  std::string text;
  for (const char c : PyramidAsciiPly()) {
    if (c == '\n') text += '\r';
    text += c;
  }
  WriteFile(path, text);
  ExpectPyramid(LoadPly(path));
}

TEST(LoadPly, ReadsBinaryLittleEndian) {
  TempDir dir;
  const std::string path = dir.File("pyramid_le.ply");
  WriteFile(path, PyramidBinaryPly(/*big_endian=*/false));
  ExpectPyramid(LoadPly(path));
}

TEST(LoadPly, ReadsBinaryBigEndian) {
  TempDir dir;
  const std::string path = dir.File("pyramid_be.ply");
  WriteFile(path, PyramidBinaryPly(/*big_endian=*/true));
  ExpectPyramid(LoadPly(path));
}

TEST(LoadPly, RejectsTruncatedBinaryData) {
  TempDir dir;
  const std::string full = PyramidBinaryPly(false);
  // Cut inside the trailing material element and inside a face's index list.
  for (const std::size_t cut : {std::size_t{3}, std::size_t{60}}) {
    const std::string path = dir.File("truncated_" + std::to_string(cut) + ".ply");
    WriteFile(path, full.substr(0, full.size() - cut));
    ExpectLoadError(path, {"truncated"});
  }
}

TEST(LoadPly, RejectsBinaryDataShorterThanTheHeaderClaims) {
  // Caught before reading, from the counts alone (and before reserving memory for them).
  TempDir dir;
  std::string text = PyramidBinaryPly(false);
  text.replace(text.find("element vertex 5"), 16, "element vertex 500000");
  const std::string path = dir.File("short_body.ply");
  WriteFile(path, text);
  ExpectLoadError(path, {"truncated: element 'vertex' needs at least"});
}

TEST(LoadPly, NamesTheElementWhereBinaryDataEnds) {
  TempDir dir;
  const std::string full = PyramidBinaryPly(false);
  const std::string path = dir.File("cut_faces.ply");
  WriteFile(path, full.substr(0, full.size() - 8 - 20));
  ExpectLoadError(path, {"truncated", "element 'face' 4 of 5"});
}

TEST(LoadPly, RejectsTruncatedAsciiData) {
  TempDir dir;
  const std::string full = PyramidAsciiPly();
  const std::string path = dir.File("truncated_ascii.ply");
  WriteFile(path, full.substr(0, full.find("0 3 2 3 4 0")));
  ExpectLoadError(path, {"truncated", "element 'face' 3 of 5", "property 'texcoord'"});
}

TEST(LoadPly, RejectsDataAfterTheDeclaredElements) {
  TempDir dir;
  const std::string ascii = dir.File("trailing_ascii.ply");
  WriteFile(ascii, PyramidAsciiPly() + "3 0 1 2\n");
  ExpectLoadError(ascii, {"bytes follow the last element"});
  const std::string binary = dir.File("trailing_binary.ply");
  WriteFile(binary, PyramidBinaryPly(false) + std::string(12, '\0'));
  ExpectLoadError(binary, {"12 bytes follow the last element"});
  // Trailing white space in ASCII is fine.
  const std::string spaced = dir.File("spaced.ply");
  WriteFile(spaced, PyramidAsciiPly() + "\n\n  \n");
  ExpectPyramid(LoadPly(spaced));
}

TEST(LoadPly, RejectsAMalformedAsciiValue) {
  TempDir dir;
  const std::string path = dir.File("malformed_value.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 oops 0\n0 1 0\n3 0 1 2\n");
  ExpectLoadError(path, {"element 'vertex' 1 of 3", "property 'y'", "'oops'"});
}

TEST(LoadPly, RejectsAnAsciiValueOutOfRangeForItsType) {
  TempDir dir;
  const std::string path = dir.File("uchar_overflow.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n");
  ExpectLoadError(path, {"element 'face' 0 of 1", "'256'"});
}

TEST(LoadPly, RejectsAnIndexBeyondTheVertexCount) {
  TempDir dir;
  const std::string path = dir.File("bad_index.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 9\n");
  ExpectLoadError(path, {"face 1 has vertex index 9 outside [0, 4)"});
}

TEST(LoadPly, RejectsANegativeIndex) {
  TempDir dir;
  const std::string path = dir.File("negative_index.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  ExpectLoadError(path, {"face 0 has vertex index -1 outside [0, 3)"});
}

TEST(LoadPly, RejectsANanVertex) {
  TempDir dir;
  const std::string path = dir.File("nan.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  ExpectLoadError(path, {"vertex 1 has a non-finite coordinate (1, nan, 0)"});
}

TEST(LoadPly, DropsAndCountsDegenerateFaces) {
  TempDir dir;
  const std::string path = dir.File("degenerate.ply");
  WriteFile(path,
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
            "property float z\nelement face 5\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n"
            "3 0 1 2\n2 0 1\n3 0 0 1\n3 0 1 3\n0\n");
  const LoadedMesh loaded = LoadPly(path);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 4u);
  ASSERT_EQ(loaded.mesh.NumFaces(), 1u);
  EXPECT_EQ(loaded.mesh.faces[0], Eigen::Vector3i(0, 1, 2));
}

struct BadHeaderCase {
  const char* name;
  std::string file;
  const char* expected;  // part of the message
};

// A valid ASCII PLY triangle, with `replace` substituted for `find`.
std::string TriangleHeaderWith(const std::string& find, const std::string& replace) {
  std::string file =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::size_t at = file.find(find);
  EXPECT_NE(at, std::string::npos) << find;
  return file.replace(at, find.size(), replace);
}

TEST(LoadPly, RejectsMalformedHeaders) {
  const BadHeaderCase cases[] = {
      {"no_magic", TriangleHeaderWith("ply\n", "plx\n"), "not a PLY file"},
      {"unknown_format",
       TriangleHeaderWith("format ascii 1.0", "format binary_middle_endian 1.0"),
       "line 2: unknown format 'binary_middle_endian'"},
      {"bad_version", TriangleHeaderWith("ascii 1.0", "ascii 2.0"), "version '2.0'"},
      {"no_format", TriangleHeaderWith("format ascii 1.0\n", ""), "no format line"},
      {"two_formats",
       TriangleHeaderWith("format ascii 1.0\n", "format ascii 1.0\nformat ascii 1.0\n"),
       "line 3: second format line"},
      {"no_end_header",
       TriangleHeaderWith("end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", ""),
       "no end_header"},
      {"property_first",
       TriangleHeaderWith("element vertex 3\n", "property float w\nelement vertex 3\n"),
       "line 3: property before any element"},
      {"unknown_type",
       TriangleHeaderWith("property float y", "property float128 y"),
       "line 5: unknown property type 'float128'"},
      {"unknown_keyword",
       TriangleHeaderWith("element face 1\n", "elephant face 1\n"),
       "line 7: unknown keyword 'elephant'"},
      {"negative_count", TriangleHeaderWith("vertex 3", "vertex -3"), "bad element count '-3'"},
      {"text_count", TriangleHeaderWith("vertex 3", "vertex three"), "bad element count"},
      {"float_list_count",
       TriangleHeaderWith("list uchar int", "list float int"),
       "list count type must be an integer"},
      {"short_list",
       TriangleHeaderWith("list uchar int vertex_indices", "list uchar vertex_indices"),
       "property list <count type> <item type> <name>"},
      {"float_indices",
       TriangleHeaderWith("list uchar int", "list uchar float"),
       "integer item type"},
      {"no_z", TriangleHeaderWith("property float z\n", ""), "no scalar property 'z'"},
      {"no_vertex", TriangleHeaderWith("element vertex 3", "element point 3"), "no vertex element"},
      {"no_face", TriangleHeaderWith("element face 1", "element facet 1"), "no face element"},
      {"no_indices", TriangleHeaderWith("vertex_indices", "vertex_ids"), "no 'vertex_indices'"},
      {"two_vertex_elements",
       TriangleHeaderWith("element face 1", "element vertex 0\nelement face 1"),
       "two 'vertex' elements"},
  };
  TempDir dir;
  for (const BadHeaderCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.File(std::string(c.name) + ".ply");
    WriteFile(path, c.file);
    ExpectLoadError(path, {c.expected});
  }
}

TEST(LoadPly, RejectsAnEmptyFile) {
  TempDir dir;
  const std::string path = dir.File("empty.ply");
  WriteFile(path, "");
  ExpectLoadError(path, {"not a PLY file"});
}

// ---------------------------------------------------------------------------------------------
// SavePly

TEST(SavePly, RoundTripsExactly) {
  TriangleMesh mesh;
  std::mt19937 rng(7);
  for (int i = 0; i < 50; ++i) {
    // Random sign and all 23 mantissa bits, so any rounding on the way would show; exponents
    // within 2^+-4 keep every face well above the degenerate-area floor.
    Eigen::Vector3f v;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t bits = rng();
      const std::uint32_t exponent = 127 - 4 + bits % 9;
      v[k] = std::bit_cast<float>((bits & 0x807FFFFFu) | (exponent << 23));
    }
    mesh.vertices_m.push_back(v);
  }
  mesh.vertices_m.push_back({0, 0, 0});
  mesh.vertices_m.push_back({100, -100, 3.25f});
  const int num_vertices = static_cast<int>(mesh.NumVertices());
  for (int i = 0; i + 2 < num_vertices; ++i) mesh.faces.emplace_back(i, i + 1, i + 2);
  mesh.faces.emplace_back(51, 0, 50);

  TempDir dir;
  const std::string path = dir.File("round_trip.ply");
  SavePly(mesh, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::string bytes = ReadFile(path);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  const std::size_t header_size = bytes.find("end_header\n") + 11;
  EXPECT_EQ(bytes.size(), header_size + 12 * mesh.NumVertices() + 13 * mesh.NumFaces());

  const LoadedMesh loaded = LoadMesh(path);
  EXPECT_EQ(loaded.mesh.vertices_m, mesh.vertices_m);
  EXPECT_EQ(loaded.mesh.faces, mesh.faces);
  EXPECT_EQ(loaded.report.degenerate_faces_dropped, 0u);
}

TEST(SavePly, WritesLittleEndianFloatsAndIndices) {
  TriangleMesh mesh;
  mesh.vertices_m = {{1.0f, -2.0f, 0.5f}, {0, 0, 0}, {0, 1, 0}};
  mesh.faces = {{2, 0, 1}};
  TempDir dir;
  const std::string path = dir.File("tiny.ply");
  SavePly(mesh, path);
  const std::string bytes = ReadFile(path);
  const std::string body = bytes.substr(bytes.find("end_header\n") + 11);
  ASSERT_EQ(body.size(), 3u * 12 + 13);
  // 1.0f = 0x3F800000, -2.0f = 0xC0000000, 0.5f = 0x3F000000, least significant byte first.
  EXPECT_EQ(body.substr(0, 12),
            std::string("\x00\x00\x80\x3F\x00\x00\x00\xC0\x00\x00\x00\x3F", 12));
  EXPECT_EQ(body.substr(36),
            std::string("\x03\x02\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00", 13));
}

TEST(SavePly, OverwritesAnExistingFile) {
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  TempDir dir;
  const std::string path = dir.File("existing.ply");
  WriteFile(path, "old content that is longer than nothing");
  SavePly(mesh, path);
  EXPECT_EQ(LoadPly(path).mesh.faces, mesh.faces);
}

TEST(SavePly, ReportsAnUnwritablePath) {
  TriangleMesh mesh;
  mesh.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.faces = {{0, 1, 2}};
  TempDir dir;
  const std::string path = dir.File("no_such_dir/out.ply");
  const std::string message = InputErrorMessage([&] { SavePly(mesh, path); });
  EXPECT_EQ(message.rfind(path + ": cannot write", 0), 0u) << message;
}

// ---------------------------------------------------------------------------------------------
// Real shape models (skipped when the shared data is absent)

TEST(SharedShapeModels, ErosObj) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("eros/eros_64.obj");
  if (!loaded) GTEST_SKIP() << SharedFile("eros/eros_64.obj") << " not found";
  EXPECT_EQ(loaded->mesh.NumVertices(), 25350u);
  // An ICQ q=64 model stores 6 x 65 x 65 grid points with the cube edges repeated, and the
  // faces use the 6 x 64^2 + 2 distinct ones: 772 vertices are unused.
  EXPECT_EQ(CountUsedVertices(loaded->mesh), 6u * 64 * 64 + 2);
  EXPECT_EQ(loaded->mesh.NumFaces(), 49152u);
  EXPECT_EQ(loaded->report.degenerate_faces_dropped, 0u);
  EXPECT_TRUE(IsClosedAndOriented(loaded->mesh));
  // Published volume 2503 +- 25 km^3 (Thomas et al. 2002); this model: 2506 km^3.
  EXPECT_NEAR(SignedVolume(loaded->mesh), 2506.0, 0.02 * 2506.0);
}

TEST(SharedShapeModels, BennuBinaryPly) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("bennu/bennu-osiris2019.ply");
  if (!loaded) GTEST_SKIP() << SharedFile("bennu/bennu-osiris2019.ply") << " not found";
  EXPECT_EQ(loaded->mesh.NumVertices(), 98306u);
  EXPECT_EQ(loaded->mesh.NumFaces(), 196608u);
  EXPECT_EQ(loaded->report.degenerate_faces_dropped, 0u);
  EXPECT_TRUE(IsClosedAndOriented(loaded->mesh));
  // The sphere of equal volume has radius 0.2449 km (published mean radius 0.245 km).
  const double expected_km3 = 4.0 / 3.0 * std::numbers::pi * std::pow(0.2449, 3);
  const double volume_km3 = SignedVolume(loaded->mesh);
  EXPECT_GT(volume_km3, 0.0);
  EXPECT_NEAR(volume_km3, expected_km3, 0.02 * expected_km3);
}

TEST(SharedShapeModels, ItokawaObjWithTextureCoordinatesAndMaterial) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("itokawa/ItokawaHayabusa.obj");
  if (!loaded) GTEST_SKIP() << SharedFile("itokawa/ItokawaHayabusa.obj") << " not found";
  EXPECT_EQ(loaded->mesh.NumVertices(), 25350u);
  EXPECT_EQ(loaded->mesh.NumFaces(), 49152u);
  EXPECT_GT(SignedVolume(loaded->mesh), 0.0);
}

TEST(SharedShapeModels, Comet67pPly) {
  const std::optional<LoadedMesh> loaded = LoadSharedModel("67p/67p-spc.ply");
  if (!loaded) GTEST_SKIP() << SharedFile("67p/67p-spc.ply") << " not found";
  EXPECT_EQ(loaded->mesh.NumVertices(), 48420u);
  EXPECT_EQ(loaded->mesh.NumFaces(), 96834u);
  EXPECT_NEAR(SignedVolume(loaded->mesh), 18.75, 0.02 * 18.75);  // published ~18.7 km^3
}

}  // namespace
}  // namespace celestim
