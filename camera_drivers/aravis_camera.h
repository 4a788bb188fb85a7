// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The Aravis backend (GigE Vision, USB3 Vision): ArvCamera + ArvStream with a buffer pool.
// Usually opened by id through the device registry (hil/device_registry.h, "aravis:...").
//
// Feature names: SFNC names are mapped onto what a camera offers (ExposureTime or
// ExposureTimeAbs, Gain or GainRaw, BlackLevel or BlackLevelRaw, AcquisitionFrameRate or
// AcquisitionFrameRateAbs) by ArvCamera; Configure reads every value back after writing it.
// Disconnects: Aravis' "control-lost" signal (heartbeat thread) plus a GVCP liveness probe when
// frames stop (gvcp_probe.h).
#include <memory>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"
#include "camera_drivers/open_options.h"

namespace celestim {

// `device`: an IPv4 address (loopback ones are opened without discovery) or an Aravis device id.
std::unique_ptr<Camera> OpenAravisCamera(const std::string& device,
                                         const CameraOpenOptions& options);

// Aravis discovery: broadcasts on every interface and scans USB. Not for tests.
std::vector<CameraInfo> ListAravisCameras();

}  // namespace celestim
