// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Fitted photometry recovers the parameters of frames made with known ones: a sphere rendered
// with a Minnaert surface, spread by a Gaussian PSF and given a gain and an offset (the truth
// goes through the renderer and the PSF operator, not through the fit's own forward model);
// noise-free within 1e-4, with sensor noise and 12-bit quantisation within 2 %. On the real
// NavCam frame the fit converges from the sweep's best model and lowers the residual.

#include "mission/fit.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/errors.h"
#include "core/frames.h"
#include "mission/observation.h"
#include "render/psf.h"
#include "render/scene_builder.h"
#include "tests/mission/test_support.h"

namespace celestim {
namespace {

constexpr double kTrueK0 = 0.72, kTrueSigma = 1.2, kTrueGain = 0.8, kTrueOffset = 0.02;

ReflectanceDesc Minnaert(double k0) {
  return {"minnaert", {{"albedo", 0.1}, {"k0", k0}, {"beta", 0.0}, {"gamma", 0.0}, {"delta", 0.0}}};
}

// A 100 m sphere (smooth normals) 450 m away at 50° phase, 96 × 96 px.
RenderJob SphereJob() {
  RenderJob job;
  job.scene.camera = CameraModel::FromFieldOfView(96, 96, 35.0 * std::numbers::pi / 180);
  BodyDesc body;
  body.name = "sphere";
  body.shape.kind = ShapeDesc::Kind::kSphere;
  body.shape.sphere_radius_m = 100.0;
  body.shape.sphere_frequency = 48;
  body.shape.smooth_normals = true;
  body.material = Minnaert(kTrueK0);
  job.bodies.push_back(body);
  GeometrySample s;
  s.bodies.push_back(Pose{});
  s.camera.position_m = {0.0, 0.0, 450.0};
  s.camera.orientation =
      LookAt(s.camera.position_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  const double phase = 50.0 * std::numbers::pi / 180;
  s.sun.direction = Eigen::Vector3d(std::sin(phase), 0.0, std::cos(phase));
  job.geometry.samples.push_back(s);
  return job;
}

// The frame on [0, 1]: render → PSF → gain and offset (the default full scale is E/π).
cv::Mat TrueFrame(const RenderJob& job) {
  const std::unique_ptr<Renderer> renderer = BuildRenderer(job, 2);
  const cv::Mat radiance = renderer->Render(job.scene, job.geometry.samples[0]).radiance;
  PsfDesc psf;
  psf.kind = PsfDesc::Kind::kGaussian;
  psf.gaussians.emplace_back(1.0, kTrueSigma);
  OpticsDesc optics;
  optics.psf.emplace_back(0.0, psf);
  const cv::Mat spread = PsfOperator(optics, job.scene.camera).Apply(radiance);
  cv::Mat unit;
  spread.convertTo(unit, CV_64F, kTrueGain / job.scene.RadianceFullScale(), kTrueOffset);
  return unit;
}

FitOptions StartFarFromTheTruth() {
  FitOptions options;
  options.model = Minnaert(0.45);
  options.fixed_parameters = {"beta", "gamma", "delta", "b"};
  options.scale_start = 0;  // from the means
  options.psf_sigma_start_px = 0.6;
  options.num_threads = 2;
  return options;
}

TEST(FitPhotometry, RecoversKnownParametersOfANoiseFreeFrame) {
  const RenderJob job = SphereJob();
  const cv::Mat frame = TrueFrame(job);
  const FitResult fit = FitPhotometry(job, frame, StartFarFromTheTruth());
  EXPECT_TRUE(fit.converged) << fit.status;
  EXPECT_NEAR(fit.Parameter("k0").value, kTrueK0, 1e-4);
  EXPECT_NEAR(fit.psf_sigma_px, kTrueSigma, 1e-4);
  EXPECT_NEAR(fit.scale, kTrueGain, 1e-4);
  EXPECT_NEAR(fit.offset, kTrueOffset, 1e-4);
  EXPECT_LT(fit.rms, 1e-5);
  EXPECT_GT(fit.rms_start, 100 * fit.rms);
  EXPECT_DOUBLE_EQ(fit.model.Parameter("k0"), fit.Parameter("k0").value);
}

TEST(FitPhotometry, RecoversKnownParametersWithinTwoPercentUnderSensorNoise) {
  const RenderJob job = SphereJob();
  cv::Mat frame = TrueFrame(job);
  cv::Mat noise(frame.size(), CV_64F);
  cv::RNG rng(12345);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.004);
  frame += noise;
  // 12-bit quantisation.
  frame = cv::min(cv::max(frame, 0.0), 1.0);
  frame.convertTo(frame, CV_16U, 4095.0);
  frame.convertTo(frame, CV_64F, 1.0 / 4095.0);
  const FitResult fit = FitPhotometry(job, frame, StartFarFromTheTruth());
  EXPECT_TRUE(fit.converged) << fit.status;
  EXPECT_NEAR(fit.Parameter("k0").value / kTrueK0, 1.0, 0.02);
  EXPECT_NEAR(fit.psf_sigma_px / kTrueSigma, 1.0, 0.02);
  EXPECT_NEAR(fit.scale / kTrueGain, 1.0, 0.02);
  EXPECT_NEAR(fit.offset / kTrueOffset, 1.0, 0.02);
  // The residual is the noise (σ 0.004 plus quantisation), and the uncertainties cover the error.
  EXPECT_NEAR(fit.rms, 0.004, 0.0005);
  const FittedParameter& k0 = fit.Parameter("k0");
  EXPECT_GT(k0.uncertainty, 0);
  EXPECT_LT(std::abs(k0.value - kTrueK0), 5 * k0.uncertainty + 1e-6);
}

TEST(FitPhotometry, RecoversAnImageShift) {
  // The truth is rendered with the principal point moved by (1.5, −0.75) px: the image of a
  // pinhole camera moves by exactly that, without any interpolation.
  const RenderJob job = SphereJob();
  RenderJob moved = job;
  const CameraModel& c = job.scene.camera;
  moved.scene.camera =
      CameraModel(c.width(), c.height(), c.fx(), c.fy(), c.cx() + 1.5, c.cy() - 0.75);
  // Both sides average each pixel (16 samples; angle maps at 4 × the resolution), so that the
  // limb is an area-weighted edge that moves smoothly with the shift.
  moved.scene.render.samples_per_pixel = 16;
  const cv::Mat shifted = TrueFrame(moved);
  FitOptions options = StartFarFromTheTruth();
  options.fit_shift = true;
  options.supersampling = 4;
  const FitResult fit = FitPhotometry(job, shifted, options);
  EXPECT_TRUE(fit.converged) << fit.status;
  EXPECT_NEAR(fit.shift_x_px, 1.5, 0.03);
  EXPECT_NEAR(fit.shift_y_px, -0.75, 0.03);
  EXPECT_NEAR(fit.Parameter("k0").value / kTrueK0, 1.0, 0.01);
}

TEST(FitPhotometry, BadOptionsAreRefused) {
  const RenderJob job = SphereJob();
  const cv::Mat frame = TrueFrame(job);
  FitOptions options = StartFarFromTheTruth();
  options.fixed_parameters = {"no_such_parameter"};
  EXPECT_THROW(FitPhotometry(job, frame, options), InputError);
  EXPECT_THROW(FitPhotometry(job, frame(cv::Rect(0, 0, 50, 50)), StartFarFromTheTruth()),
               InputError);
  options = StartFarFromTheTruth();
  options.model.model = "phong";
  EXPECT_THROW(FitPhotometry(job, frame, options), InputError);
}

TEST(FitPhotometry, WritesTheFittedFilesAndMosaic) {
  const RenderJob job = SphereJob();
  const cv::Mat frame = TrueFrame(job);
  const FitResult fit = FitPhotometry(job, frame, StartFarFromTheTruth());
  testing_support::ScratchDir dir;
  WriteFit(fit, job, frame, dir.File("fit"));
  for (const char* name : {"fit.json", "body.json", "scene.json", "fit.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.File(std::string("fit/") + name))) << name;
  }
}

// The real NavCam frame: from the sweep's best model (lunar_lambert, bin 8), the fit converges
// and lowers the residual.
TEST(FitPhotometry, ConvergesOnTheRealNavCamFrame) {
  const std::string data = std::string(CELESTIM_SHARED_DIR) + "/data/bennu";
  const std::string cube = data + "/tagcams/20200303T213031S138_ncm_L0-reduced.cub";
  if (!std::filesystem::exists(cube)) GTEST_SKIP() << "no shared data at " << data;
  const MissionImage image = ReadMissionImage(cube);
  ImportOptions import;
  import.shape_file = data + "/bennu-osiris2019.ply";
  const ImportedScene scene = ImportScene(image, import);
  FitOptions options;
  options.model = {"lunar_lambert", {{"albedo", 0.10}}};
  options.fixed_parameters = {"l2", "l3", "beta", "gamma", "delta"};
  options.scale_start = 0;
  options.supersampling = 2;
  options.bin_factor = 2;
  options.fit_shift = true;
  options.num_threads = 2;
  const FitResult fit = FitPhotometry(scene.job, CameraViewImage(image, UnitImage(image)), options);
  EXPECT_TRUE(fit.converged) << fit.status;
  EXPECT_LT(fit.rms, fit.rms_start);
  EXPECT_GT(fit.psf_sigma_px, 0.0);
  EXPECT_LT(fit.psf_sigma_px, 5.0);
  EXPECT_LT(std::hypot(fit.shift_x_px, fit.shift_y_px), 4.0);
}

}  // namespace
}  // namespace celestim
