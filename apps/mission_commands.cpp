// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim mission import|reproduce`: flown-mission images to celestim scenes, and their
// reproduction against the real frame (docs/mission.md).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/command_registry.h"
#include "core/config_io.h"
#include "core/errors.h"
#include "core/reflectance_catalog.h"
#include "mission/fit.h"
#include "mission/kernel_observation.h"
#include "mission/observation.h"
#include "mission/reproduce.h"
#include "render/psf.h"

namespace celestim {
namespace {

// Geometry beyond the file's own: keyword maps and SPICE kernels.
struct GeometryArgs {
  std::vector<std::string> kernels, keyword_maps, constant_frames;
  std::string spacecraft, instrument, target;
  GeometrySources Sources() const {
    GeometrySources sources;
    sources.keyword_map_files = keyword_maps;
    sources.kernels.kernels = kernels;
    sources.kernels.spacecraft = spacecraft;
    sources.kernels.instrument = instrument;
    sources.kernels.target = target;
    sources.kernels.constant_frames = constant_frames;
    return sources;
  }
};

void AddGeometryOptions(CLI::App* command, GeometryArgs& args) {
  command->add_option("--kernels",
                      args.kernels,
                      "SPICE kernels or meta-kernels giving the geometry at the label's epoch "
                      "(repeatable; docs/mission.md)");
  command->add_option("--keyword-map",
                      args.keyword_maps,
                      "Keyword map JSON: where the label holds the geometry (repeatable; tried "
                      "before the built-in maps)");
  command->add_option(
      "--spacecraft", args.spacecraft, "NAIF name or id of the spacecraft (default: the map's)");
  command->add_option("--instrument",
                      args.instrument,
                      "NAIF name or id of the instrument (default: the map's; {KEYWORD} is "
                      "replaced by the label's value)");
  command->add_option(
      "--target", args.target, "NAIF name or id of the target (default: the map's)");
  command->add_option("--constant-frame",
                      args.constant_frames,
                      "CK frame held constant outside its CK's coverage: a structural alignment "
                      "whose CK covers other dates (checked not to turn; repeatable)");
}

struct MissionArgs {
  GeometryArgs geometry;
  std::string image;
  std::string shape;
  std::string shape_unit;  // "", "km", "m"
  std::string output_dir;
  int top_m = 10;
  int top_l = 5;
  int bin_factor = 1;
  double margin_fraction = 0.1;
  double psf_sigma_px = 0;       // Gaussian optics PSF of the templates; 0: none
  std::string normals = "auto";  // auto, smooth, flat
  std::string from_fit;          // a `mission fit` folder: its model and PSF replace the sweep's
  std::string detail_file;       // a sub-facet detail block for the shape model
  std::vector<double> albedos;   // empty: ReproduceOptions' default
  int num_intensities = 10;
  int pose_jitter = 0;  // poses besides the imported one
  double jitter_attitude_deg = 0.5;
  double jitter_range_fraction = 0.01;
  std::uint64_t jitter_seed = 1;
};

std::optional<SurfaceDetailDesc> DetailOf(const std::string& file) {
  if (file.empty()) return std::nullopt;
  return ReadSurfaceDetailFile(file);
}

void AddDetailOption(CLI::App* command, std::string& file) {
  command->add_option("--detail",
                      file,
                      "JSON file of a Body file's `detail` block: relief, craters and rocks "
                      "added below the shape model's resolution (docs/config.md)");
}

struct FitArgs {
  GeometryArgs geometry;
  std::string image, shape, shape_unit, output_dir;
  std::string model = "lunar_lambert";
  double albedo = 0.1;
  // One frame sees about one phase angle: the terms that vary only with it are fixed.
  std::vector<std::string> fixed = {"beta", "gamma", "delta", "l2", "l3", "b"};
  double psf_start_px = 1.0;
  bool no_psf = false, shift = false;
  int bin_factor = 1, supersampling = 3;
};

double ShapeScale(const std::string& unit) {
  if (unit.empty()) return 0.0;
  if (unit == "km") return 1000.0;
  if (unit == "m") return 1.0;
  throw InputError("--shape-unit: '" + unit + "' (expected km or m)");
}

void PrintDerived(const DerivedGeometry& d) {
  std::printf(
      "range %.6f km, phase %.4f deg, sub-spacecraft %.4f N %.4f E, boresight RA/Dec "
      "%.4f/%.4f deg, %.2f deg off the centre, Sun %.4f au\n",
      d.range_km,
      d.phase_deg,
      d.sub_spacecraft_lat_deg,
      d.sub_spacecraft_lon_deg,
      d.boresight_ra_deg,
      d.boresight_dec_deg,
      d.boresight_off_centre_deg,
      d.sun_distance_au);
}

int RunImport(const MissionArgs& args, const CommonOptions& common) {
  const MissionImage image = ReadMissionImageWithGeometry(args.image, args.geometry.Sources());
  ImportOptions options;
  options.shape_file = args.shape;
  options.shape_scale_to_m = ShapeScale(args.shape_unit);
  options.detail = DetailOf(args.detail_file);
  const ImportedScene scene = ImportScene(image, options);
  WriteImportedScene(scene, image, args.output_dir);
  if (!common.quiet) {
    std::printf("%s (%s, %s %s, %s): scene written to %s\n",
                args.image.c_str(),
                image.metadata.format.c_str(),
                image.metadata.mission.c_str(),
                image.metadata.instrument.c_str(),
                image.metadata.utc.value_or("?").c_str(),
                args.output_dir.c_str());
    PrintDerived(scene.derived);
  }
  return kExitOk;
}

int RunReproduce(const MissionArgs& args, const CommonOptions& common) {
  ReproduceOptions options;
  options.geometry = args.geometry.Sources();
  options.import.shape_file = args.shape;
  options.import.shape_scale_to_m = ShapeScale(args.shape_unit);
  options.validation.top_m = args.top_m;
  options.validation.top_l = args.top_l;
  options.bin_factor = args.bin_factor;
  options.margin_fraction = args.margin_fraction;
  if (!args.albedos.empty()) options.albedos = args.albedos;
  options.num_intensities = args.num_intensities;
  options.pose_jitter.count = args.pose_jitter;
  options.pose_jitter.attitude_rad = args.jitter_attitude_deg * 3.14159265358979323846 / 180.0;
  options.pose_jitter.range_fraction = args.jitter_range_fraction;
  options.pose_jitter.seed = args.jitter_seed;
  if (args.normals != "auto" && args.normals != "smooth" && args.normals != "flat") {
    throw InputError("--normals: '" + args.normals + "' (expected auto, smooth or flat)");
  }
  options.import.auto_smooth_normals = args.normals == "auto";
  options.import.smooth_normals = args.normals == "smooth";
  options.optics = GaussianOptics(args.psf_sigma_px);
  options.import.detail = DetailOf(args.detail_file);
  if (!args.from_fit.empty()) {
    // The fitted model (with its parameters; the sweep keeps varying albedo × Sun intensity,
    // which the frame cannot separate) and the fitted optics PSF.
    if (args.psf_sigma_px > 0)
      throw InputError("--psf-sigma: not with --from-fit (the fit gives the PSF)");
    const std::filesystem::path dir(args.from_fit);
    const BodyDesc fitted = ReadBodyFile((dir / "body.json").string());
    options.models = {fitted.material};
    options.optics = ReadSceneFile((dir / "scene.json").string()).optics;
  }
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  const ReproduceResult result = Reproduce(args.image, options, args.output_dir);
  if (!common.quiet) {
    PrintDerived(result.scene.derived);
    std::printf(
        "%zu templates from %zu renders; import %.2f s, renders %.2f s, validation %.2f s "
        "(NCC + NRMSE %.2f s, noise grid + SSIM %.2f s)\n",
        result.num_templates,
        result.num_renders,
        result.import_seconds,
        result.render_seconds,
        result.validate_seconds,
        result.report.templates_seconds,
        result.report.noise_grid_seconds);
    std::printf("%s%s", PaperRow::MarkdownHeader().c_str(), result.best.Markdown().c_str());
    const RealismComparison& r = result.realism;
    std::printf(
        "realism: SSIM %.3f (MATLAB convention %.3f); power-spectrum slope real %.2f, synthetic "
        "%.2f (%.0f %% apart); gradient distance %.3f; shadow fraction real %.3f, synthetic %.3f; "
        "brightness distance %.4f\n",
        r.ssim,
        r.ssim_matlab,
        r.psd_slope_real,
        r.psd_slope_synthetic,
        100.0 * r.psd_slope_relative_error,
        r.gradient_distance,
        r.shadow_fraction_real,
        r.shadow_fraction_synthetic,
        r.brightness_distance);
    std::printf("report in %s (row.md, mosaic.png, report/best.md)\n", args.output_dir.c_str());
  }
  return kExitOk;
}

int RunFit(const FitArgs& args, const CommonOptions& common) {
  const MissionImage image = ReadMissionImageWithGeometry(args.image, args.geometry.Sources());
  ImportOptions import;
  import.shape_file = args.shape;
  import.shape_scale_to_m = ShapeScale(args.shape_unit);
  const ImportedScene scene = ImportScene(image, import);
  FitOptions options;
  options.model = {args.model, {{"albedo", args.albedo}}};
  const auto& known = KnownReflectanceModels();
  const auto spec = known.find(args.model);
  if (spec == known.end())
    throw InputError("--model: unknown reflectance model '" + args.model + "'");
  // Keep only the fixed names this model has (the default list covers several models).
  for (const std::string& name : args.fixed) {
    const bool has = std::any_of(
        spec->second.begin(), spec->second.end(), [&](const auto& p) { return p.name == name; });
    if (has) options.fixed_parameters.push_back(name);
  }
  options.scale_start = 0;
  options.fit_psf = !args.no_psf;
  options.psf_sigma_start_px = args.no_psf ? 0.0 : args.psf_start_px;
  options.fit_shift = args.shift;
  options.bin_factor = args.bin_factor;
  options.supersampling = args.supersampling;
  options.num_threads = common.threads;
  const cv::Mat real = CameraViewImage(image, UnitImage(image));
  const FitResult fit = FitPhotometry(scene.job, real, options);
  WriteFit(fit, scene.job, real, args.output_dir);
  if (!common.quiet) {
    std::printf("%s: %s, %d evaluations; residual RMS %.5f → %.5f ([0, 1] scale)\n",
                args.image.c_str(),
                fit.status.c_str(),
                fit.evaluations,
                fit.rms_start,
                fit.rms);
    std::printf("| parameter | start | fitted | 1σ |\n|---|---|---|---|\n");
    for (const FittedParameter& p : fit.parameters) {
      std::printf("| %s | %.6g | %.6g | %.2g |\n", p.name.c_str(), p.start, p.value, p.uncertainty);
    }
    std::printf("fit.json, body.json, scene.json and fit.png in %s\n", args.output_dir.c_str());
  }
  return fit.converged ? kExitOk : kExitOutOfTolerance;
}

struct RealismArgs {
  GeometryArgs geometry;
  std::string image, shape, shape_unit, output_dir;
  std::vector<int> bins = {1, 2, 4, 8};
  double margin_fraction = 0.25;
  std::string detail_file;
};

int RunRealism(const RealismArgs& args, const CommonOptions& common) {
  ReproduceOptions options;
  options.geometry = args.geometry.Sources();
  options.import.shape_file = args.shape;
  options.import.shape_scale_to_m = ShapeScale(args.shape_unit);
  options.margin_fraction = args.margin_fraction;
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  std::vector<RealismVariant> variants = DefaultRealismVariants();
  if (const std::optional<SurfaceDetailDesc> detail = DetailOf(args.detail_file)) {
    variants.push_back({"auto + detail", true, false, 0.0, detail});
    variants.push_back({"auto + detail + PSF 1 px", true, false, 1.0, detail});
  }
  const std::vector<RealismRow> rows =
      RealismReport(args.image, options, args.bins, variants, args.output_dir);
  if (!common.quiet) {
    std::printf("%s", RealismRow::MarkdownHeader().c_str());
    for (const RealismRow& row : rows) std::printf("%s", row.Markdown().c_str());
    std::printf("realism.md and one folder per row (mosaic.png, summary.json) in %s\n",
                args.output_dir.c_str());
  }
  return kExitOk;
}

void AddMissionCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  CLI::App* mission =
      app.add_subcommand("mission", "Flown-mission images: import their geometry, reproduce them");
  mission->require_subcommand(1);

  auto import_args = std::make_shared<MissionArgs>();
  CLI::App* import_command = mission->add_subcommand(
      "import", "Write the celestim Scene/Geometry/Body files of a mission image");
  import_command->add_option("IMAGE", import_args->image, "ISIS3 .cub, FITS, PDS3, PDS4, TIFF/PNG")
      ->required();
  import_command->add_option("--shape", import_args->shape, "Shape model (OBJ, PLY, ICQ, tables)");
  import_command->add_option(
      "--shape-unit", import_args->shape_unit, "km or m (default: from the label's radii)");
  import_command->add_option("-o,--output", import_args->output_dir, "Output folder")->required();
  AddDetailOption(import_command, import_args->detail_file);
  AddGeometryOptions(import_command, import_args->geometry);
  table.Add(import_command, [import_args, &common] { return RunImport(*import_args, common); });

  auto reproduce_args = std::make_shared<MissionArgs>();
  CLI::App* reproduce = mission->add_subcommand(
      "reproduce", "Render a mission image's scene over a template sweep and validate it");
  reproduce->add_option("IMAGE", reproduce_args->image, "Mission image")->required();
  reproduce->add_option("--shape", reproduce_args->shape, "Shape model")->required();
  reproduce->add_option(
      "--shape-unit", reproduce_args->shape_unit, "km or m (default: from the label's radii)");
  reproduce->add_option("--top-m", reproduce_args->top_m, "Templates kept after NRMSE");
  reproduce->add_option("--top-l", reproduce_args->top_l, "Candidates kept after SSIM");
  reproduce->add_option("--bin",
                        reproduce_args->bin_factor,
                        "Compare at 1/N resolution (1: the frame's own, as the paper)");
  reproduce
      ->add_option("--margin",
                   reproduce_args->margin_fraction,
                   "Fraction of each side cut from the templates before NCC; the largest "
                   "offset the match can find (default 0.1)")
      ->check(CLI::Range(0.0, 0.4));
  reproduce
      ->add_option("--psf-sigma",
                   reproduce_args->psf_sigma_px,
                   "Gaussian PSF of the optics applied to every template, σ in frame pixels "
                   "(default: none)")
      ->check(CLI::Range(0.0, 50.0));
  reproduce->add_option("--albedos", reproduce_args->albedos, "Albedos of the sweep")
      ->check(CLI::Range(0.0, 1.0));
  reproduce
      ->add_option("--intensities",
                   reproduce_args->num_intensities,
                   "Sun intensities of the sweep (spread over 4× around the matched one)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  reproduce
      ->add_option("--pose-jitter",
                   reproduce_args->pose_jitter,
                   "Jittered poses rendered besides the imported one (each once per model)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  reproduce
      ->add_option("--jitter-attitude",
                   reproduce_args->jitter_attitude_deg,
                   "Largest turn of the body about its centre in a jittered pose, degrees")
      ->check(CLI::Range(0.0, 180.0))
      ->capture_default_str();
  reproduce
      ->add_option("--jitter-range",
                   reproduce_args->jitter_range_fraction,
                   "Largest relative change of the range in a jittered pose")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  reproduce->add_option("--jitter-seed", reproduce_args->jitter_seed, "Seed of the jittered poses")
      ->capture_default_str();
  reproduce->add_option("--normals",
                        reproduce_args->normals,
                        "Shading normals of the shape model: auto (flat facets up to 8 px per "
                        "facet, then interpolated), smooth or flat");
  reproduce->add_option("--from-fit",
                        reproduce_args->from_fit,
                        "Sweep the model and PSF of a `mission fit` output folder instead of the "
                        "five default models");
  reproduce->add_option("-o,--output", reproduce_args->output_dir, "Output folder")->required();
  AddDetailOption(reproduce, reproduce_args->detail_file);
  AddGeometryOptions(reproduce, reproduce_args->geometry);
  table.Add(reproduce, [reproduce_args, &common] { return RunReproduce(*reproduce_args, common); });

  auto realism_args = std::make_shared<RealismArgs>();
  CLI::App* realism = mission->add_subcommand(
      "realism",
      "Reproduce a mission image with each shading and optics option, at several resolutions, "
      "and tabulate how real each looks");
  realism->add_option("IMAGE", realism_args->image, "Mission image")->required();
  realism->add_option("--shape", realism_args->shape, "Shape model")->required();
  realism->add_option(
      "--shape-unit", realism_args->shape_unit, "km or m (default: from the label's radii)");
  realism->add_option("--bins", realism_args->bins, "Bin factors (default 1,2,4,8)")
      ->delimiter(',');
  realism
      ->add_option("--margin",
                   realism_args->margin_fraction,
                   "Fraction of each side cut from the templates before NCC (default 0.25)")
      ->check(CLI::Range(0.0, 0.4));
  realism->add_option("-o,--output", realism_args->output_dir, "Output folder")->required();
  AddDetailOption(realism, realism_args->detail_file);
  AddGeometryOptions(realism, realism_args->geometry);
  table.Add(realism, [realism_args, &common] { return RunRealism(*realism_args, common); });

  auto fit_args = std::make_shared<FitArgs>();
  CLI::App* fit = mission->add_subcommand(
      "fit",
      "Fit reflectance parameters, PSF width, brightness scale and offset to a mission image");
  fit->add_option("IMAGE", fit_args->image, "Mission image")->required();
  fit->add_option("--shape", fit_args->shape, "Shape model")->required();
  fit->add_option(
      "--shape-unit", fit_args->shape_unit, "km or m (default: from the label's radii)");
  fit->add_option("--model", fit_args->model, "Reflectance model (default lunar_lambert)");
  fit->add_option(
         "--albedo", fit_args->albedo, "The model's albedo (kept: only scale × albedo is seen)")
      ->check(CLI::Range(1e-4, 1.0));
  fit->add_option("--fix",
                  fit_args->fixed,
                  "Model parameters held at their start (default: the phase terms beta, gamma, "
                  "delta, l2, l3, b)")
      ->delimiter(',');
  fit->add_option("--psf-start", fit_args->psf_start_px, "PSF σ start, frame px (default 1)")
      ->check(CLI::Range(0.0, 20.0));
  fit->add_flag("--no-psf", fit_args->no_psf, "Fit without a PSF");
  fit->add_flag("--shift", fit_args->shift, "Also fit a sub-pixel image shift (pose refinement)");
  fit->add_option("--bin", fit_args->bin_factor, "Compare at 1/N resolution");
  fit->add_option(
         "--supersampling", fit_args->supersampling, "Angle maps at k × the resolution (default 3)")
      ->check(CLI::Range(1, 8));
  fit->add_option("-o,--output", fit_args->output_dir, "Output folder")->required();
  AddGeometryOptions(fit, fit_args->geometry);
  table.Add(fit, [fit_args, &common] { return RunFit(*fit_args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddMissionCommands);

}  // namespace
}  // namespace celestim
