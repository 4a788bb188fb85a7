// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim dataset generate|merge|verify|slurm` (dataset/: docs/dataset.md).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/command_registry.h"
#include "dataset/assemble.h"
#include "dataset/dataset_config.h"
#include "dataset/generator.h"
#include "dataset/slurm.h"

namespace celestim {
namespace {

struct GenerateArgs {
  std::string dataset;
  std::string output;
  std::string shard = "1/1";
  std::string parallel = "tiles";
};

struct MergeArgs {
  std::vector<std::string> dirs;
};

struct VerifyArgs {
  std::string dir;
  std::size_t count = 8;
  std::uint64_t seed = 0;
};

struct SlurmArgs {
  SlurmOptions options;
};

int RunGenerate(const GenerateArgs& args, const CommonOptions& common) {
  GenerateOptions options;
  options.output_dir = args.output;
  std::tie(options.shard, options.shard_count) = ParseShard(args.shard, "--shard");
  options.parallel = ParseParallelMode(args.parallel, "--parallel");
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  const DatasetConfig config = LoadDatasetConfig(args.dataset);
  for (const std::string& warning : config.warnings) spdlog::warn("{}", warning);
  const GenerateResult result = GenerateDataset(config, options);
  if (!common.quiet) {
    std::printf(
        "celestim: dataset shard %d/%d: samples [%zu, %zu): %zu generated, %zu already "
        "complete, %.2f s (%.2f samples/s)\n",
        options.shard,
        options.shard_count,
        result.first,
        result.end,
        result.generated,
        result.skipped,
        result.seconds,
        result.seconds > 0 ? result.generated / result.seconds : 0.0);
    if (result.removed_temporaries > 0)
      std::printf("  removed %zu temporary files of an interrupted run\n",
                  result.removed_temporaries);
    std::printf(result.assembled ? "  manifest.jsonl, labels.csv and card/ written in %s\n"
                                 : "  run `celestim dataset merge %s` when every shard is done\n",
                args.output.c_str());
  }
  return kExitOk;
}

int RunMerge(const MergeArgs& args, const CommonOptions& common) {
  const MergeResult result = AssembleDataset(args.dirs);
  if (!common.quiet) {
    std::printf(
        "celestim: dataset of %zu samples assembled in %s (%zu brought from other "
        "directories, %zu identical duplicates, %zu temporary files removed)\n",
        result.samples,
        args.dirs.front().c_str(),
        result.linked_samples,
        result.identical_duplicates,
        result.removed_temporaries);
  }
  return kExitOk;
}

int RunVerify(const VerifyArgs& args, const CommonOptions& common) {
  VerifyOptions options{args.dir, args.count, args.seed, common.threads};
  const VerifyResult result = VerifyDataset(options);
  for (const std::string& problem : result.problems)
    std::fprintf(stderr, "  %s\n", problem.c_str());
  if (!common.quiet || !result.Ok()) {
    std::printf("celestim: dataset %s: %zu samples, %zu regenerated: %s\n",
                args.dir.c_str(),
                result.samples,
                result.regenerated.size(),
                result.Ok() ? "verified (identical bytes)" : "FAILED");
  }
  return result.Ok() ? kExitOk : kExitInternalError;
}

int RunSlurm(SlurmOptions options, const CommonOptions& common) {
  options.celestim_binary = std::filesystem::read_symlink("/proc/self/exe").string();
  const SlurmSubmission s = SubmitSlurm(options);
  if (!common.quiet) {
    std::printf("celestim: %s\n  %s\n", s.generate_script.c_str(), s.merge_script.c_str());
    if (s.shards.empty()) std::printf("  every shard is complete: only the merge job\n");
    for (const std::string& command : s.commands)
      std::printf("  %s%s\n", options.dry_run ? "would run: " : "ran: ", command.c_str());
    if (!options.dry_run) {
      std::printf("  array job %s, merge job %s\n",
                  s.array_job_id.empty() ? "-" : s.array_job_id.c_str(),
                  s.merge_job_id.c_str());
    }
  }
  return kExitOk;
}

void AddDatasetCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* dataset =
      app.add_subcommand("dataset", "Datasets at scale: generate, merge, verify, Slurm");
  dataset->require_subcommand(1);

  auto generate_args = std::make_shared<GenerateArgs>();
  CLI::App* generate = dataset->add_subcommand("generate", "Render a Dataset JSON (resumable)");
  generate->add_option("dataset", generate_args->dataset, "Dataset JSON (docs/dataset.md)")
      ->required();
  generate->add_option("-o,--output", generate_args->output, "Output directory")->required();
  generate->add_option("--shard", generate_args->shard, "Shard K/N: the K-th of N equal parts")
      ->capture_default_str();
  generate
      ->add_option("--parallel",
                   generate_args->parallel,
                   "samples: one renderer per thread; tiles: one renderer on every thread")
      ->capture_default_str();
  table.Add(generate, [generate_args, &common] { return RunGenerate(*generate_args, common); });

  auto merge_args = std::make_shared<MergeArgs>();
  CLI::App* merge = dataset->add_subcommand(
      "merge", "Join shard outputs into DIR (the first): manifest, labels.csv, card");
  merge->add_option("dirs", merge_args->dirs, "Output directory, then other shard directories")
      ->required();
  table.Add(merge, [merge_args, &common] { return RunMerge(*merge_args, common); });

  auto verify_args = std::make_shared<VerifyArgs>();
  CLI::App* verify = dataset->add_subcommand(
      "verify", "Check a dataset and regenerate a random subset, comparing bytes");
  verify->add_option("dir", verify_args->dir, "Dataset directory")->required();
  verify->add_option("--count", verify_args->count, "Samples regenerated")->capture_default_str();
  verify->add_option("--seed", verify_args->seed, "Which samples")->capture_default_str();
  table.Add(verify, [verify_args, &common] { return RunVerify(*verify_args, common); });

  auto slurm_args = std::make_shared<SlurmArgs>();
  SlurmOptions& s = slurm_args->options;
  CLI::App* slurm = dataset->add_subcommand(
      "slurm", "Write and submit an sbatch --array job of the shards and a dependent merge");
  slurm->add_option("dataset", s.dataset_file, "Dataset JSON")->required();
  slurm->add_option("-o,--output", s.output_dir, "Output directory (shared by the nodes)")
      ->required();
  slurm->add_option("--shards", s.shards, "Number of shards (array elements)")->required();
  slurm->add_option("--partition", s.partition, "sbatch --partition");
  slurm->add_option("--time", s.time_limit, "sbatch --time");
  slurm->add_option("--account", s.account, "sbatch --account");
  slurm->add_option("--mem", s.memory, "sbatch --mem");
  slurm->add_option("--cpus-per-task", s.cpus_per_task, "sbatch --cpus-per-task")
      ->capture_default_str();
  slurm->add_option("--sbatch-option", s.extra_sbatch_options, "Extra #SBATCH line (repeatable)");
  slurm->add_option("--sbatch", s.sbatch, "sbatch executable")->capture_default_str();
  slurm->add_flag("--dry-run", s.dry_run, "Write the scripts and print the commands only");
  table.Add(slurm, [slurm_args, &common] { return RunSlurm(slurm_args->options, common); });
}

CELESTIM_REGISTER_COMMANDS(AddDatasetCommands);

}  // namespace
}  // namespace celestim
