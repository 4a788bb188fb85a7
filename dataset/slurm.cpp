// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/slurm.h"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "core/image_io.h"
#include "dataset/dataset_config.h"
#include "dataset/generator.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

std::string Absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

// "1,3,4" from {1, 3, 4}.
std::string ArrayList(const std::vector<int>& shards) {
  std::string list;
  for (const int k : shards) list += (list.empty() ? "" : ",") + std::to_string(k);
  return list;
}

std::string Header(const SlurmOptions& o, const std::string& name, const std::string& log) {
  std::string text = "#!/bin/bash\n";
  text += "#SBATCH --job-name=" + name + "\n";
  text += "#SBATCH --output=" + log + "\n";
  text += fmt::format("#SBATCH --cpus-per-task={}\n", o.cpus_per_task);
  if (!o.partition.empty()) text += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time_limit.empty()) text += "#SBATCH --time=" + o.time_limit + "\n";
  if (!o.account.empty()) text += "#SBATCH --account=" + o.account + "\n";
  if (!o.memory.empty()) text += "#SBATCH --mem=" + o.memory + "\n";
  for (const std::string& extra : o.extra_sbatch_options) text += "#SBATCH " + extra + "\n";
  return text;
}

// Runs a command and returns its standard output; throws with its output on failure.
std::string Run(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw InputError("cannot run: " + command);
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof(buffer), pipe)) output += buffer;
  const int status = pclose(pipe);
  if (status != 0)
    throw InputError("failed (" + std::to_string(status) + "): " + command + "\n" + output);
  return output;
}

std::string JobId(const std::string& parsable) {
  std::string id = parsable.substr(0, parsable.find_first_of(";\n"));
  while (!id.empty() && std::isspace(static_cast<unsigned char>(id.back()))) id.pop_back();
  if (id.empty() || id.find_first_not_of("0123456789_") != std::string::npos)
    throw InputError("sbatch printed no job id: " + parsable);
  return id;
}

}  // namespace

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

SlurmSubmission SubmitSlurm(const SlurmOptions& o) {
  if (o.shards < 1) throw InputError("dataset slurm: --shards must be ≥ 1");
  if (o.cpus_per_task < 1) throw InputError("dataset slurm: --cpus-per-task must be ≥ 1");
  if (o.output_dir.empty()) throw InputError("dataset slurm: output directory missing");
  const DatasetConfig config = LoadDatasetConfig(o.dataset_file, /*build_mesh=*/false);
  if (static_cast<std::size_t>(o.shards) > config.num_samples)
    throw InputError(fmt::format(
        "dataset slurm: --shards {} exceeds the {} samples", o.shards, config.num_samples));
  const std::string dataset = Absolute(o.dataset_file), dir = Absolute(o.output_dir);
  const std::string binary = Absolute(o.celestim_binary);
  const fs::path slurm_dir = fs::path(dir) / "slurm";
  fs::create_directories(slurm_dir / "logs");

  SlurmSubmission s;
  for (int k = 1; k <= o.shards; ++k) {
    const auto [first, end] = ShardRange(config.num_samples, k, o.shards);
    for (std::size_t i = first; i < end; ++i) {
      if (!fs::exists(fs::path(dir) / FragmentPath(i))) {
        s.shards.push_back(k);
        break;
      }
    }
  }
  s.generate_script = (slurm_dir / "generate.sbatch").string();
  s.merge_script = (slurm_dir / "merge.sbatch").string();
  std::string generate =
      Header(o, "celestim-dataset", (slurm_dir / "logs" / "generate-%A_%a.out").string());
  generate += "#SBATCH --array=" + ArrayList(s.shards) + "\n";
  generate += "set -euo pipefail\n";
  generate += fmt::format(
      "exec {} --no-progress --threads \"${{SLURM_CPUS_PER_TASK:-0}}\" dataset generate {} -o {} "
      "--shard \"${{SLURM_ARRAY_TASK_ID}}/{}\"\n",
      ShellQuote(binary),
      ShellQuote(dataset),
      ShellQuote(dir),
      o.shards);
  std::string merge =
      Header(o, "celestim-dataset-merge", (slurm_dir / "logs" / "merge-%j.out").string());
  merge += "set -euo pipefail\n";
  merge += fmt::format("{} --no-progress dataset merge {}\n", ShellQuote(binary), ShellQuote(dir));
  merge +=
      fmt::format("exec {} --no-progress dataset verify {}\n", ShellQuote(binary), ShellQuote(dir));
  if (!s.shards.empty()) WriteTextAtomically(s.generate_script, generate);
  WriteTextAtomically(s.merge_script, merge);

  const std::string sbatch = ShellQuote(o.sbatch) + " --parsable ";
  if (!s.shards.empty()) s.commands.push_back(sbatch + ShellQuote(s.generate_script));
  const std::string dependency = s.shards.empty() ? "" : "--dependency=afterok:$ARRAY_JOB_ID ";
  s.commands.push_back(sbatch + dependency + ShellQuote(s.merge_script));
  if (o.dry_run) return s;
  if (!s.shards.empty()) {
    s.array_job_id = JobId(Run(s.commands.front()));
    s.commands.back() =
        sbatch + "--dependency=afterok:" + s.array_job_id + " " + ShellQuote(s.merge_script);
  }
  s.merge_job_id = JobId(Run(s.commands.back()));
  return s;
}

}  // namespace celestim
