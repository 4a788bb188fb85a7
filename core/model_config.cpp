// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/model_config.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <utility>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

// Written as `lo <= v && v <= hi` so that NaN fails.
double NumberIn(const JsonReader& object,
                const std::string& key,
                double fallback,
                double lo,
                double hi,
                const std::string& range) {
  const double value = object.NumberOr(key, fallback);
  if (!(lo <= value && value <= hi)) object.FailMember(key, "must be in " + range);
  return value;
}

double PositiveNumber(const JsonReader& object, const std::string& key, double fallback) {
  const double value = object.NumberOr(key, fallback);
  if (!(value > 0)) object.FailMember(key, "must be positive");
  return value;
}

int IntIn(const JsonReader& object, const std::string& key, int fallback, int lo, int hi) {
  const int value = object.IntOr(key, fallback);
  if (value < lo || value > hi) {
    object.FailMember(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return value;
}

PowerLawSfd ReadSfd(const JsonReader& object, const PowerLawSfd& defaults, int max_count) {
  PowerLawSfd sfd;
  sfd.count = IntIn(object, "count", defaults.count, 0, max_count);
  sfd.min_diameter_m = PositiveNumber(object, "min_diameter_m", defaults.min_diameter_m);
  sfd.max_diameter_m = PositiveNumber(object, "max_diameter_m", defaults.max_diameter_m);
  if (!(sfd.max_diameter_m >= sfd.min_diameter_m)) {
    object.FailMember("max_diameter_m", "must be at least min_diameter_m");
  }
  sfd.exponent = NumberIn(object, "sfd_exponent", defaults.exponent, 0.1, 10.0, "[0.1, 10]");
  return sfd;
}

std::vector<RoughnessOctave> ReadRoughness(const JsonReader& roughness) {
  const int given = roughness.Has("octaves") + roughness.Has("fractal");
  if (given != 1) roughness.Fail("give exactly one of octaves or fractal");
  std::vector<RoughnessOctave> octaves;
  if (roughness.Has("octaves")) {
    const JsonReader list = roughness.Child("octaves");
    for (std::size_t i = 0; i < list.ArraySize(); ++i) {
      const JsonReader element = list.Element(i);
      RoughnessOctave octave;
      octave.wavelength_m = PositiveNumber(element, "wavelength_m", octave.wavelength_m);
      octave.amplitude_m = NumberIn(element,
                                    "amplitude_m",
                                    octave.amplitude_m,
                                    0.0,
                                    std::numeric_limits<double>::max(),
                                    "[0, ∞)");
      element.CheckAllKeysRead();
      octaves.push_back(octave);
    }
  } else {
    const JsonReader fractal = roughness.Child("fractal");
    const double wavelength = PositiveNumber(fractal, "largest_wavelength_m", 100.0);
    const double amplitude =
        NumberIn(fractal, "amplitude_m", 1.0, 0.0, std::numeric_limits<double>::max(), "[0, ∞)");
    const int count = IntIn(fractal, "octaves", 6, 1, 24);
    const double hurst = NumberIn(fractal, "hurst", 0.8, 0.0, 2.0, "[0, 2]");
    fractal.CheckAllKeysRead();
    octaves = FractalOctaves(wavelength, amplitude, count, hurst);
  }
  roughness.CheckAllKeysRead();
  return octaves;
}

// The placement limits that craters and boulders share, read last: then every key of the
// object has been read.
void ReadPlacementAndFinish(const JsonReader& object, double& max_overlap, int& max_attempts) {
  max_overlap = NumberIn(object, "max_overlap", max_overlap, 0, 1, "[0, 1]");
  max_attempts = IntIn(object, "max_attempts", max_attempts, 1, 100000);
  object.CheckAllKeysRead();
}

CraterModel ReadCraters(const JsonReader& c) {
  CraterModel m;
  m.sfd = ReadSfd(c, {100, 10.0, 100.0, 2.0}, 1000000);
  m.depth_to_diameter = NumberIn(c, "depth_to_diameter", m.depth_to_diameter, 0, 1, "[0, 1]");
  m.rim_height_to_diameter =
      NumberIn(c, "rim_height_to_diameter", m.rim_height_to_diameter, 0, 0.5, "[0, 0.5]");
  m.ejecta_extent_radii =
      NumberIn(c, "ejecta_extent_radii", m.ejecta_extent_radii, 1.0, 10.0, "[1, 10]");
  m.ejecta_exponent = NumberIn(c, "ejecta_exponent", m.ejecta_exponent, 0.5, 10.0, "[0.5, 10]");
  ReadPlacementAndFinish(c, m.max_overlap, m.max_attempts);
  return m;
}

BoulderModel ReadBoulders(const JsonReader& b) {
  BoulderModel m;
  // Boulder ids are 16-bit in the boulder_instance label.
  m.sfd = ReadSfd(b, {1000, 1.0, 10.0, 3.0}, 65535);
  m.rock_meshes = IntIn(b, "rock_meshes", m.rock_meshes, 1, 256);
  m.rock_frequency = IntIn(b, "rock_frequency", m.rock_frequency, 2, 32);
  m.rock_irregularity = NumberIn(b, "rock_irregularity", m.rock_irregularity, 0, 0.6, "[0, 0.6]");
  if (b.Has("embedded_fraction")) {
    const std::vector<double> range = b.Child("embedded_fraction").AsNumbers(2);
    if (!(0.0 <= range[0] && range[0] <= range[1] && range[1] <= 0.9)) {
      b.FailMember("embedded_fraction", "must be [min, max] with 0 ≤ min ≤ max ≤ 0.9");
    }
    m.min_embedded_fraction = range[0];
    m.max_embedded_fraction = range[1];
  }
  m.prominent_diameter_m = NumberIn(b,
                                    "prominent_diameter_m",
                                    m.prominent_diameter_m,
                                    0,
                                    std::numeric_limits<double>::max(),
                                    "[0, ∞)");
  ReadPlacementAndFinish(b, m.max_overlap, m.max_attempts);
  return m;
}

TerrainModel ReadTerrain(const JsonReader& t) {
  TerrainModel m;
  m.wavelength_m = PositiveNumber(t, "wavelength_m", m.wavelength_m);
  m.smooth_fraction = NumberIn(t, "smooth_fraction", m.smooth_fraction, 0, 1, "[0, 1]");
  m.transition = NumberIn(t, "transition", m.transition, 0.001, 1, "[0.001, 1]");
  m.smooth_roughness = NumberIn(t, "smooth_roughness", m.smooth_roughness, 0, 1, "[0, 1]");
  m.smooth_crater_density =
      NumberIn(t, "smooth_crater_density", m.smooth_crater_density, 0, 1, "[0, 1]");
  m.smooth_boulder_density =
      NumberIn(t, "smooth_boulder_density", m.smooth_boulder_density, 0, 1, "[0, 1]");
  t.CheckAllKeysRead();
  return m;
}

ModelBase ReadBase(const JsonReader& base, const std::string& file) {
  const int given = base.Has("ellipsoid") + base.Has("mesh");
  if (given != 1) base.Fail("give exactly one of ellipsoid or mesh");
  ModelBase result;
  if (base.Has("ellipsoid")) {
    const JsonReader ellipsoid = base.Child("ellipsoid");
    const JsonReader axes = ellipsoid.Child("semi_axes_m");
    result.semi_axes_m = axes.AsVector3();
    if (!(result.semi_axes_m.minCoeff() > 0)) axes.Fail("semi-axes must be positive");
    ellipsoid.CheckAllKeysRead();
  } else {
    const JsonReader mesh = base.Child("mesh");
    result.kind = ModelBase::Kind::kMesh;
    const JsonReader path_field = mesh.Child("file");
    std::filesystem::path path = path_field.AsString();
    if (path.is_relative() && !file.empty())
      path = std::filesystem::path(file).parent_path() / path;
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error))
      path_field.Fail("mesh file not found: " + path.string());
    result.mesh_file = path.string();
    result.scale_to_m = PositiveNumber(mesh, "scale_to_m", 1.0);
    mesh.CheckAllKeysRead();
  }
  base.CheckAllKeysRead();
  return result;
}

// The keys that crater and boulder objects share: the size-frequency distribution and the
// placement limits.
nlohmann::json SfdAndPlacementJson(const PowerLawSfd& sfd, double max_overlap, int max_attempts) {
  return {{"count", sfd.count},
          {"min_diameter_m", sfd.min_diameter_m},
          {"max_diameter_m", sfd.max_diameter_m},
          {"sfd_exponent", sfd.exponent},
          {"max_overlap", max_overlap},
          {"max_attempts", max_attempts}};
}

nlohmann::json CratersJson(const CraterModel& c) {
  nlohmann::json json = SfdAndPlacementJson(c.sfd, c.max_overlap, c.max_attempts);
  json.update({{"depth_to_diameter", c.depth_to_diameter},
               {"rim_height_to_diameter", c.rim_height_to_diameter},
               {"ejecta_extent_radii", c.ejecta_extent_radii},
               {"ejecta_exponent", c.ejecta_exponent}});
  return json;
}

nlohmann::json BouldersJson(const BoulderModel& b) {
  nlohmann::json json = SfdAndPlacementJson(b.sfd, b.max_overlap, b.max_attempts);
  json.update({{"rock_meshes", b.rock_meshes},
               {"rock_frequency", b.rock_frequency},
               {"rock_irregularity", b.rock_irregularity},
               {"embedded_fraction", {b.min_embedded_fraction, b.max_embedded_fraction}},
               {"prominent_diameter_m", b.prominent_diameter_m}});
  return json;
}

// The examples' common form: an ellipsoid with fractal roughness, craters and boulders, and
// terrain units when given; every other field keeps its default.
ModelConfig ExampleBody(std::uint64_t seed,
                        const Eigen::Vector3d& semi_axes_m,
                        std::size_t target_faces,
                        std::vector<RoughnessOctave> roughness,
                        const CraterModel& craters,
                        const BoulderModel& boulders,
                        const std::optional<TerrainModel>& terrain = std::nullopt) {
  ModelConfig config;
  config.seed = seed;
  config.base.semi_axes_m = semi_axes_m;
  config.target_faces = target_faces;
  config.roughness = std::move(roughness);
  config.craters = craters;
  config.boulders = boulders;
  config.terrain = terrain;
  return config;
}

}  // namespace

std::vector<RoughnessOctave> FractalOctaves(double largest_wavelength_m,
                                            double amplitude_m,
                                            int octaves,
                                            double hurst) {
  std::vector<RoughnessOctave> result;
  for (int i = 0; i < octaves; ++i) {
    result.push_back(
        {largest_wavelength_m / std::ldexp(1.0, i), amplitude_m * std::pow(2.0, -hurst * i)});
  }
  return result;
}

ModelConfig ReadModelConfig(const nlohmann::json& json, const std::string& file) {
  return ReadModelConfig(JsonReader(json, file));
}

ModelConfig ReadModelConfig(const JsonReader& root) {
  const std::string& file = root.file();
  ModelConfig config;
  config.source_file = file;
  if (root.Has("seed")) {
    const JsonReader seed = root.Child("seed");
    if (!seed.value().is_number_unsigned()) seed.Fail("seed must be a non-negative integer");
    config.seed = seed.value().get<std::uint64_t>();
  }
  config.base = ReadBase(root.Child("base"), file);
  if (auto resolution = root.OptionalChild("resolution")) {
    config.target_faces = static_cast<std::size_t>(
        IntIn(*resolution, "target_faces", static_cast<int>(config.target_faces), 20, 50000000));
    resolution->CheckAllKeysRead();
  }
  if (auto roughness = root.OptionalChild("roughness"))
    config.roughness = ReadRoughness(*roughness);
  if (auto craters = root.OptionalChild("craters")) config.craters = ReadCraters(*craters);
  if (auto boulders = root.OptionalChild("boulders")) config.boulders = ReadBoulders(*boulders);
  if (auto terrain = root.OptionalChild("terrain")) config.terrain = ReadTerrain(*terrain);
  if (auto volume = root.OptionalChild("volume")) {
    config.volume_tolerance =
        NumberIn(*volume, "tolerance", config.volume_tolerance, 0, 1, "[0, 1]");
    config.restore_volume = volume->BoolOr("restore", config.restore_volume);
    volume->CheckAllKeysRead();
  }
  root.CheckAllKeysRead();
  return config;
}

ModelConfig ReadModelConfigFile(const std::string& path) {
  return ReadModelConfig(ParseJsonFile(path), path);
}

nlohmann::json ModelConfigToJson(const ModelConfig& config) {
  nlohmann::json base;
  if (config.base.kind == ModelBase::Kind::kEllipsoid) {
    const Eigen::Vector3d& a = config.base.semi_axes_m;
    base = {{"ellipsoid", {{"semi_axes_m", {a.x(), a.y(), a.z()}}}}};
  } else {
    base = {{"mesh", {{"file", config.base.mesh_file}, {"scale_to_m", config.base.scale_to_m}}}};
  }
  nlohmann::json json = {
      {"seed", config.seed},
      {"base", base},
      {"resolution", {{"target_faces", config.target_faces}}},
      {"volume", {{"tolerance", config.volume_tolerance}, {"restore", config.restore_volume}}}};
  if (!config.roughness.empty()) {
    nlohmann::json octaves = nlohmann::json::array();
    for (const RoughnessOctave& o : config.roughness)
      octaves.push_back({{"wavelength_m", o.wavelength_m}, {"amplitude_m", o.amplitude_m}});
    json["roughness"] = {{"octaves", octaves}};
  }
  if (config.craters) json["craters"] = CratersJson(*config.craters);
  if (config.boulders) json["boulders"] = BouldersJson(*config.boulders);
  if (config.terrain) {
    const TerrainModel& t = *config.terrain;
    json["terrain"] = {{"wavelength_m", t.wavelength_m},
                       {"smooth_fraction", t.smooth_fraction},
                       {"transition", t.transition},
                       {"smooth_roughness", t.smooth_roughness},
                       {"smooth_crater_density", t.smooth_crater_density},
                       {"smooth_boulder_density", t.smooth_boulder_density}};
  }
  return json;
}

const std::vector<std::string>& ExampleModelNames() {
  static const std::vector<std::string> names = {"rubble", "comet"};
  return names;
}

ModelConfig ExampleModel(const std::string& name) {
  if (name == "rubble") {
    // A ~500 m rubble pile in the spirit of Itokawa or Bennu: a lumpy ellipsoid, few large
    // craters (rubble piles erase them), a steep boulder size-frequency distribution.
    return ExampleBody(2026,
                       {300.0, 220.0, 180.0},
                       500000,
                       FractalOctaves(160.0, 9.0, 7, 0.9),
                       {.sfd = {120, 12.0, 150.0, 2.0}, .depth_to_diameter = 0.15},
                       {.sfd = {6000, 1.5, 40.0, 3.0}, .prominent_diameter_m = 10.0});
  }
  if (name == "comet") {
    // A 2 km comet-like nucleus: smooth dust-covered units beside rough, pitted, boulder-strewn
    // terrain (67P-like), from a noise mask.
    return ExampleBody(
        67,
        {2000.0, 1300.0, 1100.0},
        600000,
        FractalOctaves(900.0, 60.0, 8, 0.85),
        {.sfd = {400, 30.0, 400.0, 2.2}, .depth_to_diameter = 0.25, .rim_height_to_diameter = 0.02},
        {.sfd = {3000, 4.0, 60.0, 3.2}, .prominent_diameter_m = 20.0},
        TerrainModel{.wavelength_m = 1800.0, .smooth_fraction = 0.45});
  }
  std::string list;
  for (const std::string& known : ExampleModelNames()) list += (list.empty() ? "" : ", ") + known;
  throw InputError("unknown example model '" + name + "' (known: " + list + ")");
}

}  // namespace celestim
