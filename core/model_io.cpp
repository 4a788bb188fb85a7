// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/model_io.h"

#include <cstdio>
#include <filesystem>
#include <numbers>

#include "core/errors.h"
#include "core/image_io.h"
#include "core/mesh_io.h"

namespace celestim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string RockFileName(std::size_t index) {
  const std::string number = std::to_string(index);
  return "rocks/rock_" + std::string(number.size() < 2 ? 2 - number.size() : 0, '0') + number +
         ".ply";
}

}  // namespace

void SaveObj(const TriangleMesh& mesh, const std::string& path) {
  std::string text;
  text.reserve(40 * (mesh.NumVertices() + mesh.NumFaces()));
  text += "# celestim generated surface, metres, body frame\n";
  char line[128];
  for (const Eigen::Vector3f& v : mesh.vertices_m) {
    // 9 significant digits round-trip a float exactly.
    std::snprintf(line, sizeof(line), "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    text += line;
  }
  int group = -1;
  for (std::size_t f = 0; f < mesh.NumFaces(); ++f) {
    if (mesh.HasGroups() && mesh.face_groups[f] != group) {
      group = mesh.face_groups[f];
      text += "g " + mesh.group_names[static_cast<std::size_t>(group)] + "\n";
    }
    const Eigen::Vector3i& c = mesh.faces[f];
    std::snprintf(line, sizeof(line), "f %d %d %d\n", c[0] + 1, c[1] + 1, c[2] + 1);
    text += line;
  }
  WriteTextAtomically(path, text);
}

nlohmann::json CraterCatalogueToJson(const std::vector<Crater>& craters) {
  nlohmann::json list = nlohmann::json::array();
  for (const Crater& c : craters) {
    list.push_back({{"id", c.id},
                    {"longitude_deg", c.longitude_rad * kRadToDeg},
                    {"latitude_deg", c.latitude_rad * kRadToDeg},
                    {"centre_m", Vec(c.centre_m)},
                    {"normal", Vec(c.normal)},
                    {"diameter_m", c.diameter_m},
                    {"depth_m", c.depth_m},
                    {"rim_height_m", c.rim_height_m},
                    {"terrain", c.smooth_terrain ? "smooth" : "rough"}});
  }
  return {{"frame", "body-fixed; longitude east-positive atan2(y, x), latitude asin(z / |r|)"},
          {"craters", list}};
}

nlohmann::json BoulderListToJson(const BoulderField& field) {
  nlohmann::json rocks = nlohmann::json::array();
  for (std::size_t r = 0; r < field.rocks.size(); ++r) rocks.push_back(RockFileName(r));
  nlohmann::json list = nlohmann::json::array();
  for (const Boulder& b : field.boulders) {
    const Eigen::Quaterniond& q = b.orientation;
    list.push_back(
        {{"id", b.id},
         {"mesh", b.mesh},
         {"position_m", Vec(b.position_m)},
         {"orientation", {q.w(), q.x(), q.y(), q.z()}},
         {"diameter_m", b.diameter_m},
         {"embedded_fraction", b.embedded_fraction},
         {"class", b.boulder_class == BoulderClass::kProminent ? "prominent" : "small"}});
  }
  return {{"transform",
           "body point = position_m + diameter_m * (orientation * rock point); orientation scalar "
           "first, rock frame to body frame; rock meshes have volume-equivalent diameter 1"},
          {"rock_meshes", rocks},
          {"boulders", list}};
}

nlohmann::json ModelReportToJson(const ModelReport& r) {
  return {{"loop_levels", r.loop_levels},
          {"base_volume_m3", r.base_volume_m3},
          {"volume_change", r.volume_change},
          {"volume_restored", r.volume_restored},
          {"craters_requested", r.craters_requested},
          {"craters_placed", r.craters_placed},
          {"boulders_requested", r.boulders_requested},
          {"boulders_placed", r.boulders_placed},
          {"smooth_area_fraction", r.smooth_area_fraction},
          {"seconds",
           {{"refine", r.seconds_refine},
            {"relief", r.seconds_relief},
            {"boulders", r.seconds_boulders}}}};
}

std::vector<std::string> WriteGeneratedBody(const GeneratedBody& body,
                                            const ModelConfig& config,
                                            const std::string& output_dir,
                                            const std::string& surface_format) {
  namespace fs = std::filesystem;
  const fs::path dir(output_dir);
  std::vector<std::string> written;
  auto path = [&](const std::string& name) {
    written.push_back((dir / name).string());
    return written.back();
  };
  // SavePly writes into existing directories only.
  std::error_code error;
  fs::create_directories(body.boulders.rocks.empty() ? dir : dir / "rocks", error);
  if (error) throw InputError(output_dir + ": cannot create (" + error.message() + ")");
  if (surface_format == "obj") {
    SaveObj(body.surface, path("surface.obj"));
  } else if (surface_format == "ply") {
    SavePly(body.surface, path("surface.ply"));
  } else {
    throw InputError("surface format must be obj or ply (value: " + surface_format + ")");
  }
  for (std::size_t r = 0; r < body.boulders.rocks.size(); ++r) {
    SavePly(*body.boulders.rocks[r], path(RockFileName(r)));
  }
  WriteTextAtomically(path("boulders.json"), BoulderListToJson(body.boulders).dump(1) + "\n");
  WriteTextAtomically(path("craters.json"), CraterCatalogueToJson(body.craters).dump(1) + "\n");
  WriteTextAtomically(path("model.json"), ModelConfigToJson(config).dump(2) + "\n");
  const nlohmann::json body_json = {{"name", "generated"},
                                    {"shape", {{"model", "model.json"}}},
                                    {"material", {{"model", "lambert"}, {"albedo", 0.1}}}};
  WriteTextAtomically(path("body.json"), body_json.dump(2) + "\n");
  WriteTextAtomically(path("report.json"), ModelReportToJson(body.report).dump(2) + "\n");
  return written;
}

}  // namespace celestim
