// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The bench's devices: one table row per display backend and per camera backend. bench.json's
// /display/type and /camera/type, `celestim calibrate --display/--camera`, `celestim camera
// list/open`, camera ids ("aravis:127.0.0.2") and the error messages that list the choices all
// read these two tables, so a backend is added by one row here plus its own file
// (docs/architecture.md has a worked example).
//
// A row says what its backend needs (an id, the synthetic optics, a mock display, a display
// that reads back what it shows) and how it opens; the bench (hil/bench.h) asks the rows and
// never names a backend itself.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "camera_drivers/camera.h"
#include "camera_drivers/open_options.h"
#include "display/display.h"
#include "mocks/mock_display.h"
#include "mocks/synthetic_optics.h"

namespace celestim {

struct BenchConfig;

// What a display row opens from.
struct DisplayRequest {
  const BenchConfig& config;
  const SyntheticOpticsOptions* optics;  // null unless the bench has an optics file
  // What the display must read back for the bench's camera (CameraBackend::display_capture).
  CaptureSource capture = CaptureSource::kNone;
};

struct DisplayBackend {
  std::string_view name;  // bench.json /display/type
  std::string_view description;
  // Presents on a monitor through GLFW: shown from the main thread.
  bool presents_on_monitor = false;
  // Opens the display; empty for "none" (the noise-only bench, no devices).
  std::function<std::unique_ptr<Display>(const DisplayRequest&)> open;
};

// What a camera row opens from, and what it opens.
struct CameraRequest {
  const BenchConfig& config;
  const SyntheticOpticsOptions* optics;  // set when the row needs_optics
  // The bench's display; a row that wraps the display (fake-gige) replaces it.
  std::unique_ptr<Display>& display;
  // The display as a MockDisplay when it is one (DisplayBackend "mock"), else null.
  const MockDisplay* mock_display;
};
struct OpenedCamera {
  std::unique_ptr<Camera> camera;
  // Turns a simulated camera's mount between calibration views; empty for a camera the operator
  // turns.
  std::function<void(const MountAttitude&)> set_mount;
};

struct CameraBackend {
  std::string_view name;  // bench.json /camera/type; the scheme of ids "<name>:<rest>"
  std::string_view description;
  // Opened by id ("aravis:127.0.0.2"): `id_example` is shown when the id is missing or malformed;
  // empty for cameras that are not opened by id.
  std::string_view id_example;
  bool needs_optics = false;       // the synthetic optics JSON (/camera/optics)
  bool takes_address = false;      // a loopback address of its own (/camera/address)
  std::string_view needs_display;  // the display backend it must look at; empty: any
  bool software_trigger = true;    // can be triggered once per grab
  // What a monitor display must read back for this camera to see it.
  CaptureSource display_capture = CaptureSource::kNone;
  // Its sensor is larger than the simulated camera: read out only the optics' camera pixels.
  bool roi_from_optics = false;
  std::function<OpenedCamera(CameraRequest&)> open;
  // By id: `rest` is the id without "<name>:". Empty for cameras that are not opened by id.
  std::function<std::unique_ptr<Camera>(const std::string& rest, const CameraOpenOptions&)>
      open_by_id;
  // The cameras of this backend present, with their ids. Empty: the backend cannot enumerate.
  std::function<std::vector<CameraInfo>(const CameraOpenOptions&)> list;
};

const std::vector<DisplayBackend>& DisplayBackends();
const std::vector<CameraBackend>& CameraBackends();

// The row named `name`. Throws InputError listing the names when there is none.
const DisplayBackend& FindDisplayBackend(const std::string& name);
const CameraBackend& FindCameraBackend(const std::string& name);
// "\"glfw\", \"mock\" or \"none\"": the rows' names, for messages.
std::string DisplayBackendNames();
std::string CameraBackendNames();

// The row of an id "<name>:<rest>" (a backend opened by id) and the rest. Throws InputError
// naming the id and the forms ids take when the scheme is unknown or the rest is empty.
struct ParsedCameraId {
  const CameraBackend* backend = nullptr;
  std::string rest;
};
ParsedCameraId ParseCameraId(const std::string& id);

// Opens the camera `id` by its backend's row. Throws InputError naming the id when it is
// malformed or no camera answers there, CameraError when the camera answers but cannot be set
// up. Ids:
//   "aravis:127.0.0.2"     GigE Vision camera by IPv4 address. Loopback addresses (127/8) are
//                          opened directly, without any discovery packet; other addresses may
//                          fall back to Aravis discovery, which broadcasts on every interface.
//   "aravis:<device id>"   any Aravis device id (e.g. "Aravis-Fake-GV01", a U3V serial): resolved
//                          by Aravis discovery (broadcasts; for a bench, not for CI).
//   "v4l2:/dev/video0"     a V4L2 capture device.
std::unique_ptr<Camera> OpenCamera(const std::string& id, const CameraOpenOptions& options = {});

struct ListCamerasOptions {
  // Backends to ask (names of rows with a `list`); empty: every one. Aravis discovery broadcasts
  // GigE Vision discovery packets on every interface and scans USB: allowed on a bench, never in
  // tests (they run it inside a private network namespace).
  std::vector<std::string> backends;
  CameraOpenOptions open_options;  // e.g. the V4L2 system calls
};
// Cameras present, with the ids OpenCamera takes.
std::vector<CameraInfo> ListCameras(const ListCamerasOptions& options = {});

}  // namespace celestim
