// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/monitored_devices.h"

namespace celestim {

PresentTiming MonitoredDisplay::Show(const cv::Mat& image, std::uint32_t frame_id) {
  if (monitor_.WantsImages()) last_shown_ = image;
  return inner_.Show(image, frame_id);
}

Frame MonitoredCamera::Grab(double timeout_s) {
  if (!monitor_.control().WaitWhilePaused()) {
    throw StoppedByOperator("stopped from the console; nothing was written");
  }
  Frame frame = inner_.Grab(timeout_s);
  FrameReport report;
  report.index = grabs_++;
  report.frame_id = static_cast<std::uint32_t>(frame.frame_id);
  report.dropped = frame.status != GrabStatus::kComplete;
  if (report.dropped) report.drop_reason = std::string(GrabStatusName(frame.status));
  if (monitor_.WantsImages()) {
    report.grabbed = frame.image;
    if (display_) report.shown = display_->last_shown();
  }
  monitor_.PublishFrame(report);
  monitor_.AddProgress();
  const double now_s = SteadyNowS();
  if (now_s - last_camera_s_ >= 1.0) {
    last_camera_s_ = now_s;
    monitor_.PublishCamera(CameraStatusJson(inner_));
  }
  return frame;
}

nlohmann::json CameraStatusJson(const Camera& camera) {
  const AppliedCameraSettings a = camera.applied();
  const StreamStatistics st = camera.statistics();
  const std::optional<double> temperature_c = camera.TemperatureC();
  const std::string trigger = a.trigger.mode == TriggerMode::kSoftware ? "software"
                              : a.trigger.mode == TriggerMode::kHardware
                                  ? "hardware " + a.trigger.line
                                  : "free run";
  return {{"id", camera.info().id},
          {"connected", true},
          {"pixel_format", std::string(PixelFormatName(a.pixel_format))},
          {"exposure_s", a.exposure_s},
          {"gain", a.gain},
          {"gain_unit", a.gain_unit},
          {"black_level", a.black_level},
          {"frame_rate_hz", a.frame_rate_hz},
          {"roi",
           std::to_string(a.roi.width) + "×" + std::to_string(a.roi.height) + "+" +
               std::to_string(a.roi.x) + "+" + std::to_string(a.roi.y)},
          {"binning", a.binning},
          {"trigger", trigger},
          {"temperature_c", temperature_c ? nlohmann::json(*temperature_c) : nlohmann::json()},
          {"statistics",
           {{"completed", st.completed},
            {"incomplete", st.incomplete},
            {"timeouts", st.timeouts},
            {"missing_packets", st.missing_packets},
            {"resent_packets", st.resent_packets},
            {"underruns", st.underruns}}}};
}

}  // namespace celestim
