// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/fake_gige_bench.h"

#include <mutex>

#include "camera_drivers/aravis_camera.h"
#include "core/errors.h"
#include "mocks/fake_gige_camera.h"
#include "mocks/mock_camera.h"
#include "mocks/mock_display.h"

namespace celestim {
namespace {

// What the display shows, as the mock display's screen, and the camera that looks at it.
struct Mirror {
  Mirror(const MockDisplayOptions& screen, const SyntheticOpticsOptions& optics)
      : display(screen), camera(display, optics) {
    camera.Start();
  }

  // Codes (CV_16UC1, screen size) as an image the mirror shows unchanged: its presentation has
  // no LUT, dithering or marker, and the image fills the screen, so code in = code shown.
  void Show(const cv::Mat& codes, std::uint32_t frame_id) {
    const int bits = display.bit_depth();
    cv::Mat image;
    if (bits == 8) {
      codes.convertTo(image, CV_8UC1);
    } else {
      // 16-bit input is quantised as floor(v · M / 65535 + 1/2): v = code · 65535 / M rounds back.
      codes.convertTo(image, CV_16UC1, 65535.0 / ((1 << bits) - 1));
    }
    const std::lock_guard<std::mutex> lock(mutex);
    display.Show(image, frame_id);
  }

  void SetMount(const MountAttitude& mount) {
    const std::lock_guard<std::mutex> lock(mutex);
    camera.SetMount(mount);
  }

  // The fake's fill: one triggered MockCamera frame, at the request's exposure and format.
  void Fill(const FakeFrameRequest& request, cv::Mat& image) {
    const std::lock_guard<std::mutex> lock(mutex);
    const AppliedCameraSettings& now = applied;
    if (!configured || now.exposure_s != request.exposure_s ||
        now.pixel_format != request.pixel_format) {
      CameraSettings settings;
      settings.exposure_s = request.exposure_s;
      settings.pixel_format = request.pixel_format;
      TriggerSettings trigger;
      trigger.mode = TriggerMode::kSoftware;
      settings.trigger = trigger;
      applied = camera.Configure(settings);
      configured = true;
    }
    camera.SoftwareTrigger();
    const Frame frame = camera.Grab(1.0);
    image.setTo(0);
    if (frame.image.empty()) return;
    // Sensor pixels of the fake beyond the optics' camera are dark.
    const cv::Rect inside = request.roi & cv::Rect(0, 0, frame.image.cols, frame.image.rows);
    if (inside.empty()) return;
    frame.image(inside).copyTo(image(inside - request.roi.tl()));
  }

  std::mutex mutex;
  MockDisplay display;
  MockCamera camera;
  AppliedCameraSettings applied;
  bool configured = false;
};

class MirroringDisplay final : public Display {
 public:
  MirroringDisplay(std::unique_ptr<Display> inner, std::shared_ptr<Mirror> mirror)
      : inner_(std::move(inner)), mirror_(std::move(mirror)) {}

  int width_px() const override { return inner_->width_px(); }
  int height_px() const override { return inner_->height_px(); }
  int bit_depth() const override { return inner_->bit_depth(); }
  double refresh_hz() const override { return inner_->refresh_hz(); }
  std::string Describe() const override { return inner_->Describe(); }
  void SetPresentation(const PresentationOptions& options) override {
    inner_->SetPresentation(options);
  }
  const PresentationOptions& presentation() const override { return inner_->presentation(); }
  PresentTiming Show(const cv::Mat& image, std::uint32_t frame_id) override {
    const PresentTiming timing = inner_->Show(image, frame_id);
    const cv::Mat codes = inner_->LastFrame();
    if (codes.size() != inner_->size()) {
      throw InputError("fake-gige bench: the display must capture its whole screen on each Show");
    }
    mirror_->Show(codes, frame_id);
    return timing;
  }
  bool Hold(double seconds) override { return inner_->Hold(seconds); }
  cv::Mat LastFrame() const override { return inner_->LastFrame(); }
  void Close() override { inner_->Close(); }

 private:
  std::unique_ptr<Display> inner_;
  std::shared_ptr<Mirror> mirror_;
};

// The Aravis camera, keeping the fake (and through it the mirror) alive while it is open.
class FakeBackedCamera final : public Camera {
 public:
  FakeBackedCamera(std::shared_ptr<Mirror> mirror,
                   std::unique_ptr<FakeGigeCamera> fake,
                   std::unique_ptr<Camera> camera)
      : mirror_(std::move(mirror)), fake_(std::move(fake)), camera_(std::move(camera)) {}
  ~FakeBackedCamera() override { camera_.reset(); }  // close the stream before the fake stops

  CameraInfo info() const override { return camera_->info(); }
  AppliedCameraSettings Configure(const CameraSettings& settings) override {
    return camera_->Configure(settings);
  }
  AppliedCameraSettings applied() const override { return camera_->applied(); }
  std::vector<CameraFeature> Features() const override { return camera_->Features(); }
  void Start() override { camera_->Start(); }
  void Stop() override { camera_->Stop(); }
  bool streaming() const override { return camera_->streaming(); }
  void SoftwareTrigger() override { camera_->SoftwareTrigger(); }
  Frame Grab(double timeout_s) override { return camera_->Grab(timeout_s); }
  StreamStatistics statistics() const override { return camera_->statistics(); }
  bool Reconnect(double timeout_s) override { return camera_->Reconnect(timeout_s); }

 private:
  std::shared_ptr<Mirror> mirror_;
  std::unique_ptr<FakeGigeCamera> fake_;
  std::unique_ptr<Camera> camera_;
};

}  // namespace

FakeGigeBench MakeFakeGigeBench(std::unique_ptr<Display> display,
                                const SyntheticOpticsOptions& optics,
                                const std::string& address) {
  MockDisplayOptions screen = optics.screen;
  screen.width_px = display->width_px();
  screen.height_px = display->height_px();
  screen.bit_depth = display->bit_depth();
  screen.presentation = PresentationOptions{};
  SyntheticOpticsOptions mirror_optics = optics;
  mirror_optics.screen = screen;
  auto mirror = std::make_shared<Mirror>(screen, mirror_optics);
  FakeGigeOptions fake_options;
  fake_options.address = address;
  fake_options.serial = "CELESTIM-HIL";
  Mirror* fill_target = mirror.get();
  fake_options.fill = [fill_target](const FakeFrameRequest& request, cv::Mat& image) {
    fill_target->Fill(request, image);
  };
  auto fake = std::make_unique<FakeGigeCamera>(fake_options);
  std::unique_ptr<Camera> aravis = OpenAravisCamera(address, {});
  FakeGigeBench bench;
  bench.set_mount = [fill_target](const MountAttitude& mount) { fill_target->SetMount(mount); };
  bench.display = std::make_unique<MirroringDisplay>(std::move(display), mirror);
  bench.camera =
      std::make_unique<FakeBackedCamera>(std::move(mirror), std::move(fake), std::move(aravis));
  return bench;
}

}  // namespace celestim
