// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim render` (every sample of a geometry, or a range of them), `celestim demo` (the
// embedded procedural asteroid, no input files) and `celestim labels` (the label maps).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/command_registry.h"
#include "core/config_io.h"
#include "core/default_scene.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/label_catalog.h"
#include "core/render_job.h"
#include "render/job_runner.h"

namespace celestim {
namespace {

struct RenderArgs {
  RenderJobFiles files;
  std::string output_dir;
  bool resume = false;
  std::string labels;
  std::string samples;  // "A:B", "A:" or ":B"
  std::size_t max_samples = 0;
};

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

// "A:B" (0-based, B excluded), "A:" or ":B" into the options' sample range.
void ParseSampleRange(const std::string& text, JobRunOptions& options) {
  const auto colon = text.find(':');
  auto number = [&](const std::string& part, std::size_t fallback) -> std::size_t {
    if (part.empty()) return fallback;
    if (part.find_first_not_of("0123456789") != std::string::npos || part.size() > 18) {
      throw InputError("--samples: \"" + text + "\" is not A:B with sample indices A < B");
    }
    return std::stoull(part);
  };
  if (colon == std::string::npos) {
    throw InputError("--samples: \"" + text + "\" is not A:B (e.g. 0:10, 100:, :50)");
  }
  options.first_sample = number(text.substr(0, colon), 0);
  options.end_sample = number(text.substr(colon + 1), static_cast<std::size_t>(-1));
  if (options.first_sample >= options.end_sample) {
    throw InputError("--samples: \"" + text + "\" selects no sample (A must be below B)");
  }
}

int RunRender(const RenderArgs& args, const CommonOptions& common) {
  RenderJobFiles files = args.files;
  RenderJob job = LoadRenderJob(files);
  if (!args.labels.empty()) job.scene.outputs.labels = ParseLabelList(args.labels, "--labels");
  for (const std::string& warning : job.warnings) spdlog::warn("{}", warning);
  JobRunOptions options;
  options.output_dir = args.output_dir;
  options.resume = args.resume;
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  if (!args.samples.empty()) ParseSampleRange(args.samples, options);
  options.max_samples = args.max_samples;
  options.stop = &StopRequestedBySignal();
  const JobRunResult result = RunRenderJob(job, options);
  if (!common.quiet) PrintSummary(job, result, args.output_dir);
  if (options.stop && *options.stop) {
    spdlog::warn(
        "interrupted: {} holds every sample completed so far (manifest.jsonl); run "
        "again with --resume to continue",
        args.output_dir);
    return kExitInterrupted;
  }
  if (result.stopped) {
    spdlog::info("--max-samples {} reached; run again with --resume to continue", args.max_samples);
  }
  return kExitOk;
}

int RunDemo(const std::string& output_dir, bool stars, const CommonOptions& common) {
  const RenderJob job = stars ? MakeStarTrackerDemoJob() : MakeDemoJob();
  JobRunOptions options;
  options.output_dir = output_dir;
  options.num_threads = common.threads;
  options.progress = !common.no_progress;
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

// The label catalogue (core/label_catalog.h), as a list or as the docs' table.
int RunLabels(bool markdown) {
  if (markdown) {
    std::fputs(LabelCatalogMarkdown().c_str(), stdout);
    return kExitOk;
  }
  for (const LabelSpec& spec : LabelCatalog()) {
    std::printf("%-20s %s%s\n",
                spec.name.c_str(),
                spec.per_body ? "(per body) " : "",
                spec.description.c_str());
  }
  std::printf("%-20s %s\n", "l1", "the per-image L1 record (JSON)");
  return kExitOk;
}

void AddRenderCommands(CLI::App& app, const CommonOptions& common, CommandTable& table) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* render = app.add_subcommand("render", "Render every sample of a geometry file");
  render->add_option("--scene", args->files.scene, "Scene JSON (celestim or CORTO format)")
      ->required();
  render->add_option("--geometry", args->files.geometry, "Geometry JSON (celestim or CORTO format)")
      ->required();
  render->add_option("--body", args->files.bodies, "Body JSON, once per body in geometry order")
      ->required();
  render->add_option("-o,--output", args->output_dir, "Output directory")->required();
  render->add_flag("--resume", args->resume, "Skip samples whose outputs already exist");
  render->add_option("--labels",
                     args->labels,
                     "Comma-separated labels to write (replaces the scene's outputs.labels), e.g. "
                     "l1,mask_lit,depth_range; see docs/config.md");
  render->add_option(
      "--samples", args->samples, "Only samples A to B-1 of the geometry (0-based): A:B, A: or :B");
  render->add_option("--max-samples",
                     args->max_samples,
                     "Render at most N samples (present ones with --resume not counted), then "
                     "stop with a valid manifest");
  render
      ->add_option("--corto-unit-m",
                   args->files.corto_unit_m,
                   "Metres per Blender unit when reading CORTO files")
      ->check(CLI::PositiveNumber);
  table.Add(render, [args, &common] { return RunRender(*args, common); });

  auto demo_output = std::make_shared<std::string>();
  auto demo_stars = std::make_shared<bool>(false);
  CLI::App* demo = app.add_subcommand("demo", "Render the embedded demo asteroid (no input files)");
  demo->add_option("-o,--output",
                   *demo_output,
                   "Output directory (default celestim-demo, or celestim-demo-stars with --stars)");
  demo->add_flag("--stars",
                 *demo_stars,
                 "The star-tracker scene: a 20° field with stars to V 7 (Debian stellarium-data) "
                 "and the asteroid 100 km away, in-band radiometry");
  table.Add(demo, [demo_output, demo_stars, &common] {
    const std::string output = !demo_output->empty() ? *demo_output
                               : *demo_stars         ? "celestim-demo-stars"
                                                     : "celestim-demo";
    return RunDemo(output, *demo_stars, common);
  });

  auto markdown = std::make_shared<bool>(false);
  CLI::App* labels =
      app.add_subcommand("labels", "List the label maps --labels and outputs.labels take");
  labels->add_flag("--markdown", *markdown, "Print the table of docs/config.md instead");
  table.Add(labels, [markdown] { return RunLabels(*markdown); });
}
CELESTIM_REGISTER_COMMANDS(AddRenderCommands);

}  // namespace
}  // namespace celestim
