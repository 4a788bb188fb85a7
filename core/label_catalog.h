// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The label maps celestim can write, one row each (docs/config.md, "Labels"). Config validation
// (outputs.labels), the renderer (which maps to make and of what type), the job runner (file
// names and formats), post-processing (how a map is resampled) and the docs derive from this
// table. Adding a label map is a row here plus its writer in render/label_writers.cpp.

#include <optional>
#include <string>
#include <vector>

namespace celestim {

// How post-processing resamples a float map (integer maps are always resampled nearest).
enum class LabelValueKind {
  kScalar,      // interpolated over body pixels
  kAngle,       // an angle on (−π, π]: circular mean
  kUnitVector,  // a 3-vector of unit length: renormalised
};

// One output map of a label (most labels have one; longitude_latitude has two).
struct LabelMapSpec {
  std::string key;  // RenderedFrame::labels key (per-body labels add "/<body name>")
  int cv_type = 0;  // CV_8UC1, CV_16UC1, CV_32FC1 or CV_32FC3
  LabelValueKind value_kind = LabelValueKind::kScalar;
  bool IsInteger() const;  // integer maps are written as PNG, float maps as float32 TIFF
};

struct LabelSpec {
  std::string name;  // as in outputs.labels and --labels
  std::vector<LabelMapSpec> maps;
  bool per_body = false;        // one map per body, key "<name>/<body name>"
  bool needs_geometry = false;  // reads the surface point, normals or angles at the pixel
  bool needs_lit = false;       // needs the pixel's shadow test towards the Sun
  std::string description;      // one line (Markdown), for the docs and `celestim labels`
};

// Every label map, in the order the docs list them ("l1", the per-image JSON, is not a map).
const std::vector<LabelSpec>& LabelCatalog();
// The row of `name`, or null.
const LabelSpec* FindLabel(const std::string& name);
// The map spec of an output key ("depth_range", "mask_lit/<body>", "longitude"), or null.
const LabelMapSpec* FindLabelMap(const std::string& key);
// Output keys of the labels asked for, given the bodies' names (per-body labels once per body).
std::vector<std::string> LabelOutputKeys(const std::vector<std::string>& labels,
                                         const std::vector<std::string>& body_names);
// The docs' label table (docs/config.md, "Labels"), written from the catalogue: `celestim labels
// --markdown` prints it and a test checks that the docs hold it.
std::string LabelCatalogMarkdown();

}  // namespace celestim
