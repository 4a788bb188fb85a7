// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_runner.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "noise/histogram_plot.h"
#include "noise/noise_config.h"
#include "noise/noise_pipeline.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

std::string LowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(
      ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool IsImageFile(const fs::path& path) {
  static const std::set<std::string> kExtensions = {
      ".png", ".tif", ".tiff", ".pgm", ".pnm", ".bmp", ".jpg", ".jpeg"};
  return kExtensions.contains(LowerExtension(path));
}

bool NamesOutputFile(const fs::path& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".png" || ext == ".tif" || ext == ".tiff";
}

std::vector<fs::path> ListInputs(const fs::path& input) {
  std::error_code error;
  if (fs::is_regular_file(input, error)) return {input};
  if (!fs::is_directory(input, error))
    throw MissingFileError(input.string() + ": no such image file or folder");
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(input)) {
    if (entry.is_regular_file() && IsImageFile(entry.path())) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(input.string() + ": no image files (.png, .tif, .tiff, …)");
  return files;
}

bool SamePath(const fs::path& a, const fs::path& b) {
  std::error_code error;
  return fs::exists(a) && fs::exists(b) && fs::equivalent(a, b, error);
}

struct OutputPaths {
  fs::path image;
  fs::path labels;
  fs::path histogram;
};

// Result type decides the extension (PNG for integers, TIFF for float) unless the user named
// the output file, whose extension must then fit.
OutputPaths MakeOutputPaths(const NoiseRunOptions& options,
                            const fs::path& input,
                            bool single_input,
                            bool float_result) {
  const std::string ext = float_result ? ".tiff" : ".png";
  OutputPaths paths;
  const fs::path output(options.output);
  if (single_input && NamesOutputFile(output)) {
    const bool is_tiff = LowerExtension(output) != ".png";
    if (is_tiff != float_result) {
      throw InputError(
          output.string() + ": the result is a " +
          (float_result ? "float32 image (write .tiff)" : "8/16-bit image (write .png)"));
    }
    paths.image = output;
  } else {
    paths.image = output / (input.stem().string() + ext);
  }
  const fs::path stem = paths.image.parent_path() / paths.image.stem();
  paths.labels = stem.string() + ".noise.json";
  paths.histogram = stem.string() + ".histogram.png";
  if (SamePath(paths.image, input)) {
    throw InputError(paths.image.string() + ": output would overwrite its input");
  }
  return paths;
}

// Scale of the input for its histogram: the type's, or the full well of a sensor's electrons.
double InputFullScale(const cv::Mat& image, const NoiseOptions& options) {
  if (!options.sensor) return FullScaleOfType(image.type());
  const EmvaSensorOptions& s = *options.sensor;
  return s.input_unit == EmvaSensorOptions::InputUnit::kPhotons
             ? s.full_well_e / s.quantum_efficiency
             : s.full_well_e;
}

nlohmann::json LabelsJson(const NoiseRunOptions& options,
                          std::uint64_t run_seed,
                          const NoiseImageResult& image,
                          const SampledNoiseOptions& sampled,
                          const NoiseRecord& record) {
  nlohmann::json drawn = nlohmann::json::object();
  for (const SampledParameter& p : sampled.sampled) drawn[p.path] = p.value;
  nlohmann::json labels = {{"input", image.input},
                           {"output", image.output},
                           {"noise_config", options.config_file},
                           {"run_seed", run_seed},
                           {"image_seed", image.image_seed},
                           {"noise", NoiseOptionsToJson(sampled.options)},
                           {"sampled", drawn}};
  labels.update(NoiseRecordToJson(record));
  return labels;
}

NoiseImageResult ProcessImage(const NoiseRunOptions& options,
                              const NoiseConfig& config,
                              std::uint64_t run_seed,
                              const fs::path& input,
                              bool single_input) {
  NoiseImageResult result;
  result.input = input.string();
  result.image_seed = ImageSeed(run_seed, input.filename().string());
  const SampledNoiseOptions sampled = SampleNoiseOptions(config, result.image_seed);
  const cv::Mat image = ReadImage(input.string());
  NoiseOutput noisy;
  try {
    noisy = ApplyNoise(image, sampled.options, result.image_seed);
  } catch (const InputError& e) {
    throw InputError(input.string() + ": " + e.what());
  }
  const OutputPaths paths =
      MakeOutputPaths(options, input, single_input, noisy.image.type() == CV_32FC1);
  result.output = paths.image.string();
  result.labels = paths.labels.string();
  result.applied_steps = noisy.record.applied;
  result.skipped_steps = noisy.record.skipped;
  result.notes = noisy.record.notes;
  if (noisy.image.type() == CV_32FC1) {
    WriteFloatTiff(result.output, noisy.image);
  } else {
    WritePng(result.output, noisy.image);
  }
  WriteTextAtomically(result.labels,
                      LabelsJson(options, run_seed, result, sampled, noisy.record).dump(2) + "\n");
  if (options.histograms) {
    result.histogram = paths.histogram.string();
    WriteHistogramPlot(
        result.histogram,
        PlotHistograms(
            image, InputFullScale(image, sampled.options), noisy.image, noisy.full_scale));
  }
  return result;
}

void CheckDistinctStems(const std::vector<fs::path>& inputs) {
  std::set<std::string> stems;
  for (const fs::path& input : inputs) {
    if (!stems.insert(input.stem().string()).second) {
      throw InputError(input.string() +
                       ": another input has the same name before its extension, "
                       "so their outputs would clash");
    }
  }
}

}  // namespace

NoiseRunResult RunNoiseOnPath(const NoiseRunOptions& options) {
  const NoiseConfig config = LoadNoiseConfig(options.config_file);
  NoiseRunResult run;
  run.run_seed = options.seed.value_or(config.seed.value_or(0));
  const std::vector<fs::path> inputs = ListInputs(options.input);
  const bool single_input = fs::is_regular_file(options.input);
  if (!single_input) {
    if (SamePath(options.input, options.output)) {
      throw InputError(options.output + ": the output folder is the input folder");
    }
    if (fs::is_regular_file(options.output)) {
      throw InputError(options.output + ": a folder input needs an output folder, not a file");
    }
    CheckDistinctStems(inputs);
  }
  tbb::task_arena arena(options.num_threads > 0 ? options.num_threads : tbb::task_arena::automatic);
  ProgressBar progress("noise", inputs.size(), options.progress && inputs.size() > 1);
  for (const fs::path& input : inputs) {
    arena.execute([&] {
      run.images.push_back(ProcessImage(options, config, run.run_seed, input, single_input));
    });
    progress.Advance();
  }
  progress.Finish();
  return run;
}

}  // namespace celestim
