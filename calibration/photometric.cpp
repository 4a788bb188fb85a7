// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/photometric.h"

#include "calibration/plot_axes.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/geometric.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"

namespace celestim {
namespace {

cv::Rect CentreRegion(cv::Size size) {
  return {size.width * 3 / 8, size.height * 3 / 8, size.width / 4, size.height / 4};
}

// x with T(x) = y on the samples (xs, ts), ts non-decreasing after enforcing monotonicity.
double InverseInterpolate(const std::vector<double>& xs, const std::vector<double>& ts, double y) {
  if (y <= ts.front()) return xs.front();
  if (y >= ts.back()) return xs.back();
  const auto it = std::upper_bound(ts.begin(), ts.end(), y);
  const std::size_t i = static_cast<std::size_t>(it - ts.begin());
  const double t0 = ts[i - 1], t1 = ts[i];
  const double a = t1 > t0 ? (y - t0) / (t1 - t0) : 0;
  return xs[i - 1] + a * (xs[i] - xs[i - 1]);
}

// A monotone cubic (Fritsch–Carlson) through (xs, ts), sampled densely, so the LUT follows the
// curvature of a gamma curve between measured levels.
void DenseMonotoneCurve(const std::vector<double>& xs,
                        const std::vector<double>& ts,
                        std::vector<double>& dense_x,
                        std::vector<double>& dense_t) {
  const std::size_t n = xs.size();
  std::vector<double> slope(n - 1), m(n);
  for (std::size_t i = 0; i + 1 < n; ++i) slope[i] = (ts[i + 1] - ts[i]) / (xs[i + 1] - xs[i]);
  m[0] = slope[0];
  m[n - 1] = slope[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    m[i] = slope[i - 1] * slope[i] <= 0 ? 0 : 0.5 * (slope[i - 1] + slope[i]);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (slope[i] == 0) {
      m[i] = m[i + 1] = 0;
      continue;
    }
    const double a = m[i] / slope[i], b = m[i + 1] / slope[i];
    const double s = a * a + b * b;
    if (s > 9) {
      const double tau = 3 / std::sqrt(s);
      m[i] = tau * a * slope[i];
      m[i + 1] = tau * b * slope[i];
    }
  }
  constexpr int kPerInterval = 64;
  dense_x.clear();
  dense_t.clear();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = xs[i + 1] - xs[i];
    for (int k = 0; k < kPerInterval; ++k) {
      const double t = static_cast<double>(k) / kPerInterval;
      const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
      const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
      dense_x.push_back(xs[i] + t * h);
      dense_t.push_back(h00 * ts[i] + h10 * h * m[i] + h01 * ts[i + 1] + h11 * h * m[i + 1]);
    }
  }
  dense_x.push_back(xs.back());
  dense_t.push_back(ts.back());
  for (std::size_t i = 1; i < dense_t.size(); ++i)
    dense_t[i] = std::max(dense_t[i], dense_t[i - 1]);
}

}  // namespace

void PhotometricOptions::Check() const {
  if (levels < 3 || levels > 1025) throw InputError("photometric levels must be 3 … 1025");
  if (frames_per_level < 1 || settle_frames < 0) {
    throw InputError("photometric frames per level must be ≥ 1 and settle frames ≥ 0");
  }
  if (!(flat_smoothing_px >= 0 && flat_smoothing_px <= 100)) {
    throw InputError("flat smoothing must be 0 … 100 px");
  }
  if (!(field_threshold > 0 && field_threshold < 1)) {
    throw InputError("field threshold must be in (0, 1)");
  }
  if (!(floor_percentile >= 0 && floor_percentile < 50)) {
    throw InputError("floor percentile must be in [0, 50)");
  }
  if (lut_entries < 2 || lut_entries > 65536) throw InputError("LUT entries must be 2 … 65536");
}

double PhotometricCalibration::GainAt(double x, double y) const {
  const int c = static_cast<int>(std::floor(x)), r = static_cast<int>(std::floor(y));
  if (c < 0 || r < 0 || c >= flat.cols || r >= flat.rows) return 1;
  const float f = flat.at<float>(r, c);
  return f > 0 ? std::min(1.0, flat_floor / f) : 1.0;
}

cv::Mat PhotometricCalibration::ToRenderedLevel(const cv::Mat& frame) const {
  cv::Mat f;
  frame.convertTo(f, CV_32F);
  return (f - black_dn) / dn_per_level;
}

PhotometricCalibration FitPhotometry(const std::vector<double>& drive_levels,
                                     const std::vector<cv::Mat>& frames,
                                     const PhotometricOptions& options) {
  options.Check();
  if (drive_levels.size() != frames.size() || drive_levels.size() < 3 ||
      drive_levels.front() != 0 || drive_levels.back() != 1) {
    throw InputError("photometric fit needs ≥ 3 frames from drive level 0 to 1");
  }
  PhotometricCalibration p;
  p.drive_levels = drive_levels;
  p.black_dn = frames.front().clone();
  cv::Mat span = frames.back() - frames.front();
  if (options.flat_smoothing_px > 0) {
    cv::GaussianBlur(span, span, cv::Size(), options.flat_smoothing_px);
  }
  double max_span = 0;
  cv::minMaxLoc(span, nullptr, &max_span);
  if (!(max_span > 0)) throw InputError("photometric: white is not brighter than black");
  p.flat = span / max_span;
  // The field: where the screen is seen, minus a border as wide as the smoothing reaches (there
  // the blur mixes in the dark surround and the flat would be underestimated); outside the
  // image counts as dark, since the screen's edge may lie just beyond it.
  cv::Mat in_field = p.flat >= options.field_threshold;
  const int border = 2 + static_cast<int>(std::ceil(3 * options.flat_smoothing_px));
  cv::erode(in_field,
            in_field,
            cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * border + 1, 2 * border + 1)),
            cv::Point(-1, -1),
            1,
            cv::BORDER_CONSTANT,
            cv::Scalar(0));
  p.flat.setTo(0, ~in_field);
  std::vector<float> field;
  for (int r = 0; r < p.flat.rows; ++r) {
    for (int c = 0; c < p.flat.cols; ++c) {
      if (in_field.at<std::uint8_t>(r, c)) field.push_back(p.flat.at<float>(r, c));
    }
  }
  if (field.empty()) throw InputError("photometric: the screen is not seen by the camera");
  std::sort(field.begin(), field.end());
  p.flat_floor =
      field[static_cast<std::size_t>(options.floor_percentile / 100 * (field.size() - 1))];

  const cv::Rect centre = CentreRegion(frames.front().size());
  const double black = cv::mean(frames.front()(centre))[0];
  const double white = cv::mean(frames.back()(centre))[0];
  p.white_minus_black_dn = white - black;
  const double flat_centre = cv::mean(p.flat(centre))[0];
  p.dn_per_level = p.white_minus_black_dn * p.flat_floor / flat_centre;
  for (const cv::Mat& f : frames) {
    p.response.push_back((cv::mean(f(centre))[0] - black) / (white - black));
  }
  std::vector<double> monotone = p.response;
  for (std::size_t i = 1; i < monotone.size(); ++i)
    monotone[i] = std::max(monotone[i], monotone[i - 1]);
  std::vector<double> dense_x, dense_t;
  DenseMonotoneCurve(drive_levels, monotone, dense_x, dense_t);
  p.lut.levels.resize(options.lut_entries);
  for (int k = 0; k < options.lut_entries; ++k) {
    const double y = static_cast<double>(k) / (options.lut_entries - 1);
    p.lut.levels[k] = std::clamp(InverseInterpolate(dense_x, dense_t, y), 0.0, 1.0);
  }
  return p;
}

PhotometricCalibration CalibratePhotometry(Display& display,
                                           Camera& camera,
                                           const PhotometricOptions& options) {
  options.Check();
  PresentationOptions presentation = display.presentation();
  presentation.lut = {};
  presentation.markers.enabled = false;
  presentation.dither = false;
  presentation.centered = true;
  display.SetPresentation(presentation);
  std::vector<double> levels;
  std::vector<cv::Mat> frames;
  ProgressBar progress("photometric calibration", options.levels, options.progress);
  for (int i = 0; i < options.levels; ++i) {
    const double level = static_cast<double>(i) / (options.levels - 1);
    const cv::Mat image(
        display.size(), CV_16UC1, cv::Scalar(static_cast<double>(std::lround(level * 65535))));
    display.Show(image, static_cast<std::uint32_t>(i + 1));
    frames.push_back(GrabAverage(camera, options.frames_per_level, options.settle_frames));
    levels.push_back(level);
    progress.Advance();
  }
  progress.Finish();
  return FitPhotometry(levels, frames, options);
}

LinearityFit FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  LinearityFit fit;
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  fit.slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  fit.intercept = (sy - fit.slope * sx) / n;
  for (std::size_t i = 0; i < x.size(); ++i) {
    fit.max_deviation =
        std::max(fit.max_deviation, std::abs(y[i] - fit.slope * x[i] - fit.intercept));
  }
  return fit;
}

void WriteResponsePlot(const std::string& path, const PhotometricCalibration& calibration) {
  const cv::Rect area(80, 50, 480, 400);
  cv::Mat plot(
      area.y + area.height + 60, area.x + area.width + 30, CV_8UC3, cv::Scalar(255, 255, 255));
  const PlotFrame frame{area, 0, 1, 0, 1, false};
  const auto& lut = calibration.lut.levels;
  for (std::size_t k = 1; k < lut.size(); ++k) {
    // The LUT drawn as the response it inverts: (drive, level).
    const double y0 = static_cast<double>(k - 1) / (lut.size() - 1);
    const double y1 = static_cast<double>(k) / (lut.size() - 1);
    cv::line(plot,
             frame.ToCanvas(lut[k - 1], y0),
             frame.ToCanvas(lut[k], y1),
             cv::Scalar(200, 0, 0),
             1,
             cv::LINE_AA);
  }
  for (std::size_t i = 0; i < calibration.drive_levels.size(); ++i) {
    cv::circle(plot,
               frame.ToCanvas(calibration.drive_levels[i], calibration.response[i]),
               3,
               cv::Scalar(0, 0, 200),
               cv::FILLED,
               cv::LINE_AA);
  }
  DrawAxes(plot,
           frame,
           "drive level [fraction of full scale]",
           "response [(DN - black) / (white - black)]");
  char title[160];
  std::snprintf(title,
                sizeof(title),
                "camera response (dots: measured; line: LUT); white - black %.0f DN",
                calibration.white_minus_black_dn);
  DrawTitle(plot, frame, title);
  WritePlotPng(path, plot);
}

}  // namespace celestim
