// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "noise/noise_config.h"

#include <array>
#include <filesystem>
#include <map>
#include <mutex>
#include <tuple>
#include <type_traits>
#include <utility>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/random.h"

namespace celestim {
namespace {

using Json = nlohmann::json;
using JsonPointer = nlohmann::json::json_pointer;

// ---- Reading the block form --------------------------------------------------------------

std::pair<double, double> NumberOrPair(const JsonReader& reader) {
  if (reader.value().is_array()) {
    const std::vector<double> v = reader.AsNumbers(2);
    return {v[0], v[1]};
  }
  const double x = reader.AsFiniteNumber();
  return {x, x};
}

std::pair<int, int> IntOrPair(const JsonReader& reader) {
  if (reader.value().is_array()) {
    if (reader.ArraySize() != 2) reader.Fail("expected an integer or an array of 2 integers");
    return {reader.Element(0).AsInt(), reader.Element(1).AsInt()};
  }
  const int x = reader.AsInt();
  return {x, x};
}

// [min, max] as an array, or one number for both.
void ReadRange(const JsonReader& block, const std::string& key, double& lo, double& hi) {
  if (const auto range = block.OptionalChild(key)) std::tie(lo, hi) = NumberOrPair(*range);
}

GaussianBlurOptions ReadGaussianBlur(const JsonReader& b) {
  GaussianBlurOptions o;
  if (const auto sigma = b.OptionalChild("sigma_px")) {
    std::tie(o.sigma_vertical_px, o.sigma_horizontal_px) = NumberOrPair(*sigma);
  }
  if (const auto size = b.OptionalChild("filter_size_px")) {
    std::tie(o.filter_rows, o.filter_cols) = IntOrPair(*size);
  }
  return o;
}

MotionBlurOptions ReadMotionBlur(const JsonReader& b) {
  MotionBlurOptions o;
  o.length_px = b.NumberOr("length_px", o.length_px);
  o.angle_deg = b.NumberOr("angle_deg", o.angle_deg);
  return o;
}

GenericNoiseType ReadNoiseType(const JsonReader& b) {
  const std::string name = b.StringOr("type", "gaussian");
  if (name == "gaussian") return GenericNoiseType::kGaussian;
  if (name == "salt_pepper" || name == "salt & pepper") return GenericNoiseType::kSaltPepper;
  if (name == "speckle") return GenericNoiseType::kSpeckle;
  if (name == "poisson") return GenericNoiseType::kPoisson;
  b.FailMember("type", "unknown noise type (known: gaussian, salt_pepper, speckle, poisson)");
}

GenericNoiseOptions ReadGenericNoise(const JsonReader& b) {
  GenericNoiseOptions o;
  o.type = ReadNoiseType(b);
  o.mean = b.NumberOr("mean", o.mean);
  // imnoise's default variance: 0.01 for gaussian, 0.05 for speckle.
  o.variance = b.NumberOr("variance", o.type == GenericNoiseType::kSpeckle ? 0.05 : 0.01);
  o.density = b.NumberOr("density", o.density);
  o.salt_fraction = b.NumberOr("salt_fraction", o.salt_fraction);
  o.counts_at_full_scale = b.NumberOr("counts_at_full_scale", o.counts_at_full_scale);
  return o;
}

GammaOptions ReadGamma(const JsonReader& b) {
  GammaOptions o;
  o.gamma = b.NumberOr("gamma", o.gamma);
  if (const auto range = b.OptionalChild("input_range")) {
    const std::vector<double> v = range->AsNumbers(2);
    o.low_in = v[0];
    o.high_in = v[1];
  }
  if (const auto range = b.OptionalChild("output_range")) {
    const std::vector<double> v = range->AsNumbers(2);
    o.low_out = v[0];
    o.high_out = v[1];
  }
  return o;
}

BrightnessOptions ReadBrightness(const JsonReader& b) {
  BrightnessOptions o;
  o.gain = b.NumberOr("gain", o.gain);
  return o;
}

DeadPixelsOptions ReadDeadPixels(const JsonReader& b) {
  DeadPixelsOptions o;
  o.count = b.IntOr("count", o.count);
  if (const auto pixels = b.OptionalChild("pixels")) {
    for (std::size_t i = 0; i < pixels->ArraySize(); ++i) {
      const JsonReader pixel = pixels->Element(i);
      if (pixel.ArraySize() != 2) pixel.Fail("expected [x, y] (column, row)");
      o.pixels.emplace_back(pixel.Element(0).AsInt(), pixel.Element(1).AsInt());
    }
  }
  o.value = b.NumberOr("value", o.value);
  if (const auto frame = b.OptionalChild("pixels_frame_px")) {
    const std::vector<double> size = frame->AsNumbers(2);
    if (!(size[0] >= 1 && size[1] >= 1 && size[0] <= 1e6 && size[1] <= 1e6) ||
        size[0] != std::floor(size[0]) || size[1] != std::floor(size[1])) {
      frame->Fail("expected [width, height], whole pixels ≥ 1");
    }
    o.pixels_frame = {static_cast<int>(size[0]), static_cast<int>(size[1])};
  }
  return o;
}

DeadBucketsOptions ReadDeadBuckets(const JsonReader& b) {
  DeadBucketsOptions o;
  o.rows = b.IntOr("rows", o.rows);
  o.columns = b.IntOr("columns", o.columns);
  o.random = b.IntOr("random", o.random);
  o.row_probability = b.NumberOr("row_probability", o.row_probability);
  o.value = b.NumberOr("value", o.value);
  return o;
}

BloomingOptions ReadBlooming(const JsonReader& b) {
  BloomingOptions o;
  o.sigma_px = b.NumberOr("sigma_px", o.sigma_px);
  o.threshold = b.NumberOr("threshold", o.threshold);
  o.amplitude = b.NumberOr("amplitude", o.amplitude);
  return o;
}

RadiationOptions ReadRadiation(const JsonReader& b) {
  RadiationOptions o;
  o.count = b.IntOr("count", o.count);
  ReadRange(b, "length_px", o.length_min_px, o.length_max_px);
  ReadRange(b, "intensity", o.intensity_min, o.intensity_max);
  o.width_px = b.NumberOr("width_px", o.width_px);
  return o;
}

// A map file of the pixel_defects block, relative to the Noise JSON's folder; read once per
// process (keyed by path, size and time of change), since every image's draw reads the block.
cv::Mat ReadDefectMap(const JsonReader& b, const std::string& key, std::string& resolved) {
  namespace fs = std::filesystem;
  const fs::path given(b.String(key));
  const fs::path path = given.is_absolute() ? given : fs::path(b.file()).parent_path() / given;
  resolved = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) b.FailMember(key, "no such file: " + resolved);
  const auto stamp =
      std::make_tuple(resolved, fs::file_size(path, error), fs::last_write_time(path, error));
  static std::mutex mutex;
  static std::map<std::string, std::pair<std::remove_const_t<decltype(stamp)>, cv::Mat>> cache;
  std::lock_guard lock(mutex);
  auto it = cache.find(resolved);
  if (it != cache.end() && it->second.first == stamp) return it->second.second;
  cv::Mat map = ReadImage(resolved);
  if (map.channels() != 1) b.FailMember(key, "must be a single-channel image: " + resolved);
  if (key == "dead_map") {
    if (map.depth() != CV_8U && map.depth() != CV_16U)
      b.FailMember(key, "must be an 8/16-bit mask: " + resolved);
    map = map != 0;  // CV_8UC1, 255 where dead
  } else {
    map.convertTo(map, CV_32F);
  }
  cache.insert_or_assign(resolved, std::make_pair(stamp, map));
  return map;
}

PixelDefectOptions ReadPixelDefects(const JsonReader& b) {
  PixelDefectOptions o;
  if (b.Has("dead_map")) o.dead = ReadDefectMap(b, "dead_map", o.dead_map_file);
  if (b.Has("hot_map")) o.hot_e_per_s = ReadDefectMap(b, "hot_map", o.hot_map_file);
  return o;
}

CosmicRayOptions ReadCosmicRays(const JsonReader& b) {
  CosmicRayOptions o;
  o.rate_per_cm2_s = b.NumberOr("rate_per_cm2_s", o.rate_per_cm2_s);
  o.pixel_pitch_um = b.NumberOr("pixel_pitch_um", o.pixel_pitch_um);
  ReadRange(b, "length_px", o.length_min_px, o.length_max_px);
  o.charge_e_per_px = b.NumberOr("charge_e_per_px", o.charge_e_per_px);
  return o;
}

std::uint64_t ReadUnsigned(const JsonReader& reader) {
  const Json& v = reader.value();
  if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<std::int64_t>() < 0)) {
    reader.Fail("expected a non-negative integer");
  }
  return v.get<std::uint64_t>();
}

EmvaSensorOptions ReadSensor(const JsonReader& b) {
  EmvaSensorOptions o;
  const std::string unit = b.StringOr("input_unit", "electrons");
  if (unit == "photons") {
    o.input_unit = EmvaSensorOptions::InputUnit::kPhotons;
  } else if (unit != "electrons") {
    b.FailMember("input_unit", "expected \"electrons\" or \"photons\"");
  }
  o.quantum_efficiency = b.NumberOr("quantum_efficiency", o.quantum_efficiency);
  o.gain_dn_per_e = b.NumberOr("gain_dn_per_e", o.gain_dn_per_e);
  o.dark_noise_e = b.NumberOr("dark_noise_e", o.dark_noise_e);
  o.dark_offset_dn = b.NumberOr("dark_offset_dn", o.dark_offset_dn);
  o.dark_current_e_per_s = b.NumberOr("dark_current_e_per_s", o.dark_current_e_per_s);
  o.exposure_s = b.NumberOr("exposure_s", o.exposure_s);
  o.full_well_e = b.NumberOr("full_well_e", o.full_well_e);
  o.bit_depth = b.IntOr("bit_depth", o.bit_depth);
  o.prnu_percent = b.NumberOr("prnu_percent", o.prnu_percent);
  o.dsnu_e = b.NumberOr("dsnu_e", o.dsnu_e);
  if (const auto seed = b.OptionalChild("camera_seed")) o.camera_seed = ReadUnsigned(*seed);
  return o;
}

// An OptionError at its field; a field such as "length_px/1" is a JSON Pointer below the block.
[[noreturn]] void FailAtField(const JsonReader& block, const OptionError& e) {
  if (e.field().find('/') == std::string::npos) block.FailMember(e.field(), e.problem());
  const JsonPointer pointer("/" + e.field());
  const Json& value = block.value();
  const std::string text = value.contains(pointer) ? JsonValueText(value.at(pointer)) : "";
  throw ConfigError(block.file(), block.ChildPath(e.field()), text, e.problem());
}

// A step block: absent or "enabled": false gives nullopt. Fields of a disabled block are still
// read and checked, so that a typo never hides behind a switch.
template <typename Options>
std::optional<Options> ReadStep(const JsonReader& root,
                                const std::string& key,
                                Options (*read)(const JsonReader&)) {
  const std::optional<JsonReader> block = root.OptionalChild(key);
  if (!block) return std::nullopt;
  const bool enabled = block->BoolOr("enabled", true);
  const Options options = read(*block);
  block->CheckAllKeysRead();
  try {
    options.Check();
  } catch (const OptionError& e) {
    FailAtField(*block, e);
  }
  if (!enabled) return std::nullopt;
  return options;
}

// ---- Writing the block form --------------------------------------------------------------

const char* NoiseTypeName(GenericNoiseType type) {
  switch (type) {
    case GenericNoiseType::kGaussian:
      return "gaussian";
    case GenericNoiseType::kSaltPepper:
      return "salt_pepper";
    case GenericNoiseType::kSpeckle:
      return "speckle";
    case GenericNoiseType::kPoisson:
      return "poisson";
  }
  return "gaussian";
}

Json PixelsJson(const std::vector<cv::Point>& pixels) {
  Json array = Json::array();
  for (const cv::Point& p : pixels) array.push_back({p.x, p.y});
  return array;
}

Json PointJson(const cv::Point2d& p) { return Json::array({p.x, p.y}); }

// ---- CORTO's parameter names (corto-formats.md §7) -----------------------------------------

constexpr std::array<const char*, 23> kCortoKeys = {
    "sigma_blur",    "motion_length", "motion_theta", "sensor_noise_type",
    "mean",          "variance",      "amount",       "ratio",
    "bright",        "n_dead_px",     "dead_px_x",    "dead_px_y",
    "n_sat_buckets", "blooms",        "blooms_val",   "sigma_blooms",
    "rad",           "n_rad_strides", "L_min_s",      "L_max_s",
    "I_min_s",       "I_max_s",       "rad_linewidth"};

bool IsCortoForm(const Json& json) {
  if (!json.is_object()) return false;
  for (const char* key : kCortoKeys) {
    if (json.contains(key)) return true;
  }
  return false;
}

Json FlagToBool(const JsonReader& r) {
  if (r.value().is_boolean()) return r.value();
  if (r.value().is_number_integer()) {
    const auto v = r.value().get<std::int64_t>();
    if (v == 0 || v == 1) return v == 1;
  }
  r.Fail("expected 0 or 1");
}

Json CortoNoiseType(const JsonReader& r) {
  const std::string name = r.AsString();
  if (name == "gaussian" || name == "poisson" || name == "speckle") return name;
  if (name == "salt_pepper" || name == "salt & pepper" || name == "s&p") return "salt_pepper";
  r.Fail("unknown sensor_noise_type (known: gaussian, poisson, speckle, salt_pepper)");
}

// CORTO's flat dictionary in block form, with the path each block field came from.
struct CortoConversion {
  Json document = Json::object();
  std::map<std::string, std::string> source_paths;  // block-form path → CORTO path

  // The CORTO path of a block-form path: the longest mapped prefix ending at a component.
  std::string SourcePath(const std::string& path) const {
    for (std::string prefix = path; !prefix.empty();) {
      const auto found = source_paths.find(prefix);
      if (found != source_paths.end()) return found->second + path.substr(prefix.size());
      const auto slash = prefix.rfind('/');
      prefix.resize(slash == std::string::npos ? 0 : slash);
    }
    return path;
  }

  void Put(const std::string& path, Json value, const std::string& corto_key) {
    document[JsonPointer(path)] = std::move(value);
    source_paths[path] = "/" + corto_key;
  }
  void Copy(const JsonReader& corto, const std::string& key, const std::string& path) {
    if (corto.Has(key)) Put(path, corto.Child(key).value(), key);
  }
};

// dead_px_x / dead_px_y list the pixels (the first n_dead_px of them); without the lists,
// n_dead_px pixels are drawn at random. CORTO sets them to 255: hot pixels.
void ConvertCortoDeadPixels(const JsonReader& corto, CortoConversion& out) {
  const bool listed = corto.Has("dead_px_x") || corto.Has("dead_px_y");
  if (!listed) {
    out.Copy(corto, "n_dead_px", "/dead_pixels/count");
  } else {
    const JsonReader xs = corto.Child("dead_px_x");
    const JsonReader ys = corto.Child("dead_px_y");
    if (xs.ArraySize() != ys.ArraySize()) ys.Fail("dead_px_x and dead_px_y differ in length");
    std::size_t n = xs.ArraySize();
    if (corto.Has("n_dead_px")) {
      const int count = corto.Int("n_dead_px");
      if (count < 0 || static_cast<std::size_t>(count) > n) {
        corto.FailMember("n_dead_px", "must be in [0, length of dead_px_x]");
      }
      n = static_cast<std::size_t>(count);
    }
    Json pixels = Json::array();
    for (std::size_t i = 0; i < n; ++i) {
      pixels.push_back({xs.Element(i).AsInt(), ys.Element(i).AsInt()});
    }
    out.Put("/dead_pixels/pixels", std::move(pixels), "dead_px_x");
    // CORTO lists them in a 2048 × 2048 frame whatever the image size (corto-formats.md §7).
    out.Put("/dead_pixels/pixels_frame_px", Json::array({2048, 2048}), "dead_px_x");
  }
  if (out.document.contains("dead_pixels")) out.document["dead_pixels"]["value"] = 1.0;
}

void ConvertCortoRadiation(const JsonReader& corto, CortoConversion& out) {
  if (corto.Has("rad")) {
    out.Put("/radiation_lines/enabled", FlagToBool(corto.Child("rad")), "rad");
  }
  out.Copy(corto, "n_rad_strides", "/radiation_lines/count");
  const RadiationOptions defaults;
  const std::array<std::array<const char*, 2>, 2> ranges = {
      {{"L_min_s", "L_max_s"}, {"I_min_s", "I_max_s"}}};
  const std::array<const char*, 2> fields = {"length_px", "intensity"};
  const std::array<std::array<double, 2>, 2> fallback = {
      {{defaults.length_min_px, defaults.length_max_px},
       {defaults.intensity_min, defaults.intensity_max}}};
  for (std::size_t i = 0; i < 2; ++i) {
    if (!corto.Has(ranges[i][0]) && !corto.Has(ranges[i][1])) continue;
    Json range = Json::array();
    for (std::size_t j = 0; j < 2; ++j) {
      range.push_back(corto.Has(ranges[i][j]) ? corto.Child(ranges[i][j]).value()
                                              : Json(fallback[i][j]));
      const std::string path =
          std::string("/radiation_lines/") + fields[i] + "/" + std::to_string(j);
      out.source_paths[path] = std::string("/") + ranges[i][j];
    }
    out.document["radiation_lines"][fields[i]] = std::move(range);
  }
  out.Copy(corto, "rad_linewidth", "/radiation_lines/width_px");
}

CortoConversion ConvertCorto(const JsonReader& corto) {
  CortoConversion out;
  out.Copy(corto, "sigma_blur", "/gaussian_blur/sigma_px");
  out.Copy(corto, "motion_length", "/motion_blur/length_px");
  out.Copy(corto, "motion_theta", "/motion_blur/angle_deg");
  if (corto.Has("sensor_noise_type")) {
    out.Put("/generic_noise/type",
            CortoNoiseType(corto.Child("sensor_noise_type")),
            "sensor_noise_type");
  }
  out.Copy(corto, "mean", "/generic_noise/mean");
  out.Copy(corto, "variance", "/generic_noise/variance");
  out.Copy(corto, "amount", "/generic_noise/density");
  out.Copy(corto, "ratio", "/generic_noise/salt_fraction");
  out.Copy(corto, "bright", "/gamma/gamma");
  ConvertCortoDeadPixels(corto, out);
  if (corto.Has("n_sat_buckets")) {
    out.Copy(corto, "n_sat_buckets", "/dead_buckets/random");
    out.document["dead_buckets"]["value"] = 1.0;  // CORTO's buckets are saturated
  }
  if (corto.Has("blooms")) {
    out.Put("/blooming/enabled", FlagToBool(corto.Child("blooms")), "blooms");
  }
  if (corto.Has("blooms_val")) {
    // CORTO compares 8-bit DN with blooms_val; the threshold is an intensity.
    out.Put("/blooming/threshold", corto.Child("blooms_val").AsFiniteNumber() / 255, "blooms_val");
  }
  out.Copy(corto, "sigma_blooms", "/blooming/sigma_px");
  ConvertCortoRadiation(corto, out);
  corto.CheckAllKeysRead();
  return out;
}

// ---- Errors at the right place -------------------------------------------------------------

// The problem text of a ConfigError (its message is "file: path: problem (value: v)").
std::string ProblemOf(const ConfigError& e) {
  std::string text = e.what();
  const std::string prefix = e.file() + ": " + e.json_path() + ": ";
  if (text.starts_with(prefix)) text = text.substr(prefix.size());
  const std::string suffix = " (value: " + e.value() + ")";
  if (!e.value().empty() && text.ends_with(suffix)) text.resize(text.size() - suffix.size());
  return text;
}

// The options of a document without distributions, in either form. Errors name the path as
// written (a CORTO key for the CORTO form, with the value written there).
NoiseOptions ReadAsWritten(const Json& document, const std::string& file, bool corto_form) {
  if (!corto_form) return ReadNoiseOptions(JsonReader(document, file));
  const CortoConversion conversion = ConvertCorto(JsonReader(document, file));
  try {
    return ReadNoiseOptions(JsonReader(conversion.document, file));
  } catch (const ConfigError& e) {
    const std::string path = conversion.SourcePath(e.json_path());
    if (path == e.json_path()) throw;
    const JsonPointer pointer(path);
    const std::string value = document.contains(pointer) ? JsonValueText(document.at(pointer)) : "";
    // The problem is stated for the block field, whose units may differ (blooms_val is in DN).
    throw ConfigError(file, path, value, ProblemOf(e) + " (as " + e.json_path() + ")");
  }
}

// As ReadAsWritten, with `context` (the values drawn) appended to any error.
NoiseOptions ReadWithContext(const Json& document,
                             const NoiseConfig& config,
                             const std::string& context) {
  try {
    return ReadAsWritten(document, config.source_file, config.corto_form);
  } catch (const ConfigError& e) {
    if (context.empty()) throw;
    std::string problem = ProblemOf(e);
    if (problem.starts_with("expected an integer")) {
      problem += " (add \"integer\": true to the distribution of an integer field)";
    }
    throw ConfigError(e.file(), e.json_path(), e.value(), problem + "; " + context);
  }
}

// Every random parameter at each of its bounds (the others at their first bound) must give valid
// options, so that no image of a run can fail on a single out-of-range draw.
void CheckDrawBounds(const NoiseConfig& config) {
  Json base = config.document;
  for (const RandomParameter& p : config.random_parameters) {
    base[JsonPointer(p.path)] = p.distribution.Extremes().front();
  }
  ReadWithContext(base,
                  config,
                  config.random_parameters.empty()
                      ? ""
                      : "with every random parameter at the first value its distribution can draw");
  for (const RandomParameter& p : config.random_parameters) {
    for (const Json& value : p.distribution.Extremes()) {
      Json trial = base;
      trial[JsonPointer(p.path)] = value;
      ReadWithContext(
          trial,
          config,
          "when " + p.path + " is " + value.dump() + ", a value its distribution can draw");
    }
  }
}

}  // namespace

NoiseOptions ReadNoiseOptions(const JsonReader& root) {
  NoiseOptions o;
  root.Ignore("seed");
  root.Ignore("description");
  o.gaussian_blur = ReadStep(root, "gaussian_blur", ReadGaussianBlur);
  o.motion_blur = ReadStep(root, "motion_blur", ReadMotionBlur);
  o.sensor = ReadStep(root, "sensor", ReadSensor);
  o.generic_noise = ReadStep(root, "generic_noise", ReadGenericNoise);
  o.gamma = ReadStep(root, "gamma", ReadGamma);
  o.brightness = ReadStep(root, "brightness", ReadBrightness);
  o.dead_pixels = ReadStep(root, "dead_pixels", ReadDeadPixels);
  o.dead_buckets = ReadStep(root, "dead_buckets", ReadDeadBuckets);
  o.blooming = ReadStep(root, "blooming", ReadBlooming);
  o.radiation_lines = ReadStep(root, "radiation_lines", ReadRadiation);
  o.pixel_defects = ReadStep(root, "pixel_defects", ReadPixelDefects);
  if (o.pixel_defects && !o.sensor) root.FailMember("pixel_defects", kPixelDefectsNeedASensor);
  o.cosmic_rays = ReadStep(root, "cosmic_rays", ReadCosmicRays);
  if (o.cosmic_rays && !o.sensor) root.FailMember("cosmic_rays", kCosmicRaysNeedASensor);
  root.CheckAllKeysRead();
  return o;
}

NoiseConfig ReadNoiseConfig(const Json& json, const std::string& source_name) {
  NoiseConfig config;
  config.source_file = source_name;
  config.document = json;
  const JsonReader root(json, source_name);
  if (!json.is_object()) root.Fail("a Noise JSON must be an object");
  config.corto_form = IsCortoForm(json);
  if (!config.corto_form) {
    if (const auto seed = root.OptionalChild("seed")) config.seed = ReadUnsigned(*seed);
    if (root.Has("description")) root.Child("description").AsString();
  }
  config.random_parameters = FindRandomParameters(root);
  CheckDrawBounds(config);
  return config;
}

NoiseConfig LoadNoiseConfig(const std::string& path) {
  return ReadNoiseConfig(ParseJsonFile(path), path);
}

SampledNoiseOptions SampleNoiseOptions(const NoiseConfig& config, std::uint64_t image_seed) {
  SampledDocument draw = SampleParameters(config.document, config.random_parameters, image_seed);
  SampledNoiseOptions result;
  result.options =
      ReadWithContext(draw.document, config, "drawn for image seed " + std::to_string(image_seed));
  result.sampled = std::move(draw.sampled);
  return result;
}

std::uint64_t ImageSeed(std::uint64_t run_seed, const std::string& image_name) {
  return MixBits(MixBits(run_seed) ^ StableHash(image_name));
}

Json NoiseOptionsToJson(const NoiseOptions& options) {
  Json j = Json::object();
  if (const auto& o = options.gaussian_blur) {
    j["gaussian_blur"] = {{"sigma_px", {o->sigma_vertical_px, o->sigma_horizontal_px}},
                          {"filter_size_px", {o->Rows(), o->Cols()}}};
  }
  if (const auto& o = options.motion_blur) {
    j["motion_blur"] = {{"length_px", o->length_px}, {"angle_deg", o->angle_deg}};
  }
  if (const auto& o = options.sensor) {
    j["sensor"] = {
        {"input_unit",
         o->input_unit == EmvaSensorOptions::InputUnit::kPhotons ? "photons" : "electrons"},
        {"quantum_efficiency", o->quantum_efficiency},
        {"gain_dn_per_e", o->gain_dn_per_e},
        {"dark_noise_e", o->dark_noise_e},
        {"dark_offset_dn", o->dark_offset_dn},
        {"dark_current_e_per_s", o->dark_current_e_per_s},
        {"exposure_s", o->exposure_s},
        {"full_well_e", o->full_well_e},
        {"bit_depth", o->bit_depth},
        {"prnu_percent", o->prnu_percent},
        {"dsnu_e", o->dsnu_e},
        {"camera_seed", o->camera_seed}};
  }
  if (const auto& o = options.generic_noise) {
    j["generic_noise"] = {{"type", NoiseTypeName(o->type)},
                          {"mean", o->mean},
                          {"variance", o->variance},
                          {"density", o->density},
                          {"salt_fraction", o->salt_fraction},
                          {"counts_at_full_scale", o->counts_at_full_scale}};
  }
  if (const auto& o = options.gamma) {
    j["gamma"] = {{"gamma", o->gamma},
                  {"input_range", {o->low_in, o->high_in}},
                  {"output_range", {o->low_out, o->high_out}}};
  }
  if (const auto& o = options.brightness) j["brightness"] = {{"gain", o->gain}};
  if (const auto& o = options.dead_pixels) {
    j["dead_pixels"] = {
        {"count", o->count}, {"pixels", PixelsJson(o->pixels)}, {"value", o->value}};
    if (!o->pixels_frame.empty()) {
      j["dead_pixels"]["pixels_frame_px"] = {o->pixels_frame.width, o->pixels_frame.height};
    }
  }
  if (const auto& o = options.dead_buckets) {
    j["dead_buckets"] = {{"rows", o->rows},
                         {"columns", o->columns},
                         {"random", o->random},
                         {"row_probability", o->row_probability},
                         {"value", o->value}};
  }
  if (const auto& o = options.blooming) {
    j["blooming"] = {
        {"sigma_px", o->sigma_px}, {"threshold", o->threshold}, {"amplitude", o->amplitude}};
  }
  if (const auto& o = options.radiation_lines) {
    j["radiation_lines"] = {{"count", o->count},
                            {"length_px", {o->length_min_px, o->length_max_px}},
                            {"intensity", {o->intensity_min, o->intensity_max}},
                            {"width_px", o->width_px}};
  }
  if (const auto& o = options.pixel_defects) {
    j["pixel_defects"] = Json::object();
    if (!o->dead_map_file.empty()) j["pixel_defects"]["dead_map"] = o->dead_map_file;
    if (!o->hot_map_file.empty()) j["pixel_defects"]["hot_map"] = o->hot_map_file;
  }
  if (const auto& o = options.cosmic_rays) {
    j["cosmic_rays"] = {{"rate_per_cm2_s", o->rate_per_cm2_s},
                        {"pixel_pitch_um", o->pixel_pitch_um},
                        {"length_px", {o->length_min_px, o->length_max_px}},
                        {"charge_e_per_px", o->charge_e_per_px}};
  }
  return j;
}

Json NoiseRecordToJson(const NoiseRecord& record) {
  Json lines = Json::array();
  for (const RadiationLine& line : record.radiation_lines) {
    lines.push_back({{"start_px", PointJson(line.start_px)},
                     {"end_px", PointJson(line.end_px)},
                     {"intensity", line.intensity},
                     {"width_px", line.width_px}});
  }
  Json hits = Json::array();
  for (const CosmicRayHit& hit : record.cosmic_rays) {
    hits.push_back({{"start_px", PointJson(hit.start_px)},
                    {"end_px", PointJson(hit.end_px)},
                    {"charge_e", hit.charge_e}});
  }
  return {{"applied_steps", record.applied},
          {"skipped_steps", record.skipped},
          {"dead_pixels", PixelsJson(record.dead_pixels)},
          {"dead_rows", record.dead_rows},
          {"dead_columns", record.dead_columns},
          {"blooming_pixels", record.blooming_pixels},
          {"radiation_lines", std::move(lines)},
          {"cosmic_rays", std::move(hits)},
          {"pixel_defects",
           {{"dead_pixels", record.pixel_defects.dead}, {"hot_pixels", record.pixel_defects.hot}}}};
}

}  // namespace celestim
