// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <utility>

#include "camera_drivers/frame_pool.h"
#include "core/errors.h"

namespace celestim {
namespace {

using Clock = std::chrono::steady_clock;

// One exposure unit of V4L2_CID_EXPOSURE_ABSOLUTE (videodev2.h: "in 100 us units").
constexpr double kExposureUnitS = 100e-6;

struct FormatChoice {
  std::uint32_t fourcc;
  PixelFormat format;  // what the image becomes
};

// Native monochrome first, then formats converted to gray (luma).
constexpr std::array<FormatChoice, 8> kFormatPreference{{
    {V4L2_PIX_FMT_GREY, PixelFormat::kMono8},
    {V4L2_PIX_FMT_Y10, PixelFormat::kMono10},
    {V4L2_PIX_FMT_Y12, PixelFormat::kMono12},
    {V4L2_PIX_FMT_Y16, PixelFormat::kMono16},
    {V4L2_PIX_FMT_YUYV, PixelFormat::kMono8},
    {V4L2_PIX_FMT_MJPEG, PixelFormat::kMono8},
    {V4L2_PIX_FMT_YUV420, PixelFormat::kMono8},
    {V4L2_PIX_FMT_NV12, PixelFormat::kMono8},
}};

std::string Errno(int error) { return std::strerror(error); }

bool IsUnplugged(int error) { return error == ENODEV || error == ENXIO; }

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

class V4l2Camera final : public Camera {
 public:
  V4l2Camera(std::string path, std::shared_ptr<V4l2System> system, CameraOpenOptions options)
      : path_(std::move(path)),
        system_(std::move(system)),
        options_(std::move(options)),
        frame_pool_(options_.frame_pool_images) {
    OpenOrClose();
  }
  ~V4l2Camera() override {
    ReleaseBuffers();
    if (fd_ >= 0) system_->Close(fd_);
  }
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  CameraInfo info() const override { return info_; }
  AppliedCameraSettings applied() const override { return applied_; }
  bool streaming() const override { return streaming_; }
  AppliedCameraSettings Configure(const CameraSettings& settings) override;
  std::vector<CameraFeature> Features() const override;
  void Start() override;
  void Stop() override;
  void SoftwareTrigger() override {
    throw InputError("camera '" + info_.id + "': V4L2 devices have no software trigger");
  }
  Frame Grab(double timeout_s) override;
  StreamStatistics statistics() const override { return statistics_; }

 private:
  struct MappedBuffer {
    void* start = nullptr;
    std::size_t length = 0;
  };

  void Open();
  void OpenOrClose();
  // ioctl, retried on EINTR. Returns 0 or errno.
  int Call(unsigned long request, void* arg) const;
  void CallOrThrow(unsigned long request, void* arg, const std::string& what) const;
  std::vector<std::uint32_t> OfferedFormats() const;
  std::vector<cv::Size> FrameSizes(std::uint32_t fourcc) const;
  void Negotiate(std::optional<PixelFormat> wanted, std::optional<cv::Size> size);
  std::optional<v4l2_queryctrl> QueryControl(std::uint32_t id) const;
  std::optional<std::int32_t> ReadControl(std::uint32_t id) const;
  void WriteControl(std::uint32_t id, std::int32_t value, const std::string& what);
  void ValidateControl(std::uint32_t id,
                       double value,
                       const std::string& field,
                       const std::string& unit,
                       double unit_scale) const;
  void Validate(const CameraSettings& settings) const;
  AppliedCameraSettings ReadApplied() const;
  void ReleaseBuffers();
  Frame Convert(const v4l2_buffer& buffer);
  Frame Disconnected(const std::string& why);

  std::string path_;
  std::shared_ptr<V4l2System> system_;
  CameraOpenOptions options_;
  FramePool frame_pool_;
  int fd_ = -1;
  CameraInfo info_;
  AppliedCameraSettings applied_;
  std::uint32_t fourcc_ = 0;
  std::uint32_t bytes_per_line_ = 0;
  std::uint32_t size_image_ = 0;
  std::vector<MappedBuffer> buffers_;
  bool streaming_ = false;
  bool disconnected_ = false;
  std::string disconnect_reason_;
  StreamStatistics statistics_;
};

int V4l2Camera::Call(unsigned long request, void* arg) const {
  for (;;) {
    if (system_->Ioctl(fd_, request, arg) == 0) return 0;
    if (errno != EINTR) return errno;
  }
}

void V4l2Camera::CallOrThrow(unsigned long request, void* arg, const std::string& what) const {
  const int error = Call(request, arg);
  if (error != 0) throw CameraError("camera '" + info_.id + "': " + what + ": " + Errno(error));
}

void V4l2Camera::Open() {
  info_.backend = "v4l2";
  info_.id = "v4l2:" + path_;
  info_.transport = "V4L2";
  info_.address = path_;
  fd_ = system_->Open(path_, O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    throw InputError("camera '" + info_.id + "' cannot be opened: " + Errno(errno));
  }
  v4l2_capability capability{};
  if (Call(VIDIOC_QUERYCAP, &capability) != 0) {
    throw InputError("camera '" + info_.id + "' is not a V4L2 device (VIDIOC_QUERYCAP failed)");
  }
  const std::uint32_t caps = (capability.capabilities & V4L2_CAP_DEVICE_CAPS) != 0
                                 ? capability.device_caps
                                 : capability.capabilities;
  info_.vendor = reinterpret_cast<const char*>(capability.driver);
  info_.model = reinterpret_cast<const char*>(capability.card);
  info_.serial = reinterpret_cast<const char*>(capability.bus_info);
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) {
    std::ostringstream hex;
    hex << std::hex << caps;
    throw InputError("camera '" + info_.id + "' (" + info_.model +
                     ") is not a video capture device with streaming I/O (capabilities 0x" +
                     hex.str() + ": needs VIDEO_CAPTURE and STREAMING)");
  }
  Negotiate(std::nullopt, std::nullopt);
  applied_ = ReadApplied();
}

void V4l2Camera::OpenOrClose() {
  try {
    Open();
  } catch (...) {
    // The destructor does not run for a constructor that throws.
    if (fd_ >= 0) system_->Close(fd_);
    fd_ = -1;
    throw;
  }
}

std::vector<std::uint32_t> V4l2Camera::OfferedFormats() const {
  std::vector<std::uint32_t> formats;
  for (std::uint32_t index = 0;; ++index) {
    v4l2_fmtdesc description{};
    description.index = index;
    description.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (Call(VIDIOC_ENUM_FMT, &description) != 0) break;
    formats.push_back(description.pixelformat);
  }
  return formats;
}

std::vector<cv::Size> V4l2Camera::FrameSizes(std::uint32_t fourcc) const {
  std::vector<cv::Size> sizes;
  for (std::uint32_t index = 0;; ++index) {
    v4l2_frmsizeenum size{};
    size.index = index;
    size.pixel_format = fourcc;
    if (Call(VIDIOC_ENUM_FRAMESIZES, &size) != 0) break;
    if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      sizes.emplace_back(static_cast<int>(size.discrete.width),
                         static_cast<int>(size.discrete.height));
    } else {
      // Stepwise / continuous: the largest, which is what a ROI is checked against.
      sizes.emplace_back(static_cast<int>(size.stepwise.max_width),
                         static_cast<int>(size.stepwise.max_height));
      break;
    }
  }
  return sizes;
}

// Tries the preferred formats the device offers, in order, until S_FMT keeps one: drivers
// answer an unsupported request with a format of their own choice, which is the cue to fall back.
void V4l2Camera::Negotiate(std::optional<PixelFormat> wanted, std::optional<cv::Size> size) {
  const std::vector<std::uint32_t> offered = OfferedFormats();
  v4l2_format current{};
  current.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  CallOrThrow(VIDIOC_G_FMT, &current, "VIDIOC_G_FMT");
  std::string tried;
  for (const FormatChoice& choice : kFormatPreference) {
    if (wanted && choice.format != *wanted) continue;
    if (std::find(offered.begin(), offered.end(), choice.fourcc) == offered.end()) continue;
    v4l2_format format = current;
    format.fmt.pix.pixelformat = choice.fourcc;
    if (size) {
      format.fmt.pix.width = static_cast<std::uint32_t>(size->width);
      format.fmt.pix.height = static_cast<std::uint32_t>(size->height);
    }
    format.fmt.pix.field = V4L2_FIELD_NONE;
    const int error = Call(VIDIOC_S_FMT, &format);
    tried += (tried.empty() ? "" : ", ") + FourccName(choice.fourcc);
    if (error != 0 || format.fmt.pix.pixelformat != choice.fourcc) continue;
    if (size && (format.fmt.pix.width != static_cast<std::uint32_t>(size->width) ||
                 format.fmt.pix.height != static_cast<std::uint32_t>(size->height))) {
      continue;
    }
    fourcc_ = choice.fourcc;
    bytes_per_line_ = format.fmt.pix.bytesperline;
    size_image_ = format.fmt.pix.sizeimage;
    applied_.pixel_format = choice.format;
    applied_.roi = cv::Rect(
        0, 0, static_cast<int>(format.fmt.pix.width), static_cast<int>(format.fmt.pix.height));
    if (bytes_per_line_ == 0) {
      bytes_per_line_ = format.fmt.pix.width * (choice.format == PixelFormat::kMono8 ? 1 : 2);
      if (choice.fourcc == V4L2_PIX_FMT_YUYV) bytes_per_line_ = format.fmt.pix.width * 2;
    }
    return;
  }
  std::string names;
  for (std::uint32_t fourcc : offered) names += (names.empty() ? "" : ", ") + FourccName(fourcc);
  std::string accepted;
  for (const FormatChoice& choice : kFormatPreference) {
    if (wanted && choice.format != *wanted) continue;
    accepted += (accepted.empty() ? "" : ", ") + FourccName(choice.fourcc);
  }
  throw InputError("camera '" + info_.id + "': no usable capture format" +
                   (wanted ? " for " + std::string(PixelFormatName(*wanted)) : std::string()) +
                   (size ? " at " + std::to_string(size->width) + "x" + std::to_string(size->height)
                         : std::string()) +
                   " (device offers: " + (names.empty() ? "none" : names) + "; tried: " +
                   (tried.empty() ? "none" : tried) + "; accepted: " + accepted + ")");
}

std::optional<v4l2_queryctrl> V4l2Camera::QueryControl(std::uint32_t id) const {
  v4l2_queryctrl control{};
  control.id = id;
  if (Call(VIDIOC_QUERYCTRL, &control) != 0) return std::nullopt;
  if ((control.flags & V4L2_CTRL_FLAG_DISABLED) != 0) return std::nullopt;
  return control;
}

std::optional<std::int32_t> V4l2Camera::ReadControl(std::uint32_t id) const {
  v4l2_control control{};
  control.id = id;
  if (Call(VIDIOC_G_CTRL, &control) != 0) return std::nullopt;
  return control.value;
}

void V4l2Camera::WriteControl(std::uint32_t id, std::int32_t value, const std::string& what) {
  v4l2_control control{};
  control.id = id;
  control.value = value;
  CallOrThrow(VIDIOC_S_CTRL, &control, "setting " + what);
}

void V4l2Camera::ValidateControl(std::uint32_t id,
                                 double value,
                                 const std::string& field,
                                 const std::string& unit,
                                 double unit_scale) const {
  const std::optional<v4l2_queryctrl> control = QueryControl(id);
  if (!control) throw InputError("camera '" + info_.id + "' has no control for " + field);
  const double min = control->minimum * unit_scale;
  const double max = control->maximum * unit_scale;
  if (!(value >= min && value <= max)) {
    throw InputError(
        "camera '" + info_.id + "': " + field + " = " + FormatNumber(value) +
        " is outside the camera's limits [" + FormatNumber(min) + ", " + FormatNumber(max) + "]" +
        unit + " (" + reinterpret_cast<const char*>(control->name) + " " +
        std::to_string(control->minimum) + "..." + std::to_string(control->maximum) + ")");
  }
}

void V4l2Camera::Validate(const CameraSettings& settings) const {
  const std::string id = "camera '" + info_.id + "'";
  if (settings.binning && *settings.binning != 1) {
    throw InputError(id + ": binning " + std::to_string(*settings.binning) +
                     " is outside the camera's limits [1, 1] (V4L2)");
  }
  if (settings.trigger && settings.trigger->mode != TriggerMode::kFreeRun) {
    throw InputError(id + ": V4L2 devices run free only (no trigger modes)");
  }
  if (settings.pixel_format && (*settings.pixel_format == PixelFormat::kMono10Packed ||
                                *settings.pixel_format == PixelFormat::kMono12Packed)) {
    throw InputError(id + ": pixel format " + std::string(PixelFormatName(*settings.pixel_format)) +
                     " is not read from V4L2 devices (Mono8, Mono10, Mono12, Mono16)");
  }
  if (settings.roi) {
    const cv::Rect& roi = *settings.roi;
    const std::vector<cv::Size> sizes = FrameSizes(fourcc_);
    const bool listed = sizes.empty()
                            ? roi.size() == applied_.roi.size()
                            : std::find(sizes.begin(), sizes.end(), roi.size()) != sizes.end();
    if (roi.x != 0 || roi.y != 0 || !listed) {
      std::string names;
      for (const cv::Size& size : sizes) {
        names += (names.empty() ? "" : ", ") + std::to_string(size.width) + "x" +
                 std::to_string(size.height);
      }
      throw InputError(
          id + ": roi x=" + std::to_string(roi.x) + " y=" + std::to_string(roi.y) +
          " width=" + std::to_string(roi.width) + " height=" + std::to_string(roi.height) +
          " is outside the camera's limits: V4L2 offsets are 0 and sizes one of " +
          (names.empty()
               ? std::to_string(applied_.roi.width) + "x" + std::to_string(applied_.roi.height)
               : names));
    }
  }
  if (settings.exposure_s) {
    ValidateControl(
        V4L2_CID_EXPOSURE_ABSOLUTE, *settings.exposure_s, "exposure_s", " s", kExposureUnitS);
  }
  if (settings.gain) ValidateControl(V4L2_CID_GAIN, *settings.gain, "gain", "", 1.0);
  if (settings.black_level) {
    ValidateControl(V4L2_CID_BLACK_LEVEL, *settings.black_level, "black_level", "", 1.0);
  }
  if (settings.frame_rate_hz && !(*settings.frame_rate_hz > 0)) {
    throw InputError(id + ": frame_rate_hz = " + FormatNumber(*settings.frame_rate_hz) +
                     " must be > 0");
  }
}

AppliedCameraSettings V4l2Camera::ReadApplied() const {
  AppliedCameraSettings applied = applied_;
  applied.binning = 1;
  applied.trigger = TriggerSettings{};
  applied.sensor_size = applied.roi.size();
  for (const cv::Size& size : FrameSizes(fourcc_)) {
    if (size.area() > applied.sensor_size.area()) applied.sensor_size = size;
  }
  if (const auto exposure = ReadControl(V4L2_CID_EXPOSURE_ABSOLUTE)) {
    applied.exposure_s = *exposure * kExposureUnitS;
  }
  if (const auto gain = ReadControl(V4L2_CID_GAIN)) {
    applied.gain = *gain;
    applied.gain_unit = "raw";
  }
  if (const auto black = ReadControl(V4L2_CID_BLACK_LEVEL)) applied.black_level = *black;
  v4l2_streamparm parameters{};
  parameters.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Call(VIDIOC_G_PARM, &parameters) == 0 &&
      parameters.parm.capture.timeperframe.numerator != 0) {
    applied.frame_rate_hz = static_cast<double>(parameters.parm.capture.timeperframe.denominator) /
                            parameters.parm.capture.timeperframe.numerator;
  }
  return applied;
}

AppliedCameraSettings V4l2Camera::Configure(const CameraSettings& settings) {
  if (disconnected_) throw CameraError("camera '" + info_.id + "' is disconnected");
  Validate(settings);
  const bool format_change = settings.roi || settings.pixel_format;
  const bool restart = streaming_ && format_change;
  if (restart) Stop();
  if (format_change) {
    Negotiate(settings.pixel_format ? settings.pixel_format : std::nullopt,
              settings.roi ? std::optional<cv::Size>(settings.roi->size()) : std::nullopt);
  }
  if (settings.exposure_s) {
    if (QueryControl(V4L2_CID_EXPOSURE_AUTO)) {
      WriteControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL, "V4L2_CID_EXPOSURE_AUTO");
    }
    WriteControl(V4L2_CID_EXPOSURE_ABSOLUTE,
                 static_cast<std::int32_t>(std::lround(*settings.exposure_s / kExposureUnitS)),
                 "V4L2_CID_EXPOSURE_ABSOLUTE");
  }
  if (settings.gain) {
    WriteControl(
        V4L2_CID_GAIN, static_cast<std::int32_t>(std::lround(*settings.gain)), "V4L2_CID_GAIN");
  }
  if (settings.black_level) {
    WriteControl(V4L2_CID_BLACK_LEVEL,
                 static_cast<std::int32_t>(std::lround(*settings.black_level)),
                 "V4L2_CID_BLACK_LEVEL");
  }
  if (settings.frame_rate_hz) {
    v4l2_streamparm parameters{};
    parameters.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parameters.parm.capture.timeperframe.numerator = 1000;
    parameters.parm.capture.timeperframe.denominator =
        static_cast<std::uint32_t>(std::lround(*settings.frame_rate_hz * 1000));
    CallOrThrow(VIDIOC_S_PARM, &parameters, "setting the frame rate (VIDIOC_S_PARM)");
  }
  applied_ = ReadApplied();
  if (restart) Start();
  return applied_;
}

void V4l2Camera::Start() {
  if (disconnected_) throw CameraError("camera '" + info_.id + "' is disconnected");
  if (streaming_) return;
  v4l2_requestbuffers request{};
  request.count = static_cast<std::uint32_t>(std::max(options_.buffer_count, 2));
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  CallOrThrow(VIDIOC_REQBUFS, &request, "VIDIOC_REQBUFS");
  if (request.count < 2) {
    throw CameraError("camera '" + info_.id + "': the driver granted " +
                      std::to_string(request.count) + " buffers, 2 are needed");
  }
  buffers_.assign(request.count, MappedBuffer{});
  for (std::uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    CallOrThrow(VIDIOC_QUERYBUF, &buffer, "VIDIOC_QUERYBUF");
    void* start =
        system_->Mmap(buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
    if (start == MAP_FAILED) {
      const int error = errno;
      ReleaseBuffers();
      throw CameraError("camera '" + info_.id + "': mmap of buffer " + std::to_string(index) +
                        ": " + Errno(error));
    }
    buffers_[index] = MappedBuffer{start, buffer.length};
    CallOrThrow(VIDIOC_QBUF, &buffer, "VIDIOC_QBUF");
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  CallOrThrow(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON");
  streaming_ = true;
}

void V4l2Camera::ReleaseBuffers() {
  if (streaming_ && !disconnected_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    Call(VIDIOC_STREAMOFF, &type);
  }
  streaming_ = false;
  for (const MappedBuffer& buffer : buffers_) {
    if (buffer.start != nullptr) system_->Munmap(buffer.start, buffer.length);
  }
  if (!buffers_.empty() && !disconnected_) {
    v4l2_requestbuffers request{};
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    Call(VIDIOC_REQBUFS, &request);  // count 0: frees the driver's buffers
  }
  buffers_.clear();
}

void V4l2Camera::Stop() { ReleaseBuffers(); }

Frame V4l2Camera::Disconnected(const std::string& why) {
  disconnected_ = true;
  disconnect_reason_ = why;
  Frame frame;
  frame.status = GrabStatus::kDisconnected;
  frame.detail = "camera '" + info_.id + "' " + why;
  return frame;
}

void CopyLuma(
    const std::uint8_t* data, std::size_t size, std::uint32_t stride, int step, cv::Mat& image) {
  for (int row = 0; row < image.rows; ++row) {
    auto* out = image.ptr<std::uint8_t>(row);
    const std::size_t begin = static_cast<std::size_t>(row) * stride;
    for (int column = 0; column < image.cols; ++column) {
      const std::size_t at = begin + static_cast<std::size_t>(column) * step;
      out[column] = at < size ? data[at] : 0;
    }
  }
}

void CopyWords(const std::uint8_t* data, std::size_t size, std::uint32_t stride, cv::Mat& image) {
  for (int row = 0; row < image.rows; ++row) {
    const std::size_t begin = static_cast<std::size_t>(row) * stride;
    const std::size_t bytes = static_cast<std::size_t>(image.cols) * 2;
    if (begin + bytes <= size) {
      std::memcpy(image.ptr(row), data + begin, bytes);  // little endian, as this host
    } else {
      image.row(row).setTo(0);
    }
  }
}

Frame V4l2Camera::Convert(const v4l2_buffer& buffer) {
  Frame frame;
  frame.status = GrabStatus::kComplete;
  frame.frame_id = buffer.sequence;
  frame.device_timestamp_s =
      static_cast<double>(buffer.timestamp.tv_sec) + buffer.timestamp.tv_usec * 1e-6;
  frame.host_timestamp_s = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  const auto* data = static_cast<const std::uint8_t*>(buffers_[buffer.index].start);
  const std::size_t size = std::min<std::size_t>(buffer.bytesused, buffers_[buffer.index].length);
  const int width = applied_.roi.width;
  const int height = applied_.roi.height;
  if ((buffer.flags & V4L2_BUF_FLAG_ERROR) != 0) {
    frame.status = GrabStatus::kIncomplete;
    frame.detail = "the driver flagged the buffer as corrupted (V4L2_BUF_FLAG_ERROR)";
  }
  if (fourcc_ == V4L2_PIX_FMT_MJPEG) {
    const cv::Mat encoded(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
    frame.image = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
    if (frame.image.size() != cv::Size(width, height)) {
      frame.image = cv::Mat::zeros(height, width, CV_8UC1);
      frame.status = GrabStatus::kIncomplete;
      frame.detail =
          "MJPEG frame does not decode to " + std::to_string(width) + "x" + std::to_string(height);
    }
    return frame;
  }
  const bool wide = applied_.pixel_format != PixelFormat::kMono8;
  frame.image = frame_pool_.Acquire(cv::Size(width, height), wide ? CV_16UC1 : CV_8UC1);
  if (wide) {
    CopyWords(data, size, bytes_per_line_, frame.image);
  } else {
    CopyLuma(data, size, bytes_per_line_, fourcc_ == V4L2_PIX_FMT_YUYV ? 2 : 1, frame.image);
  }
  const std::size_t expected =
      static_cast<std::size_t>(bytes_per_line_) * (height - 1) +
      static_cast<std::size_t>(width) * (wide || fourcc_ == V4L2_PIX_FMT_YUYV ? 2 : 1);
  if (size < expected && frame.status == GrabStatus::kComplete) {
    frame.status = GrabStatus::kIncomplete;
    frame.detail = "buffer holds " + std::to_string(size) + " of " + std::to_string(expected) +
                   " bytes; the rest is 0";
  }
  return frame;
}

Frame V4l2Camera::Grab(double timeout_s) {
  if (disconnected_) return Disconnected(disconnect_reason_);
  if (!streaming_) throw InputError("camera '" + info_.id + "': Grab before Start");
  const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(timeout_s, 0.0));
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    short revents = 0;
    const int ready = system_->Poll(
        fd_, POLLIN, &revents, static_cast<int>(std::max<std::int64_t>(left.count(), 0)));
    if (ready < 0) {
      if (errno == EINTR) continue;  // a signal: wait for what is left of the timeout
      if (IsUnplugged(errno)) return Disconnected("was unplugged (" + Errno(errno) + ")");
      return Disconnected("poll failed: " + Errno(errno));
    }
    if (ready == 0) {
      ++statistics_.timeouts;
      Frame frame;
      frame.status = GrabStatus::kTimeout;
      frame.detail = "no frame within " + FormatNumber(timeout_s) + " s";
      return frame;
    }
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    const int error = Call(VIDIOC_DQBUF, &buffer);
    if (error == EAGAIN) {
      // Woken without a filled buffer (or a spurious wake-up): poll again.
      if (Clock::now() >= deadline) {
        ++statistics_.timeouts;
        Frame frame;
        frame.status = GrabStatus::kTimeout;
        frame.detail = "no frame within " + FormatNumber(timeout_s) + " s";
        return frame;
      }
      continue;
    }
    if (IsUnplugged(error)) return Disconnected("was unplugged (" + Errno(error) + ")");
    if (error != 0) return Disconnected("VIDIOC_DQBUF failed: " + Errno(error));
    if (buffer.index >= buffers_.size()) return Disconnected("returned an unknown buffer index");
    Frame frame = Convert(buffer);
    // Back to the driver at once: the ring keeps its buffers in the order they came out.
    const int requeue = Call(VIDIOC_QBUF, &buffer);
    if (IsUnplugged(requeue)) {
      disconnected_ = true;
      disconnect_reason_ = "was unplugged (" + Errno(requeue) + ")";
    }
    ++(frame.status == GrabStatus::kComplete ? statistics_.completed : statistics_.incomplete);
    return frame;
  }
}

std::vector<CameraFeature> V4l2Camera::Features() const {
  std::vector<CameraFeature> features;
  CameraFeature format;
  format.name = "PixelFormat";
  format.type = "enumeration";
  format.value = FourccName(fourcc_);
  format.writable = true;
  for (std::uint32_t fourcc : OfferedFormats()) format.choices.push_back(FourccName(fourcc));
  features.push_back(format);
  v4l2_queryctrl control{};
  control.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (Call(VIDIOC_QUERYCTRL, &control) == 0) {
    if ((control.flags & V4L2_CTRL_FLAG_DISABLED) == 0 &&
        control.type != V4L2_CTRL_TYPE_CTRL_CLASS) {
      CameraFeature feature;
      feature.name = reinterpret_cast<const char*>(control.name);
      feature.type = control.type == V4L2_CTRL_TYPE_BOOLEAN ? "boolean"
                     : control.type == V4L2_CTRL_TYPE_MENU  ? "enumeration"
                                                            : "integer";
      feature.min = control.minimum;
      feature.max = control.maximum;
      feature.increment = control.step;
      if (const auto value = ReadControl(control.id)) feature.value = std::to_string(*value);
      if (control.id == V4L2_CID_EXPOSURE_ABSOLUTE) feature.unit = "100 us";
      feature.writable = (control.flags & V4L2_CTRL_FLAG_READ_ONLY) == 0;
      features.push_back(std::move(feature));
    }
    control.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return features;
}

}  // namespace

std::string FourccName(unsigned int fourcc) {
  std::string name;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xff);
    if (c != ' ' && c != '\0') name += c;
  }
  return name;
}

std::unique_ptr<Camera> OpenV4l2Camera(const std::string& path,
                                       std::shared_ptr<V4l2System> system,
                                       const CameraOpenOptions& options) {
  if (!system) system = LibV4l2System();
  return std::make_unique<V4l2Camera>(path, std::move(system), options);
}

std::vector<CameraInfo> ListV4l2Cameras(V4l2System& system) {
  std::vector<CameraInfo> cameras;
  for (const std::string& path : system.DevicePaths()) {
    const int fd = system.Open(path, O_RDWR | O_NONBLOCK);
    if (fd < 0) continue;
    v4l2_capability capability{};
    const bool queried = system.Ioctl(fd, VIDIOC_QUERYCAP, &capability) == 0;
    system.Close(fd);
    if (!queried) continue;
    const std::uint32_t caps = (capability.capabilities & V4L2_CAP_DEVICE_CAPS) != 0
                                   ? capability.device_caps
                                   : capability.capabilities;
    if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0 || (caps & V4L2_CAP_STREAMING) == 0) continue;
    CameraInfo info;
    info.backend = "v4l2";
    info.id = "v4l2:" + path;
    info.transport = "V4L2";
    info.vendor = reinterpret_cast<const char*>(capability.driver);
    info.model = reinterpret_cast<const char*>(capability.card);
    info.serial = reinterpret_cast<const char*>(capability.bus_info);
    info.address = path;
    cameras.push_back(std::move(info));
  }
  return cameras;
}

}  // namespace celestim
