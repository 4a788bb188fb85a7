// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/generator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <list>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/model_generator.h"
#include "core/progress.h"
#include "core/render_job.h"
#include "core/sample_layout.h"
#include "dataset/assemble.h"
#include "noise/noise_pipeline.h"
#include "postproc/labels.h"
#include "render/film.h"
#include "render/job_runner.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRecordFormat = "celestim.dataset.record/1";
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// Renderers kept per thread for distinct materials (each holds its own BVH of the one mesh).
constexpr std::size_t kMaxRenderers = 4;

// Models whose radiance factor is the albedo times a function of the geometry alone: with no
// inter-reflection, rendering at albedo 1 and scaling the radiance gives the image of any albedo,
// so one renderer (one BVH) serves every drawn albedo.
bool AlbedoIsAFactor(const ReflectanceDesc& material, const SceneDesc& scene) {
  static const std::set<std::string> kLinear = {
      "lambert", "lommel_seeliger", "akimov", "linear_akimov", "lunar_lambert", "minnaert"};
  return scene.render.bounces == 0 && kLinear.count(material.model) &&
         material.parameters.count("albedo");
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void WriteMap(const std::string& path, const cv::Mat& map) {
  if (path.ends_with(".png")) {
    WritePng(path, map);
  } else {
    WriteFloatTiff(path, map);
  }
}

// "labels/depth_z/000003.tiff" → "s2/labels/depth_z/000012.tiff" for output sample j = 12.
std::string S2Path(const std::string& s0_relative, std::size_t j) {
  const fs::path p(s0_relative);
  return (fs::path("s2") / p.parent_path() / (SampleName(j) + p.extension().string()))
      .generic_string();
}

bool ReadLine(const fs::path& path, nlohmann::json& line) {
  std::ifstream in(path);
  if (!in) return false;
  std::string text;
  std::getline(in, text);
  try {
    line = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return line.is_object();
}

}  // namespace

ParallelMode ParseParallelMode(const std::string& name, const std::string& field) {
  if (name == "samples") return ParallelMode::kSamples;
  if (name == "tiles") return ParallelMode::kTiles;
  throw InputError(field + ": unknown value '" + name + "' (expected samples, tiles)");
}

std::pair<std::size_t, std::size_t> ShardRange(std::size_t n, int shard, int shard_count) {
  const auto k = static_cast<std::size_t>(shard), m = static_cast<std::size_t>(shard_count);
  return {n * (k - 1) / m, n * k / m};
}

std::pair<int, int> ParseShard(const std::string& text, const std::string& field) {
  int k = 0, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || n < 1 || k < 1 || k > n) {
    throw InputError(field + ": expected K/N with 1 ≤ K ≤ N, got '" + text + "'");
  }
  return {k, n};
}

std::string FragmentPath(std::size_t index) { return "manifest.d/" + SampleName(index) + ".json"; }

std::vector<std::string> FilesOfManifestLine(const nlohmann::json& line) {
  std::vector<std::string> files;
  for (const char* key :
       {"image_png", "radiance_tiff", "electrons_tiff", "l1", "noise", "transform", "l1_s2"}) {
    if (line.contains(key)) files.push_back(line[key].get<std::string>());
  }
  if (line.contains("labels")) {
    for (const auto& [key, path] : line["labels"].items()) files.push_back(path.get<std::string>());
  }
  if (line.contains("s2")) {
    for (const nlohmann::json& repeat : line["s2"]) {
      for (std::string& f : FilesOfManifestLine(repeat)) files.push_back(std::move(f));
    }
  }
  return files;
}

nlohmann::json DatasetRecord(const DatasetConfig& config) {
  return {{"format", kRecordFormat},
          {"source_file", fs::absolute(config.source_file).lexically_normal().string()},
          {"body_file", fs::absolute(config.body_file).lexically_normal().string()},
          {"config", config.document}};
}

DatasetConfig ReadDatasetRecord(const std::string& output_dir, bool build_mesh) {
  const std::string path = (fs::path(output_dir) / "dataset.json").string();
  const nlohmann::json record = ParseJsonFile(path);
  const JsonReader root(record, path);
  if (root.StringOr("format", "") != kRecordFormat)
    root.FailMember("format", std::string("expected ") + kRecordFormat);
  return ReadDatasetConfig(
      record.at("config"), root.String("source_file"), build_mesh, root.String("body_file"));
}

// ---- One sample ---------------------------------------------------------------------------

struct SampleGenerator::Impl {
  const DatasetConfig& config;
  int renderer_threads;
  std::list<std::pair<std::string, std::unique_ptr<Renderer>>> renderers;  // most recent first
  PipelineWorkspace workspace;

  Impl(const DatasetConfig& c, int threads) : config(c), renderer_threads(threads) {}

  Renderer& RendererFor(const BodyDesc& body) {
    const std::string key = BodyToJson(body).dump();
    for (auto it = renderers.begin(); it != renderers.end(); ++it) {
      if (it->first == key) {
        renderers.splice(renderers.begin(), renderers, it);
        return *renderers.front().second;
      }
    }
    auto renderer = std::make_unique<Renderer>(renderer_threads);
    AddBody(*renderer, config.geometry, body);
    renderers.emplace_front(key, std::move(renderer));
    if (renderers.size() > kMaxRenderers) renderers.pop_back();
    return *renderers.front().second;
  }

  RenderedFrame Render(const DatasetSample& s) {
    BodyDesc body = s.body;
    double factor = 1.0;
    if (AlbedoIsAFactor(body.material, s.scene)) {
      factor = body.material.Parameter("albedo");
      body.material.parameters["albedo"] = 1.0;
    }
    RenderedFrame frame = RendererFor(body).Render(s.scene, s.geometry);
    if (factor != 1.0) frame.radiance *= factor;
    return frame;
  }

  // The image written as img/…: quantised (through the sensor when there is one), then noise.
  cv::Mat Image(const DatasetSample& s,
                const RenderedFrame& frame,
                const std::string& noise_path,
                nlohmann::json& line,
                const fs::path& dir) {
    const SceneDesc& scene = s.scene;
    const Film film(scene);
    const cv::Mat electrons = film.Electrons(frame.radiance);
    const bool noise_sensor = s.noise && s.noise->options.sensor;
    if (noise_sensor && !scene.sensor) {
      throw InputError(config.source_file +
                       ": /noise/sensor needs electrons: give the scene a \"sensor\"");
    }
    cv::Mat image;
    if (!noise_sensor) {
      image = film.Digital(frame.radiance, electrons);
    }
    if (s.noise) {
      NoiseOutput noisy =
          ApplyNoise(noise_sensor ? electrons : image, s.noise->options, s.noise_seed);
      nlohmann::json record = NoiseRecordToJson(noisy.record);
      record["seed"] = s.noise_seed;
      record["options"] = NoiseOptionsToJson(s.noise->options);
      WriteTextAtomically((dir / noise_path).string(), record.dump(2) + "\n");
      line["noise"] = noise_path;
      image = std::move(noisy.image);
    }
    return image;
  }

  void PostProcess(const DatasetSample& s,
                   const cv::Mat& image,
                   const RenderedFrame& frame,
                   const SampleFiles& s0,
                   nlohmann::json& line,
                   const fs::path& dir) {
    const PipelineOptions& options = *config.postproc;
    const BodyDetection detection = DetectBody(image, options, workspace);
    if (detection.Empty()) {
      line["s2_skipped"] = "no pixel above the threshold (all background)";
      return;
    }
    std::map<std::string, cv::Mat> maps(frame.labels.begin(), frame.labels.end());
    const cv::Mat coverage = BodyCoverage(maps);
    std::optional<PointLabels> points;
    if (!frame.l1.is_null())
      points = ReadL1PointLabels(frame.l1, s0.l1_json, detection.blobs.cob_px);
    nlohmann::json repeats = nlohmann::json::array();
    cv::Mat out;
    for (int k = 0; k < config.postproc_repeat; ++k) {
      const std::size_t j = s.index * static_cast<std::size_t>(config.postproc_repeat) + k;
      const PostprocTransform transform = PlanTransform(detection, options, {s.seed, s.index, k});
      nlohmann::json r = {{"sample", j}, {"repeat", k}};
      r["image_png"] = S2Path("img/" + SampleName(s.index) + ".png", j);
      TransformImage(image, transform, workspace, out);
      WritePng((dir / r["image_png"].get<std::string>()).string(), out);
      nlohmann::json labels = nlohmann::json::object();
      for (const auto& [key, relative] : s0.labels) {
        const cv::Mat& map = maps.at(key);
        TransformLabelMap(
            map, coverage, transform, MapPolicyFor(key, map, Interpolation::kArea), workspace, out);
        labels[key] = S2Path(relative, j);
        WriteMap((dir / labels[key].get<std::string>()).string(), out);
      }
      if (!labels.empty()) r["labels"] = labels;
      if (points) {
        r["l1_s2"] = S2Path(s0.l1_json, j);
        WriteTextAtomically(
            (dir / r["l1_s2"].get<std::string>()).string(),
            PointLabelsToJson(PointLabelsS0ToS2(*points, transform)).dump(2) + "\n");
      }
      r["transform"] = (fs::path("s2/transform") / (SampleName(j) + ".json")).generic_string();
      WriteTextAtomically((dir / r["transform"].get<std::string>()).string(),
                          TransformToJson(transform).dump(2) + "\n");
      repeats.push_back(std::move(r));
    }
    line["s2"] = std::move(repeats);
  }

  nlohmann::json Generate(std::size_t index, const fs::path& dir) {
    const DatasetSample s = SampleDataset(config, index);
    RenderedFrame frame;
    try {
      frame = Render(s);
    } catch (const InputError& e) {
      throw InputError(config.source_file + ": sample " + std::to_string(index) + ": " + e.what());
    }
    RenderJob job;
    job.scene = s.scene;
    job.bodies = {s.body};
    const SampleFiles files = SampleOutputFiles(job, "", index);
    const bool write_s0 = !config.postproc || config.keep_s0;
    nlohmann::json line = {{"sample", index}, {"seed", s.seed}};
    const cv::Mat image = Image(s, frame, "noise/" + SampleName(index) + ".json", line, dir);
    if (write_s0) {
      if (!files.image_png.empty()) {
        WritePng((dir / files.image_png).string(), image);
        line["image_png"] = files.image_png;
      }
      if (!files.radiance_tiff.empty()) {
        WriteFloatTiff((dir / files.radiance_tiff).string(), frame.radiance);
        line["radiance_tiff"] = files.radiance_tiff;
      }
      nlohmann::json labels = nlohmann::json::object();
      for (const auto& [key, path] : files.labels) {
        WriteMap((dir / path).string(), frame.labels.at(key));
        labels[key] = path;
      }
      if (!labels.empty()) line["labels"] = labels;
    }
    if (!files.l1_json.empty()) {
      nlohmann::json l1 = frame.l1;
      l1["sample"] = index;
      WriteTextAtomically((dir / files.l1_json).string(), l1.dump(2) + "\n");
      line["l1"] = files.l1_json;
    }
    if (config.postproc) PostProcess(s, image, frame, files, line, dir);
    line["viewpoint"] = {{"range_m", s.range_m},
                         {"phase_deg", s.phase_rad * kRadToDeg},
                         {"roll_deg", s.roll_rad * kRadToDeg},
                         {"camera_position_m", Vec(s.geometry.camera.position_m)},
                         {"sun_direction", Vec(*s.geometry.sun.direction)}};
    const Eigen::Quaterniond& q = s.geometry.bodies[0].orientation;
    line["viewpoint"]["body_orientation"] = {q.w(), q.x(), q.y(), q.z()};
    nlohmann::json parameters = nlohmann::json::object();
    for (const SampledParameter& p : s.sampled) parameters[p.path] = p.value;
    line["parameters"] = parameters;
    WriteTextAtomically((dir / FragmentPath(index)).string(), line.dump() + "\n");
    return line;
  }
};

SampleGenerator::SampleGenerator(const DatasetConfig& config, int renderer_threads)
    : impl_(std::make_unique<Impl>(config, renderer_threads)) {
  if (!config.geometry.mesh) throw std::logic_error("SampleGenerator: the config has no mesh");
}
SampleGenerator::~SampleGenerator() = default;

nlohmann::json SampleGenerator::Generate(std::size_t index, const std::string& output_dir) {
  return impl_->Generate(index, output_dir);
}

// ---- A run --------------------------------------------------------------------------------

namespace {

// "000123.png.tmp-77" → 123 (the sample index; S2 files are numbered by output sample).
std::optional<std::size_t> SampleOfTemporary(const fs::path& dir,
                                             const fs::path& file,
                                             int repeat) {
  const std::string name = file.filename().string();
  if (name.find(".tmp-") == std::string::npos) return std::nullopt;
  std::size_t digits = 0;
  while (digits < name.size() && std::isdigit(static_cast<unsigned char>(name[digits]))) ++digits;
  if (digits == 0) return std::nullopt;
  std::size_t number = std::stoull(name.substr(0, digits));
  const std::string relative = fs::relative(file, dir).generic_string();
  if (relative.starts_with("s2/")) number /= static_cast<std::size_t>(repeat);
  return number;
}

// Temporary files a killed run of these samples left (their writer died between write and
// rename); other shards' temporaries are theirs to remove.
std::size_t RemoveStaleTemporaries(const fs::path& dir,
                                   std::size_t first,
                                   std::size_t end,
                                   int repeat) {
  std::size_t removed = 0;
  if (!fs::is_directory(dir)) return 0;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const auto sample = SampleOfTemporary(dir, entry.path(), repeat);
    if (sample && *sample >= first && *sample < end) stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) removed += fs::remove(p);
  return removed;
}

bool SampleComplete(const fs::path& dir, std::size_t index) {
  nlohmann::json line;
  if (!ReadLine(dir / FragmentPath(index), line)) return false;
  for (const std::string& f : FilesOfManifestLine(line)) {
    if (!fs::exists(dir / f)) return false;
  }
  return true;
}

void WriteOrCheckRecord(const DatasetConfig& config, const fs::path& dir) {
  const std::string text = DatasetRecord(config).dump(2) + "\n";
  const fs::path path = dir / "dataset.json";
  if (fs::exists(path)) {
    std::ifstream in(path);
    std::stringstream existing;
    existing << in.rdbuf();
    if (existing.str() == text) return;
    throw InputError(path.string() +
                     ": the directory holds another dataset (its config differs); "
                     "use a new output directory");
  }
  WriteTextAtomically(path.string(), text);
}

}  // namespace

GenerateResult GenerateDataset(const DatasetConfig& config, const GenerateOptions& options) {
  if (options.output_dir.empty()) throw InputError("dataset generate: output directory missing");
  if (options.shard < 1 || options.shard > options.shard_count)
    throw InputError("dataset generate: --shard: K must be in [1, N]");
  const auto start = std::chrono::steady_clock::now();
  const fs::path dir(options.output_dir);
  std::error_code created;
  fs::create_directories(dir, created);
  if (created || !fs::is_directory(dir)) {
    throw InputError(options.output_dir + ": cannot use as the output folder: " +
                     (created ? created.message() : std::string("it is not a directory")));
  }
  WriteOrCheckRecord(config, dir);

  GenerateResult result;
  std::tie(result.first, result.end) =
      ShardRange(config.num_samples, options.shard, options.shard_count);
  result.removed_temporaries =
      RemoveStaleTemporaries(dir, result.first, result.end, config.postproc_repeat);
  std::vector<std::size_t> todo;
  for (std::size_t i = result.first; i < result.end; ++i) {
    if (SampleComplete(dir, i)) {
      ++result.skipped;
    } else {
      todo.push_back(i);
    }
  }
  const int cores = options.num_threads > 0
                        ? options.num_threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const bool by_samples = options.parallel == ParallelMode::kSamples;
  const int workers =
      by_samples ? std::min<int>(cores, static_cast<int>(std::max<std::size_t>(1, todo.size())))
                 : 1;
  const int renderer_threads = by_samples ? 1 : cores;

  ProgressBar progress("dataset", todo.size(), options.progress && !todo.empty());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::mutex callback_mutex;
  std::size_t done = 0;
  auto work = [&] {
    try {
      SampleGenerator generator(config, renderer_threads);
      for (std::size_t k; !failed && (k = next++) < todo.size();) {
        generator.Generate(todo[k], dir.string());
        progress.Advance();
        if (options.on_sample) {
          std::lock_guard lock(callback_mutex);
          options.on_sample(++done, todo.size());
        }
      }
    } catch (...) {
      std::lock_guard lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  for (int w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  progress.Finish();
  if (error) std::rethrow_exception(error);
  result.generated = todo.size();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (result.generated > 0) {
    spdlog::info("dataset: {} samples in {:.1f} s ({:.2f} samples/s), {} already complete",
                 result.generated,
                 result.seconds,
                 result.generated / result.seconds,
                 result.skipped);
  }
  if (result.first == 0 && result.end == config.num_samples) {
    AssembleDataset({options.output_dir});
    result.assembled = true;
  }
  return result;
}

}  // namespace celestim
