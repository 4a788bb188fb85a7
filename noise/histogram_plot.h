// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Histograms of an image before and after noise, plotted together as in the CORTO paper's
// Figure 10(c), drawn with OpenCV's primitives (no plotting library).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace celestim {

struct HistogramPlotOptions {
  int bins = 256;
  int width_px = 900;
  int height_px = 500;
  bool log_counts = false;  // vertical axis log10(1 + pixels) instead of pixels
  std::string title = "Histogram before and after noise";
};

// Pixel counts of a single-channel image in `bins` equal bins over [0, full_scale]; values
// outside fall into the end bins. With 256 bins, each 8-bit DN has its own bin.
std::vector<double> IntensityHistogram(const cv::Mat& image, double full_scale, int bins);

// CV_8UC3 plot on white: "before" filled light blue with a blue outline, "after" a red line;
// the x axis is intensity as a fraction of each image's full scale (so an electron image and its
// DN frame compare), with ticks, axis labels and a legend.
cv::Mat PlotHistograms(const cv::Mat& before,
                       double before_full_scale,
                       const cv::Mat& after,
                       double after_full_scale,
                       const HistogramPlotOptions& options = {});

// Writes a plot as PNG, atomically (core/image_io.h). Throws InputError on failure.
void WriteHistogramPlot(const std::string& path, const cv::Mat& plot);

}  // namespace celestim
