// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/isis_cube.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "mission/gdal_raster.h"

namespace celestim {
namespace {

int PixelBytes(const PvlNode& pixels) {
  const std::string type = pixels.String("Type");
  if (type == "UnsignedByte") return 1;
  if (type == "SignedWord" || type == "UnsignedWord") return 2;
  if (type == "SignedInteger" || type == "UnsignedInteger" || type == "Real") return 4;
  if (type == "Double") return 8;
  throw InputError(pixels.Where() + ": keyword Type = '" + type +
                   "' is not an ISIS pixel type (UnsignedByte, SignedWord, UnsignedWord, "
                   "SignedInteger, Real, Double)");
}

// ISIS marks NULL, low/high instrument and representation saturation with reserved values.
bool IsSpecialPixel(double stored, const std::string& type) {
  if (type == "UnsignedByte") return stored <= 0 || stored >= 255;
  if (type == "SignedWord") return stored <= -32752;
  if (type == "UnsignedWord") return stored <= 2 || stored >= 65534;
  if (type == "Real") return stored <= -3.4028226e38 || !std::isfinite(stored);
  if (type == "Double") return stored <= -1.7976931348623e308 || !std::isfinite(stored);
  return false;
}

std::uintmax_t FileSize(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read (" + ec.message() + ")");
  return size;
}

long long PositiveInteger(const PvlNode& node, const std::string& name) {
  const long long value = node.Integer(name);
  if (value < 1)
    throw InputError(node.Where() + ": keyword " + name + " = " + std::to_string(value) +
                     " must be at least 1");
  return value;
}

// Bytes of the core the label describes: checked against the file before GDAL reads it, so a
// truncated cube is reported as such.
std::uintmax_t CoreBytes(const PvlNode& core, int pixel_bytes) {
  const PvlNode& dimensions = core.Child("Dimensions");
  const long long samples = PositiveInteger(dimensions, "Samples");
  const long long lines = PositiveInteger(dimensions, "Lines");
  const long long bands = PositiveInteger(dimensions, "Bands");
  const std::string format = core.String("Format");
  if (format == "BandSequential") return std::uintmax_t(samples * lines * bands * pixel_bytes);
  if (format == "Tile") {
    const long long tile_samples = PositiveInteger(core, "TileSamples");
    const long long tile_lines = PositiveInteger(core, "TileLines");
    const long long across = (samples + tile_samples - 1) / tile_samples;
    const long long down = (lines + tile_lines - 1) / tile_lines;
    return std::uintmax_t(across * down * tile_samples * tile_lines * bands * pixel_bytes);
  }
  throw InputError(core.Where() + ": keyword Format = '" + format +
                   "' (expected BandSequential or Tile)");
}

double DecodeField(const unsigned char* bytes, const std::string& type, bool swap) {
  auto load = [&](auto value) {
    unsigned char buffer[sizeof(value)];
    std::memcpy(buffer, bytes, sizeof(value));
    if (swap) std::reverse(buffer, buffer + sizeof(value));
    std::memcpy(&value, buffer, sizeof(value));
    return static_cast<double>(value);
  };
  if (type == "Double") return load(double{});
  if (type == "Real") return load(float{});
  return load(std::int32_t{});  // Integer
}

int FieldBytes(const PvlNode& field) {
  const std::string type = field.String("Type");
  if (type == "Double") return 8;
  if (type == "Real" || type == "Integer") return 4;
  if (type == "Text") return 1;
  throw InputError(field.Where() + ": keyword Type = '" + type +
                   "' (expected Double, Real, Integer or Text)");
}

IsisTable ReadTable(std::ifstream& in,
                    std::uintmax_t file_size,
                    const PvlNode& table_label,
                    const std::string& path) {
  IsisTable table;
  table.name = table_label.String("Name");
  table.label = table_label;
  const long long start_byte = PositiveInteger(table_label, "StartByte");
  const long long bytes = table_label.Integer("Bytes");
  const long long records = table_label.Integer("Records");
  const std::string order = table_label.OptionalString("ByteOrder").value_or("Lsb");
  if (order != "Lsb" && order != "Msb")
    throw InputError(table_label.Where() + ": keyword ByteOrder = '" + order +
                     "' (expected Lsb or Msb)");
  const bool swap = (order == "Lsb") != (std::endian::native == std::endian::little);

  struct Field {
    std::string name, type;
    int bytes, size;
  };
  // Sizes are checked with overflow-safe arithmetic before anything is allocated: a hostile
  // label must not make Records × record size wrap to the declared Bytes.
  constexpr long long kMaxFieldElements = 1 << 16;  // ISIS fields hold a few values (Size 1–64)
  std::vector<Field> fields;
  long long record_bytes = 0;
  for (const PvlNode* field : table_label.Children("Field")) {
    const long long size = PositiveInteger(*field, "Size");
    if (size > kMaxFieldElements) {
      throw InputError(field->Where() + ": keyword Size = " + std::to_string(size) +
                       " is above the " + std::to_string(kMaxFieldElements) +
                       " elements a table field may hold");
    }
    Field f{
        field->String("Name"), field->String("Type"), FieldBytes(*field), static_cast<int>(size)};
    record_bytes += static_cast<long long>(f.bytes) * f.size;  // ≤ 2¹⁶ · 8 per field
    fields.push_back(f);
  }
  if (fields.empty()) throw InputError(table_label.Where() + ": table has no Field groups");
  long long product = 0;
  if (records < 0 || bytes < 0 || __builtin_mul_overflow(record_bytes, records, &product) ||
      product != bytes) {
    throw InputError(table_label.Where() + ": Bytes = " + std::to_string(bytes) +
                     " but Records × record size = " + std::to_string(records) + " × " +
                     std::to_string(record_bytes));
  }
  if (std::uintmax_t(start_byte - 1 + bytes) > file_size) {
    throw InputError(path + ": table " + table.name + " (StartByte " + std::to_string(start_byte) +
                     ", " + std::to_string(bytes) + " bytes) runs past the end of the file (" +
                     std::to_string(file_size) + " bytes): truncated cube");
  }
  for (const Field& f : fields) {
    if (f.type == "Text") continue;
    for (int k = 0; k < f.size; ++k)
      table.fields.push_back(f.size == 1 ? f.name : f.name + "[" + std::to_string(k) + "]");
  }
  std::vector<unsigned char> data(static_cast<std::size_t>(bytes));
  in.seekg(start_byte - 1);
  in.read(reinterpret_cast<char*>(data.data()), bytes);
  if (!in) throw InputError(path + ": cannot read table " + table.name);
  const unsigned char* cursor = data.data();
  for (long long r = 0; r < records; ++r) {
    std::vector<double> record;
    for (const Field& f : fields) {
      for (int k = 0; k < f.size; ++k) {
        if (f.type != "Text") record.push_back(DecodeField(cursor, f.type, swap));
        cursor += f.bytes;
      }
    }
    table.records.push_back(std::move(record));
  }
  return table;
}

}  // namespace

std::size_t IsisTable::Column(const std::string& field) const {
  const auto it = std::find(fields.begin(), fields.end(), field);
  if (it == fields.end())
    throw InputError(label.Where() + ": table " + name + " has no field " + field);
  return static_cast<std::size_t>(it - fields.begin());
}

std::map<std::string, IsisTable> ReadIsisTables(const std::string& path, const PvlNode& label) {
  std::map<std::string, IsisTable> tables;
  const std::uintmax_t file_size = FileSize(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  for (const PvlNode* table_label : label.Children("Table")) {
    if (table_label->kind != "Object") continue;
    IsisTable table = ReadTable(in, file_size, *table_label, path);
    tables.emplace(table.name, std::move(table));
  }
  return tables;
}

IsisCube ReadIsisCube(const std::string& path) {
  IsisCube cube;
  cube.path = path;
  cube.label = ReadPvlFile(path, 1 << 20);
  const PvlNode& isis_cube = cube.label.Child("IsisCube");
  const PvlNode& core = isis_cube.Child("Core");
  const PvlNode& pixels = core.Child("Pixels");
  const int pixel_bytes = PixelBytes(pixels);
  const std::string type = pixels.String("Type");
  const double base = pixels.OptionalNumber("Base").value_or(0.0);
  const double multiplier = pixels.OptionalNumber("Multiplier").value_or(1.0);
  const long long start_byte = PositiveInteger(core, "StartByte");
  const std::uintmax_t core_bytes = CoreBytes(core, pixel_bytes);
  const std::uintmax_t file_size = FileSize(path);
  if (std::uintmax_t(start_byte - 1) + core_bytes > file_size) {
    throw InputError(path + ": the label needs " + std::to_string(core_bytes) +
                     " bytes of pixels from StartByte " + std::to_string(start_byte) +
                     " but the file has " + std::to_string(file_size) + " bytes: truncated cube");
  }
  cube.tables = ReadIsisTables(path, cube.label);

  const GdalBand band = ReadGdalBand(path, "ISIS3", 1);
  cube.band.create(band.values.rows, band.values.cols, CV_32FC1);
  for (int r = 0; r < band.values.rows; ++r) {
    const double* in = band.values.ptr<double>(r);
    float* out = cube.band.ptr<float>(r);
    for (int c = 0; c < band.values.cols; ++c) {
      // GDAL may already have unscaled the stored value; read raw numbers as the label says.
      const double stored = in[c];
      out[c] = IsSpecialPixel(stored, type) ? std::numeric_limits<float>::quiet_NaN()
                                            : static_cast<float>(base + multiplier * stored);
    }
  }
  return cube;
}

}  // namespace celestim
