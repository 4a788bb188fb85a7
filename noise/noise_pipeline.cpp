// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_pipeline.h"

#include "noise/working_image.h"

namespace celestim {
namespace {

// Runs `body` when the step is set and not of zero strength, and records which happened.
template <typename Options, typename Body>
void RunStep(const std::optional<Options>& options,
             const char* name,
             NoiseRecord& record,
             Body body) {
  if (!options) return;
  if (options->IsIdentity()) {
    record.skipped.emplace_back(name);
    return;
  }
  body(*options);
  record.applied.emplace_back(name);
}

// The sensor turns the electron image into DN; later steps see 2^bits − 1 as intensity 1.
WorkingImage RunSensor(const WorkingImage& electrons,
                       const EmvaSensorOptions& sensor,
                       std::uint64_t seed) {
  const cv::Mat dn = SimulateSensorFrame(electrons.values, sensor, seed);
  WorkingImage working;
  working.type = dn.type();
  working.full_scale = sensor.MaxDn();
  dn.convertTo(working.values, CV_32F);
  return working;
}

}  // namespace

void NoiseOptions::Check() const {
  if (gaussian_blur) gaussian_blur->Check();
  if (motion_blur) motion_blur->Check();
  if (sensor) sensor->Check();
  if (generic_noise) generic_noise->Check();
  if (gamma) gamma->Check();
  if (brightness) brightness->Check();
  if (dead_pixels) dead_pixels->Check();
  if (dead_buckets) dead_buckets->Check();
  if (blooming) blooming->Check();
  if (radiation_lines) radiation_lines->Check();
  if (pixel_defects) {
    pixel_defects->Check();
    if (!sensor) throw InputError(std::string("pixel_defects: ") + kPixelDefectsNeedASensor);
  }
  if (cosmic_rays) {
    cosmic_rays->Check();
    if (!sensor) {
      throw InputError(std::string("cosmic_rays: ") + kCosmicRaysNeedASensor);
    }
  }
}

NoiseOutput ApplyNoise(const cv::Mat& image, const NoiseOptions& options, std::uint64_t seed) {
  options.Check();
  CheckNoiseImage(image, "noise input");
  if (options.sensor && image.type() != CV_32FC1) {
    throw InputError("noise input: a sensor model needs a float32 image of electrons or photons");
  }
  NoiseRecord record;
  WorkingImage w = ToWorking(image);
  RunStep(options.gaussian_blur, "gaussian_blur", record, [&](const auto& o) {
    GaussianBlurInPlace(w, o);
  });
  RunStep(
      options.motion_blur, "motion_blur", record, [&](const auto& o) { MotionBlurInPlace(w, o); });
  RunStep(options.pixel_defects, "pixel_defects", record, [&](const auto& o) {
    record.pixel_defects = PixelDefectsInPlace(w, o, options.sensor->exposure_s);
  });
  RunStep(options.cosmic_rays, "cosmic_rays", record, [&](const auto& o) {
    record.cosmic_rays = CosmicRaysInPlace(w, o, options.sensor->exposure_s, seed);
  });
  if (options.sensor) {
    w = RunSensor(w, *options.sensor, seed);
    record.applied.emplace_back("sensor");
  }
  RunStep(options.generic_noise, "generic_noise", record, [&](const auto& o) {
    GenericNoiseInPlace(w, o, seed);
  });
  RunStep(options.gamma, "gamma", record, [&](const auto& o) { GammaInPlace(w, o); });
  RunStep(
      options.brightness, "brightness", record, [&](const auto& o) { BrightnessInPlace(w, o); });
  RunStep(options.dead_pixels, "dead_pixels", record, [&](const auto& o) {
    record.dead_pixels = DeadPixelsInPlace(w, o, seed);
    if (!o.pixels_frame.empty() && !o.pixels.empty() && o.pixels_frame != w.values.size()) {
      record.notes.push_back("dead_pixels: " + std::to_string(o.pixels.size()) +
                             " listed pixels of a " + std::to_string(o.pixels_frame.width) + "x" +
                             std::to_string(o.pixels_frame.height) + " frame scaled to the " +
                             std::to_string(w.values.cols) + "x" + std::to_string(w.values.rows) +
                             " image");
    }
  });
  RunStep(options.dead_buckets, "dead_buckets", record, [&](const auto& o) {
    DeadLines lines = DeadBucketsInPlace(w, o, seed);
    record.dead_rows = std::move(lines.rows);
    record.dead_columns = std::move(lines.columns);
  });
  RunStep(options.blooming, "blooming", record, [&](const auto& o) {
    record.blooming_pixels = BloomingInPlace(w, o);
  });
  RunStep(options.radiation_lines, "radiation_lines", record, [&](const auto& o) {
    record.radiation_lines = RadiationLinesInPlace(w, o, seed);
  });
  NoiseOutput output;
  output.image = FromWorking(w);
  output.record = std::move(record);
  output.full_scale = w.full_scale;
  return output;
}

}  // namespace celestim
