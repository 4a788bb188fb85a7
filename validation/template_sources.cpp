// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "validation/template_sources.h"

#include <glob.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <tuple>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/json_reader.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/reflectance_catalog.h"
#include "core/sample_layout.h"
#include "render/line_scan.h"
#include "render/renderer.h"
#include "render/scene_builder.h"

namespace celestim {
namespace {

bool IsImageFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(
      ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg" ||
         ext == ".pgm" || ext == ".exr";
}

TemplateSource FileTemplate(const std::string& path) {
  return {path, [path] {
            cv::Mat image = ReadImage(path);
            if (image.channels() != 1)
              throw InputError(path + ": templates must be single-channel");
            return image;
          }};
}

}  // namespace

std::vector<TemplateSource> TemplatesFromFiles(const std::string& folder_or_glob) {
  std::vector<std::string> paths;
  if (HasManifest(folder_or_glob)) {
    // A dataset (`celestim render`, `hil run`, `dataset generate`, `celestim postproc`): its
    // samples' images in sample order, wherever the layout keeps them.
    std::vector<TemplateSource> templates;
    for (const ManifestSample& sample : ReadManifest(folder_or_glob)) {
      templates.push_back(FileTemplate(sample.Image()));
    }
    if (templates.empty())
      throw InputError(folder_or_glob + ": the dataset's manifest lists no sample");
    return templates;
  }
  if (std::filesystem::is_directory(folder_or_glob)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder_or_glob)) {
      if (entry.is_regular_file() && IsImageFile(entry.path()))
        paths.push_back(entry.path().string());
    }
  } else {
    glob_t matches{};
    if (::glob(folder_or_glob.c_str(), 0, nullptr, &matches) == 0) {
      for (std::size_t i = 0; i < matches.gl_pathc; ++i) paths.push_back(matches.gl_pathv[i]);
    }
    ::globfree(&matches);
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) throw InputError(folder_or_glob + ": no template images found");
  std::vector<TemplateSource> templates;
  for (const std::string& path : paths) templates.push_back(FileTemplate(path));
  return templates;
}

TemplateSweep ReadTemplateSweep(const std::string& path) {
  const nlohmann::json json = ParseJsonFile(path);
  const JsonReader root(json, path);
  TemplateSweep sweep;
  const JsonReader models = root.Child("models");
  for (std::size_t i = 0; i < models.ArraySize(); ++i) {
    const JsonReader entry = models.Element(i);
    ReflectanceDesc model;
    model.model = entry.String("model");
    const auto& catalog = KnownReflectanceModels();
    const auto known = catalog.find(model.model);
    if (known == catalog.end()) entry.FailMember("model", "unknown reflectance model");
    model.parameters.clear();
    for (const auto& [name, value] : entry.value().items()) {
      if (name == "model") continue;
      model.parameters[name] = entry.Number(name);
      (void)value;
    }
    entry.CheckAllKeysRead();
    sweep.models.push_back(model);
  }
  auto numbers = [&](const char* key) {
    std::vector<double> values;
    const JsonReader list = root.Child(key);
    for (std::size_t i = 0; i < list.ArraySize(); ++i)
      values.push_back(list.Element(i).AsFiniteNumber());
    if (values.empty()) list.Fail("needs at least one value");
    return values;
  };
  sweep.albedos = numbers("albedo");
  sweep.irradiances_W_m2 = numbers("irradiance_W_m2");
  if (const auto jitter = root.OptionalChild("pose_jitter")) {
    const double count = jitter->NumberOr("count", 0);
    if (count != std::floor(count) || count < 0 || count > 100000)
      jitter->FailMember("count", "must be a whole number in [0, 100000]");
    sweep.pose_jitter.count = static_cast<int>(count);
    const double attitude_deg = jitter->NumberOr("attitude_deg", 0);
    if (!(attitude_deg >= 0 && attitude_deg <= 180))
      jitter->FailMember("attitude_deg", "must be in [0, 180]");
    sweep.pose_jitter.attitude_rad = attitude_deg * 3.14159265358979323846 / 180.0;
    sweep.pose_jitter.range_fraction = jitter->NumberOr("range_fraction", 0);
    if (!(sweep.pose_jitter.range_fraction >= 0 && sweep.pose_jitter.range_fraction < 1))
      jitter->FailMember("range_fraction", "must be in [0, 1)");
    const double seed = jitter->NumberOr("seed", 1);
    if (seed != std::floor(seed) || seed < 0 || seed > 9007199254740992.0)
      jitter->FailMember("seed", "must be a non-negative whole number");
    sweep.pose_jitter.seed = static_cast<std::uint64_t>(seed);
    jitter->CheckAllKeysRead();
  }
  if (sweep.models.empty()) models.Fail("needs at least one model");
  root.CheckAllKeysRead();
  return sweep;
}

void PoseJitter::Check() const {
  auto fail = [](const std::string& field, const std::string& problem) {
    throw InputError("pose jitter: " + field + " " + problem);
  };
  if (count < 0) fail("count", "must be non-negative (value: " + std::to_string(count) + ")");
  if (!(attitude_rad >= 0 && attitude_rad <= 3.14159265358979323846))
    fail("attitude", "must be in [0, 180] degrees");
  if (!(range_fraction >= 0 && range_fraction < 1)) fail("range_fraction", "must be in [0, 1)");
}

PoseOffset JitterOffset(const PoseJitter& jitter, int index) {
  PoseOffset offset;
  if (index == 0) return offset;
  if (index < 0 || index > jitter.count)
    throw InputError("pose jitter: pose " + std::to_string(index) + " of " +
                     std::to_string(jitter.NumPoses()));
  SampleStream stream(jitter.seed, static_cast<std::uint64_t>(index), 0x6a17);
  // A direction uniform on the sphere (Archimedes: z uniform), then the angle and the range.
  const double z = 2 * stream.Next() - 1;
  const double azimuth = 2 * 3.14159265358979323846 * stream.Next();
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  const Eigen::Vector3d axis(r * std::cos(azimuth), r * std::sin(azimuth), z);
  offset.rotation = Eigen::AngleAxisd(jitter.attitude_rad * (2 * stream.Next() - 1), axis);
  offset.range_factor = 1 + jitter.range_fraction * (2 * stream.Next() - 1);
  return offset;
}

std::vector<GeometrySample> JitteredSamples(const std::vector<GeometrySample>& nominal,
                                            const PoseJitter& jitter,
                                            int index) {
  const PoseOffset offset = JitterOffset(jitter, index);
  if (index == 0) return nominal;
  std::vector<GeometrySample> samples = nominal;
  const Eigen::Quaterniond turn(offset.rotation);
  for (GeometrySample& sample : samples) {
    if (sample.bodies.empty()) throw InputError("pose jitter: a geometry sample has no body");
    Pose& body = sample.bodies[0];
    body.orientation = (turn * body.orientation).normalized();
    sample.camera.position_m =
        body.position_m + (sample.camera.position_m - body.position_m) * offset.range_factor;
  }
  return samples;
}

bool IsLinearInAlbedo(const ReflectanceDesc& model, const SceneDesc& scene) {
  if (model.model == "hapke" || model.model == "rolo") return false;
  if (scene.render.bounces > 0 || scene.stars) return false;
  const auto& catalog = KnownReflectanceModels();
  const auto known = catalog.find(model.model);
  if (known == catalog.end()) return false;
  return std::any_of(known->second.begin(), known->second.end(), [](const auto& spec) {
    return spec.name == "albedo";
  });
}

ReflectanceDesc WithAlbedo(ReflectanceDesc model, double albedo) {
  if (model.model == "hapke") {
    model.parameters["w"] = albedo;
  } else if (model.model != "rolo") {
    model.parameters["albedo"] = albedo;
  }
  return model;
}

cv::Mat RenderRadiance(Renderer& renderer,
                       const SceneDesc& scene,
                       const std::vector<GeometrySample>& samples,
                       double irradiance_W_m2) {
  SceneDesc lit = scene;
  lit.sun.irradiance_W_m2 = irradiance_W_m2;
  lit.outputs.labels.clear();
  if (lit.line_scan) return RenderLineScan(renderer, lit, samples).radiance;
  return renderer.Render(lit, samples.at(0)).radiance;
}

// One distinct render: made once, by whichever user asks first.
struct RenderSlot {
  std::once_flag once;
  cv::Mat unit;  // radiance / full scale at the nominal irradiance
  double peak = 0;
};

struct SweepRenders::State {
  RenderJob job;
  std::vector<ReflectanceDesc> models;
  PoseJitter jitter;
  int num_threads = 1;
  double nominal_irradiance = 0, full_scale = 1;
  BodyGeometryCache meshes;
  mutable std::mutex mutex;
  // (model, albedo or −1 where linear, pose)
  mutable std::map<std::tuple<std::size_t, double, int>, std::unique_ptr<RenderSlot>> slots;

  bool Linear(std::size_t m) const { return IsLinearInAlbedo(models[m], job.scene); }
  std::tuple<std::size_t, double, int> Key(std::size_t m, double albedo, int pose) const {
    return {m, Linear(m) ? -1.0 : albedo, pose};
  }
  RenderSlot& Slot(std::size_t m, double albedo, int pose) const {
    const std::lock_guard<std::mutex> lock(mutex);
    std::unique_ptr<RenderSlot>& slot = slots[Key(m, albedo, pose)];
    if (!slot) slot = std::make_unique<RenderSlot>();
    return *slot;
  }
  cv::Mat Render(std::size_t m, double albedo, int pose) {
    Renderer renderer(num_threads);
    BodyDesc body = job.bodies[0];
    body.material = WithAlbedo(models[m], Linear(m) ? 1.0 : albedo);
    AddBody(renderer, meshes.Get(job.bodies[0]), body);
    const std::vector<GeometrySample> samples = JitteredSamples(job.geometry.samples, jitter, pose);
    return RenderRadiance(renderer, job.scene, samples, nominal_irradiance) / full_scale;
  }
};

SweepRenders::SweepRenders(const RenderJob& job,
                           std::vector<ReflectanceDesc> models,
                           const PoseJitter& jitter,
                           int num_threads)
    : state_(std::make_shared<State>()) {
  if (job.bodies.size() != 1)
    throw InputError("template sweep: the job must have exactly one body");
  if (models.empty()) throw InputError("template sweep: needs at least one model");
  jitter.Check();
  CheckRenderJob(job);
  state_->job = job;
  state_->models = std::move(models);
  state_->jitter = jitter;
  state_->num_threads = num_threads;
  state_->nominal_irradiance = job.scene.NominalIrradiance();
  state_->full_scale = job.scene.RadianceFullScale();
}

SweepRenders::~SweepRenders() = default;

std::size_t SweepRenders::NumModels() const { return state_->models.size(); }

cv::Mat SweepRenders::Unit(std::size_t model,
                           double albedo,
                           int pose,
                           double irradiance_W_m2) const {
  if (model >= state_->models.size())
    throw InputError("template sweep: model " + std::to_string(model) + " of " +
                     std::to_string(state_->models.size()));
  return Base(model, albedo, pose) * Factor(model, albedo, irradiance_W_m2);
}

const cv::Mat& SweepRenders::Base(std::size_t model, double albedo, int pose) const {
  if (model >= state_->models.size())
    throw InputError("template sweep: model " + std::to_string(model) + " of " +
                     std::to_string(state_->models.size()));
  RenderSlot& slot = state_->Slot(model, albedo, pose);
  std::call_once(slot.once, [&] {
    slot.unit = state_->Render(model, albedo, pose);
    cv::minMaxLoc(slot.unit, nullptr, &slot.peak);
  });
  return slot.unit;
}

double SweepRenders::BasePeak(std::size_t model, double albedo, int pose) const {
  Base(model, albedo, pose);
  return state_->Slot(model, albedo, pose).peak;
}

double SweepRenders::Factor(std::size_t model, double albedo, double irradiance_W_m2) const {
  const double albedo_factor = state_->Linear(model) ? albedo : 1.0;
  return albedo_factor * irradiance_W_m2 / state_->nominal_irradiance;
}

LinearFamily SweepRenders::Family(std::size_t model,
                                  double albedo,
                                  int pose,
                                  double irradiance_W_m2,
                                  std::function<cv::Mat(const cv::Mat&)> finish) const {
  const auto [m, a, p] = state_->Key(model, albedo, pose);
  char key[96];
  std::snprintf(key, sizeof key, "%zu/%.17g/%d", m, a, p);
  const double factor = Factor(model, albedo, irradiance_W_m2);
  // The loaders hold the renders' state, not this object.
  const SweepRenders self = *this;
  return {key,
          [self, model, albedo, pose, factor] {
            return self.BasePeak(model, albedo, pose) * factor <= 1.0;
          },
          [self, model, albedo, pose, finish] {
            const cv::Mat& base = self.Base(model, albedo, pose);
            return finish ? finish(base) : base;
          }};
}

std::size_t SweepRenders::NumRenders(const std::vector<double>& albedos) const {
  std::set<std::tuple<std::size_t, double, int>> keys;
  for (std::size_t m = 0; m < state_->models.size(); ++m) {
    for (double albedo : albedos) {
      for (int pose = 0; pose < state_->jitter.NumPoses(); ++pose)
        keys.insert(state_->Key(m, albedo, pose));
    }
  }
  return keys.size();
}

void SweepRenders::RenderAll(const std::vector<double>& albedos, bool progress) const {
  ProgressBar bar("renders", NumRenders(albedos), progress);
  std::set<std::tuple<std::size_t, double, int>> done;
  for (std::size_t m = 0; m < state_->models.size(); ++m) {
    for (double albedo : albedos) {
      for (int pose = 0; pose < state_->jitter.NumPoses(); ++pose) {
        if (!done.insert(state_->Key(m, albedo, pose)).second) continue;
        (void)Unit(m, albedo, pose, state_->nominal_irradiance);
        bar.Advance();
      }
    }
  }
  bar.Finish();
}

std::vector<TemplateSource> TemplatesFromSweep(const RenderJob& job, const TemplateSweep& sweep) {
  // One thread per render: the pipeline runs templates in parallel.
  const auto renders =
      std::make_shared<const SweepRenders>(job, sweep.models, sweep.pose_jitter, 1);
  std::vector<TemplateSource> templates;
  for (std::size_t m = 0; m < sweep.models.size(); ++m) {
    for (int pose = 0; pose < sweep.pose_jitter.NumPoses(); ++pose) {
      for (double albedo : sweep.albedos) {
        for (double irradiance : sweep.irradiances_W_m2) {
          char id[192];
          std::snprintf(
              id, sizeof(id), "%s_albedo%g_E%g", sweep.models[m].model.c_str(), albedo, irradiance);
          std::string name = id;
          if (sweep.pose_jitter.count > 0) name += "_pose" + std::to_string(pose);
          templates.emplace_back(
              name,
              [renders, m, albedo, pose, irradiance] {
                const cv::Mat unit = renders->Unit(m, albedo, pose, irradiance);
                return cv::Mat(cv::min(cv::max(unit, 0.0f), 1.0f));
              },
              renders->Family(m, albedo, pose, irradiance));
        }
      }
    }
  }
  return templates;
}

}  // namespace celestim
