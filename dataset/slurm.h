// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// `celestim dataset slurm DATASET.json -o DIR --shards N [--partition P ...] [--dry-run]`: writes
// DIR/slurm/generate.sbatch (an `sbatch --array` job, element K running `celestim dataset generate
// … --shard K/N`) and DIR/slurm/merge.sbatch (`celestim dataset merge DIR`), then submits the
// array and the merge with --dependency=afterok on it. Only shards with missing samples are in
// the array, so rerunning the same command after failed elements resubmits just those (each element
// resumes); with every shard complete only the merge is submitted.

#include <string>
#include <vector>

namespace celestim {

struct SlurmOptions {
  std::string dataset_file;
  std::string output_dir;
  int shards = 1;
  std::string partition;   // "" : the cluster's default
  std::string time_limit;  // sbatch --time, "" : default
  std::string account;
  std::string memory;  // sbatch --mem, e.g. "4G"
  int cpus_per_task = 2;
  std::vector<std::string> extra_sbatch_options;  // passed through as #SBATCH lines
  std::string celestim_binary;                    // absolute path the jobs run
  std::string sbatch = "sbatch";
  bool dry_run = false;  // write the scripts, print the commands, submit nothing
};

struct SlurmSubmission {
  std::string generate_script, merge_script;
  std::vector<int> shards;                 // array indices submitted (incomplete shards)
  std::vector<std::string> commands;       // the sbatch command lines (run, or to run)
  std::string array_job_id, merge_job_id;  // "" with dry_run
};

// Throws InputError for a bad config or options, or when sbatch fails (with its output).
SlurmSubmission SubmitSlurm(const SlurmOptions& options);

// Single-quoted for a POSIX shell.
std::string ShellQuote(const std::string& text);

}  // namespace celestim
