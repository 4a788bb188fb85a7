// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "display/display_config.h"

#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/json_reader.h"

namespace celestim {
namespace {

Corner ReadCorner(const JsonReader& reader) {
  const std::string s = reader.AsString();
  if (s == "top_left") return Corner::kTopLeft;
  if (s == "top_right") return Corner::kTopRight;
  if (s == "bottom_left") return Corner::kBottomLeft;
  if (s == "bottom_right") return Corner::kBottomRight;
  reader.Fail("expected top_left, top_right, bottom_left or bottom_right");
}

int IntInRange(const JsonReader& parent, const std::string& key, int fallback, int lo, int hi) {
  if (!parent.Has(key)) return fallback;
  const int v = parent.Int(key);
  if (v < lo || v > hi) {
    parent.FailMember(key, "expected " + std::to_string(lo) + " … " + std::to_string(hi));
  }
  return v;
}

double LevelMember(const JsonReader& parent, const std::string& key, double fallback) {
  if (!parent.Has(key)) return fallback;
  const double v = parent.Number(key);
  if (v < 0 || v > 1) parent.FailMember(key, "expected a drive level in [0, 1]");
  return v;
}

FrameMarkerOptions ReadMarkers(const JsonReader& m) {
  FrameMarkerOptions out;
  out.enabled = m.BoolOr("enabled", true);
  if (m.Has("corner")) out.corner = ReadCorner(m.Child("corner"));
  out.cell_px = IntInRange(m, "cell_px", out.cell_px, 1, 256);
  out.margin_px = IntInRange(m, "margin_px", out.margin_px, 0, 16384);
  m.CheckAllKeysRead();
  return out;
}

DisplayOptions ReadDisplayOptions(const JsonReader& root) {
  DisplayOptions out;
  if (root.Has("monitor")) {
    const JsonReader monitor = root.Child("monitor");
    if (monitor.value().is_number_integer()) {
      const int index = monitor.AsInt();
      if (index < 0) monitor.Fail("expected a monitor index ≥ 0 or a monitor name");
      out.monitor = std::to_string(index);
    } else {
      out.monitor = monitor.AsString();
      if (out.monitor.empty()) monitor.Fail("expected a monitor index or a non-empty name");
    }
  }
  out.fullscreen = root.BoolOr("fullscreen", out.fullscreen);
  if (root.Has("window_size_px")) {
    const JsonReader size = root.Child("window_size_px");
    const std::vector<double> wh = size.AsNumbers(2);
    for (double v : wh) {
      if (v != std::floor(v) || v < 1 || v > 16384) size.Fail("expected two integers 1 … 16384");
    }
    out.window_width_px = static_cast<int>(wh[0]);
    out.window_height_px = static_cast<int>(wh[1]);
  }
  if (root.Has("bits")) {
    out.requested_bits = root.Int("bits");
    if (out.requested_bits != 8 && out.requested_bits != 10)
      root.FailMember("bits", "expected 8 or 10");
  }
  out.vsync = root.BoolOr("vsync", out.vsync);
  if (root.Has("min_frame_interval_s")) {
    out.min_frame_interval_s = root.Number("min_frame_interval_s");
    if (out.min_frame_interval_s < 0 || out.min_frame_interval_s > 3600) {
      root.FailMember("min_frame_interval_s", "expected 0 … 3600 s");
    }
  }
  out.hide_cursor = root.BoolOr("hide_cursor", out.hide_cursor);
  PresentationOptions& p = out.presentation;
  if (root.Has("offset_px")) {
    const JsonReader offset = root.Child("offset_px");
    const std::vector<double> xy = offset.AsNumbers(2);
    for (double v : xy) {
      if (v != std::floor(v) || v < 0 || v > 16384) {
        offset.Fail("expected two whole numbers of pixels ≥ 0 (images are never resampled)");
      }
    }
    p.centered = false;
    p.offset_x_px = static_cast<int>(xy[0]);
    p.offset_y_px = static_cast<int>(xy[1]);
  }
  p.background_level = LevelMember(root, "background_level", p.background_level);
  p.dither = root.BoolOr("dither", p.dither);
  if (root.Has("lut")) {
    const JsonReader lut = root.Child("lut");
    const std::size_t n = lut.ArraySize();
    if (n < 2 || n > 65536) lut.Fail("expected 2 … 65536 drive levels");
    p.lut.levels.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const JsonReader e = lut.Element(i);
      p.lut.levels[i] = e.AsFiniteNumber();
      if (p.lut.levels[i] < 0 || p.lut.levels[i] > 1) e.Fail("expected a drive level in [0, 1]");
    }
  }
  if (root.Has("frame_markers")) p.markers = ReadMarkers(root.Child("frame_markers"));
  root.CheckAllKeysRead();
  out.Check();
  return out;
}

}  // namespace

DisplayOptions LoadDisplayConfig(const std::string& path) {
  const nlohmann::json json = ParseJsonFile(path);
  return ReadDisplayOptions(JsonReader(json, path));
}

DisplayOptions ParseDisplayConfig(const std::string& json_text, const std::string& source_name) {
  const nlohmann::json json = ParseJsonText(json_text, source_name);
  return ReadDisplayOptions(JsonReader(json, source_name));
}

}  // namespace celestim
