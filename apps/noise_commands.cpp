// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim noise`: the paper's noise chain on an image or a folder. docs/noise.md.
#include <spdlog/spdlog.h>
#include <cstdint>

#include <cstdio>
#include <memory>
#include <set>

#include "apps/command_registry.h"
#include "noise/noise_runner.h"

namespace celestim {
namespace {

int RunNoise(NoiseRunOptions options, const CommonOptions& common) {
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  const NoiseRunResult result = RunNoiseOnPath(options);
  std::set<std::string> said;  // each adaptation once, not once per image
  for (const NoiseImageResult& image : result.images) {
    for (const std::string& note : image.notes) {
      if (said.insert(note).second) spdlog::warn("{}: {}", image.input, note);
    }
  }
  if (!common.quiet) {
    std::printf("celestim: noise (run seed %llu) on %zu image(s)\n",
                static_cast<unsigned long long>(result.run_seed),
                result.images.size());
    for (const NoiseImageResult& image : result.images) {
      std::printf("  %s -> %s (labels %s)\n",
                  image.input.c_str(),
                  image.output.c_str(),
                  image.labels.c_str());
    }
  }
  return kExitOk;
}

struct NoiseArgs {
  NoiseRunOptions options;
  std::uint64_t seed = 0;
  CLI::Option* seed_option = nullptr;
};

void AddNoiseCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  auto args = std::make_shared<NoiseArgs>();
  CLI::App* noise = app.add_subcommand("noise", "Apply a Noise JSON to an image or a folder");
  noise->add_option("input", args->options.input, "Image file or folder")->required();
  noise->add_option("-c,--config", args->options.config_file, "Noise JSON (docs/noise.md)")
      ->required();
  noise->add_option("-o,--output", args->options.output, "Output folder (or file for one image)")
      ->required();
  args->seed_option =
      noise->add_option("--seed", args->seed, "Run seed (default: the Noise JSON's seed, else 0)");
  noise->add_flag("--histograms", args->options.histograms, "Also write before/after histograms");
  table.Add(noise, [args, &common] {
    NoiseRunOptions options = args->options;
    if (*args->seed_option) options.seed = args->seed;
    return RunNoise(options, common);
  });
}
CELESTIM_REGISTER_COMMANDS(AddNoiseCommands);

}  // namespace
}  // namespace celestim
