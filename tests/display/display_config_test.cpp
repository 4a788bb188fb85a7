// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/display_config.h"

#include <gtest/gtest.h>

#include "core/errors.h"

namespace celestim {
namespace {

TEST(DisplayConfig, ReadsEveryField) {
  const DisplayOptions o = ParseDisplayConfig(R"({
    "monitor": "DP-1", "fullscreen": false, "window_size_px": [800, 601], "bits": 10,
    "vsync": false, "min_frame_interval_s": 0.1, "hide_cursor": false,
    "offset_px": [3, 5], "background_level": 0.25, "dither": true, "lut": [0, 0.5, 1],
    "frame_markers": {"corner": "bottom_right", "cell_px": 4, "margin_px": 2}
  })",
                                              "bench.json");
  EXPECT_EQ(o.monitor, "DP-1");
  EXPECT_FALSE(o.fullscreen);
  EXPECT_EQ(o.window_width_px, 800);
  EXPECT_EQ(o.window_height_px, 601);
  EXPECT_EQ(o.requested_bits, 10);
  EXPECT_FALSE(o.vsync);
  EXPECT_DOUBLE_EQ(o.min_frame_interval_s, 0.1);
  EXPECT_FALSE(o.hide_cursor);
  EXPECT_FALSE(o.presentation.centered);
  EXPECT_EQ(o.presentation.offset_x_px, 3);
  EXPECT_EQ(o.presentation.offset_y_px, 5);
  EXPECT_DOUBLE_EQ(o.presentation.background_level, 0.25);
  EXPECT_TRUE(o.presentation.dither);
  EXPECT_EQ(o.presentation.lut.levels, (std::vector<double>{0, 0.5, 1}));
  EXPECT_TRUE(o.presentation.markers.enabled);
  EXPECT_EQ(o.presentation.markers.corner, Corner::kBottomRight);
  EXPECT_EQ(o.presentation.markers.cell_px, 4);
  EXPECT_EQ(o.presentation.markers.margin_px, 2);

  const DisplayOptions defaults = ParseDisplayConfig("{\"monitor\": 1}", "d.json");
  EXPECT_EQ(defaults.monitor, "1");
  EXPECT_TRUE(defaults.fullscreen);
  EXPECT_TRUE(defaults.presentation.centered);
  EXPECT_FALSE(defaults.presentation.markers.enabled);
}

void ExpectConfigError(const std::string& json,
                       const std::string& path,
                       const std::string& value_text) {
  try {
    ParseDisplayConfig(json, "bench.json");
    ADD_FAILURE() << "accepted " << json;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "bench.json");
    EXPECT_EQ(e.json_path(), path) << e.what();
    EXPECT_NE(e.value().find(value_text), std::string::npos) << e.what();
  }
}

TEST(DisplayConfig, ErrorsNameTheFileTheFieldAndTheValue) {
  ExpectConfigError(R"({"bits": 12})", "/bits", "12");
  ExpectConfigError(R"({"lut": [0, 0.5, 1.5]})", "/lut/2", "1.5");
  ExpectConfigError(R"({"offset_px": [1.5, 2]})", "/offset_px", "1.5");
  ExpectConfigError(
      R"({"frame_markers": {"corner": "middle"}})", "/frame_markers/corner", "middle");
  ExpectConfigError(R"({"frame_markers": {"cell_px": 0}})", "/frame_markers/cell_px", "0");
  ExpectConfigError(R"({"background_level": -1})", "/background_level", "-1");
  ExpectConfigError(R"({"monitor": -2})", "/monitor", "-2");
  ExpectConfigError(R"({"fullscreen": true, "dithr": true})", "/dithr", "true");
  EXPECT_THROW(LoadDisplayConfig("/nonexistent/bench.json"), InputError);
}

}  // namespace
}  // namespace celestim
