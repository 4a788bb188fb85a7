// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Line-scan (push-broom) frames: a detector line swept by the camera's motion, every image row
// exposed at its own time from its own pose (LRO NAC: one row each 0.365 ms).

#include <functional>
#include <vector>

#include "render/renderer.h"

namespace celestim {

// Renders row r of the frame with `scene` (whose camera is the detector line: width × 1 px) at
// `rows[r]`, and stacks the rows: radiance and every label map the scene asks for, rows.size()
// high. Stats add up over the rows; the L1 record is the middle row's, with "line_scan" giving
// the row count. Throws InputError when the camera is not one row high or `rows` is empty.
// `on_row`, when given, is called after each row (for progress).
RenderedFrame RenderLineScan(const Renderer& renderer,
                             const SceneDesc& scene,
                             const std::vector<GeometrySample>& rows,
                             const std::function<void(int row)>& on_row = {});

}  // namespace celestim
