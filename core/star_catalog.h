// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A star catalogue read from Stellarium's star files (Debian package stellarium-data,
// /usr/share/stellarium/stars/default: Hipparcos and Tycho-2, 603 418 stars to V ≈ 10.5;
// GPL-2+ data, read where it is installed and never copied). docs/stars.md describes the format.
//
// Positions are ICRS directions at epoch J2000.0. Proper motions come from the catalogue's
// hip_pm.dat for Hipparcos stars; the star files' own proper motions are not used (they disagree
// with Hipparcos by a factor of about 12), so stars without a Hipparcos number keep their J2000
// position. Parallaxes are Hipparcos'. An index over declination and right-ascension cells answers
// "which stars lie within this cone" without visiting the whole sky.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace celestim {

struct CatalogStar {
  Eigen::Vector3d direction_icrs;        // unit vector, epoch J2000.0
  Eigen::Vector3d proper_motion_rad_yr;  // d(direction)/dt, tangent; zero when unknown
  double parallax_rad = 0;               // 0 when unknown
  float v_mag = 0;
  float b_v = 0;
  std::uint32_t hip = 0;    // Hipparcos number; 0 for Tycho-2 stars
  char component = 0;       // of a multiple Hipparcos star: 'A', 'B', ... (0: none)
  std::uint32_t index = 0;  // position among the catalogue's stars read
};

struct StarCatalogOptions {
  std::string directory = "/usr/share/stellarium/stars/default";
  double magnitude_limit = 7.0;
};

class StarCatalog {
 public:
  // Reads the star files of `options.directory` down to the magnitude limit. Throws
  // MissingFileError when the directory has no star file (naming the Debian package) and
  // InputError for a damaged file.
  static StarCatalog Read(const StarCatalogOptions& options);
  // The catalogue for these options, read once per process and shared (thread-safe).
  static std::shared_ptr<const StarCatalog> Shared(const StarCatalogOptions& options);

  const std::vector<CatalogStar>& stars() const { return stars_; }
  // The magnitude the star files are complete to (defaultStarsConfig.json's magRange of the
  // files present: 10.5 for stellarium-data); a few fainter stars exist, but a fainter limit
  // misses most stars between.
  double faintest_magnitude() const { return faintest_magnitude_; }
  double magnitude_limit() const { return magnitude_limit_; }
  std::size_t num_without_proper_motion() const { return num_without_proper_motion_; }
  double read_seconds() const { return read_seconds_; }
  std::size_t memory_bytes() const;

  // Indices into stars() of every star whose J2000 direction lies within `radius_rad` of the unit
  // vector `centre_icrs` (plus possibly a few beyond it), appended to `out`.
  void StarsNear(const Eigen::Vector3d& centre_icrs,
                 double radius_rad,
                 std::vector<std::uint32_t>& out) const;

 private:
  void BuildIndex();
  std::vector<CatalogStar> stars_;
  double faintest_magnitude_ = -100;
  double magnitude_limit_ = 0;
  std::size_t num_without_proper_motion_ = 0;
  double read_seconds_ = 0;
  // Cells of kCellDeg in declination (rows) × right ascension: cell_start_[c] .. [c + 1] in
  // cell_stars_.
  static constexpr int kCellDeg = 2;
  static constexpr int kRows = 180 / kCellDeg, kCols = 360 / kCellDeg;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_stars_;
};

}  // namespace celestim
