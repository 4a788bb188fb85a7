// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The embedded demo: a generated 1 km asteroid (200 000 faces, seed 42, 300 craters, 1500
// boulders; core/model_generator.h) 3 km from a 1024×1024
// camera with a 28° field of view, lit by the Sun from the upper left at a 57° phase angle.
// Needs no files.

#include "core/render_job.h"

namespace celestim {

RenderJob MakeDemoJob();

// The star-tracker demo (`celestim demo --stars`): a 20° field at 1024², stars to V 7 from the
// Stellarium catalogue (Debian stellarium-data) around Orion's belt at epoch 2027.0, and the demo
// asteroid 100 km away in the field; a sensor with a flat 400-700 nm band (in-band radiometry,
// core/spectral.h) and the L1 record listing the stars.
RenderJob MakeStarTrackerDemoJob();

}  // namespace celestim
