// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/aravis_camera.h"

#include <arpa/inet.h>
#include <arv.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include "camera_drivers/frame_pool.h"
#include "camera_drivers/gobject_release.h"
#include "camera_drivers/gvcp_probe.h"
#include "camera_drivers/pixel_unpack.h"
#include "core/errors.h"

namespace celestim {
namespace {

using Clock = std::chrono::steady_clock;

double SteadyNowS() {
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// Aravis reports failures through GError: one place turns them into exceptions.
class ErrorSlot {
 public:
  ErrorSlot() = default;
  ~ErrorSlot() { g_clear_error(&error_); }
  ErrorSlot(const ErrorSlot&) = delete;
  ErrorSlot& operator=(const ErrorSlot&) = delete;
  GError** out() { return &error_; }
  bool failed() const { return error_ != nullptr; }
  std::string message() const { return error_ != nullptr ? error_->message : ""; }
  // Throws CameraError "<what>: <Aravis message>" when the last call failed.
  void ThrowIfFailed(const std::string& what) {
    if (error_ == nullptr) return;
    const std::string text = what + ": " + error_->message;
    g_clear_error(&error_);
    throw CameraError(text);
  }
  void Clear() { g_clear_error(&error_); }

 private:
  GError* error_ = nullptr;
};

std::string Text(const char* text) { return text != nullptr ? text : ""; }

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

std::string Range(double min, double max) {
  return "[" + FormatNumber(min) + ", " + FormatNumber(max) + "]";
}

bool IsIpv4(const std::string& text) {
  in_addr address{};
  return inet_pton(AF_INET, text.c_str(), &address) == 1;
}

bool IsLoopback(const std::string& ipv4) { return ipv4.rfind("127.", 0) == 0; }

// The "control-lost" signal comes from Aravis' heartbeat thread; the flag it sets is shared with
// the closure so that it outlives a signal emission that races with our destructor.
struct ControlLostFlag {
  std::atomic<bool> lost{false};
};

void OnControlLost(ArvDevice* /*device*/, gpointer data) {
  (*static_cast<std::shared_ptr<ControlLostFlag>*>(data))->lost = true;
}

void DeleteFlag(gpointer data, GClosure* /*closure*/) {
  delete static_cast<std::shared_ptr<ControlLostFlag>*>(data);
}

struct ArvFormatEntry {
  PixelFormat format;
  ArvPixelFormat arv;
};

constexpr ArvFormatEntry kArvFormats[] = {
    {PixelFormat::kMono8, ARV_PIXEL_FORMAT_MONO_8},
    {PixelFormat::kMono10, ARV_PIXEL_FORMAT_MONO_10},
    {PixelFormat::kMono10Packed, ARV_PIXEL_FORMAT_MONO_10_PACKED},
    {PixelFormat::kMono12, ARV_PIXEL_FORMAT_MONO_12},
    {PixelFormat::kMono12Packed, ARV_PIXEL_FORMAT_MONO_12_PACKED},
    {PixelFormat::kMono16, ARV_PIXEL_FORMAT_MONO_16},
};

std::optional<PixelFormat> FromArvFormat(ArvPixelFormat arv) {
  for (const ArvFormatEntry& entry : kArvFormats) {
    if (entry.arv == arv) return entry.format;
  }
  return std::nullopt;
}

std::string BufferStatusText(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return "complete";
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "missing packets (lost and not resent); missing parts are 0";
    case ARV_BUFFER_STATUS_TIMEOUT:
      return "frame timed out before all packets arrived; missing parts are 0";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "payload larger than the buffer";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return "wrong packet id";
    case ARV_BUFFER_STATUS_ABORTED:
      return "acquisition aborted";
    case ARV_BUFFER_STATUS_FILLING:
      return "buffer still filling";
    default:
      return "buffer status " + std::to_string(static_cast<int>(status));
  }
}

class AravisCamera final : public Camera {
 public:
  AravisCamera(std::string device, CameraOpenOptions options)
      : device_(std::move(device)),
        options_(std::move(options)),
        frame_pool_(options_.frame_pool_images) {
    Connect();
  }
  ~AravisCamera() override { Disconnect(); }
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  CameraInfo info() const override { return info_; }
  AppliedCameraSettings applied() const override { return applied_; }
  bool streaming() const override { return streaming_; }

  AppliedCameraSettings Configure(const CameraSettings& settings) override;
  std::vector<CameraFeature> Features() const override;
  void Start() override;
  void Stop() override;
  void SoftwareTrigger() override;
  Frame Grab(double timeout_s) override;
  StreamStatistics statistics() const override;
  std::optional<double> TemperatureC() const override;
  bool Reconnect(double timeout_s) override;

 private:
  void Connect();
  void OpenDevice();
  void Disconnect();
  void SelectMonoFormatIfNeeded();
  AppliedCameraSettings ReadApplied();
  TriggerSettings ReadTrigger();
  void Validate(const CameraSettings& settings);
  void ValidateRoi(const cv::Rect& roi, int binning);
  void ValidateTrigger(const TriggerSettings& trigger);
  void Apply(const CameraSettings& settings);
  void ApplyTrigger(const TriggerSettings& trigger);
  void CreateStream();
  void DestroyStream();
  bool CameraGone();
  Frame FrameFromBuffer(ArvBuffer* buffer);
  std::string FeatureName(std::initializer_list<const char*> candidates) const;
  bool Has(const char* feature) const;

  std::string device_;
  CameraOpenOptions options_;
  std::string address_;  // IPv4 of a GigE Vision camera, "" otherwise
  CameraInfo info_;
  ArvDevice* device_handle_ = nullptr;  // our reference (ArvCamera holds its own)
  ArvCamera* camera_ = nullptr;
  ArvStream* stream_ = nullptr;
  std::shared_ptr<ControlLostFlag> control_lost_ = std::make_shared<ControlLostFlag>();
  gulong control_lost_handler_ = 0;
  AppliedCameraSettings applied_;
  FramePool frame_pool_;
  std::size_t payload_bytes_ = 0;
  bool streaming_ = false;
  bool disconnected_ = false;
  double last_sign_of_life_s_ = 0;   // steady clock: last frame, start, or answered probe
  StreamStatistics counted_;         // frames and time-outs counted here
  StreamStatistics closed_streams_;  // transport counters of streams already destroyed
};

bool AravisCamera::Has(const char* feature) const {
  ErrorSlot error;
  const bool available = arv_camera_is_feature_available(camera_, feature, error.out());
  return available && !error.failed();
}

std::string AravisCamera::FeatureName(std::initializer_list<const char*> candidates) const {
  for (const char* name : candidates) {
    if (Has(name)) return name;
  }
  return "";
}

void AravisCamera::OpenDevice() {
  ErrorSlot error;
  if (IsIpv4(device_) && IsLoopback(device_)) {
    // Open by address without discovery: arv_camera_new would fall back to a broadcast
    // discovery on every interface when the camera does not answer at once.
    // Three probes of 0.5 s: one UDP datagram (or its answer) may be lost or late on a loaded
    // host or a busy link, and a camera that misses one probe is still there.
    bool answered = false;
    for (int attempt = 0; attempt < 3 && !answered; ++attempt) {
      answered = ProbeGvcp(device_, /*timeout_s=*/0.5) == GvcpProbeResult::kAlive;
    }
    if (!answered) {
      throw InputError("camera 'aravis:" + device_ +
                       "': no GigE Vision camera answers at that address (3 probes of 0.5 s)");
    }
    GInetAddress* interface_address = g_inet_address_new_from_string("127.0.0.1");
    GInetAddress* device_address = g_inet_address_new_from_string(device_.c_str());
    device_handle_ = arv_gv_device_new(interface_address, device_address, error.out());
    g_object_unref(interface_address);
    g_object_unref(device_address);
    if (device_handle_ == nullptr) {
      throw InputError("camera 'aravis:" + device_ + "' cannot be opened: " + error.message());
    }
    camera_ = arv_camera_new_with_device(device_handle_, error.out());
  } else {
    camera_ = arv_camera_new(device_.c_str(), error.out());
    if (camera_ != nullptr) {
      device_handle_ = ARV_DEVICE(g_object_ref(arv_camera_get_device(camera_)));
    }
  }
  if (camera_ == nullptr) {
    throw InputError("camera 'aravis:" + device_ + "' cannot be opened: " + error.message());
  }
  control_lost_ = std::make_shared<ControlLostFlag>();
  control_lost_handler_ = g_signal_connect_data(device_handle_,
                                                "control-lost",
                                                G_CALLBACK(OnControlLost),
                                                new std::shared_ptr<ControlLostFlag>(control_lost_),
                                                DeleteFlag,
                                                GConnectFlags{});
}

void AravisCamera::Connect() {
  OpenDevice();
  disconnected_ = false;
  ErrorSlot error;
  info_.backend = "aravis";
  info_.id = "aravis:" + device_;
  info_.transport = arv_camera_is_gv_device(camera_)   ? "GigE Vision"
                    : arv_camera_is_uv_device(camera_) ? "USB3 Vision"
                                                       : "Aravis";
  info_.vendor = Text(arv_camera_get_vendor_name(camera_, error.out()));
  error.Clear();
  info_.model = Text(arv_camera_get_model_name(camera_, error.out()));
  error.Clear();
  info_.serial = Text(arv_camera_get_device_serial_number(camera_, error.out()));
  error.Clear();
  if (arv_camera_is_gv_device(camera_)) {
    GSocketAddress* socket_address =
        arv_gv_device_get_device_address(ARV_GV_DEVICE(device_handle_));
    GInetAddress* inet = g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(socket_address));
    gchar* text = g_inet_address_to_string(inet);
    address_ = text;
    g_free(text);
    info_.address = address_;
    if (options_.gige_packet_size_bytes > 0) {
      arv_camera_gv_set_packet_size(camera_, options_.gige_packet_size_bytes, error.out());
    } else {
      arv_camera_gv_auto_packet_size(camera_, error.out());
    }
    error.ThrowIfFailed("camera '" + info_.id + "': setting the stream packet size");
  }
  SelectMonoFormatIfNeeded();
  applied_ = ReadApplied();
}

// Images are monochrome (camera.h): a camera left in a colour format is switched to Mono8/16.
void AravisCamera::SelectMonoFormatIfNeeded() {
  ErrorSlot error;
  const ArvPixelFormat current = arv_camera_get_pixel_format(camera_, error.out());
  error.ThrowIfFailed("camera '" + info_.id + "': reading PixelFormat");
  if (FromArvFormat(current).has_value()) return;
  for (const char* name : {"Mono8", "Mono16", "Mono12", "Mono10"}) {
    if (arv_camera_is_enumeration_entry_available(camera_, "PixelFormat", name, nullptr)) {
      arv_camera_set_pixel_format_from_string(camera_, name, error.out());
      error.ThrowIfFailed("camera '" + info_.id + "': setting PixelFormat " + name);
      return;
    }
  }
  throw CameraError("camera '" + info_.id + "' offers no monochrome pixel format");
}

TriggerSettings AravisCamera::ReadTrigger() {
  TriggerSettings trigger;
  if (!Has("TriggerMode")) return trigger;
  ErrorSlot error;
  arv_camera_set_string(camera_, "TriggerSelector", "FrameStart", error.out());
  error.Clear();
  const std::string mode = Text(arv_camera_get_string(camera_, "TriggerMode", error.out()));
  error.Clear();
  if (mode != "On") return trigger;
  const std::string source = Text(arv_camera_get_trigger_source(camera_, error.out()));
  error.Clear();
  if (source == "Software") {
    trigger.mode = TriggerMode::kSoftware;
  } else {
    trigger.mode = TriggerMode::kHardware;
    trigger.line = source;
  }
  if (Has("TriggerActivation")) {
    const std::string edge = Text(arv_camera_get_string(camera_, "TriggerActivation", error.out()));
    trigger.rising_edge = edge != "FallingEdge";
  }
  return trigger;
}

AppliedCameraSettings AravisCamera::ReadApplied() {
  AppliedCameraSettings applied;
  ErrorSlot error;
  const std::string what = "camera '" + info_.id + "': reading back the settings";
  arv_camera_get_sensor_size(
      camera_, &applied.sensor_size.width, &applied.sensor_size.height, error.out());
  error.ThrowIfFailed(what + " (sensor size)");
  arv_camera_get_region(camera_,
                        &applied.roi.x,
                        &applied.roi.y,
                        &applied.roi.width,
                        &applied.roi.height,
                        error.out());
  error.ThrowIfFailed(what + " (region)");
  if (arv_camera_is_binning_available(camera_, nullptr)) {
    int dx = 1;
    int dy = 1;
    arv_camera_get_binning(camera_, &dx, &dy, error.out());
    error.ThrowIfFailed(what + " (binning)");
    applied.binning = dx;
  }
  const ArvPixelFormat format = arv_camera_get_pixel_format(camera_, error.out());
  error.ThrowIfFailed(what + " (pixel format)");
  applied.pixel_format = FromArvFormat(format).value_or(PixelFormat::kMono8);
  if (arv_camera_is_exposure_time_available(camera_, nullptr)) {
    applied.exposure_s = arv_camera_get_exposure_time(camera_, error.out()) * 1e-6;
    error.ThrowIfFailed(what + " (exposure)");
  }
  if (arv_camera_is_gain_available(camera_, nullptr)) {
    applied.gain = arv_camera_get_gain(camera_, error.out());
    error.ThrowIfFailed(what + " (gain)");
    applied.gain_unit = Has("Gain") ? "dB" : "raw";
  }
  if (arv_camera_is_black_level_available(camera_, nullptr)) {
    applied.black_level = arv_camera_get_black_level(camera_, error.out());
    error.ThrowIfFailed(what + " (black level)");
  }
  if (arv_camera_is_frame_rate_available(camera_, nullptr)) {
    applied.frame_rate_hz = arv_camera_get_frame_rate(camera_, error.out());
    error.Clear();
  }
  applied.trigger = ReadTrigger();
  return applied;
}

void AravisCamera::ValidateRoi(const cv::Rect& roi, int binning) {
  ErrorSlot error;
  int width_min = 1;
  int width_max = 1;
  int height_min = 1;
  int height_max = 1;
  arv_camera_get_width_bounds(camera_, &width_min, &width_max, error.out());
  arv_camera_get_height_bounds(camera_, &height_min, &height_max, error.out());
  error.Clear();
  const cv::Size sensor = applied_.sensor_size;
  const int columns = sensor.width / std::max(binning, 1);
  const int rows = sensor.height / std::max(binning, 1);
  const bool inside = roi.x >= 0 && roi.y >= 0 && roi.width >= width_min &&
                      roi.height >= height_min && roi.width <= width_max &&
                      roi.height <= height_max && roi.x + roi.width <= columns &&
                      roi.y + roi.height <= rows;
  if (inside) return;
  throw InputError("camera '" + info_.id + "': roi x=" + std::to_string(roi.x) +
                   " y=" + std::to_string(roi.y) + " width=" + std::to_string(roi.width) +
                   " height=" + std::to_string(roi.height) + " is outside the sensor: limits " +
                   std::to_string(columns) + "x" + std::to_string(rows) + " pixels at binning " +
                   std::to_string(binning) + " (x, y >= 0; width " + std::to_string(width_min) +
                   "..." + std::to_string(std::min(width_max, columns)) + ", height " +
                   std::to_string(height_min) + "..." + std::to_string(std::min(height_max, rows)) +
                   "; x + width <= " + std::to_string(columns) +
                   ", y + height <= " + std::to_string(rows) + ")");
}

void AravisCamera::ValidateTrigger(const TriggerSettings& trigger) {
  if (trigger.mode == TriggerMode::kFreeRun) return;
  if (!Has("TriggerMode")) {
    throw InputError("camera '" + info_.id + "' has no TriggerMode: only free-run");
  }
  ErrorSlot error;
  if (trigger.mode == TriggerMode::kSoftware) {
    if (!arv_camera_is_software_trigger_supported(camera_, error.out())) {
      throw InputError("camera '" + info_.id + "' has no software trigger");
    }
    return;
  }
  guint n_sources = 0;
  const char** sources = arv_camera_dup_available_trigger_sources(camera_, &n_sources, error.out());
  std::string accepted;
  bool found = false;
  for (guint i = 0; i < n_sources; ++i) {
    found = found || trigger.line == sources[i];
    accepted += (i > 0 ? ", " : "") + std::string(sources[i]);
  }
  g_free(sources);
  if (!found) {
    throw InputError("camera '" + info_.id + "': trigger line '" + trigger.line +
                     "' is not one of its trigger sources (" + accepted + ")");
  }
}

// Every requested value is checked against the camera's limits before anything is written.
void AravisCamera::Validate(const CameraSettings& settings) {
  ErrorSlot error;
  const std::string id = "camera '" + info_.id + "'";
  int binning = applied_.binning;
  if (settings.binning) {
    int min = 1;
    int max = 1;
    if (arv_camera_is_binning_available(camera_, nullptr)) {
      arv_camera_get_x_binning_bounds(camera_, &min, &max, error.out());
      error.Clear();
    }
    if (*settings.binning < min || *settings.binning > max) {
      throw InputError(id + ": binning " + std::to_string(*settings.binning) +
                       " is outside the camera's limits [" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
    }
    binning = *settings.binning;
  }
  if (settings.pixel_format) {
    const std::string name(PixelFormatName(*settings.pixel_format));
    if (!arv_camera_is_enumeration_entry_available(camera_, "PixelFormat", name.c_str(), nullptr)) {
      guint count = 0;
      const char** names =
          arv_camera_dup_available_pixel_formats_as_strings(camera_, &count, error.out());
      std::string offered;
      for (guint i = 0; i < count; ++i) offered += (i > 0 ? ", " : "") + std::string(names[i]);
      g_free(names);
      throw InputError(id + ": pixel format " + name + " is not offered (PixelFormat: " + offered +
                       ")");
    }
  }
  if (settings.roi) ValidateRoi(*settings.roi, binning);
  if (settings.exposure_s) {
    double min_us = 0;
    double max_us = 0;
    arv_camera_get_exposure_time_bounds(camera_, &min_us, &max_us, error.out());
    error.ThrowIfFailed(id + ": reading the exposure limits");
    const double exposure_us = *settings.exposure_s * 1e6;
    if (!(exposure_us >= min_us && exposure_us <= max_us)) {
      throw InputError(id + ": exposure_s = " + FormatNumber(*settings.exposure_s) +
                       " is outside the camera's limits " + Range(min_us * 1e-6, max_us * 1e-6) +
                       " s (" + FeatureName({"ExposureTime", "ExposureTimeAbs"}) + " " +
                       Range(min_us, max_us) + " us)");
    }
  }
  if (settings.gain) {
    if (!arv_camera_is_gain_available(camera_, nullptr)) throw InputError(id + " has no gain");
    double min = 0;
    double max = 0;
    arv_camera_get_gain_bounds(camera_, &min, &max, error.out());
    error.ThrowIfFailed(id + ": reading the gain limits");
    if (!(*settings.gain >= min && *settings.gain <= max)) {
      throw InputError(id + ": gain = " + FormatNumber(*settings.gain) +
                       " is outside the camera's limits " + Range(min, max) + " (" +
                       FeatureName({"Gain", "GainRaw"}) + ")");
    }
  }
  if (settings.black_level) {
    if (!arv_camera_is_black_level_available(camera_, nullptr)) {
      throw InputError(id + " has no black level (BlackLevel, BlackLevelRaw)");
    }
    double min = 0;
    double max = 0;
    arv_camera_get_black_level_bounds(camera_, &min, &max, error.out());
    error.ThrowIfFailed(id + ": reading the black level limits");
    if (!(*settings.black_level >= min && *settings.black_level <= max)) {
      throw InputError(id + ": black_level = " + FormatNumber(*settings.black_level) +
                       " is outside the camera's limits " + Range(min, max));
    }
  }
  if (settings.frame_rate_hz) {
    if (!arv_camera_is_frame_rate_available(camera_, nullptr)) {
      throw InputError(id + " has no frame rate control (AcquisitionFrameRate)");
    }
    double min = 0;
    double max = 0;
    arv_camera_get_frame_rate_bounds(camera_, &min, &max, error.out());
    error.ThrowIfFailed(id + ": reading the frame rate limits");
    if (!(*settings.frame_rate_hz >= min && *settings.frame_rate_hz <= max)) {
      throw InputError(id + ": frame_rate_hz = " + FormatNumber(*settings.frame_rate_hz) +
                       " is outside the camera's limits " + Range(min, max) + " Hz");
    }
  }
  if (settings.trigger) ValidateTrigger(*settings.trigger);
}

void AravisCamera::ApplyTrigger(const TriggerSettings& trigger) {
  ErrorSlot error;
  const std::string what = "camera '" + info_.id + "': setting the trigger";
  if (trigger.mode == TriggerMode::kFreeRun) {
    if (Has("TriggerMode")) arv_camera_clear_triggers(camera_, error.out());
    error.ThrowIfFailed(what);
    return;
  }
  arv_camera_set_trigger(camera_,
                         trigger.mode == TriggerMode::kSoftware ? "Software" : trigger.line.c_str(),
                         error.out());
  error.ThrowIfFailed(what);
  if (trigger.mode == TriggerMode::kHardware && Has("TriggerActivation")) {
    arv_camera_set_string(camera_,
                          "TriggerActivation",
                          trigger.rising_edge ? "RisingEdge" : "FallingEdge",
                          error.out());
    error.ThrowIfFailed(what + " activation");
  }
}

// Rounds down to the camera's increment (cameras refuse unaligned values).
int AlignDown(int value, int increment) {
  return increment > 1 ? value - value % increment : value;
}

void AravisCamera::Apply(const CameraSettings& settings) {
  ErrorSlot error;
  const std::string id = "camera '" + info_.id + "'";
  if (settings.binning && arv_camera_is_binning_available(camera_, nullptr)) {
    arv_camera_set_binning(camera_, *settings.binning, *settings.binning, error.out());
    error.ThrowIfFailed(id + ": setting the binning");
  }
  if (settings.pixel_format) {
    arv_camera_set_pixel_format_from_string(
        camera_, std::string(PixelFormatName(*settings.pixel_format)).c_str(), error.out());
    error.ThrowIfFailed(id + ": setting the pixel format");
  }
  if (settings.roi) {
    const int x = AlignDown(settings.roi->x, arv_camera_get_x_offset_increment(camera_, nullptr));
    const int y = AlignDown(settings.roi->y, arv_camera_get_y_offset_increment(camera_, nullptr));
    const int width =
        AlignDown(settings.roi->width, arv_camera_get_width_increment(camera_, nullptr));
    const int height =
        AlignDown(settings.roi->height, arv_camera_get_height_increment(camera_, nullptr));
    arv_camera_set_region(camera_, x, y, width, height, error.out());
    error.ThrowIfFailed(id + ": setting the region");
  }
  if (settings.exposure_s) {
    if (arv_camera_is_exposure_auto_available(camera_, nullptr)) {
      arv_camera_set_exposure_time_auto(camera_, ARV_AUTO_OFF, error.out());
      error.Clear();
    }
    arv_camera_set_exposure_time(camera_, *settings.exposure_s * 1e6, error.out());
    error.ThrowIfFailed(id + ": setting the exposure");
  }
  if (settings.gain) {
    if (arv_camera_is_gain_auto_available(camera_, nullptr)) {
      arv_camera_set_gain_auto(camera_, ARV_AUTO_OFF, error.out());
      error.Clear();
    }
    arv_camera_set_gain(camera_, *settings.gain, error.out());
    error.ThrowIfFailed(id + ": setting the gain");
  }
  if (settings.black_level) {
    arv_camera_set_black_level(camera_, *settings.black_level, error.out());
    error.ThrowIfFailed(id + ": setting the black level");
  }
  if (settings.frame_rate_hz) {
    arv_camera_set_frame_rate(camera_, *settings.frame_rate_hz, error.out());
    error.ThrowIfFailed(id + ": setting the frame rate");
  }
  if (settings.trigger) ApplyTrigger(*settings.trigger);
}

AppliedCameraSettings AravisCamera::Configure(const CameraSettings& settings) {
  if (disconnected_) throw CameraError("camera '" + info_.id + "' is disconnected");
  Validate(settings);
  // Region, format and binning change the payload; cameras lock them while streaming.
  const bool restart = streaming_ && (settings.roi || settings.pixel_format || settings.binning);
  if (restart) Stop();
  Apply(settings);
  applied_ = ReadApplied();
  if (restart) Start();
  return applied_;
}

void AravisCamera::CreateStream() {
  ErrorSlot error;
  const std::string id = "camera '" + info_.id + "'";
  payload_bytes_ = arv_camera_get_payload(camera_, error.out());
  error.ThrowIfFailed(id + ": reading PayloadSize");
  stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, error.out());
  if (stream_ == nullptr) {
    const std::string message = error.message();
    throw CameraError(id + ": cannot create the stream: " + message);
  }
  if (ARV_IS_GV_STREAM(stream_) && options_.gige_socket_buffer_bytes > 0) {
    g_object_set(stream_,
                 "socket-buffer",
                 ARV_GV_STREAM_SOCKET_BUFFER_FIXED,
                 "socket-buffer-size",
                 options_.gige_socket_buffer_bytes,
                 nullptr);
  }
  for (int i = 0; i < std::max(options_.buffer_count, 2); ++i) {
    ArvBuffer* buffer = arv_buffer_new_allocate(payload_bytes_);
    std::size_t size = 0;
    std::memset(const_cast<void*>(arv_buffer_get_data(buffer, &size)), 0, size);
    arv_stream_push_buffer(stream_, buffer);
  }
}

void AravisCamera::DestroyStream() {
  if (stream_ == nullptr) return;
  guint64 completed = 0;
  guint64 failures = 0;
  guint64 underruns = 0;
  arv_stream_get_statistics(stream_, &completed, &failures, &underruns);
  closed_streams_.underruns += underruns;
  if (ARV_IS_GV_STREAM(stream_)) {
    guint64 resent = 0;
    guint64 missing = 0;
    arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_), &resent, &missing);
    closed_streams_.resent_packets += resent;
    closed_streams_.missing_packets += missing;
  }
  g_object_unref(stream_);  // stops the receive thread, frees the pool
  stream_ = nullptr;
}

void AravisCamera::Start() {
  if (disconnected_) throw CameraError("camera '" + info_.id + "' is disconnected");
  if (streaming_) return;
  CreateStream();
  ErrorSlot error;
  arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, error.out());
  error.Clear();
  arv_camera_start_acquisition(camera_, error.out());
  if (error.failed()) {
    DestroyStream();
    error.ThrowIfFailed("camera '" + info_.id + "': AcquisitionStart");
  }
  streaming_ = true;
  last_sign_of_life_s_ = SteadyNowS();
}

void AravisCamera::Stop() {
  if (!streaming_) return;
  streaming_ = false;
  if (!disconnected_) {
    ErrorSlot error;
    arv_camera_stop_acquisition(camera_, error.out());
  }
  DestroyStream();
}

void AravisCamera::SoftwareTrigger() {
  if (!streaming_ || applied_.trigger.mode != TriggerMode::kSoftware) {
    throw InputError("camera '" + info_.id +
                     "': SoftwareTrigger needs trigger mode software and a started acquisition");
  }
  ErrorSlot error;
  arv_camera_software_trigger(camera_, error.out());
  error.ThrowIfFailed("camera '" + info_.id + "': TriggerSoftware");
}

// True when the camera no longer answers: Aravis lost control, or (for GigE Vision) the
// bootstrap register probe is refused or unanswered after frames stopped.
bool AravisCamera::CameraGone() {
  if (control_lost_->lost) return true;
  if (address_.empty()) return false;
  const double now = SteadyNowS();
  if (now - last_sign_of_life_s_ < options_.liveness_check_after_s) return false;
  if (ProbeGvcp(address_, options_.liveness_check_timeout_s) == GvcpProbeResult::kAlive) {
    last_sign_of_life_s_ = SteadyNowS();
    return false;
  }
  return true;
}

Frame AravisCamera::FrameFromBuffer(ArvBuffer* buffer) {
  Frame frame;
  const ArvBufferStatus status = arv_buffer_get_status(buffer);
  frame.status =
      status == ARV_BUFFER_STATUS_SUCCESS ? GrabStatus::kComplete : GrabStatus::kIncomplete;
  if (frame.status == GrabStatus::kIncomplete) frame.detail = BufferStatusText(status);
  frame.frame_id = arv_buffer_get_frame_id(buffer);
  frame.device_timestamp_s = static_cast<double>(arv_buffer_get_timestamp(buffer)) * 1e-9;
  // Aravis stamps the arrival of the frame's first packet with the real-time clock; moved onto
  // the steady clock here.
  const double now_steady = SteadyNowS();
  const double now_real = static_cast<double>(g_get_real_time()) * 1e-6;
  const double arrival_real = static_cast<double>(arv_buffer_get_system_timestamp(buffer)) * 1e-9;
  frame.host_timestamp_s =
      arrival_real > 0 ? now_steady - std::max(0.0, now_real - arrival_real) : now_steady;

  // Aravis describes the image of complete buffers only (asking otherwise is an error); an
  // incomplete one is taken to be what the camera is configured to send.
  const ArvBufferPayloadType payload = arv_buffer_get_payload_type(buffer);
  const bool described =
      status == ARV_BUFFER_STATUS_SUCCESS && arv_buffer_get_n_parts(buffer) > 0 &&
      (payload == ARV_BUFFER_PAYLOAD_TYPE_IMAGE ||
       payload == ARV_BUFFER_PAYLOAD_TYPE_EXTENDED_CHUNK_DATA) &&
      arv_buffer_get_part_data_type(buffer, 0) == ARV_BUFFER_PART_DATA_TYPE_2D_IMAGE;
  int width = described ? arv_buffer_get_image_width(buffer) : 0;
  int height = described ? arv_buffer_get_image_height(buffer) : 0;
  ArvPixelFormat arv_format = described ? arv_buffer_get_image_pixel_format(buffer) : 0;
  if (width <= 0 || height <= 0 || !FromArvFormat(arv_format)) {
    // The leader was lost: the frame is what the camera is configured to send.
    width = applied_.roi.width;
    height = applied_.roi.height;
    arv_format = kArvFormats[static_cast<int>(applied_.pixel_format)].arv;
    if (frame.status == GrabStatus::kComplete) {
      frame.status = GrabStatus::kIncomplete;
      frame.detail = "no image description in the frame";
    }
  }
  std::size_t size = 0;
  const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_data(buffer, &size));
  const PixelFormat format = FromArvFormat(arv_format).value_or(applied_.pixel_format);
  frame.image = frame_pool_.Acquire(cv::Size(width, height),
                                    format == PixelFormat::kMono8 ? CV_8UC1 : CV_16UC1);
  const std::size_t used = UnpackPixels(format, data, size, width, height, frame.image);
  if (used < PayloadBytes(format, width, height) && frame.status == GrabStatus::kComplete) {
    frame.status = GrabStatus::kIncomplete;
    frame.detail = "payload shorter than the image";
  }
  // Missing packets leave holes; zeroed buffers make them 0 rather than an older frame.
  if (frame.status == GrabStatus::kIncomplete)
    std::memset(const_cast<std::uint8_t*>(data), 0, size);
  return frame;
}

Frame AravisCamera::Grab(double timeout_s) {
  Frame frame;
  if (disconnected_) {
    frame.status = GrabStatus::kDisconnected;
    frame.detail = "camera '" + info_.id + "' is disconnected";
    return frame;
  }
  if (!streaming_) throw InputError("camera '" + info_.id + "': Grab before Start");
  const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(timeout_s, 0.0));
  // Waits in slices so that a lost camera is noticed while waiting.
  constexpr auto kSlice = std::chrono::milliseconds(25);
  for (;;) {
    const auto left = deadline - Clock::now();
    const auto slice = std::clamp(std::chrono::duration_cast<std::chrono::microseconds>(left),
                                  std::chrono::microseconds(0),
                                  std::chrono::microseconds(kSlice));
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(slice.count()));
    if (buffer != nullptr) {
      frame = FrameFromBuffer(buffer);
      arv_stream_push_buffer(stream_, buffer);
      last_sign_of_life_s_ = SteadyNowS();
      ++(frame.status == GrabStatus::kComplete ? counted_.completed : counted_.incomplete);
      return frame;
    }
    if (CameraGone()) {
      disconnected_ = true;
      frame.status = GrabStatus::kDisconnected;
      frame.detail = "camera '" + info_.id + "' stopped answering (" +
                     (control_lost_->lost ? "Aravis lost control" : "GVCP probe unanswered") + ")";
      return frame;
    }
    if (Clock::now() >= deadline) {
      ++counted_.timeouts;
      frame.status = GrabStatus::kTimeout;
      frame.detail = "no frame within " + FormatNumber(timeout_s) + " s";
      return frame;
    }
  }
}

StreamStatistics AravisCamera::statistics() const {
  StreamStatistics total = closed_streams_;
  total.completed = counted_.completed;
  total.incomplete = counted_.incomplete;
  total.timeouts = counted_.timeouts;
  if (stream_ != nullptr) {
    guint64 completed = 0;
    guint64 failures = 0;
    guint64 underruns = 0;
    arv_stream_get_statistics(stream_, &completed, &failures, &underruns);
    total.underruns += underruns;
    if (ARV_IS_GV_STREAM(stream_)) {
      guint64 resent = 0;
      guint64 missing = 0;
      arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_), &resent, &missing);
      total.resent_packets += resent;
      total.missing_packets += missing;
    }
  }
  return total;
}

void AravisCamera::Disconnect() {
  const bool was_streaming = streaming_;
  streaming_ = false;
  if (was_streaming && !disconnected_ && camera_ != nullptr) {
    ErrorSlot error;
    arv_camera_stop_acquisition(camera_, error.out());
  }
  DestroyStream();
  if (device_handle_ != nullptr && control_lost_handler_ != 0) {
    g_signal_handler_disconnect(device_handle_, control_lost_handler_);
    control_lost_handler_ = 0;
  }
  if (camera_ != nullptr) g_object_unref(camera_);
  camera_ = nullptr;
  // An emission in flight lasts microseconds; the bound is for a caller that still holds it.
  if (device_handle_ != nullptr)
    ReleaseLastReferenceHere(G_OBJECT(device_handle_), std::chrono::seconds(10));
  device_handle_ = nullptr;
}

bool AravisCamera::Reconnect(double timeout_s) {
  if (!disconnected_) return true;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  // Wait until the camera answers, then let go of the old handles: they leave control of the
  // camera that came back quickly, where a dead one would make each teardown step time out.
  while (!address_.empty() && ProbeGvcp(address_, 0.1) != GvcpProbeResult::kAlive) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const bool was_streaming = streaming_;
  const AppliedCameraSettings before = applied_;
  Disconnect();
  for (;;) {
    try {
      Connect();
      break;
    } catch (const std::exception&) {
      Disconnect();
      if (Clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  CameraSettings settings;
  settings.binning = before.binning;
  settings.pixel_format = before.pixel_format;
  settings.roi = before.roi;
  if (before.exposure_s > 0) settings.exposure_s = before.exposure_s;
  if (!before.gain_unit.empty()) settings.gain = before.gain;
  if (before.frame_rate_hz > 0) settings.frame_rate_hz = before.frame_rate_hz;
  settings.trigger = before.trigger;
  Configure(settings);
  if (was_streaming) Start();
  return true;
}

// ---- Features -----------------------------------------------------------------------------

void AddFeature(ArvGcFeatureNode* node, std::vector<CameraFeature>& features) {
  CameraFeature feature;
  feature.name = Text(arv_gc_feature_node_get_name(node));
  const ArvGcAccessMode access = arv_gc_feature_node_get_actual_access_mode(node);
  feature.writable = access == ARV_GC_ACCESS_MODE_RW || access == ARV_GC_ACCESS_MODE_WO;
  GError* error = nullptr;
  if (ARV_IS_GC_ENUMERATION(node)) {
    feature.type = "enumeration";
    ArvGcEnumeration* enumeration = ARV_GC_ENUMERATION(node);
    feature.value = Text(arv_gc_enumeration_get_string_value(enumeration, &error));
    g_clear_error(&error);
    guint count = 0;
    const char** values =
        arv_gc_enumeration_dup_available_string_values(enumeration, &count, &error);
    for (guint i = 0; i < count; ++i) feature.choices.emplace_back(values[i]);
    g_free(values);
  } else if (ARV_IS_GC_COMMAND(node)) {
    feature.type = "command";
  } else if (ARV_IS_GC_BOOLEAN(node)) {
    feature.type = "boolean";
    feature.value = arv_gc_boolean_get_value(ARV_GC_BOOLEAN(node), &error) ? "true" : "false";
  } else if (ARV_IS_GC_FLOAT(node)) {
    feature.type = "float";
    ArvGcFloat* value = ARV_GC_FLOAT(node);
    feature.value = FormatNumber(arv_gc_float_get_value(value, &error));
    g_clear_error(&error);
    feature.min = arv_gc_float_get_min(value, &error);
    g_clear_error(&error);
    feature.max = arv_gc_float_get_max(value, &error);
    g_clear_error(&error);
    feature.unit = Text(arv_gc_float_get_unit(value));
  } else if (ARV_IS_GC_INTEGER(node)) {
    feature.type = "integer";
    ArvGcInteger* value = ARV_GC_INTEGER(node);
    feature.value = std::to_string(arv_gc_integer_get_value(value, &error));
    g_clear_error(&error);
    feature.min = static_cast<double>(arv_gc_integer_get_min(value, &error));
    g_clear_error(&error);
    feature.max = static_cast<double>(arv_gc_integer_get_max(value, &error));
    g_clear_error(&error);
    feature.increment = static_cast<double>(arv_gc_integer_get_inc(value, &error));
    feature.unit = Text(arv_gc_integer_get_unit(value));
  } else if (ARV_IS_GC_STRING(node)) {
    feature.type = "string";
    feature.value = Text(arv_gc_string_get_value(ARV_GC_STRING(node), &error));
  } else {
    return;
  }
  g_clear_error(&error);
  features.push_back(std::move(feature));
}

void CollectFeatures(ArvGc* genicam,
                     const char* name,
                     std::vector<CameraFeature>& features,
                     int depth) {
  ArvGcNode* node = arv_gc_get_node(genicam, name);
  if (node == nullptr || !ARV_IS_GC_FEATURE_NODE(node) || depth > 16) return;
  ArvGcFeatureNode* feature = ARV_GC_FEATURE_NODE(node);
  GError* error = nullptr;
  const bool available = arv_gc_feature_node_is_available(feature, &error) &&
                         arv_gc_feature_node_is_implemented(feature, &error);
  g_clear_error(&error);
  if (!available) return;
  if (ARV_IS_GC_CATEGORY(node)) {
    for (const GSList* item = arv_gc_category_get_features(ARV_GC_CATEGORY(node)); item != nullptr;
         item = item->next) {
      CollectFeatures(genicam, static_cast<const char*>(item->data), features, depth + 1);
    }
    return;
  }
  AddFeature(feature, features);
}

std::optional<double> AravisCamera::TemperatureC() const {
  if (disconnected_ || camera_ == nullptr || !Has("DeviceTemperature")) return std::nullopt;
  ErrorSlot error;
  const double celsius = arv_camera_get_float(camera_, "DeviceTemperature", error.out());
  if (error.failed() || !std::isfinite(celsius)) return std::nullopt;
  return celsius;
}

std::vector<CameraFeature> AravisCamera::Features() const {
  std::vector<CameraFeature> features;
  if (disconnected_ || device_handle_ == nullptr) return features;
  CollectFeatures(arv_device_get_genicam(device_handle_), "Root", features, 0);
  return features;
}

}  // namespace

std::unique_ptr<Camera> OpenAravisCamera(const std::string& device,
                                         const CameraOpenOptions& options) {
  if (device.empty()) throw InputError("camera id 'aravis:' names no device");
  return std::make_unique<AravisCamera>(device, options);
}

std::vector<CameraInfo> ListAravisCameras() {
  arv_update_device_list();
  std::vector<CameraInfo> cameras;
  for (unsigned int i = 0; i < arv_get_n_devices(); ++i) {
    CameraInfo info;
    info.backend = "aravis";
    info.id = "aravis:" + Text(arv_get_device_id(i));
    const std::string protocol = Text(arv_get_device_protocol(i));
    info.transport = protocol == "GigEVision"   ? "GigE Vision"
                     : protocol == "USB3Vision" ? "USB3 Vision"
                                                : protocol;
    info.vendor = Text(arv_get_device_vendor(i));
    info.model = Text(arv_get_device_model(i));
    info.serial = Text(arv_get_device_serial_nbr(i));
    info.address = Text(arv_get_device_address(i));
    cameras.push_back(std::move(info));
  }
  return cameras;
}

}  // namespace celestim
