// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// How real the reproduced TAGCAMS frames of Bennu look, at the frame's resolution and binned by
// 2, 4 and 8, with each realism option celestim has (mission/reproduce.h RealismReport): flat
// facets, interpolated normals, the default choice by facet size, and that choice with a
// Gaussian optics PSF. Per row: SSIM in skimage's and MATLAB's conventions, the NCC peak and
// offset, and the statistics that do not depend on where each boulder is (validation/realism.h):
// power-spectrum slope of real and synthetic crops, gradient-magnitude distance, shadow
// fractions and the brightness distance; then the time of the whole reproduction (500
// templates).
//
//   celestim_realism_bench [SHARED_DIR [OUTPUT_DIR]]
//
// With OUTPUT_DIR, every run's reproduction (mosaic.png: real | synthetic | difference,
// summary.json, report/) is written to OUTPUT_DIR/<frame>/bin<N>_<variant>/, and the frame's
// table to OUTPUT_DIR/<frame>/realism.md.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mission/reproduce.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

int main(int argc, char** argv) {
  using namespace celestim;
  const std::string shared = argc > 1 ? argv[1] : CELESTIM_SHARED_DIR;
  const std::string output_dir = argc > 2 ? argv[2] : "";
  const std::string data = shared + "/data";
  if (!std::filesystem::exists(data + "/bennu/tagcams")) {
    std::fprintf(stderr, "%s: no TAGCAMS frames (give the shared data directory)\n", data.c_str());
    return 2;
  }
  ReproduceOptions options;
  options.import.shape_file = data + "/bennu/bennu-osiris2019.ply";
  options.margin_fraction = 0.25;  // a search wide enough for the NFT frame's offset
  options.progress = false;
  // Detail resembling Bennu's rough, boulder-strewn surface below the model's ~3 m facets: not
  // fitted to the frames, a fixed set of plausible values.
  SurfaceDetailDesc bennu;
  bennu.seed = 1;
  bennu.relief.rms_height_m = 0.25;
  bennu.relief.wavelength_m = 2.0;
  bennu.relief.hurst = 0.8;
  bennu.craters.density_per_m2 = 0.002;
  bennu.craters.slope = 2.0;
  bennu.craters.depth_to_diameter = 0.12;
  bennu.boulders.density_per_m2 = 0.05;
  bennu.boulders.slope = 2.7;
  bennu.boulders.min_diameter_m = 0.1;
  bennu.boulders.height_to_diameter = 0.45;
  std::vector<RealismVariant> variants = DefaultRealismVariants();
  variants.push_back({"auto + detail", true, false, 0.0, bennu});
  variants.push_back({"auto + detail + PSF 1 px", true, false, 1.0, bennu});
  std::printf("%s", RealismRow::MarkdownHeader().c_str());
  for (const char* frame : {"20200303T213031S138_ncm", "20201020T214241S004_nft"}) {
    const std::vector<RealismRow> rows =
        RealismReport(data + "/bennu/tagcams/" + frame + "_L0-reduced.cub",
                      options,
                      {1, 2, 4, 8},
                      variants,
                      output_dir.empty() ? "" : output_dir + "/" + frame);
    for (const RealismRow& row : rows) std::printf("%s", row.Markdown().c_str());
    std::fflush(stdout);
  }
  return 0;
}
