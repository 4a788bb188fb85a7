// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The star background against independent truths: rendered centroids against the catalogue's
// J2000 directions projected here through a distorted camera (0.01 px); proper motion, parallax
// and aberration of three stars against the textbook first-order formulas (0.1″); electrons of
// a rendered star against aperture × exposure × in-band photon flux; occlusion by a body; and
// the extreme fields (none, the Sun in view, a magnitude limit beyond the catalogue).

#include "render/stars.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "core/procedural_body.h"
#include "render/exposure.h"
#include "render/psf.h"
#include "render/radiometry.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;

Eigen::Vector3d Direction(double ra_deg, double dec_deg) {
  return {std::cos(dec_deg * kDeg) * std::cos(ra_deg * kDeg),
          std::cos(dec_deg * kDeg) * std::sin(ra_deg * kDeg),
          std::sin(dec_deg * kDeg)};
}

// A camera looking along `boresight` (ICRS), +Y of the image towards the south.
Eigen::Quaterniond LookAt(const Eigen::Vector3d& boresight) {
  const Eigen::Vector3d z = boresight.normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();  // east
  const Eigen::Vector3d y = z.cross(x);                                      // south
  Eigen::Matrix3d inertial_from_camera;
  inertial_from_camera << x, y, z;
  return Eigen::Quaterniond(inertial_from_camera);
}

SceneDesc StarScene(int size, double fov_deg, double limit, BrownConrady distortion = {}) {
  SceneDesc scene;
  const double f = 0.5 * size / std::tan(0.5 * fov_deg * kDeg);
  scene.camera = CameraModel(size, size, f, f, 0.5 * size, 0.5 * size, distortion);
  scene.stars = StarsDesc{};
  scene.stars->magnitude_limit = limit;
  scene.image.radiance_full_scale_W_m2_sr = 1.0;
  scene.outputs.labels = {"l1"};
  return scene;
}

// A 10 m sphere `range_m` along the boresight (behind the camera by default: out of the way).
GeometrySample Sample(const Eigen::Vector3d& boresight, double range_m = -1e9) {
  GeometrySample sample;
  sample.camera.orientation = LookAt(boresight);
  Pose body;
  body.position_m = boresight.normalized() * range_m;
  sample.bodies.push_back(body);
  sample.sun.direction = -boresight.normalized();  // behind the camera
  return sample;
}

Renderer& SphereRenderer() {
  static Renderer* renderer = [] {
    auto* r = new Renderer(2);
    r->AddBody(
        std::make_shared<const TriangleMesh>(MakeGeodesicSphere(40, 10.0)), ReflectanceDesc{}, 1);
    return r;
  }();
  return *renderer;
}

// Irradiance-weighted centroid of the (2h+1)² window around `near` (radiance × pixel solid
// angle: the deposited light itself).
Eigen::Vector2d Centroid(const cv::Mat& radiance,
                         const CameraModel& camera,
                         const Eigen::Vector2d& near,
                         int h,
                         double* total = nullptr) {
  double sum = 0, mx = 0, my = 0;
  const int c0 = static_cast<int>(std::floor(near.x())),
            r0 = static_cast<int>(std::floor(near.y()));
  for (int r = r0 - h; r <= r0 + h; ++r) {
    for (int c = c0 - h; c <= c0 + h; ++c) {
      if (r < 0 || c < 0 || r >= radiance.rows || c >= radiance.cols) continue;
      const double e = radiance.at<float>(r, c) * PixelSolidAngle(camera, {c + 0.5, r + 0.5});
      sum += e;
      mx += e * (c + 0.5);
      my += e * (r + 0.5);
    }
  }
  if (total) *total = sum;
  return {mx / sum, my / sum};
}

// Stars of the catalogue projected here, kept when no other star lies within 16 px (a centroid
// window of ±5 px then holds no other star's light).
std::vector<Eigen::Vector2d> IsolatedStarPixels(const SceneDesc& scene,
                                                const GeometrySample& sample,
                                                int margin) {
  const auto catalog =
      StarCatalog::Shared({scene.stars->catalog_directory, scene.stars->magnitude_limit});
  const Eigen::Matrix3d camera_from_icrs = sample.camera.orientation.toRotationMatrix().transpose();
  std::vector<Eigen::Vector2d> all;
  for (const CatalogStar& star : catalog->stars()) {
    const Eigen::Vector3d x = camera_from_icrs * star.direction_icrs;
    if (x.z() <= 0) continue;
    const auto p = scene.camera.Project(x);
    if (p && p->x() > -20 && p->y() > -20 && p->x() < scene.camera.width() + 20 &&
        p->y() < scene.camera.height() + 20)
      all.push_back(*p);
  }
  std::vector<Eigen::Vector2d> isolated;
  for (const Eigen::Vector2d& p : all) {
    if (p.x() < margin || p.y() < margin || p.x() > scene.camera.width() - margin ||
        p.y() > scene.camera.height() - margin)
      continue;
    int neighbours = 0;
    for (const Eigen::Vector2d& q : all) neighbours += (q - p).norm() < 16.0;
    if (neighbours == 1) isolated.push_back(p);
  }
  return isolated;
}

TEST(Stars, CentroidsMatchTheCatalogueProjectedThroughADistortedCamera) {
  BrownConrady lens;
  lens.k1 = -0.12;
  lens.k2 = 0.03;
  lens.p1 = 2e-4;
  lens.p2 = -1e-4;
  for (const bool with_psf : {false, true}) {
    SceneDesc scene = StarScene(512, 20.0, 6.5, lens);
    if (with_psf) scene.optics = GaussianOptics(0.9);
    const GeometrySample sample = Sample(Direction(84.0, -2.0));  // Orion
    const RenderedFrame frame = SphereRenderer().Render(scene, sample);
    const auto stars = IsolatedStarPixels(scene, sample, 10);
    ASSERT_GE(stars.size(), 15u) << "with_psf " << with_psf;
    double worst = 0;
    for (const Eigen::Vector2d& p : stars) {
      const Eigen::Vector2d c = Centroid(frame.radiance, scene.camera, p, with_psf ? 5 : 4);
      worst = std::max(worst, (c - p).norm());
    }
    EXPECT_LT(worst, 0.01) << "with_psf " << with_psf << ", " << stars.size() << " stars";
    EXPECT_GT(frame.l1["stars"]["visible"].get<int>(), static_cast<int>(stars.size()));
    EXPECT_DOUBLE_EQ(frame.l1["stars"]["catalog"]["complete_to_v"].get<double>(), 10.5);
    EXPECT_GT(frame.l1["stars"]["catalog"]["stars"].get<int>(), 5000);  // 9414 to V 6.5
  }
}

// Proper motion: α = α0 + μα* t / cos δ, δ = δ0 + μδ t (first order).
TEST(Stars, ProperMotionMatchesTheFirstOrderFormula) {
  const auto catalog = StarCatalog::Shared({});
  const double years = 26.98;
  for (const std::uint32_t hip : {69673u, 32349u, 104214u}) {  // Arcturus, Sirius, 61 Cyg A
    const CatalogStar* star = nullptr;
    for (const CatalogStar& s : catalog->stars())
      if (s.hip == hip) star = &s;
    ASSERT_NE(star, nullptr) << hip;
    CatalogStar no_parallax = *star;
    no_parallax.parallax_rad = 0;
    const Eigen::Vector3d& d = star->direction_icrs;
    const double ra = std::atan2(d.y(), d.x()), dec = std::asin(d.z());
    const Eigen::Vector3d east(-std::sin(ra), std::cos(ra), 0);
    const Eigen::Vector3d north(
        -std::sin(dec) * std::cos(ra), -std::sin(dec) * std::sin(ra), std::cos(dec));
    const double pm_ra = star->proper_motion_rad_yr.dot(east),
                 pm_dec = star->proper_motion_rad_yr.dot(north);
    const double ra_t = ra + pm_ra * years / std::cos(dec), dec_t = dec + pm_dec * years;
    const Eigen::Vector3d expected(
        std::cos(dec_t) * std::cos(ra_t), std::cos(dec_t) * std::sin(ra_t), std::sin(dec_t));
    const Eigen::Vector3d got = ApparentDirection(no_parallax, years, ObserverState{}, false);
    EXPECT_LT(std::atan2(got.cross(expected).norm(), got.dot(expected)), 0.1 * kArcsec) << hip;
    EXPECT_GT(std::acos(std::min(1.0, got.dot(d))), 10 * kArcsec) << hip;  // it did move
  }
}

// Aberration: the star moves towards the apex by β sin θ − β²/4 sin 2θ.
TEST(Stars, AberrationMatchesTheTextbookFormula) {
  ObserverState observer;
  observer.velocity_m_s = Eigen::Vector3d(-5e3, 29.4e3, 12.8e3);  // about the Earth's
  const double beta = observer.velocity_m_s.norm() / kSpeedOfLight_m_s;
  const Eigen::Vector3d apex = observer.velocity_m_s.normalized();
  for (const Eigen::Vector3d& d :
       {Direction(101.3, -16.7), Direction(279.2, 38.8), Direction(5.0, 80.0)}) {
    CatalogStar star;
    star.direction_icrs = d;
    star.proper_motion_rad_yr.setZero();
    const Eigen::Vector3d got = ApparentDirection(star, 0, observer, true);
    const double theta = std::acos(d.dot(apex));
    const double expected_shift = beta * std::sin(theta) - 0.25 * beta * beta * std::sin(2 * theta);
    const double shift = std::acos(std::min(1.0, got.dot(d)));
    EXPECT_NEAR(shift, expected_shift, 0.1 * kArcsec);
    EXPECT_GT(shift, 5 * kArcsec);
    // Towards the apex: the angle to it shrinks by the shift.
    EXPECT_NEAR(theta - std::acos(got.dot(apex)), shift, 0.01 * kArcsec);
    EXPECT_NEAR((ApparentDirection(star, 0, observer, false) - d).norm(), 0.0, 1e-15);
  }
}

// Parallax: an observer 1 au from the barycentre sees α Cen displaced by ϖ sin θ away from it.
TEST(Stars, ParallaxMatchesTheAnnualParallax) {
  const auto catalog = StarCatalog::Shared({});
  const CatalogStar* alpha_cen = nullptr;
  for (const CatalogStar& s : catalog->stars())
    if (s.hip == 71683) alpha_cen = &s;
  ASSERT_NE(alpha_cen, nullptr);
  ObserverState observer;
  observer.position_m = Eigen::Vector3d(kAstronomicalUnit_m, 0, 0);
  const Eigen::Vector3d got = ApparentDirection(*alpha_cen, 0, observer, false);
  const double theta = std::acos(alpha_cen->direction_icrs.x());
  EXPECT_NEAR(std::acos(std::min(1.0, got.dot(alpha_cen->direction_icrs))),
              alpha_cen->parallax_rad * std::sin(theta),
              0.1 * kArcsec);
  EXPECT_NEAR(alpha_cen->parallax_rad / kArcsec, 0.742, 0.01);
}

TEST(Stars, ElectronsOfARenderedStarMatchApertureTimesInBandFlux) {
  SceneDesc scene = StarScene(256, 20.0, 5.0);
  SensorDesc sensor;
  sensor.aperture_diameter_m = 0.025;
  sensor.exposure_s = 0.2;
  sensor.transmission = 0.9;
  sensor.quantum_efficiency = 0.7;
  sensor.band = BandDesc{};
  sensor.band->min_nm = 400;
  sensor.band->max_nm = 700;
  sensor.band_radiometry = std::make_shared<const BandRadiometry>(
      ComputeBandRadiometry(*sensor.band, ReadSolarSpectrum(kDefaultSolarSpectrumFile), 0.7));
  scene.sensor = sensor;
  const GeometrySample sample = Sample(Direction(84.0, -2.0));
  const RenderedFrame frame = SphereRenderer().Render(scene, sample);
  const cv::Mat electrons = ElectronsFromRadiance(frame.radiance, scene.camera, sensor);
  int checked = 0;
  const nlohmann::json& listed = frame.l1["stars"]["stars"];
  for (std::size_t i = 0; i < listed.size(); ++i) {
    const nlohmann::json& entry = listed[i];
    const Eigen::Vector2d p(entry["pixel"][0].get<double>(), entry["pixel"][1].get<double>());
    if (p.x() < 8 || p.y() < 8 || p.x() > 248 || p.y() > 248) continue;
    double sum = 0;
    for (int r = static_cast<int>(p.y()) - 4; r <= static_cast<int>(p.y()) + 4; ++r)
      for (int c = static_cast<int>(p.x()) - 4; c <= static_cast<int>(p.x()) + 4; ++c)
        sum += electrons.at<float>(r, c);
    // Independent: photons of the star's spectrum in the band × aperture × exposure × optics.
    const double v = entry["v_mag"], b_v = entry["b_v"];
    const double x = (p.x() - 128) / scene.camera.fx(), y = (p.y() - 128) / scene.camera.fy();
    const double cos_theta = 1 / std::sqrt(1 + x * x + y * y);
    double photons = 0;
    for (double nm = 400.05; nm < 700; nm += 0.1) {
      photons += StarSpectralFlux_W_m2_nm(nm, v, b_v) * 0.1 * 0.7 * nm * 1e-9 /
                 (kPlanck_J_s * kSpeedOfLight_m_s);
    }
    const double expected =
        photons * std::numbers::pi * 0.25 * 0.025 * 0.025 * 0.2 * 0.9 * cos_theta;
    EXPECT_NEAR(entry["electrons"].get<double>(), expected, 0.005 * expected) << entry["id"];
    // The image's electrons around a star alone in its window (every star rendered is listed).
    bool alone = true;
    for (std::size_t j = 0; j < listed.size(); ++j) {
      const Eigen::Vector2d q(listed[j]["pixel"][0].get<double>(),
                              listed[j]["pixel"][1].get<double>());
      alone &= j == i || (q - p).lpNorm<Eigen::Infinity>() > 9.0;
    }
    if (alone && entry["occluded"] == false) {
      EXPECT_NEAR(sum, expected, 0.005 * expected) << entry["id"];
      ++checked;
    }
  }
  EXPECT_GE(checked, 3);
}

TEST(Stars, ABodyHidesTheStarsBehindItAndOnlyThose) {
  SceneDesc scene = StarScene(256, 20.0, 7.0);
  const GeometrySample sample = Sample(Direction(84.0, -2.0), 100.0);  // 5.7° radius
  const RenderedFrame with_stars = SphereRenderer().Render(scene, sample);
  SceneDesc no_stars = scene;
  no_stars.stars.reset();
  const RenderedFrame without = SphereRenderer().Render(no_stars, sample);
  int hidden = 0, shown = 0;
  const double disk_radius_px = scene.camera.fx() * std::tan(std::asin(10.0 / 100.0));
  for (const auto& entry : with_stars.l1["stars"]["stars"]) {
    const Eigen::Vector2d p(entry["pixel"][0].get<double>(), entry["pixel"][1].get<double>());
    const double r = (p - Eigen::Vector2d(128, 128)).norm();
    if (r < disk_radius_px - 1) {
      EXPECT_TRUE(entry["occluded"].get<bool>()) << entry["id"];
    }
    if (r > disk_radius_px + 1) {
      EXPECT_FALSE(entry["occluded"].get<bool>()) << entry["id"];
    }
    hidden += entry["occluded"].get<bool>();
    shown += !entry["occluded"].get<bool>();
  }
  EXPECT_GE(hidden, 3);
  EXPECT_GE(shown, 10);
  // Inside the disk the image is the body alone.
  for (int r = 0; r < 256; ++r) {
    for (int c = 0; c < 256; ++c) {
      if (std::hypot(c + 0.5 - 128, r + 0.5 - 128) < disk_radius_px - 4) {
        ASSERT_EQ(with_stars.radiance.at<float>(r, c), without.radiance.at<float>(r, c))
            << r << "," << c;
      }
    }
  }
}

// A camera turning about its y axis during the exposure streaks each star along x by
// L = f · ω · T (on the axis): the light's x variance grows by L²/12 and its centroid stays at the
// mid-exposure position.
TEST(Stars, ExposureStreaksStarsByTheAngularRateTimesTheExposure) {
  SceneDesc scene = StarScene(256, 20.0, 6.5);
  const GeometrySample still = Sample(Direction(84.0, -2.0));
  const double streak_px = 6.0, duration_s = 0.05;
  GeometrySample turning = still;
  turning.camera.angular_velocity_rad_s =
      turning.camera.orientation *
      Eigen::Vector3d(0, streak_px / (scene.camera.fx() * duration_s), 0);
  const RenderedFrame sharp = SphereRenderer().Render(scene, still);
  ExposureDesc exposure;
  exposure.duration_s = duration_s;
  scene.exposure = exposure;
  const RenderedFrame streaked = SphereRenderer().Render(scene, turning);
  const auto moments = [&](const cv::Mat& radiance, const Eigen::Vector2d& p) {
    double sum = 0, mx = 0, mxx = 0;
    for (int r = static_cast<int>(p.y()) - 4; r <= static_cast<int>(p.y()) + 4; ++r) {
      for (int c = static_cast<int>(p.x()) - 9; c <= static_cast<int>(p.x()) + 9; ++c) {
        const double e =
            radiance.at<float>(r, c) * PixelSolidAngle(scene.camera, {c + 0.5, r + 0.5});
        sum += e;
        mx += e * (c + 0.5);
        mxx += e * (c + 0.5) * (c + 0.5);
      }
    }
    return std::pair<double, double>(mx / sum, mxx / sum - (mx / sum) * (mx / sum));
  };
  int checked = 0;
  for (const Eigen::Vector2d& p : IsolatedStarPixels(scene, still, 14)) {
    if (std::abs(p.y() - 128) > 60) continue;
    const auto [x_sharp, var_sharp] = moments(sharp.radiance, p);
    const auto [x_streak, var_streak] = moments(streaked.radiance, p);
    // u = cx + f tan(θ + ω t): the speed at column u is f ω (1 + ((u − cx) / f)²).
    const double x_f = (p.x() - 128) / scene.camera.fx();
    EXPECT_NEAR(std::sqrt(12.0 * (var_streak - var_sharp)), streak_px * (1 + x_f * x_f), 0.1);
    EXPECT_NEAR(x_streak, x_sharp, 0.02);
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

bool AllFinite(const cv::Mat& m) { return cv::checkRange(m); }

TEST(Stars, ExtremeFieldsGiveNoNaNAndSayWhatIsMissing) {
  {  // A field with no star: 0.05° wide, magnitude limit 2.
    const SceneDesc scene = StarScene(64, 0.05, 2.0);
    const RenderedFrame frame = SphereRenderer().Render(scene, Sample(Direction(10.0, 40.0)));
    EXPECT_EQ(frame.l1["stars"]["in_field"], 0);
    EXPECT_EQ(cv::countNonZero(frame.radiance), 0);
  }
  {  // Beyond the catalogue: V 12 asked, 10.5 available.
    const SceneDesc scene = StarScene(128, 2.0, 12.0);
    const RenderedFrame frame = SphereRenderer().Render(scene, Sample(Direction(84.0, -2.0)));
    EXPECT_TRUE(AllFinite(frame.radiance));
    ASSERT_EQ(frame.l1["stars"]["warnings"].size(), 1u);
    EXPECT_NE(frame.l1["stars"]["warnings"][0].get<std::string>().find("10.5"), std::string::npos);
    EXPECT_GT(frame.l1["stars"]["in_field"].get<int>(), 5);
  }
  {  // The Sun in the field.
    const SceneDesc scene = StarScene(128, 20.0, 6.0);
    GeometrySample sample = Sample(Direction(84.0, -2.0));
    sample.sun.direction = Direction(86.0, -1.0);
    const RenderedFrame frame = SphereRenderer().Render(scene, sample);
    EXPECT_TRUE(frame.l1["stars"]["sun_in_field"].get<bool>());
    EXPECT_TRUE(AllFinite(frame.radiance));
  }
  {  // Grazing the pole, a field centred on it.
    const SceneDesc scene = StarScene(128, 30.0, 6.0);
    const RenderedFrame frame = SphereRenderer().Render(scene, Sample(Direction(0.0, 89.999)));
    EXPECT_TRUE(AllFinite(frame.radiance));
    EXPECT_GT(frame.l1["stars"]["in_field"].get<int>(), 10);
  }
}

}  // namespace
}  // namespace celestim
