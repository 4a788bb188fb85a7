// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/histogram_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {
namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(200, 200, 200);
const cv::Scalar kBeforeLine(180, 90, 20);    // blue (BGR)
const cv::Scalar kBeforeFill(245, 215, 190);  // light blue
const cv::Scalar kAfterLine(30, 30, 215);     // red
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Plot area inside the margins that hold ticks, labels and the title.
cv::Rect PlotArea(const HistogramPlotOptions& o) {
  return {80, 50, o.width_px - 80 - 25, o.height_px - 50 - 60};
}

double Transform(double count, bool log_counts) {
  return log_counts ? std::log10(1 + count) : count;
}

// Outline of a histogram as steps: a level segment per bin.
std::vector<cv::Point> StepOutline(const std::vector<double>& heights,
                                   double top_value,
                                   const cv::Rect& area) {
  std::vector<cv::Point> points;
  const int n = static_cast<int>(heights.size());
  for (int i = 0; i < n; ++i) {
    const int y =
        area.y + area.height - static_cast<int>(std::lround(area.height * heights[i] / top_value));
    const int x0 = area.x + static_cast<int>(std::lround(double(area.width) * i / n));
    const int x1 = area.x + static_cast<int>(std::lround(double(area.width) * (i + 1) / n));
    points.emplace_back(x0, y);
    points.emplace_back(x1, y);
  }
  return points;
}

void PutText(cv::Mat& plot, const std::string& text, cv::Point at, double scale = 0.45) {
  cv::putText(plot, text, at, kFont, scale, kBlack, 1, cv::LINE_AA);
}

std::string CountText(double value, bool log_counts) {
  char text[32];
  std::snprintf(text, sizeof(text), log_counts ? "%.1f" : "%.0f", value);
  return text;
}

void DrawAxes(cv::Mat& plot,
              const cv::Rect& area,
              double top_value,
              const HistogramPlotOptions& o) {
  for (int i = 0; i <= 4; ++i) {
    const int x = area.x + area.width * i / 4;
    cv::line(plot, {x, area.y}, {x, area.y + area.height}, kGrey, 1);
    char text[16];
    std::snprintf(text, sizeof(text), "%.2f", i / 4.0);
    PutText(plot, text, {x - 14, area.y + area.height + 20});
    const int y = area.y + area.height - area.height * i / 4;
    cv::line(plot, {area.x, y}, {area.x + area.width, y}, kGrey, 1);
    PutText(plot, CountText(top_value * i / 4, o.log_counts), {4, y + 5}, 0.4);
  }
  cv::rectangle(plot, area, kBlack, 1);
  PutText(plot,
          "intensity (fraction of full scale)",
          {area.x + area.width / 2 - 130, o.height_px - 12});
  PutText(plot, o.log_counts ? "log10(1 + pixels)" : "pixels", {4, area.y - 12});
  PutText(plot, o.title, {area.x + area.width / 2 - 150, 24}, 0.6);
}

void DrawLegend(cv::Mat& plot, const cv::Rect& area) {
  const int x = area.x + area.width - 120;
  const int y = area.y + 20;
  cv::rectangle(plot, {x, y - 9}, {x + 24, y + 1}, kBeforeFill, cv::FILLED);
  cv::line(plot, {x, y - 9}, {x + 24, y - 9}, kBeforeLine, 2, cv::LINE_AA);
  PutText(plot, "before", {x + 32, y});
  cv::line(plot, {x, y + 16}, {x + 24, y + 16}, kAfterLine, 2, cv::LINE_AA);
  PutText(plot, "after", {x + 32, y + 21});
}

}  // namespace

std::vector<double> IntensityHistogram(const cv::Mat& image, double full_scale, int bins) {
  CV_Assert(image.channels() == 1 && bins >= 1 && full_scale > 0);
  cv::Mat values;
  image.convertTo(values, CV_64F);
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (int r = 0; r < values.rows; ++r) {
    const double* row = values.ptr<double>(r);
    for (int c = 0; c < values.cols; ++c) {
      const double position = row[c] / full_scale * bins;
      const int bin =
          std::isnan(position) ? 0 : static_cast<int>(std::clamp(position, 0.0, bins - 1.0));
      counts[static_cast<std::size_t>(bin)] += 1;
    }
  }
  return counts;
}

cv::Mat PlotHistograms(const cv::Mat& before,
                       double before_full_scale,
                       const cv::Mat& after,
                       double after_full_scale,
                       const HistogramPlotOptions& options) {
  CV_Assert(options.width_px >= 300 && options.height_px >= 200);
  std::vector<double> h_before = IntensityHistogram(before, before_full_scale, options.bins);
  std::vector<double> h_after = IntensityHistogram(after, after_full_scale, options.bins);
  double top_value = 1;
  for (std::vector<double>* h : {&h_before, &h_after}) {
    for (double& count : *h) {
      count = Transform(count, options.log_counts);
      top_value = std::max(top_value, count);
    }
  }
  cv::Mat plot(options.height_px, options.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area = PlotArea(options);
  DrawAxes(plot, area, top_value, options);
  std::vector<cv::Point> fill = StepOutline(h_before, top_value, area);
  const std::vector<cv::Point> outline = fill;
  fill.emplace_back(area.x + area.width, area.y + area.height);
  fill.emplace_back(area.x, area.y + area.height);
  cv::fillPoly(plot, std::vector<std::vector<cv::Point>>{fill}, kBeforeFill);
  cv::polylines(plot, outline, false, kBeforeLine, 2, cv::LINE_AA);
  cv::polylines(plot, StepOutline(h_after, top_value, area), false, kAfterLine, 2, cv::LINE_AA);
  DrawLegend(plot, area);
  return plot;
}

void WriteHistogramPlot(const std::string& path, const cv::Mat& plot) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", plot, bytes))
    throw InputError(path + ": cannot encode the plot as PNG");
  WriteFileAtomically(path, bytes);
}

}  // namespace celestim
