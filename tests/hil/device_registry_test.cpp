// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// The device registry: every choice of display and camera is a row, and bench.json, camera ids,
// listing and the error messages all come from the rows.
#include "hil/device_registry.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <set>

#include "core/errors.h"
#include "hil/bench.h"
#include "mocks/fake_v4l2_device.h"
#include "tests/support/error_message.h"

namespace celestim {
namespace {

using testing::InputErrorMessage;

TEST(DeviceRegistry, NamesAreUniqueAndEveryBackendHasADescriptionAndAWayToOpen) {
  std::set<std::string_view> displays, cameras;
  for (const DisplayBackend& row : DisplayBackends()) {
    EXPECT_TRUE(displays.insert(row.name).second) << row.name;
    EXPECT_FALSE(row.description.empty()) << row.name;
  }
  for (const CameraBackend& row : CameraBackends()) {
    EXPECT_TRUE(cameras.insert(row.name).second) << row.name;
    EXPECT_FALSE(row.description.empty()) << row.name;
    EXPECT_TRUE(row.open) << row.name;
    // Opened by id exactly when an id example is given; ids start with the row's name.
    EXPECT_EQ(static_cast<bool>(row.open_by_id), !row.id_example.empty()) << row.name;
    if (!row.id_example.empty()) {
      EXPECT_TRUE(row.id_example.starts_with(std::string(row.name) + ":")) << row.name;
    }
    if (!row.needs_display.empty()) FindDisplayBackend(std::string(row.needs_display));
  }
  EXPECT_EQ(displays, (std::set<std::string_view>{"glfw", "mock", "none"}));
  EXPECT_EQ(cameras, (std::set<std::string_view>{"aravis", "v4l2", "mock", "fake-gige", "screen"}));
}

TEST(DeviceRegistry, BenchJsonTypesAndTheirErrorsComeFromTheRows) {
  for (const CameraBackend& row : CameraBackends()) {
    nlohmann::json camera = {{"type", row.name}};
    if (!row.id_example.empty()) camera["id"] = row.id_example;
    if (row.needs_optics) camera["optics"] = "optics.json";
    const std::string display = row.needs_display.empty() ? "mock" : std::string(row.needs_display);
    const BenchConfig config =
        ParseBenchConfig({{"display", {{"type", display}}}, {"camera", camera}}, "bench.json");
    EXPECT_EQ(config.camera, &row);
    ASSERT_NE(config.display, nullptr);
    EXPECT_EQ(config.display->name, display);
  }
  const std::string unknown = InputErrorMessage([] {
    ParseBenchConfig({{"display", {{"type", "crt"}}}}, "bench.json");
  });
  EXPECT_NE(unknown.find("/display/type"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(DisplayBackendNames()), std::string::npos) << unknown;
  const std::string unknown_camera = InputErrorMessage([] {
    ParseBenchConfig({{"display", {{"type", "mock"}}}, {"camera", {{"type", "webcam"}}}},
                     "bench.json");
  });
  EXPECT_NE(unknown_camera.find(CameraBackendNames()), std::string::npos) << unknown_camera;
  // An id of another backend, and an id for a camera that is not opened by one.
  const std::string crossed = InputErrorMessage([] {
    ParseBenchConfig({{"display", {{"type", "glfw"}}},
                      {"camera", {{"type", "aravis"}, {"id", "v4l2:/dev/video0"}}}},
                     "bench.json");
  });
  EXPECT_NE(crossed.find("/camera/id"), std::string::npos) << crossed;
  const std::string stray = InputErrorMessage([] {
    ParseBenchConfig(
        {{"display", {{"type", "mock"}}},
         {"camera", {{"type", "mock"}, {"optics", "o.json"}, {"id", "aravis:127.0.0.2"}}}},
        "bench.json");
  });
  EXPECT_NE(stray.find("/camera/id"), std::string::npos) << stray;
}

TEST(DeviceRegistry, MalformedIdsNameTheFormsIdsTake) {
  for (const char* id : {"nonsense", "aravis:", "v4l2:", "mock:x", "screen:0"}) {
    const std::string message = InputErrorMessage([id] { ParseCameraId(id); });
    EXPECT_NE(message.find(std::string("'") + id + "'"), std::string::npos) << message;
    EXPECT_THROW(OpenCamera(id), InputError) << id;
  }
  EXPECT_NE(InputErrorMessage([] {
              ParseCameraId("nonsense");
            }).find("aravis:127.0.0.2 or v4l2:/dev/video0"),
            std::string::npos);
  const ParsedCameraId parsed = ParseCameraId("v4l2:/dev/video3");
  EXPECT_EQ(parsed.backend->name, "v4l2");
  EXPECT_EQ(parsed.rest, "/dev/video3");
}

TEST(DeviceRegistry, OpensAndListsAV4l2CameraThroughItsRow) {
  FakeV4l2Options fake;
  fake.formats = {V4L2_PIX_FMT_GREY};
  CameraOpenOptions options;
  options.v4l2_system = std::make_shared<FakeV4l2Device>(fake);
  ListCamerasOptions list;
  list.backends = {"v4l2"};
  list.open_options = options;
  const std::vector<CameraInfo> cameras = ListCameras(list);
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].id, "v4l2:/dev/video0");
  const std::unique_ptr<Camera> camera = OpenCamera(cameras[0].id, options);
  EXPECT_EQ(camera->info().backend, "v4l2");
  EXPECT_EQ(camera->applied().roi.size(), fake.size);
  list.backends = {"mock"};
  EXPECT_NE(InputErrorMessage([&] { ListCameras(list); }).find("cannot list"), std::string::npos);
}

}  // namespace
}  // namespace celestim
