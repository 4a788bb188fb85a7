// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/sample_layout.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"

namespace celestim {
namespace fs = std::filesystem;

std::string SampleName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu", index);
  return name;
}

namespace {

std::string PathSafe(const std::string& name) {
  std::string safe = name;
  for (char& c : safe) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  }
  return safe.empty() ? "body" : safe;
}

}  // namespace

std::string LabelFolder(const std::string& key) {
  const auto slash = key.find('/');
  if (slash == std::string::npos) return key;
  return key.substr(0, slash) + "/" + PathSafe(key.substr(slash + 1));
}

std::vector<std::string> SampleFiles::All() const {
  std::vector<std::string> all;
  for (const std::string* f : {&image_png, &radiance_tiff, &electrons_tiff, &l1_json}) {
    if (!f->empty()) all.push_back(*f);
  }
  for (const auto& [key, path] : labels) all.push_back(path);
  return all;
}

nlohmann::json ManifestLine(std::size_t index,
                            const SampleFiles& files,
                            const std::string& dataset_dir) {
  const fs::path root = fs::absolute(dataset_dir).lexically_normal();
  auto relative = [&](const std::string& path) {
    return fs::absolute(path).lexically_normal().lexically_relative(root).generic_string();
  };
  nlohmann::json line = {{"sample", index}};
  if (!files.image_png.empty()) line["image_png"] = relative(files.image_png);
  if (!files.radiance_tiff.empty()) line["radiance_tiff"] = relative(files.radiance_tiff);
  if (!files.electrons_tiff.empty()) line["electrons_tiff"] = relative(files.electrons_tiff);
  if (!files.l1_json.empty()) line["l1"] = relative(files.l1_json);
  if (!files.labels.empty()) {
    nlohmann::json labels = nlohmann::json::object();
    for (const auto& [key, path] : files.labels) labels[key] = relative(path);
    line["labels"] = labels;
  }
  return line;
}

namespace {

// The last `depth` components of a path.
fs::path Tail(const fs::path& path, std::size_t depth) {
  std::vector<fs::path> parts(path.begin(), path.end());
  fs::path tail;
  for (std::size_t i = parts.size() - std::min(depth, parts.size()); i < parts.size(); ++i) {
    tail /= parts[i];
  }
  return tail;
}

std::string ResolveInDataset(const fs::path& dataset,
                             const std::string& recorded,
                             std::size_t depth) {
  if (fs::path(recorded).is_relative()) return (dataset / recorded).string();
  const fs::path candidate = dataset / Tail(recorded, depth);
  if (fs::exists(candidate) || !fs::exists(recorded)) return candidate.string();
  return recorded;
}

ManifestSample ParseManifestLine(const nlohmann::json& line,
                                 const std::string& source,
                                 const fs::path& dataset) {
  const JsonReader reader(line, source);
  const JsonReader sample_field = reader.Child("sample");
  if (!sample_field.value().is_number_unsigned()) sample_field.Fail("expected a sample index");
  ManifestSample sample;
  sample.sample = sample_field.value().get<std::size_t>();
  // Older manifests wrote absolute paths DATASET/<folder>/<file>: two components.
  const auto path = [&](const char* key) {
    return reader.Has(key) ? ResolveInDataset(dataset, reader.String(key), 2) : std::string();
  };
  sample.files.image_png = path("image_png");
  sample.files.radiance_tiff = path("radiance_tiff");
  sample.files.electrons_tiff = path("electrons_tiff");
  sample.files.l1_json = path("l1");
  if (const auto labels = reader.OptionalChild("labels")) {
    for (const auto& [key, value] : labels->value().items()) {
      // DATASET/labels/<key's folders>/<file>.
      const std::size_t depth =
          3 + static_cast<std::size_t>(std::count(key.begin(), key.end(), '/'));
      sample.files.labels[key] = ResolveInDataset(dataset, labels->String(key), depth);
    }
  }
  if (sample.Image().empty()) {
    reader.Fail("the sample has no image (image_png, radiance_tiff or electrons_tiff)");
  }
  return sample;
}

}  // namespace

const std::string& ManifestSample::Image() const {
  if (!files.image_png.empty()) return files.image_png;
  if (!files.radiance_tiff.empty()) return files.radiance_tiff;
  return files.electrons_tiff;
}

bool HasManifest(const std::string& dir) {
  return fs::is_regular_file(fs::path(dir) / "manifest.jsonl");
}

std::vector<ManifestSample> ReadManifest(const std::string& dataset_dir) {
  const fs::path dataset(dataset_dir);
  const fs::path manifest = dataset / "manifest.jsonl";
  std::ifstream in(manifest);
  if (!in) throw InputError(manifest.string() + ": cannot open file");
  std::vector<ManifestSample> samples;
  std::string text;
  for (std::size_t line_number = 1; std::getline(in, text); ++line_number) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string source = manifest.string() + ":" + std::to_string(line_number);
    samples.push_back(ParseManifestLine(ParseJsonText(text, source), source, dataset));
  }
  return samples;
}

void WriteManifest(const std::string& dataset_dir, const std::vector<nlohmann::json>& lines) {
  std::string text;
  for (const nlohmann::json& line : lines) {
    text += line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  }
  WriteTextAtomically((fs::path(dataset_dir) / "manifest.jsonl").string(), text);
}

std::string Fingerprint(const std::string& text) {
  std::uint64_t hash = 1469598103934665603ull;
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char out[32];
  std::snprintf(out, sizeof(out), "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return out;
}

std::size_t RemoveStaleTemporaries(const std::string& dataset_dir) {
  std::error_code error;
  if (!fs::is_directory(dataset_dir, error)) return 0;
  std::size_t removed = 0;
  for (auto it = fs::recursive_directory_iterator(dataset_dir, error);
       !error && it != fs::recursive_directory_iterator();
       it.increment(error)) {
    const std::string name = it->path().filename().string();
    const auto at = name.rfind(".tmp-");
    if (at == std::string::npos || !it->is_regular_file()) continue;
    const std::string pid_text = name.substr(at + 5);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    // kill(pid, 0) fails with ESRCH when no such process exists; our own pid cannot be writing
    // yet (the run has not started).
    const bool owner_alive =
        pid != ::getpid() && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (owner_alive) continue;
    std::error_code ignored;
    if (fs::remove(it->path(), ignored)) ++removed;
  }
  return removed;
}

}  // namespace celestim
