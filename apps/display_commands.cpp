// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// `celestim display show|list`: the bench monitor, full-screen and pixel-exact. docs/display.md.
#include <memory>

#include "apps/command_registry.h"
#include "display/display_show.h"

namespace celestim {
namespace {

void AddDisplayCommands(CLI::App& app, const CommonOptions&, CommandTable& table) {
  auto show_options = std::make_shared<DisplayShowOptions>();
  CLI::App* display =
      app.add_subcommand("display", "Bench monitor: full-screen, pixel-exact images");
  display->require_subcommand(1);
  CLI::App* show = display->add_subcommand("show", "Show 8/16-bit grey images full screen");
  show->add_option("images", show_options->images, "Image files, shown in order")->required();
  show->add_option(
      "--monitor", show_options->monitor, "Monitor index or name (see `display list`)");
  show->add_option("--fps", show_options->fps, "Images per second")->capture_default_str();
  show->add_flag("--loop", show_options->loop, "Repeat until Escape, window close or Ctrl-C");
  show->add_option("--config", show_options->config_path, "Display config JSON (docs/display.md)");
  show->add_flag("--windowed", show_options->windowed, "A window instead of full screen");
  show->add_option("--bits", show_options->bits, "Bits per channel: 8 or 10");
  show->add_flag("--markers", show_options->markers, "Draw frame markers");
  show->add_option("--duration", show_options->max_duration_s, "Stop after this many seconds");
  table.Add(show, [show_options] { return RunDisplayShow(*show_options); });
  CLI::App* list = display->add_subcommand("list", "Monitors and their video modes");
  table.Add(list, [] { return RunDisplayList(); });
}
CELESTIM_REGISTER_COMMANDS(AddDisplayCommands);

}  // namespace
}  // namespace celestim
