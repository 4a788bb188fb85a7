// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// The `celestim` command: a table of subcommands, each calling one library function.
// Exit codes: 0 success, 2 bad input (config, mesh, arguments), 1 internal error.

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "apps/command_registry.h"
#include "core/config_io.h"
#include "core/default_scene.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/render_job.h"
#include "display/display_show.h"
#include "noise/noise_runner.h"
#include "postproc/runner.h"
#include "render/job_runner.h"
#include "validation/pipeline.h"
#include "validation/template_sources.h"

namespace celestim {
namespace {

void PrintSummary(const RenderJob& job, const JobRunResult& result, const std::string& output_dir) {
  std::size_t rendered = 0;
  double render_s = 0;
  std::size_t rays = 0;
  for (const SampleResult& s : result.samples) {
    if (s.skipped) continue;
    ++rendered;
    render_s += s.stats.seconds;
    rays += s.stats.TotalRays();
  }
  std::printf("celestim: %zu of %zu samples rendered (%zu resumed) into %s\n",
              rendered,
              result.samples.size(),
              result.samples.size() - rendered,
              output_dir.c_str());
  std::printf("  bodies: %zu, %zu faces, meshes and BVH built in %.3f s\n",
              job.bodies.size(),
              result.total_faces,
              result.build_seconds);
  if (rendered > 0) {
    std::printf("  render: %.1f ms per frame (%dx%d), %.1f Mrays/s\n",
                1e3 * render_s / rendered,
                job.scene.camera.width(),
                job.scene.camera.height(),
                rays / render_s * 1e-6);
  }
  for (const SampleResult& s : result.samples) {
    if (s.skipped) continue;
    const double full = job.scene.RadianceFullScale();
    std::printf("  sample %zu: %zu body pixels, peak radiance %.4g W/m2/sr (%.1f %% of full scale)",
                s.index,
                s.stats.hit_pixels,
                s.max_radiance,
                100.0 * s.max_radiance / full);
    for (const std::string& f : s.files.All()) std::printf("\n    %s", f.c_str());
    std::printf("\n");
    if (result.samples.size() > 8 && s.index >= 7) {
      std::printf("  ...\n");
      break;
    }
  }
}

int RunRender(const RenderJobFiles& files,
              const std::string& labels,
              const std::string& output_dir,
              bool resume,
              const CommonOptions& common) {
  RenderJob job = LoadRenderJob(files);
  if (!labels.empty()) job.scene.outputs.labels = ParseLabelList(labels, "--labels");
  for (const std::string& warning : job.warnings) spdlog::warn("{}", warning);
  JobRunOptions options{output_dir, resume, common.threads, !common.no_progress && !common.quiet};
  const JobRunResult result = RunRenderJob(job, options);
  if (!common.quiet) PrintSummary(job, result, output_dir);
  return kExitOk;
}

int RunDemo(const std::string& output_dir, const CommonOptions& common) {
  const RenderJob job = MakeDemoJob();
  JobRunOptions options{output_dir, /*resume=*/false, common.threads, !common.no_progress};
  const JobRunResult result = RunRenderJob(job, options);
  // The demo's inputs, so that `celestim render` can reproduce and vary it.
  namespace fs = std::filesystem;
  const fs::path dir(output_dir);
  WriteTextAtomically((dir / "scene.json").string(), SceneToJson(job.scene).dump(2) + "\n");
  WriteTextAtomically((dir / "geometry.json").string(),
                      GeometryToJson(job.geometry).dump(2) + "\n");
  WriteTextAtomically((dir / "body.json").string(), BodyToJson(job.bodies[0]).dump(2) + "\n");
  if (!common.quiet) {
    PrintSummary(job, result, output_dir);
    std::printf(
        "  inputs written to %s/{scene,geometry,body}.json; re-render with:\n"
        "    celestim render --scene %s/scene.json --geometry %s/geometry.json "
        "--body %s/body.json -o OUT\n",
        output_dir.c_str(),
        output_dir.c_str(),
        output_dir.c_str(),
        output_dir.c_str());
  }
  return kExitOk;
}

struct ValidateArgs {
  std::string real;
  std::string templates;  // folder or glob
  std::string sweep;      // or a sweep file with a scene
  RenderJobFiles job_files;
  std::string report_dir;
  ValidationOptions options;
};

int RunValidate(ValidateArgs args, const CommonOptions& common) {
  const cv::Mat real = ReadImage(args.real);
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
    templates = TemplatesFromSweep(LoadRenderJob(args.job_files), ReadTemplateSweep(args.sweep));
  }
  spdlog::info("validating {} against {} templates ({} noise combinations each for the best {})",
               args.real,
               templates.size(),
               NoiseGrid(args.options).size(),
               args.options.top_m);
  const ValidationReport report = RunValidation(real, templates, args.options);
  WriteValidationReport(report, real, templates, args.options, args.report_dir);
  if (!common.quiet) {
    std::printf("celestim: validation report in %s\n", args.report_dir.c_str());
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

int RunNoise(NoiseRunOptions options, const CommonOptions& common) {
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  const NoiseRunResult result = RunNoiseOnPath(options);
  if (!common.quiet) {
    std::printf("celestim: noise (run seed %llu) on %zu image(s)\n",
                static_cast<unsigned long long>(result.run_seed),
                result.images.size());
    for (const NoiseImageResult& image : result.images) {
      std::printf("  %s -> %s (labels %s)\n",
                  image.input.c_str(),
                  image.output.c_str(),
                  image.labels.c_str());
    }
  }
  return kExitOk;
}

int RunPostprocCommand(PostprocOptions options, int size_px, const CommonOptions& common) {
  options.pipeline.output_width_px = options.pipeline.output_height_px = size_px;
  options.progress = !common.no_progress && !common.quiet;
  const PostprocRunResult result = RunPostproc(options);
  if (!common.quiet) {
    std::printf("celestim: %zu samples from %zu inputs into %s (%zu skipped) in %.2f s\n",
                result.samples.size(),
                result.inputs,
                options.output_dir.c_str(),
                result.skipped.size(),
                result.seconds);
    for (const SkippedInput& skipped : result.skipped) {
      std::printf("  skipped %s: %s\n", skipped.image.c_str(), skipped.reason.c_str());
    }
  }
  return kExitOk;
}

int Main(int argc, char** argv) {
  CLI::App app{"celestim: synthetic images of celestial bodies with exact labels"};
  app.require_subcommand(1);
  CommonOptions common;
  app.add_flag("-v,--verbose", common.verbose, "Log debug messages");
  app.add_flag("-q,--quiet", common.quiet, "Log warnings and errors only; no summary");
  app.add_option("-j,--threads", common.threads, "Worker threads (0: every core)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-progress", common.no_progress, "No progress bar");

  CLI::App* render = app.add_subcommand("render", "Render every sample of a geometry file");
  RenderJobFiles files;
  std::string render_output;
  bool resume = false;
  std::string labels;
  render->add_option("--scene", files.scene, "Scene JSON (celestim or CORTO format)")->required();
  render->add_option("--geometry", files.geometry, "Geometry JSON (celestim or CORTO format)")
      ->required();
  render->add_option("--body", files.bodies, "Body JSON, once per body in geometry order")
      ->required();
  render->add_option("-o,--output", render_output, "Output directory")->required();
  render->add_flag("--resume", resume, "Skip samples whose outputs already exist");
  render->add_option("--labels",
                     labels,
                     "Comma-separated labels to write (replaces the scene's outputs.labels), e.g. "
                     "l1,mask_lit,depth_range; see docs/config.md");
  render
      ->add_option(
          "--corto-unit-m", files.corto_unit_m, "Metres per Blender unit when reading CORTO files")
      ->check(CLI::PositiveNumber);

  CLI::App* demo = app.add_subcommand("demo", "Render the embedded demo asteroid (no input files)");
  std::string demo_output = "celestim-demo";
  demo->add_option("-o,--output", demo_output, "Output directory")->capture_default_str();

  CLI::App* validate = app.add_subcommand(
      "validate", "Rank synthetic templates against a real image (NCC, NRMSE, noise grid, SSIM)");
  ValidateArgs validate_args;
  validate->add_option("--real", validate_args.real, "The real image")->required();
  validate->add_option("--templates", validate_args.templates, "Folder or glob of template images");
  validate->add_option("--sweep",
                       validate_args.sweep,
                       "Sweep JSON (models × albedo × irradiance) rendered on the fly");
  validate->add_option("--scene", validate_args.job_files.scene, "Scene for --sweep");
  validate->add_option(
      "--geometry", validate_args.job_files.geometry, "Geometry for --sweep (first sample)");
  validate->add_option("--body", validate_args.job_files.bodies, "Body for --sweep");
  validate->add_option("--top-m", validate_args.options.top_m, "Templates kept after NRMSE")
      ->capture_default_str();
  validate->add_option("--top-l", validate_args.options.top_l, "Candidates kept after SSIM")
      ->capture_default_str();
  validate->add_option("--seed", validate_args.options.seed, "Noise seed")->capture_default_str();
  validate->add_flag(
      "!--ssim-only",
      validate_args.options.match_noise_level,
      "Rank by SSIM alone, as the paper (default: the Gaussian variance is chosen by "
      "the noise level, which SSIM cannot tell)");
  validate->add_option("-o,--output", validate_args.report_dir, "Report directory")->required();

  CLI::App* noise = app.add_subcommand("noise", "Apply a Noise JSON to an image or a folder");
  NoiseRunOptions noise_options;
  std::uint64_t noise_seed = 0;
  noise->add_option("input", noise_options.input, "Image file or folder")->required();
  noise->add_option("-c,--config", noise_options.config_file, "Noise JSON (docs/noise.md)")
      ->required();
  noise->add_option("-o,--output", noise_options.output, "Output folder (or file for one image)")
      ->required();
  CLI::Option* noise_seed_option =
      noise->add_option("--seed", noise_seed, "Run seed (default: the Noise JSON's seed, else 0)");
  noise->add_flag("--histograms", noise_options.histograms, "Also write before/after histograms");

  CLI::App* postproc = app.add_subcommand(
      "postproc", "Turn a rendered dataset into M×M samples with exactly transformed labels");
  PostprocOptions postproc_options;
  int postproc_size = 128;
  postproc->add_option("dataset", postproc_options.input_dir, "A `celestim render` output folder")
      ->required();
  postproc->add_option("-o,--output", postproc_options.output_dir, "Output dataset folder")
      ->required();
  postproc->add_option("--size", postproc_size, "Output side M in pixels")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  postproc->add_option("--repeat", postproc_options.repeat, "Random paddings per input image")
      ->capture_default_str();
  postproc->add_option("--seed", postproc_options.seed, "Padding seed")->capture_default_str();
  postproc->add_option("--images",
                       postproc_options.image_dir,
                       "Take the S0 images from this folder (e.g. `celestim noise` output)");
  postproc->add_flag("--resume", postproc_options.resume, "Keep samples already written");

  CLI::App* display_cmd =
      app.add_subcommand("display", "Bench monitor: full-screen, pixel-exact images");
  display_cmd->require_subcommand(1);
  CLI::App* display_show =
      display_cmd->add_subcommand("show", "Show 8/16-bit grey images full screen");
  DisplayShowOptions show_options;
  display_show->add_option("images", show_options.images, "Image files, shown in order")
      ->required();
  display_show->add_option(
      "--monitor", show_options.monitor, "Monitor index or name (see `display list`)");
  display_show->add_option("--fps", show_options.fps, "Images per second")->capture_default_str();
  display_show->add_flag(
      "--loop", show_options.loop, "Repeat until Escape, window close or Ctrl-C");
  display_show->add_option(
      "--config", show_options.config_path, "Display config JSON (docs/display.md)");
  display_show->add_flag("--windowed", show_options.windowed, "A window instead of full screen");
  display_show->add_option("--bits", show_options.bits, "Bits per channel: 8 or 10");
  display_show->add_flag("--markers", show_options.markers, "Draw frame markers");
  display_show->add_option(
      "--duration", show_options.max_duration_s, "Stop after this many seconds");
  CLI::App* display_list = display_cmd->add_subcommand("list", "Monitors and their video modes");

  // Groups in their own files (apps/*_commands.cpp).
  CommandTable table;
  for (CommandGroup group : CommandGroups()) group(app, common, table);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  auto logger = spdlog::stderr_color_mt("celestim");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%l] %v");
  spdlog::set_level(common.verbose ? spdlog::level::debug
                                   : (common.quiet ? spdlog::level::warn : spdlog::level::info));
  try {
    if (*render) return RunRender(files, labels, render_output, resume, common);
    if (*demo) return RunDemo(demo_output, common);
    if (*validate) return RunValidate(validate_args, common);
    if (*postproc) return RunPostprocCommand(postproc_options, postproc_size, common);
    if (*display_show) return RunDisplayShow(show_options);
    if (*display_list) return RunDisplayList();
    if (const auto run = table.Selected()) return run();
    if (*noise) {
      if (*noise_seed_option) noise_options.seed = noise_seed;
      return RunNoise(noise_options, common);
    }
  } catch (const InputError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return kExitInternalError;
  }
  return kExitInternalError;
}

}  // namespace
}  // namespace celestim

int main(int argc, char** argv) { return celestim::Main(argc, argv); }
