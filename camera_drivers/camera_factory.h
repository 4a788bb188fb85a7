// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// Opening a bench camera by id, and listing the cameras present.
//
// Ids (CameraInfo::id):
//   "aravis:127.0.0.2"        GigE Vision camera by IPv4 address. Loopback addresses (127/8) are
//                             opened directly, without any discovery packet; other addresses may
//                             fall back to Aravis discovery, which broadcasts on every interface.
//   "aravis:<device id>"      any Aravis device id (e.g. "Aravis-Fake-GV01", a U3V serial):
//                             resolved by Aravis discovery (broadcasts; for a bench, not for CI).
//   "v4l2:/dev/video0"        a V4L2 capture device.
#include <memory>
#include <string>
#include <vector>

#include "camera_drivers/camera.h"
#include "camera_drivers/v4l2_system.h"

namespace celestim {

struct CameraOpenOptions {
  // GigE Vision stream packet size (GevSCPSPacketSize), bytes. Set explicitly because Aravis'
  // automatic negotiation answers 1400 on loopback (MTU 65536). 0: let Aravis negotiate (real
  // networks with jumbo frames off).
  int gige_packet_size_bytes = 9000;
  // Buffers in the stream pool (Aravis) or the mmap ring (V4L2).
  int buffer_count = 8;
  // Receive socket buffer of the GigE Vision stream, bytes (capped by net.core.rmem_max);
  // 0 leaves Aravis' default. Bursts of a whole frame land in it while the receive thread waits
  // for a core.
  int gige_socket_buffer_bytes = 4 << 20;
  // When no frame arrived for this long, Grab asks the camera (one GVCP read of a bootstrap
  // register) whether it is still there, so that a vanished camera is reported as kDisconnected
  // within the grab timeout rather than after Aravis' heartbeat gives up (about 6 s).
  double liveness_check_after_s = 0.2;
  double liveness_check_timeout_s = 0.25;
  // The system calls of the V4L2 backend; null: the real ones through libv4l2.
  std::shared_ptr<V4l2System> v4l2_system;
};

// Opens the camera `id` (see above). Throws InputError naming the id when it is malformed or no
// camera answers there, CameraError when the camera answers but cannot be set up.
std::unique_ptr<Camera> OpenCamera(const std::string& id, const CameraOpenOptions& options = {});

struct ListCamerasOptions {
  // Aravis discovery broadcasts GigE Vision discovery packets on every interface and scans USB:
  // allowed on a bench, never in tests (they run it inside a private network namespace).
  bool aravis = true;
  bool v4l2 = true;
  std::shared_ptr<V4l2System> v4l2_system;  // null: the real one
};

// Cameras present, with the ids OpenCamera takes.
std::vector<CameraInfo> ListCameras(const ListCamerasOptions& options = {});

}  // namespace celestim
