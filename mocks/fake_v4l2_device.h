// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// A userspace fake of a V4L2 capture device's ioctl contract, behind the system-call seam of the
// V4L2 backend (camera_drivers/v4l2_system.h): where no kernel device can exist (CI kernels have
// no V4L2 core, modules, CUSE or USB stack), the backend runs unchanged against this.
//
// What it implements, as a driver does: VIDIOC_QUERYCAP, ENUM_FMT, G/S_FMT (an unsupported
// or refused format is answered with another one, which the caller must notice), ENUM_FRAMESIZES
// (one discrete size), QUERYCTRL (with V4L2_CTRL_FLAG_NEXT_CTRL) / G_CTRL / S_CTRL for
// EXPOSURE_AUTO, EXPOSURE_ABSOLUTE and GAIN (ERANGE outside the limits), G/S_PARM, REQBUFS,
// QUERYBUF, mmap, QBUF, DQBUF (FIFO: buffers come back in the order they were queued), STREAMON
// / STREAMOFF, poll. Other requests fail with ENOTTY.
//
// It checks the caller: queueing a buffer the driver already holds, dequeuing while not
// streaming, unmapping what was not mapped are protocol errors (EINVAL, and counted). Faults are
// injectable: EINTR from poll, EAGAIN from DQBUF, and an unplug after N frames (poll then
// reports POLLERR and every call fails with ENODEV).
//
// Frames are ready as soon as a buffer is queued (no frame period); `Pause` makes poll time out.
// Thread safety: one thread, as the backend.
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "camera_drivers/v4l2_system.h"

namespace celestim {

// Bytes of frame `sequence` in `fourcc` at `size` (GREY, Y10, Y12, Y16, YUYV by default).
using FakeV4l2FrameSource = std::function<std::vector<std::uint8_t>(
    std::uint32_t sequence, std::uint32_t fourcc, cv::Size size)>;

// The gray image every default frame carries: value(x, y) = (x * 3 + y * 5 + sequence * 11)
// modulo 2^bits (bits 8 for GREY and YUYV's luma, 10, 12, 16 for Y10, Y12, Y16).
cv::Mat FakeV4l2Luma(std::uint32_t sequence, cv::Size size, int bits);
std::vector<std::uint8_t> FakeV4l2Frame(std::uint32_t sequence,
                                        std::uint32_t fourcc,
                                        cv::Size size);

struct FakeV4l2Options {
  std::string path = "/dev/video0";
  std::string card = "celestim fake V4L2 camera";
  bool capture = true;    // V4L2_CAP_VIDEO_CAPTURE
  bool streaming = true;  // V4L2_CAP_STREAMING
  // Formats offered, in VIDIOC_ENUM_FMT order (fourcc codes). Empty: GREY.
  std::vector<std::uint32_t> formats;
  // Offered but refused by S_FMT, which then answers with the first offered format that is not
  // refused (as drivers do).
  std::vector<std::uint32_t> refused_formats;
  cv::Size size{64, 48};
  // Limits of the controls (EXPOSURE_ABSOLUTE in 100 us units; GAIN raw).
  int exposure_min = 1;
  int exposure_max = 10000;
  int exposure_default = 100;
  int gain_min = 0;
  int gain_max = 255;
  unsigned int max_buffers = 32;
  FakeV4l2FrameSource frame_source = FakeV4l2Frame;
};

class FakeV4l2Device final : public V4l2System {
 public:
  explicit FakeV4l2Device(FakeV4l2Options options = {});

  int Open(const std::string& path, int flags) override;
  int Close(int fd) override;
  int Ioctl(int fd, unsigned long request, void* arg) override;
  void* Mmap(std::size_t length, int prot, int flags, int fd, std::int64_t offset) override;
  int Munmap(void* address, std::size_t length) override;
  int Poll(int fd, short events, short* revents, int timeout_ms) override;
  std::vector<std::string> DevicePaths() override { return {options_.path}; }

  // Faults: the next `count` polls fail with `error` (EINTR); the next `count` DQBUFs fail
  // with `error` (EAGAIN); after `frames` more dequeued frames the device is unplugged.
  void FailNextPolls(int error, int count);
  void FailNextDequeues(int error, int count);
  void UnplugAfterFrames(int frames);
  void Pause(bool paused) { paused_ = paused; }

  // What the caller did.
  const std::vector<std::uint32_t>& dequeued() const { return dequeued_; }
  const std::vector<std::uint32_t>& requeued() const { return requeued_; }  // QBUF while streaming
  const std::vector<std::string>& protocol_errors() const { return protocol_errors_; }
  std::uint32_t fourcc() const { return fourcc_; }
  int exposure() const { return exposure_; }
  int open_descriptors() const { return open_descriptors_; }
  int mapped_buffers() const;
  bool streaming() const { return streaming_; }
  int failed_polls() const { return failed_polls_; }
  int failed_dequeues() const { return failed_dequeues_; }

 private:
  enum class BufferState { kUser, kQueued };
  struct Buffer {
    std::vector<std::uint8_t> bytes;
    BufferState state = BufferState::kUser;
    bool mapped = false;
  };

  int Fail(int error);
  int ProtocolError(const std::string& what);
  bool Offered(std::uint32_t fourcc) const;
  bool Refused(std::uint32_t fourcc) const;
  void FillFormat(void* format) const;
  std::uint32_t BytesPerLine() const;
  std::uint32_t ImageBytes() const;
  int QueryControl(void* arg) const;
  int GetControl(void* arg) const;
  int SetControl(void* arg);
  int RequestBuffers(void* arg);
  int QueryBuffer(void* arg) const;
  int Queue(void* arg);
  int Dequeue(void* arg);

  FakeV4l2Options options_;
  std::uint32_t fourcc_;
  int open_descriptors_ = 0;
  int next_fd_ = 100;
  std::vector<Buffer> buffers_;
  std::vector<std::uint32_t> queue_;  // FIFO of queued buffer indices
  bool streaming_ = false;
  bool paused_ = false;
  bool unplugged_ = false;
  int frames_until_unplug_ = -1;
  int poll_failures_left_ = 0;
  int poll_failure_errno_ = 0;
  int dequeue_failures_left_ = 0;
  int dequeue_failure_errno_ = 0;
  int failed_polls_ = 0;
  int failed_dequeues_ = 0;
  int exposure_;
  int exposure_auto_ = 3;  // V4L2_EXPOSURE_APERTURE_PRIORITY, as webcams start
  int gain_;
  std::uint32_t frame_interval_numerator_ = 1;
  std::uint32_t frame_interval_denominator_ = 30;
  std::uint32_t sequence_ = 0;
  std::vector<std::uint32_t> dequeued_;
  std::vector<std::uint32_t> requeued_;
  std::vector<std::string> protocol_errors_;
};

}  // namespace celestim
