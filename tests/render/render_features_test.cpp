// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Supersampling, photometric models in the renderer, multi-body shadows and instancing, the
// solar disk, diffuse bounces, point-source bodies, radiometry and extreme geometries, each
// against a closed form or an independent computation.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/errors.h"
#include "core/procedural_body.h"
#include "render/photometry.h"
#include "render/radiometry.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

ReflectanceDesc Lambert(double albedo) { return {"lambert", {{"albedo", albedo}}}; }

std::shared_ptr<const TriangleMesh> Sphere(int frequency, double radius_m = 1.0) {
  return std::make_shared<const TriangleMesh>(MakeGeodesicSphere(frequency, radius_m));
}

// A unit sphere at the origin seen from `range_m` along −Z, the Sun turned by `phase_rad`
// towards +X; `radius_px` sets the focal length.
struct SphereView {
  SceneDesc scene;
  GeometrySample sample;
};

SphereView MakeSphereView(double phase_rad, int size_px, double radius_px, double range_m = 5.0) {
  SphereView v;
  const double f_px = radius_px * std::sqrt(range_m * range_m - 1.0);
  v.scene.camera = CameraModel(size_px, size_px, f_px, f_px, size_px / 2.0, size_px / 2.0);
  v.scene.sun.irradiance_W_m2 = 1000.0;
  v.sample.camera.position_m = {0, 0, -range_m};
  v.sample.bodies.push_back(Pose{});
  v.sample.sun.direction = Eigen::Vector3d(std::sin(phase_rad), 0, -std::cos(phase_rad));
  return v;
}

// Σ L·Ω over the image: the irradiance the scene puts on the aperture, W/m².
double ApertureIrradiance(const cv::Mat& radiance, const CameraModel& camera) {
  double sum = 0;
  for (int row = 0; row < radiance.rows; ++row) {
    for (int col = 0; col < radiance.cols; ++col) {
      const float value = radiance.at<float>(row, col);
      if (value != 0) sum += value * PixelSolidAngle(camera, {col + 0.5, row + 0.5});
    }
  }
  return sum;
}

std::optional<Eigen::Vector3d> HitUnitSphere(const Eigen::Vector3d& origin,
                                             const Eigen::Vector3d& dir) {
  const double b = origin.dot(dir);
  const double discriminant = b * b - (origin.squaredNorm() - 1.0);
  if (discriminant < 0) return std::nullopt;
  return origin + (-b - std::sqrt(discriminant)) * dir;
}

// ---- Disk-integrated brightness against closed forms ----------------------------------------

// Lambert sphere: I(g) = (2A/3)(sin g + (π − g) cos g)/π. Lommel–Seeliger (r = A μ₀/(μ₀ + μ)):
// I(g) = (πA/2)(1 − sin(g/2) tan(g/2) ln cot(g/4)). Both for R = 1 and unit irradiance.
double LambertSphereIntensity(double albedo, double g) {
  return 2.0 * albedo / 3.0 * (std::sin(g) + (kPi - g) * std::cos(g)) / kPi;
}
double LommelSeeligerSphereIntensity(double albedo, double g) {
  if (g == 0) return kPi * albedo / 2.0;
  return kPi * albedo / 2.0 *
         (1.0 - std::sin(g / 2) * std::tan(g / 2) * std::log(1.0 / std::tan(g / 4)));
}

TEST(DiskIntegrated, LambertAndLommelSeeligerMatchClosedFormsAt64Spp) {
  const auto mesh = Sphere(/*frequency=*/160);
  const double albedo = 0.25;
  for (const bool lommel : {false, true}) {
    Renderer renderer;
    // For LS, A_LS with I/F = π A μ₀/(μ₀ + μ), i.e. r = A μ₀/(μ₀ + μ).
    renderer.AddBody(
        mesh,
        lommel ? ReflectanceDesc{"lommel_seeliger",
                                 {{"albedo", albedo}, {"beta", 0}, {"gamma", 0}, {"delta", 0}}}
               : Lambert(albedo),
        1);
    for (double g_deg : {0.0, 30.0, 60.0, 90.0, 120.0, 150.0}) {
      // Far enough that perspective (the near side is closer by R) stays below 1e-4.
      SphereView v = MakeSphereView(g_deg * kDeg, 160, /*radius_px=*/60.0, /*range_m=*/1e4);
      v.scene.render.samples_per_pixel = 64;
      const RenderedFrame frame = renderer.Render(v.scene, v.sample);
      const double measured = ApertureIrradiance(frame.radiance, v.scene.camera);
      const double g = g_deg * kDeg;
      const double expected =
          1000.0 *
          (lommel ? LommelSeeligerSphereIntensity(albedo, g) : LambertSphereIntensity(albedo, g)) /
          (1e4 * 1e4);
      std::printf("%s g=%5.1f deg: rendered/closed form = %.5f\n",
                  lommel ? "LS     " : "Lambert",
                  g_deg,
                  measured / expected);
      EXPECT_NEAR(measured / expected, 1.0, 0.002) << (lommel ? "LS" : "Lambert") << " g=" << g_deg;
    }
  }
}

// ---- Per-pixel I/F for every model ------------------------------------------------------------

TEST(PerPixel, EveryModelMatchesItsFormulaAwayFromLimbAndTerminator) {
  const auto mesh = Sphere(/*frequency=*/200);
  const std::vector<ReflectanceDesc> materials = {
      Lambert(0.3),
      {"lommel_seeliger",
       {{"albedo", 0.027}, {"beta", -3.395e-2}, {"gamma", 2.577e-4}, {"delta", -1.579e-6}}},
      {"minnaert",
       {{"albedo", 0.0139},
        {"beta", 3.807e-2},
        {"gamma", -3.408e-4},
        {"delta", 1.977e-6},
        {"k0", 0.53},
        {"b", 2.1e-3}}},
      {"rolo", {}},
      {"akimov",
       {{"albedo", 0.0136}, {"beta", -3.38e-2}, {"gamma", 3.025e-4}, {"delta", -1.898e-6}}},
      {"linear_akimov", {{"albedo", 0.02}, {"beta", 0.04}, {"eta", 0.34}}},
      {"lunar_lambert", {{"albedo", 0.1}}},
      {"hapke",
       {{"w", 0.39}, {"b", -0.337}, {"theta_bar_deg", 30.9}, {"bs0", 0.73}, {"hs", 0.024}}},
  };
  const double g = 50 * kDeg;
  for (const ReflectanceDesc& material : materials) {
    const auto model = CreateReflectanceModel(material);
    Renderer renderer;
    renderer.AddBody(mesh, material, 1);
    const SphereView v = MakeSphereView(g, 256, 100.0);
    const RenderedFrame frame = renderer.Render(v.scene, v.sample);
    const Eigen::Vector3d sun = *v.sample.sun.direction;
    int compared = 0;
    double worst = 0;
    for (int row = 0; row < 256; ++row) {
      for (int col = 0; col < 256; ++col) {
        const Eigen::Vector3d dir = v.scene.camera.Unproject({col + 0.5, row + 0.5});
        const auto hit = HitUnitSphere(v.sample.camera.position_m, dir);
        if (!hit) continue;
        const double mu0 = hit->dot(sun), mu = -hit->dot(dir);
        if (mu0 < std::cos(70 * kDeg) || mu < std::cos(70 * kDeg)) continue;
        const double expected = model->RadianceFactor(mu0, mu, -sun.dot(dir)) / kPi * 1000.0;
        worst = std::max(worst, std::abs(frame.radiance.at<float>(row, col) / expected - 1.0));
        ++compared;
      }
    }
    ASSERT_GT(compared, 3000) << material.model;
    EXPECT_LT(worst, 0.01) << material.model << " over " << compared << " pixels";
  }
}

// ---- Multi-body: shadows and instancing ---------------------------------------------------------

TEST(MultiBody, SecondaryShadowFallsWherePredicted) {
  // Didymos/Dimorphos-like: a 0.15 secondary 3 primary radii sunward of the primary.
  SceneDesc scene;
  scene.camera = CameraModel(400, 400, 1500, 1500, 200, 200);
  scene.sun.irradiance_W_m2 = 1000.0;
  scene.render.samples_per_pixel = 4;
  GeometrySample sample;
  sample.sun.direction = Eigen::Vector3d(0.3, 0.2, -1.0).normalized();
  sample.bodies.push_back(Pose{});
  Pose secondary;
  const Eigen::Vector3d s = *sample.sun.direction;
  secondary.position_m = 3.0 * s;
  sample.bodies.push_back(secondary);
  // Shadow centre: where the Sun line through the secondary's centre meets the primary.
  const Eigen::Vector3d shadow_centre = s;  // unit sphere: the sub-solar point
  sample.camera.position_m = shadow_centre * 8.0 + Eigen::Vector3d(3.0, -2.0, 0.0);
  sample.camera.orientation = LookAt(sample.camera.position_m, shadow_centre, {0, 0, 1});
  Renderer renderer;
  renderer.AddBody(Sphere(100), Lambert(0.2), 1);
  renderer.AddBody(Sphere(40, 0.15), Lambert(0.2), 2);
  const RenderedFrame lit = renderer.Render(scene, sample);
  scene.render.shadows = false;
  const RenderedFrame unshadowed = renderer.Render(scene, sample);
  const cv::Mat darkened = (unshadowed.radiance - lit.radiance) > 1e-3f;
  const cv::Moments m = cv::moments(darkened, true);
  ASSERT_GT(m.m00, 200);
  // Prediction from the exact spheres: pixels whose ray meets the primary (before the secondary)
  // at a point whose Sun ray meets the secondary.
  double count = 0, sum_u = 0, sum_v = 0;
  const Eigen::Vector3d secondary_centre = 3.0 * s;
  auto hits_sphere = [](const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d,
                        const Eigen::Vector3d& c,
                        double r,
                        double* t) {
    const Eigen::Vector3d oc = o - c;
    const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - r * r);
    if (disc < 0) return false;
    *t = -b - std::sqrt(disc);
    return *t > 0;
  };
  for (int row = 0; row < 400; ++row) {
    for (int col = 0; col < 400; ++col) {
      for (int sy = 0; sy < 2; ++sy) {
        for (int sx = 0; sx < 2; ++sx) {
          const Eigen::Vector2d pixel(col + 0.25 + 0.5 * sx, row + 0.25 + 0.5 * sy);
          const Eigen::Vector3d d = sample.camera.orientation * scene.camera.Unproject(pixel);
          double t_primary = 0, t_secondary = 0, t_sun = 0;
          if (!hits_sphere(sample.camera.position_m, d, Eigen::Vector3d::Zero(), 1.0, &t_primary))
            continue;
          if (hits_sphere(sample.camera.position_m, d, secondary_centre, 0.15, &t_secondary) &&
              t_secondary < t_primary) {
            continue;
          }
          const Eigen::Vector3d point = sample.camera.position_m + t_primary * d;
          if (point.dot(s) <= 0) continue;
          if (!hits_sphere(point, s, secondary_centre, 0.15, &t_sun)) continue;
          count += 1;
          sum_u += pixel.x();
          sum_v += pixel.y();
        }
      }
    }
  }
  ASSERT_GT(count, 800);
  const Eigen::Vector2d expected(sum_u / count, sum_v / count);
  const Eigen::Vector2d centroid(m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5);
  std::printf("shadow centroid (%.3f, %.3f), exact-sphere prediction (%.3f, %.3f)\n",
              centroid.x(),
              centroid.y(),
              expected.x(),
              expected.y());
  EXPECT_LT((centroid - expected).norm(), 1.0);
}

TEST(MultiBody, BodiesSharingAMeshShareOneBvh) {
  const auto mesh = Sphere(20);
  Renderer renderer;
  renderer.AddBody(mesh, Lambert(0.1), 1);
  renderer.AddBody(mesh, Lambert(0.3), 2);
  renderer.AddBody(Sphere(10), Lambert(0.3), 3);
  EXPECT_EQ(renderer.NumBodies(), 3);
  EXPECT_EQ(renderer.NumMeshes(), 2);
  // Both instances render, each with its own material.
  SphereView v = MakeSphereView(0.0, 200, 30.0, 20.0);
  Pose left, right, far;
  left.position_m = {-2, 0, 0};
  right.position_m = {2, 0, 0};
  far.position_m = {0, 0, 1e6};
  v.sample.bodies = {left, right, far};
  const RenderedFrame frame = renderer.Render(v.scene, v.sample);
  const double left_peak = frame.radiance.at<float>(100, 100 - 60);
  const double right_peak = frame.radiance.at<float>(100, 100 + 60);
  EXPECT_NEAR(right_peak / left_peak, 3.0, 0.05);
}

// ---- Determinism
// ---------------------------------------------------------------------------------

TEST(Sampling, SameSeedSameImageWhateverTheThreadCount) {
  SphereView v = MakeSphereView(40 * kDeg, 96, 30.0);
  v.scene.render.samples_per_pixel = 16;
  v.scene.render.bounces = 1;
  v.scene.render.gaussian_filter = true;
  v.scene.sun.extended_disk = true;
  v.scene.sun.distance_au = 0.1;
  const auto mesh = Sphere(30);
  auto render = [&](int threads, std::uint64_t seed) {
    Renderer renderer(threads);
    renderer.AddBody(mesh, Lambert(0.3), 1);
    v.scene.render.seed = seed;
    return renderer.Render(v.scene, v.sample).radiance;
  };
  const cv::Mat one = render(1, 7), all = render(0, 7), other = render(0, 8);
  EXPECT_EQ(cv::norm(one, all, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(one, other, cv::NORM_INF), 0.0);
}

TEST(Sampling, SupersamplingConvergesOnTheLimb) {
  // Area coverage of the disk: with 64 spp, Σ over pixels of (L > 0 fraction) ≈ π r².
  const auto mesh = Sphere(100);
  Renderer renderer;
  renderer.AddBody(mesh, Lambert(0.3), 1);
  SphereView v = MakeSphereView(0.0, 64, 20.3, 1e4);
  v.sample.sun.direction = Eigen::Vector3d(0, 0, -1);  // full disk lit
  v.scene.render.samples_per_pixel = 64;
  const RenderedFrame frame = renderer.Render(v.scene, v.sample);
  // Lambert at zero phase: disk-integrated I = 2A/3, so Σ L Ω = E (2A/3) / d².
  const double expected = 1000.0 * LambertSphereIntensity(0.3, 0.0) / (1e4 * 1e4);
  EXPECT_NEAR(ApertureIrradiance(frame.radiance, v.scene.camera) / expected, 1.0, 0.005);
}

// ---- Extended Sun
// ----------------------------------------------------------------------------------

TEST(Sun, SolarDiskGivesAPenumbraOfTheRightWidth) {
  // A secondary's shadow seen face-on: the shadow radius grows from the umbra to the penumbra by
  // the distance times the Sun's angular radius (0.1 au: ρ ≈ 0.0465 rad).
  SceneDesc scene;
  scene.camera = CameraModel(200, 200, 2000, 2000, 100, 100);
  scene.sun.irradiance_W_m2 = 1000.0;
  scene.sun.distance_au = 0.1;
  scene.render.samples_per_pixel = 64;
  GeometrySample sample;
  sample.sun.direction = Eigen::Vector3d(0, 0, -1);
  sample.bodies.push_back(Pose{});
  Pose occluder;
  occluder.position_m = {0, 0, -3.0};  // 2 units above the sub-solar point (0, 0, −1)
  sample.bodies.push_back(occluder);
  sample.camera.position_m = {4.0, 0.0, -9.0};
  sample.camera.orientation = LookAt(sample.camera.position_m, {0, 0, -1}, {0, 1, 0});
  Renderer renderer;
  renderer.AddBody(Sphere(100), Lambert(0.2), 1);
  renderer.AddBody(Sphere(40, 0.3), Lambert(0.2), 2);
  auto shadow_area_fraction = [&](bool disk, double level) {
    scene.sun.extended_disk = disk;
    scene.render.shadows = true;
    const cv::Mat lit = renderer.Render(scene, sample).radiance;
    scene.render.shadows = false;
    const cv::Mat bare = renderer.Render(scene, sample).radiance;
    cv::Mat ratio;
    cv::divide(lit, bare + 1e-20f, ratio);
    cv::Mat on_body = bare > 0;
    cv::Mat below = (ratio < level) & on_body;
    return cv::countNonZero(below);
  };
  const double rho = SolarAngularRadius(0.1 * kAstronomicalUnit_m);
  const int hard = shadow_area_fraction(false, 0.5);
  const int soft_outer = shadow_area_fraction(true, 0.99);
  const int soft_inner = shadow_area_fraction(true, 0.01);
  // Areas scale with the squared shadow radius on the (nearly flat) floor: r_hard = 0.3,
  // r_penumbra = 0.3 + 2ρ, r_umbra = 0.3 − 2ρ.
  const double outer = std::sqrt(static_cast<double>(soft_outer) / hard) * 0.3;
  const double inner = std::sqrt(static_cast<double>(soft_inner) / hard) * 0.3;
  std::printf("shadow radius: umbra %.4f (expected %.4f), penumbra %.4f (expected %.4f)\n",
              inner,
              0.3 - 2 * rho,
              outer,
              0.3 + 2 * rho);
  EXPECT_NEAR(outer, 0.3 + 2 * rho, 0.25 * 2 * rho);
  EXPECT_NEAR(inner, 0.3 - 2 * rho, 0.25 * 2 * rho);
}

// ---- Diffuse bounces
// ------------------------------------------------------------------------------

// A floor (z = 0, normal +Z) meeting a wall (x = 0, normal +X, height H) along the y axis.
std::shared_ptr<const TriangleMesh> Corner(double half_length, double height) {
  auto mesh = std::make_shared<TriangleMesh>();
  const float L = static_cast<float>(half_length), H = static_cast<float>(height);
  mesh->vertices_m = {{0, -L, 0},
                      {2 * L, -L, 0},
                      {2 * L, L, 0},
                      {0, L, 0},  // floor
                      {0, -L, 0},
                      {0, L, 0},
                      {0, L, H},
                      {0, -L, H}};  // wall
  mesh->faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  return mesh;
}

TEST(Bounces, FloorLitByAWallMatchesTheViewFactor) {
  // The Sun lights the wall only (it is below the floor's horizon). One bounce lights the floor
  // with radiance A_floor · L_wall · F, F = (1 − x/√(x² + H²))/2 the view factor from a floor
  // element at distance x to an infinitely long wall of height H.
  const double H = 1.0, albedo = 0.5;
  const Eigen::Vector3d sun = Eigen::Vector3d(1.0, 0.0, -0.2).normalized();
  SceneDesc scene;
  scene.camera = CameraModel(200, 50, 400, 400, 100, 25);
  scene.sun.irradiance_W_m2 = 1000.0;
  scene.render.samples_per_pixel = 256;
  scene.render.bounces = 1;
  // The view factor assumes a uniformly lit wall, but the infinite floor would shadow it from a
  // Sun below the floor's horizon: no shadow rays here (bounce rays are traced all the same).
  scene.render.shadows = false;
  GeometrySample sample;
  sample.sun.direction = sun;
  sample.bodies.push_back(Pose{});
  // Looking straight down at the floor, x from 0 to 2.5 across the image.
  sample.camera.position_m = {1.25, 0, 5.0};
  sample.camera.orientation = LookAt(sample.camera.position_m, {1.25, 0, 0}, {0, 1, 0});
  Renderer renderer;
  renderer.AddBody(Corner(1000.0, H), Lambert(albedo), 1);
  const cv::Mat image = renderer.Render(scene, sample).radiance;
  const double wall_radiance = albedo * sun.x() / kPi * 1000.0;
  const Eigen::Matrix3d camera_from_inertial =
      sample.camera.orientation.toRotationMatrix().transpose();
  int checked = 0;
  for (double x : {0.3, 0.6, 1.0, 1.5, 2.0}) {
    const auto pixel = scene.camera.Project(camera_from_inertial *
                                            (Eigen::Vector3d(x, 0, 0) - sample.camera.position_m));
    ASSERT_TRUE(pixel);
    const int col = static_cast<int>(pixel->x()), row = static_cast<int>(pixel->y());
    // Average a column of pixels at the same x (same view factor) to beat the sampling noise.
    double sum = 0;
    for (int r = 5; r < 45; ++r) sum += image.at<float>(r, col);
    const double measured = sum / 40.0;
    // The floor point the pixel centre sees.
    const Eigen::Vector3d ray =
        sample.camera.orientation * scene.camera.Unproject({col + 0.5, 20.5});
    const double x_at_pixel =
        (sample.camera.position_m - sample.camera.position_m.z() / ray.z() * ray).x();
    const double view_factor = 0.5 * (1.0 - x_at_pixel / std::hypot(x_at_pixel, H));
    const double expected = albedo * wall_radiance * view_factor;
    std::printf(
        "x = %.2f: floor radiance %.5f, view-factor prediction %.5f\n", x, measured, expected);
    EXPECT_NEAR(measured / expected, 1.0, 0.03) << "x = " << x;
    (void)row;
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST(Bounces, ConvexBodyGetsNoInterreflection) {
  const auto mesh = Sphere(40);
  Renderer renderer;
  renderer.AddBody(mesh, Lambert(0.5), 1);
  SphereView v = MakeSphereView(60 * kDeg, 96, 30.0);
  v.scene.render.samples_per_pixel = 4;
  const cv::Mat direct = renderer.Render(v.scene, v.sample).radiance;
  v.scene.render.bounces = 2;
  const cv::Mat bounced = renderer.Render(v.scene, v.sample).radiance;
  EXPECT_EQ(cv::norm(direct, bounced, cv::NORM_INF), 0.0);
}

// ---- Point-source bodies ------------------------------------------------------------------------

TEST(PointSource, SubPixelFluxMatchesTheResolvedBodyScaledByRange) {
  const auto mesh = Sphere(100);
  for (const ReflectanceDesc& material :
       {Lambert(0.2),
        ReflectanceDesc{"lommel_seeliger",
                        {{"albedo", 0.05}, {"beta", -0.03}, {"gamma", 0}, {"delta", 0}}}}) {
    Renderer renderer;
    renderer.AddBody(mesh, material, 1);
    // Resolved: 30 px across.
    const double g = 35 * kDeg;
    SphereView near = MakeSphereView(g, 64, 15.0, 1e4);
    near.scene.render.samples_per_pixel = 64;
    const RenderedFrame resolved = renderer.Render(near.scene, near.sample);
    ASSERT_EQ(resolved.stats.point_bodies, 0u);
    // Far: the same camera, 1000× the range: 0.03 px, a point source off the pixel grid.
    SphereView far = near;
    far.sample.camera.position_m = {12.3, -45.6, -1e7};
    const RenderedFrame point = renderer.Render(far.scene, far.sample);
    ASSERT_EQ(point.stats.point_bodies, 1u);
    EXPECT_EQ(point.stats.hit_pixels, 0u);
    const double resolved_flux = ApertureIrradiance(resolved.radiance, near.scene.camera) * 1e8;
    const double point_flux = ApertureIrradiance(point.radiance, far.scene.camera) * 1e14;
    std::printf(
        "%s: point/resolved flux = %.5f\n", material.model.c_str(), point_flux / resolved_flux);
    EXPECT_NEAR(point_flux / resolved_flux, 1.0, 0.01) << material.model;
    // Sub-pixel position: the flux centroid sits where the centre projects.
    const cv::Moments m = cv::moments(point.radiance, false);
    const Eigen::Matrix3d r = far.sample.camera.orientation.toRotationMatrix().transpose();
    const auto centre = far.scene.camera.Project(r * -far.sample.camera.position_m);
    EXPECT_NEAR(m.m10 / m.m00 + 0.5, centre->x(), 0.02);
    EXPECT_NEAR(m.m01 / m.m00 + 0.5, centre->y(), 0.02);
  }
}

TEST(PointSource, AnAlbedoMapScalesThePointSourceAsItScalesTheResolvedBody) {
  // A uniform map of 128/255: the resolved body and the point source both carry its factor, so
  // the flux is continuous where the body crosses min_resolved_diameter_px.
  const auto dir =
      std::filesystem::temp_directory_path() / ("celestim_point_map_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string map_file = (dir / "albedo.png").string();
  cv::imwrite(map_file, cv::Mat(32, 64, CV_8UC1, cv::Scalar(128)));
  BodyDesc body;
  body.material = Lambert(0.2);
  body.albedo_map = TextureDesc{};
  body.albedo_map->file = map_file;
  Renderer renderer;
  renderer.AddBody(Sphere(100), body);
  SphereView near = MakeSphereView(35 * kDeg, 64, 15.0, 1e4);
  near.scene.render.samples_per_pixel = 64;
  const RenderedFrame resolved = renderer.Render(near.scene, near.sample);
  ASSERT_EQ(resolved.stats.point_bodies, 0u);
  SphereView far = near;
  far.sample.camera.position_m = {12.3, -45.6, -1e7};
  const RenderedFrame point = renderer.Render(far.scene, far.sample);
  ASSERT_EQ(point.stats.point_bodies, 1u);
  const double resolved_flux = ApertureIrradiance(resolved.radiance, near.scene.camera) * 1e8;
  const double point_flux = ApertureIrradiance(point.radiance, far.scene.camera) * 1e14;
  EXPECT_NEAR(point_flux / resolved_flux, 1.0, 0.01);
  std::filesystem::remove_all(dir);
}

TEST(PointSource, BodyAt1e9KmHasTheInverseSquareBrightness) {
  Renderer renderer;
  renderer.AddBody(Sphere(20, 1e5), Lambert(0.1), 1);  // a 100 km body
  SphereView v = MakeSphereView(10 * kDeg, 32, 10.0);
  v.sample.camera.position_m = {0, 0, -1e12};
  const RenderedFrame frame = renderer.Render(v.scene, v.sample);
  ASSERT_EQ(frame.stats.point_bodies, 1u);
  const double flux = ApertureIrradiance(frame.radiance, v.scene.camera);
  // Volume-equivalent radius of the faceted sphere is slightly below 1e5 m.
  const double expected = 1000.0 * 1e10 * LambertSphereIntensity(0.1, 10 * kDeg) / 1e24;
  EXPECT_NEAR(flux / expected, 1.0, 0.01);
}

// Two equal spheres of 100 m radius seen from 10⁴ km as points, 5 px apart; the Sun along +x,
// the second sphere 1 km sunward of the first and shifted across the Sun line by `offset_m`.
// Returns the flux around the first sphere's pixel.
double EclipsedPointFlux(Renderer& renderer, double offset_m) {
  SceneDesc scene;
  scene.camera = CameraModel(64, 64, 5e4, 5e4, 32, 32);
  scene.sun.irradiance_W_m2 = 1000.0;
  GeometrySample sample;
  sample.camera.position_m = {0, 0, -1e7};
  sample.bodies.push_back(Pose{});
  Pose occulter;
  occulter.position_m = {1000.0, offset_m, 0};
  sample.bodies.push_back(occulter);
  sample.sun.direction = Eigen::Vector3d::UnitX();
  const RenderedFrame frame = renderer.Render(scene, sample);
  EXPECT_EQ(frame.stats.point_bodies, 2u);
  cv::Mat around = cv::Mat::zeros(frame.radiance.size(), CV_32FC1);
  frame.radiance(cv::Rect(29, 29, 6, 6)).copyTo(around(cv::Rect(29, 29, 6, 6)));
  return ApertureIrradiance(around, scene.camera);
}

// A point-source body in another body's shadow is eclipsed: fully behind an equal sphere it sends
// nothing, half covered about half, and out of the shadow all of its flux.
TEST(PointSource, ABodyInAnotherBodysShadowIsEclipsed) {
  Renderer renderer;
  const auto mesh = Sphere(40, 100.0);
  renderer.AddBody(mesh, Lambert(0.3), 1);
  renderer.AddBody(mesh, Lambert(0.3), 2);
  const double free_flux = EclipsedPointFlux(renderer, 5000.0);
  ASSERT_GT(free_flux, 0);
  EXPECT_EQ(EclipsedPointFlux(renderer, 0.0), 0.0);
  // Centres one radius apart: partly eclipsed (the share is checked against the resolved render
  // in FluxIsContinuousAcrossTheResolvedThresholdInAnEclipseWithAMap).
  const double partial = EclipsedPointFlux(renderer, 100.0) / free_flux;
  std::printf("unshadowed share, centres one radius apart: %.3f\n", partial);
  EXPECT_GT(partial, 0.2);
  EXPECT_LT(partial, 0.9);
}

// A 100 m sphere 4 px across, one radius out of an equal sphere's shadow, with an albedo map dark
// on its eclipsed half (longitudes 0°–180°: 0.25) and bright on the other (1): rendered once just
// resolved and once just below min_resolved_diameter_px, its flux agrees within 1 % — with the
// map, the eclipse and both together — so nothing jumps where a body crosses the threshold.
TEST(PointSource, FluxIsContinuousAcrossTheResolvedThresholdInAnEclipseWithAMap) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("celestim_point_eclipse_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string map_file = (dir / "albedo.png").string();
  cv::Mat map(32, 64, CV_8UC1, cv::Scalar(255));
  map(cv::Rect(0, 0, 32, 32)).setTo(64);
  cv::imwrite(map_file, map);
  const auto mesh = Sphere(40, 100.0);
  for (const bool with_map : {false, true}) {
    for (const double offset_m : {5000.0, 100.0, 150.0}) {
      BodyDesc receiver;
      receiver.name = "receiver";
      receiver.material = Lambert(0.3);
      if (with_map) {
        receiver.albedo_map = TextureDesc{};
        receiver.albedo_map->file = map_file;
      }
      BodyDesc occulter;
      occulter.name = "occulter";
      occulter.material = Lambert(0.3);
      Renderer renderer;
      renderer.AddBody(mesh, receiver);
      renderer.AddBody(mesh, occulter);
      SceneDesc scene;
      scene.camera = CameraModel(64, 64, 2e5, 2e5, 32, 32);  // 200 m at 10⁴ km: 4 px
      scene.sun.irradiance_W_m2 = 1000.0;
      scene.render.samples_per_pixel = 1024;
      GeometrySample sample;
      sample.camera.position_m = {0, 0, -1e7};
      sample.bodies.push_back(Pose{});
      Pose occulter_pose;
      occulter_pose.position_m = {1000.0, offset_m, 0};  // 1 km sunward: 20 px away
      sample.bodies.push_back(occulter_pose);
      sample.sun.direction = Eigen::Vector3d::UnitX();
      double flux[2];
      for (const bool resolved : {true, false}) {
        scene.render.min_resolved_diameter_px = resolved ? 3.0 : 5.0;
        const RenderedFrame frame = renderer.Render(scene, sample);
        EXPECT_EQ(frame.stats.point_bodies, resolved ? 0u : 2u);
        cv::Mat around = cv::Mat::zeros(frame.radiance.size(), CV_32FC1);
        frame.radiance(cv::Rect(26, 26, 12, 12)).copyTo(around(cv::Rect(26, 26, 12, 12)));
        flux[resolved ? 0 : 1] = ApertureIrradiance(around, scene.camera);
      }
      std::printf("map %d, occulter offset %.0f m: point / resolved flux = %.4f (resolved %.4g)\n",
                  with_map,
                  offset_m,
                  flux[1] / flux[0],
                  flux[0]);
      ASSERT_GT(flux[0], 0);
      EXPECT_NEAR(flux[1] / flux[0], 1.0, 0.01) << "map " << with_map << ", offset " << offset_m;
    }
  }
  std::filesystem::remove_all(dir);
}

// ---- Radiometry
// ------------------------------------------------------------------------------------

TEST(Radiometry, ElectronsFromRadianceByHand) {
  const CameraModel camera(3, 1, 1000, 1000, 1.5, 0.5);
  SensorDesc sensor;
  sensor.aperture_diameter_m = 0.02;
  sensor.exposure_s = 0.5;
  sensor.transmission = 0.8;
  sensor.quantum_efficiency = 0.6;
  sensor.wavelength_nm = 600;
  const cv::Mat radiance(1, 3, CV_32FC1, cv::Scalar(10.0f));
  const cv::Mat electrons = ElectronsFromRadiance(radiance, camera, sensor);
  const double photon_J = 6.62607015e-34 * 299792458.0 / 600e-9;
  const double area = kPi * 0.01 * 0.01;
  // Centre pixel: Ω = 1/f², cos θ = 1.
  const double centre = 10.0 * area * 1e-6 * 0.5 * 0.8 * 0.6 / photon_J;
  EXPECT_NEAR(electrons.at<float>(0, 1) / centre, 1.0, 1e-6);
  // Side pixel at x = 1/1000: cos⁴θ fall-off.
  const double cos_theta = 1.0 / std::sqrt(1.0 + 1e-6);
  EXPECT_NEAR(electrons.at<float>(0, 0) / centre, std::pow(cos_theta, 4), 1e-6);
  EXPECT_NEAR(SolarIrradianceAt(2.0 * kAstronomicalUnit_m), 1361.0 / 4.0, 1e-9);
  EXPECT_NEAR(SolarAngularRadius(kAstronomicalUnit_m), 4.6505e-3, 1e-6);
}

TEST(Radiometry, IrradianceFollowsTheSunDistance) {
  const auto mesh = Sphere(20);
  Renderer renderer;
  renderer.AddBody(mesh, Lambert(0.3), 1);
  SphereView v = MakeSphereView(0.0, 64, 20.0);
  v.scene.sun.irradiance_W_m2.reset();
  v.sample.sun.direction.reset();
  v.sample.sun.position_m = Eigen::Vector3d(0, 0, -2.0 * kAstronomicalUnit_m);
  const cv::Mat at_2au = renderer.Render(v.scene, v.sample).radiance;
  v.sample.sun.position_m = Eigen::Vector3d(0, 0, -kAstronomicalUnit_m);
  const cv::Mat at_1au = renderer.Render(v.scene, v.sample).radiance;
  // The pixel on the sub-solar point: A · 1361 / π at 1 au, a quarter of it at 2 au.
  EXPECT_NEAR(at_1au.at<float>(32, 32), 0.3 * 1361.0 / kPi, 0.3 * 1361 / kPi * 2e-3);
  EXPECT_NEAR(at_2au.at<float>(32, 32) / at_1au.at<float>(32, 32), 0.25, 1e-6);
}

// ---- Extreme geometries
// ---------------------------------------------------------------------------

TEST(Extremes, CameraOneMetreFromTheSurface) {
  // A 500 m sphere seen from 1 m above its surface: the pixel at the image centre sees the
  // sub-camera point, lit at the phase angle of the Sun direction.
  Renderer renderer;
  renderer.AddBody(Sphere(200, 500.0), Lambert(0.2), 1);
  SceneDesc scene;
  scene.camera = CameraModel(64, 64, 64, 64, 32, 32);
  scene.sun.irradiance_W_m2 = 1000.0;
  GeometrySample sample;
  sample.bodies.push_back(Pose{});
  sample.camera.position_m = {0, 0, -501.0};
  sample.sun.direction = Eigen::Vector3d(std::sin(0.5), 0, -std::cos(0.5));
  const cv::Mat image = renderer.Render(scene, sample).radiance;
  // A vertex of the geodesic sphere sits at (0, 0, −500): its faces tilt by < 0.002 rad.
  EXPECT_NEAR(image.at<float>(32, 32), 0.2 * std::cos(0.5) / kPi * 1000.0, 0.2 / kPi * 1000 * 3e-3);
  EXPECT_EQ(cv::countNonZero(image), 64 * 64);
}

TEST(Extremes, OppositionAndNearlyBackLit) {
  Renderer renderer;
  renderer.AddBody(Sphere(100),
                   ReflectanceDesc{"hapke",
                                   {{"w", 0.3},
                                    {"b", -0.3},
                                    {"c", 0},
                                    {"theta_bar_deg", 20},
                                    {"bs0", 2},
                                    {"hs", 0.06},
                                    {"bc0", 0},
                                    {"hc", 0.05},
                                    {"phi", 0}}},
                   1);
  for (double g_deg : {0.0, 179.5}) {
    SphereView v = MakeSphereView(g_deg * kDeg, 128, 50.0);
    v.scene.render.samples_per_pixel = 4;
    const cv::Mat image = renderer.Render(v.scene, v.sample).radiance;
    double lo = 0, hi = 0;
    cv::minMaxLoc(image, &lo, &hi);
    EXPECT_GE(lo, 0.0) << g_deg;
    EXPECT_TRUE(std::isfinite(hi)) << g_deg;
    EXPECT_EQ(cv::countNonZero(image != image), 0) << "NaN at g = " << g_deg;
    if (g_deg == 0.0) {
      EXPECT_GT(hi, 0.0);
    } else {
      // Only a sliver of the lit hemisphere (0.5°) is visible: far dimmer than at opposition.
      EXPECT_LT(ApertureIrradiance(image, v.scene.camera), 1e-3 * 1000.0 / 25.0);
    }
  }
}

TEST(Extremes, CameraInsideABodyIsAnError) {
  Renderer renderer;
  renderer.AddBody(Sphere(20, 10.0), Lambert(0.2), 1, "rock");
  SphereView v = MakeSphereView(0.3, 32, 10.0);
  v.sample.camera.position_m = {1, 2, 3};
  try {
    renderer.Render(v.scene, v.sample);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera is inside body 'rock'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace celestim
