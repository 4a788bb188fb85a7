// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/frame_pool.h"

#include <atomic>

namespace celestim {
namespace {

// True when the pool's own header is the image's only reference. OpenCV counts references with
// atomic read-modify-writes; once the count is 1 no other thread can raise it (nobody else holds
// the image), so the acquire load below settles it.
bool OnlyThePoolHolds(cv::Mat& image) {
  if (image.u == nullptr) return false;
  return std::atomic_ref<int>(image.u->refcount).load(std::memory_order_acquire) == 1;
}

}  // namespace

cv::Mat FramePool::Acquire(cv::Size size, int type) {
  cv::Mat* free_other_shape = nullptr;
  for (cv::Mat& image : images_) {
    if (!OnlyThePoolHolds(image)) continue;
    if (image.size() == size && image.type() == type) return image;
    if (free_other_shape == nullptr) free_other_shape = &image;
  }
  cv::Mat image(size, type);
  ++allocations_;
  if (images_.size() < capacity_) {
    images_.push_back(image);
  } else if (free_other_shape != nullptr) {
    *free_other_shape = image;  // a new ROI or format: the old shape's image goes
  }
  return image;
}

}  // namespace celestim
