// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/errors.h"
#include "core/random.h"
#include "noise/noise_steps.h"
#include "noise/random_variates.h"
#include "noise/working_image.h"

namespace celestim {
namespace {

std::string NumberText(double value) {
  std::ostringstream text;
  text << std::setprecision(10) << value;
  return text.str();
}

void Require(bool ok, const char* field, const std::string& problem, double value) {
  if (!ok) throw OptionError("sensor", field, problem, NumberText(value));
}

bool InClosed(double v, double lo, double hi) { return lo <= v && v <= hi; }

// A pattern of `scale`·N(0, 1) values, one stream per row, so a pixel's value depends only on
// (camera seed, pattern, row, column).
cv::Mat NormalPattern(cv::Size size, std::uint64_t seed, std::uint64_t tag, double scale) {
  cv::Mat pattern(size, CV_32FC1);
  ParallelRows(size.height, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      SampleStream stream(seed, tag, static_cast<std::uint64_t>(r));
      float* row = pattern.ptr<float>(r);
      for (int c = 0; c < size.width; ++c) {
        row[c] = static_cast<float>(scale * StandardNormal(stream));
      }
    }
  });
  return pattern;
}

void CheckInput(const cv::Mat& input, const SensorFixedPatterns& patterns) {
  if (input.empty() || input.type() != CV_32FC1) {
    throw InputError("sensor: the input must be a float32 image of electrons or photons (got " +
                     std::string(input.empty() ? "an empty image"
                                               : "OpenCV type " + std::to_string(input.type())) +
                     ")");
  }
  if (!cv::checkRange(input)) throw InputError("sensor: the input image has non-finite values");
  for (const cv::Mat* pattern : {&patterns.gain, &patterns.offset_e}) {
    if (!pattern->empty() && pattern->size() != input.size()) {
      throw InputError("sensor: fixed patterns made for another image size");
    }
  }
}

}  // namespace

void EmvaSensorOptions::Check() const {
  Require(quantum_efficiency > 0 && quantum_efficiency <= 1,
          "quantum_efficiency",
          "must be in (0, 1]",
          quantum_efficiency);
  Require(gain_dn_per_e > 0 && gain_dn_per_e <= 1e4,
          "gain_dn_per_e",
          "must be in (0, 1e4]",
          gain_dn_per_e);
  Require(InClosed(dark_noise_e, 0, 1e6), "dark_noise_e", "must be in [0, 1e6]", dark_noise_e);
  Require(InClosed(dark_offset_dn, 0, 65535),
          "dark_offset_dn",
          "must be in [0, 65535]",
          dark_offset_dn);
  Require(InClosed(dark_current_e_per_s, 0, 1e9),
          "dark_current_e_per_s",
          "must be in [0, 1e9]",
          dark_current_e_per_s);
  Require(InClosed(exposure_s, 0, 1e5), "exposure_s", "must be in [0, 1e5]", exposure_s);
  Require(full_well_e > 0 && full_well_e <= 1e9, "full_well_e", "must be in (0, 1e9]", full_well_e);
  Require(bit_depth >= 1 && bit_depth <= 16, "bit_depth", "must be in [1, 16]", bit_depth);
  Require(InClosed(prnu_percent, 0, 100), "prnu_percent", "must be in [0, 100]", prnu_percent);
  Require(InClosed(dsnu_e, 0, 1e6), "dsnu_e", "must be in [0, 1e6]", dsnu_e);
}

SensorFixedPatterns MakeSensorFixedPatterns(cv::Size size, const EmvaSensorOptions& options) {
  options.Check();
  SensorFixedPatterns patterns;
  if (options.prnu_percent > 0) {
    patterns.gain =
        NormalPattern(size, options.camera_seed, kPrnuStream, options.prnu_percent / 100);
    patterns.gain += 1.0;
    cv::max(patterns.gain, 0.0, patterns.gain);
  }
  if (options.dsnu_e > 0) {
    patterns.offset_e = NormalPattern(size, options.camera_seed, kDsnuStream, options.dsnu_e);
  }
  return patterns;
}

cv::Mat SimulateSensorFrame(const cv::Mat& input,
                            const EmvaSensorOptions& options,
                            std::uint64_t frame_seed) {
  options.Check();
  return SimulateSensorFrame(
      input, options, MakeSensorFixedPatterns(input.size(), options), frame_seed);
}

cv::Mat SimulateSensorFrame(const cv::Mat& input,
                            const EmvaSensorOptions& options,
                            const SensorFixedPatterns& patterns,
                            std::uint64_t frame_seed) {
  options.Check();
  CheckInput(input, patterns);
  const double to_electrons = options.input_unit == EmvaSensorOptions::InputUnit::kPhotons
                                  ? options.quantum_efficiency
                                  : 1.0;
  const double dark_e = options.dark_current_e_per_s * options.exposure_s;
  const double max_dn = options.MaxDn();
  cv::Mat dn(input.size(), CV_32FC1);
  ParallelRows(input.rows, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      SampleStream stream(frame_seed, kSensorFrameStream, static_cast<std::uint64_t>(r));
      const float* in = input.ptr<float>(r);
      const float* gain = patterns.gain.empty() ? nullptr : patterns.gain.ptr<float>(r);
      const float* offset = patterns.offset_e.empty() ? nullptr : patterns.offset_e.ptr<float>(r);
      float* out = dn.ptr<float>(r);
      for (int c = 0; c < input.cols; ++c) {
        double mean_e = std::max(0.0, double(in[c])) * to_electrons;
        if (gain) mean_e *= gain[c];
        const double charge_e =
            std::min(PoissonForSensor(stream, mean_e + dark_e), options.full_well_e);
        double signal_e = charge_e + options.dark_noise_e * StandardNormal(stream);
        if (offset) signal_e += offset[c];
        out[c] =
            RoundAndSaturate(options.dark_offset_dn + options.gain_dn_per_e * signal_e, max_dn);
      }
    }
  });
  cv::Mat result;
  dn.convertTo(result, options.OutputType());
  return result;
}

}  // namespace celestim
