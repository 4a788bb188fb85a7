// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Time to import + reproduce + validate one real image with a 500-template sweep
// (5 reflectance models × 10 albedos × 10 Sun intensities, top-M 10 × the 192 noise
// combinations of Table 1), for both TAGCAMS frames of Bennu, at the frame's resolution and
// binned 4× and 8×. Then the error and time of the sweep's shortcut (one render per model,
// scaled) against rendering every template.
//
//   celestim_mission_bench [SHARED_DIR]
//
// SHARED_DIR defaults to the reference data directory the build was configured with.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mission/reproduce.h"
#include "render/renderer.h"
#include "validation/template_sources.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim {
namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void ReproduceTable(const std::string& data) {
  std::printf(
      "| frame | bin | margin | templates | renders | import s | renders s | validation s | "
      "total s | best model | SSIM | NCC peak | NCC offset px | search limit px |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  // The default margin (0.1) and a wider search (0.25): an offset that moves with the margin was
  // the search's limit, not a measurement.
  for (const char* frame : {"20200303T213031S138_ncm", "20201020T214241S004_nft"}) {
    for (const auto& [bin, margin] : {std::pair{1, 0.1},
                                      std::pair{4, 0.1},
                                      std::pair{8, 0.1},
                                      std::pair{1, 0.25},
                                      std::pair{4, 0.25},
                                      std::pair{8, 0.25}}) {
      ReproduceOptions options;
      options.margin_fraction = margin;
      options.import.shape_file = data + "/bennu/bennu-osiris2019.ply";
      options.bin_factor = bin;
      options.progress = false;
      const auto start = std::chrono::steady_clock::now();
      const ReproduceResult r =
          Reproduce(data + "/bennu/tagcams/" + frame + "_L0-reduced.cub", options, "");
      const double total = Seconds(start);
      std::printf(
          "| %s | %d | %.2f | %zu | %zu | %.2f | %.2f | %.2f | %.2f | %s | %.3f | %.3f | "
          "(%+.2f, %+.2f) | ±%.0f, ±%.0f%s |\n",
          frame,
          bin,
          margin,
          r.num_templates,
          r.num_renders,
          r.import_seconds,
          r.render_seconds,
          r.validate_seconds,
          total,
          r.best.model.c_str(),
          r.best.ssim,
          r.best.ncc_peak,
          r.best.offset_x_px,
          r.best.offset_y_px,
          r.best.search_limit_x_px,
          r.best.search_limit_y_px,
          r.best.offset_at_search_limit ? " (match on the limit)" : "");
      std::fflush(stdout);
    }
  }
}

// The sweep's scaled templates against renders of each template (TemplatesFromSweep).
void ShortcutTable(const std::string& data) {
  const MissionImage image =
      ReadMissionImage(data + "/bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  ImportOptions import;
  import.shape_file = data + "/bennu/bennu-osiris2019.ply";
  const ImportedScene scene = ImportScene(image, import);
  const cv::Mat real = CameraViewImage(image, UnitImage(image));
  ReproduceOptions options;
  options.models = {{"lambert", {{"albedo", 0.05}}}, {"minnaert", {{"albedo", 0.05}}}};
  options.albedos = {0.02, 0.05, 0.1};
  options.num_intensities = 2;
  options.margin_fraction = 0;
  options.progress = false;
  auto start = std::chrono::steady_clock::now();
  const SweepTemplates scaled = RenderSweep(scene.job, real, options);
  std::vector<cv::Mat> scaled_images;
  for (const TemplateSource& t : scaled.sources) scaled_images.push_back(t.load());
  const double scaled_s = Seconds(start);

  TemplateSweep direct;
  direct.models = options.models;
  direct.albedos = options.albedos;
  direct.irradiances_W_m2 = {scaled.intensities_W_m2[0], scaled.intensities_W_m2[1]};
  start = std::chrono::steady_clock::now();
  const std::vector<TemplateSource> rendered = TemplatesFromSweep(scene.job, direct);
  double max_error = 0;
  for (std::size_t i = 0; i < rendered.size(); ++i) {
    cv::Mat a = rendered[i].load(), b;
    scaled_images[i].convertTo(b, CV_32F);
    max_error = std::max(max_error, cv::norm(a, b, cv::NORM_INF));
  }
  const double direct_s = Seconds(start);
  std::printf("\n| sweep of %zu templates | renders | time s | max |difference| (unit scale) |\n",
              rendered.size());
  std::printf("|---|---|---|---|\n");
  std::printf("| one render per model, scaled | %zu | %.2f | %.2g |\n",
              scaled.renders,
              scaled_s,
              max_error);
  std::printf(
      "| one render per template | %zu | %.2f | 0 (reference) |\n", rendered.size(), direct_s);
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  const std::string shared = argc > 1 ? argv[1] : CELESTIM_SHARED_DIR;
  const std::string data = shared + "/data";
  if (!std::filesystem::exists(data + "/bennu/tagcams")) {
    std::fprintf(stderr, "%s: no TAGCAMS frames (give the shared data directory)\n", data.c_str());
    return 2;
  }
  celestim::ReproduceTable(data);
  celestim::ShortcutTable(data);
  return 0;
}
