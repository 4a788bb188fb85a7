// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// The V4L2 backend: capability checks (VIDIOC_QUERYCAP: video capture + streaming I/O), format
// negotiation in the order GREY, Y10, Y12, Y16 (native monochrome), then YUYV, MJPEG and the
// planar YUV 4:2:0 formats libv4l2 emulates (converted to gray: the luma plane), mmap streaming
// with a ring of buffers, exposure (V4L2_CID_EXPOSURE_ABSOLUTE, 100 us units) and gain
// (V4L2_CID_GAIN, raw) controls, poll(2) with the grab timeout, EAGAIN / EINTR retried, ENODEV
// (unplugged) reported as kDisconnected.
//
// Every system call goes through V4l2System (v4l2_system.h), so tests run this code unchanged
// against mocks/fake_v4l2_device.h.
//
// Limits of V4L2 devices: ROI offsets 0 (the ROI is the capture size, one of the sizes the device
// lists), binning 1, free-run only; other values are rejected naming what the device supports.
#include <memory>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"
#include "camera_drivers/open_options.h"
#include "camera_drivers/v4l2_system.h"

namespace celestim {

std::unique_ptr<Camera> OpenV4l2Camera(const std::string& path,
                                       std::shared_ptr<V4l2System> system,
                                       const CameraOpenOptions& options);

// The capture devices among system->DevicePaths() (those that pass the capability check).
std::vector<CameraInfo> ListV4l2Cameras(V4l2System& system);

// Four-character code as text ("GREY"), for messages.
std::string FourccName(unsigned int fourcc);

}  // namespace celestim
