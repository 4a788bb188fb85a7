// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The optics' PSF against analytic truths: the Airy pattern's first dark ring at 1.21967 λ/D,
// energy conserved by every kind, a pixel-integrated Gaussian's variance σ² + 1/12 (Sheppard),
// a field-dependent PSF whose spot variance is the linear mix of its two PSFs' variances, a
// measured PSF applied the right way round, and the Scene file's "optics" block.

#include "render/psf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "core/procedural_body.h"
#include "render/renderer.h"

namespace celestim {
namespace {

constexpr double kFirstAiryZero = 3.8317059702075123;  // first zero of J1

PsfDesc Gaussian(double sigma_px) {
  PsfDesc psf;
  psf.kind = PsfDesc::Kind::kGaussian;
  psf.gaussians.emplace_back(1.0, sigma_px);
  return psf;
}

PsfDesc Airy(double aperture_m, double wavelength_nm, double obscuration = 0) {
  PsfDesc psf;
  psf.kind = PsfDesc::Kind::kAiry;
  psf.aperture_diameter_m = aperture_m;
  psf.wavelength_nm = wavelength_nm;
  psf.central_obscuration = obscuration;
  return psf;
}

OpticsDesc Uniform(const PsfDesc& psf) {
  OpticsDesc optics;
  optics.psf.emplace_back(0.0, psf);
  return optics;
}

cv::Mat PointSource(int size, int x, int y, float value = 1.0f) {
  cv::Mat image = cv::Mat::zeros(size, size, CV_32F);
  image.at<float>(y, x) = value;
  return image;
}

// Centroid and variance along x of an image's energy.
struct Moments {
  double total = 0, mean_x = 0, mean_y = 0, var_x = 0;
};
Moments MomentsOf(const cv::Mat& image) {
  Moments m;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const double v = image.at<float>(y, x);
      m.total += v;
      m.mean_x += v * x;
      m.mean_y += v * y;
    }
  }
  m.mean_x /= m.total;
  m.mean_y /= m.total;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      m.var_x += image.at<float>(y, x) * (x - m.mean_x) * (x - m.mean_x);
    }
  }
  m.var_x /= m.total;
  return m;
}

TEST(Airy, IntensityVanishesAtTheFirstZeroOfJ1) {
  EXPECT_DOUBLE_EQ(AiryIntensity(0.0, 0.0), 1.0);
  EXPECT_NEAR(AiryIntensity(1e-9, 0.0), 1.0, 1e-15);
  EXPECT_LT(AiryIntensity(kFirstAiryZero, 0.0), 1e-20);
  EXPECT_GT(AiryIntensity(kFirstAiryZero - 0.1, 0.0), 1e-4);
  // The first side lobe's peak: 1.75 % of the centre at v = 5.1356.
  EXPECT_NEAR(AiryIntensity(5.1356, 0.0), 0.0175, 0.0002);
  // An obscured aperture still peaks at 1 in the centre.
  EXPECT_NEAR(AiryIntensity(0.0, 0.4), 1.0, 1e-12);
}

TEST(Airy, KernelsFirstDarkRingIsAt1point22LambdaOverD) {
  // λ f / D = 10 px: 550 nm, D = 55 µm, f = 1000 px.
  const CameraModel camera(512, 512, 1000.0, 1000.0, 256.0, 256.0);
  const cv::Mat kernel = PsfKernel(Airy(55e-6, 550.0), camera);
  ASSERT_EQ(kernel.rows % 2, 1);
  EXPECT_NEAR(cv::sum(kernel)[0], 1.0, 1e-12);
  const int c = kernel.rows / 2;
  // The smallest value of the central row between 0.6 and 1.6 × the ring, refined by a parabola
  // through it and its neighbours.
  int best = 0;
  for (int x = 6; x <= 16; ++x) {
    if (best == 0 || kernel.at<double>(c, c + x) < kernel.at<double>(c, c + best)) best = x;
  }
  const double left = kernel.at<double>(c, c + best - 1), mid = kernel.at<double>(c, c + best),
               right = kernel.at<double>(c, c + best + 1);
  const double ring_px = best + 0.5 * (left - right) / (left - 2 * mid + right);
  const double expected_px = kFirstAiryZero / std::numbers::pi * 10.0;  // 1.21967 λ f / D
  EXPECT_NEAR(ring_px / expected_px, 1.0, 0.01) << ring_px << " px, expected " << expected_px;
  // Rotational symmetry of the rasterised pattern.
  EXPECT_NEAR(kernel.at<double>(c, c + 7), kernel.at<double>(c + 7, c), 1e-15);
}

TEST(Airy, CentralObscurationMovesEnergyIntoTheRings) {
  const CameraModel camera(256, 256, 1000.0, 1000.0, 128.0, 128.0);
  const cv::Mat clear = PsfKernel(Airy(110e-6, 550.0), camera);  // λ f / D = 5 px
  const cv::Mat obscured = PsfKernel(Airy(110e-6, 550.0, 0.5), camera);
  ASSERT_EQ(clear.size(), obscured.size());
  EXPECT_NEAR(cv::sum(obscured)[0], 1.0, 1e-12);
  const int c = clear.rows / 2;
  // For the same energy through the pupil, the central intensity goes as the pupil's area:
  // an obscured pattern's centre holds (1 − ε²) of the clear one's.
  EXPECT_NEAR(obscured.at<double>(c, c) / clear.at<double>(c, c), 0.75, 0.03);
}

TEST(Psf, EveryKindConservesEnergy) {
  const CameraModel camera(200, 200, 1000.0, 1000.0, 100.0, 100.0);
  PsfDesc sum;
  sum.kind = PsfDesc::Kind::kGaussianSum;
  sum.gaussians.emplace_back(0.8, 0.7);
  sum.gaussians.emplace_back(0.2, 6.0);
  PsfDesc image;
  image.kind = PsfDesc::Kind::kImage;
  image.kernel = cv::Mat::zeros(5, 5, CV_64F);
  image.kernel.at<double>(2, 3) = 0.75;
  image.kernel.at<double>(1, 2) = 0.25;
  for (const PsfDesc& psf :
       {Gaussian(0.0), Gaussian(0.5), Gaussian(2.3), sum, Airy(275e-6, 550.0), image}) {
    const PsfOperator op(Uniform(psf), camera);
    const cv::Mat out = op.Apply(PointSource(200, 97, 104, 1000.0f));
    EXPECT_NEAR(cv::sum(out)[0] / 1000.0, 1.0, 1e-6) << static_cast<int>(psf.kind);
    double min_value = 0;
    cv::minMaxLoc(out, &min_value);
    EXPECT_GE(min_value, -1e-9);
    // A uniform field stays uniform up to the borders.
    const cv::Mat flat = op.Apply(cv::Mat(200, 200, CV_32F, cv::Scalar(3.0f)));
    double lo = 0, hi = 0;
    cv::minMaxLoc(flat, &lo, &hi);
    EXPECT_NEAR(lo, 3.0, 3e-6);
    EXPECT_NEAR(hi, 3.0, 3e-6);
  }
}

TEST(Psf, GaussianSpotHasTheVarianceOfAPixelIntegratedGaussian) {
  const CameraModel camera(128, 128, 500.0, 500.0, 64.0, 64.0);
  for (const double sigma : {1.0, 2.0, 4.5}) {
    const cv::Mat out =
        PsfOperator(Uniform(Gaussian(sigma)), camera).Apply(PointSource(128, 64, 60));
    const Moments m = MomentsOf(out);
    EXPECT_NEAR(m.mean_x, 64.0, 1e-4);
    EXPECT_NEAR(m.mean_y, 60.0, 1e-4);
    // Sheppard: integrating over unit pixels adds the box's variance 1/12.
    EXPECT_NEAR(m.var_x, sigma * sigma + 1.0 / 12.0, 1e-3 * sigma * sigma) << sigma;
  }
}

TEST(Psf, FieldDependentPsfMixesVariancesLinearlyInRadius) {
  // σ = 1 px at the centre, 3 px at the corner: a spot at field radius t has variance
  // (1 − t)(1 + 1/12) + t (9 + 1/12), the variance of the mixture of the two spots.
  const int size = 257;
  const CameraModel camera(size, size, 500.0, 500.0, 128.5, 128.5);
  OpticsDesc optics;
  optics.psf.emplace_back(0.0, Gaussian(1.0));
  optics.psf.emplace_back(1.0, Gaussian(3.0));
  const PsfOperator op(optics, camera);
  const double r_max = std::hypot(128.5, 128.5);
  double previous = 0;
  for (int dx = 0; dx <= 100; dx += 20) {
    const int x = 128 + dx, y = 128;
    const double t = std::hypot(x + 0.5 - 128.5, y + 0.5 - 128.5) / r_max;
    const Moments m = MomentsOf(op.Apply(PointSource(size, x, y)));
    EXPECT_NEAR(m.total, 1.0, 1e-6);
    const double expected = (1 - t) * (1.0 + 1.0 / 12) + t * (9.0 + 1.0 / 12);
    EXPECT_NEAR(m.var_x / expected, 1.0, 0.01) << "field radius " << t;
    EXPECT_GT(m.var_x, previous);
    previous = m.var_x;
  }
}

TEST(Psf, MeasuredPsfIsAppliedTheRightWayRound) {
  // A PSF that sends 3/4 of the energy one pixel to the right and 1/4 one pixel up, given at 2
  // samples per image pixel (7 × 7 image pixels = 14 × 14 samples).
  const auto dir = std::filesystem::temp_directory_path() / "celestim_psf_test";
  std::filesystem::create_directories(dir);
  cv::Mat samples = cv::Mat::zeros(14, 14, CV_16U);
  samples(cv::Rect(8, 6, 2, 2)).setTo(3000);  // image pixel (4, 3): one right of the centre
  samples(cv::Rect(6, 4, 2, 2)).setTo(1000);  // image pixel (3, 2): one up
  const std::string path = (dir / "psf.png").string();
  ASSERT_TRUE(cv::imwrite(path, samples));
  PsfDesc psf;
  psf.kind = PsfDesc::Kind::kImage;
  psf.file = path;
  psf.oversampling = 2;
  psf.kernel = LoadPsfImage(path, 2);
  ASSERT_EQ(psf.kernel.size(), cv::Size(7, 7));
  const CameraModel camera(64, 64, 100.0, 100.0, 32.0, 32.0);
  const cv::Mat out = PsfOperator(Uniform(psf), camera).Apply(PointSource(64, 30, 30));
  EXPECT_NEAR(out.at<float>(30, 31), 0.75, 1e-6);
  EXPECT_NEAR(out.at<float>(29, 30), 0.25, 1e-6);
  EXPECT_NEAR(out.at<float>(30, 30), 0.0, 1e-9);

  // Sizes that are not an odd number of image pixels, and negative samples, are refused.
  ASSERT_TRUE(cv::imwrite(path, cv::Mat::ones(15, 15, CV_16U)));
  EXPECT_THROW(LoadPsfImage(path, 2), InputError);
  ASSERT_TRUE(cv::imwrite(path, cv::Mat::ones(12, 12, CV_16U)));  // 6 image pixels: even
  EXPECT_THROW(LoadPsfImage(path, 2), InputError);
  const std::string tiff = (dir / "psf.tiff").string();
  cv::Mat negative = cv::Mat::ones(3, 3, CV_32F);
  negative.at<float>(0, 0) = -0.1f;
  ASSERT_TRUE(cv::imwrite(tiff, negative));
  try {
    LoadPsfImage(tiff, 1);
    ADD_FAILURE() << "negative PSF accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("negative"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(tiff), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadPsfImage(tiff, 0), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Psf, KernelLargerThanTheImageIsRefused) {
  const CameraModel camera(16, 16, 100.0, 100.0, 8.0, 8.0);
  EXPECT_THROW(PsfOperator(Uniform(Gaussian(5.0)), camera), InputError);
}

// ---- the Scene file ----------------------------------------------------------------------------

SceneDesc SceneWith(const std::string& fragment) {
  const std::string text =
      R"({"camera": {"resolution_px": [64, 64], "fov_deg": 5}, )" + fragment + "}";
  return ReadScene(ParseJsonText(text, "s.json"), "s.json");
}

TEST(PsfConfig, OpticsBlockReadsAndWritesBack) {
  const SceneDesc gaussian =
      SceneWith(R"("optics": {"psf": {"type": "gaussian", "sigma_px": 0.8}})");
  ASSERT_EQ(gaussian.optics.psf.size(), 1u);
  EXPECT_EQ(gaussian.optics.psf[0].psf.kind, PsfDesc::Kind::kGaussian);
  EXPECT_DOUBLE_EQ(gaussian.optics.psf[0].psf.gaussians.at(0).sigma_px, 0.8);
  EXPECT_FALSE(SceneWith(R"("render": {"shadows": true})").optics.HasPsf());

  // Relative weights are normalised; Airy takes aperture and band from the sensor.
  const SceneDesc field = SceneWith(R"(
      "sensor": {"aperture_diameter_m": 0.02, "exposure_s": 0.1, "wavelength_nm": 700},
      "optics": {"psf_field": [
        {"field_radius": 0, "psf": {"type": "airy", "central_obscuration": 0.3}},
        {"field_radius": 1, "psf": {"type": "gaussian_sum", "components": [
           {"weight": 9, "sigma_px": 0.5}, {"weight": 1, "sigma_px": 3}]}}]})");
  ASSERT_EQ(field.optics.psf.size(), 2u);
  const PsfDesc& airy = field.optics.psf[0].psf;
  EXPECT_DOUBLE_EQ(airy.aperture_diameter_m, 0.02);
  EXPECT_DOUBLE_EQ(airy.wavelength_nm, 700);
  EXPECT_DOUBLE_EQ(airy.central_obscuration, 0.3);
  EXPECT_DOUBLE_EQ(field.optics.psf[1].psf.gaussians.at(0).weight, 0.9);
  const SceneDesc again = ReadScene(SceneToJson(field), "again.json");
  ASSERT_EQ(again.optics.psf.size(), 2u);
  EXPECT_DOUBLE_EQ(again.optics.psf[1].field_radius, 1.0);
  EXPECT_DOUBLE_EQ(again.optics.psf[0].psf.aperture_diameter_m, 0.02);
  EXPECT_DOUBLE_EQ(again.optics.psf[1].psf.gaussians.at(1).sigma_px, 3.0);
}

TEST(PsfConfig, ErrorsNameTheField) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("optics": {"psf": {"type": "lorentz"}})", "/optics/psf/type"},
      {R"("optics": {"psf": {"type": "gaussian", "sigma_px": -1}})", "/optics/psf/sigma_px"},
      {R"("optics": {"psf": {"type": "gaussian", "sigma": 1}})", "/optics/psf/sigma"},
      {R"("optics": {"psf": {"type": "airy", "wavelength_nm": 550}})",
       "/optics/psf/aperture_diameter_m"},
      {R"("optics": {"psf": {"type": "airy", "aperture_diameter_m": 0.1, "wavelength_nm": 550,
          "central_obscuration": 1}})",
       "/optics/psf/central_obscuration"},
      {R"("optics": {"psf": {"type": "image", "file": "no/such/psf.png"}})", "/optics/psf/file"},
      {R"("optics": {"psf_field": [{"field_radius": 0.5, "psf": {"type": "gaussian"}},
          {"field_radius": 0.5, "psf": {"type": "gaussian"}}]})",
       "/optics/psf_field/1/field_radius"},
      {R"("optics": {})", "/optics"},
  };
  for (const auto& [fragment, path] : cases) {
    try {
      SceneWith(fragment);
      ADD_FAILURE() << fragment;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.json_path(), path) << e.what();
    }
  }
}

// ---- through the renderer --------------------------------------------------------------------

TEST(Psf, RendererSpreadsTheRadianceAndKeepsItsEnergy) {
  Renderer renderer(2);
  renderer.AddBody(
      std::make_shared<const TriangleMesh>(MakeGeodesicSphere(20, 1.0)), ReflectanceDesc{}, 1);
  SceneDesc scene;
  scene.camera = CameraModel::FromFieldOfView(96, 96, 0.2);
  GeometrySample sample;
  sample.camera.position_m = Eigen::Vector3d(0, 0, -20);
  sample.bodies.push_back(Pose{});
  sample.sun.direction = Eigen::Vector3d(0.3, 0, -1).normalized();
  const cv::Mat sharp = renderer.Render(scene, sample).radiance;
  scene.optics = Uniform(Gaussian(1.5));
  const cv::Mat spread = renderer.Render(scene, sample).radiance;
  EXPECT_NEAR(cv::sum(spread)[0] / cv::sum(sharp)[0], 1.0, 1e-5);
  double sharp_max = 0, spread_max = 0;
  cv::minMaxLoc(sharp, nullptr, &sharp_max);
  cv::minMaxLoc(spread, nullptr, &spread_max);
  EXPECT_LT(spread_max, sharp_max);
  // Exactly the operator applied to the sharp frame.
  const cv::Mat expected = PsfOperator(scene.optics, scene.camera).Apply(sharp);
  EXPECT_EQ(cv::norm(spread, expected, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace celestim
