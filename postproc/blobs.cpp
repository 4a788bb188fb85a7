// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/blobs.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/errors.h"

namespace celestim {
namespace {

constexpr std::size_t kFloatBins = 4096;

template <typename T>
void CountValues(const cv::Mat& image, std::vector<std::uint64_t>& counts) {
  for (int row = 0; row < image.rows; ++row) {
    const T* line = image.ptr<T>(row);
    for (int col = 0; col < image.cols; ++col) ++counts[line[col]];
  }
}

void CountFloatValues(const cv::Mat& image,
                      double lower,
                      double bin_width,
                      std::vector<std::uint64_t>& counts) {
  const double last = static_cast<double>(counts.size() - 1);
  for (int row = 0; row < image.rows; ++row) {
    const float* line = image.ptr<float>(row);
    for (int col = 0; col < image.cols; ++col) {
      const double bin = std::min(std::floor((line[col] - lower) / bin_width), last);
      ++counts[static_cast<std::size_t>(std::max(bin, 0.0))];
    }
  }
}

// Appends the runs of pixels above `threshold` in one row.
template <typename T, typename Threshold>
void AppendRuns(
    const T* line, int cols, Threshold threshold, int row, std::vector<ForegroundRun>& runs) {
  int col = 0;
  while (col < cols) {
    while (col < cols && !(line[col] > threshold)) ++col;
    if (col == cols) break;
    const int begin = col;
    while (col < cols && line[col] > threshold) ++col;
    runs.push_back({row, begin, col});
  }
}

// For integer images, v > t ⇔ v > ⌊t⌋: compare in the pixel type's own arithmetic.
template <typename T>
void AppendRowRuns(const cv::Mat& image,
                   double threshold,
                   int row,
                   std::vector<ForegroundRun>& runs) {
  const T* line = image.ptr<T>(row);
  if constexpr (std::is_integral_v<T>) {
    const double t = std::clamp(std::floor(threshold), -1.0, 65535.0);
    AppendRuns(line, image.cols, static_cast<int>(t), row, runs);
  } else {
    AppendRuns(line, image.cols, threshold, row, runs);
  }
}

int FindRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    const std::size_t k = static_cast<std::size_t>(i);
    parent[k] = parent[static_cast<std::size_t>(parent[k])];  // path halving
    i = parent[k];
  }
  return i;
}

// The smaller index stays the root, so a component's root is its first run in raster order.
void Unite(std::vector<int>& parent, int a, int b) {
  a = FindRoot(parent, a);
  b = FindRoot(parent, b);
  if (a == b) return;
  parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

// Joins each run of the current row to the runs of the previous row it touches (4-connected:
// sharing a column; 8-connected: also diagonally).
void LinkRows(BlobWorkspace& ws,
              std::size_t previous_begin,
              std::size_t current_begin,
              int connectivity) {
  const int slack = connectivity == 8 ? 1 : 0;
  const std::size_t current_end = ws.runs.size();
  std::size_t j = previous_begin;
  for (std::size_t i = current_begin; i < current_end; ++i) {
    const ForegroundRun& run = ws.runs[i];
    while (j < current_begin && ws.runs[j].end + slack <= run.begin) ++j;
    for (std::size_t k = j; k < current_begin && ws.runs[k].begin < run.end + slack; ++k) {
      Unite(ws.parent, static_cast<int>(i), static_cast<int>(k));
    }
  }
}

void LabelRuns(const cv::Mat& image, double threshold, int connectivity, BlobWorkspace& ws) {
  ws.runs.clear();
  ws.parent.clear();
  std::size_t previous_begin = 0;
  for (int row = 0; row < image.rows; ++row) {
    const std::size_t current_begin = ws.runs.size();
    switch (image.depth()) {
      case CV_8U:
        AppendRowRuns<std::uint8_t>(image, threshold, row, ws.runs);
        break;
      case CV_16U:
        AppendRowRuns<std::uint16_t>(image, threshold, row, ws.runs);
        break;
      default:
        AppendRowRuns<float>(image, threshold, row, ws.runs);
    }
    for (std::size_t i = current_begin; i < ws.runs.size(); ++i) {
      ws.parent.push_back(static_cast<int>(i));
    }
    if (row > 0) LinkRows(ws, previous_begin, current_begin, connectivity);
    previous_begin = current_begin;
  }
}

// Area and bounds of every component, at its root; parent[] is flattened to the roots.
void SumComponents(BlobWorkspace& ws) {
  ws.stats.resize(ws.runs.size());
  for (std::size_t i = 0; i < ws.runs.size(); ++i) {
    const int root = FindRoot(ws.parent, static_cast<int>(i));
    ws.parent[i] = root;
    const ForegroundRun& run = ws.runs[i];
    ComponentStats& c = ws.stats[static_cast<std::size_t>(root)];
    if (root == static_cast<int>(i)) c = {0, run.begin, run.row, run.end - 1, run.row};
    c.area_px += run.end - run.begin;
    c.u0 = std::min(c.u0, run.begin);
    c.u1 = std::max(c.u1, run.end - 1);
    c.v1 = run.row;  // runs come in row order
  }
}

// Accumulates the CoB sums over the runs of the grouped components.
template <typename T>
void AccumulateBrightness(const cv::Mat& image,
                          const BlobWorkspace& ws,
                          double background,
                          double sums[6]) {
  for (std::size_t i = 0; i < ws.runs.size(); ++i) {
    if (!ws.grouped[static_cast<std::size_t>(ws.parent[i])]) continue;
    const ForegroundRun& run = ws.runs[i];
    const T* values = image.ptr<T>(run.row);
    double w_run = 0, wu_run = 0;
    for (int col = run.begin; col < run.end; ++col) {
      const double w = std::max(static_cast<double>(values[col]) - background, 0.0);
      w_run += w;
      wu_run += w * (col + 0.5);
    }
    const double n = run.end - run.begin, v = run.row + 0.5;
    sums[0] += w_run;
    sums[1] += wu_run;
    sums[2] += w_run * v;
    sums[3] += n;
    sums[4] += n * 0.5 * (run.begin + run.end);  // Σ (col + 0.5) over the run
    sums[5] += n * v;
  }
}

PixelBox UnionBox(const PixelBox& a, const PixelBox& b) {
  const int u0 = std::min(a.u_px, b.u_px), v0 = std::min(a.v_px, b.v_px);
  const int u1 = std::max(a.u_px + a.width_px, b.u_px + b.width_px);
  const int v1 = std::max(a.v_px + a.height_px, b.v_px + b.height_px);
  return {u0, v0, u1 - u0, v1 - v0};
}

}  // namespace

void BlobOptions::Check() const {
  if (threshold_method == ThresholdMethod::kFixed && !std::isfinite(fixed_threshold)) {
    throw InputError("postproc: blobs.fixed_threshold: must be finite");
  }
  if (num_blobs < 1) throw InputError("postproc: blobs.num_blobs: must be ≥ 1");
  if (connectivity != 4 && connectivity != 8) {
    throw InputError("postproc: blobs.connectivity: must be 4 or 8");
  }
  if (min_blob_area_px < 1) throw InputError("postproc: blobs.min_blob_area_px: must be ≥ 1");
}

void CheckPostprocImage(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw InputError(what + ": empty image (no pixels)");
  if (image.channels() != 1) {
    throw InputError(what + ": expected a single-channel image, got " +
                     std::to_string(image.channels()) + " channels");
  }
  const int depth = image.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
    throw InputError(what + ": expected an 8-bit, 16-bit or float32 image");
  }
  if (depth == CV_32F && !cv::checkRange(image, true)) {
    throw InputError(what + ": image has NaN or infinite pixels");
  }
}

void IntensityHistogram::Build(const cv::Mat& image) {
  CheckPostprocImage(image, "histogram");
  counts_.assign(image.depth() == CV_8U ? 256 : image.depth() == CV_16U ? 65536 : kFloatBins, 0);
  integer_ = image.depth() != CV_32F;
  if (integer_) {
    lower_ = 0;
    bin_width_ = 1;
    if (image.depth() == CV_8U) {
      CountValues<std::uint8_t>(image, counts_);
    } else {
      CountValues<std::uint16_t>(image, counts_);
    }
    return;
  }
  double lo = 0, hi = 0;
  cv::minMaxLoc(image, &lo, &hi);
  lower_ = lo;
  // A constant image: every pixel in bin 0, any positive width will do.
  bin_width_ = hi > lo ? (hi - lo) / static_cast<double>(kFloatBins) : 1.0;
  CountFloatValues(image, lower_, bin_width_, counts_);
}

double IntensityHistogram::OtsuThreshold() const {
  double total = 0, total_sum = 0;
  std::size_t first = counts_.size(), last = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (!counts_[i]) continue;
    total += static_cast<double>(counts_[i]);
    total_sum += static_cast<double>(counts_[i]) * static_cast<double>(i);
    first = std::min(first, i);
    last = i;
  }
  if (first >= last) return ValueOfBin(first);  // constant image: nothing above its value
  double w0 = 0, sum0 = 0, best = -1;
  std::size_t run_begin = first, run_end = first;
  for (std::size_t t = first; t < last; ++t) {
    w0 += static_cast<double>(counts_[t]);
    sum0 += static_cast<double>(counts_[t]) * static_cast<double>(t);
    const double w1 = total - w0;
    const double difference = sum0 / w0 - (total_sum - sum0) / w1;
    const double variance = w0 * w1 * difference * difference;
    if (variance > best) {
      best = variance;
      run_begin = run_end = t;
    } else if (variance == best && run_end + 1 == t) {
      run_end = t;  // an empty bin: same classes, same variance
    }
  }
  const std::size_t t = run_begin + (run_end - run_begin) / 2;
  // Integer images: the last background value. Float images: the upper edge of bin t.
  return integer_ ? ValueOfBin(t) : ValueOfBin(t + 1);
}

double IntensityHistogram::MedianAtOrBelow(double threshold, double fallback) const {
  std::uint64_t below = 0;
  std::size_t end = 0;  // bins [0, end) hold values ≤ threshold
  while (end < counts_.size() && (integer_ ? ValueOfBin(end) : ValueOfBin(end + 1)) <= threshold) {
    below += counts_[end++];
  }
  if (below == 0) return fallback;
  const std::uint64_t half = (below + 1) / 2;
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < end; ++i) {
    seen += counts_[i];
    if (seen >= half) return integer_ ? ValueOfBin(i) : ValueOfBin(i) + 0.5 * bin_width_;
  }
  return fallback;
}

BlobGroup FindBlobs(const cv::Mat& image,
                    double threshold,
                    double background_value,
                    const BlobOptions& options,
                    BlobWorkspace& ws) {
  options.Check();
  CheckPostprocImage(image, "blob analysis");
  BlobGroup group;
  group.threshold = threshold;
  group.background_value = background_value;
  LabelRuns(image, threshold, options.connectivity, ws);
  SumComponents(ws);
  ws.order.clear();
  for (std::size_t i = 0; i < ws.runs.size(); ++i) {
    if (ws.parent[i] == static_cast<int>(i) && ws.stats[i].area_px >= options.min_blob_area_px) {
      ws.order.push_back(static_cast<int>(i));
    }
  }
  group.num_components = static_cast<int>(ws.order.size());
  const auto area = [&](int id) { return ws.stats[static_cast<std::size_t>(id)].area_px; };
  // Largest first; equal areas keep raster order (roots are first runs, in scan order).
  std::stable_sort(
      ws.order.begin(), ws.order.end(), [&](int a, int b) { return area(a) > area(b); });
  const std::size_t n = std::min(ws.order.size(), static_cast<std::size_t>(options.num_blobs));
  ws.grouped.assign(ws.runs.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int id = ws.order[i];
    const ComponentStats& c = ws.stats[static_cast<std::size_t>(id)];
    const PixelBox box = {c.u0, c.v0, c.u1 - c.u0 + 1, c.v1 - c.v0 + 1};
    group.blobs.push_back({id, box, c.area_px});
    group.box = i == 0 ? box : UnionBox(group.box, box);
    group.area_px += c.area_px;
    ws.grouped[static_cast<std::size_t>(id)] = 1;
  }
  if (group.Empty()) return group;
  double sums[6] = {0, 0, 0, 0, 0, 0};
  switch (image.depth()) {
    case CV_8U:
      AccumulateBrightness<std::uint8_t>(image, ws, background_value, sums);
      break;
    case CV_16U:
      AccumulateBrightness<std::uint16_t>(image, ws, background_value, sums);
      break;
    default:
      AccumulateBrightness<float>(image, ws, background_value, sums);
  }
  group.cob_px = sums[0] > 0 ? Eigen::Vector2d(sums[1] / sums[0], sums[2] / sums[0])
                             : Eigen::Vector2d(sums[4] / sums[3], sums[5] / sums[3]);
  return group;
}

}  // namespace celestim
