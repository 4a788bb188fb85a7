// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/geometric.h"

#include "calibration/plot_axes.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"

namespace celestim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Levenberg–Marquardt with a forward-difference Jacobian: small problems (≤ 20 parameters).
// Only the parameters listed in `free` move (all when empty).
template <typename ResidualFunction>
Eigen::VectorXd LevenbergMarquardt(const ResidualFunction& residuals,
                                   Eigen::VectorXd p,
                                   std::vector<int> free = {}) {
  if (free.empty()) {
    for (int i = 0; i < p.size(); ++i) free.push_back(i);
  }
  double lambda = 1e-3;
  Eigen::VectorXd r = residuals(p);
  double cost = r.squaredNorm();
  for (int iteration = 0; iteration < 100; ++iteration) {
    Eigen::MatrixXd jacobian(r.size(), static_cast<int>(free.size()));
    for (std::size_t j = 0; j < free.size(); ++j) {
      const int i = free[j];
      Eigen::VectorXd q = p;
      const double h = 1e-7 * std::max(1.0, std::abs(p[i]));
      q[i] += h;
      jacobian.col(static_cast<int>(j)) = (residuals(q) - r) / h;
    }
    const Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
    const Eigen::VectorXd jtr = jacobian.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
      const Eigen::VectorXd step = a.ldlt().solve(-jtr);
      Eigen::VectorXd candidate = p;
      for (std::size_t j = 0; j < free.size(); ++j) candidate[free[j]] += step[static_cast<int>(j)];
      const Eigen::VectorXd rc = residuals(candidate);
      if (rc.squaredNorm() < cost) {
        const double gain = cost - rc.squaredNorm();
        p = candidate;
        r = rc;
        cost = rc.squaredNorm();
        lambda = std::max(lambda / 3, 1e-12);
        improved = true;
        if (gain < 1e-14 * (1 + cost)) return p;
      } else {
        lambda *= 4;
      }
    }
    if (!improved) break;
  }
  return p;
}

Eigen::Vector2d Tangent(const ParametricMapping& m, const Eigen::Vector2d& screen_px) {
  const Eigen::Vector2d t = (screen_px - m.screen_centre_px) / m.screen_focal_px;
  return t * (1 + t.squaredNorm() * (m.kc1 + t.squaredNorm() * m.kc2));
}

Residuals Summarise(const std::vector<double>& errors) {
  Residuals r;
  double sum = 0;
  for (double e : errors) {
    sum += e * e;
    r.max_px = std::max(r.max_px, e);
  }
  r.count = static_cast<int>(errors.size());
  r.rms_px = errors.empty() ? 0 : std::sqrt(sum / errors.size());
  return r;
}

double Bilinear(const cv::Mat& map, double x, double y) {
  // x, y in map pixel coordinates with centres at +0.5.
  const double fx = x - 0.5, fy = y - 0.5;
  const int x0 = static_cast<int>(std::floor(fx)), y0 = static_cast<int>(std::floor(fy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= map.cols || y0 + 1 >= map.rows) return kNaN;
  const double ax = fx - x0, ay = fy - y0;
  const float* r0 = map.ptr<float>(y0);
  const float* r1 = map.ptr<float>(y0 + 1);
  return (r0[x0] * (1 - ax) + r0[x0 + 1] * ax) * (1 - ay) +
         (r1[x0] * (1 - ax) + r1[x0 + 1] * ax) * ay;
}

ViewCorners Corners(const CharucoDetection& d, const CharucoPattern& pattern) {
  ViewCorners v;
  for (std::size_t i = 0; i < d.ids.size(); ++i) {
    const cv::Point2d s = pattern.CornerOnScreen(d.ids[i]);
    v.screen_px.push_back(s);
    v.camera_px.push_back(d.camera_px[i]);
  }
  return v;
}

}  // namespace

std::optional<Eigen::Vector2d> ParametricMapping::ScreenToCamera(
    const Eigen::Vector2d& screen_px) const {
  const Eigen::Vector2d t = Tangent(*this, screen_px);
  const Eigen::Vector3d x = homography * Eigen::Vector3d(t.x(), t.y(), 1);
  return camera.Project(x);
}

std::optional<Eigen::Vector2d> GeometricCalibration::DenseScreenToCamera(
    const Eigen::Vector2d& screen_px) const {
  const double u = Bilinear(screen_to_camera_x, screen_px.x(), screen_px.y());
  const double v = Bilinear(screen_to_camera_y, screen_px.x(), screen_px.y());
  if (!std::isfinite(u) || !std::isfinite(v)) return std::nullopt;
  return Eigen::Vector2d(u, v);
}

void GeometricOptions::Check() const {
  if (views < 3 || views > 50) {
    throw InputError(
        "geometric calibration needs 3 … 50 views (the intrinsics through a "
        "collimator need the camera turned), not " +
        std::to_string(views));
  }
  if (!(view_angle_rad > 0 && view_angle_rad < 0.5)) {
    throw InputError("view angle must be in (0, 28°)");
  }
  if (frames_per_pattern < 1 || settle_frames < 0) {
    throw InputError("frames per pattern must be ≥ 1 and settle frames ≥ 0");
  }
  if (!(collimator_focal_length_mm > 0) || !(screen_pitch_um > 0)) {
    throw InputError("collimator focal length and screen pitch must be > 0");
  }
  phase.Check();
}

ViewAttitude CalibrationViewAttitude(int view, const GeometricOptions& options) {
  if (view == 0) return {};
  // Around a circle: +pitch and +yaw first (so that 3 views already turn about both axes, which
  // fix fy and fx), then −pitch, −yaw and the diagonals.
  const double a = options.view_angle_rad;
  const int k = (view - 1) % 8;
  static constexpr double kPitch[8] = {1, 0, -1, 0, 0.7071, -0.7071, 0.7071, -0.7071};
  static constexpr double kYaw[8] = {0, 1, 0, -1, 0.7071, -0.7071, -0.7071, 0.7071};
  return {a * kPitch[k], a * kYaw[k]};
}

// One frame; a camera waiting for software triggers is triggered first, so that the frame is
// exposed after the pattern was shown (no settle frames needed).
Frame GrabOne(Camera& camera) {
  if (camera.applied().trigger.mode == TriggerMode::kSoftware) camera.SoftwareTrigger();
  return camera.Grab(2.0);
}

cv::Mat GrabAverage(Camera& camera, int count, int settle) {
  if (!camera.streaming()) camera.Start();
  for (int i = 0; i < settle; ++i) GrabOne(camera);
  cv::Mat sum;
  int got = 0;
  for (int attempt = 0; attempt < count * 3 && got < count; ++attempt) {
    const Frame frame = GrabOne(camera);
    if (frame.status != GrabStatus::kComplete) continue;
    cv::Mat f;
    frame.image.convertTo(f, CV_32F);
    if (sum.empty()) {
      sum = f;
    } else {
      sum += f;
    }
    ++got;
  }
  if (got == 0) throw InputError("camera " + camera.info().id + " gave no complete frame");
  return sum / got;
}

double EstimateIntrinsics(const std::vector<ViewCorners>& views,
                          cv::Size camera_size,
                          const GeometricOptions& options,
                          cv::Size screen_size,
                          CameraModel& camera,
                          std::vector<Eigen::Vector3d>* view_rotations) {
  // Tangent-plane coordinates of the screen from the nominal collimator (see the header).
  const double f_screen_px = options.collimator_focal_length_mm * 1e3 / options.screen_pitch_um;
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const ViewCorners& v : views) {
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> i;
    for (std::size_t k = 0; k < v.screen_px.size(); ++k) {
      o.emplace_back(
          static_cast<float>((v.screen_px[k].x - 0.5 * screen_size.width) / f_screen_px),
          static_cast<float>((v.screen_px[k].y - 0.5 * screen_size.height) / f_screen_px),
          0.f);
      i.emplace_back(static_cast<float>(v.camera_px[k].x - 0.5),
                     static_cast<float>(v.camera_px[k].y - 0.5));
    }
    object.push_back(std::move(o));
    image.push_back(std::move(i));
  }
  // Start from the home view's homography: H · K_scr ≈ K · R (RQ decomposition).
  const cv::Mat h = cv::findHomography(object[0], image[0], 0);
  if (h.empty()) throw InputError("calibration: no homography for the home view");
  cv::Mat k_guess, r_guess;
  cv::RQDecomp3x3(h, k_guess, r_guess);
  k_guess /= k_guess.at<double>(2, 2);
  const double f0 = std::abs(0.5 * (k_guess.at<double>(0, 0) + k_guess.at<double>(1, 1)));
  cv::Mat k = (cv::Mat_<double>(3, 3) << f0,
               0,
               0.5 * camera_size.width - 0.5,
               0,
               f0,
               0.5 * camera_size.height - 0.5,
               0,
               0,
               1);
  cv::Mat dist = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  int flags = cv::CALIB_USE_INTRINSIC_GUESS;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  const double rms = cv::calibrateCamera(
      object,
      image,
      camera_size,
      k,
      dist,
      rvecs,
      tvecs,
      flags,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-15));
  BrownConrady d;
  d.k1 = dist.at<double>(0);
  d.k2 = dist.at<double>(1);
  d.p1 = dist.at<double>(2);
  d.p2 = dist.at<double>(3);
  d.k3 = dist.at<double>(4);
  camera = CameraModel(camera_size.width,
                       camera_size.height,
                       k.at<double>(0, 0),
                       k.at<double>(1, 1),
                       k.at<double>(0, 2) + 0.5,
                       k.at<double>(1, 2) + 0.5,
                       d);
  if (view_rotations) {
    view_rotations->clear();
    for (const cv::Mat& r : rvecs) {
      view_rotations->emplace_back(r.at<double>(0), r.at<double>(1), r.at<double>(2));
    }
  }
  return rms;
}

namespace {

// Parameter layout of the bench adjustment.
enum BenchParameter {
  kFx,
  kFy,
  kCx,
  kCy,
  kK1,
  kK2,
  kP1,
  kP2,
  kK3,
  kScreenFocal,
  kAxisX,
  kAxisY,
  kKc1,
  kKc2,
  kFirstRotation
};

CameraModel CameraOf(const Eigen::VectorXd& q, cv::Size size) {
  BrownConrady d;
  d.k1 = q[kK1];
  d.k2 = q[kK2];
  d.p1 = q[kP1];
  d.p2 = q[kP2];
  d.k3 = q[kK3];
  return CameraModel(size.width, size.height, q[kFx], q[kFy], q[kCx], q[kCy], d);
}

ParametricMapping MappingOf(const Eigen::VectorXd& q, cv::Size size, int view) {
  ParametricMapping m;
  m.camera = CameraOf(q, size);
  m.screen_focal_px = q[kScreenFocal];
  m.screen_centre_px = {q[kAxisX], q[kAxisY]};
  m.kc1 = q[kKc1];
  m.kc2 = q[kKc2];
  const Eigen::Vector3d r = q.segment<3>(kFirstRotation + 3 * view);
  m.homography = r.norm() > 0 ? Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()
                              : Eigen::Matrix3d::Identity();
  return m;
}

}  // namespace

double AdjustBench(const std::vector<ViewCorners>& views,
                   cv::Size screen_size,
                   const GeometricOptions& options,
                   CameraModel& camera,
                   const std::vector<Eigen::Vector3d>& initial_rotations,
                   ParametricMapping& home) {
  const cv::Size size(camera.width(), camera.height());
  Eigen::VectorXd q(kFirstRotation + 3 * static_cast<int>(views.size()));
  q[kFx] = camera.fx();
  q[kFy] = camera.fy();
  q[kCx] = camera.cx();
  q[kCy] = camera.cy();
  q[kK1] = camera.distortion().k1;
  q[kK2] = camera.distortion().k2;
  q[kP1] = camera.distortion().p1;
  q[kP2] = camera.distortion().p2;
  q[kK3] = camera.distortion().k3;
  q[kScreenFocal] = options.collimator_focal_length_mm * 1e3 / options.screen_pitch_um;
  q[kAxisX] = 0.5 * screen_size.width;
  q[kAxisY] = 0.5 * screen_size.height;
  q[kKc1] = q[kKc2] = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    q.segment<3>(kFirstRotation + 3 * static_cast<int>(v)) = initial_rotations[v];
  }
  std::size_t count = 0;
  for (const ViewCorners& v : views) count += v.screen_px.size();
  auto residuals = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(2 * count);
    std::size_t i = 0;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const ParametricMapping m = MappingOf(p, size, static_cast<int>(v));
      for (std::size_t k = 0; k < views[v].screen_px.size(); ++k, ++i) {
        const auto c = m.ScreenToCamera({views[v].screen_px[k].x, views[v].screen_px[k].y});
        r[2 * i] = c ? c->x() - views[v].camera_px[k].x : 1e3;
        r[2 * i + 1] = c ? c->y() - views[v].camera_px[k].y : 1e3;
      }
    }
    return r;
  };
  std::vector<int> free;
  for (int i = 0; i < q.size(); ++i) {
    if (i == kK3 && options.fix_k3) continue;
    free.push_back(i);
  }
  q = LevenbergMarquardt(residuals, q, free);
  camera = CameraOf(q, size);
  home = MappingOf(q, size, 0);
  return std::sqrt(residuals(q).squaredNorm() / static_cast<double>(count));
}

Residuals ParametricResiduals(const ParametricMapping& mapping, const ViewCorners& corners) {
  std::vector<double> errors;
  for (std::size_t k = 0; k < corners.screen_px.size(); ++k) {
    const auto c = mapping.ScreenToCamera({corners.screen_px[k].x, corners.screen_px[k].y});
    if (c)
      errors.push_back(
          (*c - Eigen::Vector2d(corners.camera_px[k].x, corners.camera_px[k].y)).norm());
  }
  return Summarise(errors);
}

Residuals DenseResiduals(const GeometricCalibration& calibration, const ViewCorners& corners) {
  std::vector<double> errors;
  for (std::size_t k = 0; k < corners.screen_px.size(); ++k) {
    const auto c =
        calibration.DenseScreenToCamera({corners.screen_px[k].x, corners.screen_px[k].y});
    if (c)
      errors.push_back(
          (*c - Eigen::Vector2d(corners.camera_px[k].x, corners.camera_px[k].y)).norm());
  }
  return Summarise(errors);
}

void InvertDenseMap(const cv::Mat& camera_to_screen_x,
                    const cv::Mat& camera_to_screen_y,
                    const ParametricMapping& parametric,
                    cv::Size screen_size,
                    cv::Mat& screen_to_camera_x,
                    cv::Mat& screen_to_camera_y) {
  screen_to_camera_x.create(screen_size, CV_32FC1);
  screen_to_camera_y.create(screen_size, CV_32FC1);
  cv::parallel_for_(cv::Range(0, screen_size.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      float* out_x = screen_to_camera_x.ptr<float>(r);
      float* out_y = screen_to_camera_y.ptr<float>(r);
      for (int c = 0; c < screen_size.width; ++c) {
        out_x[c] = out_y[c] = kNaN;
        const Eigen::Vector2d s(c + 0.5, r + 0.5);
        const auto target = parametric.ScreenToCamera(s);
        if (!target) continue;
        // u ← u + P(s) − P(M(u)): a fixed point where M(u) = s, converging at once when the
        // parametric mapping P is the inverse of the measured camera → screen map M.
        Eigen::Vector2d u = *target;
        bool ok = true;
        for (int iteration = 0; iteration < 6 && ok; ++iteration) {
          const double sx = Bilinear(camera_to_screen_x, u.x(), u.y());
          const double sy = Bilinear(camera_to_screen_y, u.x(), u.y());
          if (!std::isfinite(sx) || !std::isfinite(sy)) {
            ok = false;
            break;
          }
          const auto back = parametric.ScreenToCamera({sx, sy});
          if (!back) {
            ok = false;
            break;
          }
          const Eigen::Vector2d step = *target - *back;
          u += step;
          if (step.squaredNorm() < 1e-8) break;
        }
        if (!ok) continue;
        out_x[c] = static_cast<float>(u.x());
        out_y[c] = static_cast<float>(u.y());
      }
    }
  });
}

void WriteResidualPlot(const std::string& path,
                       cv::Size camera_size,
                       const ViewCorners& corners,
                       const std::function<std::optional<Eigen::Vector2d>(Eigen::Vector2d)>& model,
                       double magnification) {
  // The camera image drawn at about 768 px, with a margin for the axes and the colour bar.
  const double scale = 768.0 / std::max(camera_size.width, camera_size.height);
  const cv::Rect area(80,
                      50,
                      static_cast<int>(std::round(camera_size.width * scale)),
                      static_cast<int>(std::round(camera_size.height * scale)));
  cv::Mat plot(
      area.y + area.height + 60, area.x + area.width + 110, CV_8UC3, cv::Scalar(255, 255, 255));
  const PlotFrame frame{area,
                        0,
                        static_cast<double>(camera_size.width),
                        0,
                        static_cast<double>(camera_size.height),
                        true};
  std::vector<std::pair<cv::Point2d, cv::Point2d>> arrows;  // camera px, residual px
  double largest = 0;
  for (std::size_t k = 0; k < corners.screen_px.size(); ++k) {
    const auto c = model({corners.screen_px[k].x, corners.screen_px[k].y});
    if (!c) continue;
    const cv::Point2d residual = corners.camera_px[k] - cv::Point2d(c->x(), c->y());
    arrows.emplace_back(corners.camera_px[k], residual);
    largest = std::max(largest, cv::norm(residual));
  }
  const double bar_max = largest > 0 ? largest : 1.0;
  // The largest arrow at most 40 plot pixels long, whatever magnification was asked for.
  magnification = std::min(magnification, 40.0 / (bar_max * scale));
  for (const auto& [at, residual] : arrows) {
    const cv::Point2d from = frame.ToCanvas(at.x, at.y);
    const cv::Scalar colour = ColourOf(cv::norm(residual), 0, bar_max, cv::COLORMAP_VIRIDIS);
    cv::circle(plot, from, 2, colour, cv::FILLED, cv::LINE_AA);
    cv::arrowedLine(
        plot, from, from + residual * magnification * scale, colour, 1, cv::LINE_AA, 0, 0.2);
  }
  DrawAxes(plot, frame, "camera x [px]", "camera y [px]");
  DrawColourBar(plot,
                {area.x + area.width + 30, area.y + 20, 18, area.height - 40},
                0,
                bar_max,
                cv::COLORMAP_VIRIDIS,
                "|residual| [px]");
  char title[160];
  std::snprintf(title,
                sizeof(title),
                "measured - model at %zu points, arrows x%.0f (max %.3g px)",
                arrows.size(),
                magnification,
                largest);
  DrawTitle(plot, frame, title);
  WritePlotPng(path, plot);
}

namespace {

// Camera → screen prior from the view's ChArUco corners (a homography: within a few screen
// pixels even with lens distortion, well inside half the first phase period).
void PriorMaps(const ViewCorners& corners,
               cv::Size camera_size,
               cv::Mat& prior_x,
               cv::Mat& prior_y) {
  std::vector<cv::Point2d> camera_pts(corners.camera_px), screen_pts(corners.screen_px);
  const cv::Mat h = cv::findHomography(camera_pts, screen_pts, 0);
  if (h.empty()) throw InputError("calibration: no homography from the ChArUco corners");
  prior_x.create(camera_size, CV_32FC1);
  prior_y.create(camera_size, CV_32FC1);
  for (int r = 0; r < camera_size.height; ++r) {
    for (int c = 0; c < camera_size.width; ++c) {
      const double u = c + 0.5, v = r + 0.5;
      const double w = h.at<double>(2, 0) * u + h.at<double>(2, 1) * v + h.at<double>(2, 2);
      prior_x.at<float>(r, c) = static_cast<float>(
          (h.at<double>(0, 0) * u + h.at<double>(0, 1) * v + h.at<double>(0, 2)) / w);
      prior_y.at<float>(r, c) = static_cast<float>(
          (h.at<double>(1, 0) * u + h.at<double>(1, 1) * v + h.at<double>(1, 2)) / w);
    }
  }
}

// Patterns fill the screen centred, without LUT or frame marker: the codes drawn are the codes
// shown.
void PresentPatternsAsDrawn(Display& display) {
  PresentationOptions presentation = display.presentation();
  presentation.centered = true;
  presentation.lut = {};
  presentation.markers.enabled = false;
  display.SetPresentation(presentation);
}

}  // namespace

ViewCorners SampleCorrespondences(const cv::Mat& camera_to_screen_x,
                                  const cv::Mat& camera_to_screen_y,
                                  int step_px,
                                  int margin_px,
                                  cv::Size screen_size) {
  ViewCorners v;
  // Camera pixels that see the screen's border see fringes cut by its edge: their phase is
  // biased, so samples keep 4 screen pixels inside the screen.
  constexpr double kScreenMarginPx = 4;
  const bool bounded = screen_size.area() > 0;
  for (int r = margin_px; r < camera_to_screen_x.rows - margin_px; r += step_px) {
    for (int c = margin_px; c < camera_to_screen_x.cols - margin_px; c += step_px) {
      const float x = camera_to_screen_x.at<float>(r, c), y = camera_to_screen_y.at<float>(r, c);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      if (bounded &&
          (x < kScreenMarginPx || y < kScreenMarginPx || x > screen_size.width - kScreenMarginPx ||
           y > screen_size.height - kScreenMarginPx)) {
        continue;
      }
      v.camera_px.emplace_back(c + 0.5, r + 0.5);
      v.screen_px.emplace_back(x, y);
    }
  }
  return v;
}

GeometricCalibration CalibrateGeometry(Display& display,
                                       Camera& camera,
                                       const GeometricOptions& options,
                                       const SetViewFunction& set_view) {
  options.Check();
  const cv::Size screen = display.size();
  const cv::Size camera_size = camera.applied().roi.size();
  // Squares of about 40 camera pixels, so that the markers' bits are 3 pixels or more.
  const int squares = options.charuco_squares > 0
                          ? options.charuco_squares
                          : std::clamp(std::min(camera_size.width, camera_size.height) / 36, 6, 12);
  const CharucoPattern board = CharucoPattern::ForScreen(screen, squares);
  const cv::Mat board_image = board.Draw();
  PresentPatternsAsDrawn(display);

  const std::vector<double> periods = PhaseShiftPeriods(screen.width, options.phase, true);
  const int frames_per_view = 1 + 2 * static_cast<int>(periods.size()) * options.phase.steps;
  ProgressBar progress("geometric calibration", options.views * frames_per_view, options.progress);
  GeometricCalibration result;
  std::uint32_t frame_id = 1;
  auto sequence = [&](Axis axis, const cv::Mat& prior) {
    std::vector<std::vector<cv::Mat>> frames(periods.size());
    for (std::size_t p = 0; p < periods.size(); ++p) {
      for (int k = 0; k < options.phase.steps; ++k) {
        display.Show(PhaseShiftFrame(screen, axis, periods[p], k, options.phase.steps), frame_id++);
        frames[p].push_back(GrabAverage(camera, options.frames_per_pattern, options.settle_frames));
        progress.Advance();
      }
    }
    return DecodePhaseShift(
        frames, axis == Axis::kX ? screen.width : screen.height, options.phase, prior);
  };

  // Each view: ChArUco (identification and the prior), then the phase sequences. Home last, so
  // that the camera stays at home afterwards.
  const int step_px = std::max(4, camera_size.width / 64);
  std::vector<ViewCorners> samples(options.views);
  ViewCorners home_corners;
  for (int view = options.views - 1; view >= 0; --view) {
    set_view(view, CalibrationViewAttitude(view, options));
    display.Show(board_image, frame_id++);
    const cv::Mat image = GrabAverage(camera, options.frames_per_pattern, options.settle_frames);
    const ViewCorners corners = Corners(DetectCharuco(image, board), board);
    progress.Advance();
    if (corners.screen_px.size() < 8) {
      throw InputError("calibration: the ChArUco board is not seen in view " +
                       std::to_string(view) + " (" + std::to_string(corners.screen_px.size()) +
                       " corners)");
    }
    cv::Mat prior_x, prior_y;
    PriorMaps(corners, camera_size, prior_x, prior_y);
    cv::Mat map_x = sequence(Axis::kX, prior_x);
    cv::Mat map_y = sequence(Axis::kY, prior_y);
    samples[view] = SampleCorrespondences(map_x, map_y, step_px, 2, screen);
    if (samples[view].screen_px.size() < 100) {
      throw InputError("calibration: the phase-shift patterns are not seen in view " +
                       std::to_string(view));
    }
    if (view == 0) {
      home_corners = corners;
      result.camera_to_screen_x = std::move(map_x);
      result.camera_to_screen_y = std::move(map_y);
    }
  }
  result.views = options.views;
  // Planar-target start (calibrateCamera), then the adjustment of the whole bench model.
  std::vector<Eigen::Vector3d> rotations;
  EstimateIntrinsics(samples, camera_size, options, screen, result.camera, &rotations);
  result.intrinsics_rms_px =
      AdjustBench(samples, screen, options, result.camera, rotations, result.parametric);
  result.parametric_residuals = ParametricResiduals(result.parametric, samples[0]);
  result.corners_screen_px = home_corners.screen_px;
  result.corners_camera_px = home_corners.camera_px;
  InvertDenseMap(result.camera_to_screen_x,
                 result.camera_to_screen_y,
                 result.parametric,
                 screen,
                 result.screen_to_camera_x,
                 result.screen_to_camera_y);
  result.dense_residuals = DenseResiduals(result, home_corners);
  result.pattern_frames = static_cast<int>(frame_id - 1);
  progress.Finish();
  return result;
}

Residuals RecheckGeometry(Display& display,
                          Camera& camera,
                          const GeometricCalibration& calibration,
                          const GeometricOptions& options) {
  const cv::Size screen = display.size();
  PresentPatternsAsDrawn(display);
  const std::vector<double> periods = PhaseShiftPeriods(screen.width, options.phase, true);
  std::uint32_t frame_id = 1;
  auto sequence = [&](Axis axis, const cv::Mat& prior) {
    std::vector<std::vector<cv::Mat>> frames(periods.size());
    for (std::size_t p = 0; p < periods.size(); ++p) {
      for (int k = 0; k < options.phase.steps; ++k) {
        display.Show(PhaseShiftFrame(screen, axis, periods[p], k, options.phase.steps), frame_id++);
        frames[p].push_back(GrabAverage(camera, options.frames_per_pattern, options.settle_frames));
      }
    }
    return DecodePhaseShift(
        frames, axis == Axis::kX ? screen.width : screen.height, options.phase, prior);
  };
  const cv::Mat now_x = sequence(Axis::kX, calibration.camera_to_screen_x);
  const cv::Mat now_y = sequence(Axis::kY, calibration.camera_to_screen_y);
  // Screen pixels per camera pixel at the centre, from the parametric mapping.
  const Eigen::Vector2d c = calibration.parametric.screen_centre_px;
  const auto a = calibration.parametric.ScreenToCamera(c);
  const auto b = calibration.parametric.ScreenToCamera(c + Eigen::Vector2d(10, 0));
  const double camera_per_screen = (a && b) ? (*b - *a).norm() / 10 : 1.0;
  std::vector<double> errors;
  for (int r = 2; r < now_x.rows - 2; ++r) {
    for (int col = 2; col < now_x.cols - 2; ++col) {
      const double dx = now_x.at<float>(r, col) - calibration.camera_to_screen_x.at<float>(r, col);
      const double dy = now_y.at<float>(r, col) - calibration.camera_to_screen_y.at<float>(r, col);
      if (std::isfinite(dx) && std::isfinite(dy)) {
        errors.push_back(std::hypot(dx, dy) * camera_per_screen);
      }
    }
  }
  return Summarise(errors);
}

}  // namespace celestim
