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

}  // namespace celestim
