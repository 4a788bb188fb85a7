// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The Stellarium star files as celestim reads them, against SIMBAD's ICRS J2000 positions and
// Hipparcos' parallaxes and proper motions of bright stars, and the sky index against a search of
// every star.

#include "core/star_catalog.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;

const StarCatalog& Catalog7() {
  static const std::shared_ptr<const StarCatalog> catalog = StarCatalog::Shared({});
  return *catalog;
}

const CatalogStar* FindHip(const StarCatalog& catalog, std::uint32_t hip) {
  for (const CatalogStar& star : catalog.stars())
    if (star.hip == hip) return &star;
  return nullptr;
}

Eigen::Vector3d Direction(double ra_deg, double dec_deg) {
  return {std::cos(dec_deg * kDeg) * std::cos(ra_deg * kDeg),
          std::cos(dec_deg * kDeg) * std::sin(ra_deg * kDeg),
          std::sin(dec_deg * kDeg)};
}

double AngleRad(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(StarCatalog, BrightStarsSitWhereSimbadPutsThem) {
  struct Known {
    std::uint32_t hip;
    double ra_deg, dec_deg, v, parallax_mas;
  };
  // SIMBAD (ICRS, J2000) positions, Hipparcos' V (ESA 1997) and parallaxes (2007).
  const Known known[] = {{32349, 101.28715533, -16.71611586, -1.44, 379.21},  // Sirius
                         {30438, 95.98795782, -52.69566138, -0.62, 10.55},    // Canopus
                         {91262, 279.23473479, 38.78368896, 0.03, 130.23},    // Vega
                         {11767, 37.95456067, 89.26410897, 1.97, 7.54}};      // Polaris
  for (const Known& k : known) {
    const CatalogStar* star = FindHip(Catalog7(), k.hip);
    ASSERT_NE(star, nullptr) << "HIP " << k.hip;
    EXPECT_LT(AngleRad(star->direction_icrs, Direction(k.ra_deg, k.dec_deg)), 1.0 * kArcsec)
        << "HIP " << k.hip;
    EXPECT_NEAR(star->v_mag, k.v, 0.06) << "HIP " << k.hip;
    EXPECT_NEAR(star->parallax_rad / (kArcsec / 1000.0), k.parallax_mas, 0.6) << "HIP " << k.hip;
  }
}

TEST(StarCatalog, ProperMotionsAreHipparcos) {
  // Arcturus: μα* = −1093.39, μδ = −2000.06 mas/yr (hip_pm.dat, as Hipparcos 2007).
  const CatalogStar* arcturus = FindHip(Catalog7(), 69673);
  ASSERT_NE(arcturus, nullptr);
  const Eigen::Vector3d& d = arcturus->direction_icrs;
  const double ra = std::atan2(d.y(), d.x()), dec = std::asin(d.z());
  const Eigen::Vector3d east(-std::sin(ra), std::cos(ra), 0);
  const Eigen::Vector3d north(
      -std::sin(dec) * std::cos(ra), -std::sin(dec) * std::sin(ra), std::cos(dec));
  const double mas = kArcsec / 1000.0;
  EXPECT_NEAR(arcturus->proper_motion_rad_yr.dot(east) / mas, -1093.39, 0.01);
  EXPECT_NEAR(arcturus->proper_motion_rad_yr.dot(north) / mas, -2000.06, 0.01);
  EXPECT_NEAR(arcturus->proper_motion_rad_yr.dot(d), 0.0, 1e-15);
}

TEST(StarCatalog, MagnitudeLimitsAndTheCataloguesReach) {
  const StarCatalog& seven = Catalog7();
  // stars_3 covers V 9-10.5 (defaultStarsConfig.json).
  EXPECT_DOUBLE_EQ(seven.faintest_magnitude(), 10.5);
  // Stars to V 7 over the sky: Hipparcos' about 16 000.
  EXPECT_GT(seven.stars().size(), 14000u);
  EXPECT_LT(seven.stars().size(), 18000u);
  for (const CatalogStar& star : seven.stars()) ASSERT_LE(star.v_mag, 7.0 + 1e-6);
  const StarCatalog four = StarCatalog::Read({StarCatalogOptions{}.directory, 4.0});
  EXPECT_LT(four.stars().size(), seven.stars().size() / 5);
  // Read times are measured in bench/ (BM_StarCatalogRead), not here: a loaded machine would
  // fail a bound on them.
  EXPECT_GT(seven.read_seconds(), 0.0);
  // Beyond 10.5 the files hold only stragglers: a limit of 12 adds under 2 %.
  const auto faint = StarCatalog::Shared({StarCatalogOptions{}.directory, 12.0});
  const auto complete = StarCatalog::Shared({StarCatalogOptions{}.directory, 10.5});
  EXPECT_LT(faint->stars().size(), 1.02 * complete->stars().size());
  EXPECT_GT(complete->stars().size(), 580000u);
}

TEST(StarCatalog, TheSkyIndexFindsEveryStarOfACone) {
  const StarCatalog& catalog = Catalog7();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<Eigen::Vector3d> centres = {Eigen::Vector3d::UnitZ(),
                                          -Eigen::Vector3d::UnitZ(),
                                          Eigen::Vector3d::UnitX(),
                                          Direction(359.9, 0.0),
                                          Direction(0.1, 88.5)};
  for (int i = 0; i < 40; ++i)
    centres.push_back(
        Eigen::Vector3d(uniform(random), uniform(random), uniform(random)).normalized());
  for (const double radius_deg : {0.5, 3.0, 12.0, 60.0}) {
    for (const Eigen::Vector3d& centre : centres) {
      std::vector<std::uint32_t> found;
      catalog.StarsNear(centre, radius_deg * kDeg, found);
      std::vector<bool> listed(catalog.stars().size(), false);
      for (const std::uint32_t i : found) listed[i] = true;
      for (std::size_t i = 0; i < catalog.stars().size(); ++i) {
        if (AngleRad(catalog.stars()[i].direction_icrs, centre) <= radius_deg * kDeg) {
          ASSERT_TRUE(listed[i]) << "star " << i << " within " << radius_deg << "° missed";
        }
      }
    }
  }
}

TEST(StarCatalog, MissingOrDamagedFilesAreClearErrors) {
  try {
    StarCatalog::Read({"/nonexistent/stars", 7.0});
    FAIL() << "no error";
  } catch (const MissingFileError& e) {
    EXPECT_NE(std::string(e.what()).find("stellarium-data"), std::string::npos) << e.what();
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "celestim_damaged_stars";
  std::filesystem::create_directories(dir);
  const std::filesystem::path source(StarCatalogOptions{}.directory);
  std::filesystem::copy_file(
      source / "hip_pm.dat", dir / "hip_pm.dat", std::filesystem::copy_options::overwrite_existing);
  {
    std::ifstream in(source / "stars_0_0v0_8.cat", std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    data.resize(data.size() - 5);
    std::ofstream(dir / "stars_0_0v0_8.cat", std::ios::binary) << data;
  }
  try {
    StarCatalog::Read({dir.string(), 7.0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace celestim
