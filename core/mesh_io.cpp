// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/mesh_io.h"

#include <tiny_obj_loader.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/gltf_io.h"

namespace celestim {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

std::string ReadWholeFile(const std::string& path) {
  // An ifstream opens a directory without complaint and then reads nothing.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) Fail(path, "cannot open (it is a directory)");
  std::ifstream in(path, std::ios::binary);
  if (!in && !std::filesystem::exists(path, ec)) throw MissingFileError(path + ": cannot open");
  if (!in) Fail(path, "cannot open");
  std::string data;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    data.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) Fail(path, "read error");
  return data;
}

std::string Lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsSpace(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

// from_chars rejects the leading '+' that some writers emit.
std::string_view StripPlus(std::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  return token;
}

// Accepts "nan" and "inf" (the caller decides what they mean); rejects trailing garbage and
// values beyond double range.
std::optional<double> ParseDouble(std::string_view token) {
  token = StripPlus(token);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ParseInteger(std::string_view token) {
  token = StripPlus(token);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

// ---------------------------------------------------------------------------------------------
// OBJ

// Checks one "v x y z [w]" line, split into words.
void CheckObjVertex(const std::vector<std::string_view>& words,
                    std::size_t line_number,
                    std::size_t vertex,
                    const std::string& path) {
  const auto where = [&] {
    return "line " + std::to_string(line_number) + ": vertex " + std::to_string(vertex) +
           " (1-based " + std::to_string(vertex + 1) + ")";
  };
  if (words.size() < 4) {
    Fail(path, where() + " has " + std::to_string(words.size() - 1) + " coordinates, expected 3");
  }
  double xyz[3];
  for (int k = 0; k < 3; ++k) {
    const std::optional<double> value = ParseDouble(words[k + 1]);
    if (!value) {
      Fail(path, where() + " has a malformed coordinate '" + std::string(words[k + 1]) + "'");
    }
    xyz[k] = *value;
  }
  if (std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])) return;
  std::ostringstream message;
  message << where() << " has a non-finite coordinate (" << xyz[0] << ", " << xyz[1] << ", "
          << xyz[2] << ")";
  Fail(path, message.str());
}

// A face corner is v, v/vt, v//vn or v/vt/vn with integer indices (negative: relative).
// tinyobjloader reads "1.5" as 1 and "1x" as 1 without a word; such a file is rejected here.
bool IsObjIndex(std::string_view text) {
  if (!text.empty() && text[0] == '-') text.remove_prefix(1);
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

void CheckObjFaceLine(const std::vector<std::string_view>& words,
                      std::size_t line_number,
                      const std::string& path) {
  for (std::size_t i = 1; i < words.size(); ++i) {
    if (words[i][0] == '#') break;  // a trailing comment
    const std::string_view corner = words[i];
    const std::size_t first = corner.find('/');
    const std::size_t second =
        first == std::string_view::npos ? first : corner.find('/', first + 1);
    bool ok = IsObjIndex(corner.substr(0, first));
    if (ok && first != std::string_view::npos) {
      const std::string_view vt = corner.substr(first + 1, second - first - 1);
      ok = second == std::string_view::npos ? IsObjIndex(vt) : (vt.empty() || IsObjIndex(vt));
      if (ok && second != std::string_view::npos) ok = IsObjIndex(corner.substr(second + 1));
    }
    if (!ok) {
      Fail(path,
           "line " + std::to_string(line_number) + ": face corner '" + std::string(corner) +
               "' is not v, v/vt, v//vn or v/vt/vn with integer indices");
    }
  }
}

// tinyobjloader reads "nan", "inf" or any other unparsable coordinate as 0 without a warning,
// which would silently flatten part of a shape model; this pass rejects such files first.
void CheckObjVertexLines(const std::string& text, const std::string& path) {
  std::size_t line_start = 0;
  std::size_t line_number = 0;
  std::size_t vertex = 0;
  while (line_start < text.size()) {
    std::size_t line_end = text.find('\n', line_start);
    if (line_end == std::string::npos) line_end = text.size();
    const std::string_view line(text.data() + line_start, line_end - line_start);
    line_start = line_end + 1;
    ++line_number;

    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) continue;
    if (line_end == text.size() &&
        (words[0] == "v" || words[0] == "f" || words[0] == "vt" || words[0] == "vn")) {
      Fail(path,
           "line " + std::to_string(line_number) + " ('" + std::string(line.substr(0, 60)) +
               "') ends the file without a line end: the file looks truncated (if it is "
               "complete, end it with a newline)");
    }
    if (words[0] == "f") CheckObjFaceLine(words, line_number, path);
    if (words[0] != "v") continue;
    CheckObjVertex(words, line_number, vertex++, path);
  }
}

std::string TrimTrailingSpace(std::string text) {
  while (!text.empty() && IsSpace(text.back())) text.pop_back();
  return text;
}

// tinyobjloader appends one "Degenerated face found" warning per face with fewer than 3 vertices
// and drops that face; counting them keeps the clean report honest.
std::size_t CountOccurrences(const std::string& text, std::string_view what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++count;
  }
  return count;
}

// tinyobjloader passes an index beyond the vertex count through with only a warning, and turns a
// relative index reaching before the first vertex into a negative one without any; both are
// caught here, per polygon, with the index as written in the file (1-based).
void CheckObjPolygonIndex(int index,
                          std::size_t polygon,
                          int num_vertices,
                          const std::string& path) {
  if (index >= 0 && index < num_vertices) return;
  const std::string face = "face " + std::to_string(polygon);
  if (index < 0) {
    Fail(path,
         face + " has a vertex index that points before the first vertex (relative " +
             "index too negative, or an index too large to represent)");
  }
  Fail(path,
       face + " has vertex index " + std::to_string(static_cast<long long>(index) + 1) +
           " outside [1, " + std::to_string(num_vertices) + "]");
}

void AppendObjShapeFaces(const tinyobj::mesh_t& shape_mesh,
                         int num_vertices,
                         const std::string& path,
                         std::size_t* polygon,
                         std::vector<Eigen::Vector3i>* faces,
                         std::vector<Eigen::Vector3i>* face_texcoords) {
  // num_face_vertices is an unsigned char, so a polygon of 256 or more vertices wraps around and
  // its count no longer matches the index list.
  std::size_t total = 0;
  for (const unsigned char n : shape_mesh.num_face_vertices) total += n;
  if (total != shape_mesh.indices.size()) {
    Fail(path, "a polygon has 256 or more vertices, more than tinyobjloader can read");
  }
  std::size_t offset = 0;
  for (const unsigned char n : shape_mesh.num_face_vertices) {
    const tinyobj::index_t* corners = shape_mesh.indices.data() + offset;
    for (unsigned k = 0; k < n; ++k) {
      CheckObjPolygonIndex(corners[k].vertex_index, *polygon, num_vertices, path);
    }
    // Fan triangulation keeps the polygon's winding.
    for (unsigned k = 1; k + 1 < n; ++k) {
      faces->emplace_back(
          corners[0].vertex_index, corners[k].vertex_index, corners[k + 1].vertex_index);
      // tinyobjloader gives −1 for a corner without `vt`.
      face_texcoords->emplace_back(
          corners[0].texcoord_index, corners[k].texcoord_index, corners[k + 1].texcoord_index);
    }
    offset += n;
    ++*polygon;
  }
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyTypeInfo {
  std::string_view name;
  std::string_view alias;
  PlyType type;
  std::size_t size;
};

constexpr PlyTypeInfo kPlyTypes[] = {
    {"char", "int8", PlyType::kInt8, 1},
    {"uchar", "uint8", PlyType::kUint8, 1},
    {"short", "int16", PlyType::kInt16, 2},
    {"ushort", "uint16", PlyType::kUint16, 2},
    {"int", "int32", PlyType::kInt32, 4},
    {"uint", "uint32", PlyType::kUint32, 4},
    {"float", "float32", PlyType::kFloat32, 4},
    {"double", "float64", PlyType::kFloat64, 8},
};

const PlyTypeInfo& Info(PlyType type) { return kPlyTypes[static_cast<int>(type)]; }

std::optional<PlyType> ParsePlyType(std::string_view name) {
  for (const PlyTypeInfo& info : kPlyTypes) {
    if (name == info.name || name == info.alias) return info.type;
  }
  return std::nullopt;
}

bool IsInteger(PlyType type) { return type != PlyType::kFloat32 && type != PlyType::kFloat64; }

// What a property is used for when building the mesh.
enum class PlyRole { kSkip, kX, kY, kZ, kVertexIndices };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the item type, for a list
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // lists only
  PlyRole role = PlyRole::kSkip;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  // first byte after the end_header line
};

// Parses the ASCII header of `data`; every message names the header line.
class PlyHeaderParser {
 public:
  PlyHeaderParser(const std::string& data, const std::string& path) : data_(data), path_(path) {}

  PlyHeader Parse() {
    std::string_view line;
    if (!NextLine(&line) || line != "ply") Fail(path_, "not a PLY file (first line is not 'ply')");
    bool have_format = false;
    while (true) {
      if (!NextLine(&line)) Fail(path_, "PLY header has no end_header line (truncated header?)");
      const std::vector<std::string_view> words = SplitWords(line);
      if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
      if (words[0] == "end_header") break;
      if (words[0] == "format") {
        if (have_format) Error("second format line");
        ParseFormat(words);
        have_format = true;
      } else if (words[0] == "element") {
        ParseElement(words);
      } else if (words[0] == "property") {
        ParseProperty(words);
      } else {
        Error("unknown keyword '" + std::string(words[0]) + "'");
      }
    }
    if (!have_format) Fail(path_, "PLY header has no format line");
    header_.body_offset = offset_;
    return std::move(header_);
  }

 private:
  // Lines end with "\n" or "\r\n".
  bool NextLine(std::string_view* line) {
    if (offset_ >= data_.size()) return false;
    std::size_t end = data_.find('\n', offset_);
    if (end == std::string::npos) return false;  // the header must end with a newline
    *line = std::string_view(data_.data() + offset_, end - offset_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    offset_ = end + 1;
    ++line_number_;
    return true;
  }

  [[noreturn]] void Error(const std::string& problem) const {
    Fail(path_, "PLY header line " + std::to_string(line_number_) + ": " + problem);
  }

  void ParseFormat(const std::vector<std::string_view>& words) {
    if (words.size() != 3) {
      Error("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
    }
    if (words[1] == "ascii") {
      header_.format = PlyFormat::kAscii;
    } else if (words[1] == "binary_little_endian") {
      header_.format = PlyFormat::kBinaryLittleEndian;
    } else if (words[1] == "binary_big_endian") {
      header_.format = PlyFormat::kBinaryBigEndian;
    } else {
      Error("unknown format '" + std::string(words[1]) + "'");
    }
    if (words[2] != "1.0") Error("unsupported PLY version '" + std::string(words[2]) + "'");
  }

  void ParseElement(const std::vector<std::string_view>& words) {
    if (words.size() != 3) Error("expected 'element <name> <count>'");
    const std::optional<std::int64_t> count = ParseInteger(words[2]);
    if (!count || *count < 0) Error("bad element count '" + std::string(words[2]) + "'");
    PlyElement element;
    element.name = std::string(words[1]);
    element.count = static_cast<std::uint64_t>(*count);
    header_.elements.push_back(std::move(element));
  }

  PlyType Type(std::string_view name) const {
    const std::optional<PlyType> type = ParsePlyType(name);
    if (!type) Error("unknown property type '" + std::string(name) + "'");
    return *type;
  }

  void ParseProperty(const std::vector<std::string_view>& words) {
    if (header_.elements.empty()) Error("property before any element");
    PlyProperty property;
    if (words.size() >= 2 && words[1] == "list") {
      if (words.size() != 5) Error("expected 'property list <count type> <item type> <name>'");
      property.is_list = true;
      property.count_type = Type(words[2]);
      if (!IsInteger(property.count_type)) Error("list count type must be an integer type");
      property.type = Type(words[3]);
      property.name = std::string(words[4]);
    } else {
      if (words.size() != 3) Error("expected 'property <type> <name>'");
      property.type = Type(words[1]);
      property.name = std::string(words[2]);
    }
    header_.elements.back().properties.push_back(std::move(property));
  }

  const std::string& data_;
  const std::string& path_;
  std::size_t offset_ = 0;
  std::size_t line_number_ = 0;
  PlyHeader header_;
};

// The vertex element's x, y and z become the vertex coordinates.
void MarkCoordinates(PlyElement& vertex, const std::string& path) {
  const std::pair<std::string_view, PlyRole> coordinates[] = {
      {"x", PlyRole::kX}, {"y", PlyRole::kY}, {"z", PlyRole::kZ}};
  for (const auto& coordinate : coordinates) {
    auto it = std::find_if(vertex.properties.begin(), vertex.properties.end(), [&](auto& p) {
      return p.name == coordinate.first && !p.is_list;
    });
    if (it == vertex.properties.end()) {
      Fail(path,
           "PLY vertex element has no scalar property '" + std::string(coordinate.first) + "'");
    }
    it->role = coordinate.second;
  }
}

void MarkVertexIndices(PlyElement& face, const std::string& path) {
  auto it = std::find_if(face.properties.begin(), face.properties.end(), [](auto& p) {
    return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
  });
  if (it == face.properties.end()) {
    Fail(path, "PLY face element has no 'vertex_indices' list property");
  }
  if (!IsInteger(it->type)) Fail(path, "PLY vertex_indices must have an integer item type");
  it->role = PlyRole::kVertexIndices;
}

// The unique element called `name`.
PlyElement& FindElement(PlyHeader& header, const std::string& name, const std::string& path) {
  PlyElement* found = nullptr;
  for (PlyElement& element : header.elements) {
    if (element.name != name) continue;
    if (found != nullptr) Fail(path, "PLY header has two '" + name + "' elements");
    found = &element;
  }
  if (found == nullptr) {
    Fail(path,
         "PLY header has no " + name + " element" +
             (name == "face" ? " (a point cloud is not a mesh)" : ""));
  }
  return *found;
}

// Marks the properties the mesh is built from; returns the vertex count.
int AssignPlyRoles(PlyHeader& header, const std::string& path) {
  PlyElement& vertex = FindElement(header, "vertex", path);
  PlyElement& face = FindElement(header, "face", path);
  if (vertex.count > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    Fail(path, "too many vertices (" + std::to_string(vertex.count) + ")");
  }
  MarkCoordinates(vertex, path);
  MarkVertexIndices(face, path);
  return static_cast<int>(vertex.count);
}

enum class ReadStatus { kOk, kEnd, kMalformed };

double DecodeBinary(const unsigned char* bytes, PlyType type) {
  switch (type) {
    case PlyType::kInt8:
      return static_cast<std::int8_t>(bytes[0]);
    case PlyType::kUint8:
      return bytes[0];
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, bytes, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, bytes, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, bytes, 4);
      return v;
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, bytes, 8);
      return v;
    }
  }
  return 0.0;
}

// Reads binary values; every PLY type converts to double exactly.
class BinaryCursor {
 public:
  BinaryCursor(std::string_view data, bool swap_bytes) : data_(data), swap_(swap_bytes) {}

  ReadStatus Read(PlyType type, double* value) {
    const std::size_t size = Info(type).size;
    if (data_.size() - offset_ < size) return ReadStatus::kEnd;
    unsigned char bytes[8];
    std::memcpy(bytes, data_.data() + offset_, size);
    if (swap_) std::reverse(bytes, bytes + size);
    offset_ += size;
    *value = DecodeBinary(bytes, type);
    return ReadStatus::kOk;
  }

  ReadStatus Skip(PlyType type, std::uint64_t count) {
    const std::size_t size = Info(type).size;
    if (count > (data_.size() - offset_) / size) return ReadStatus::kEnd;
    offset_ += static_cast<std::size_t>(count) * size;
    return ReadStatus::kOk;
  }

  std::string LastToken() const { return {}; }
  // Bytes after the last record read.
  std::size_t Remaining() const { return data_.size() - offset_; }

 private:
  std::string_view data_;
  std::size_t offset_ = 0;
  bool swap_;
};

// Reads whitespace-separated ASCII values; line breaks carry no meaning.
class AsciiCursor {
 public:
  explicit AsciiCursor(std::string_view data) : data_(data) {}

  ReadStatus Read(PlyType type, double* value) {
    while (offset_ < data_.size() && IsSpace(data_[offset_])) ++offset_;
    if (offset_ == data_.size()) return ReadStatus::kEnd;
    const std::size_t start = offset_;
    while (offset_ < data_.size() && !IsSpace(data_[offset_])) ++offset_;
    token_ = data_.substr(start, offset_ - start);
    return IsInteger(type) ? ParseIntegerToken(type, value) : ParseFloatToken(value);
  }

  ReadStatus Skip(PlyType type, std::uint64_t count) {
    double ignored = 0.0;
    for (std::uint64_t i = 0; i < count; ++i) {
      const ReadStatus status = Read(type, &ignored);
      if (status != ReadStatus::kOk) return status;
    }
    return ReadStatus::kOk;
  }

  std::string LastToken() const { return std::string(token_); }
  // Non-space bytes after the last record read (trailing white space is fine in ASCII).
  std::size_t Remaining() const {
    std::size_t at = offset_;
    while (at < data_.size() && IsSpace(data_[at])) ++at;
    return data_.size() - at;
  }

 private:
  ReadStatus ParseIntegerToken(PlyType type, double* value) const {
    const std::optional<std::int64_t> parsed = ParseInteger(token_);
    if (!parsed) return ReadStatus::kMalformed;
    const std::size_t bits = 8 * Info(type).size;
    const bool is_signed =
        type == PlyType::kInt8 || type == PlyType::kInt16 || type == PlyType::kInt32;
    const std::int64_t lo = is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
    const std::int64_t hi =
        is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
    if (*parsed < lo || *parsed > hi) return ReadStatus::kMalformed;
    *value = static_cast<double>(*parsed);
    return ReadStatus::kOk;
  }

  ReadStatus ParseFloatToken(double* value) const {
    const std::optional<double> parsed = ParseDouble(token_);
    if (!parsed) return ReadStatus::kMalformed;
    *value = *parsed;
    return ReadStatus::kOk;
  }

  std::string_view data_;
  std::size_t offset_ = 0;
  std::string_view token_;
};

// Lower bound on the bytes each record of `element` takes (binary), or on the characters (ASCII:
// one digit and one separator per value). Used to catch truncation early and to bound the
// memory reserved from a header's claims.
std::uint64_t MinRecordBytes(const PlyElement& element, bool binary) {
  std::uint64_t bytes = 0;
  for (const PlyProperty& p : element.properties) {
    bytes += binary ? Info(p.is_list ? p.count_type : p.type).size : 2;
  }
  return bytes;
}

void CheckBinaryBodySize(const PlyHeader& header, std::size_t body_size, const std::string& path) {
  std::uint64_t remaining = body_size;
  for (const PlyElement& element : header.elements) {
    const std::uint64_t record = MinRecordBytes(element, /*binary=*/true);
    if (record == 0) continue;
    if (element.count > remaining / record) {
      Fail(path,
           "truncated: element '" + element.name + "' needs at least " +
               std::to_string(element.count) + " x " + std::to_string(record) + " bytes but only " +
               std::to_string(remaining) + " remain");
    }
    remaining -= element.count * record;
  }
}

// Reads the PLY body into a mesh, one element record at a time.
template <class Cursor>
class PlyBodyReader {
 public:
  PlyBodyReader(Cursor cursor, const PlyHeader& header, int num_vertices, const std::string& path)
      : cursor_(std::move(cursor)), header_(header), num_vertices_(num_vertices), path_(path) {}

  // Returns the number of polygons with fewer than 3 vertices, which are dropped.
  std::size_t Read(TriangleMesh* mesh, std::size_t body_size) {
    mesh_ = mesh;
    for (const PlyElement& element : header_.elements) {
      const bool is_vertex = element.name == "vertex";
      // Capped by what the body can hold, so that a bogus count cannot exhaust memory.
      const std::uint64_t reserve = std::min(
          element.count, body_size / std::max<std::uint64_t>(1, MinRecordBytes(element, false)));
      if (is_vertex) mesh_->vertices_m.reserve(reserve);
      if (element.name == "face") mesh_->faces.reserve(reserve);
      for (std::uint64_t record = 0; record < element.count; ++record) {
        ReadRecord(element, record, is_vertex);
      }
    }
    // Data beyond the declared elements means the header's counts are not the file's: a file
    // appended to, or a count written wrong. Either way the mesh read would be a guess.
    if (cursor_.Remaining() > 0) {
      Fail(path_,
           std::to_string(cursor_.Remaining()) +
               " bytes follow the last element the header declares (element counts wrong?)");
    }
    return short_polygons_;
  }

 private:
  void ReadRecord(const PlyElement& element, std::uint64_t record, bool is_vertex) {
    Eigen::Vector3f xyz = Eigen::Vector3f::Zero();
    for (const PlyProperty& property : element.properties) {
      if (property.is_list) {
        ReadList(element, record, property);
        continue;
      }
      double value = 0.0;
      Check(cursor_.Read(property.type, &value), element, record, property);
      switch (property.role) {
        case PlyRole::kX:
          xyz.x() = static_cast<float>(value);
          break;
        case PlyRole::kY:
          xyz.y() = static_cast<float>(value);
          break;
        case PlyRole::kZ:
          xyz.z() = static_cast<float>(value);
          break;
        default:
          break;
      }
    }
    if (is_vertex) mesh_->vertices_m.push_back(xyz);
  }

  void ReadList(const PlyElement& element, std::uint64_t record, const PlyProperty& property) {
    double count_value = 0.0;
    Check(cursor_.Read(property.count_type, &count_value), element, record, property);
    if (count_value < 0) {
      Fail(path_,
           "element '" + element.name + "' " + std::to_string(record) + ", property '" +
               property.name + "': negative list length");
    }
    const auto count = static_cast<std::uint64_t>(count_value);
    if (property.role != PlyRole::kVertexIndices) {
      Check(cursor_.Skip(property.type, count), element, record, property);
      return;
    }
    polygon_.clear();
    for (std::uint64_t k = 0; k < count; ++k) {
      double index = 0.0;
      Check(cursor_.Read(property.type, &index), element, record, property);
      if (index < 0 || index >= num_vertices_) {
        Fail(path_,
             "face " + std::to_string(record) + " has vertex index " +
                 std::to_string(static_cast<long long>(index)) + " outside [0, " +
                 std::to_string(num_vertices_) + ")");
      }
      polygon_.push_back(static_cast<int>(index));
    }
    if (polygon_.size() < 3) ++short_polygons_;
    // Fan triangulation keeps the polygon's winding.
    for (std::size_t k = 1; k + 1 < polygon_.size(); ++k) {
      mesh_->faces.emplace_back(polygon_[0], polygon_[k], polygon_[k + 1]);
    }
  }

  void Check(ReadStatus status,
             const PlyElement& element,
             std::uint64_t record,
             const PlyProperty& property) const {
    if (status == ReadStatus::kOk) return;
    const std::string where = "element '" + element.name + "' " + std::to_string(record) + " of " +
                              std::to_string(element.count) + ", property '" + property.name + "'";
    if (status == ReadStatus::kEnd) Fail(path_, "truncated: data ends in " + where);
    Fail(path_, where + ": malformed value '" + cursor_.LastToken() + "'");
  }

  Cursor cursor_;
  const PlyHeader& header_;
  const int num_vertices_;
  const std::string& path_;
  TriangleMesh* mesh_ = nullptr;
  std::vector<int> polygon_;
  std::size_t short_polygons_ = 0;
};

bool NeedsByteSwap(PlyFormat format) {
  const bool little = std::endian::native == std::endian::little;
  return format == PlyFormat::kBinaryLittleEndian ? !little : little;
}

void AppendLittleEndian(std::string* out, std::uint32_t value) {
  for (int shift = 0; shift < 32; shift += 8) out->push_back(static_cast<char>(value >> shift));
}

// ---------------------------------------------------------------------------------------------
// ICQ (Gaskell implicitly connected quadrilateral) and vertex/facet tables

// The numbers of one line, split on spaces, tabs, commas and semicolons; empty fields (",,")
// are dropped. nullopt when a field is not a number.
std::optional<std::vector<double>> LineNumbers(std::string_view line) {
  std::vector<double> numbers;
  std::size_t i = 0;
  auto is_separator = [](char c) { return IsSpace(c) || c == ',' || c == ';'; };
  while (i < line.size()) {
    while (i < line.size() && is_separator(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    if (i == start) continue;
    const std::optional<double> value = ParseDouble(line.substr(start, i - start));
    if (!value) return std::nullopt;
    numbers.push_back(*value);
  }
  return numbers;
}

// Non-empty lines of a text file with their 1-based line numbers.
std::vector<std::pair<std::size_t, std::string_view>> NonEmptyLines(std::string_view text) {
  std::vector<std::pair<std::size_t, std::string_view>> lines;
  std::size_t start = 0, number = 1;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!SplitWords(line).empty()) lines.emplace_back(number, line);
    if (end == text.size()) break;
    start = end + 1;
    ++number;
  }
  return lines;
}

Eigen::Vector3f FiniteVertex(const std::vector<double>& xyz,
                             std::size_t line_number,
                             const std::string& path) {
  for (double c : xyz) {
    if (!std::isfinite(c) || std::abs(c) > std::numeric_limits<float>::max())
      Fail(path, "line " + std::to_string(line_number) + ": vertex coordinate is not finite");
  }
  return {static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2])};
}

// Twice the signed volume that `faces` [begin, end) enclose with the origin.
double SignedVolumeOfFaces(const TriangleMesh& mesh, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t f = begin; f < end; ++f) {
    const Eigen::Vector3d a = mesh.vertices_m[mesh.faces[f][0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices_m[mesh.faces[f][1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices_m[mesh.faces[f][2]].cast<double>();
    sum += a.dot(b.cross(c));
  }
  return sum;
}

// Index base of a facet table: 1-based when no index is 0 (the usual Fortran/PDS convention).
int FacetIndexBase(const std::vector<std::array<std::int64_t, 3>>& facets) {
  for (const auto& f : facets) {
    if (f[0] == 0 || f[1] == 0 || f[2] == 0) return 0;
  }
  return 1;
}

// The facet file of a vertex table: the file name with "vert..." (up to the extension)
// replaced by "facet" or "facets", e.g. Didymos_A_vert_met.csv -> Didymos_A_facet.csv.
std::optional<std::string> PartnerFacetFile(const std::string& vertex_path) {
  const std::filesystem::path path(vertex_path);
  const std::string stem = path.stem().string();
  const std::size_t at = Lowercase(stem).rfind("vert");
  if (at == std::string::npos) return std::nullopt;
  for (const char* facet : {"facet", "facets", "Facet", "Facets", "FACET", "FACETS"}) {
    const std::filesystem::path candidate =
        path.parent_path() / (stem.substr(0, at) + facet + path.extension().string());
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate.string();
  }
  return std::nullopt;
}

bool LooksLikeIcq(const std::string& text) {
  const auto lines = NonEmptyLines(std::string_view(text).substr(0, 256));
  if (lines.empty()) return false;
  const auto words = SplitWords(lines[0].second);
  return words.size() == 1 && ParseInteger(words[0]).has_value();
}

}  // namespace

bool IsGltfFile(const std::string& path) {
  const std::string extension = Lowercase(std::filesystem::path(path).extension().string());
  return extension == ".gltf" || extension == ".glb";
}

LoadedMesh LoadMesh(const std::string& path) {
  const std::string extension = Lowercase(std::filesystem::path(path).extension().string());
  if (extension == ".obj") return LoadObj(path);
  if (IsGltfFile(path)) return LoadGltf(path);
  if (extension == ".ply") return LoadPly(path);
  if (extension == ".icq") return LoadIcq(path);
  if (extension == ".csv" || extension == ".tab" || extension == ".txt" || extension == ".dat") {
    if (extension != ".csv" && LooksLikeIcq(ReadWholeFile(path))) return LoadIcq(path);
    const std::optional<std::string> facets = PartnerFacetFile(path);
    if (!facets) {
      Fail(path,
           "a vertex table needs its facet table beside it (a file named like this one with "
           "\"vert...\" replaced by \"facet\"); none found");
    }
    return LoadVertexFacetTables(path, *facets);
  }
  const std::string what = extension.empty() ? "no extension" : "'" + extension + "'";
  Fail(path,
       "unknown mesh format (" + what +
           "; expected .obj, .ply, .icq, .gltf, .glb, or a vertex table .csv/.tab/.txt/.dat with "
           "its facet "
           "table)");
}

LoadedMesh LoadIcq(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  const auto lines = NonEmptyLines(text);
  if (lines.empty()) Fail(path, "empty ICQ file (expected the grid size q on the first line)");
  const auto first = SplitWords(lines[0].second);
  const std::optional<std::int64_t> q =
      first.size() == 1 ? ParseInteger(first[0]) : std::optional<std::int64_t>();
  if (!q || *q < 1 || *q > 4096)
    Fail(path, "line 1: expected the ICQ grid size q (an integer in [1, 4096])");
  const std::size_t side = static_cast<std::size_t>(*q) + 1;
  const std::size_t expected = 6 * side * side;
  if (lines.size() - 1 != expected) {
    Fail(path,
         "ICQ q = " + std::to_string(*q) + " needs 6 x (q+1)^2 = " + std::to_string(expected) +
             " vertex lines, found " + std::to_string(lines.size() - 1) +
             (lines.size() - 1 < expected ? " (truncated file?)" : ""));
  }
  // Grid point (i, j) of cube face f, in file order (i fastest).
  std::vector<Eigen::Vector3f> points(expected);
  for (std::size_t n = 0; n < expected; ++n) {
    const auto& [line_number, line] = lines[n + 1];
    const std::optional<std::vector<double>> xyz = LineNumbers(line);
    if (!xyz || xyz->size() != 3)
      Fail(path, "line " + std::to_string(line_number) + ": expected 3 numbers x y z");
    points[n] = FiniteVertex(*xyz, line_number, path);
  }
  // The cube-edge points are stored once per face holding them. The copies are not always
  // identical (Eros' 64q model has copies 3 m apart on a 170 m grid), so copies are found by
  // distance: within 5 % of the grid spacing (body size / q), far below the spacing itself.
  std::vector<int> representative(expected);
  for (std::size_t n = 0; n < expected; ++n) representative[n] = static_cast<int>(n);
  std::vector<std::size_t> boundary;
  float size = 0;
  for (std::size_t n = 0; n < expected; ++n) {
    const std::size_t i = n % side, j = (n / side) % side;
    size = std::max(size, points[n].norm());
    if (i == 0 || j == 0 || i == side - 1 || j == side - 1) boundary.push_back(n);
  }
  const float tolerance = 0.05f * size / static_cast<float>(*q);
  // Union–find: a cube corner is on three faces, and its copies are merged whichever pair is
  // met first.
  auto root = [&](std::size_t n) {
    while (representative[n] != static_cast<int>(n))
      n = static_cast<std::size_t>(representative[n]);
    return n;
  };
  for (std::size_t a = 0; a < boundary.size(); ++a) {
    const std::size_t n = boundary[a];
    for (std::size_t b = a + 1; b < boundary.size(); ++b) {
      const std::size_t m = boundary[b];
      if (m / (side * side) == n / (side * side)) continue;  // same cube face
      if ((points[m] - points[n]).norm() > tolerance) continue;
      const std::size_t rn = root(n), rm = root(m);
      if (rn != rm) representative[std::max(rn, rm)] = static_cast<int>(std::min(rn, rm));
    }
  }
  for (std::size_t n = 0; n < expected; ++n) representative[n] = static_cast<int>(root(n));
  LoadedMesh loaded;
  TriangleMesh& mesh = loaded.mesh;
  std::vector<int> grid(expected, -1);
  for (std::size_t n = 0; n < expected; ++n) {
    const std::size_t r = static_cast<std::size_t>(representative[n]);
    if (grid[r] < 0) {
      grid[r] = static_cast<int>(mesh.vertices_m.size());
      mesh.vertices_m.push_back(points[r]);
    }
    grid[n] = grid[r];
  }
  const int qi = static_cast<int>(*q);
  for (int f = 0; f < 6; ++f) {
    const std::size_t face_begin = mesh.faces.size();
    auto at = [&](int i, int j) { return grid[(f * side + j) * side + i]; };
    for (int j = 0; j < qi; ++j) {
      for (int i = 0; i < qi; ++i) {
        mesh.faces.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
        mesh.faces.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
      }
    }
    // The six cube faces are not all laid out with the same handedness; each is turned to
    // face outwards on its own (an ICQ body is star-shaped around its origin by construction).
    if (SignedVolumeOfFaces(mesh, face_begin, mesh.faces.size()) < 0) {
      for (std::size_t k = face_begin; k < mesh.faces.size(); ++k)
        std::swap(mesh.faces[k][1], mesh.faces[k][2]);
    }
  }
  loaded.report = CheckAndCleanMesh(mesh, path);
  return loaded;
}

LoadedMesh LoadVertexFacetTables(const std::string& vertex_path, const std::string& facet_path) {
  LoadedMesh loaded;
  TriangleMesh& mesh = loaded.mesh;
  const std::string vertex_text = ReadWholeFile(vertex_path);
  for (const auto& [line_number, line] : NonEmptyLines(vertex_text)) {
    const std::optional<std::vector<double>> numbers = LineNumbers(line);
    if (!numbers || (numbers->size() != 3 && numbers->size() != 4)) {
      Fail(vertex_path,
           "line " + std::to_string(line_number) +
               ": expected a vertex as x,y,z or id,x,y,z (3 or 4 numbers)");
    }
    const std::vector<double> xyz(numbers->end() - 3, numbers->end());
    mesh.vertices_m.push_back(FiniteVertex(xyz, line_number, vertex_path));
  }
  if (mesh.vertices_m.empty()) Fail(vertex_path, "no vertices");
  const std::string facet_text = ReadWholeFile(facet_path);
  std::vector<std::array<std::int64_t, 3>> facets;
  std::vector<std::size_t> facet_lines;
  for (const auto& [line_number, line] : NonEmptyLines(facet_text)) {
    const std::optional<std::vector<double>> numbers = LineNumbers(line);
    if (!numbers || (numbers->size() != 3 && numbers->size() != 4)) {
      Fail(facet_path,
           "line " + std::to_string(line_number) +
               ": expected a facet as i,j,k or id,i,j,k (3 or 4 integers)");
    }
    std::array<std::int64_t, 3> facet{};
    for (int k = 0; k < 3; ++k) {
      const double value = (*numbers)[numbers->size() - 3 + k];
      if (value != std::floor(value) || std::abs(value) > 2e9)
        Fail(facet_path,
             "line " + std::to_string(line_number) + ": vertex index is not an integer");
      facet[k] = static_cast<std::int64_t>(value);
    }
    facets.push_back(facet);
    facet_lines.push_back(line_number);
  }
  if (facets.empty()) Fail(facet_path, "no facets");
  const int base = FacetIndexBase(facets);
  const auto num_vertices = static_cast<std::int64_t>(mesh.vertices_m.size());
  for (std::size_t f = 0; f < facets.size(); ++f) {
    Eigen::Vector3i face;
    for (int k = 0; k < 3; ++k) {
      const std::int64_t index = facets[f][k] - base;
      if (index < 0 || index >= num_vertices) {
        Fail(facet_path,
             "line " + std::to_string(facet_lines[f]) + ": vertex index " +
                 std::to_string(facets[f][k]) + " outside [" + std::to_string(base) + ", " +
                 std::to_string(num_vertices - 1 + base) + "] (" + vertex_path + " has " +
                 std::to_string(num_vertices) + " vertices)");
      }
      face[k] = static_cast<int>(index);
    }
    mesh.faces.push_back(face);
  }
  loaded.report = CheckAndCleanMesh(mesh, facet_path);
  return loaded;
}

LoadedMesh LoadObj(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  CheckObjVertexLines(text, path);

  tinyobj::ObjReaderConfig config;
  // We fan-triangulate ourselves: tinyobjloader's triangulation drops faces with a bad index
  // with only a warning, and we want such a file rejected.
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // Parsing from memory skips the mtllib files, which only carry appearance.
  if (!reader.ParseFromString(text, "", config)) {
    Fail(path, "malformed OBJ: " + TrimTrailingSpace(reader.Error()));
  }

  const std::vector<float>& coordinates = reader.GetAttrib().vertices;
  LoadedMesh loaded;
  TriangleMesh& mesh = loaded.mesh;
  mesh.vertices_m.reserve(coordinates.size() / 3);
  for (std::size_t i = 0; i + 2 < coordinates.size(); i += 3) {
    mesh.vertices_m.emplace_back(coordinates[i], coordinates[i + 1], coordinates[i + 2]);
  }
  const int num_vertices = static_cast<int>(mesh.vertices_m.size());
  std::size_t polygon = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    AppendObjShapeFaces(
        shape.mesh, num_vertices, path, &polygon, &mesh.faces, &mesh.face_texcoords);
    mesh.face_groups.resize(mesh.faces.size(), static_cast<int>(mesh.group_names.size()));
    mesh.group_names.push_back(shape.name);
  }
  // A file without `o`/`g` statements has one unnamed group: no groups at all.
  if (mesh.group_names.size() == 1 && mesh.group_names[0].empty()) {
    mesh.face_groups.clear();
    mesh.group_names.clear();
  }
  const std::vector<float>& uv = reader.GetAttrib().texcoords;
  for (std::size_t i = 0; i + 1 < uv.size(); i += 2) mesh.texcoords.emplace_back(uv[i], uv[i + 1]);
  const bool any_texcoord = std::any_of(
      mesh.face_texcoords.begin(), mesh.face_texcoords.end(), [](const Eigen::Vector3i& c) {
        return c[0] >= 0 || c[1] >= 0 || c[2] >= 0;
      });
  if (!any_texcoord) {
    mesh.face_texcoords.clear();
    mesh.texcoords.clear();
  }
  const std::size_t short_polygons = CountOccurrences(reader.Warning(), "Degenerated face");
  loaded.report = CheckAndCleanMesh(mesh, path);
  loaded.report.degenerate_faces_dropped += short_polygons;
  return loaded;
}

LoadedMesh LoadPly(const std::string& path) {
  const std::string data = ReadWholeFile(path);
  PlyHeader header = PlyHeaderParser(data, path).Parse();
  const int num_vertices = AssignPlyRoles(header, path);
  const std::string_view body = std::string_view(data).substr(header.body_offset);

  LoadedMesh loaded;
  std::size_t short_polygons = 0;
  if (header.format == PlyFormat::kAscii) {
    PlyBodyReader<AsciiCursor> reader(AsciiCursor(body), header, num_vertices, path);
    short_polygons = reader.Read(&loaded.mesh, body.size());
  } else {
    CheckBinaryBodySize(header, body.size(), path);
    PlyBodyReader<BinaryCursor> reader(
        BinaryCursor(body, NeedsByteSwap(header.format)), header, num_vertices, path);
    short_polygons = reader.Read(&loaded.mesh, body.size());
  }
  loaded.report = CheckAndCleanMesh(loaded.mesh, path);
  loaded.report.degenerate_faces_dropped += short_polygons;
  return loaded;
}

void SavePly(const TriangleMesh& mesh, const std::string& path) {
  std::string data = "ply\nformat binary_little_endian 1.0\ncomment celestim\n";
  data += "element vertex " + std::to_string(mesh.vertices_m.size()) + "\n";
  data += "property float x\nproperty float y\nproperty float z\n";
  data += "element face " + std::to_string(mesh.faces.size()) + "\n";
  data += "property list uchar int vertex_indices\nend_header\n";
  data.reserve(data.size() + 12 * mesh.vertices_m.size() + 13 * mesh.faces.size());
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    for (int k = 0; k < 3; ++k) AppendLittleEndian(&data, std::bit_cast<std::uint32_t>(v[k]));
  }
  for (const Eigen::Vector3i& f : mesh.faces) {
    data.push_back(3);
    for (int k = 0; k < 3; ++k) AppendLittleEndian(&data, static_cast<std::uint32_t>(f[k]));
  }

  // Writing beside the target and renaming means a reader never sees a half-written file.
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) Fail(path, "cannot write (cannot create " + temporary + ")");
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      Fail(path, "cannot write " + temporary);
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    Fail(path, "cannot rename " + temporary + ": " + ec.message());
  }
}

}  // namespace celestim
