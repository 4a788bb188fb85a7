// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Geometry from SPICE kernels: a trajectory file that names kernels and times instead of poses,
// turned into celestim's Geometry (docs/spice.md, "Geometry from kernels"):
//
//   {"kernels": ["dawn.tm"],                       relative to this file
//    "times": ["2015-06-19T16:15:47.438", …]       UTC or "ET …"; or
//    "span": {"start": "…", "stop": "…", "step_s": 10},
//    "observer": "DAWN", "camera_frame": "DAWN_FC2",
//    "bodies": [{"body": "CERES", "frame": "CERES_FIXED"}, …],
//    "abcorr": "LT+S"}
//
// Each time is one sample: the first body at the inertial origin (J2000 axes, metres), the camera
// where the body is seen from it, each body where it appears (the correction applied, its
// orientation at the light-time-corrected epoch), the Sun where the first body sees it.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/scene_description.h"

namespace celestim::spice {

// True for a Geometry JSON that names kernels.
bool IsKernelGeometry(const nlohmann::json& json);

// Reads the kernels and evaluates every time. Throws InputError naming `file`, the field and the
// value (a body or frame the kernels do not know, a time they do not cover).
GeometryDesc GeometryFromKernels(const nlohmann::json& json, const std::string& file);

// For RenderJobFiles::geometry_reader: the kernel geometry of `json`, or nothing when it names
// no kernels.
std::optional<GeometryDesc> KernelGeometryIfAny(const nlohmann::json& json,
                                                const std::string& file);

}  // namespace celestim::spice
