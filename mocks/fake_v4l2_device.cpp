// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/fake_v4l2_device.h"

#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>
#include <utility>

namespace celestim {
namespace {

// Offsets handed out by QUERYBUF for mmap: buffer index times a page-aligned stride.
constexpr std::int64_t kOffsetStride = 1 << 24;

int BitsOf(std::uint32_t fourcc) {
  switch (fourcc) {
    case V4L2_PIX_FMT_Y10:
      return 10;
    case V4L2_PIX_FMT_Y12:
      return 12;
    case V4L2_PIX_FMT_Y16:
      return 16;
    default:
      return 8;
  }
}

void CopyName(std::uint8_t* out, std::size_t size, const std::string& name) {
  std::memset(out, 0, size);
  std::memcpy(out, name.data(), std::min(name.size(), size - 1));
}

}  // namespace

cv::Mat FakeV4l2Luma(std::uint32_t sequence, cv::Size size, int bits) {
  cv::Mat image(size, bits > 8 ? CV_16UC1 : CV_8UC1);
  const std::uint32_t mask = bits >= 32 ? 0xffffffffu : (1u << bits) - 1;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const std::uint32_t value = (static_cast<std::uint32_t>(x) * 3u +
                                   static_cast<std::uint32_t>(y) * 5u + sequence * 11u) &
                                  mask;
      if (bits > 8) {
        image.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(value);
      } else {
        image.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(value);
      }
    }
  }
  return image;
}

std::vector<std::uint8_t> FakeV4l2Frame(std::uint32_t sequence,
                                        std::uint32_t fourcc,
                                        cv::Size size) {
  const cv::Mat luma = FakeV4l2Luma(sequence, size, BitsOf(fourcc));
  std::vector<std::uint8_t> bytes;
  if (fourcc == V4L2_PIX_FMT_YUYV) {
    bytes.resize(luma.total() * 2);
    for (std::size_t i = 0; i < luma.total(); ++i) {
      bytes[2 * i] = luma.data[i];
      bytes[2 * i + 1] = 128;  // U and V: no colour
    }
    return bytes;
  }
  bytes.assign(luma.datastart, luma.dataend);  // GREY, or 16-bit little endian words
  return bytes;
}

FakeV4l2Device::FakeV4l2Device(FakeV4l2Options options)
    : options_(std::move(options)), exposure_(options_.exposure_default), gain_(options_.gain_min) {
  if (options_.formats.empty()) options_.formats = {V4L2_PIX_FMT_GREY};
  fourcc_ = options_.formats.front();
  for (std::uint32_t format : options_.formats) {
    if (!Refused(format)) {
      fourcc_ = format;
      break;
    }
  }
}

int FakeV4l2Device::Fail(int error) {
  errno = error;
  return -1;
}

int FakeV4l2Device::ProtocolError(const std::string& what) {
  protocol_errors_.push_back(what);
  return Fail(EINVAL);
}

bool FakeV4l2Device::Offered(std::uint32_t fourcc) const {
  return std::find(options_.formats.begin(), options_.formats.end(), fourcc) !=
         options_.formats.end();
}

bool FakeV4l2Device::Refused(std::uint32_t fourcc) const {
  return std::find(options_.refused_formats.begin(), options_.refused_formats.end(), fourcc) !=
         options_.refused_formats.end();
}

std::uint32_t FakeV4l2Device::BytesPerLine() const {
  const std::uint32_t width = static_cast<std::uint32_t>(options_.size.width);
  return fourcc_ == V4L2_PIX_FMT_GREY ? width : width * 2;
}

std::uint32_t FakeV4l2Device::ImageBytes() const {
  return BytesPerLine() * static_cast<std::uint32_t>(options_.size.height);
}

void FakeV4l2Device::FillFormat(void* arg) const {
  auto* format = static_cast<v4l2_format*>(arg);
  format->fmt.pix.width = static_cast<std::uint32_t>(options_.size.width);
  format->fmt.pix.height = static_cast<std::uint32_t>(options_.size.height);
  format->fmt.pix.pixelformat = fourcc_;
  format->fmt.pix.field = V4L2_FIELD_NONE;
  format->fmt.pix.bytesperline = BytesPerLine();
  format->fmt.pix.sizeimage = ImageBytes();
}

int FakeV4l2Device::Open(const std::string& path, int /*flags*/) {
  if (path != options_.path) return Fail(ENOENT);
  if (unplugged_) return Fail(ENODEV);
  ++open_descriptors_;
  return next_fd_++;
}

int FakeV4l2Device::Close(int /*fd*/) {
  if (open_descriptors_ <= 0) return ProtocolError("close of a descriptor that is not open");
  --open_descriptors_;
  return 0;
}

int FakeV4l2Device::QueryControl(void* arg) const {
  auto* control = static_cast<v4l2_queryctrl*>(arg);
  const std::uint32_t ids[] = {V4L2_CID_GAIN, V4L2_CID_EXPOSURE_AUTO, V4L2_CID_EXPOSURE_ABSOLUTE};
  std::uint32_t id = control->id;
  if ((id & V4L2_CTRL_FLAG_NEXT_CTRL) != 0) {
    const std::uint32_t after = id & ~V4L2_CTRL_FLAG_NEXT_CTRL;
    id = 0;
    for (std::uint32_t candidate : ids) {
      if (candidate > after) {
        id = candidate;
        break;
      }
    }
    if (id == 0) return -1;  // errno EINVAL below
  }
  v4l2_queryctrl result{};
  result.id = id;
  if (id == V4L2_CID_GAIN) {
    result.type = V4L2_CTRL_TYPE_INTEGER;
    CopyName(result.name, sizeof(result.name), "Gain");
    result.minimum = options_.gain_min;
    result.maximum = options_.gain_max;
    result.step = 1;
    result.default_value = options_.gain_min;
  } else if (id == V4L2_CID_EXPOSURE_AUTO) {
    result.type = V4L2_CTRL_TYPE_MENU;
    CopyName(result.name, sizeof(result.name), "Auto Exposure");
    result.minimum = 0;
    result.maximum = 3;
    result.step = 1;
    result.default_value = 3;
  } else if (id == V4L2_CID_EXPOSURE_ABSOLUTE) {
    result.type = V4L2_CTRL_TYPE_INTEGER;
    CopyName(result.name, sizeof(result.name), "Exposure Time, Absolute");
    result.minimum = options_.exposure_min;
    result.maximum = options_.exposure_max;
    result.step = 1;
    result.default_value = options_.exposure_default;
  } else {
    return -1;
  }
  *control = result;
  return 0;
}

int FakeV4l2Device::GetControl(void* arg) const {
  auto* control = static_cast<v4l2_control*>(arg);
  switch (control->id) {
    case V4L2_CID_GAIN:
      control->value = gain_;
      return 0;
    case V4L2_CID_EXPOSURE_AUTO:
      control->value = exposure_auto_;
      return 0;
    case V4L2_CID_EXPOSURE_ABSOLUTE:
      control->value = exposure_;
      return 0;
    default:
      return -1;
  }
}

int FakeV4l2Device::SetControl(void* arg) {
  const auto* control = static_cast<const v4l2_control*>(arg);
  v4l2_queryctrl limits{};
  limits.id = control->id;
  if (QueryControl(&limits) != 0) return Fail(EINVAL);
  if (control->value < limits.minimum || control->value > limits.maximum) return Fail(ERANGE);
  if (control->id == V4L2_CID_GAIN) gain_ = control->value;
  if (control->id == V4L2_CID_EXPOSURE_AUTO) exposure_auto_ = control->value;
  if (control->id == V4L2_CID_EXPOSURE_ABSOLUTE) {
    // Real drivers ignore the absolute exposure while an automatic mode is on.
    if (exposure_auto_ != V4L2_EXPOSURE_MANUAL) return Fail(EBUSY);
    exposure_ = control->value;
  }
  return 0;
}

int FakeV4l2Device::RequestBuffers(void* arg) {
  auto* request = static_cast<v4l2_requestbuffers*>(arg);
  if (request->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || request->memory != V4L2_MEMORY_MMAP) {
    return Fail(EINVAL);
  }
  if (streaming_) return Fail(EBUSY);
  if (mapped_buffers() > 0 && request->count > 0) return Fail(EBUSY);
  request->count = std::min(request->count, options_.max_buffers);
  buffers_.assign(request->count, Buffer{});
  for (Buffer& buffer : buffers_) buffer.bytes.assign(ImageBytes(), 0);
  queue_.clear();
  return 0;
}

int FakeV4l2Device::QueryBuffer(void* arg) const {
  auto* buffer = static_cast<v4l2_buffer*>(arg);
  if (buffer->index >= buffers_.size()) return -1;
  buffer->length = static_cast<std::uint32_t>(buffers_[buffer->index].bytes.size());
  buffer->m.offset = static_cast<std::uint32_t>(buffer->index * kOffsetStride);
  buffer->flags = buffers_[buffer->index].state == BufferState::kQueued ? V4L2_BUF_FLAG_QUEUED : 0;
  return 0;
}

int FakeV4l2Device::Queue(void* arg) {
  const auto* buffer = static_cast<const v4l2_buffer*>(arg);
  if (buffer->index >= buffers_.size()) {
    return ProtocolError("QBUF of buffer " + std::to_string(buffer->index) + " of " +
                         std::to_string(buffers_.size()));
  }
  Buffer& target = buffers_[buffer->index];
  if (target.state == BufferState::kQueued) {
    return ProtocolError("QBUF of buffer " + std::to_string(buffer->index) +
                         ", which the driver already holds");
  }
  target.state = BufferState::kQueued;
  queue_.push_back(buffer->index);
  if (streaming_) requeued_.push_back(buffer->index);
  return 0;
}

int FakeV4l2Device::Dequeue(void* arg) {
  if (!streaming_) return ProtocolError("DQBUF while not streaming");
  if (dequeue_failures_left_ > 0) {
    --dequeue_failures_left_;
    ++failed_dequeues_;
    return Fail(dequeue_failure_errno_);
  }
  if (queue_.empty() || paused_) return Fail(EAGAIN);
  const std::uint32_t index = queue_.front();
  queue_.erase(queue_.begin());
  Buffer& source = buffers_[index];
  source.state = BufferState::kUser;
  const std::vector<std::uint8_t> bytes = options_.frame_source(sequence_, fourcc_, options_.size);
  const std::size_t used = std::min(bytes.size(), source.bytes.size());
  std::copy_n(bytes.begin(), used, source.bytes.begin());
  auto* buffer = static_cast<v4l2_buffer*>(arg);
  buffer->index = index;
  buffer->bytesused = static_cast<std::uint32_t>(used);
  buffer->flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  buffer->field = V4L2_FIELD_NONE;
  buffer->sequence = sequence_++;
  const auto now = std::chrono::steady_clock::now().time_since_epoch();
  const auto micros = std::chrono::duration_cast<std::chrono::microseconds>(now).count();
  buffer->timestamp.tv_sec = micros / 1000000;
  buffer->timestamp.tv_usec = micros % 1000000;
  buffer->length = static_cast<std::uint32_t>(source.bytes.size());
  dequeued_.push_back(index);
  if (frames_until_unplug_ > 0 && --frames_until_unplug_ == 0) unplugged_ = true;
  return 0;
}

int FakeV4l2Device::Ioctl(int /*fd*/, unsigned long request, void* arg) {
  if (unplugged_) return Fail(ENODEV);
  int result = 0;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* capability = static_cast<v4l2_capability*>(arg);
      *capability = v4l2_capability{};
      CopyName(capability->driver, sizeof(capability->driver), "celestim-fake");
      CopyName(capability->card, sizeof(capability->card), options_.card);
      CopyName(capability->bus_info, sizeof(capability->bus_info), "fake:" + options_.path);
      capability->device_caps = (options_.capture ? V4L2_CAP_VIDEO_CAPTURE : 0u) |
                                (options_.streaming ? V4L2_CAP_STREAMING : 0u);
      capability->capabilities = capability->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* description = static_cast<v4l2_fmtdesc*>(arg);
      if (description->index >= options_.formats.size()) return Fail(EINVAL);
      description->pixelformat = options_.formats[description->index];
      return 0;
    }
    case VIDIOC_G_FMT:
      FillFormat(arg);
      return 0;
    case VIDIOC_S_FMT: {
      if (streaming_ || !buffers_.empty()) return Fail(EBUSY);
      const auto* format = static_cast<const v4l2_format*>(arg);
      const std::uint32_t wanted = format->fmt.pix.pixelformat;
      if (Offered(wanted) && !Refused(wanted)) fourcc_ = wanted;
      FillFormat(arg);  // the size is the one size the fake has
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES: {
      auto* size = static_cast<v4l2_frmsizeenum*>(arg);
      if (size->index > 0 || !Offered(size->pixel_format)) return Fail(EINVAL);
      size->type = V4L2_FRMSIZE_TYPE_DISCRETE;
      size->discrete.width = static_cast<std::uint32_t>(options_.size.width);
      size->discrete.height = static_cast<std::uint32_t>(options_.size.height);
      return 0;
    }
    case VIDIOC_QUERYCTRL:
      result = QueryControl(arg);
      return result == 0 ? 0 : Fail(EINVAL);
    case VIDIOC_G_CTRL:
      result = GetControl(arg);
      return result == 0 ? 0 : Fail(EINVAL);
    case VIDIOC_S_CTRL:
      return SetControl(arg);
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* parameters = static_cast<v4l2_streamparm*>(arg);
      if (request == VIDIOC_S_PARM && parameters->parm.capture.timeperframe.denominator != 0) {
        frame_interval_numerator_ = parameters->parm.capture.timeperframe.numerator;
        frame_interval_denominator_ = parameters->parm.capture.timeperframe.denominator;
      }
      parameters->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      parameters->parm.capture.timeperframe.numerator = frame_interval_numerator_;
      parameters->parm.capture.timeperframe.denominator = frame_interval_denominator_;
      return 0;
    }
    case VIDIOC_REQBUFS:
      return RequestBuffers(arg);
    case VIDIOC_QUERYBUF:
      result = QueryBuffer(arg);
      return result == 0 ? 0 : Fail(EINVAL);
    case VIDIOC_QBUF:
      return Queue(arg);
    case VIDIOC_DQBUF:
      return Dequeue(arg);
    case VIDIOC_STREAMON:
      if (buffers_.empty()) return ProtocolError("STREAMON without buffers");
      streaming_ = true;
      return 0;
    case VIDIOC_STREAMOFF:
      streaming_ = false;
      queue_.clear();
      for (Buffer& buffer : buffers_) buffer.state = BufferState::kUser;
      return 0;
    default:
      return Fail(ENOTTY);
  }
}

void* FakeV4l2Device::Mmap(
    std::size_t length, int /*prot*/, int /*flags*/, int /*fd*/, std::int64_t offset) {
  const std::int64_t index = offset / kOffsetStride;
  if (offset % kOffsetStride != 0 || index < 0 ||
      index >= static_cast<std::int64_t>(buffers_.size()) ||
      length != buffers_[static_cast<std::size_t>(index)].bytes.size()) {
    protocol_errors_.push_back("mmap of offset " + std::to_string(offset) + " length " +
                               std::to_string(length) + " that QUERYBUF did not give");
    errno = EINVAL;
    return MAP_FAILED;
  }
  Buffer& buffer = buffers_[static_cast<std::size_t>(index)];
  buffer.mapped = true;
  return buffer.bytes.data();
}

int FakeV4l2Device::Munmap(void* address, std::size_t length) {
  for (Buffer& buffer : buffers_) {
    if (buffer.bytes.data() == address && buffer.bytes.size() == length && buffer.mapped) {
      buffer.mapped = false;
      return 0;
    }
  }
  return ProtocolError("munmap of memory that was not mapped");
}

int FakeV4l2Device::Poll(int /*fd*/, short events, short* revents, int timeout_ms) {
  *revents = 0;
  if (poll_failures_left_ > 0) {
    --poll_failures_left_;
    ++failed_polls_;
    return Fail(poll_failure_errno_);
  }
  if (unplugged_) {
    *revents = POLLERR;
    return 1;
  }
  if (streaming_ && !paused_ && !queue_.empty()) {
    *revents = static_cast<short>(events & POLLIN);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(std::max(timeout_ms, 0)));
  return 0;
}

void FakeV4l2Device::FailNextPolls(int error, int count) {
  poll_failure_errno_ = error;
  poll_failures_left_ = count;
}

void FakeV4l2Device::FailNextDequeues(int error, int count) {
  dequeue_failure_errno_ = error;
  dequeue_failures_left_ = count;
}

void FakeV4l2Device::UnplugAfterFrames(int frames) {
  frames_until_unplug_ = frames;
  if (frames <= 0) unplugged_ = true;
}

int FakeV4l2Device::mapped_buffers() const {
  return static_cast<int>(
      std::count_if(buffers_.begin(), buffers_.end(), [](const Buffer& b) { return b.mapped; }));
}

}  // namespace celestim
