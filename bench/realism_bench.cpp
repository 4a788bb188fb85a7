// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// How real the reproduced frames of the shared data look (TAGCAMS NavCam and NFT of Bennu, the
// MapCam crop of Bennu with the OCAMS kernels, the LRO NAC crop of the Moon as a push-broom frame
// from its clock kernel), at the frame's resolution and binned by 2, 4 and 8, with each realism
// option celestim has (mission/reproduce.h RealismReport): flat
// facets, interpolated normals, the default choice by facet size, and that choice with a
// Gaussian optics PSF. Per row: SSIM in skimage's and MATLAB's conventions, the NCC peak and
// offset, and the statistics that do not depend on where each boulder is (validation/realism.h):
// power-spectrum slope of real and synthetic crops, gradient-magnitude distance, shadow
// fractions and the brightness distance; then the time of the whole reproduction (500
// templates).
//
//   celestim_realism_bench [SHARED_DIR [OUTPUT_DIR [FRAME ...]]]
//
// FRAME names limit the run to those frames: 20200303T213031S138_ncm, 20201020T214241S004_nft,
// mapcam_crop, lro_nac_crop.
// With OUTPUT_DIR, every run's reproduction (mosaic.png: real | synthetic | difference,
// summary.json, report/) is written to OUTPUT_DIR/<frame>/bin<N>_<variant>/, and the frame's
// table to OUTPUT_DIR/<frame>/realism.md.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh_io.h"
#include "core/procedural_body.h"
#include "mission/reproduce.h"

#ifndef CELESTIM_SHARED_DIR
#define CELESTIM_SHARED_DIR ""
#endif

namespace {

using namespace celestim;

// Detail resembling Bennu's rough, boulder-strewn surface below the model's ~3 m facets: not
// fitted to the frames, a fixed set of plausible values.
SurfaceDetailDesc BennuDetail() {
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
  return bennu;
}

// Lunar mare regolith at LRO NAC's 0.5 m pixels: craters near saturation (N(>D) = 0.08 D⁻²
// per m², Gault's equilibrium), rough relief with much short-wavelength power (Hurst 0.4) up to
// 64 m (longer relief is the sphere's), few rocks; vertices every 0.6 px so that the relief
// reaches the pixel scale. Chosen from the literature's values, checked on this one crop.
SurfaceDetailDesc MoonDetail() {
  SurfaceDetailDesc moon;
  moon.seed = 1;
  moon.spacing_px = 0.6;
  moon.relief.rms_height_m = 0.1;
  moon.relief.wavelength_m = 2.0;
  moon.relief.hurst = 0.4;
  moon.relief.max_wavelength_m = 64.0;
  moon.craters.density_per_m2 = 0.08;
  moon.craters.slope = 2.0;
  moon.craters.min_diameter_m = 1.0;
  moon.craters.max_diameter_m = 100.0;
  moon.craters.depth_to_diameter = 0.15;
  moon.boulders.density_per_m2 = 0.01;
  moon.boulders.slope = 3.0;
  moon.boulders.min_diameter_m = 0.5;
  moon.boulders.max_diameter_m = 4.0;
  moon.boulders.height_to_diameter = 0.5;
  return moon;
}

std::vector<RealismVariant> VariantsWith(const SurfaceDetailDesc& detail) {
  std::vector<RealismVariant> variants = DefaultRealismVariants();
  variants.push_back({"auto + detail", true, false, 0.0, detail});
  variants.push_back({"auto + detail + PSF 1 px", true, false, 1.0, detail});
  return variants;
}

// The same detail with vertices every 0.6 px instead of 2 (the Moon's spacing), so that the
// relief reaches the pixel scale: what finer amplification buys and costs on Bennu's frames.
std::vector<RealismVariant> VariantsWithFine(const SurfaceDetailDesc& detail) {
  std::vector<RealismVariant> variants = VariantsWith(detail);
  SurfaceDetailDesc fine = detail;
  fine.spacing_px = 0.6;
  variants.push_back({"auto + detail 0.6 px", true, false, 0.0, fine});
  return variants;
}

struct Frame {
  std::string name;  // the output folder
  std::string path;
  ReproduceOptions options;
  std::vector<RealismVariant> variants;
  std::vector<int> bins = {1, 2, 4, 8};
};

}  // namespace

int main(int argc, char** argv) {
  const std::string shared = argc > 1 ? argv[1] : CELESTIM_SHARED_DIR;
  const std::string output_dir = argc > 2 ? argv[2] : "";
  const std::vector<std::string> only(argv + std::min(argc, 3), argv + argc);
  const std::string data = shared + "/data";
  if (!std::filesystem::exists(data + "/bennu/tagcams")) {
    std::fprintf(stderr, "%s: no TAGCAMS frames (give the shared data directory)\n", data.c_str());
    return 2;
  }
  ReproduceOptions base;
  base.margin_fraction = 0.25;  // a search wide enough for the NFT frame's offset
  base.progress = false;
  std::vector<Frame> frames;
  for (const char* tagcams : {"20200303T213031S138_ncm", "20201020T214241S004_nft"}) {
    Frame frame{tagcams, data + "/bennu/tagcams/" + tagcams + "_L0-reduced.cub", base, {}};
    frame.options.import.shape_file = data + "/bennu/bennu-osiris2019.ply";
    frame.variants = VariantsWithFine(BennuDetail());
    frames.push_back(frame);
  }
  // The MapCam crop: its pointing table ends at the spacecraft's frame, the OCAMS frames kernel
  // and the MapCam alignment CK (held constant: sliced to another date) give the camera's.
  const std::string orex = data + "/spice/orex_mapcam_20190303T100344";
  if (std::filesystem::exists(orex)) {
    Frame frame{"mapcam_crop",
                data + "/bennu/mapcam/20190425T211232S312_map_iofL2pan-crop.cub",
                base,
                VariantsWithFine(BennuDetail())};
    frame.options.import.shape_file = data + "/bennu/bennu-osiris2019.ply";
    frame.options.geometry.kernels.kernels = {orex + "/naif0012.tls",
                                              orex + "/orx_v14.tf",
                                              orex + "/orx_sclkscet_00065.tsc",
                                              orex + "/orx_struct_mapcam_v01_0_sliced_-64361.xc",
                                              orex + "/orx_struct_mapcam_v01_1_sliced_-64361.xc"};
    frame.options.geometry.kernels.constant_frames = {"ORX_OCAMS_MAPCAM"};
    frame.bins = {1, 2, 4};  // 259 × 194 px: binned by 8, its central window is under SSIM's
    frames.push_back(frame);
  }
  // The LRO NAC crop, a push-broom frame: row times from LRO's clock kernel, poses from the
  // cube's tables. The Moon is a sphere of 1737.4 km (327 680 faces of ~10 km).
  const std::string lro = data + "/spice/lro_nac_M103595705LE";
  const std::filesystem::path moon_shape =
      std::filesystem::temp_directory_path() / "celestim_realism_moon_sphere.ply";
  if (std::filesystem::exists(lro)) {
    SavePly(MakeGeodesicSphere(128, 1737.4e3), moon_shape.string());
    Frame frame{"lro_nac_crop",
                data + "/moon/lro-nac/M143947267L.cal.echo.crop.cub",
                base,
                VariantsWith(MoonDetail())};
    frame.options.import.shape_file = moon_shape.string();
    frame.options.import.shape_scale_to_m = 1.0;
    frame.options.geometry.kernels.kernels = {lro + "/naif0012.tls",
                                              lro + "/lro_clkcor_2019283_v00.tsc"};
    frames.push_back(frame);
  }
  std::printf("%s", RealismRow::MarkdownHeader().c_str());
  for (const Frame& frame : frames) {
    if (!only.empty() && std::find(only.begin(), only.end(), frame.name) == only.end()) continue;
    const std::vector<RealismRow> rows =
        RealismReport(frame.path,
                      frame.options,
                      frame.bins,
                      frame.variants,
                      output_dir.empty() ? "" : output_dir + "/" + frame.name);
    for (const RealismRow& row : rows) std::printf("%s", row.Markdown().c_str());
    std::fflush(stdout);
  }
  std::filesystem::remove(moon_shape);
  return 0;
}
