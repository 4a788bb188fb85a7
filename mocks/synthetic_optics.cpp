// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/synthetic_optics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

constexpr double kPlanck = 6.62607015e-34;     // J s
constexpr double kSpeedOfLight = 299792458.0;  // m/s
constexpr double kDegree = std::numbers::pi / 180.0;

bool Positive(double v) { return std::isfinite(v) && v > 0; }

void Require(bool ok, const std::string& message) {
  if (!ok) throw InputError("synthetic optics: " + message);
}

// Rz(roll) · Ry(yaw) · Rx(pitch).
Eigen::Matrix3d EulerZyx(double x_rad, double y_rad, double z_rad) {
  return (Eigen::AngleAxisd(z_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(y_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(x_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Radial factor 1 + k1 r² + k2 r⁴ of the collimator.
double RadialFactor(const CollimatorOptions& c, double r2) { return 1 + r2 * (c.k1 + r2 * c.k2); }

// x_n with x_n · RadialFactor(|x_n|²) = x_d, by Newton's method on the radius.
Eigen::Vector2d UndistortCollimator(const CollimatorOptions& c, const Eigen::Vector2d& x_d) {
  if (c.k1 == 0 && c.k2 == 0) return x_d;
  const double rd = x_d.norm();
  if (rd == 0) return x_d;
  double r = rd;
  for (int i = 0; i < 30; ++i) {
    const double r2 = r * r;
    const double f = r * RadialFactor(c, r2) - rd;
    const double df = 1 + 3 * c.k1 * r2 + 5 * c.k2 * r2 * r2;
    const double step = f / df;
    r -= step;
    if (std::abs(step) < 1e-16) break;
  }
  return x_d * (r / rd);
}

// ∫ over [a, b] of a unit-area box of width w convolved with a Gaussian of σ (σ may be 0).
double BoxGaussianIntegral(double a, double b, double w, double sigma) {
  if (sigma <= 0) return std::max(0.0, std::min(b, 0.5 * w) - std::max(a, -0.5 * w)) / w;
  // Mean over the box of the Gaussian's mass in [a, b] (midpoint rule).
  constexpr int kSteps = 64;
  double sum = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double t = -0.5 * w + (i + 0.5) * w / kSteps;
    const double scale = 1.0 / (sigma * std::numbers::sqrt2);
    sum += 0.5 * (std::erfc((a - t) * scale) - std::erfc((b - t) * scale));
  }
  return sum / kSteps;
}

// Separable 1-D kernel on the radiance samples for a footprint of `width` samples and a
// Gaussian PSF of `sigma` samples.
cv::Mat FootprintKernel(double width, double sigma) {
  const int half = static_cast<int>(std::ceil(0.5 * width + 3 * sigma)) + 1;
  cv::Mat kernel(2 * half + 1, 1, CV_32FC1);
  double total = 0;
  std::vector<double> values(kernel.rows);
  for (int i = -half; i <= half; ++i) {
    values[i + half] = BoxGaussianIntegral(i - 0.5, i + 0.5, width, sigma);
    total += values[i + half];
  }
  for (int i = 0; i < kernel.rows; ++i) kernel.at<float>(i) = static_cast<float>(values[i] / total);
  return kernel;
}

MockDisplayOptions ParseScreen(const JsonReader& j) {
  MockDisplayOptions s;
  s.width_px = j.IntOr("width_px", s.width_px);
  s.height_px = j.IntOr("height_px", s.height_px);
  s.bit_depth = j.IntOr("bit_depth", s.bit_depth);
  s.pixel_pitch_um = j.NumberOr("pixel_pitch_um", s.pixel_pitch_um);
  s.gamma = j.NumberOr("gamma", s.gamma);
  s.black_luminance_cd_m2 = j.NumberOr("black_luminance_cd_m2", s.black_luminance_cd_m2);
  s.peak_luminance_cd_m2 = j.NumberOr("peak_luminance_cd_m2", s.peak_luminance_cd_m2);
  s.fill_factor = j.NumberOr("fill_factor", s.fill_factor);
  s.luminous_efficacy_lm_per_w =
      j.NumberOr("luminous_efficacy_lm_per_w", s.luminous_efficacy_lm_per_w);
  s.oversampling = j.IntOr("oversampling", s.oversampling);
  s.refresh_hz = j.NumberOr("refresh_hz", s.refresh_hz);
  j.CheckAllKeysRead();
  return s;
}

CollimatorOptions ParseCollimator(const JsonReader& j) {
  CollimatorOptions c;
  c.focal_length_mm = j.NumberOr("focal_length_mm", c.focal_length_mm);
  c.k1 = j.NumberOr("k1", c.k1);
  c.k2 = j.NumberOr("k2", c.k2);
  c.defocus_sigma_px = j.NumberOr("defocus_sigma_px", c.defocus_sigma_px);
  c.vignetting_cos_power = j.NumberOr("vignetting_cos_power", c.vignetting_cos_power);
  j.CheckAllKeysRead();
  return c;
}

MisalignmentOptions ParseMisalignment(const JsonReader& j) {
  MisalignmentOptions m;
  m.tilt_x_rad = j.NumberOr("tilt_x_deg", 0) * kDegree;
  m.tilt_y_rad = j.NumberOr("tilt_y_deg", 0) * kDegree;
  m.roll_rad = j.NumberOr("roll_deg", 0) * kDegree;
  m.decentre_x_mm = j.NumberOr("decentre_x_mm", 0);
  m.decentre_y_mm = j.NumberOr("decentre_y_mm", 0);
  j.CheckAllKeysRead();
  return m;
}

void ParseCamera(const JsonReader& j, SyntheticOpticsOptions& o) {
  const int width = j.IntOr("width_px", 1024);
  const int height = j.IntOr("height_px", 1024);
  if (width < 8 || height < 8 || width > 16384 || height > 16384) {
    j.Fail("camera size " + std::to_string(width) + "x" + std::to_string(height) +
           " is not 8 … 16384 pixels a side");
  }
  o.pixel_size_um = j.NumberOr("pixel_size_um", o.pixel_size_um);
  if (!Positive(o.pixel_size_um)) j.FailMember("pixel_size_um", "must be > 0");
  const double focal_mm = j.NumberOr("focal_length_mm", 50.7);
  if (!Positive(focal_mm)) j.FailMember("focal_length_mm", "must be > 0");
  const double f_px = focal_mm * 1e3 / o.pixel_size_um;
  const double fx = j.NumberOr("fx_px", f_px), fy = j.NumberOr("fy_px", f_px);
  double cx = 0.5 * width, cy = 0.5 * height;
  if (auto pp = j.OptionalChild("principal_point_px")) {
    const std::vector<double> v = pp->AsNumbers(2);
    cx = v[0];
    cy = v[1];
  }
  BrownConrady d;
  if (auto dj = j.OptionalChild("distortion")) {
    d.k1 = dj->NumberOr("k1", 0);
    d.k2 = dj->NumberOr("k2", 0);
    d.k3 = dj->NumberOr("k3", 0);
    d.p1 = dj->NumberOr("p1", 0);
    d.p2 = dj->NumberOr("p2", 0);
    dj->CheckAllKeysRead();
  }
  o.camera_serial = j.StringOr("serial", o.camera_serial);
  j.CheckAllKeysRead();
  o.camera = CameraModel(width, height, fx, fy, cx, cy, d);
}

LensRadiometry ParseLens(const JsonReader& j) {
  LensRadiometry l;
  l.f_number = j.NumberOr("f_number", l.f_number);
  l.transmission = j.NumberOr("transmission", l.transmission);
  l.wavelength_nm = j.NumberOr("wavelength_nm", l.wavelength_nm);
  j.CheckAllKeysRead();
  return l;
}

void ParseSensor(const JsonReader& j, SyntheticOpticsOptions& o) {
  EmvaSensorOptions& s = o.sensor;
  s.exposure_s = j.NumberOr("exposure_s", s.exposure_s);
  s.quantum_efficiency = j.NumberOr("quantum_efficiency", s.quantum_efficiency);
  s.gain_dn_per_e = j.NumberOr("gain_dn_per_e", s.gain_dn_per_e);
  s.dark_noise_e = j.NumberOr("dark_noise_e", s.dark_noise_e);
  s.dark_offset_dn = j.NumberOr("dark_offset_dn", s.dark_offset_dn);
  s.dark_current_e_per_s = j.NumberOr("dark_current_e_per_s", s.dark_current_e_per_s);
  s.full_well_e = j.NumberOr("full_well_e", s.full_well_e);
  s.bit_depth = j.IntOr("bit_depth", s.bit_depth);
  s.prnu_percent = j.NumberOr("prnu_percent", s.prnu_percent);
  s.dsnu_e = j.NumberOr("dsnu_e", s.dsnu_e);
  s.camera_seed = static_cast<std::uint64_t>(j.IntOr("camera_seed", 0));
  o.noise = j.BoolOr("noise", o.noise);
  j.CheckAllKeysRead();
}

SyntheticOpticsOptions ParseRoot(const JsonReader& root) {
  SyntheticOpticsOptions o;
  o.sensor.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  o.sensor.quantum_efficiency = 0.6;
  o.sensor.gain_dn_per_e = 0.2;
  o.sensor.exposure_s = 1e-3;
  if (auto j = root.OptionalChild("screen")) o.screen = ParseScreen(*j);
  if (auto j = root.OptionalChild("collimator")) o.collimator = ParseCollimator(*j);
  if (auto j = root.OptionalChild("misalignment")) o.misalignment = ParseMisalignment(*j);
  if (auto j = root.OptionalChild("camera")) ParseCamera(*j, o);
  if (auto j = root.OptionalChild("lens")) o.lens = ParseLens(*j);
  if (auto j = root.OptionalChild("sensor")) ParseSensor(*j, o);
  root.CheckAllKeysRead();
  try {
    o.Check();
  } catch (const InputError& e) {
    root.Fail(e.what());
  }
  return o;
}

}  // namespace

Eigen::Matrix3d MisalignmentOptions::Rotation() const {
  return EulerZyx(tilt_x_rad, tilt_y_rad, roll_rad);
}

Eigen::Matrix3d MountAttitude::Rotation() const { return EulerZyx(pitch_rad, yaw_rad, roll_rad); }

void SyntheticOpticsOptions::Check() const {
  screen.Check();
  Require(Positive(collimator.focal_length_mm), "collimator focal length must be > 0 mm");
  Require(std::isfinite(collimator.k1) && std::isfinite(collimator.k2),
          "collimator distortion must be finite");
  Require(std::isfinite(collimator.defocus_sigma_px) && collimator.defocus_sigma_px >= 0 &&
              collimator.defocus_sigma_px <= 50,
          "collimator defocus_sigma_px must be in [0, 50] screen pixels, not " +
              std::to_string(collimator.defocus_sigma_px));
  Require(std::isfinite(collimator.vignetting_cos_power) && collimator.vignetting_cos_power >= 0,
          "vignetting_cos_power must be ≥ 0");
  Require(std::abs(misalignment.tilt_x_rad) < 0.5 && std::abs(misalignment.tilt_y_rad) < 0.5 &&
              std::abs(misalignment.roll_rad) < std::numbers::pi,
          "misalignment tilts must be below 28.6° and roll below 180°");
  Require(Positive(pixel_size_um), "camera pixel_size_um must be > 0");
  Require(Positive(lens.f_number) && Positive(lens.transmission) && lens.transmission <= 1 &&
              Positive(lens.wavelength_nm),
          "lens needs f_number > 0, transmission in (0, 1] and wavelength_nm > 0");
  Require(sensor.input_unit == EmvaSensorOptions::InputUnit::kPhotons,
          "the sensor of the synthetic optics takes photons");
  sensor.Check();
}

SyntheticOpticsOptions LoadSyntheticOptics(const std::string& path) {
  const nlohmann::json json = ParseJsonFile(path);
  return ParseRoot(JsonReader(json, path));
}

SyntheticOpticsOptions ParseSyntheticOptics(const std::string& json_text,
                                            const std::string& source_name) {
  const nlohmann::json json = ParseJsonText(json_text, source_name);
  return ParseRoot(JsonReader(json, source_name));
}

SyntheticOptics::SyntheticOptics(const SyntheticOpticsOptions& options) : options_(options) {
  options_.Check();
  const CameraModel& cam = options_.camera;
  pixel_rays_.create(cam.height(), cam.width(), CV_64FC3);
  cv::parallel_for_(cv::Range(0, cam.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      cv::Vec3d* out = pixel_rays_.ptr<cv::Vec3d>(v);
      for (int u = 0; u < cam.width(); ++u) {
        const Eigen::Vector3d ray = cam.Unproject({u + 0.5, v + 0.5});
        out[u] = cv::Vec3d(ray.x(), ray.y(), ray.z());
      }
    }
  });
  SetMount({});
}

Eigen::Vector3d SyntheticOptics::PixelRay(int u, int v) const {
  const cv::Vec3d& ray = pixel_rays_.ptr<cv::Vec3d>(v)[u];
  return {ray[0], ray[1], ray[2]};
}

void SyntheticOptics::SetMount(const MountAttitude& mount) {
  mount_ = mount;
  prepared_oversampling_ = 0;
  const CameraModel& cam = options_.camera;
  vignetting_.create(cam.height(), cam.width(), CV_32FC1);
  const Eigen::Matrix3d collimator_from_camera = CameraFromCollimator().transpose();
  const double power = options_.collimator.vignetting_cos_power;
  cv::parallel_for_(cv::Range(0, cam.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      float* out = vignetting_.ptr<float>(v);
      for (int u = 0; u < cam.width(); ++u) {
        const Eigen::Vector3d d = collimator_from_camera * PixelRay(u, v);
        const double cos_theta = d.z() / d.norm();
        out[u] = static_cast<float>(power == 0 ? 1.0 : std::pow(std::max(cos_theta, 0.0), power));
      }
    }
  });
}

Eigen::Matrix3d SyntheticOptics::CameraFromCollimator() const {
  return mount_.Rotation() * options_.misalignment.Rotation();
}

Eigen::Vector3d SyntheticOptics::ScreenDirection(const Eigen::Vector2d& screen_px) const {
  const MockDisplayOptions& s = options_.screen;
  const double pitch_mm = s.pixel_pitch_um * 1e-3;
  const Eigen::Vector2d p_mm((screen_px.x() - 0.5 * s.width_px) * pitch_mm,
                             (screen_px.y() - 0.5 * s.height_px) * pitch_mm);
  const Eigen::Vector2d x_n = (p_mm - Eigen::Vector2d(options_.misalignment.decentre_x_mm,
                                                      options_.misalignment.decentre_y_mm)) /
                              options_.collimator.focal_length_mm;
  const Eigen::Vector2d x_d = x_n * RadialFactor(options_.collimator, x_n.squaredNorm());
  return Eigen::Vector3d(x_d.x(), x_d.y(), 1.0).normalized();
}

std::optional<Eigen::Vector2d> SyntheticOptics::ScreenToCamera(
    const Eigen::Vector2d& screen_px) const {
  return options_.camera.Project(CameraFromCollimator() * ScreenDirection(screen_px));
}

Eigen::Vector2d SyntheticOptics::CameraToScreen(const Eigen::Vector2d& camera_px) const {
  return ScreenFromCameraRay(CameraFromCollimator().transpose(),
                             options_.camera.Unproject(camera_px));
}

Eigen::Vector2d SyntheticOptics::ScreenFromCameraRay(const Eigen::Matrix3d& collimator_from_camera,
                                                     const Eigen::Vector3d& ray) const {
  const Eigen::Vector3d d = collimator_from_camera * ray;
  const Eigen::Vector2d x_n = UndistortCollimator(options_.collimator, d.head<2>() / d.z());
  const MockDisplayOptions& s = options_.screen;
  const double pitch_mm = s.pixel_pitch_um * 1e-3;
  const Eigen::Vector2d p_mm =
      x_n * options_.collimator.focal_length_mm +
      Eigen::Vector2d(options_.misalignment.decentre_x_mm, options_.misalignment.decentre_y_mm);
  return {p_mm.x() / pitch_mm + 0.5 * s.width_px, p_mm.y() / pitch_mm + 0.5 * s.height_px};
}

double SyntheticOptics::ScreenPixelsPerCameraPixel() const {
  const Eigen::Vector2d c(0.5 * options_.camera.width(), 0.5 * options_.camera.height());
  const Eigen::Vector2d dx =
      CameraToScreen(c + Eigen::Vector2d(0.5, 0)) - CameraToScreen(c - Eigen::Vector2d(0.5, 0));
  const Eigen::Vector2d dy =
      CameraToScreen(c + Eigen::Vector2d(0, 0.5)) - CameraToScreen(c - Eigen::Vector2d(0, 0.5));
  return std::sqrt(dx.norm() * dy.norm());
}

double SyntheticOptics::PhotonsPerRadiance(double exposure_s) const {
  const LensRadiometry& l = options_.lens;
  const double irradiance_per_radiance =
      l.transmission * std::numbers::pi / (4 * l.f_number * l.f_number);
  const double area_m2 = std::pow(options_.pixel_size_um * 1e-6, 2);
  const double photon_energy_j = kPlanck * kSpeedOfLight / (l.wavelength_nm * 1e-9);
  return irradiance_per_radiance * area_m2 * exposure_s / photon_energy_j;
}

void SyntheticOptics::PrepareMaps(cv::Size radiance_size, int oversampling) const {
  if (radiance_size == prepared_size_ && oversampling == prepared_oversampling_) return;
  const CameraModel& cam = options_.camera;
  map_x_.create(cam.height(), cam.width(), CV_32FC1);
  map_y_.create(cam.height(), cam.width(), CV_32FC1);
  const double k = oversampling;
  const Eigen::Matrix3d collimator_from_camera = CameraFromCollimator().transpose();
  cv::parallel_for_(cv::Range(0, cam.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      float* mx = map_x_.ptr<float>(v);
      float* my = map_y_.ptr<float>(v);
      for (int u = 0; u < cam.width(); ++u) {
        // = CameraToScreen({u + 0.5, v + 0.5}), with the cached ray and rotation.
        const Eigen::Vector2d s = ScreenFromCameraRay(collimator_from_camera, PixelRay(u, v));
        // Sample j covers [j, j + 1) / k screen pixels; its centre is index j for the sampler.
        mx[u] = static_cast<float>(s.x() * k - 0.5);
        my[u] = static_cast<float>(s.y() * k - 0.5);
      }
    }
  });
  // Footprint of a camera pixel on the screen along each screen axis at the image centre.
  const Eigen::Vector2d c(0.5 * cam.width(), 0.5 * cam.height());
  const Eigen::Vector2d du =
      CameraToScreen(c + Eigen::Vector2d(0.5, 0)) - CameraToScreen(c - Eigen::Vector2d(0.5, 0));
  const Eigen::Vector2d dv =
      CameraToScreen(c + Eigen::Vector2d(0, 0.5)) - CameraToScreen(c - Eigen::Vector2d(0, 0.5));
  const double width_x = std::hypot(du.x(), dv.x());
  const double width_y = std::hypot(du.y(), dv.y());
  const double sigma = options_.collimator.defocus_sigma_px * k;
  kernel_x_ = FootprintKernel(width_x * k, sigma);
  kernel_y_ = FootprintKernel(width_y * k, sigma);
  prepared_size_ = radiance_size;
  prepared_oversampling_ = oversampling;
}

cv::Mat SyntheticOptics::Photons(const cv::Mat& radiance,
                                 int oversampling,
                                 double exposure_s) const {
  if (radiance.type() != CV_32FC1 || radiance.empty()) {
    throw InputError("synthetic optics: the radiance screen must be a non-empty CV_32FC1 image");
  }
  PrepareMaps(radiance.size(), oversampling);
  cv::Mat filtered;
  cv::sepFilter2D(
      radiance, filtered, CV_32F, kernel_x_, kernel_y_, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  const float scale = static_cast<float>(PhotonsPerRadiance(exposure_s));
  const CameraModel& cam = options_.camera;
  cv::Mat photons(cam.height(), cam.width(), CV_32FC1);
  const int w = filtered.cols, h = filtered.rows;
  cv::parallel_for_(cv::Range(0, cam.height()), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* mx = map_x_.ptr<float>(v);
      const float* my = map_y_.ptr<float>(v);
      const float* gain = vignetting_.ptr<float>(v);
      float* out = photons.ptr<float>(v);
      for (int u = 0; u < cam.width(); ++u) {
        // Exact bilinear interpolation, zero outside the screen.
        const float x = mx[u], y = my[u];
        const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
        const float fx = x - x0, fy = y - y0;
        auto at = [&](int xi, int yi) {
          return (xi < 0 || yi < 0 || xi >= w || yi >= h) ? 0.f : filtered.ptr<float>(yi)[xi];
        };
        const float top = at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx;
        const float bottom = at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx;
        out[u] = (top * (1 - fy) + bottom * fy) * gain[u] * scale;
      }
    }
  });
  return photons;
}

cv::Mat SensorFrame(const cv::Mat& photons,
                    const EmvaSensorOptions& sensor,
                    bool noise,
                    const SensorFixedPatterns& patterns,
                    std::uint64_t frame_seed) {
  if (noise) return SimulateSensorFrame(photons, sensor, patterns, frame_seed);
  // Mean signal: DN = round(μ_y,0 + K (η photons + μ_I t)), clipped at the full well and the ADC.
  const double qe =
      sensor.input_unit == EmvaSensorOptions::InputUnit::kPhotons ? sensor.quantum_efficiency : 1.0;
  const double dark_e = sensor.dark_current_e_per_s * sensor.exposure_s;
  const double max_dn = sensor.MaxDn();
  cv::Mat out(photons.size(), sensor.OutputType());
  for (int r = 0; r < photons.rows; ++r) {
    const float* in = photons.ptr<float>(r);
    for (int c = 0; c < photons.cols; ++c) {
      const double e = std::min(std::max(0.0, in[c] * qe) + dark_e, sensor.full_well_e);
      const double dn =
          std::clamp(std::round(sensor.dark_offset_dn + sensor.gain_dn_per_e * e), 0.0, max_dn);
      if (out.depth() == CV_8U) {
        out.ptr<std::uint8_t>(r)[c] = static_cast<std::uint8_t>(dn);
      } else {
        out.ptr<std::uint16_t>(r)[c] = static_cast<std::uint16_t>(dn);
      }
    }
  }
  return out;
}

}  // namespace celestim
