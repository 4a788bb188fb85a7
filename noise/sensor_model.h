// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A camera sensor after the EMVA 1288 linear model (Release 4.0): a float image of the mean
// number of electrons (or photons) each pixel collects becomes a frame of digital numbers.
// Per pixel, in this order:
//   μ = input · (QE for photons, 1 for electrons) · (1 + PRNU pattern)       mean photo-charge
//   n = Poisson(μ + μ_I · t_exp)                      photon and dark-current shot noise, e⁻
//   n = min(n, full well)                             saturation capacity
//   y = μ_y,0 + K · (n + DSNU pattern + σ_d · N(0, 1))   gain K DN/e⁻, read noise σ_d
//   DN = clamp(round(y), 0, 2^bits − 1)              ADC
// so the photon-transfer curve is σ²_y = K²σ_d² + K² μ_I t_exp + 1/12 + K (μ_y − μ_y,dark), with
// μ_y,dark = μ_y,0 + K μ_I t_exp. The PRNU (relative gain, normal) and DSNU (offset in e⁻, normal)
// patterns are fixed by camera_seed alone: every frame of one camera shows the same patterns,
// and pixel (c, r) has the same pattern values whatever the sensor size. The temporal noise is
// keyed by (frame seed, row), so frames are identical on any number of threads.

#include <cstdint>
#include <opencv2/core.hpp>

namespace celestim {

struct EmvaSensorOptions {
  enum class InputUnit {
    kElectrons,  // mean photo-electrons per pixel (e.g. celestim render's electrons TIFF)
    kPhotons,    // mean photons per pixel, turned into electrons by quantum_efficiency
  };
  InputUnit input_unit = InputUnit::kElectrons;
  double quantum_efficiency = 1.0;  // η in (0, 1]; used for photon input only
  double gain_dn_per_e = 0.1;       // K, overall system gain, DN/e⁻
  double dark_noise_e = 5.0;        // σ_d, temporal dark (read) noise at zero exposure, e⁻ rms
  double dark_offset_dn = 0.0;      // μ_y,0, dark signal (black level) at zero exposure, DN
  double dark_current_e_per_s = 0;  // μ_I, mean dark current, e⁻/s (with its shot noise)
  double exposure_s = 0.01;         // t_exp, exposure time for the dark current, s
  double full_well_e = 20000;       // saturation capacity μ_e,sat, e⁻
  int bit_depth = 12;               // ADC bits, 1 … 16: CV_8UC1 up to 8 bits, else CV_16UC1
  double prnu_percent = 0;          // PRNU1288: spatial std of the pixel gain, % of the signal
  double dsnu_e = 0;                // DSNU1288: spatial std of the dark signal, e⁻
  std::uint64_t camera_seed = 0;    // fixes the PRNU and DSNU patterns (never the frame seed)

  int MaxDn() const { return (1 << bit_depth) - 1; }
  int OutputType() const { return bit_depth <= 8 ? CV_8UC1 : CV_16UC1; }
  // Throws OptionError (noise/noise_steps.h) naming the Noise JSON field of the "sensor" block.
  void Check() const;
};

// The fixed patterns of one camera for an image size: CV_32FC1 gain factors 1 + PRNU·N(0, 1)
// (never below 0) and DSNU offsets in e⁻. Empty matrices when the corresponding std is 0.
struct SensorFixedPatterns {
  cv::Mat gain;
  cv::Mat offset_e;
};
SensorFixedPatterns MakeSensorFixedPatterns(cv::Size size, const EmvaSensorOptions& options);

// One frame: `input` is CV_32FC1 (electrons or photons, finite; negative values count as 0).
// Returns OutputType() with values in [0, 2^bits − 1]. Throws InputError for a bad input image.
cv::Mat SimulateSensorFrame(const cv::Mat& input,
                            const EmvaSensorOptions& options,
                            std::uint64_t frame_seed);
// The same with the patterns already made (for many frames of one camera).
cv::Mat SimulateSensorFrame(const cv::Mat& input,
                            const EmvaSensorOptions& options,
                            const SensorFixedPatterns& patterns,
                            std::uint64_t frame_seed);

}  // namespace celestim
