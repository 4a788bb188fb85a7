// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Dataset generation at scale: samples per second and resident memory against the number of
// samples done, for 512² and 1024² images of a 200 000-face procedural asteroid with every label
// (except class_texture, which needs a label map) and noise, with samples in parallel (one
// renderer per thread) or tiles in parallel (one renderer on every thread). Each configuration
// runs in its own process so that its peak RSS is its own. With --identity N it also makes an
// N-sample 512² dataset with labels and noise in one run and as 4 shards merged, and compares
// every file byte for byte.
//
// Run: build/bench/celestim_dataset_bench [--samples 64] [--sizes 512,1024] [--identity 1000]
//      [--long 400] [--keep DIR]

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/json_reader.h"
#include "dataset/assemble.h"
#include "dataset/dataset_config.h"
#include "dataset/generator.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

const char* const kAllLabels =
    R"(["mask_lit", "mask_silhouette", "instance", "depth_range", "depth_z", "normal_camera",
        "normal_body", "slope", "incidence", "emission", "phase", "longitude_latitude",
        "body_xyz", "class_group", "terminator", "l1"])";
const char* const kSomeLabels = R"(["mask_lit", "instance", "depth_z", "normal_camera", "l1"])";

std::string DatasetJson(int samples, int size_px, const char* labels) {
  std::ostringstream json;
  json << R"({"samples": )" << samples << R"(, "seed": 2026,
  "scene": {"camera": {"resolution_px": [)"
       << size_px << ", " << size_px << R"(], "fov_deg": 12},
            "sun": {"irradiance_W_m2": {"dist": "uniform", "min": 900, "max": 1400}},
            "image": {"bit_depth": 16, "radiance_full_scale_W_m2_sr": 300}},
  "body": {"name": "rock", "shape": {"procedural": {"seed": 3, "mean_radius_m": 500}},
           "material": {"model": "lommel_seeliger",
                        "albedo": {"dist": "uniform", "min": 0.05, "max": 0.3}}},
  "viewpoint": {"range_m": {"dist": "uniform", "min": 5000, "max": 9000},
                "sun": {"phase_deg": {"dist": "uniform", "min": 0, "max": 120}}},
  "labels": )"
       << labels << R"(,
  "noise": {"generic_noise": {"type": "gaussian", "mean": 0,
                              "variance": {"dist": "log_uniform", "min": 1e-6, "max": 1e-4}},
            "dead_pixels": {"count": 5, "value": 0}}})";
  return json.str();
}

double ResidentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double PeakMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

std::size_t CountFiles(const fs::path& dir) {
  std::error_code error;
  std::size_t n = 0;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) ++n;
  return n;
}

std::uint64_t DirectoryBytes(const fs::path& dir) {
  std::uint64_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) bytes += entry.file_size();
  return bytes;
}

fs::path WriteConfig(const fs::path& dir, int samples, int size_px, const char* labels) {
  fs::create_directories(dir);
  const fs::path path = dir / "dataset.in.json";
  std::ofstream(path) << DatasetJson(samples, size_px, labels);
  return path;
}

// One configuration in this (child) process: one line of the table.
void RunRow(const fs::path& root, int samples, int size_px, ParallelMode mode) {
  const fs::path dir =
      root / (std::to_string(size_px) + (mode == ParallelMode::kSamples ? "-samples" : "-tiles"));
  fs::remove_all(dir);
  const DatasetConfig config =
      LoadDatasetConfig(WriteConfig(dir, samples, size_px, kAllLabels).string());
  const double rss_loaded = ResidentMiB();
  GenerateOptions options;
  options.output_dir = (dir / "out").string();
  options.parallel = mode;
  options.progress = false;
  // Resident memory when 1/8, 1/4, 1/2 and all of the samples are done.
  std::atomic<bool> done{false};
  std::vector<double> rss_at(4, 0.0);
  std::thread monitor([&] {
    while (!done) {
      const std::size_t complete = CountFiles(dir / "out" / "manifest.d");
      const double rss = ResidentMiB();
      for (int k = 0; k < 4; ++k) {
        if (complete >= static_cast<std::size_t>(samples >> (3 - k)) && rss_at[k] == 0)
          rss_at[k] = rss;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  const GenerateResult result = GenerateDataset(config, options);
  done = true;
  monitor.join();
  for (double& rss : rss_at) {
    if (rss == 0) rss = ResidentMiB();  // reached between two looks of the monitor
  }
  const double mib_per_sample = DirectoryBytes(dir / "out") / (1024.0 * 1024.0) / samples;
  std::printf(
      "| %4d² | %-7s | %5d | %6.2f | %6.1f | %6.1f | %6.1f | %6.1f | %6.1f | %6.1f | %5.1f |\n",
      size_px,
      mode == ParallelMode::kSamples ? "samples" : "tiles",
      samples,
      result.generated / result.seconds,
      rss_loaded,
      rss_at[0],
      rss_at[1],
      rss_at[2],
      rss_at[3],
      PeakMiB(),
      mib_per_sample);
  std::fflush(stdout);
  fs::remove_all(dir);
}

void InChild(const std::function<void()>& body) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      body();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      _exit(1);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
}

std::string FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// Files of `a` missing from `b` or with other bytes, one file pair in memory at a time.
struct TreeComparison {
  std::size_t files_a = 0, files_b = 0, differing = 0, missing = 0;
};
TreeComparison CompareTrees(const fs::path& a, const fs::path& b) {
  TreeComparison c;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    ++c.files_a;
    const fs::path other = b / fs::relative(entry.path(), a);
    if (!fs::exists(other)) {
      ++c.missing;
    } else if (FileBytes(entry.path()) != FileBytes(other)) {
      ++c.differing;
    }
  }
  for (const auto& entry : fs::recursive_directory_iterator(b))
    c.files_b += entry.is_regular_file();
  return c;
}

void Identity(const fs::path& root, int samples) {
  const fs::path dir = root / "identity";
  fs::remove_all(dir);
  const DatasetConfig config =
      LoadDatasetConfig(WriteConfig(dir, samples, 512, kSomeLabels).string());
  GenerateOptions options;
  options.progress = false;
  options.output_dir = (dir / "single").string();
  const GenerateResult single = GenerateDataset(config, options);
  std::vector<std::string> shard_dirs;
  double shard_seconds = 0;
  for (int k = 1; k <= 4; ++k) {
    options.output_dir = (dir / ("shard" + std::to_string(k))).string();
    options.shard = k;
    options.shard_count = 4;
    shard_seconds += GenerateDataset(config, options).seconds;
    shard_dirs.push_back(options.output_dir);
  }
  AssembleDataset(shard_dirs);
  const TreeComparison c = CompareTrees(dir / "single", shard_dirs.front());
  const bool same_manifest = FileBytes(dir / "single" / "manifest.jsonl") ==
                             FileBytes(fs::path(shard_dirs.front()) / "manifest.jsonl");
  const VerifyResult verified = VerifyDataset({shard_dirs.front(), 16, 1, 0});
  std::printf("\nidentity, %d samples at 512² with labels %s and noise:\n", samples, kSomeLabels);
  std::printf(
      "  single run %.1f s (%.2f samples/s); 4 shards %.1f s; files %zu vs %zu, "
      "%zu differing, %zu missing; manifests %s; verify (16 regenerated): %s\n",
      single.seconds,
      samples / single.seconds,
      shard_seconds,
      c.files_a,
      c.files_b,
      c.differing,
      c.missing,
      same_manifest ? "identical" : "DIFFER",
      verified.Ok() ? "ok" : verified.problems.front().c_str());
  std::fflush(stdout);
  fs::remove_all(dir);
}

int Main(int argc, char** argv) {
  int samples = 64, identity = 0, long_run = 0;
  std::vector<int> sizes = {512, 1024};
  fs::path root = fs::temp_directory_path() / "celestim_dataset_bench";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--samples") samples = std::stoi(value);
    if (flag == "--identity") identity = std::stoi(value);
    if (flag == "--long") long_run = std::stoi(value);
    if (flag == "--keep") root = value;
    if (flag == "--sizes") {
      sizes.clear();
      std::stringstream list(value);
      for (std::string s; std::getline(list, s, ',');) sizes.push_back(std::stoi(s));
    }
  }
  std::printf("celestim %s, %u hardware threads; all labels + noise; RSS in MiB\n\n",
              SoftwareVersion().c_str(),
              std::thread::hardware_concurrency());
  std::printf(
      "| image | threads | samples | samples/s | RSS loaded | RSS n/8 | RSS n/4 | RSS n/2 | RSS n "
      "| peak | MiB/sample |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const int size : sizes) {
    if (size <= 0) continue;
    const int n = size > 512 ? std::max(8, samples / 4) : samples;
    for (const ParallelMode mode : {ParallelMode::kSamples, ParallelMode::kTiles})
      InChild([&] { RunRow(root, n, size, mode); });
  }
  if (long_run > 0) InChild([&] { RunRow(root, long_run, 512, ParallelMode::kSamples); });
  if (identity > 0) InChild([&] { Identity(root, identity); });
  return 0;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) { return celestim::Main(argc, argv); }
