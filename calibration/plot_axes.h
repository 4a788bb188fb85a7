// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Axes, tick labels and colour bars for the calibration's PNG plots (residuals, response), drawn
// with OpenCV so that a plot says its units without another tool.

#include <opencv2/core.hpp>
#include <string>

namespace celestim {

// Maps data coordinates to canvas pixels inside `area`; `y_down` puts y = y_min at the top (image
// coordinates), else at the bottom.
struct PlotFrame {
  cv::Rect area;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  bool y_down = false;
  cv::Point2d ToCanvas(double x, double y) const;
};

// The frame's box, about five ticks per axis with their values, and the axis labels.
void DrawAxes(cv::Mat& canvas,
              const PlotFrame& frame,
              const std::string& x_label,
              const std::string& y_label);

// A vertical colour bar in `area` for values [v_min, v_max] of OpenCV colour map `colormap`,
// with its end values and `label` (units included).
void DrawColourBar(cv::Mat& canvas,
                   const cv::Rect& area,
                   double v_min,
                   double v_max,
                   int colormap,
                   const std::string& label);
// The plot's title, above its frame.
void DrawTitle(cv::Mat& canvas, const PlotFrame& frame, const std::string& title);
// Writes the plot as a PNG, atomically (core/image_io.h).
void WritePlotPng(const std::string& path, const cv::Mat& canvas);

// The colour of `value` on that bar.
cv::Scalar ColourOf(double value, double v_min, double v_max, int colormap);

}  // namespace celestim
