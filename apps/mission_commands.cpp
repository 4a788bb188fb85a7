// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim mission import|reproduce`: flown-mission images to celestim scenes, and their
// reproduction against the real frame (docs/mission.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/command_registry.h"
#include "core/errors.h"
#include "mission/observation.h"
#include "mission/reproduce.h"

namespace celestim {
namespace {

struct MissionArgs {
  std::string image;
  std::string shape;
  std::string shape_unit;  // "", "km", "m"
  std::string output_dir;
  int top_m = 10;
  int top_l = 5;
  int bin_factor = 1;
  double margin_fraction = 0.1;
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
  const MissionImage image = ReadMissionImage(args.image);
  ImportOptions options;
  options.shape_file = args.shape;
  options.shape_scale_to_m = ShapeScale(args.shape_unit);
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
  options.import.shape_file = args.shape;
  options.import.shape_scale_to_m = ShapeScale(args.shape_unit);
  options.validation.top_m = args.top_m;
  options.validation.top_l = args.top_l;
  options.bin_factor = args.bin_factor;
  options.margin_fraction = args.margin_fraction;
  options.num_threads = common.threads;
  options.progress = !common.no_progress && !common.quiet;
  const ReproduceResult result = Reproduce(args.image, options, args.output_dir);
  if (!common.quiet) {
    PrintDerived(result.scene.derived);
    std::printf(
        "%zu templates from %zu renders; import %.2f s, renders %.2f s, validation %.2f s\n",
        result.num_templates,
        result.num_renders,
        result.import_seconds,
        result.render_seconds,
        result.validate_seconds);
    std::printf("%s%s", PaperRow::MarkdownHeader().c_str(), result.best.Markdown().c_str());
    std::printf("report in %s (row.md, mosaic.png, report/best.md)\n", args.output_dir.c_str());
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
  reproduce->add_option("-o,--output", reproduce_args->output_dir, "Output folder")->required();
  table.Add(reproduce, [reproduce_args, &common] { return RunReproduce(*reproduce_args, common); });
}

CELESTIM_REGISTER_COMMANDS(AddMissionCommands);

}  // namespace
}  // namespace celestim
