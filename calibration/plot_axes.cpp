// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "calibration/plot_axes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/image_io.h"

namespace celestim {
namespace {

const cv::Scalar kInk(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.4;

// A round step giving about `count` ticks over [lo, hi].
double TickStep(double lo, double hi, int count) {
  const double raw = (hi - lo) / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10 * power;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3g", std::abs(v) < 1e-12 ? 0.0 : v);
  return text;
}

void Text(cv::Mat& canvas, const std::string& text, cv::Point at, double scale = kTickFontScale) {
  cv::putText(canvas, text, at, kFont, scale, kInk, 1, cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale = kTickFontScale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline).width;
}

}  // namespace

cv::Point2d PlotFrame::ToCanvas(double x, double y) const {
  const double u = (x - x_min) / (x_max - x_min);
  const double v = (y - y_min) / (y_max - y_min);
  return {area.x + u * area.width,
          y_down ? area.y + v * area.height : area.y + (1 - v) * area.height};
}

void DrawAxes(cv::Mat& canvas,
              const PlotFrame& frame,
              const std::string& x_label,
              const std::string& y_label) {
  cv::rectangle(canvas, frame.area, kInk, 1);
  const double x_step = TickStep(frame.x_min, frame.x_max, 5);
  for (double x = std::ceil(frame.x_min / x_step) * x_step; x <= frame.x_max + 1e-9 * x_step;
       x += x_step) {
    const cv::Point2d p = frame.ToCanvas(x, frame.y_down ? frame.y_max : frame.y_min);
    const int bottom = frame.area.y + frame.area.height;
    cv::line(canvas, {static_cast<int>(p.x), bottom}, {static_cast<int>(p.x), bottom + 4}, kInk);
    const std::string label = Number(x);
    Text(canvas, label, {static_cast<int>(p.x) - TextWidth(label) / 2, bottom + 16});
  }
  const double y_step = TickStep(frame.y_min, frame.y_max, 5);
  for (double y = std::ceil(frame.y_min / y_step) * y_step; y <= frame.y_max + 1e-9 * y_step;
       y += y_step) {
    const cv::Point2d p = frame.ToCanvas(frame.x_min, y);
    cv::line(canvas,
             {frame.area.x - 4, static_cast<int>(p.y)},
             {frame.area.x, static_cast<int>(p.y)},
             kInk);
    const std::string label = Number(y);
    Text(canvas, label, {frame.area.x - 6 - TextWidth(label), static_cast<int>(p.y) + 4});
  }
  Text(canvas,
       x_label,
       {frame.area.x + frame.area.width / 2 - TextWidth(x_label, 0.45) / 2,
        frame.area.y + frame.area.height + 34},
       0.45);
  // The y label, turned a quarter: drawn on its own strip and rotated.
  const int width = TextWidth(y_label, 0.45) + 4;
  cv::Mat strip(18, width, canvas.type(), cv::Scalar::all(255));
  cv::putText(strip, y_label, {2, 13}, kFont, 0.45, kInk, 1, cv::LINE_AA);
  cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = std::max(0, frame.area.x - 58);
  const int y0 = std::max(0, frame.area.y + frame.area.height / 2 - strip.rows / 2);
  const cv::Rect target(x0, y0, strip.cols, std::min(strip.rows, canvas.rows - y0));
  strip(cv::Rect(0, 0, target.width, target.height)).copyTo(canvas(target));
}

void DrawTitle(cv::Mat& canvas, const PlotFrame& frame, const std::string& title) {
  cv::putText(canvas, title, {frame.area.x, frame.area.y - 20}, kFont, 0.45, kInk, 1, cv::LINE_AA);
}

void WritePlotPng(const std::string& path, const cv::Mat& canvas) {
  std::vector<unsigned char> png;
  cv::imencode(".png", canvas, png);
  WriteFileAtomically(path, png);
}

cv::Scalar ColourOf(double value, double v_min, double v_max, int colormap) {
  const double t = std::clamp((value - v_min) / std::max(1e-300, v_max - v_min), 0.0, 1.0);
  cv::Mat level(1, 1, CV_8UC1, cv::Scalar(std::round(t * 255))), colour;
  cv::applyColorMap(level, colour, colormap);
  const cv::Vec3b c = colour.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

void DrawColourBar(cv::Mat& canvas,
                   const cv::Rect& area,
                   double v_min,
                   double v_max,
                   int colormap,
                   const std::string& label) {
  cv::Mat ramp(area.height, 1, CV_8UC1);
  for (int r = 0; r < area.height; ++r) {
    ramp.at<unsigned char>(r, 0) = static_cast<unsigned char>(
        std::round(255.0 * (area.height - 1 - r) / std::max(1, area.height - 1)));
  }
  cv::Mat colours;
  cv::applyColorMap(ramp, colours, colormap);
  cv::resize(colours, colours, area.size(), 0, 0, cv::INTER_NEAREST);
  colours.copyTo(canvas(area));
  cv::rectangle(canvas, area, kInk, 1);
  Text(canvas, Number(v_max), {area.x + area.width + 4, area.y + 8});
  Text(canvas, Number(v_min), {area.x + area.width + 4, area.y + area.height});
  Text(canvas, label, {area.x - TextWidth(label) / 2, area.y - 8});
}

}  // namespace celestim
