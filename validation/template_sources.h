// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Where validation templates come from: image files (a folder or a glob pattern), or renders of
// a scene over a parameter sweep (reflectance model × albedo × Sun irradiance, as the CORTO
// paper's Table 2 varied them, × pose jitter), rendered only when the pipeline asks for them.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/render_job.h"
#include "render/renderer.h"
#include "validation/pipeline.h"

namespace celestim {

// The samples' images of a dataset folder (one with a manifest.jsonl: a render, HIL, generated or
// post-processed dataset, core/sample_layout.h) in sample order; else every image file in a
// folder (sorted), or the files a glob pattern names. Throws InputError when nothing matches.
std::vector<TemplateSource> TemplatesFromFiles(const std::string& folder_or_glob);

// Small pose errors a sweep renders besides the nominal pose: the body turned about its centre
// (a random axis, an angle uniform in ±attitude_rad) and the camera moved along the line to the
// body (its distance scaled by a factor uniform in 1 ± range_fraction). NCC absorbs what shifts
// the image; these change what it cannot (the facets' shading, the silhouette, the scale).
struct PoseJitter {
  int count = 0;  // poses besides the nominal one
  double attitude_rad = 0;
  double range_fraction = 0;
  std::uint64_t seed = 1;
  int NumPoses() const { return count + 1; }
  // Throws InputError naming the field.
  void Check() const;
};

// The samples of pose `index` (0: `nominal` unchanged; 1 … count: jittered, deterministic for
// the seed). Every sample (the rows of a line-scan frame) moves alike; body 0 is the one turned.
std::vector<GeometrySample> JitteredSamples(const std::vector<GeometrySample>& nominal,
                                            const PoseJitter& jitter,
                                            int index);
// The rotation and range factor of pose `index` (identity and 1 for index 0).
struct PoseOffset {
  Eigen::AngleAxisd rotation{0.0, Eigen::Vector3d::UnitZ()};
  double range_factor = 1;
};
PoseOffset JitterOffset(const PoseJitter& jitter, int index);

// Radiance is proportional to the albedo of `model` in `scene`: the model scales by "albedo"
// (not hapke's w or rolo) and nothing adds light that does not (no inter-reflections, no stars).
bool IsLinearInAlbedo(const ReflectanceDesc& model, const SceneDesc& scene);
// `model` with its albedo parameter set ("w" for hapke, nothing for rolo).
ReflectanceDesc WithAlbedo(ReflectanceDesc model, double albedo);

// The radiance of `samples` (one frame; the rows of a line-scan frame) at `irradiance_W_m2`,
// without labels.
cv::Mat RenderRadiance(Renderer& renderer,
                       const SceneDesc& scene,
                       const std::vector<GeometrySample>& samples,
                       double irradiance_W_m2);

// The renders behind a template sweep of one body: one per (model, pose), and per albedo as
// well where radiance is not proportional to it; every other template is one of them scaled.
// Renders happen on first use (thread-safe: concurrent users of one render wait for it) and
// are kept.
class SweepRenders {
 public:
  // `num_threads` of each render (1 where the caller runs templates in parallel; 0: all).
  SweepRenders(const RenderJob& job,
               std::vector<ReflectanceDesc> models,
               const PoseJitter& jitter,
               int num_threads);
  ~SweepRenders();
  SweepRenders(const SweepRenders&) = default;  // the copy shares the renders
  SweepRenders& operator=(const SweepRenders&) = default;
  // Radiance / the scene's full scale of model `model` (index) at `albedo` and pose `pose`,
  // lit with `irradiance_W_m2`; not clipped.
  cv::Mat Unit(std::size_t model, double albedo, int pose, double irradiance_W_m2) const;
  // The render Unit scales, and its largest value (renders it on first use).
  const cv::Mat& Base(std::size_t model, double albedo, int pose) const;
  double BasePeak(std::size_t model, double albedo, int pose) const;
  // Unit = Base × Factor.
  double Factor(std::size_t model, double albedo, double irradiance_W_m2) const;
  // The templates of one render, for the validation pipeline: they share a key, and a template
  // of factor Factor(...) is unclipped where BasePeak × Factor ≤ 1. `finish` is what the caller
  // applies to Clip01(Unit) to make the template (binning, windowing; linear), applied to the
  // base alike.
  LinearFamily Family(std::size_t model,
                      double albedo,
                      int pose,
                      double irradiance_W_m2,
                      std::function<cv::Mat(const cv::Mat&)> finish = {}) const;
  // Distinct renders the sweep needs for these albedos (all of them made by RenderAll).
  std::size_t NumRenders(const std::vector<double>& albedos) const;
  void RenderAll(const std::vector<double>& albedos, bool progress) const;
  std::size_t NumModels() const;

 private:
  struct State;
  std::shared_ptr<State> state_;  // shared with the families' loaders
};

// A sweep file:
//   {"models": [{"model": "lambert"}, {"model": "hapke", "b": -0.3, ...}],
//    "albedo": [0.05, 0.1], "irradiance_W_m2": [1000, 1361],
//    "pose_jitter": {"count": 4, "attitude_deg": 0.5, "range_fraction": 0.01, "seed": 1}}
// "albedo" sets each model's albedo parameter ("w" for hapke, every "albedo" otherwise); rolo
// takes no albedo and ignores it. "pose_jitter" is optional (PoseJitter; degrees in the file).
// Templates are images like the renderer's PNG (radiance / full scale, clipped to [0, 1]) of
// the job's first geometry sample (all rows of a line-scan frame), ids
// "<model>_albedo<a>_E<E>" with "_pose<k>" appended when there is jitter.
struct TemplateSweep {
  std::vector<ReflectanceDesc> models;
  std::vector<double> albedos;
  std::vector<double> irradiances_W_m2;
  PoseJitter pose_jitter;
};
TemplateSweep ReadTemplateSweep(const std::string& path);
// Renders on demand through SweepRenders (one render per model and pose where radiance is
// linear in albedo), one thread per render: the pipeline runs templates in parallel.
std::vector<TemplateSource> TemplatesFromSweep(const RenderJob& job, const TemplateSweep& sweep);

}  // namespace celestim
