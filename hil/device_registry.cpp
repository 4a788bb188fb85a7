// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "hil/device_registry.h"

#include <algorithm>

#include "camera_drivers/aravis_camera.h"
#include "camera_drivers/v4l2_camera.h"
#include "core/errors.h"
#include "hil/bench.h"
#include "hil/fake_gige_bench.h"
#include "hil/stages.h"
#include "mocks/mock_camera.h"

namespace celestim {
namespace {

// ---- displays ---------------------------------------------------------------------------------

std::unique_ptr<Display> OpenMockDisplay(const DisplayRequest& request) {
  // With synthetic optics the screen is the optics' (size, pitch, emission); without, the
  // bench.json's width_px / height_px / refresh_hz.
  MockDisplayOptions options =
      request.optics ? request.optics->screen : request.config.mock_display_options;
  options.presentation = request.config.display_options.presentation;
  return std::make_unique<MockDisplay>(options);
}

std::unique_ptr<Display> OpenMonitorDisplay(const DisplayRequest& request) {
  DisplayOptions options = request.config.display_options;
  if (request.capture == CaptureSource::kBackBuffer) {
    options.capture = CaptureSource::kBackBuffer;
  } else if (request.capture == CaptureSource::kXScreen &&
             options.capture == CaptureSource::kNone) {
    // What the X server shows after the swap, as a camera in front of the screen would see it.
    options.capture = CaptureSource::kXScreen;
    options.capture_region = cv::Rect();
  }
  return OpenGlfwDisplay(options);
}

// Rows are filled member by member: GCC warns on designated initializers that leave members out.
std::vector<DisplayBackend> MakeDisplayBackends() {
  std::vector<DisplayBackend> rows(3);
  DisplayBackend& glfw = rows[0];
  glfw.name = "glfw";
  glfw.description = "full-screen window on a monitor (GLFW + OpenGL), display/glfw_display.cpp";
  glfw.presents_on_monitor = true;
  glfw.open = OpenMonitorDisplay;

  DisplayBackend& mock = rows[1];
  mock.name = "mock";
  mock.description =
      "in-memory screen with the synthetic optics' pitch and emission, mocks/mock_display.cpp";
  mock.open = OpenMockDisplay;

  DisplayBackend& none = rows[2];
  none.name = "none";
  none.description = "no display: rendered images go through the noise model only";
  return rows;
}

// ---- cameras ----------------------------------------------------------------------------------

// A camera opened by id: bench.json's /camera/id, with or without the "<name>:" scheme.
OpenedCamera OpenById(const CameraBackend& row, const CameraRequest& request) {
  const std::string& id = request.config.camera_id;
  const std::string scheme = std::string(row.name) + ":";
  return {row.open_by_id(id.starts_with(scheme) ? id.substr(scheme.size()) : id, {}), {}};
}

std::function<void(const MountAttitude&)> MountOf(MockCamera* mock) {
  return [mock](const MountAttitude& mount) { mock->SetMount(mount); };
}

OpenedCamera OpenMockCamera(CameraRequest& request) {
  auto camera = std::make_unique<MockCamera>(*request.mock_display, *request.optics);
  std::function<void(const MountAttitude&)> set_mount = MountOf(camera.get());
  return {std::move(camera), std::move(set_mount)};
}

OpenedCamera OpenFakeGige(CameraRequest& request) {
  FakeGigeBench fake = MakeFakeGigeBench(
      std::move(request.display), *request.optics, request.config.fake_gige_address);
  request.display = std::move(fake.display);
  return {std::move(fake.camera), std::move(fake.set_mount)};
}

std::unique_ptr<Camera> OpenV4l2ById(const std::string& path, const CameraOpenOptions& options) {
  return OpenV4l2Camera(path, options.v4l2_system, options);
}

std::vector<CameraInfo> ListV4l2(const CameraOpenOptions& options) {
  const std::shared_ptr<V4l2System> system =
      options.v4l2_system ? options.v4l2_system : LibV4l2System();
  return ListV4l2Cameras(*system);
}

std::vector<CameraBackend> MakeCameraBackends() {
  std::vector<CameraBackend> rows;
  CameraBackend& aravis = rows.emplace_back();
  aravis.name = "aravis";
  aravis.description =
      "GigE Vision / USB3 Vision camera through Aravis, camera_drivers/aravis_camera.cpp";
  aravis.id_example = "aravis:127.0.0.2";
  aravis.needs_display = "glfw";  // a real camera looks at the monitor
  aravis.open_by_id = OpenAravisCamera;
  aravis.list = [](const CameraOpenOptions&) { return ListAravisCameras(); };

  CameraBackend& v4l2 = rows.emplace_back();
  v4l2.name = "v4l2";
  v4l2.description = "V4L2 capture device, camera_drivers/v4l2_camera.cpp";
  v4l2.id_example = "v4l2:/dev/video0";
  v4l2.needs_display = "glfw";
  v4l2.open_by_id = OpenV4l2ById;
  v4l2.list = ListV4l2;

  CameraBackend& mock = rows.emplace_back();
  mock.name = "mock";
  mock.description = "the synthetic optics' view of the mock display, mocks/mock_camera.cpp";
  mock.needs_optics = true;
  mock.needs_display = "mock";
  mock.open = OpenMockCamera;

  CameraBackend& fake_gige = rows.emplace_back();
  fake_gige.name = "fake-gige";
  fake_gige.description =
      "the synthetic optics' view of what the display shows, served by a fake GigE Vision camera "
      "on loopback and grabbed through Aravis, hil/fake_gige_bench.cpp";
  fake_gige.needs_optics = true;
  fake_gige.takes_address = true;
  fake_gige.display_capture = CaptureSource::kXScreen;
  fake_gige.roi_from_optics = true;
  fake_gige.open = OpenFakeGige;

  CameraBackend& screen = rows.emplace_back();
  screen.name = "screen";
  screen.description = "what the display drew, read back (no optics), hil/stages.cpp";
  screen.software_trigger = false;
  screen.display_capture = CaptureSource::kBackBuffer;
  screen.open = [](CameraRequest& request) {
    return OpenedCamera{MakeScreenCamera(*request.display), {}};
  };

  // Rows opened by id open the same way from a bench.json.
  for (CameraBackend& row : rows) {
    if (row.open_by_id && !row.open) {
      row.open = [name = std::string(row.name)](CameraRequest& request) {
        return OpenById(FindCameraBackend(name), request);
      };
    }
  }
  return rows;
}

template <typename Row>
std::string Names(const std::vector<Row>& rows) {
  std::string names;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) names += i + 1 == rows.size() ? " or " : ", ";
    names += "\"" + std::string(rows[i].name) + "\"";
  }
  return names;
}

template <typename Row>
const Row& Find(const std::vector<Row>& rows, const std::string& name, const char* what) {
  for (const Row& row : rows) {
    if (row.name == name) return row;
  }
  throw InputError(std::string(what) + " \"" + name + "\": must be " + Names(rows));
}

std::string IdForms() {
  std::string forms;
  for (const CameraBackend& row : CameraBackends()) {
    if (row.id_example.empty()) continue;
    forms += (forms.empty() ? "" : " or ") + std::string(row.id_example);
  }
  return forms;
}

}  // namespace

const std::vector<DisplayBackend>& DisplayBackends() {
  static const std::vector<DisplayBackend> rows = MakeDisplayBackends();
  return rows;
}

const std::vector<CameraBackend>& CameraBackends() {
  static const std::vector<CameraBackend> rows = MakeCameraBackends();
  return rows;
}

const DisplayBackend& FindDisplayBackend(const std::string& name) {
  return Find(DisplayBackends(), name, "display type");
}

const CameraBackend& FindCameraBackend(const std::string& name) {
  return Find(CameraBackends(), name, "camera type");
}

std::string DisplayBackendNames() { return Names(DisplayBackends()); }
std::string CameraBackendNames() { return Names(CameraBackends()); }

ParsedCameraId ParseCameraId(const std::string& id) {
  const std::size_t colon = id.find(':');
  if (colon != std::string::npos) {
    const std::string scheme = id.substr(0, colon);
    for (const CameraBackend& row : CameraBackends()) {
      if (row.name != scheme || !row.open_by_id) continue;
      if (colon + 1 == id.size()) {
        throw InputError("camera id '" + id + "' names no device (e.g. " +
                         std::string(row.id_example) + ")");
      }
      return {&row, id.substr(colon + 1)};
    }
  }
  throw InputError("camera id '" + id + "': expected " + IdForms());
}

std::unique_ptr<Camera> OpenCamera(const std::string& id, const CameraOpenOptions& options) {
  const ParsedCameraId parsed = ParseCameraId(id);
  return parsed.backend->open_by_id(parsed.rest, options);
}

std::vector<CameraInfo> ListCameras(const ListCamerasOptions& options) {
  for (const std::string& name : options.backends) {
    if (!FindCameraBackend(name).list) {
      throw InputError("camera type \"" + name + "\" cannot list its cameras");
    }
  }
  std::vector<CameraInfo> cameras;
  for (const CameraBackend& row : CameraBackends()) {
    if (!row.list) continue;
    const bool asked =
        options.backends.empty() ||
        std::find(options.backends.begin(), options.backends.end(), std::string(row.name)) !=
            options.backends.end();
    if (!asked) continue;
    for (CameraInfo& info : row.list(options.open_options)) cameras.push_back(std::move(info));
  }
  return cameras;
}

}  // namespace celestim
