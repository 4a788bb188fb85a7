// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "postproc/runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/progress.h"
#include "core/sample_layout.h"
#include "postproc/labels.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRunFormat = "celestim.postproc.run/1";
constexpr int kMaxRepeat = 100000;

// One input sample: its image, L1 record and label maps (key → path and the folder under
// labels/ that the output mirrors).
struct InputSample {
  std::uint64_t sample = 0;
  std::string image;
  std::string l1;
  std::map<std::string, std::pair<std::string, std::string>> labels;
};

std::string FindImageIn(const fs::path& dir, const std::string& stem) {
  for (const char* ext : {".png", ".tiff", ".tif"}) {
    const fs::path candidate = dir / (stem + ext);
    if (fs::exists(candidate)) return candidate.string();
  }
  throw InputError(dir.string() + ": no image " + stem + ".png, .tiff or .tif");
}

// The output mirrors the input's label key as its folder: labels/KEY/NNNNNN.*.
void AddLabel(InputSample& sample, const std::string& key, const fs::path& path) {
  sample.labels[key] = {path.string(), LabelFolder(key)};
}

std::vector<InputSample> ReadManifestSamples(const fs::path& dataset) {
  std::vector<InputSample> samples;
  for (const ManifestSample& line : ReadManifest(dataset.string())) {
    InputSample sample;
    sample.sample = line.sample;
    sample.image = line.Image();
    sample.l1 = line.files.l1_json;
    for (const auto& [key, path] : line.files.labels) AddLabel(sample, key, path);
    samples.push_back(std::move(sample));
  }
  return samples;
}

// Without a manifest: img/NNNNNN.*, labels/KEY/NNNNNN.*, l1/NNNNNN.json.
std::vector<InputSample> ScanDataset(const fs::path& dataset) {
  const fs::path img = dataset / "img";
  if (!fs::is_directory(img)) {
    throw InputError(dataset.string() + ": not a celestim dataset (no manifest.jsonl, no img/)");
  }
  std::map<std::string, InputSample> by_stem;
  for (const auto& entry : fs::directory_iterator(img)) {
    const std::string stem = entry.path().stem().string();
    if (!entry.is_regular_file() || stem.empty() ||
        stem.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    InputSample& sample = by_stem[stem];
    sample.sample = std::stoull(stem);
    sample.image = entry.path().string();
    const fs::path l1 = dataset / "l1" / (stem + ".json");
    if (fs::exists(l1)) sample.l1 = l1.string();
  }
  const fs::path labels = dataset / "labels";
  if (fs::is_directory(labels)) {
    for (const auto& entry : fs::recursive_directory_iterator(labels)) {
      const auto it = by_stem.find(entry.path().stem().string());
      if (!entry.is_regular_file() || it == by_stem.end()) continue;
      AddLabel(it->second,
               fs::relative(entry.path().parent_path(), labels).generic_string(),
               entry.path());
    }
  }
  std::vector<InputSample> samples;
  for (auto& [stem, sample] : by_stem) samples.push_back(std::move(sample));
  return samples;
}

// The output keeps the input's file format: PNG for PNG inputs, TIFF (float32 or integer)
// for TIFF inputs.
std::string OutputExtension(const std::string& input_path) {
  return fs::path(input_path).extension() == ".png" ? ".png" : ".tiff";
}

void WriteImage(const std::string& path, const cv::Mat& image) {
  if (path.ends_with(".png")) {
    if (image.type() != CV_8UC1 && image.type() != CV_16UC1) {
      throw InputError(path + ": PNG output needs an 8/16-bit single-channel image");
    }
    WritePng(path, image);
  } else if (image.depth() == CV_32F) {
    WriteFloatTiff(path, image);
  } else {
    std::vector<unsigned char> bytes;
    if (!cv::imencode(".tiff", image, bytes)) throw InputError(path + ": cannot encode as TIFF");
    WriteFileAtomically(path, bytes);
  }
}

cv::Mat ReadSizedMap(const std::string& path, const cv::Size& size) {
  cv::Mat map = ReadImage(path);
  if (map.size() != size) {
    throw InputError(path + ": label map is " + std::to_string(map.cols) + " × " +
                     std::to_string(map.rows) + " px, its image " + std::to_string(size.width) +
                     " × " + std::to_string(size.height));
  }
  return map;
}

// The outputs of sample j (the map extensions follow the input files').
PostprocSampleFiles OutputFiles(const fs::path& out, const InputSample& input, std::size_t index) {
  const std::string name = SampleName(index);
  PostprocSampleFiles files;
  files.image = (out / "img" / (name + OutputExtension(input.image))).string();
  files.transform_json = (out / "transform" / (name + ".json")).string();
  if (!input.l1.empty()) files.labels_json = (out / "l1_s2" / (name + ".json")).string();
  for (const auto& [key, source] : input.labels) {
    files.labels[key] =
        (out / "labels" / source.second / (name + OutputExtension(source.first))).string();
  }
  return files;
}

bool AllExist(const PostprocSampleFiles& files) {
  const std::vector<std::string> all = files.All();
  return std::all_of(all.begin(), all.end(), [](const std::string& f) { return fs::exists(f); });
}

nlohmann::json RunRecord(const PostprocOptions& options, const PostprocRunResult* result) {
  nlohmann::json record = {{"format", kRunFormat},
                           {"input_dir", options.input_dir},
                           {"options", PostprocOptionsToJson(options)}};
  if (!result) {
    record["complete"] = false;
    return record;
  }
  record["complete"] = true;
  record["inputs"] = result->inputs;
  record["samples"] = result->samples.size();
  record["map_policies"] = result->map_policies;
  nlohmann::json skipped = nlohmann::json::array();
  for (const SkippedInput& s : result->skipped) {
    skipped.push_back(
        {{"source_sample", s.source_sample}, {"image", s.image}, {"reason", s.reason}});
  }
  record["skipped"] = skipped;
  return record;
}

// A resumed run must continue the same run.
void CheckResumable(const PostprocOptions& options, const fs::path& record_path) {
  if (!fs::exists(record_path)) return;
  const nlohmann::json record = ParseJsonFile(record_path.string());
  if (!record.contains("options") || record["options"] != PostprocOptionsToJson(options)) {
    throw InputError(record_path.string() +
                     ": the output was made with other postproc options; resume needs the same "
                     "options (or use a new output directory)");
  }
}

void WriteManifest(const fs::path& out, const std::vector<PostprocSampleResult>& samples) {
  std::string text;
  for (const PostprocSampleResult& s : samples) {
    nlohmann::json line = {{"sample", s.index},
                           {"source_sample", s.source_sample},
                           {"repeat", s.repeat},
                           {"source_image", s.source_image},
                           {"transform", s.files.transform_json}};
    line[s.files.image.ends_with(".png") ? "image_png" : "image_tiff"] = s.files.image;
    if (!s.files.labels_json.empty()) line["l1_s2"] = s.files.labels_json;
    if (!s.files.labels.empty()) line["labels"] = s.files.labels;
    text += line.dump() + "\n";
  }
  WriteTextAtomically((out / "manifest.jsonl").string(), text);
}

// Everything read from one input sample that the K repeats share.
struct LoadedInput {
  cv::Mat image;
  BodyDetection detection;
  std::optional<PointLabels> labels_s0;
  std::map<std::string, cv::Mat> maps;
  std::map<std::string, MapPolicy> policies;
  cv::Mat coverage;
};

LoadedInput LoadInput(const InputSample& input,
                      const PostprocOptions& options,
                      PipelineWorkspace& workspace) {
  LoadedInput loaded;
  loaded.image = ReadImage(input.image);
  try {
    loaded.detection = DetectBody(loaded.image, options.pipeline, workspace);
  } catch (const InputError& e) {
    throw InputError(input.image + ": " + e.what());
  }
  if (loaded.detection.Empty()) return loaded;
  if (!input.l1.empty()) {
    loaded.labels_s0 =
        ReadL1PointLabels(ParseJsonFile(input.l1), input.l1, loaded.detection.blobs.cob_px);
  }
  for (const auto& [key, source] : input.labels) {
    cv::Mat map = ReadSizedMap(source.first, loaded.image.size());
    loaded.policies[key] = MapPolicyFor(key, map, options.float_map_interpolation);
    loaded.maps[key] = std::move(map);
  }
  loaded.coverage = BodyCoverage(loaded.maps);
  return loaded;
}

void WriteRepeat(const LoadedInput& input,
                 const PostprocTransform& transform,
                 const PostprocSampleFiles& files,
                 PipelineWorkspace& workspace) {
  cv::Mat s2;
  TransformImage(input.image, transform, workspace, s2);
  WriteImage(files.image, s2);
  for (const auto& [key, map] : input.maps) {
    TransformLabelMap(map, input.coverage, transform, input.policies.at(key), workspace, s2);
    WriteImage(files.labels.at(key), s2);
  }
  if (input.labels_s0) {
    WriteTextAtomically(
        files.labels_json,
        PointLabelsToJson(PointLabelsS0ToS2(*input.labels_s0, transform)).dump(2) + "\n");
  }
  WriteTextAtomically(files.transform_json, TransformToJson(transform).dump(2) + "\n");
}

}  // namespace

std::string EmptyImagePolicyName(EmptyImagePolicy policy) {
  return policy == EmptyImagePolicy::kSkip ? "skip" : "error";
}

EmptyImagePolicy ParseEmptyImagePolicy(const std::string& name, const std::string& field) {
  for (EmptyImagePolicy policy : {EmptyImagePolicy::kSkip, EmptyImagePolicy::kError}) {
    if (EmptyImagePolicyName(policy) == name) return policy;
  }
  throw InputError(field + ": unknown value '" + name + "' (expected skip, error)");
}

void PostprocOptions::Check() const {
  if (input_dir.empty()) throw InputError("postproc: input_dir: missing");
  if (output_dir.empty()) throw InputError("postproc: output_dir: missing");
  if (repeat < 1 || repeat > kMaxRepeat) {
    throw InputError("postproc: repeat: must be in [1, " + std::to_string(kMaxRepeat) + "]");
  }
  if (float_map_interpolation == Interpolation::kCubic) {
    throw InputError("postproc: float_map_interpolation: must be area, bilinear or nearest");
  }
  pipeline.Check();
}

std::vector<std::string> PostprocSampleFiles::All() const {
  std::vector<std::string> all = {image, transform_json};
  if (!labels_json.empty()) all.push_back(labels_json);
  for (const auto& [key, path] : labels) all.push_back(path);
  return all;
}

nlohmann::json PostprocOptionsToJson(const PostprocOptions& o) {
  const PipelineOptions& p = o.pipeline;
  return {
      {"output_size_px", {p.output_width_px, p.output_height_px}},
      {"repeat", o.repeat},
      {"seed", o.seed},
      {"image_dir", o.image_dir},
      {"threshold",
       {{"method", ThresholdMethodName(p.blobs.threshold_method)},
        {"value", p.blobs.fixed_threshold}}},
      {"num_blobs", p.blobs.num_blobs},
      {"connectivity", p.blobs.connectivity},
      {"min_blob_area_px", p.blobs.min_blob_area_px},
      {"gamma_policy", GammaPolicyName(p.gamma_policy)},
      {"box_margin", p.box_margin},
      {"padding", PaddingPolicyName(p.padding)},
      {"background", {{"mode", BackgroundModeName(p.background)}, {"value", p.background_value}}},
      {"image_interpolation", InterpolationName(p.image_interpolation)},
      {"float_map_interpolation", InterpolationName(o.float_map_interpolation)},
      {"on_empty", EmptyImagePolicyName(o.on_empty)},
  };
}

PostprocRunResult RunPostproc(const PostprocOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const fs::path in(options.input_dir), out(options.output_dir);
  if (!fs::is_directory(in)) throw InputError(options.input_dir + ": not a directory");
  std::error_code error;
  if (fs::exists(out) && fs::equivalent(in, out, error)) {
    throw InputError(options.output_dir + ": the output must not be the input dataset");
  }
  std::vector<InputSample> inputs =
      HasManifest(in.string()) ? ReadManifestSamples(in) : ScanDataset(in);
  std::set<std::uint64_t> seen;
  for (InputSample& input : inputs) {
    if (!seen.insert(input.sample).second) {
      throw InputError(options.input_dir + ": sample " + std::to_string(input.sample) +
                       " is listed twice");
    }
    if (!options.image_dir.empty()) {
      input.image = FindImageIn(options.image_dir, fs::path(input.image).stem().string());
    }
  }
  const fs::path record_path = out / "postproc_run.json";
  if (options.resume) CheckResumable(options, record_path);
  WriteTextAtomically(record_path.string(), RunRecord(options, nullptr).dump(2) + "\n");

  PostprocRunResult result;
  result.inputs = inputs.size();
  PipelineWorkspace workspace;
  ProgressBar progress("postproc", inputs.size(), options.progress && inputs.size() > 1);
  for (const InputSample& input : inputs) {
    std::vector<PostprocSampleResult> repeats;
    bool all_present = options.resume;
    for (int k = 0; k < options.repeat; ++k) {
      PostprocSampleResult r;
      r.index = static_cast<std::size_t>(input.sample) * options.repeat + k;
      r.source_sample = input.sample;
      r.repeat = k;
      r.source_image = input.image;
      r.files = OutputFiles(out, input, r.index);
      all_present = all_present && AllExist(r.files);
      repeats.push_back(std::move(r));
    }
    if (all_present) {
      for (PostprocSampleResult& r : repeats) {
        r.resumed = true;
        result.samples.push_back(std::move(r));
      }
      progress.Advance();
      continue;
    }
    const LoadedInput loaded = LoadInput(input, options, workspace);
    if (loaded.detection.Empty()) {
      const std::string reason = "no pixel above the threshold " +
                                 std::to_string(loaded.detection.threshold) + " (all background)";
      if (options.on_empty == EmptyImagePolicy::kError) {
        throw InputError(input.image + ": " + reason);
      }
      result.skipped.push_back({input.sample, input.image, reason});
      progress.Advance();
      continue;
    }
    for (const auto& [key, policy] : loaded.policies) {
      result.map_policies.emplace(key, DescribeMapPolicy(policy));
    }
    for (PostprocSampleResult& r : repeats) {
      const PostprocTransform transform =
          PlanTransform(loaded.detection, options.pipeline, {options.seed, input.sample, r.repeat});
      WriteRepeat(loaded, transform, r.files, workspace);
      result.samples.push_back(std::move(r));
    }
    progress.Advance();
  }
  progress.Finish();
  WriteManifest(out, result.samples);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteTextAtomically(record_path.string(), RunRecord(options, &result).dump(2) + "\n");
  return result;
}

}  // namespace celestim
