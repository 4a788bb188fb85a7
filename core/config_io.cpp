// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/config_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "core/errors.h"
#include "core/json_reader.h"
#include "core/label_catalog.h"
#include "core/mesh_io.h"
#include "core/model_config.h"
#include "core/record_json.h"
#include "core/reflectance_catalog.h"

namespace celestim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

CameraModel ReadCamera(const JsonReader& camera) {
  const JsonReader resolution = camera.Child("resolution_px");
  resolution.AsNumbers(2);  // exactly two numbers, before checking that they are integers
  const int width = resolution.Element(0).AsInt();
  const int height = resolution.Element(1).AsInt();
  if (width < 1 || width > 65536 || height < 1 || height > 65536) {
    resolution.Fail("resolution must be two integers in [1, 65536]");
  }
  const bool has_fov = camera.Has("fov_deg");
  const bool has_focal = camera.Has("focal_length_mm");
  if (has_fov == has_focal) {
    camera.Fail("give exactly one of fov_deg or focal_length_mm (with pixel_pitch_um)");
  }
  // Pixel height over width (vertical over horizontal pitch): raw frames of some line-scan and
  // framing cameras are read with taller or wider pixels, so fy = fx / pixel_aspect.
  double aspect = 1.0;
  if (camera.Has("pixel_aspect")) {
    aspect = camera.Number("pixel_aspect");
    if (!(aspect >= 1e-3 && aspect <= 1e3))
      camera.FailMember("pixel_aspect", "must be in [0.001, 1000] (pixel height / width)");
  }
  double f_px = 0;  // along the image width (x)
  if (has_fov) {
    const JsonReader fov = camera.Child("fov_deg");
    const double fov_deg = fov.AsFiniteNumber();
    if (!(fov_deg > 0 && fov_deg < 180)) fov.Fail("field of view must be in (0, 180) degrees");
    const std::string axis = camera.StringOr("fov_axis", "width");
    bool across_height = false;
    if (axis == "height") {
      across_height = true;
    } else if (axis == "larger") {
      across_height = height > width;
    } else if (axis != "width") {
      camera.FailMember("fov_axis", "expected \"width\", \"height\" or \"larger\"");
    }
    const double extent_px = across_height ? height : width;
    f_px = 0.5 * extent_px / std::tan(0.5 * fov_deg * kDegToRad);
    if (across_height) f_px *= aspect;  // the field of view fixed fy
  } else {
    const double focal_mm = camera.Number("focal_length_mm");
    if (!(focal_mm > 0)) camera.FailMember("focal_length_mm", "focal length must be positive");
    const double pitch_um = camera.Number("pixel_pitch_um");
    if (!(pitch_um > 0)) camera.FailMember("pixel_pitch_um", "pixel pitch must be positive");
    f_px = focal_mm * 1e-3 / (pitch_um * 1e-6);
  }
  double cx = 0.5 * width, cy = 0.5 * height;
  if (auto pp = camera.OptionalChild("principal_point_px")) {
    const auto c = pp->AsNumbers(2);
    cx = c[0];
    cy = c[1];
  }
  BrownConrady distortion;
  if (auto d = camera.OptionalChild("distortion")) {
    distortion.k1 = d->NumberOr("k1", 0);
    distortion.k2 = d->NumberOr("k2", 0);
    distortion.k3 = d->NumberOr("k3", 0);
    distortion.p1 = d->NumberOr("p1", 0);
    distortion.p2 = d->NumberOr("p2", 0);
    d->CheckAllKeysRead();
  }
  camera.Ignore("line_scan");  // read by ReadScene
  camera.CheckAllKeysRead();
  CameraModel model(width, height, f_px, f_px / aspect, cx, cy, distortion);
  if (model.CornerDistortedRadius() >= model.MaxDistortedRadius()) {
    camera.FailMember(
        "distortion",
        "the radial distortion folds back at r = " + JsonValueText(model.FoldRadius()) +
            " (largest distorted radius " + JsonValueText(model.MaxDistortedRadius()) +
            ") inside the image, whose corners are at distorted radius " +
            JsonValueText(model.CornerDistortedRadius()) +
            ": some pixels see no ray (check k1, k2, k3 and the focal length)");
  }
  return model;
}

double PositiveMember(const JsonReader& reader, const std::string& key, double fallback) {
  const double value = reader.NumberOr(key, fallback);
  if (!(value > 0)) reader.FailMember(key, "must be positive");
  return value;
}

// A number in [min_value, max_value], or `fallback` when absent.
double NumberInRange(const JsonReader& reader,
                     const std::string& key,
                     double fallback,
                     double min_value,
                     double max_value) {
  const double value = reader.NumberOr(key, fallback);
  if (!(value >= min_value && value <= max_value)) {
    reader.FailMember(
        key, "must be in [" + JsonValueText(min_value) + ", " + JsonValueText(max_value) + "]");
  }
  return value;
}

void ReadSun(const JsonReader& sun, SunDesc& out) {
  if (sun.Has("irradiance_W_m2")) out.irradiance_W_m2 = PositiveMember(sun, "irradiance_W_m2", 1.0);
  if (sun.Has("distance_au")) out.distance_au = PositiveMember(sun, "distance_au", 1.0);
  out.extended_disk = sun.BoolOr("extended_disk", out.extended_disk);
  sun.CheckAllKeysRead();
}

std::string ResolveExistingFile(const JsonReader& field,
                                const std::string& config_file,
                                const std::string& what);

// A {"wavelength_nm": [...], <value_key>: [...]} table: increasing wavelengths, values in
// [0, max_value].
SpectralTable ReadSpectralTable(const JsonReader& node,
                                const std::string& value_key,
                                double max_value) {
  const JsonReader wavelengths = node.Child("wavelength_nm");
  const JsonReader values = node.Child(value_key);
  if (wavelengths.ArraySize() < 2) wavelengths.Fail("needs at least two wavelengths");
  if (values.ArraySize() != wavelengths.ArraySize()) {
    values.Fail("has " + std::to_string(values.ArraySize()) + " values for " +
                std::to_string(wavelengths.ArraySize()) + " wavelengths");
  }
  SpectralTable table;
  table.wavelength_nm = wavelengths.AsNumbers(wavelengths.ArraySize());
  table.value = values.AsNumbers(values.ArraySize());
  for (std::size_t i = 0; i < table.value.size(); ++i) {
    if (!(table.wavelength_nm[i] >= 100 && table.wavelength_nm[i] <= 20000))
      wavelengths.Element(i).Fail("must be in [100, 20000] nm");
    if (i > 0 && !(table.wavelength_nm[i] > table.wavelength_nm[i - 1]))
      wavelengths.Element(i).Fail("wavelengths must increase");
    if (!(table.value[i] >= 0 && table.value[i] <= max_value))
      values.Element(i).Fail("must be in [0, " + JsonValueText(max_value) + "]");
  }
  node.CheckAllKeysRead();
  return table;
}

BandDesc ReadBand(const JsonReader& band, const std::string& scene_file) {
  BandDesc out;
  if (band.Has("quantum_efficiency"))
    out.quantum_efficiency = ReadSpectralTable(band.Child("quantum_efficiency"), "value", 1.0);
  if (band.Has("filter")) out.filter = ReadSpectralTable(band.Child("filter"), "transmission", 1.0);
  if (band.Has("edges_nm")) {
    const auto edges = band.Child("edges_nm").AsNumbers(2);
    if (!(edges[0] >= 100 && edges[1] > edges[0] && edges[1] <= 20000))
      band.FailMember("edges_nm", "must be [min, max] nm with 100 ≤ min < max ≤ 20000");
    out.min_nm = edges[0];
    out.max_nm = edges[1];
  } else if (out.quantum_efficiency || out.filter) {
    out.min_nm = 0;
    out.max_nm = 1e9;
    for (const auto* table : {&out.quantum_efficiency, &out.filter}) {
      if (!*table) continue;
      out.min_nm = std::max(out.min_nm, (*table)->MinNm());
      out.max_nm = std::min(out.max_nm, (*table)->MaxNm());
    }
    if (!(out.max_nm > out.min_nm)) band.Fail("the QE and filter tables do not overlap");
  } else {
    band.Fail("needs edges_nm, a quantum_efficiency table or a filter table");
  }
  if (band.Has("solar_spectrum"))
    out.solar_spectrum_file =
        ResolveExistingFile(band.Child("solar_spectrum"), scene_file, "solar spectrum");
  band.CheckAllKeysRead();
  return out;
}

SensorDesc ReadSensor(const JsonReader& sensor, const std::string& scene_file) {
  SensorDesc out;
  out.aperture_diameter_m = sensor.Number("aperture_diameter_m");
  if (!(out.aperture_diameter_m > 0)) sensor.FailMember("aperture_diameter_m", "must be positive");
  out.exposure_s = sensor.Number("exposure_s");
  if (!(out.exposure_s > 0)) sensor.FailMember("exposure_s", "must be positive");
  out.transmission = NumberInRange(sensor, "transmission", out.transmission, 1e-6, 1.0);
  out.quantum_efficiency =
      NumberInRange(sensor, "quantum_efficiency", out.quantum_efficiency, 1e-6, 1.0);
  out.full_well_e = PositiveMember(sensor, "full_well_e", out.full_well_e);
  if (auto band = sensor.OptionalChild("band")) {
    if (sensor.Has("wavelength_nm"))
      sensor.FailMember("wavelength_nm", "is for a sensor without a band: give one or the other");
    if (sensor.Has("quantum_efficiency") && band->Has("quantum_efficiency")) {
      sensor.FailMember("quantum_efficiency",
                        "and band.quantum_efficiency both given: give the QE once");
    }
    out.band = ReadBand(*band, scene_file);
    try {
      out.band_radiometry = std::make_shared<const BandRadiometry>(ComputeBandRadiometry(
          *out.band, ReadSolarSpectrum(out.band->solar_spectrum_file), out.quantum_efficiency));
      // The Airy PSF's wavelength: where the detected photons are on average.
      out.wavelength_nm = out.band_radiometry->effective_wavelength_nm;
    } catch (const MissingFileError& e) {
      throw MissingFileError(band->file() + ": " + band->path() + ": " + e.what());
    } catch (const InputError& e) {
      band->Fail(e.what());
    }
  } else {
    out.wavelength_nm = NumberInRange(sensor, "wavelength_nm", out.wavelength_nm, 100.0, 20000.0);
  }
  sensor.CheckAllKeysRead();
  return out;
}

// The normal quantile z with P(|X| < z) = confidence (bisection on erf; z in [0, 10]).
double TwoSidedNormalQuantile(double confidence) {
  double low = 0, high = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (low + high);
    (std::erf(mid / std::numbers::sqrt2) < confidence ? low : high) = mid;
  }
  return 0.5 * (low + high);
}

ErrorTargetDesc ReadErrorTarget(const JsonReader& node) {
  ErrorTargetDesc target;
  target.relative = NumberInRange(node, "relative", target.relative, 1e-5, 1.0);
  target.confidence = NumberInRange(node, "confidence", target.confidence, 0.5, 0.999999);
  target.floor = NumberInRange(node, "floor", target.floor, 1e-6, 1.0);
  target.max_samples_per_pixel = node.IntOr("max_samples_per_pixel", target.max_samples_per_pixel);
  int levels = 16;
  while (levels < target.max_samples_per_pixel) levels *= 4;
  if (levels != target.max_samples_per_pixel || levels > 65536) {
    node.FailMember("max_samples_per_pixel",
                    "must be 16 · 4^k: 16, 64, 256, 1024, 4096, 16384 or 65536");
  }
  target.z = TwoSidedNormalQuantile(target.confidence);
  node.CheckAllKeysRead();
  return target;
}

void ReadRenderSettings(const JsonReader& render, RenderSettings& out) {
  out.shadows = render.BoolOr("shadows", out.shadows);
  out.samples_per_pixel = render.IntOr("samples_per_pixel", out.samples_per_pixel);
  const int side = static_cast<int>(std::lround(std::sqrt(std::max(out.samples_per_pixel, 0))));
  if (out.samples_per_pixel < 1 || out.samples_per_pixel > 65536 ||
      side * side != out.samples_per_pixel) {
    render.FailMember("samples_per_pixel",
                      "must be a square number (1, 4, 9, 16, ...) up to 65536");
  }
  const std::string filter =
      render.StringOr("pixel_filter", out.gaussian_filter ? "gaussian" : "box");
  if (filter != "box" && filter != "gaussian") {
    render.FailMember("pixel_filter", "expected \"box\" or \"gaussian\"");
  }
  out.gaussian_filter = filter == "gaussian";
  out.filter_sigma_px = NumberInRange(render, "filter_sigma_px", out.filter_sigma_px, 0.05, 10.0);
  out.bounces = render.IntOr("bounces", out.bounces);
  if (out.bounces < 0 || out.bounces > 8) render.FailMember("bounces", "must be in [0, 8]");
  if (render.Has("seed")) {
    const JsonReader seed = render.Child("seed");
    if (!seed.value().is_number_unsigned()) seed.Fail("seed must be a non-negative integer");
    out.seed = seed.value().get<std::uint64_t>();
  }
  out.min_resolved_diameter_px =
      NumberInRange(render, "min_resolved_diameter_px", out.min_resolved_diameter_px, 0.0, 1e6);
  if (auto target = render.OptionalChild("error_target")) {
    if (render.Has("samples_per_pixel")) {
      render.FailMember("samples_per_pixel",
                        "and error_target both given: adaptive sampling chooses the samples");
    }
    out.error_target = ReadErrorTarget(*target);
  }
  render.CheckAllKeysRead();
}

SunGeometry ReadSunGeometry(const JsonReader& sun) {
  const int given = sun.Has("direction") + sun.Has("position_m") + sun.Has("orientation");
  if (given != 1) sun.Fail("give exactly one of direction, position_m or orientation");
  SunGeometry result;
  if (sun.Has("direction")) {
    result.direction = sun.Child("direction").AsDirection();
  } else if (sun.Has("position_m")) {
    result.position_m = sun.Child("position_m").AsVector3();
  } else {
    // q_S of the CORTO paper (Fig. 2): a Sun lamp shines along its own −Z axis, so the direction
    // towards the Sun is its +Z axis in the inertial frame.
    result.direction = sun.Child("orientation").AsQuaternion() * Eigen::Vector3d::UnitZ();
  }
  sun.CheckAllKeysRead();
  return result;
}

ProceduralAsteroidOptions ReadProcedural(const JsonReader& p) {
  ProceduralAsteroidOptions o;
  if (p.Has("seed")) {
    const JsonReader seed = p.Child("seed");
    if (!seed.value().is_number_unsigned()) seed.Fail("seed must be a non-negative integer");
    o.seed = seed.value().get<std::uint64_t>();
  }
  o.mean_radius_m = p.NumberOr("mean_radius_m", o.mean_radius_m);
  o.frequency = p.IntOr("frequency", o.frequency);
  o.axis_ratio_b = p.NumberOr("axis_ratio_b", o.axis_ratio_b);
  o.axis_ratio_c = p.NumberOr("axis_ratio_c", o.axis_ratio_c);
  o.noise_amplitude = p.NumberOr("noise_amplitude", o.noise_amplitude);
  o.noise_octaves = p.IntOr("noise_octaves", o.noise_octaves);
  o.num_craters = p.IntOr("num_craters", o.num_craters);
  o.max_crater_radius = p.NumberOr("max_crater_radius", o.max_crater_radius);
  o.min_crater_radius = p.NumberOr("min_crater_radius", o.min_crater_radius);
  o.crater_depth = p.NumberOr("crater_depth", o.crater_depth);
  p.CheckAllKeysRead();
  try {
    o.Check();
  } catch (const InputError& e) {
    p.Fail(e.what());
  }
  return o;
}

// A relative path resolved against the directory of the config file that names it.
std::string ResolveExistingFile(const JsonReader& field,
                                const std::string& config_file,
                                const std::string& what) {
  std::filesystem::path path = field.AsString();
  if (path.is_relative()) path = std::filesystem::path(config_file).parent_path() / path;
  std::error_code error;  // a name too long for the system is "not found", not a crash
  if (!std::filesystem::is_regular_file(path, error))
    field.Fail(what + " not found: " + path.string());
  return path.string();
}

PsfDesc ReadPsf(const JsonReader& psf,
                const std::optional<SensorDesc>& sensor,
                const std::string& scene_file) {
  PsfDesc out;
  const std::string type = psf.String("type");
  if (type == "gaussian") {
    out.kind = PsfDesc::Kind::kGaussian;
    out.gaussians.emplace_back(1.0, NumberInRange(psf, "sigma_px", 0.0, 0.0, 100.0));
  } else if (type == "gaussian_sum") {
    out.kind = PsfDesc::Kind::kGaussianSum;
    const JsonReader components = psf.Child("components");
    if (components.ArraySize() == 0) components.Fail("no components");
    double total = 0;
    for (std::size_t i = 0; i < components.ArraySize(); ++i) {
      const JsonReader c = components.Element(i);
      const double weight = PositiveMember(c, "weight", 1.0);
      out.gaussians.emplace_back(weight, NumberInRange(c, "sigma_px", 0.0, 0.0, 100.0));
      total += weight;
      c.CheckAllKeysRead();
    }
    // Relative weights: "core 9, halo 1" means 90 % and 10 %.
    for (GaussianComponent& c : out.gaussians) c.weight /= total;
  } else if (type == "airy") {
    out.kind = PsfDesc::Kind::kAiry;
    // Aperture and band default to the sensor's, so a radiometric scene states them once.
    const auto from_sensor = [&](const std::string& key, double SensorDesc::*field) {
      if (psf.Has(key)) return PositiveMember(psf, key, 1.0);
      if (!sensor) psf.FailMember(key, "missing, and the scene has no \"sensor\" to take it from");
      return (*sensor).*field;
    };
    out.aperture_diameter_m = from_sensor("aperture_diameter_m", &SensorDesc::aperture_diameter_m);
    out.wavelength_nm = from_sensor("wavelength_nm", &SensorDesc::wavelength_nm);
    out.central_obscuration = NumberInRange(psf, "central_obscuration", 0.0, 0.0, 0.95);
  } else if (type == "image") {
    out.kind = PsfDesc::Kind::kImage;
    out.file = ResolveExistingFile(psf.Child("file"), scene_file, "PSF image");
    out.oversampling = psf.IntOr("oversampling", 1);
    if (out.oversampling < 1 || out.oversampling > 64)
      psf.FailMember("oversampling", "must be in 1..64");
    try {
      out.kernel = LoadPsfImage(out.file, out.oversampling);
    } catch (const InputError& e) {
      psf.FailMember("file", e.what());
    }
  } else {
    psf.FailMember("type", "expected \"gaussian\", \"gaussian_sum\", \"airy\" or \"image\"");
  }
  psf.CheckAllKeysRead();
  return out;
}

OpticsDesc ReadOptics(const JsonReader& optics,
                      const std::optional<SensorDesc>& sensor,
                      const std::string& scene_file) {
  OpticsDesc out;
  if (optics.Has("psf") == optics.Has("psf_field"))
    optics.Fail("give exactly one of psf or psf_field");
  if (auto psf = optics.OptionalChild("psf")) {
    out.psf.emplace_back(0.0, ReadPsf(*psf, sensor, scene_file));
  } else {
    const JsonReader field = optics.Child("psf_field");
    if (field.ArraySize() == 0) field.Fail("no PSFs");
    for (std::size_t i = 0; i < field.ArraySize(); ++i) {
      const JsonReader entry = field.Element(i);
      const double radius = NumberInRange(entry, "field_radius", 0.0, 0.0, 1.0);
      if (i > 0 && !(radius > out.psf.back().field_radius)) {
        entry.FailMember("field_radius", "must increase from one PSF to the next");
      }
      out.psf.emplace_back(radius, ReadPsf(entry.Child("psf"), sensor, scene_file));
      entry.CheckAllKeysRead();
    }
  }
  optics.CheckAllKeysRead();
  return out;
}

nlohmann::json PsfToJson(const PsfDesc& psf) {
  switch (psf.kind) {
    case PsfDesc::Kind::kGaussian:
      return {{"type", "gaussian"}, {"sigma_px", psf.gaussians.at(0).sigma_px}};
    case PsfDesc::Kind::kGaussianSum: {
      nlohmann::json components = nlohmann::json::array();
      for (const GaussianComponent& c : psf.gaussians) {
        components.push_back({{"weight", c.weight}, {"sigma_px", c.sigma_px}});
      }
      return {{"type", "gaussian_sum"}, {"components", components}};
    }
    case PsfDesc::Kind::kAiry:
      return {{"type", "airy"},
              {"aperture_diameter_m", psf.aperture_diameter_m},
              {"wavelength_nm", psf.wavelength_nm},
              {"central_obscuration", psf.central_obscuration}};
    case PsfDesc::Kind::kImage:
      return {{"type", "image"}, {"file", psf.file}, {"oversampling", psf.oversampling}};
  }
  return {};
}

nlohmann::json OpticsToJson(const OpticsDesc& optics) {
  if (optics.psf.size() == 1 && optics.psf[0].field_radius == 0) {
    return {{"psf", PsfToJson(optics.psf[0].psf)}};
  }
  nlohmann::json field = nlohmann::json::array();
  for (const FieldPsf& f : optics.psf) {
    field.push_back({{"field_radius", f.field_radius}, {"psf", PsfToJson(f.psf)}});
  }
  return {{"psf_field", field}};
}

// "smooth_normals": true, false or "auto" (per frame, above "smooth_above_facet_px").
void ReadNormals(const JsonReader& shape, bool default_auto, ShapeDesc& out) {
  out.auto_smooth_normals = default_auto;
  out.smooth_normals = false;
  if (auto normals = shape.OptionalChild("smooth_normals")) {
    if (normals->value().is_string()) {
      if (normals->AsString() != "auto") normals->Fail("expected true, false or \"auto\"");
      out.auto_smooth_normals = true;
    } else {
      out.auto_smooth_normals = false;
      out.smooth_normals = normals->AsBool();
    }
  }
  out.smooth_above_facet_px =
      NumberInRange(shape, "smooth_above_facet_px", out.smooth_above_facet_px, 0.0, 1e6);
  if (shape.Has("smooth_above_facet_px") && !out.auto_smooth_normals) {
    shape.FailMember("smooth_above_facet_px", "only applies with \"smooth_normals\": \"auto\"");
  }
}

ShapeDesc ReadShape(const JsonReader& shape, const std::string& body_file) {
  const int given =
      shape.Has("file") + shape.Has("procedural") + shape.Has("sphere") + shape.Has("model");
  if (given != 1) shape.Fail("give exactly one of file, procedural, sphere or model");
  ShapeDesc result;
  if (shape.Has("model")) {
    // A generated body: a Model JSON file (relative to the Body JSON) or the model inline.
    result.kind = ShapeDesc::Kind::kGenerated;
    const JsonReader model = shape.Child("model");
    if (model.value().is_string()) {
      result.model = std::make_shared<const ModelConfig>(
          ReadModelConfigFile(ResolveExistingFile(model, body_file, "model file")));
    } else {
      // Relative paths: against the Body JSON.
      result.model = std::make_shared<const ModelConfig>(ReadModelConfig(model));
    }
    ReadNormals(shape, false, result);
  } else if (shape.Has("file")) {
    result.kind = ShapeDesc::Kind::kFile;
    result.file = ResolveExistingFile(shape.Child("file"), body_file, "mesh file");
    result.scale_to_m = PositiveMember(shape, "scale_to_m", 1.0);
    if (shape.Has("base_color")) {
      if (!IsGltfFile(result.file)) {
        shape.FailMember("base_color", "only applies to glTF shapes (.gltf, .glb)");
      }
      result.gltf_base_color = shape.BoolOr("base_color", true);
    }
    // A shape model is coarser than the camera at close range: its facets would show as a
    // mosaic of triangles there, so a loaded mesh chooses per frame unless told.
    ReadNormals(shape, true, result);
  } else if (shape.Has("procedural")) {
    result.kind = ShapeDesc::Kind::kProcedural;
    result.procedural = ReadProcedural(shape.Child("procedural"));
    ReadNormals(shape, false, result);
  } else {
    result.kind = ShapeDesc::Kind::kSphere;
    const JsonReader sphere = shape.Child("sphere");
    result.sphere_radius_m = PositiveMember(sphere, "radius_m", 1.0);
    result.sphere_frequency = sphere.IntOr("frequency", result.sphere_frequency);
    if (result.sphere_frequency < 1 || result.sphere_frequency > 2000) {
      sphere.FailMember("frequency", "must be in [1, 2000]");
    }
    sphere.CheckAllKeysRead();
    ReadNormals(shape, false, result);
  }
  shape.CheckAllKeysRead();
  return result;
}

TextureDesc ReadTexture(const JsonReader& map, const std::string& body_file) {
  TextureDesc texture;
  texture.file = ResolveExistingFile(map.Child("file"), body_file, "albedo map");
  const std::string mapping = map.StringOr("mapping", "equirectangular");
  if (mapping == "uv") {
    texture.mapping = TextureDesc::Mapping::kUv;
  } else if (mapping != "equirectangular") {
    map.FailMember("mapping", "expected \"equirectangular\" or \"uv\"");
  }
  texture.scale = map.NumberOr("scale", texture.scale);
  if (!(texture.scale > 0)) map.FailMember("scale", "must be positive");
  const std::string range = map.StringOr("longitude_range", "0_360");
  if (range == "-180_180") {
    texture.longitude_from_zero = false;
  } else if (range != "0_360") {
    map.FailMember("longitude_range", "expected \"0_360\" or \"-180_180\"");
  }
  map.CheckAllKeysRead();
  return texture;
}

// ---- Sub-facet detail ----------------------------------------------------------------------

std::optional<double> OptionalPositive(const JsonReader& reader, const std::string& key) {
  if (!reader.Has(key)) return std::nullopt;
  return PositiveMember(reader, key, 1.0);
}

void ReadPopulation(const JsonReader& population, PopulationDesc& out) {
  out.density_per_m2 = NumberInRange(population, "density_per_m2", out.density_per_m2, 0.0, 1e6);
  out.slope = NumberInRange(population, "slope", out.slope, 0.5, 6.0);
  out.min_diameter_m = NumberInRange(population, "min_diameter_m", out.min_diameter_m, 0.0, 1e9);
  out.max_diameter_m = OptionalPositive(population, "max_diameter_m");
  if (out.max_diameter_m && *out.max_diameter_m <= out.min_diameter_m) {
    population.FailMember("max_diameter_m", "must exceed min_diameter_m");
  }
}

SurfaceDetailDesc ReadDetail(const JsonReader& detail) {
  SurfaceDetailDesc out;
  if (detail.Has("seed")) {
    const JsonReader seed = detail.Child("seed");
    if (!seed.value().is_number_unsigned() &&
        !(seed.value().is_number_integer() && seed.value().get<std::int64_t>() >= 0)) {
      seed.Fail("seed must be a non-negative integer");
    }
    out.seed = seed.value().get<std::uint64_t>();
  }
  out.spacing_px = NumberInRange(detail, "spacing_px", out.spacing_px, 0.5, 64.0);
  if (detail.Has("max_triangles")) {
    const JsonReader limit = detail.Child("max_triangles");
    if (!limit.value().is_number_integer() || limit.value().get<std::int64_t>() < 1000 ||
        limit.value().get<std::int64_t>() > 200'000'000) {
      limit.Fail("max_triangles must be an integer in [1000, 200000000]");
    }
    out.max_triangles = limit.value().get<std::int64_t>();
  }
  if (auto relief = detail.OptionalChild("relief")) {
    ReliefDesc& r = out.relief;
    r.rms_height_m = NumberInRange(*relief, "rms_height_m", r.rms_height_m, 0.0, 1e6);
    r.wavelength_m = PositiveMember(*relief, "wavelength_m", r.wavelength_m);
    r.hurst = NumberInRange(*relief, "hurst", r.hurst, 0.05, 1.0);
    r.max_wavelength_m = OptionalPositive(*relief, "max_wavelength_m");
    r.min_wavelength_m = NumberInRange(*relief, "min_wavelength_m", r.min_wavelength_m, 0.0, 1e9);
    if (r.max_wavelength_m && *r.max_wavelength_m <= r.min_wavelength_m) {
      relief->FailMember("max_wavelength_m", "must exceed min_wavelength_m");
    }
    relief->CheckAllKeysRead();
  }
  if (auto craters = detail.OptionalChild("craters")) {
    ReadPopulation(*craters, out.craters);
    out.craters.depth_to_diameter =
        NumberInRange(*craters, "depth_to_diameter", out.craters.depth_to_diameter, 0.0, 0.5);
    out.craters.rim_height_to_diameter = NumberInRange(
        *craters, "rim_height_to_diameter", out.craters.rim_height_to_diameter, 0.0, 0.2);
    craters->CheckAllKeysRead();
  }
  if (auto albedo = detail.OptionalChild("albedo")) {
    out.albedo.rms = NumberInRange(*albedo, "rms", out.albedo.rms, 0.0, 2.0);
    out.albedo.hurst = NumberInRange(*albedo, "hurst", out.albedo.hurst, 0.0, 1.0);
    out.albedo.rock_rms = NumberInRange(*albedo, "rock_rms", out.albedo.rock_rms, 0.0, 2.0);
    albedo->CheckAllKeysRead();
  }
  if (auto boulders = detail.OptionalChild("boulders")) {
    ReadPopulation(*boulders, out.boulders);
    out.boulders.height_to_diameter =
        NumberInRange(*boulders, "height_to_diameter", out.boulders.height_to_diameter, 0.05, 1.0);
    boulders->CheckAllKeysRead();
  }
  detail.CheckAllKeysRead();
  return out;
}

nlohmann::json PopulationToJson(const PopulationDesc& p) {
  nlohmann::json json = {{"density_per_m2", p.density_per_m2},
                         {"slope", p.slope},
                         {"min_diameter_m", p.min_diameter_m}};
  if (p.max_diameter_m) json["max_diameter_m"] = *p.max_diameter_m;
  return json;
}

nlohmann::json DetailToJson(const SurfaceDetailDesc& d) {
  nlohmann::json relief = {{"rms_height_m", d.relief.rms_height_m},
                           {"wavelength_m", d.relief.wavelength_m},
                           {"hurst", d.relief.hurst},
                           {"min_wavelength_m", d.relief.min_wavelength_m}};
  if (d.relief.max_wavelength_m) relief["max_wavelength_m"] = *d.relief.max_wavelength_m;
  nlohmann::json craters = PopulationToJson(d.craters);
  craters["depth_to_diameter"] = d.craters.depth_to_diameter;
  craters["rim_height_to_diameter"] = d.craters.rim_height_to_diameter;
  nlohmann::json boulders = PopulationToJson(d.boulders);
  boulders["height_to_diameter"] = d.boulders.height_to_diameter;
  return {{"seed", d.seed},
          {"spacing_px", d.spacing_px},
          {"max_triangles", d.max_triangles},
          {"relief", relief},
          {"craters", craters},
          {"boulders", boulders},
          {"albedo",
           {{"rms", d.albedo.rms}, {"hurst", d.albedo.hurst}, {"rock_rms", d.albedo.rock_rms}}}};
}

ReflectanceDesc ReadMaterial(const JsonReader& material) {
  ReflectanceDesc result;
  result.model = material.String("model");
  const auto& models = KnownReflectanceModels();
  const auto model = models.find(result.model);
  if (model == models.end()) {
    std::string known;
    for (const auto& [name, unused] : models) known += (known.empty() ? "" : ", ") + name;
    material.FailMember("model", "unknown reflectance model (known: " + known + ")");
  }
  result.parameters.clear();
  for (const ReflectanceParameterSpec& spec : model->second) {
    const double value = spec.default_value ? material.NumberOr(spec.name, *spec.default_value)
                                            : material.Number(spec.name);
    if (!(value >= spec.min_value && value <= spec.max_value)) {
      material.FailMember(spec.name,
                          "must be in [" + JsonValueText(spec.min_value) + ", " +
                              JsonValueText(spec.max_value) + "] for model " + result.model);
    }
    result.parameters[spec.name] = value;
  }
  material.CheckAllKeysRead();
  return result;
}

std::set<std::string> ReadLabelNames(const JsonReader& labels) {
  std::set<std::string> names;
  const auto& known = KnownLabels();
  for (std::size_t i = 0; i < labels.ArraySize(); ++i) {
    const JsonReader element = labels.Element(i);
    const std::string name = element.AsString();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      element.Fail("unknown label (known: " + list + ")");
    }
    names.insert(name);
  }
  return names;
}

}  // namespace

const std::vector<std::string>& KnownLabels() {
  static const std::vector<std::string> labels = [] {
    std::vector<std::string> names;
    for (const LabelSpec& spec : LabelCatalog()) names.push_back(spec.name);
    names.push_back("l1");  // the per-image JSON record
    return names;
  }();
  return labels;
}

std::set<std::string> ParseLabelList(const std::string& comma_separated,
                                     const std::string& source) {
  nlohmann::json names = nlohmann::json::array();
  std::size_t start = 0;
  while (start <= comma_separated.size()) {
    const std::size_t end = std::min(comma_separated.find(',', start), comma_separated.size());
    const std::string name = comma_separated.substr(start, end - start);
    if (!name.empty()) names.push_back(name);
    start = end + 1;
  }
  return ReadLabelNames(JsonReader(names, source));
}

namespace {

ExposureDesc ReadExposure(const JsonReader& node, const std::optional<SensorDesc>& sensor) {
  ExposureDesc exposure;
  if (node.Has("duration_s")) {
    exposure.duration_s = PositiveMember(node, "duration_s", 1.0);
    if (sensor && sensor->exposure_s != exposure.duration_s) {
      node.FailMember("duration_s",
                      "differs from sensor.exposure_s (" + std::to_string(sensor->exposure_s) +
                          " s): give the exposure once");
    }
  } else if (sensor) {
    exposure.duration_s = sensor->exposure_s;
  } else {
    node.Fail("needs duration_s (or a scene \"sensor\" block with exposure_s)");
  }
  const std::string shutter = node.StringOr("shutter", "global");
  if (shutter == "rolling") {
    exposure.rolling_shutter = true;
  } else if (shutter != "global") {
    node.FailMember("shutter", "expected \"global\" or \"rolling\"");
  }
  if (node.Has("row_time_s")) {
    if (!exposure.rolling_shutter) node.FailMember("row_time_s", "is for \"shutter\": \"rolling\"");
    exposure.row_time_s = PositiveMember(node, "row_time_s", 1.0);
  } else if (exposure.rolling_shutter) {
    node.Fail("a rolling shutter needs row_time_s");
  }
  exposure.frame_transfer_s = node.NumberOr("frame_transfer_s", 0.0);
  if (!(exposure.frame_transfer_s >= 0)) node.FailMember("frame_transfer_s", "must be ≥ 0");
  if (node.Has("max_step_px")) exposure.max_step_px = PositiveMember(node, "max_step_px", 1.0);
  exposure.max_time_samples = node.IntOr("max_time_samples", exposure.max_time_samples);
  if (exposure.max_time_samples < 1 || exposure.max_time_samples > 4097) {
    node.FailMember("max_time_samples", "must be in [1, 4097]");
  }
  node.CheckAllKeysRead();
  return exposure;
}

}  // namespace

namespace {

StarsDesc ReadStars(const JsonReader& node) {
  StarsDesc stars;
  if (node.Has("catalog_directory")) {
    stars.catalog_directory = node.String("catalog_directory");
    std::error_code error;
    if (!std::filesystem::is_directory(stars.catalog_directory, error))
      node.FailMember("catalog_directory", "is not a directory");
  }
  stars.magnitude_limit = NumberInRange(node, "magnitude_limit", stars.magnitude_limit, -2.0, 20.0);
  stars.epoch_julian_year =
      NumberInRange(node, "epoch_julian_year", stars.epoch_julian_year, 1000.0, 3000.0);
  stars.inertial_frame = node.StringOr("inertial_frame", stars.inertial_frame);
  if (stars.inertial_frame == "ecliptic_j2000") {
    // ICRS from the J2000 ecliptic: a rotation about x by the obliquity ε = 84381.448″.
    const double epsilon = 84381.448 / 3600.0 * std::numbers::pi / 180.0;
    stars.icrs_from_inertial =
        Eigen::AngleAxisd(epsilon, Eigen::Vector3d::UnitX()).toRotationMatrix();
  } else if (stars.inertial_frame != "icrs") {
    node.FailMember("inertial_frame", "expected \"icrs\" or \"ecliptic_j2000\"");
  }
  if (node.Has("origin_position_m"))
    stars.origin_position_m = node.Child("origin_position_m").AsVector3();
  if (node.Has("origin_velocity_m_s")) {
    stars.origin_velocity_m_s = node.Child("origin_velocity_m_s").AsVector3();
    if (!(stars.origin_velocity_m_s.norm() < 0.1 * 299792458.0))
      node.FailMember("origin_velocity_m_s", "must be below 0.1 c");
  }
  stars.aberration = node.BoolOr("aberration", stars.aberration);
  stars.psf_sigma_px = NumberInRange(node, "psf_sigma_px", stars.psf_sigma_px, 0.0, 20.0);
  node.CheckAllKeysRead();
  return stars;
}

nlohmann::json SpectralTableToJson(const SpectralTable& table, const std::string& value_key) {
  return {{"wavelength_nm", table.wavelength_nm}, {value_key, table.value}};
}

nlohmann::json BandToJson(const BandDesc& band) {
  nlohmann::json json = {{"edges_nm", {band.min_nm, band.max_nm}},
                         {"solar_spectrum", band.solar_spectrum_file}};
  if (band.quantum_efficiency)
    json["quantum_efficiency"] = SpectralTableToJson(*band.quantum_efficiency, "value");
  if (band.filter) json["filter"] = SpectralTableToJson(*band.filter, "transmission");
  return json;
}

}  // namespace

SceneDesc ReadScene(const nlohmann::json& json, const std::string& file) {
  const JsonReader root(json, file);
  SceneDesc scene;
  scene.source_file = file;
  scene.camera = ReadCamera(root.Child("camera"));
  scene.line_scan = root.Child("camera").BoolOr("line_scan", false);
  if (scene.line_scan && scene.camera.height() != 1)
    root.Child("camera").FailMember(
        "line_scan", "a line-scan camera is its detector line: resolution_px must be [width, 1]");
  if (auto sun = root.OptionalChild("sun")) ReadSun(*sun, scene.sun);
  if (auto image = root.OptionalChild("image")) {
    scene.image.bit_depth = image->IntOr("bit_depth", scene.image.bit_depth);
    if (scene.image.bit_depth != 8 && scene.image.bit_depth != 16) {
      image->FailMember("bit_depth", "must be 8 or 16");
    }
    if (image->Has("radiance_full_scale_W_m2_sr")) {
      scene.image.radiance_full_scale_W_m2_sr =
          PositiveMember(*image, "radiance_full_scale_W_m2_sr", 1.0);
    }
    image->CheckAllKeysRead();
  }
  if (auto sensor = root.OptionalChild("sensor")) scene.sensor = ReadSensor(*sensor, file);
  if (auto optics = root.OptionalChild("optics"))
    scene.optics = ReadOptics(*optics, scene.sensor, file);
  if (auto outputs = root.OptionalChild("outputs")) {
    scene.outputs.image_png = outputs->BoolOr("image_png", scene.outputs.image_png);
    scene.outputs.radiance_tiff = outputs->BoolOr("radiance_tiff", scene.outputs.radiance_tiff);
    scene.outputs.electrons_tiff = outputs->BoolOr("electrons_tiff", scene.outputs.electrons_tiff);
    if (auto labels = outputs->OptionalChild("labels"))
      scene.outputs.labels = ReadLabelNames(*labels);
    if (scene.outputs.electrons_tiff && !scene.sensor) {
      outputs->FailMember("electrons_tiff", "needs a \"sensor\" block in the scene");
    }
    if (!scene.outputs.image_png && !scene.outputs.radiance_tiff && !scene.outputs.electrons_tiff &&
        scene.outputs.labels.empty()) {
      outputs->Fail("no output selected: set image_png, radiance_tiff, electrons_tiff or labels");
    }
    outputs->CheckAllKeysRead();
  }
  if (auto render = root.OptionalChild("render")) ReadRenderSettings(*render, scene.render);
  if (auto exposure = root.OptionalChild("exposure")) {
    scene.exposure = ReadExposure(*exposure, scene.sensor);
    if (scene.line_scan) {
      root.FailMember("exposure",
                      "a line-scan camera's rows are the Geometry's samples: give "
                      "each its own pose instead of exposure timing");
    }
  }
  if (auto stars = root.OptionalChild("stars")) {
    scene.stars = ReadStars(*stars);
    if (scene.line_scan) root.FailMember("stars", "are not rendered for a line-scan camera");
  }
  root.CheckAllKeysRead();
  return scene;
}

GeometryDesc ReadGeometry(const nlohmann::json& json, const std::string& file) {
  const JsonReader root(json, file);
  GeometryDesc geometry;
  geometry.source_file = file;
  const JsonReader samples = root.Child("samples");
  if (samples.ArraySize() == 0) samples.Fail("no samples");
  for (std::size_t i = 0; i < samples.ArraySize(); ++i) {
    const JsonReader sample = samples.Element(i);
    GeometrySample result;
    result.camera = ReadPoseJson(sample.Child("camera"));
    const JsonReader bodies = sample.Child("bodies");
    if (bodies.ArraySize() == 0) bodies.Fail("no bodies");
    for (std::size_t b = 0; b < bodies.ArraySize(); ++b) {
      result.bodies.push_back(ReadPoseJson(bodies.Element(b)));
    }
    result.sun = ReadSunGeometry(sample.Child("sun"));
    sample.CheckAllKeysRead();
    geometry.samples.push_back(std::move(result));
  }
  root.CheckAllKeysRead();
  return geometry;
}

BodyDesc ReadBody(const nlohmann::json& json, const std::string& file) {
  const JsonReader root(json, file);
  BodyDesc body;
  body.source_file = file;
  body.name = root.StringOr("name", std::filesystem::path(file).stem().string());
  // The name becomes a folder of the label outputs (labels/<map>/<body>/): a path component.
  if (body.name.empty() || body.name.size() > 128 || body.name == "." || body.name == ".." ||
      body.name.find_first_of(std::string("/\\\0", 3)) != std::string::npos) {
    root.FailMember(
        "name",
        "must be 1 to 128 characters without '/', '\\' or NUL, and not '.' or '..' (it names "
        "the body's label folders)");
  }
  body.pass_index_given = root.Has("pass_index");
  body.pass_index = root.IntOr("pass_index", body.pass_index);
  if (body.pass_index < 1 || body.pass_index > 65535) {
    root.FailMember("pass_index", "must be in [1, 65535] (0 is the background)");
  }
  body.shape = ReadShape(root.Child("shape"), file);
  body.material = ReadMaterial(root.Child("material"));
  if (auto map = root.OptionalChild("albedo_map")) body.albedo_map = ReadTexture(*map, file);
  if (auto detail = root.OptionalChild("detail")) body.detail = ReadDetail(*detail);
  if (auto map = root.OptionalChild("label_map")) {
    LabelTextureDesc label;
    label.file = ResolveExistingFile(map->Child("file"), file, "label map");
    const std::string range = map->StringOr("longitude_range", "0_360");
    if (range == "-180_180") {
      label.longitude_from_zero = false;
    } else if (range != "0_360") {
      map->FailMember("longitude_range", "expected \"0_360\" or \"-180_180\"");
    }
    map->CheckAllKeysRead();
    body.label_map = label;
  }
  if (auto groups = root.OptionalChild("group_classes")) {
    for (const auto& [name, value] : groups->value().items()) {
      const int class_value = groups->Int(name);
      if (class_value < 0 || class_value > 65535) groups->FailMember(name, "must be in [0, 65535]");
      body.group_classes[name] = class_value;
      (void)value;
    }
  }
  root.CheckAllKeysRead();
  return body;
}

SceneDesc ReadSceneFile(const std::string& path) { return ReadScene(ParseJsonFile(path), path); }
GeometryDesc ReadGeometryFile(const std::string& path) {
  return ReadGeometry(ParseJsonFile(path), path);
}
BodyDesc ReadBodyFile(const std::string& path) { return ReadBody(ParseJsonFile(path), path); }
SurfaceDetailDesc ReadSurfaceDetailFile(const std::string& path) {
  return ReadDetail(JsonReader(ParseJsonFile(path), path));
}

nlohmann::json SceneToJson(const SceneDesc& scene) {
  const CameraModel& c = scene.camera;
  nlohmann::json camera = {{"resolution_px", {c.width(), c.height()}},
                           {"fov_deg", 2.0 * std::atan(0.5 * c.width() / c.fx()) / kDegToRad},
                           {"principal_point_px", {c.cx(), c.cy()}}};
  if (c.fx() != c.fy()) camera["pixel_aspect"] = c.fx() / c.fy();
  if (scene.line_scan) camera["line_scan"] = true;
  if (!c.distortion().IsZero()) {
    const auto& d = c.distortion();
    camera["distortion"] = {{"k1", d.k1}, {"k2", d.k2}, {"k3", d.k3}, {"p1", d.p1}, {"p2", d.p2}};
  }
  nlohmann::json image = {{"bit_depth", scene.image.bit_depth}};
  if (scene.image.radiance_full_scale_W_m2_sr) {
    image["radiance_full_scale_W_m2_sr"] = *scene.image.radiance_full_scale_W_m2_sr;
  }
  nlohmann::json sun = {{"extended_disk", scene.sun.extended_disk}};
  if (scene.sun.irradiance_W_m2) sun["irradiance_W_m2"] = *scene.sun.irradiance_W_m2;
  if (scene.sun.distance_au) sun["distance_au"] = *scene.sun.distance_au;
  const RenderSettings& r = scene.render;
  nlohmann::json json = {{"camera", camera},
                         {"sun", sun},
                         {"image", image},
                         {"outputs",
                          {{"image_png", scene.outputs.image_png},
                           {"radiance_tiff", scene.outputs.radiance_tiff},
                           {"electrons_tiff", scene.outputs.electrons_tiff},
                           {"labels", scene.outputs.labels}}},
                         {"render",
                          {{"shadows", r.shadows},
                           {"samples_per_pixel", r.samples_per_pixel},
                           {"pixel_filter", r.gaussian_filter ? "gaussian" : "box"},
                           {"filter_sigma_px", r.filter_sigma_px},
                           {"bounces", r.bounces},
                           {"seed", r.seed},
                           {"min_resolved_diameter_px", r.min_resolved_diameter_px}}}};
  if (r.error_target) {
    json["render"].erase("samples_per_pixel");
    json["render"]["error_target"] = {
        {"relative", r.error_target->relative},
        {"confidence", r.error_target->confidence},
        {"floor", r.error_target->floor},
        {"max_samples_per_pixel", r.error_target->max_samples_per_pixel}};
  }
  if (scene.sensor) {
    const SensorDesc& sensor = *scene.sensor;
    json["sensor"] = {{"aperture_diameter_m", sensor.aperture_diameter_m},
                      {"exposure_s", sensor.exposure_s},
                      {"transmission", sensor.transmission},
                      {"full_well_e", sensor.full_well_e}};
    if (sensor.band) {
      json["sensor"]["band"] = BandToJson(*sensor.band);
      if (!sensor.band->quantum_efficiency)
        json["sensor"]["quantum_efficiency"] = sensor.quantum_efficiency;
    } else {
      json["sensor"]["quantum_efficiency"] = sensor.quantum_efficiency;
      json["sensor"]["wavelength_nm"] = sensor.wavelength_nm;
    }
  }
  if (scene.optics.HasPsf()) json["optics"] = OpticsToJson(scene.optics);
  if (scene.exposure) {
    const ExposureDesc& e = *scene.exposure;
    nlohmann::json exposure = {{"duration_s", e.duration_s},
                               {"shutter", e.rolling_shutter ? "rolling" : "global"},
                               {"frame_transfer_s", e.frame_transfer_s},
                               {"max_step_px", e.max_step_px},
                               {"max_time_samples", e.max_time_samples}};
    if (e.rolling_shutter) exposure["row_time_s"] = e.row_time_s;
    json["exposure"] = exposure;
  }
  if (scene.stars) {
    const StarsDesc& st = *scene.stars;
    json["stars"] = {{"catalog_directory", st.catalog_directory},
                     {"magnitude_limit", st.magnitude_limit},
                     {"epoch_julian_year", st.epoch_julian_year},
                     {"inertial_frame", st.inertial_frame},
                     {"origin_position_m", Vector3ToJson(st.origin_position_m)},
                     {"origin_velocity_m_s", Vector3ToJson(st.origin_velocity_m_s)},
                     {"aberration", st.aberration},
                     {"psf_sigma_px", st.psf_sigma_px}};
  }
  return json;
}

nlohmann::json GeometryToJson(const GeometryDesc& geometry) {
  nlohmann::json samples = nlohmann::json::array();
  for (const GeometrySample& s : geometry.samples) {
    nlohmann::json bodies = nlohmann::json::array();
    for (const Pose& body : s.bodies) bodies.push_back(PoseToJson(body));
    nlohmann::json sun = s.sun.direction
                             ? nlohmann::json{{"direction", Vector3ToJson(*s.sun.direction)}}
                             : nlohmann::json{{"position_m", Vector3ToJson(*s.sun.position_m)}};
    samples.push_back({{"camera", PoseToJson(s.camera)}, {"bodies", bodies}, {"sun", sun}});
  }
  return {{"samples", samples}};
}

nlohmann::json BodyToJson(const BodyDesc& body) {
  nlohmann::json shape;
  switch (body.shape.kind) {
    case ShapeDesc::Kind::kFile:
      shape = {{"file", body.shape.file}, {"scale_to_m", body.shape.scale_to_m}};
      if (IsGltfFile(body.shape.file)) shape["base_color"] = body.shape.gltf_base_color;
      break;
    case ShapeDesc::Kind::kSphere:
      shape = {
          {"sphere",
           {{"radius_m", body.shape.sphere_radius_m}, {"frequency", body.shape.sphere_frequency}}}};
      break;
    case ShapeDesc::Kind::kGenerated:
      if (!body.shape.model)
        throw InputError("body '" + body.name + "': generated shape without a model");
      shape = {{"model", ModelConfigToJson(*body.shape.model)}};
      break;
    case ShapeDesc::Kind::kProcedural: {
      const auto& p = body.shape.procedural;
      shape = {{"procedural",
                {{"seed", p.seed},
                 {"mean_radius_m", p.mean_radius_m},
                 {"frequency", p.frequency},
                 {"axis_ratio_b", p.axis_ratio_b},
                 {"axis_ratio_c", p.axis_ratio_c},
                 {"noise_amplitude", p.noise_amplitude},
                 {"noise_octaves", p.noise_octaves},
                 {"num_craters", p.num_craters},
                 {"max_crater_radius", p.max_crater_radius},
                 {"min_crater_radius", p.min_crater_radius},
                 {"crater_depth", p.crater_depth}}}};
      break;
    }
  }
  nlohmann::json material = {{"model", body.material.model}};
  for (const auto& [name, value] : body.material.parameters) material[name] = value;
  nlohmann::json json = {{"name", body.name},
                         {"pass_index", body.pass_index},
                         {"shape", shape},
                         {"material", material}};
  if (body.shape.auto_smooth_normals) {
    json["shape"]["smooth_normals"] = "auto";
    json["shape"]["smooth_above_facet_px"] = body.shape.smooth_above_facet_px;
  } else {
    json["shape"]["smooth_normals"] = body.shape.smooth_normals;
  }
  if (body.label_map) {
    json["label_map"] = {
        {"file", body.label_map->file},
        {"longitude_range", body.label_map->longitude_from_zero ? "0_360" : "-180_180"}};
  }
  if (!body.group_classes.empty()) json["group_classes"] = body.group_classes;
  if (body.detail) json["detail"] = DetailToJson(*body.detail);
  if (body.albedo_map) {
    const TextureDesc& map = *body.albedo_map;
    json["albedo_map"] = {
        {"file", map.file},
        {"mapping", map.mapping == TextureDesc::Mapping::kUv ? "uv" : "equirectangular"},
        {"scale", map.scale},
        {"longitude_range", map.longitude_from_zero ? "0_360" : "-180_180"}};
  }
  return json;
}

}  // namespace celestim
