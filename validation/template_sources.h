// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Where validation templates come from: image files (a folder or a glob pattern), or renders of
// a scene over a parameter sweep (reflectance model × albedo × Sun irradiance, as the CORTO
// paper's Table 2 varied them), each rendered only when the pipeline asks for it.

#include <string>
#include <vector>

#include "core/render_job.h"
#include "validation/pipeline.h"

namespace celestim {

// The samples' images of a dataset folder (one with a manifest.jsonl: a render, HIL, generated or
// post-processed dataset, core/sample_layout.h) in sample order; else every image file in a
// folder (sorted), or the files a glob pattern names. Throws InputError when nothing matches.
std::vector<TemplateSource> TemplatesFromFiles(const std::string& folder_or_glob);

// A sweep file:
//   {"models": [{"model": "lambert"}, {"model": "hapke", "b": -0.3, ...}],
//    "albedo": [0.05, 0.1], "irradiance_W_m2": [1000, 1361]}
// "albedo" sets each model's albedo parameter ("w" for hapke, every "albedo" otherwise); rolo
// takes no albedo and ignores it. Templates are images like the renderer's PNG
// (radiance / full scale, clipped to [0, 1]) of the job's first geometry sample.
struct TemplateSweep {
  std::vector<ReflectanceDesc> models;
  std::vector<double> albedos;
  std::vector<double> irradiances_W_m2;
};
TemplateSweep ReadTemplateSweep(const std::string& path);
std::vector<TemplateSource> TemplatesFromSweep(const RenderJob& job, const TemplateSweep& sweep);

}  // namespace celestim
