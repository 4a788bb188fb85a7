// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mocks/fake_gige_camera.h"

#include <arv.h>

#include <utility>

#include "core/errors.h"
#include "core/image_io.h"

namespace celestim {

struct FakeGigeCamera::Context {
  ArvGvFakeCamera* gv_camera = nullptr;
  ArvFakeCamera* camera = nullptr;  // owned by gv_camera
  FakeFillFunction fill;
  std::atomic<std::uint64_t>* frames_served = nullptr;
};

namespace {

guint32 Register(ArvFakeCamera* camera, guint32 address) {
  guint32 value = 0;
  arv_fake_camera_read_register(camera, address, &value);
  return value;
}

// Runs on the fake camera's thread for every frame it sends.
void FillFromCallback(ArvBuffer* buffer,
                      void* data,
                      guint32 exposure_time_us,
                      guint32 gain,
                      ArvPixelFormat arv_format) {
  if (buffer == nullptr) return;
  auto* context = static_cast<FakeGigeCamera::Context*>(data);
  FakeFrameRequest request;
  request.frame_id = arv_buffer_get_frame_id(buffer);
  request.exposure_s = exposure_time_us * 1e-6;
  request.gain_raw = static_cast<int>(gain);
  request.pixel_format =
      arv_format == ARV_PIXEL_FORMAT_MONO_16 ? PixelFormat::kMono16 : PixelFormat::kMono8;
  ArvFakeCamera* camera = context->camera;
  request.roi = cv::Rect(static_cast<int>(Register(camera, ARV_FAKE_CAMERA_REGISTER_X_OFFSET)),
                         static_cast<int>(Register(camera, ARV_FAKE_CAMERA_REGISTER_Y_OFFSET)),
                         static_cast<int>(Register(camera, ARV_FAKE_CAMERA_REGISTER_WIDTH)),
                         static_cast<int>(Register(camera, ARV_FAKE_CAMERA_REGISTER_HEIGHT)));
  const int type = request.pixel_format == PixelFormat::kMono16 ? CV_16UC1 : CV_8UC1;
  // The fake allocates its buffer with the payload size but reports no received size for it.
  const std::size_t size = arv_fake_camera_get_payload(camera);
  void* bytes = const_cast<void*>(arv_buffer_get_data(buffer, nullptr));
  const std::size_t needed = static_cast<std::size_t>(request.roi.area()) * CV_ELEM_SIZE(type);
  if (bytes == nullptr || size < needed || request.roi.area() <= 0) return;
  cv::Mat image(request.roi.height, request.roi.width, type, bytes);
  context->fill(request, image);
  ++*context->frames_served;
}

}  // namespace

void FillTestPattern(const FakeFrameRequest& request, cv::Mat& image) {
  const std::uint32_t id_term = static_cast<std::uint32_t>(request.frame_id * 101u);
  for (int row = 0; row < image.rows; ++row) {
    const std::uint32_t y = static_cast<std::uint32_t>(request.roi.y + row);
    std::uint32_t value = static_cast<std::uint32_t>(request.roi.x) * 7u + y * 13u + id_term;
    if (image.depth() == CV_16U) {
      auto* out = image.ptr<std::uint16_t>(row);
      for (int column = 0; column < image.cols; ++column, value += 7u) {
        out[column] = static_cast<std::uint16_t>(value);
      }
    } else {
      auto* out = image.ptr<std::uint8_t>(row);
      for (int column = 0; column < image.cols; ++column, value += 7u) {
        out[column] = static_cast<std::uint8_t>(value);
      }
    }
  }
}

cv::Mat TestPattern(std::uint64_t frame_id, PixelFormat format, const cv::Rect& roi) {
  cv::Mat image(roi.height, roi.width, format == PixelFormat::kMono8 ? CV_8UC1 : CV_16UC1);
  FakeFrameRequest request;
  request.frame_id = frame_id;
  request.pixel_format = format;
  request.roi = roi;
  FillTestPattern(request, image);
  return image;
}

FakeFillFunction ServeImages(const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("the fake camera was given no images to serve");
  auto images = std::make_shared<std::vector<cv::Mat>>();
  for (const std::string& path : paths) {
    cv::Mat image = ReadImage(path);
    if (image.channels() != 1 || (image.depth() != CV_8U && image.depth() != CV_16U)) {
      throw InputError("image '" + path + "' to serve is not a single-channel 8 or 16 bit image");
    }
    images->push_back(std::move(image));
  }
  return [images](const FakeFrameRequest& request, cv::Mat& out) {
    out.setTo(0);
    const cv::Mat& source = (*images)[request.frame_id % images->size()];
    const cv::Rect inside = request.roi & cv::Rect(0, 0, source.cols, source.rows);
    if (inside.area() <= 0) return;
    cv::Mat target = out(inside - request.roi.tl());
    const cv::Mat window = source(inside);
    if (window.depth() == out.depth()) {
      window.copyTo(target);
    } else if (out.depth() == CV_16U) {
      window.convertTo(target, CV_16U, 256.0);
    } else {
      window.convertTo(target, CV_8U, 1.0 / 256.0);
    }
  };
}

FakeGigeCamera::FakeGigeCamera(FakeGigeOptions options)
    : options_(std::move(options)), context_(std::make_unique<Context>()) {
  if (!options_.fill) options_.fill = FillTestPattern;
  context_->gv_camera = arv_gv_fake_camera_new(options_.address.c_str(), options_.serial.c_str());
  if (context_->gv_camera == nullptr || !arv_gv_fake_camera_is_running(context_->gv_camera)) {
    if (context_->gv_camera != nullptr) g_object_unref(context_->gv_camera);
    throw InputError("fake GigE Vision camera: cannot listen on '" + options_.address +
                     "' (it must be an address of this host, with UDP port 3956 free)");
  }
  if (options_.lost_packet_ratio > 0) {
    g_object_set(context_->gv_camera, "gvsp-lost-ratio", options_.lost_packet_ratio, nullptr);
  }
  context_->camera = arv_gv_fake_camera_get_fake_camera(context_->gv_camera);
  if (!(options_.trigger_poll_hz > 0)) {
    g_object_unref(context_->gv_camera);
    throw InputError("fake GigE Vision camera: trigger_poll_hz must be > 0");
  }
  arv_fake_camera_set_trigger_frequency(context_->camera, options_.trigger_poll_hz);
  context_->fill = options_.fill;
  context_->frames_served = &frames_served_;
  arv_fake_camera_set_fill_pattern(context_->camera, FillFromCallback, context_.get());
}

FakeGigeCamera::~FakeGigeCamera() {
  // Joins the fake's thread, after which the fill callback no longer runs.
  g_object_unref(context_->gv_camera);
}

}  // namespace celestim
