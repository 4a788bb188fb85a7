// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Line-scan (push-broom) frames: a detector line swept by the camera's motion, every image row
// exposed at its own time from its own pose (LRO NAC: one row each 0.365 ms).

#include <functional>
#include <optional>
#include <vector>

#include "render/renderer.h"

namespace celestim {

// One frame camera's view holding what every row of a line-scan frame sees: the middle row's
// pose, and the detector line extended across the rows' ground lines as the middle row's camera
// sees them (each sampled row's rays meet the body's equivalent and extent spheres; those points,
// carried with the body to the middle row's time, bound the rows there), plus a margin of
// 16 px + 5 %. Sub-facet detail built for this view serves every row. nullopt when no row's rays
// meet a body, or the ground lines span over 4× the rows + 256 px (a line that sweeps sideways
// or turns fast).
struct LineScanFrameView {
  SceneDesc scene;  // the line-scan scene with the extended camera
  GeometrySample sample;
};
std::optional<LineScanFrameView> FrameViewOfLineScan(const Renderer& renderer,
                                                     const SceneDesc& scene,
                                                     const std::vector<GeometrySample>& rows);

// Renders row r of the frame with `scene` (whose camera is the detector line: width × 1 px) at
// `rows[r]`, and stacks the rows: radiance and every label map the scene asks for, rows.size()
// high. Stats add up over the rows; the L1 record is the middle row's, with "line_scan" giving
// the row count. Throws InputError when the camera is not one row high or `rows` is empty.
// `on_row`, when given, is called after each row (for progress). Bodies with sub-facet detail
// get one surface for the whole frame (FrameViewOfLineScan, Renderer::HoldDetail), its cost in
// the stats; only where no frame view bounds the rows is it built per row (with a warning).
// An optical PSF is applied to the stacked frame (the focal plane's spread along track falls on
// successive rows); a field-dependent PSF is refused (InputError).
RenderedFrame RenderLineScan(Renderer& renderer,
                             const SceneDesc& scene,
                             const std::vector<GeometrySample>& rows,
                             const std::function<void(int row)>& on_row = {});

}  // namespace celestim
