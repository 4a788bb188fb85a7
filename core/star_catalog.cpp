// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/star_catalog.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kMasToRad = std::numbers::pi / (180.0 * 3600.0 * 1000.0);
constexpr std::uint32_t kMagic = 0x835f040a;

// Stellarium's geodesic grid: an icosahedron whose 20 faces are split into four, `level` times;
// a file of level L holds its stars zone by zone in this order.
struct Zone {
  Eigen::Vector3d centre, axis0, axis1;
};

void Subdivide(int level,
               int target,
               const Eigen::Vector3d& c0,
               const Eigen::Vector3d& c1,
               const Eigen::Vector3d& c2,
               std::vector<std::array<Eigen::Vector3d, 3>>& out) {
  if (level == target) {
    out.push_back({c0, c1, c2});
    return;
  }
  const Eigen::Vector3d e0 = (c1 + c2).normalized(), e1 = (c2 + c0).normalized(),
                        e2 = (c0 + c1).normalized();
  Subdivide(level + 1, target, c0, e2, e1, out);
  Subdivide(level + 1, target, e2, c1, e0, out);
  Subdivide(level + 1, target, e1, e0, c2, out);
  Subdivide(level + 1, target, e0, e1, e2, out);
}

// The zones of `level` and the scale of a file's integer positions (the largest tangent-plane
// offset of any zone corner, over max_position).
std::vector<Zone> Zones(int level, double max_position, double& position_scale) {
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  const double b = 1.0 / std::sqrt(1.0 + golden * golden), a = b * golden;
  const std::array<Eigen::Vector3d, 12> corners = {Eigen::Vector3d(a, -b, 0),
                                                   Eigen::Vector3d(a, b, 0),
                                                   Eigen::Vector3d(-a, b, 0),
                                                   Eigen::Vector3d(-a, -b, 0),
                                                   Eigen::Vector3d(0, a, -b),
                                                   Eigen::Vector3d(0, a, b),
                                                   Eigen::Vector3d(0, -a, b),
                                                   Eigen::Vector3d(0, -a, -b),
                                                   Eigen::Vector3d(-b, 0, a),
                                                   Eigen::Vector3d(b, 0, a),
                                                   Eigen::Vector3d(b, 0, -a),
                                                   Eigen::Vector3d(-b, 0, -a)};
  const int faces[20][3] = {{1, 0, 10}, {0, 1, 9},  {0, 9, 6},   {9, 8, 6},   {0, 7, 10},
                            {6, 7, 0},  {7, 6, 3},  {6, 8, 3},   {11, 10, 7}, {7, 3, 11},
                            {3, 2, 11}, {2, 3, 8},  {10, 11, 4}, {2, 4, 11},  {5, 4, 2},
                            {2, 8, 5},  {4, 1, 10}, {4, 5, 1},   {5, 9, 1},   {8, 9, 5}};
  std::vector<std::array<Eigen::Vector3d, 3>> triangles;
  for (const auto& face : faces)
    Subdivide(0, level, corners[face[0]], corners[face[1]], corners[face[2]], triangles);
  std::vector<Zone> zones;
  double scale = 0;
  for (const auto& t : triangles) {
    Zone zone;
    zone.centre = (t[0] + t[1] + t[2]).normalized();
    zone.axis0 = Eigen::Vector3d::UnitZ().cross(zone.centre).normalized();
    zone.axis1 = zone.centre.cross(zone.axis0);
    for (const Eigen::Vector3d& c : t) {
      const double mu0 = (c - zone.centre).dot(zone.axis0), mu1 = (c - zone.centre).dot(zone.axis1);
      const double f = 1.0 / std::sqrt(1.0 - mu0 * mu0 - mu1 * mu1);
      scale = std::max({scale, std::abs(mu0) * f, std::abs(mu1) * f});
    }
    zones.push_back(zone);
  }
  position_scale = scale / max_position;
  return zones;
}

std::uint32_t ReadU32(const std::string& data, std::size_t offset) {
  std::uint32_t v;
  std::memcpy(&v, data.data() + offset, 4);  // the files are little-endian, as this machine
  return v;
}
std::int32_t ReadI32(const std::string& data, std::size_t offset) {
  std::int32_t v;
  std::memcpy(&v, data.data() + offset, 4);
  return v;
}

// Bits [first, first + count) of a little-endian record, sign-extended when `is_signed`.
std::int64_t Bits(const unsigned char* record, int first, int count, bool is_signed) {
  std::uint64_t value = 0;
  for (int i = 0; i < count; ++i) {
    const int bit = first + i;
    value |= static_cast<std::uint64_t>((record[bit / 8] >> (bit % 8)) & 1u) << i;
  }
  if (is_signed && (value >> (count - 1)) & 1u)
    return static_cast<std::int64_t>(value) - (std::int64_t{1} << count);
  return static_cast<std::int64_t>(value);
}

struct StarFile {
  std::filesystem::path path;
  int level = 0;
  int type = 0;  // 0: 28-byte records with Hipparcos data; 1: 10-byte Tycho-2 records
  double min_mag = 0, max_mag = 0;
};

std::vector<StarFile> FindStarFiles(const std::string& directory) {
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error)) {
    throw MissingFileError("star catalogue directory " + directory +
                           " not found (Debian package stellarium-data)");
  }
  const std::regex name(R"(stars_(\d)_([01])v\d+_\d+\.cat)");
  std::vector<StarFile> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    std::smatch match;
    const std::string file_name = entry.path().filename().string();
    if (!std::regex_match(file_name, match, name)) continue;
    StarFile file;
    file.path = entry.path();
    file.level = std::stoi(match[1]);
    file.type = std::stoi(match[2]);
    files.push_back(file);
  }
  if (files.empty()) {
    throw MissingFileError("no Stellarium star file (stars_L_Tv*.cat) in " + directory +
                           " (Debian package stellarium-data)");
  }
  std::sort(files.begin(), files.end(), [](const StarFile& x, const StarFile& y) {
    return x.level < y.level;
  });
  return files;
}

std::vector<Eigen::Vector2f> ReadHipparcosProperMotions(const std::string& directory) {
  const std::filesystem::path file = std::filesystem::path(directory) / "hip_pm.dat";
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw MissingFileError("proper motions " + file.string() +
                           " not found (Debian package stellarium-data)");
  }
  std::vector<Eigen::Vector2f> pm(130000, Eigen::Vector2f(NAN, NAN));
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    long hip = 0;
    float ra = 0, dec = 0;
    if (!(fields >> hip >> ra >> dec) || hip <= 0 || hip >= static_cast<long>(pm.size())) continue;
    pm[static_cast<std::size_t>(hip)] = {ra, dec};
  }
  return pm;
}

// The component letters of multiple Hipparcos stars: line k of stars_hip_cids (line 0 empty).
std::vector<char> ReadComponentLetters(const std::string& directory) {
  std::vector<char> letters = {0};
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    if (entry.path().filename().string().rfind("stars_hip_cids", 0) != 0) continue;
    std::ifstream in(entry.path());
    std::string line;
    std::getline(in, line);  // the empty entry 0
    while (std::getline(in, line)) letters.push_back(line.empty() ? '?' : line[0]);
  }
  return letters;
}

// The end of a star file's magnitude range in Stellarium's defaultStarsConfig.json; without the
// file (or the entry), its header's first magnitude + 1.5 (each Stellarium file spans 1.5 mag).
double CompleteToMagnitude(const std::string& directory, const StarFile& file) {
  const std::filesystem::path config = std::filesystem::path(directory) / "defaultStarsConfig.json";
  std::ifstream in(config);
  const nlohmann::json json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (json.is_object() && json.contains("catalogs") && json["catalogs"].is_array()) {
    for (const nlohmann::json& entry : json["catalogs"]) {
      if (entry.value("fileName", "") == file.path.filename().string() &&
          entry.contains("magRange") && entry["magRange"].is_array() &&
          entry["magRange"].size() == 2 && entry["magRange"][1].is_number()) {
        return entry["magRange"][1].get<double>();
      }
    }
  }
  return file.min_mag + 1.5;
}

Eigen::Vector3d ProperMotionVector(const Eigen::Vector3d& direction,
                                   const Eigen::Vector2f& pm_mas) {
  const double ra = std::atan2(direction.y(), direction.x());
  const double dec = std::asin(std::clamp(direction.z(), -1.0, 1.0));
  const Eigen::Vector3d east(-std::sin(ra), std::cos(ra), 0);
  const Eigen::Vector3d north(
      -std::sin(dec) * std::cos(ra), -std::sin(dec) * std::sin(ra), std::cos(dec));
  return (pm_mas.x() * east + pm_mas.y() * north) * kMasToRad;
}

}  // namespace

StarCatalog StarCatalog::Read(const StarCatalogOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  StarCatalog catalog;
  catalog.magnitude_limit_ = options.magnitude_limit;
  const std::vector<Eigen::Vector2f> hip_pm = ReadHipparcosProperMotions(options.directory);
  const std::vector<char> component_letters = ReadComponentLetters(options.directory);
  for (StarFile& file : FindStarFiles(options.directory)) {
    std::ifstream in(file.path, std::ios::binary);
    const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string name = file.path.string();
    if (data.size() < 32 || ReadU32(data, 0) != kMagic)
      throw InputError(name + ": not a Stellarium star file");
    if (static_cast<int>(ReadU32(data, 4)) != file.type ||
        static_cast<int>(ReadU32(data, 16)) != file.level)
      throw InputError(name + ": its header's type or level disagrees with its name");
    const double mag_min = ReadI32(data, 20), mag_range = ReadU32(data, 24),
                 mag_steps = ReadU32(data, 28);
    if (!(mag_steps > 0)) throw InputError(name + ": magnitude steps are 0");
    file.min_mag = mag_min / 1000.0;
    catalog.faintest_magnitude_ =
        std::max(catalog.faintest_magnitude_, CompleteToMagnitude(options.directory, file));
    const std::size_t record_size = file.type == 0 ? 28 : 10;
    double position_scale = 0;
    const std::vector<Zone> zones =
        Zones(file.level, file.type == 0 ? 2147483647.0 : 524287.0, position_scale);
    std::size_t offset = 32 + 4 * zones.size();
    if (data.size() < offset) throw InputError(name + ": shorter than its zone table");
    std::size_t total = 0;
    for (std::size_t z = 0; z < zones.size(); ++z) total += ReadU32(data, 32 + 4 * z);
    if (data.size() != offset + total * record_size) {
      throw InputError(name + ": " + std::to_string(data.size()) + " bytes for " +
                       std::to_string(total) + " stars (expected " +
                       std::to_string(offset + total * record_size) + "): damaged");
    }
    if (file.min_mag > options.magnitude_limit) continue;
    for (std::size_t z = 0; z < zones.size(); ++z) {
      const Zone& zone = zones[z];
      const std::uint32_t count = ReadU32(data, 32 + 4 * z);
      for (std::uint32_t k = 0; k < count; ++k, offset += record_size) {
        const auto* record = reinterpret_cast<const unsigned char*>(data.data() + offset);
        double x0, x1;
        int mag_index, colour_index;
        std::uint32_t hip = 0;
        char component = 0;
        double parallax_mas = 0;
        if (file.type == 0) {
          hip = record[0] | (record[1] << 8) | (record[2] << 16);
          if (record[3] > 0)
            component = record[3] < component_letters.size() ? component_letters[record[3]] : '?';
          x0 = ReadI32(data, offset + 4);
          x1 = ReadI32(data, offset + 8);
          colour_index = record[12];
          mag_index = record[13];
          parallax_mas = ReadI32(data, offset + 24) * 0.01;
        } else {
          x0 = static_cast<double>(Bits(record, 0, 20, true));
          x1 = static_cast<double>(Bits(record, 20, 20, true));
          colour_index = static_cast<int>(Bits(record, 68, 7, false));
          mag_index = static_cast<int>(Bits(record, 75, 5, false));
        }
        const double v = (mag_min + mag_index * mag_range / mag_steps) / 1000.0;
        if (v > options.magnitude_limit) continue;
        CatalogStar star;
        star.direction_icrs =
            (zone.centre + position_scale * (x0 * zone.axis0 + x1 * zone.axis1)).normalized();
        star.v_mag = static_cast<float>(v);
        star.b_v = static_cast<float>(colour_index * 4.0 / 127.0 - 0.5);
        star.hip = hip;
        star.component = component;
        star.parallax_rad = parallax_mas > 0 ? parallax_mas * kMasToRad : 0.0;
        star.proper_motion_rad_yr.setZero();
        if (hip > 0 && hip < hip_pm.size() && std::isfinite(hip_pm[hip].x())) {
          star.proper_motion_rad_yr = ProperMotionVector(star.direction_icrs, hip_pm[hip]);
        } else {
          ++catalog.num_without_proper_motion_;
        }
        star.index = static_cast<std::uint32_t>(catalog.stars_.size());
        catalog.stars_.push_back(star);
      }
    }
  }
  catalog.stars_.shrink_to_fit();
  catalog.BuildIndex();
  catalog.read_seconds_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return catalog;
}

std::shared_ptr<const StarCatalog> StarCatalog::Shared(const StarCatalogOptions& options) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, double>, std::shared_ptr<const StarCatalog>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& entry = cache[{options.directory, options.magnitude_limit}];
  if (!entry) entry = std::make_shared<const StarCatalog>(Read(options));
  return entry;
}

std::size_t StarCatalog::memory_bytes() const {
  return stars_.capacity() * sizeof(CatalogStar) +
         (cell_start_.capacity() + cell_stars_.capacity()) * sizeof(std::uint32_t);
}

namespace {

int RowOf(double dec_rad, int cell_deg, int rows) {
  const double deg = dec_rad * 180.0 / std::numbers::pi + 90.0;
  return std::clamp(static_cast<int>(deg / cell_deg), 0, rows - 1);
}
int ColOf(double ra_rad, int cell_deg, int cols) {
  double deg = ra_rad * 180.0 / std::numbers::pi;
  if (deg < 0) deg += 360.0;
  return std::clamp(static_cast<int>(deg / cell_deg), 0, cols - 1);
}

}  // namespace

void StarCatalog::BuildIndex() {
  std::vector<std::uint32_t> cell_of(stars_.size());
  cell_start_.assign(kRows * kCols + 1, 0);
  for (std::size_t i = 0; i < stars_.size(); ++i) {
    const Eigen::Vector3d& d = stars_[i].direction_icrs;
    const int row = RowOf(std::asin(std::clamp(d.z(), -1.0, 1.0)), kCellDeg, kRows);
    const int col = ColOf(std::atan2(d.y(), d.x()), kCellDeg, kCols);
    cell_of[i] = static_cast<std::uint32_t>(row * kCols + col);
    ++cell_start_[cell_of[i] + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_stars_.resize(stars_.size());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < stars_.size(); ++i)
    cell_stars_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

void StarCatalog::StarsNear(const Eigen::Vector3d& centre_icrs,
                            double radius_rad,
                            std::vector<std::uint32_t>& out) const {
  const double pi = std::numbers::pi;
  const double dec = std::asin(std::clamp(centre_icrs.z(), -1.0, 1.0));
  const double ra = std::atan2(centre_icrs.y(), centre_icrs.x());
  const double dec_low = dec - radius_rad, dec_high = dec + radius_rad;
  const int row_low = RowOf(std::max(dec_low, -pi / 2), kCellDeg, kRows);
  const int row_high = RowOf(std::min(dec_high, pi / 2), kCellDeg, kRows);
  // Right-ascension half-width of the cone at its widest declination; a cone over a pole, or
  // wider than a hemisphere, spans every right ascension.
  const double widest_cos =
      std::min(std::cos(std::max(std::abs(dec_low), std::abs(dec_high))), 1.0);
  const bool all_columns = dec_high >= pi / 2 || dec_low <= -pi / 2 || radius_rad >= pi / 2 ||
                           std::sin(radius_rad) >= widest_cos;
  const double half_width = all_columns ? pi : std::asin(std::sin(radius_rad) / widest_cos);
  const double cell_rad = kCellDeg * pi / 180.0;
  const int half_cols =
      all_columns ? kCols : static_cast<int>(std::ceil(half_width / cell_rad)) + 1;
  const int centre_col = ColOf(ra, kCellDeg, kCols);
  for (int row = row_low; row <= row_high; ++row) {
    const auto visit = [&](int col) {
      const int cell = row * kCols + ((col % kCols) + kCols) % kCols;
      out.insert(out.end(),
                 cell_stars_.begin() + cell_start_[cell],
                 cell_stars_.begin() + cell_start_[cell + 1]);
    };
    if (2 * half_cols + 1 >= kCols) {
      for (int col = 0; col < kCols; ++col) visit(col);
    } else {
      for (int col = centre_col - half_cols; col <= centre_col + half_cols; ++col) visit(col);
    }
  }
}

}  // namespace celestim
