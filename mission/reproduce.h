// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Reproduces a flown-mission image: imports its geometry (mission/observation.h), renders the
// target over a template sweep (reflectance model × albedo × Sun intensity) and runs the
// validation pipeline (validation/pipeline.h: NCC alignment, NRMSE, noise grid, SSIM) against
// the real frame.
//
// The sweep renders each reflectance model once: with no inter-reflections, radiance is
// proportional to albedo × irradiance for every model whose only scale is "albedo", so each
// template is that render scaled (then clipped as the PNG would be). Models without an albedo
// factor (hapke's w, rolo) are rendered per albedo.
//
// Sun intensities: the camera's DN-to-radiance calibration is not in the files, so the
// intensities are spread geometrically around the irradiance at which the first model with the
// middle albedo matches the real frame's mean over the lit surface. They are thus "Sun
// intensities" in the paper's sense (the brightness knob of the sweep), in W/m².
//
// Alignment: a frame filled by the surface leaves nothing for NCC to slide over, so templates
// are cut to their central part (margin_fraction of each side removed) before matching; the
// offset of the match from the template's own position is the pose error in pixels. The window
// can slide by at most the margin on each side: a best match on that limit means NCC found no
// peak inside the search range, so the offset is a bound, not a measurement
// (PaperRow::offset_at_search_limit), and it must not be read as a pose error.

#include <string>
#include <vector>

#include "mission/kernel_observation.h"
#include "mission/observation.h"
#include "validation/pipeline.h"
#include "validation/realism.h"
#include "validation/template_sources.h"

namespace celestim {

struct ReproduceOptions {
  ImportOptions import;
  GeometrySources geometry;  // keyword maps and kernels besides the file's own geometry
  std::vector<ReflectanceDesc> models = DefaultSweepModels();
  std::vector<double> albedos = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.08, 0.10, 0.12, 0.15};
  int num_intensities = 10;
  double intensity_span = 4.0;  // largest / smallest Sun intensity of the sweep
  // Poses besides the imported one (none by default): each is rendered once per model.
  PoseJitter pose_jitter;
  double margin_fraction = 0.1;
  // Compare at 1/bin_factor of the frame's resolution (area averaging of the real frame and of
  // every template): 1 is the paper's comparison; larger factors compare only what a coarse
  // shape model can hold. Offsets are reported in frame pixels either way.
  int bin_factor = 1;
  ValidationOptions validation;
  // The optics' PSF of every template (none by default: the noise grid's blur stands in for it,
  // as in the paper); in the frame's pixels.
  OpticsDesc optics;
  int num_threads = 0;
  bool progress = true;

  static std::vector<ReflectanceDesc> DefaultSweepModels();
};

// One row in the layout of the paper's Tables 3–4.
struct PaperRow {
  std::string body, image, model;
  double albedo = 0, sun_intensity_W_m2 = 0;
  int pose = 0;  // 0: the imported pose; k: ReproduceOptions::pose_jitter's k-th
  NoiseCombination noise;
  double ssim = 0, nrmse = 0;
  double ncc_peak = 0;
  double offset_x_px = 0, offset_y_px = 0;  // real − synthetic position of the match, frame px
  // Largest offset the search can report on each axis (the margin), frame px.
  double search_limit_x_px = 0, search_limit_y_px = 0;
  // The best match sits on the edge of the search range on some axis: no NCC peak was found
  // inside it, so the offset is not a pose error (the frames did not align).
  bool offset_at_search_limit = false;
  int bin_factor = 1;
  std::string Markdown() const;  // "| body | image | model | ... |"
  static std::string MarkdownHeader();
};

struct ReproduceResult {
  ImportedScene scene;
  ValidationReport report;
  PaperRow best;
  // Statistics of the best candidate's compared crops that do not depend on where each boulder
  // is (validation/realism.h).
  RealismComparison realism;
  std::size_t num_templates = 0;
  std::size_t num_renders = 0;
  double import_seconds = 0, render_seconds = 0, validate_seconds = 0;
};

// The sweep's templates for an imported scene (full frames on [0, 1]); `renders` receives the
// number of distinct renders made. `reference_unit` is the real frame used to place the Sun
// intensities.
struct SweepTemplates {
  std::vector<TemplateSource> sources;  // id "<model>_albedo<a>_E<E>" (+ "_pose<k>" with jitter)
  std::vector<std::string> models;
  std::vector<double> albedos, intensities_W_m2;  // per source
  std::vector<int> poses;                         // per source (0: the imported pose)
  std::size_t renders = 0;
};
SweepTemplates RenderSweep(const RenderJob& job,
                           const cv::Mat& reference_unit,
                           const ReproduceOptions& options);

// Everything: import, sweep, validation; writes (when output_dir is not empty)
//   DIR/import/{scene,geometry,body,import}.json   the imported scene
//   DIR/real.png, DIR/synthetic.png                 the real frame and the best template (16-bit)
//   DIR/mosaic.png                                  real | best synthetic (aligned) | |difference|
//   DIR/report/...                                  WriteValidationReport (best.md, CSVs, ...)
//   DIR/row.md, DIR/summary.json                    the paper-style row, derived geometry, times
ReproduceResult Reproduce(const std::string& image_path,
                          const ReproduceOptions& options,
                          const std::string& output_dir);

// ---- realism report ------------------------------------------------------------------------

// One way of rendering the templates: the shape model's shading normals and the optics PSF.
struct RealismVariant {
  std::string name;
  bool auto_normals = true;                 // ShapeDesc::auto_smooth_normals
  bool smooth_normals = false;              // when not auto
  double psf_sigma_px = 0;                  // Gaussian optics PSF, frame px; 0: none
  std::optional<SurfaceDetailDesc> detail;  // sub-facet detail on the shape model; none
};

// flat facets, interpolated normals, the default (auto), and auto with a 1-px Gaussian PSF.
std::vector<RealismVariant> DefaultRealismVariants();

struct RealismRow {
  std::string image;  // file name
  int bin_factor = 1;
  RealismVariant variant;
  PaperRow best;
  RealismComparison realism;
  double seconds = 0;
  std::string Markdown() const;
  static std::string MarkdownHeader();
};

// Reproduces `image_path` once per bin factor and variant (`base` gives the shape, margin, sweep
// and threads) and returns the rows; with an output folder, writes each reproduction to
// DIR/bin<N>_<variant>/ and the table to DIR/realism.md (atomically, when every row is done).
std::vector<RealismRow> RealismReport(const std::string& image_path,
                                      const ReproduceOptions& base,
                                      const std::vector<int>& bin_factors,
                                      const std::vector<RealismVariant>& variants,
                                      const std::string& output_dir);

}  // namespace celestim
