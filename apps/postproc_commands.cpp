// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim postproc`: S0 → S2 samples with exactly transformed labels, from a `celestim render`,
// `hil run` or `dataset generate` output. docs/postproc.md.
#include <cstdio>
#include <memory>

#include "apps/command_registry.h"
#include "postproc/runner.h"

namespace celestim {
namespace {

int RunPostprocCommand(PostprocOptions options, int size_px, const CommonOptions& common) {
  options.pipeline.output_width_px = options.pipeline.output_height_px = size_px;
  options.progress = !common.no_progress && !common.quiet;
  const PostprocRunResult result = RunPostproc(options);
  if (!common.quiet) {
    std::printf("celestim: %zu samples from %zu inputs into %s (%zu skipped) in %.2f s\n",
                result.samples.size(),
                result.inputs,
                options.output_dir.c_str(),
                result.skipped.size(),
                result.seconds);
    for (const SkippedInput& skipped : result.skipped) {
      std::printf("  skipped %s: %s\n", skipped.image.c_str(), skipped.reason.c_str());
    }
  }
  return kExitOk;
}

struct PostprocArgs {
  PostprocOptions options;
  int size_px = 128;
};

void AddPostprocCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  auto args = std::make_shared<PostprocArgs>();
  CLI::App* postproc = app.add_subcommand(
      "postproc", "Turn a rendered dataset into M×M samples with exactly transformed labels");
  postproc
      ->add_option("dataset",
                   args->options.input_dir,
                   "A `celestim render` or `celestim hil run` output folder")
      ->required();
  postproc->add_option("-o,--output", args->options.output_dir, "Output dataset folder")
      ->required();
  postproc->add_option("--size", args->size_px, "Output side M in pixels")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  postproc->add_option("--repeat", args->options.repeat, "Random paddings per input image")
      ->capture_default_str();
  postproc->add_option("--seed", args->options.seed, "Padding seed")->capture_default_str();
  postproc->add_option("--images",
                       args->options.image_dir,
                       "Take the S0 images from this folder (e.g. `celestim noise` output)");
  postproc->add_flag("--resume", args->options.resume, "Keep samples already written");
  table.Add(postproc,
            [args, &common] { return RunPostprocCommand(args->options, args->size_px, common); });
}
CELESTIM_REGISTER_COMMANDS(AddPostprocCommands);

}  // namespace
}  // namespace celestim
