// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Frame images reused from grab to grab. A driver fills each frame into an image of its pool; an
// image goes back to the pool by itself when nobody outside holds it any more (the caller dropped
// or overwrote its Frame), so a frame still held is never written over. Without the pool every
// grab allocated a new image: at 1024² Mono16 2 MB a frame, fresh pages the kernel zeroes and
// faults in on first write.
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

namespace celestim {

class FramePool {
 public:
  // Keeps at most `capacity` images; 0 turns reuse off (every Acquire allocates).
  explicit FramePool(int capacity)
      : capacity_(capacity > 0 ? static_cast<std::size_t>(capacity) : 0) {}

  // An image of `size` and `type` that nobody outside the pool references: a free pooled one of
  // that shape, else a new one, kept when the pool has room or in place of a free image of
  // another shape. Its contents are whatever the last frame left.
  cv::Mat Acquire(cv::Size size, int type);

  // Images allocated by Acquire so far (reuses are not counted).
  std::size_t allocations() const { return allocations_; }
  std::size_t size() const { return images_.size(); }

 private:
  std::size_t capacity_;
  std::vector<cv::Mat> images_;
  std::size_t allocations_ = 0;
};

}  // namespace celestim
