// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/assemble.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/random.h"
#include "dataset/generator.h"
#include "noise/histogram_plot.h"
#include "noise/parameter_sampling.h"

#ifndef CELESTIM_VERSION
#define CELESTIM_VERSION "unknown"
#endif
#ifndef CELESTIM_GIT_DESCRIBE
#define CELESTIM_GIT_DESCRIBE ""
#endif

namespace celestim {
namespace {

namespace fs = std::filesystem;

constexpr int kHistogramBins = 20;
constexpr std::size_t kListedIndices = 10;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool SameBytes(const fs::path& a, const fs::path& b) {
  if (fs::file_size(a) != fs::file_size(b)) return false;
  return ReadText(a) == ReadText(b);
}

std::string ListIndices(const std::vector<std::size_t>& indices) {
  std::string text;
  for (std::size_t k = 0; k < std::min(indices.size(), kListedIndices); ++k)
    text += (k ? ", " : "") + std::to_string(indices[k]);
  if (indices.size() > kListedIndices) text += ", …";
  return text;
}

// A file of another shard directory into the destination: a hard link (same bytes, no copy),
// else an atomic copy.
void BringFile(const fs::path& from, const fs::path& to) {
  if (fs::exists(to)) {
    if (!SameBytes(from, to)) throw InputError(to.string() + ": differs from " + from.string());
    return;
  }
  fs::create_directories(to.parent_path());
  std::error_code error;
  fs::create_hard_link(from, to, error);
  if (!error) return;
  const std::string text = ReadText(from);
  WriteFileAtomically(to.string(), std::vector<unsigned char>(text.begin(), text.end()));
}

std::size_t RemoveAllTemporaries(const fs::path& dir) {
  std::vector<fs::path> stale;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() &&
        entry.path().filename().string().find(".tmp-") != std::string::npos)
      stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) fs::remove(p);
  return stale.size();
}

std::size_t NumSamplesOf(const nlohmann::json& record, const std::string& path) {
  const JsonReader root(record, path);
  return static_cast<std::size_t>(root.Child("config").Int("samples"));
}

// ---- labels.csv --------------------------------------------------------------------------

std::string Csv(const nlohmann::json& value) {
  if (value.is_null()) return "";
  if (value.is_boolean()) return value.get<bool>() ? "1" : "0";
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  if (value.is_number()) return fmt::format("{}", value.get<double>());
  return value.dump();
}

std::string CsvSummary(const fs::path& dir, const std::vector<nlohmann::json>& lines) {
  const bool with_l1 = !lines.empty() && lines.front().contains("l1");
  std::string text =
      "sample,image,range_m,phase_deg,roll_deg,camera_x_m,camera_y_m,camera_z_m,sun_x,sun_y,sun_z";
  if (with_l1) {
    text +=
        ",cob_u_px,cob_v_px,cof_u_px,cof_v_px,cof_visible,bbox_lit_u_px,bbox_lit_v_px,"
        "bbox_lit_width_px,bbox_lit_height_px,pixels_lit,phase_angle_l1_deg";
  }
  text += "\n";
  for (const nlohmann::json& line : lines) {
    const nlohmann::json& v = line["viewpoint"];
    text += fmt::format("{},{},{},{},{}",
                        Csv(line["sample"]),
                        line.value("image_png", ""),
                        Csv(v["range_m"]),
                        Csv(v["phase_deg"]),
                        Csv(v["roll_deg"]));
    for (int k = 0; k < 3; ++k) text += "," + Csv(v["camera_position_m"][k]);
    for (int k = 0; k < 3; ++k) text += "," + Csv(v["sun_direction"][k]);
    if (with_l1) {
      const nlohmann::json l1 = ParseJsonFile((dir / line["l1"].get<std::string>()).string());
      const nlohmann::json& body = l1["bodies"][0];
      const nlohmann::json& cob = l1["centre_of_brightness_px"];
      const nlohmann::json& cof = body["centre_of_figure_px"];
      const nlohmann::json& box = body["bbox_lit_px"];
      text += "," + Csv(cob.is_null() ? cob : cob[0]) + "," + Csv(cob.is_null() ? cob : cob[1]);
      text += "," + Csv(cof.is_null() ? cof : cof[0]) + "," + Csv(cof.is_null() ? cof : cof[1]);
      text += "," + Csv(body["centre_of_figure_visible"]);
      for (int k = 0; k < 4; ++k) text += "," + Csv(box.is_null() ? box : box[k]);
      text += "," + Csv(body["pixels_lit"]) + "," + Csv(body["phase_angle"]["deg"]);
    }
    text += "\n";
  }
  return text;
}

// ---- Card --------------------------------------------------------------------------------

struct ParameterValues {
  std::vector<double> numbers;
  std::map<std::string, std::size_t> categories;  // non-numeric draws (choices)
};

std::string FileNameOf(const std::string& path) {
  std::string name;
  for (const char c : path)
    name += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  while (name.starts_with("_")) name.erase(0, 1);
  return name.empty() ? "parameter" : name;
}

cv::Mat PlotValueHistogram(const std::string& title, const std::vector<double>& values) {
  const int width = 720, height = 420, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat plot(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const double lo = *lo_it, hi = *hi_it;
  const double span = hi > lo ? hi - lo : 1.0;
  std::vector<std::size_t> counts(kHistogramBins, 0);
  for (const double v : values) {
    const int bin =
        std::min(kHistogramBins - 1, static_cast<int>((v - lo) / span * kHistogramBins));
    ++counts[bin];
  }
  const std::size_t peak = *std::max_element(counts.begin(), counts.end());
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  for (int b = 0; b < kHistogramBins; ++b) {
    const int x0 = left + plot_w * b / kHistogramBins,
              x1 = left + plot_w * (b + 1) / kHistogramBins;
    const int bar = static_cast<int>(static_cast<double>(plot_h) * counts[b] / peak);
    cv::rectangle(plot,
                  {x0 + 1, top + plot_h - bar},
                  {x1 - 1, top + plot_h},
                  cv::Scalar(200, 140, 60),
                  cv::FILLED);
  }
  cv::rectangle(plot, {left, top}, {left + plot_w, top + plot_h}, cv::Scalar(0, 0, 0), 1);
  const auto text = [&](const std::string& s, cv::Point at, double scale) {
    cv::putText(plot, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  text(title + fmt::format("  (n = {})", values.size()), {left, 25}, 0.55);
  text(fmt::format("{:.6g}", lo), {left - 10, height - bottom + 20}, 0.45);
  text(fmt::format("{:.6g}", hi), {left + plot_w - 60, height - bottom + 20}, 0.45);
  text(fmt::format("{}", peak), {5, top + 12}, 0.45);
  text("0", {left - 20, top + plot_h}, 0.45);
  text("samples per bin", {5, height - 15}, 0.45);
  return plot;
}

void WriteCard(const fs::path& dir,
               const nlohmann::json& record,
               const std::vector<nlohmann::json>& lines) {
  std::map<std::string, ParameterValues> parameters;
  std::size_t s2_outputs = 0, s2_skipped = 0;
  for (const nlohmann::json& line : lines) {
    // The viewpoint as made ("view:…"), drawn or not, beside the drawn values by JSON path.
    for (const char* key : {"range_m", "phase_deg", "roll_deg"})
      parameters[std::string("view:") + key].numbers.push_back(
          line["viewpoint"][key].get<double>());
    for (const auto& [path, value] : line["parameters"].items()) {
      if (value.is_number()) {
        parameters[path].numbers.push_back(value.get<double>());
      } else {
        ++parameters[path].categories[value.dump()];
      }
    }
    if (line.contains("s2")) s2_outputs += line["s2"].size();
    s2_skipped += line.contains("s2_skipped");
  }
  nlohmann::json stats = nlohmann::json::object();
  std::string table;
  for (const auto& [path, values] : parameters) {
    nlohmann::json entry;
    if (!values.numbers.empty()) {
      const auto [lo, hi] = std::minmax_element(values.numbers.begin(), values.numbers.end());
      double sum = 0;
      for (const double v : values.numbers) sum += v;
      const std::string png = "histograms/" + FileNameOf(path) + ".png";
      entry = {{"count", values.numbers.size()},
               {"min", *lo},
               {"max", *hi},
               {"mean", sum / values.numbers.size()},
               {"histogram", png}};
      WriteHistogramPlot((dir / "card" / png).string(), PlotValueHistogram(path, values.numbers));
      table += fmt::format("| `{}` | {} | {:.6g} | {:.6g} | {:.6g} | ![]({}) |\n",
                           path,
                           values.numbers.size(),
                           *lo,
                           *hi,
                           sum / values.numbers.size(),
                           png);
    }
    if (!values.categories.empty()) entry["categories"] = values.categories;
    stats[path] = entry;
  }
  const nlohmann::json& config = record["config"];
  const nlohmann::json card = {
      {"format", "celestim.dataset.card/1"},
      {"software", {{"name", "celestim"}, {"version", SoftwareVersion()}}},
      {"seed", config.value("seed", nlohmann::json(0))},
      {"counts",
       {{"samples", lines.size()}, {"s2_outputs", s2_outputs}, {"s2_skipped_empty", s2_skipped}}},
      {"labels", config.value("labels", nlohmann::json::array())},
      {"parameters", stats},
      {"config", config}};
  WriteTextAtomically((dir / "card" / "dataset_card.json").string(), card.dump(2) + "\n");
  std::string readme = fmt::format(
      "# Dataset card\n\n"
      "- software: celestim {}\n- master seed: {}\n- samples: {}\n- post-processed outputs: {} "
      "({} samples without a body left out)\n- labels: {}\n\n"
      "Every sample i is drawn from streams keyed by (master seed, i) only; `celestim dataset "
      "verify` regenerates samples and compares bytes.\n\n"
      "## Drawn parameters\n\n| parameter | n | min | max | mean | histogram "
      "|\n|---|---|---|---|---|---|\n{}\n"
      "## Config\n\n```json\n{}\n```\n",
      SoftwareVersion(),
      card["seed"].dump(),
      lines.size(),
      s2_outputs,
      s2_skipped,
      card["labels"].dump(),
      table,
      config.dump(2));
  WriteTextAtomically((dir / "card" / "README.md").string(), readme);
}

}  // namespace

std::string SoftwareVersion() {
  const std::string describe = CELESTIM_GIT_DESCRIBE;
  return describe.empty() ? CELESTIM_VERSION
                          : std::string(CELESTIM_VERSION) + " (" + describe + ")";
}

MergeResult AssembleDataset(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw InputError("dataset merge: no directory given");
  const fs::path dest(dirs.front());
  const std::string record_text = ReadText(dest / "dataset.json");
  for (std::size_t d = 1; d < dirs.size(); ++d) {
    if (ReadText(fs::path(dirs[d]) / "dataset.json") != record_text) {
      throw InputError(dirs[d] + "/dataset.json: another dataset than " + dest.string() +
                       " (the configs differ)");
    }
  }
  const nlohmann::json record = ParseJsonText(record_text, (dest / "dataset.json").string());
  const std::size_t n = NumSamplesOf(record, (dest / "dataset.json").string());

  MergeResult result;
  result.samples = n;
  std::vector<std::size_t> gaps, conflicts;
  std::vector<std::size_t> owner(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    bool found = false;
    for (std::size_t d = 0; d < dirs.size(); ++d) {
      const fs::path fragment = fs::path(dirs[d]) / FragmentPath(i);
      if (!fs::exists(fragment)) continue;
      if (!found) {
        owner[i] = d;
        found = true;
      } else if (SameBytes(fs::path(dirs[owner[i]]) / FragmentPath(i), fragment)) {
        ++result.identical_duplicates;
      } else {
        conflicts.push_back(i);
      }
    }
    if (!found) gaps.push_back(i);
  }
  if (!gaps.empty()) {
    throw InputError(
        fmt::format("dataset merge: {} of {} samples missing (samples {}): rerun the "
                    "shards that made them",
                    gaps.size(),
                    n,
                    ListIndices(gaps)));
  }
  if (!conflicts.empty()) {
    throw InputError(
        fmt::format("dataset merge: {} samples are in several directories with "
                    "different contents (samples {})",
                    conflicts.size(),
                    ListIndices(conflicts)));
  }
  std::vector<nlohmann::json> lines;
  std::string manifest;
  for (std::size_t i = 0; i < n; ++i) {
    const fs::path from = fs::path(dirs[owner[i]]);
    const std::string text = ReadText(from / FragmentPath(i));
    nlohmann::json line = ParseJsonText(text, (from / FragmentPath(i)).string());
    if (owner[i] != 0) {
      for (const std::string& f : FilesOfManifestLine(line)) BringFile(from / f, dest / f);
      BringFile(from / FragmentPath(i), dest / FragmentPath(i));
      ++result.linked_samples;
    }
    for (const std::string& f : FilesOfManifestLine(line)) {
      if (!fs::exists(dest / f))
        throw InputError((dest / f).string() + ": listed for sample " + std::to_string(i) +
                         " but missing");
    }
    manifest += text;
    lines.push_back(std::move(line));
  }
  result.removed_temporaries = RemoveAllTemporaries(dest);
  WriteTextAtomically((dest / "manifest.jsonl").string(), manifest);
  WriteTextAtomically((dest / "labels.csv").string(), CsvSummary(dest, lines));
  WriteCard(dest, record, lines);
  return result;
}

VerifyResult VerifyDataset(const VerifyOptions& options) {
  const fs::path dir(options.dir);
  VerifyResult result;
  const DatasetConfig config = ReadDatasetRecord(options.dir, true);
  result.samples = config.num_samples;
  auto problem = [&](std::string text) {
    if (result.problems.size() < 50) result.problems.push_back(std::move(text));
  };
  std::ifstream in(dir / "manifest.jsonl");
  if (!in)
    throw InputError((dir / "manifest.jsonl").string() + ": cannot open file (run merge first)");
  std::string text;
  std::size_t expected = 0;
  std::set<std::size_t> seen;
  while (std::getline(in, text)) {
    const nlohmann::json line = ParseJsonText(text, (dir / "manifest.jsonl").string());
    const std::size_t index = line.at("sample").get<std::size_t>();
    if (!seen.insert(index).second) problem(fmt::format("sample {} is listed twice", index));
    if (index != expected) problem(fmt::format("line {} holds sample {}", expected + 1, index));
    ++expected;
    const fs::path fragment = dir / FragmentPath(index);
    if (!fs::exists(fragment) || ReadText(fragment) != text + "\n")
      problem(
          fmt::format("sample {}: {} differs from its manifest line", index, FragmentPath(index)));
    for (const std::string& f : FilesOfManifestLine(line)) {
      if (!fs::exists(dir / f)) problem(fmt::format("sample {}: {} missing", index, f));
    }
  }
  if (expected != config.num_samples)
    problem(
        fmt::format("manifest lists {} samples, the dataset has {}", expected, config.num_samples));
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos)
      problem("temporary file left: " + fs::relative(entry.path(), dir).string());
  }

  // A random subset, regenerated from the config alone.
  std::vector<std::size_t> order(config.num_samples);
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  SampleStream stream(options.seed, config.num_samples, StableHash("celestim.dataset.verify"));
  const std::size_t count = std::min(options.count, order.size());
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t pick = k + static_cast<std::size_t>(stream.Next() * (order.size() - k));
    std::swap(order[k], order[std::min(pick, order.size() - 1)]);
  }
  std::string scratch_template = (fs::temp_directory_path() / "celestim-verify-XXXXXX").string();
  if (!mkdtemp(scratch_template.data()))
    throw InputError("dataset verify: cannot create a temporary directory");
  const fs::path scratch(scratch_template);
  try {
    const int threads = options.num_threads > 0 ? options.num_threads : 0;
    SampleGenerator generator(config, threads);
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = order[k];
      result.regenerated.push_back(i);
      const nlohmann::json line = generator.Generate(i, scratch.string());
      std::vector<std::string> files = FilesOfManifestLine(line);
      files.push_back(FragmentPath(i));
      for (const std::string& f : files) {
        if (!fs::exists(dir / f) || !SameBytes(dir / f, scratch / f))
          problem(fmt::format("sample {}: {} differs from its regeneration", i, f));
      }
    }
  } catch (...) {
    fs::remove_all(scratch);
    throw;
  }
  fs::remove_all(scratch);
  std::sort(result.regenerated.begin(), result.regenerated.end());
  return result;
}

}  // namespace celestim
