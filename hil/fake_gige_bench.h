// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The bench with a real display and a simulated camera on the real camera protocol
// (`camera.type: "fake-gige"` in bench.json): every frame the display shows is read back
// (DisplayOptions::capture) and mirrored into a MockDisplay; a fake GigE Vision camera
// (mocks/fake_gige_camera.h), in this process on its own loopback address, answers each
// trigger with the synthetic optics' view of the mirror (a MockCamera looking at it); the run
// grabs it through the Aravis backend (OpenAravisCamera(ADDRESS)), packets and all.
//
//   Display::Show ─► LastFrame() codes ─► mirror MockDisplay ◄─ MockCamera (fill thread)
//                                                                 │ GVSP over loopback
//   Camera (Aravis) ◄─────────────────────────────────────────────┘
//
// The mirror is guarded by a mutex: Show() runs on the bench thread, the fake fills on its own.
// The GigE Vision gain register is not modelled (the optics JSON's sensor gain applies).

#include <functional>
#include <memory>
#include <string>

#include "camera_drivers/camera.h"
#include "display/display.h"
#include "mocks/synthetic_optics.h"

namespace celestim {

struct FakeGigeBench {
  std::unique_ptr<Display> display;  // `display`, mirroring each shown frame
  std::unique_ptr<Camera> camera;    // the Aravis camera; owns the fake and the mirror
  // Turns the simulated camera's mount (what a calibration's views need); valid while `camera`
  // lives.
  std::function<void(const MountAttitude&)> set_mount;
};

// `display` must capture what it shows (LastFrame() non-empty after Show, whole screen). The
// mirror has the optics' screen (pitch, emission) at the display's size and depth. `address`
// (127.x.y.z) must be an address of this host: 127.0.0.1, or an address added to the loopback
// interface of a private network namespace. Throws InputError when the fake cannot listen or
// the camera cannot be opened.
FakeGigeBench MakeFakeGigeBench(std::unique_ptr<Display> display,
                                const SyntheticOpticsOptions& optics,
                                const std::string& address);

}  // namespace celestim
