// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// How real the reproduced TAGCAMS frames of Bennu look, at the frame's resolution and binned by
// 2, 4 and 8, with and without each realism option celestim has: flat facets, interpolated
// normals, the default choice by facet size, and that choice with a Gaussian optics PSF.
// Per row: SSIM in skimage's and MATLAB's conventions, the NCC peak and offset, and the
// statistics that do not depend on where each boulder is (validation/realism.h): power-spectrum
// slope of real and synthetic crops, gradient-magnitude distance, shadow fractions and the
// brightness distance; then the time of the whole reproduction (500 templates).
//
//   celestim_realism_bench [SHARED_DIR [OUTPUT_DIR]]
//
// With OUTPUT_DIR, every run's reproduction (mosaic.png: real | synthetic | difference,
// summary.json, report/) is written to OUTPUT_DIR/<frame>_bin<N>_<variant>/.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mission/reproduce.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace celestim {
namespace {

struct Variant {
  const char* name;
  bool auto_normals, smooth_normals;
  double psf_sigma_px;
};

ReproduceOptions OptionsFor(const std::string& data, int bin, const Variant& variant) {
  ReproduceOptions options;
  options.import.shape_file = data + "/bennu/bennu-osiris2019.ply";
  options.import.auto_smooth_normals = variant.auto_normals;
  options.import.smooth_normals = variant.smooth_normals;
  options.bin_factor = bin;
  options.margin_fraction = 0.25;  // a search wide enough for the NFT frame's offset
  options.progress = false;
  if (variant.psf_sigma_px > 0) {
    PsfDesc psf;
    psf.kind = PsfDesc::Kind::kGaussian;
    psf.gaussians.emplace_back(1.0, variant.psf_sigma_px);
    options.optics.psf.emplace_back(0.0, psf);
  }
  return options;
}

void RealismTable(const std::string& data, const std::string& output_dir) {
  const Variant variants[] = {{"flat facets", false, false, 0.0},
                              {"smooth normals", false, true, 0.0},
                              {"auto normals (default)", true, false, 0.0},
                              {"auto + PSF 1 px", true, false, 1.0}};
  std::printf(
      "| frame | bin | variant | SSIM | SSIM (MATLAB) | NCC peak | NCC offset px | PSD slope "
      "real | PSD slope synthetic | slope error | gradient distance | shadow real | shadow "
      "synthetic | brightness distance | seconds |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* frame : {"20200303T213031S138_ncm", "20201020T214241S004_nft"}) {
    for (const int bin : {1, 2, 4, 8}) {
      for (const Variant& variant : variants) {
        std::string dir;
        if (!output_dir.empty()) {
          std::string tag = variant.name;
          for (char& c : tag)
            if (c == ' ' || c == '+' || c == '(' || c == ')') c = '_';
          dir = output_dir + "/" + frame + "_bin" + std::to_string(bin) + "_" + tag;
        }
        const auto start = std::chrono::steady_clock::now();
        const ReproduceResult r = Reproduce(data + "/bennu/tagcams/" + frame + "_L0-reduced.cub",
                                            OptionsFor(data, bin, variant),
                                            dir);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const RealismComparison& q = r.realism;
        std::printf(
            "| %s | %d | %s | %.3f | %.3f | %.3f | (%+.1f, %+.1f)%s | %.2f | %.2f | %.0f %% | %.3f "
            "| %.3f | %.3f | %.4f | %.1f |\n",
            frame,
            bin,
            variant.name,
            q.ssim,
            q.ssim_matlab,
            r.best.ncc_peak,
            r.best.offset_x_px,
            r.best.offset_y_px,
            r.best.offset_at_search_limit ? " at the limit" : "",
            q.psd_slope_real,
            q.psd_slope_synthetic,
            100.0 * q.psd_slope_relative_error,
            q.gradient_distance,
            q.shadow_fraction_real,
            q.shadow_fraction_synthetic,
            q.brightness_distance,
            seconds);
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) {
  const std::string shared = argc > 1 ? argv[1] : CELESTIM_SHARED_DIR;
  const std::string output_dir = argc > 2 ? argv[2] : "";
  const std::string data = shared + "/data";
  if (!std::filesystem::exists(data + "/bennu/tagcams")) {
    std::fprintf(stderr, "%s: no TAGCAMS frames (give the shared data directory)\n", data.c_str());
    return 2;
  }
  celestim::RealismTable(data, output_dir);
  return 0;
}
