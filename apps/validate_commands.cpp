// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim validate`: rank synthetic templates against a real image (NCC, NRMSE, the noise grid,
// SSIM). docs/validation.md.
#include <spdlog/spdlog.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/command_registry.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/render_job.h"
#include "mission/mission_image.h"
#include "validation/pipeline.h"
#include "validation/template_sources.h"

namespace celestim {
namespace {

struct ValidateArgs {
  std::string real;
  std::string templates;  // folder or glob
  std::string sweep;      // or a sweep file with a scene
  RenderJobFiles job_files;
  std::string report_dir;
  ValidationOptions options;
};

// The real frame: a PNG or TIFF as stored, or a mission frame (ISIS3, FITS, PDS3, PDS4) on
// [0, 1] as the camera saw it (docs/mission.md, "Readers").
cv::Mat ReadRealImage(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".jpg" || ext == ".jpeg")
    return ReadImage(path);
  const MissionImage image = ReadMissionImage(path);
  return CameraViewImage(image, UnitImage(image));
}

int RunValidate(const ValidateArgs& args, const CommonOptions& common) {
  ValidationOptions options = args.options;
  options.progress = !common.no_progress && !common.quiet;
  const cv::Mat real = ReadRealImage(args.real);
  std::vector<TemplateSource> templates;
  if (!args.templates.empty() == !args.sweep.empty()) {
    throw InputError(
        "validate: give either --templates or --sweep (with --scene, --geometry, --body)");
  }
  if (!args.templates.empty()) {
    templates = TemplatesFromFiles(args.templates);
  } else {
    if (args.job_files.scene.empty() || args.job_files.geometry.empty() ||
        args.job_files.bodies.empty()) {
      throw InputError("validate: --sweep needs --scene, --geometry and --body");
    }
    RenderJobFiles files = args.job_files;
    const RenderJob job = LoadRenderJob(files);
    for (const std::string& warning : job.warnings) spdlog::warn("{}", warning);
    templates = TemplatesFromSweep(job, ReadTemplateSweep(args.sweep));
  }
  spdlog::info("validating {} against {} templates ({} noise combinations each for the best {})",
               args.real,
               templates.size(),
               NoiseGrid(args.options).size(),
               args.options.top_m);
  const ValidationReport report = RunValidation(real, templates, options);
  WriteValidationReport(report, real, templates, options, args.report_dir);
  if (!common.quiet) {
    std::printf("celestim: validation report in %s (templates %.2f s, noise grid %.2f s)\n",
                args.report_dir.c_str(),
                report.templates_seconds,
                report.noise_grid_seconds);
    for (std::size_t r = 0; r < report.best.size(); ++r) {
      const CandidateScore& c = report.best[r];
      std::printf("  %zu. %s  mean %g var %g blur %g brightness %g  SSIM %.4f  NRMSE %.3e\n",
                  r + 1,
                  c.id.c_str(),
                  c.noise.gaussian_mean,
                  c.noise.gaussian_variance,
                  c.noise.blur_sigma_px,
                  c.noise.brightness_gain,
                  c.ssim,
                  c.nrmse);
    }
  }
  return kExitOk;
}

void AddValidateCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* validate = app.add_subcommand(
      "validate", "Rank synthetic templates against a real image (NCC, NRMSE, noise grid, SSIM)");
  validate->add_option("--real", args->real, "The real image")->required();
  validate->add_option("--templates", args->templates, "Folder or glob of template images");
  validate->add_option(
      "--sweep", args->sweep, "Sweep JSON (models × albedo × irradiance) rendered on the fly");
  validate->add_option("--scene", args->job_files.scene, "Scene for --sweep");
  validate->add_option(
      "--geometry", args->job_files.geometry, "Geometry for --sweep (first sample)");
  validate->add_option(
      "--body", args->job_files.bodies, "Body for --sweep (Body JSON or shape file)");
  validate
      ->add_option("--corto-unit-m",
                   args->job_files.corto_unit_m,
                   "Metres per Blender unit when reading CORTO files")
      ->check(CLI::PositiveNumber);
  validate->add_option("--top-m", args->options.top_m, "Templates kept after NRMSE")
      ->capture_default_str();
  validate->add_option("--top-l", args->options.top_l, "Candidates kept after SSIM")
      ->capture_default_str();
  validate->add_option("--seed", args->options.seed, "Noise seed")->capture_default_str();
  validate->add_flag("!--ssim-only",
                     args->options.match_noise_level,
                     "Rank by SSIM alone, as the paper (default: the Gaussian variance is chosen "
                     "by the noise level, which SSIM cannot tell)");
  validate->add_option("-o,--output", args->report_dir, "Report directory")->required();
  table.Add(validate, [args, &common] { return RunValidate(*args, common); });
}
CELESTIM_REGISTER_COMMANDS(AddValidateCommands);

}  // namespace
}  // namespace celestim
