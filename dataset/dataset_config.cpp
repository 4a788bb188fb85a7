// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "dataset/dataset_config.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/config_io.h"
#include "core/corto_import.h"
#include "core/errors.h"
#include "core/json_reader.h"
#include "core/model_generator.h"
#include "core/render_job.h"
#include "dataset/viewpoint.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr std::size_t kMaxSamples = 100'000'000;
// Members that fix the structure of the dataset (one mesh, one output layout): never drawn.
const char* const kFixedPaths[] = {"/body/shape",
                                   "/body/name",
                                   "/body/pass_index",
                                   "/viewpoint/direction/mode",
                                   "/viewpoint/direction/file",
                                   "/viewpoint/body_rotation/mode"};

// Stream keys of a sample: (sample seed, kViewpointStream, StableHash(quantity)).
constexpr std::uint64_t kViewpointStream = 0x7669657770ULL;
constexpr std::uint64_t kDerivedSeedStream = 0x7365656473ULL;

// "scene": {...} or "scene": "file.json" (relative to the dataset file): the object, with the file
// its relative paths resolve against.
std::string InlineFile(nlohmann::json& member,
                       const std::string& key,
                       const std::string& dataset_file,
                       const std::string& inline_file = "") {
  if (!member.is_string()) return inline_file.empty() ? dataset_file : inline_file;
  const std::string name = member.get<std::string>();
  fs::path path = name;
  if (path.is_relative()) path = fs::path(dataset_file).parent_path() / path;
  try {
    member = ParseJsonFile(path.string());
  } catch (const InputError& e) {
    // Say which field named the file: the file's own message may not mention the dataset.
    throw InputError(dataset_file + ": /" + key + " names the file " + JsonValueText(name) + ": " +
                     e.what());
  }
  return path.string();
}

// A scene file in CORTO's format becomes the celestim Scene object it imports to (as `celestim
// render` takes it), said in `warnings` with what the import could not reproduce.
void ImportCortoSceneInPlace(nlohmann::json& doc,
                             const std::string& scene_file,
                             std::vector<std::string>& warnings) {
  if (IsCortoScene(doc["scene"])) {
    CortoScene corto = ImportCortoScene(doc["scene"], scene_file);
    doc["scene"] = SceneToJson(corto.scene);
    for (std::string& w : corto.warnings) warnings.push_back(std::move(w));
    warnings.push_back(scene_file + ": a CORTO scene, imported (docs/config.md, \"CORTO files\")");
  }
}

void RejectDistribution(const JsonReader& field) {
  if (IsDistributionObject(field.value())) field.Fail("may not be a distribution");
}

bool IsFixedPath(const std::string& path) {
  for (const char* fixed : kFixedPaths) {
    if (path == fixed || path.starts_with(std::string(fixed) + "/")) return true;
  }
  return false;
}

std::set<std::string> ReadLabels(const JsonReader& root) {
  std::set<std::string> labels;
  const auto list = root.OptionalChild("labels");
  if (!list) return labels;
  for (std::size_t i = 0; i < list->ArraySize(); ++i) {
    const JsonReader element = list->Element(i);
    for (const std::string& name : ParseLabelList(element.AsString(), root.file() + element.path()))
      labels.insert(name);
  }
  return labels;
}

std::vector<Eigen::Vector3d> ReadTrajectory(const JsonReader& field, const std::string& file) {
  fs::path path = field.AsString();
  if (path.is_relative()) path = fs::path(file).parent_path() / path;
  const nlohmann::json json = ParseJsonFile(path.string());
  if (!json.is_object() || !json.contains("positions_m")) {
    // A Geometry file (poses, or SPICE kernels and times): the camera relative to the first
    // body, in that body's own frame.
    const GeometryDesc geometry = LoadGeometryFile(path.string());
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < geometry.samples.size(); ++i) {
      const GeometrySample& s = geometry.samples[i];
      if (s.bodies.empty())
        field.Fail("'" + path.string() + "' sample " + std::to_string(i) + " has no body");
      const Eigen::Vector3d p =
          s.bodies[0].orientation.conjugate() * (s.camera.position_m - s.bodies[0].position_m);
      if (!(p.norm() > 0))
        field.Fail("'" + path.string() + "' sample " + std::to_string(i) +
                   ": the camera is at the body centre");
      out.push_back(p);
    }
    if (out.empty()) field.Fail("'" + path.string() + "' has no samples");
    return out;
  }
  const JsonReader root(json, path.string());
  const JsonReader positions = root.Child("positions_m");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < positions.ArraySize(); ++i) {
    const Eigen::Vector3d p = positions.Element(i).AsVector3();
    if (!(p.norm() > 0)) positions.Element(i).Fail("the camera must not be at the body centre");
    out.push_back(p);
  }
  if (out.empty()) positions.Fail("needs at least one position");
  root.CheckAllKeysRead();
  return out;
}

DirectionSampling ReadDirection(const JsonReader& viewpoint) {
  DirectionSampling d;
  const auto block = viewpoint.OptionalChild("direction");
  if (!block) return d;
  const std::string mode = block->StringOr("mode", "sphere");
  const std::string pick = block->StringOr("pick", "sequential");
  if (pick != "sequential" && pick != "uniform")
    block->FailMember("pick", "expected sequential or uniform");
  d.uniform_pick = pick == "uniform";
  if (mode == "sphere") {
    d.mode = DirectionSampling::Mode::kSphere;
  } else if (mode == "orbit") {
    d.mode = DirectionSampling::Mode::kOrbit;
    d.inclination_rad = block->NumberOr("inclination_deg", 0) * kDegToRad;
    d.ascending_node_rad = block->NumberOr("ascending_node_deg", 0) * kDegToRad;
  } else if (mode == "trajectory") {
    d.mode = DirectionSampling::Mode::kTrajectory;
    d.trajectory_file = block->String("file");
    d.trajectory_m = ReadTrajectory(block->Child("file"), viewpoint.file());
  } else {
    block->FailMember("mode", "expected sphere, orbit or trajectory");
  }
  block->CheckAllKeysRead();
  return d;
}

BodyRotationSampling ReadBodyRotation(const JsonReader& viewpoint) {
  BodyRotationSampling r;
  const auto block = viewpoint.OptionalChild("body_rotation");
  if (!block) return r;
  const std::string mode = block->StringOr("mode", "uniform");
  if (mode == "uniform") {
    r.mode = BodyRotationSampling::Mode::kUniform;
  } else if (mode == "fixed" || mode == "axis") {
    r.mode =
        mode == "fixed" ? BodyRotationSampling::Mode::kFixed : BodyRotationSampling::Mode::kAxis;
    if (block->Has("orientation")) r.orientation = block->Child("orientation").AsQuaternion();
    if (mode == "axis") {
      r.axis = block->Child("axis").AsDirection();
      block->Ignore("angle_deg");  // drawn per sample
    }
  } else {
    block->FailMember("mode", "expected uniform, fixed or axis");
  }
  block->CheckAllKeysRead();
  return r;
}

PipelineOptions ReadPostproc(const JsonReader& block, DatasetConfig& config) {
  PipelineOptions p;
  const JsonReader size = block.Child("size_px");
  if (size.value().is_array()) {
    const std::vector<double> wh = size.AsNumbers(2);
    p.output_width_px = static_cast<int>(wh[0]);
    p.output_height_px = static_cast<int>(wh[1]);
  } else {
    p.output_width_px = p.output_height_px = size.AsInt();
  }
  config.postproc_repeat = block.IntOr("repeat", 1);
  if (config.postproc_repeat < 1 || config.postproc_repeat > 1000)
    block.FailMember("repeat", "must be in [1, 1000]");
  config.keep_s0 = block.BoolOr("keep_s0", true);
  p.box_margin = block.NumberOr("box_margin", p.box_margin);
  p.gamma_policy =
      ParseGammaPolicy(block.StringOr("gamma_policy", "tight"), block.ChildPath("gamma_policy"));
  p.padding =
      ParsePaddingPolicy(block.StringOr("padding", "within_image"), block.ChildPath("padding"));
  p.image_interpolation = ParseInterpolation(block.StringOr("image_interpolation", "area"),
                                             block.ChildPath("image_interpolation"));
  p.blobs.threshold_method = ParseThresholdMethod(block.StringOr("threshold_method", "otsu"),
                                                  block.ChildPath("threshold_method"));
  p.blobs.fixed_threshold = block.NumberOr("threshold_value", 0);
  p.blobs.num_blobs = block.IntOr("num_blobs", 1);
  p.blobs.min_blob_area_px = block.IntOr("min_blob_area_px", 1);
  block.CheckAllKeysRead();
  try {
    p.Check();
  } catch (const InputError& e) {
    block.Fail(e.what());
  }
  return p;
}

// The drawn value of an optional viewpoint member in radians, else a uniform draw in
// [0, 2π) from the sample's own stream.
double AngleOrUniform(const JsonReader& block,
                      const std::string& key,
                      std::uint64_t sample_seed,
                      const std::string& stream_name) {
  if (block.Has(key)) return block.Number(key) * kDegToRad;
  SampleStream stream(sample_seed, kViewpointStream, StableHash(stream_name));
  return 2.0 * std::numbers::pi * stream.Next();
}

Eigen::Vector3d CameraDirection(const DatasetConfig& config, const DatasetSample& s) {
  const DirectionSampling& d = config.direction;
  SampleStream stream(s.seed, kViewpointStream, StableHash("direction"));
  switch (d.mode) {
    case DirectionSampling::Mode::kSphere:
      return UniformUnitVector(stream);
    case DirectionSampling::Mode::kOrbit: {
      const double fraction =
          d.uniform_pick ? stream.Next() : static_cast<double>(s.index) / config.num_samples;
      return OrbitDirection(
          d.inclination_rad, d.ascending_node_rad, 2 * std::numbers::pi * fraction);
    }
    case DirectionSampling::Mode::kTrajectory: {
      const std::size_t n = d.trajectory_m.size();
      const std::size_t k =
          d.uniform_pick ? static_cast<std::size_t>(stream.Next() * n) % n : s.index % n;
      return d.trajectory_m[k];
    }
  }
  return Eigen::Vector3d::UnitX();
}

Eigen::Quaterniond BodyOrientation(const DatasetConfig& config,
                                   const JsonReader& rotation_block,
                                   const DatasetSample& s) {
  const BodyRotationSampling& r = config.body_rotation;
  SampleStream stream(s.seed, kViewpointStream, StableHash("body_rotation"));
  switch (r.mode) {
    case BodyRotationSampling::Mode::kUniform:
      return UniformRotation(stream);
    case BodyRotationSampling::Mode::kFixed:
      return r.orientation;
    case BodyRotationSampling::Mode::kAxis: {
      const double angle = rotation_block.Has("angle_deg")
                               ? rotation_block.Number("angle_deg") * kDegToRad
                               : 2 * std::numbers::pi * stream.Next();
      return (Eigen::Quaterniond(Eigen::AngleAxisd(angle, r.axis)) * r.orientation).normalized();
    }
  }
  return Eigen::Quaterniond::Identity();
}

std::uint64_t DerivedSeed(std::uint64_t sample_seed, const char* purpose) {
  return SampleStream(sample_seed, kDerivedSeedStream, StableHash(purpose)).NextBits();
}

// Sample `index` from a document whose distributions are already drawn.
DatasetSample BuildSample(const DatasetConfig& config,
                          std::size_t index,
                          std::uint64_t seed,
                          const nlohmann::json& drawn) {
  DatasetSample s;
  s.index = index;
  s.seed = seed;
  const std::string& file = config.source_file;
  s.scene = ReadScene(drawn.at("scene"), file + " (scene)");
  s.scene.outputs.labels = config.labels;
  s.scene.render.seed = DerivedSeed(seed, "render");
  s.body = ReadBody(drawn.at("body"), config.body_file);

  const nlohmann::json empty = nlohmann::json::object();
  const JsonReader viewpoint(
      drawn.contains("viewpoint") ? drawn["viewpoint"] : empty, file, "/viewpoint");
  const Eigen::Vector3d direction = CameraDirection(config, s);
  if (viewpoint.Has("range_m")) {
    s.range_m = viewpoint.Number("range_m");
    if (!(s.range_m > 0)) viewpoint.FailMember("range_m", "must be > 0");
  } else if (config.direction.mode == DirectionSampling::Mode::kTrajectory) {
    s.range_m = direction.norm();
  } else {
    viewpoint.FailMember("range_m", "missing (required unless the direction is a trajectory)");
  }
  const Eigen::Vector3d to_camera = direction.normalized();
  s.roll_rad = AngleOrUniform(viewpoint, "roll_deg", seed, "roll");
  s.geometry.camera = CameraLookingAtOrigin(s.range_m * to_camera, s.roll_rad);

  const nlohmann::json& rotation_json =
      viewpoint.Has("body_rotation") ? viewpoint.value()["body_rotation"] : empty;
  const JsonReader rotation(rotation_json, file, "/viewpoint/body_rotation");
  Pose body_pose;
  body_pose.orientation = BodyOrientation(config, rotation, s);
  s.geometry.bodies = {body_pose};

  const nlohmann::json& sun_json = viewpoint.Has("sun") ? viewpoint.value()["sun"] : empty;
  const JsonReader sun(sun_json, file, "/viewpoint/sun");
  if (sun.Has("direction")) {
    s.geometry.sun.direction = sun.Child("direction").AsDirection();
    s.phase_rad = std::acos(std::clamp(s.geometry.sun.direction->dot(to_camera), -1.0, 1.0));
  } else {
    s.phase_rad = sun.NumberOr("phase_deg", 0) * kDegToRad;
    if (s.phase_rad < 0 || s.phase_rad > std::numbers::pi)
      sun.FailMember("phase_deg", "must be in [0, 180]");
    const double azimuth = AngleOrUniform(sun, "azimuth_deg", seed, "sun_azimuth");
    s.geometry.sun.direction = SunDirectionAtPhase(to_camera, s.phase_rad, azimuth);
  }
  if (config.noise) {
    s.noise_seed = DerivedSeed(seed, "noise");
    s.noise = SampleNoiseOptions(*config.noise, s.noise_seed);
  }
  return s;
}

}  // namespace

std::uint64_t SampleSeed(std::uint64_t master_seed, std::uint64_t index) {
  return SampleStream(master_seed, index, StableHash("celestim.dataset.sample")).NextBits();
}

std::string DatasetConfig::CanonicalText() const { return document.dump(2) + "\n"; }

DatasetConfig ReadDatasetConfig(const nlohmann::json& json,
                                const std::string& source_file,
                                bool build_mesh,
                                const std::string& body_file) {
  DatasetConfig config;
  config.source_file = source_file;
  config.document = json;
  nlohmann::json& doc = config.document;
  if (!doc.is_object())
    throw ConfigError(source_file, "", JsonValueText(doc), "expected an object");
  if (!doc.contains("scene") || !doc.contains("body")) {
    throw ConfigError(source_file, "", "", "a dataset needs \"scene\" and \"body\"");
  }
  double corto_unit_m = 1.0;
  if (doc.contains("corto_unit_m")) {
    const JsonReader unit = JsonReader(doc, source_file).Child("corto_unit_m");
    corto_unit_m = unit.AsFiniteNumber();
    if (!(corto_unit_m > 0)) unit.Fail("must be > 0 m (metres per Blender unit)");
  }
  const std::string scene_file = InlineFile(doc["scene"], "scene", source_file);
  if (doc["body"].is_string() && IsShapeFile(doc["body"].get<std::string>())) {
    // A shape file as the body, as CORTO takes one: a Body with the default material.
    fs::path shape = doc["body"].get<std::string>();
    if (shape.is_relative()) shape = fs::path(source_file).parent_path() / shape;
    doc["body"] = BodyToJson(BodyFromShapeFile(shape.string(), corto_unit_m));
    config.warnings.push_back(shape.string() +
                              ": a shape file given as the body: Lambert albedo 0.1; write a Body "
                              "JSON to choose the material (docs/config.md)");
    config.body_file = source_file;
  } else {
    config.body_file = InlineFile(doc["body"], "body", source_file, body_file);
  }
  ImportCortoSceneInPlace(doc, scene_file, config.warnings);
  std::string noise_file = source_file;
  if (doc.contains("noise")) noise_file = InlineFile(doc["noise"], "noise", source_file);

  const JsonReader root(doc, source_file);
  root.Ignore("format");
  for (const char* key : {"samples", "seed", "labels", "postproc"}) {
    if (root.Has(key)) RejectDistribution(root.Child(key));
  }
  const int samples = root.Int("samples");
  if (samples < 1 || static_cast<std::size_t>(samples) > kMaxSamples)
    root.FailMember("samples", "must be in [1, 10^8]");
  config.num_samples = static_cast<std::size_t>(samples);
  if (root.Has("seed")) {
    const JsonReader seed = root.Child("seed");
    if (!seed.value().is_number_unsigned()) seed.Fail("expected an integer ≥ 0");
    config.seed = seed.value().get<std::uint64_t>();
  }
  config.labels = ReadLabels(root);
  for (const char* block : {"scene", "body", "viewpoint"}) {
    if (!root.Has(block)) continue;
    for (RandomParameter& p : FindRandomParameters(root.Child(block))) {
      if (IsFixedPath(p.path)) {
        throw ConfigError(source_file,
                          p.path,
                          "distribution",
                          "may not be a distribution (it fixes the mesh or the layout)");
      }
      config.random_parameters.push_back(std::move(p));
    }
  }
  if (root.Has("viewpoint")) {
    const JsonReader viewpoint = root.Child("viewpoint");
    config.direction = ReadDirection(viewpoint);
    config.body_rotation = ReadBodyRotation(viewpoint);
    for (const char* key : {"range_m", "roll_deg", "sun"}) viewpoint.Ignore(key);
    viewpoint.CheckAllKeysRead();
    if (const auto sun = viewpoint.OptionalChild("sun")) {
      for (const char* key : {"direction", "phase_deg", "azimuth_deg"}) sun->Ignore(key);
      sun->CheckAllKeysRead();
      config.sun_from_phase = !sun->Has("direction");
    }
  }
  if (root.Has("noise")) config.noise = ReadNoiseConfig(doc["noise"], noise_file);
  if (const auto block = root.OptionalChild("postproc"))
    config.postproc = ReadPostproc(*block, config);
  root.Ignore("scene");
  root.Ignore("body");
  root.Ignore("corto_unit_m");
  root.Ignore("noise");
  root.CheckAllKeysRead();

  // Sample 0, then every distribution at each of its extremes: a bad range fails here.
  const std::uint64_t seed0 = SampleSeed(config.seed, 0);
  const SampledDocument drawn0 = SampleParameters(doc, config.random_parameters, seed0);
  const DatasetSample sample0 = BuildSample(config, 0, seed0, drawn0.document);
  for (const RandomParameter& p : config.random_parameters) {
    for (const nlohmann::json& extreme : p.distribution.Extremes()) {
      nlohmann::json probe = drawn0.document;
      probe[nlohmann::json::json_pointer(p.path)] = extreme;
      try {
        BuildSample(config, 0, seed0, probe);
      } catch (const InputError& e) {
        throw ConfigError(
            source_file,
            p.path,
            JsonValueText(extreme),
            std::string("a value this distribution can draw is invalid: ") + e.what());
      }
    }
  }
  if (build_mesh) config.geometry = BodyGeometryCache().Get(sample0.body);
  return config;
}

DatasetConfig LoadDatasetConfig(const std::string& path, bool build_mesh) {
  return ReadDatasetConfig(ParseJsonFile(path), path, build_mesh);
}

DatasetSample SampleDataset(const DatasetConfig& config, std::size_t index) {
  const std::uint64_t seed = SampleSeed(config.seed, index);
  SampledDocument drawn = SampleParameters(config.document, config.random_parameters, seed);
  DatasetSample s = BuildSample(config, index, seed, drawn.document);
  s.sampled = std::move(drawn.sampled);
  if (s.noise) {
    for (const SampledParameter& p : s.noise->sampled)
      s.sampled.push_back({"/noise" + p.path, p.value});
  }
  return s;
}

}  // namespace celestim
