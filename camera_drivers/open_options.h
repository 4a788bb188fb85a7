// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once
// How a bench camera is opened: the options every backend takes. Cameras are opened by id
// through the device registry (hil/device_registry.h: "aravis:127.0.0.2", "v4l2:/dev/video0"),
// or by a backend's own function (aravis_camera.h, v4l2_camera.h).
#include <memory>

#include "camera_drivers/v4l2_system.h"

namespace celestim {

struct CameraOpenOptions {
  // GigE Vision stream packet size (GevSCPSPacketSize), bytes. Set explicitly because Aravis'
  // automatic negotiation answers 1400 on loopback (MTU 65536). 0: let Aravis negotiate (real
  // networks with jumbo frames off).
  int gige_packet_size_bytes = 9000;
  // Buffers in the stream pool (Aravis) or the mmap ring (V4L2).
  int buffer_count = 8;
  // Frame images the driver reuses once the caller has let go of them (frame_pool.h); 0
  // allocates a new image for every frame.
  int frame_pool_images = 4;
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

}  // namespace celestim
