// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Adaptive sampling to an error target (RenderSettings::error_target, docs/config.md "Adaptive
// sampling"). Pass 1 traces every pixel's centre. Pass 2 refines a pixel whose 3×3 neighbourhood
// disagrees: another body or the background, lit against shadowed, or a second difference of
// the centre values that a discontinuity or strong curvature inside the pixel would leave above
// the target. A refined pixel is sampled on stratified k × k grids, k = 4, 8, 16, ..., each level
// keeping the last one's samples and filling the empty cells of its finer grid (so a pixel that
// stops at k² samples traced k² + 1); the four interleaved (k/2)² sub-grids (cells of even/odd
// column and row) are each an estimate of the pixel, so the spread of their means estimates the
// error of the whole grid's mean, and the pixel stops at the first level where z · that error ≤
// relative · max(mean, floor · full scale).
//
// Every random number depends on (seed, pixel, level, sample), and every decision on pass 1's
// values: the image does not depend on the number of threads.

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

#include "render/render_scene.h"

namespace celestim::render_detail {
namespace {

// What a pixel's centre ray met: 0 the background, else 2 (body + 1) + lit.
int PixelKey(bool hit, const PixelRecord& record) {
  return hit ? 2 * (record.body + 1) + (record.lit ? 1 : 0) : 0;
}

// A refinement sample: its position in the pixel ([0, 1)²), filter weight and weighted value.
struct WeightedSample {
  double x = 0, y = 0, weight = 0, value = 0;
};

// The cell of a side × side grid over the pixel that holds `sample`.
std::size_t CellOf(const WeightedSample& sample, int side) {
  const int cx = std::min(static_cast<int>(sample.x * side), side - 1);
  const int cy = std::min(static_cast<int>(sample.y * side), side - 1);
  return static_cast<std::size_t>(cy) * side + cx;
}

// Sample ids of refinement level L start at (L + 1) · kLevelStride, apart from pass 1's id 0.
constexpr std::uint64_t kLevelStride = std::uint64_t{1} << 32;

// The tiles (FrameTracer::ForEachTile's grid) whose pass-1 keys and values are all zero:
// background, whether traced or not. Where a tile and its eight neighbours are blank, no pixel of
// it can need refinement: NeedsRefinement looks one pixel around and finds equal keys and zero
// second differences there. Untraced tiles stay blank (zero keys, zero radiance).
class BlankTiles {
 public:
  BlankTiles(int width, int height)
      : tiles_x_((width + kTilePx - 1) / kTilePx),
        tiles_y_((height + kTilePx - 1) / kTilePx),
        width_(width),
        blank_(static_cast<std::size_t>(tiles_x_) * tiles_y_, 1) {}

  void Mark(std::size_t tile_index,
            const tbb::blocked_range2d<int>& tile,
            const std::vector<int>& keys,
            const cv::Mat& radiance) {
    blank_[tile_index] = AllZero(tile, keys, radiance) ? 1 : 0;
  }

  bool AllAround(std::size_t tile_index) const {
    const int tx = static_cast<int>(tile_index) % tiles_x_;
    const int ty = static_cast<int>(tile_index) / tiles_x_;
    for (int y = std::max(0, ty - 1); y <= std::min(tiles_y_ - 1, ty + 1); ++y) {
      for (int x = std::max(0, tx - 1); x <= std::min(tiles_x_ - 1, tx + 1); ++x) {
        if (!blank_[static_cast<std::size_t>(y) * tiles_x_ + x]) return false;
      }
    }
    return true;
  }

 private:
  bool AllZero(const tbb::blocked_range2d<int>& tile,
               const std::vector<int>& keys,
               const cv::Mat& radiance) const {
    for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
      const float* values = radiance.ptr<float>(row);
      const int* row_keys = keys.data() + static_cast<std::size_t>(row) * width_;
      for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
        if (row_keys[col] != 0 || values[col] != 0) return false;
      }
    }
    return true;
  }

  int tiles_x_, tiles_y_, width_;
  std::vector<unsigned char> blank_;
};

}  // namespace

bool FrameTracer::NeedsRefinement(const cv::Mat& centre,
                                  const std::vector<int>& keys,
                                  int col,
                                  int row,
                                  double threshold_scale) const {
  const int width = centre.cols, height = centre.rows;
  const int key = keys[static_cast<std::size_t>(row) * width + col];
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const int r = row + dr, c = col + dc;
      if (r < 0 || c < 0 || r >= height || c >= width) continue;
      if (keys[static_cast<std::size_t>(r) * width + c] != key) return true;
    }
  }
  const double value = centre.at<float>(row, col);
  const double threshold =
      threshold_scale *
      std::max(value, scene->render.error_target->floor * scene->RadianceFullScale());
  // Second differences along the rows, columns and both diagonals.
  static constexpr int kAxes[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (const auto& axis : kAxes) {
    const int c0 = col - axis[0], r0 = row - axis[1], c1 = col + axis[0], r1 = row + axis[1];
    if (c0 < 0 || c1 < 0 || r0 < 0 || r1 < 0 || c0 >= width || c1 >= width || r0 >= height ||
        r1 >= height) {
      continue;
    }
    const double second = centre.at<float>(r0, c0) + centre.at<float>(r1, c1) - 2.0 * value;
    if (std::abs(second) > threshold) return true;
  }
  return false;
}

void FrameTracer::TraceAdaptive(cv::Mat& radiance, RayCounts& totals, AdaptiveCounts& adaptive) {
  const CameraModel& camera = scene->camera;
  const RenderSettings& settings = scene->render;
  const ErrorTargetDesc& target = *settings.error_target;
  const int width = camera.width(), height = camera.height();
  const double footprint_px = settings.gaussian_filter ? 6.0 * settings.filter_sigma_px : 1.0;
  const double inv_two_sigma2 = 0.5 / (settings.filter_sigma_px * settings.filter_sigma_px);
  const double reach_px = settings.gaussian_filter ? 0.5 * footprint_px : 0.0;
  const double floor = target.floor * scene->RadianceFullScale();
  std::vector<int> keys(static_cast<std::size_t>(width) * height, 0);
  std::atomic<std::size_t> primary{0}, shadow{0}, bounce{0}, hit_pixels{0}, refined{0},
      not_converged{0};
  std::array<std::atomic<std::size_t>, 16> at_level{};
  const auto add_counts = [&](const RayCounts& counts) {
    primary += counts.primary;
    shadow += counts.shadow;
    bounce += counts.bounce;
  };
  if (cull_tiles) CacheTileCones(reach_px);
  BlankTiles blank_tiles(width, height);
  // Pass 1: the pixel centres (in packets of 16 unless packets are off; the same values).
  const bool packets = data_.packet_rays;
  if (packets) {
    CacheCentreDirections();
    SizeRecords(static_cast<std::size_t>(width) * height);
  }
  const PixelSampling centres{1, true, 1.0, 0.0};
  arena.execute([&] {
    ForEachTile([&](std::size_t tile_index, const tbb::blocked_range2d<int>& tile) {
      // An untraced tile keeps its zero keys; its records are not read (labels of an adaptive
      // frame trace their own rays), so they are reset only where the tile is traced.
      if (!TileMayHit(tile_index, reach_px)) {
        return;
      }
      if (packets) ResetRecords(tile, width, record_buffer);
      TileContexts contexts;
      RayCounts counts;
      std::size_t tile_hits = 0;
      if (packets) {
        TracePixelPackets(tile, centres, radiance, contexts, counts, tile_hits, &record_buffer);
        for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
          for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
            const std::size_t pixel_index = static_cast<std::size_t>(row) * width + col;
            const PixelRecord& record = record_buffer[pixel_index];
            keys[pixel_index] = PixelKey(record.body >= 0, record);
          }
        }
      }
      for (int row = tile.rows().begin(); !packets && row < tile.rows().end(); ++row) {
        for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
          const std::uint64_t pixel_index = static_cast<std::uint64_t>(row) * width + col;
          SampleStream stream(settings.seed, pixel_index, 0);
          PixelRecord record;
          bool hit_any = false;
          const double value = TraceCameraRay(camera.Unproject({col + 0.5, row + 0.5}),
                                              SampleIndex{0, 1},
                                              stream,
                                              contexts.primary,
                                              contexts.secondary,
                                              counts,
                                              hit_any,
                                              &record);
          radiance.at<float>(row, col) = static_cast<float>(value);
          keys[pixel_index] = PixelKey(hit_any, record);
          tile_hits += hit_any;
        }
      }
      add_counts(counts);
      hit_pixels += tile_hits;
      blank_tiles.Mark(tile_index, tile, keys, radiance);
    });
  });

  // Pass 2: stratified levels where the neighbourhood disagrees, written to a copy so that every
  // decision reads pass 1's values.
  cv::Mat refined_image = radiance.clone();
  arena.execute([&] {
    ForEachTile([&](std::size_t tile_index, const tbb::blocked_range2d<int>& tile) {
      if (data_.skip_empty_tiles && blank_tiles.AllAround(tile_index)) return;
      TileContexts contexts;
      RayCounts counts;
      std::vector<WeightedSample> samples;
      std::vector<bool> occupied;
      for (int row = tile.rows().begin(); row < tile.rows().end(); ++row) {
        for (int col = tile.cols().begin(); col < tile.cols().end(); ++col) {
          if (!NeedsRefinement(radiance, keys, col, row, 2.0 * target.relative)) continue;
          const std::uint64_t pixel_index = static_cast<std::uint64_t>(row) * width + col;
          // Levels of side 4, 8, 16, ...: each keeps the samples of the last and adds one in
          // every empty cell of its finer grid, so the union is stratified on that grid.
          samples.clear();
          double estimate = radiance.at<float>(row, col);
          int level = 0, used_level = 0;
          bool converged = false;
          for (int side = 4; side * side <= target.max_samples_per_pixel; side *= 2, ++level) {
            used_level = level;
            occupied.assign(static_cast<std::size_t>(side) * side, false);
            for (const WeightedSample& sample : samples) occupied[CellOf(sample, side)] = true;
            // The level's new samples, in cell order, 16 rays to a packet (one by one with
            // packets off): the same values either way.
            CameraRayLane lanes[16];
            std::optional<SampleStream> streams[16];
            WeightedSample pending[16];
            int count = 0;
            const auto trace_pending = [&] {
              if (count == 0) return;
              if (packets) {
                TraceCameraPacket(lanes, count, contexts, counts);
              } else {
                for (int k = 0; k < count; ++k) {
                  bool hit_any = false;
                  lanes[k].value = TraceCameraRay(lanes[k].dir,
                                                  lanes[k].index,
                                                  *lanes[k].stream,
                                                  contexts.secondary,
                                                  contexts.secondary,
                                                  counts,
                                                  hit_any,
                                                  nullptr);
                }
              }
              for (int k = 0; k < count; ++k) {
                pending[k].value = pending[k].weight * lanes[k].value;
                samples.push_back(pending[k]);
              }
              count = 0;
            };
            for (int cell = 0; cell < side * side; ++cell) {
              if (occupied[static_cast<std::size_t>(cell)]) continue;
              SampleStream& stream = streams[count].emplace(
                  settings.seed,
                  pixel_index,
                  static_cast<std::uint64_t>(level + 1) * kLevelStride + cell);
              WeightedSample& sample = pending[count];
              sample.x = ((cell % side) + stream.Next()) / side;
              sample.y = ((cell / side) + stream.Next()) / side;
              const double dx = (sample.x - 0.5) * footprint_px,
                           dy = (sample.y - 0.5) * footprint_px;
              sample.weight =
                  settings.gaussian_filter ? std::exp(-(dx * dx + dy * dy) * inv_two_sigma2) : 1.0;
              CameraRayLane& lane = lanes[count];
              lane.dir = camera.Unproject({col + 0.5 + dx, row + 0.5 + dy});
              lane.index = SampleIndex{cell, side};
              lane.stream = &stream;
              lane.record = nullptr;
              if (++count == 16) trace_pending();
            }
            trace_pending();
            // The four interleaved sub-grids (cells of even/odd column and row), one sample in
            // each cell of the half-resolution grid, are each a stratified estimate.
            double sum = 0, weight_sum = 0;
            std::array<double, 4> group_sum{}, group_weight{};
            for (const WeightedSample& sample : samples) {
              const std::size_t cell = CellOf(sample, side);
              const int group =
                  static_cast<int>((cell % side) & 1) + 2 * static_cast<int>((cell / side) & 1);
              sum += sample.value;
              weight_sum += sample.weight;
              group_sum[group] += sample.value;
              group_weight[group] += sample.weight;
            }
            estimate = sum / weight_sum;
            double spread = 0;
            for (int g = 0; g < 4; ++g) {
              const double d = group_sum[g] / group_weight[g] - estimate;
              spread += d * d;
            }
            const double standard_error = std::sqrt(spread / 3.0 / 4.0);
            if (target.z * standard_error <= target.relative * std::max(estimate, floor)) {
              converged = true;
              break;
            }
          }
          ++at_level[static_cast<std::size_t>(std::min(used_level, 15))];
          if (!converged) ++not_converged;
          refined_image.at<float>(row, col) = static_cast<float>(estimate);
          ++refined;
        }
      }
      add_counts(counts);
    });
  });
  radiance = refined_image;
  totals.primary += primary;
  totals.shadow += shadow;
  totals.bounce += bounce;
  adaptive.hit_pixels = hit_pixels;
  adaptive.refined_pixels = refined;
  adaptive.not_converged = not_converged;
  for (std::size_t l = 0; l < at_level.size(); ++l)
    adaptive.pixels_stopping_at_level[l] = at_level[l];
}

}  // namespace celestim::render_detail
