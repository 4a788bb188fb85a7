// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "camera_drivers/camera_factory.h"

#include "camera_drivers/aravis_camera.h"
#include "camera_drivers/v4l2_camera.h"
#include "core/errors.h"

namespace celestim {

std::unique_ptr<Camera> OpenCamera(const std::string& id, const CameraOpenOptions& options) {
  const std::size_t colon = id.find(':');
  const std::string backend = colon == std::string::npos ? "" : id.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : id.substr(colon + 1);
  if (backend == "aravis") return OpenAravisCamera(rest, options);
  if (backend == "v4l2") {
    if (rest.empty()) throw InputError("camera id 'v4l2:' names no device (v4l2:/dev/videoN)");
    return OpenV4l2Camera(rest, options.v4l2_system, options);
  }
  throw InputError("camera id '" + id +
                   "': expected aravis:<address or device id> or v4l2:<device path>");
}

std::vector<CameraInfo> ListCameras(const ListCamerasOptions& options) {
  std::vector<CameraInfo> cameras;
  if (options.aravis) cameras = ListAravisCameras();
  if (options.v4l2) {
    const std::shared_ptr<V4l2System> system =
        options.v4l2_system ? options.v4l2_system : LibV4l2System();
    for (CameraInfo& info : ListV4l2Cameras(*system)) cameras.push_back(std::move(info));
  }
  return cameras;
}

}  // namespace celestim
