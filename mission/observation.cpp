// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/observation.h"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/config_io.h"
#include "core/errors.h"
#include "core/image_io.h"
#include "core/mesh_io.h"

namespace celestim {
namespace {

constexpr double kAuKm = 149597870.7;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a×b| and a·b stays exact for small and near-π angles, unlike acos.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

void LatLonDeg(const Eigen::Vector3d& v, double* lat_deg, double* lon_deg) {
  *lat_deg = std::atan2(v.z(), std::hypot(v.x(), v.y())) * kDegPerRad;
  double lon = std::atan2(v.y(), v.x()) * kDegPerRad;
  if (lon < 0) lon += 360.0;
  *lon_deg = lon;
}

void RaDecDeg(const Eigen::Vector3d& direction, double* ra_deg, double* dec_deg) {
  LatLonDeg(direction, dec_deg, ra_deg);
}

std::string Lowercase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// km or m: the mesh's bounding radius compared with the label's largest radius.
double ShapeScaleToMetres(const std::string& shape_file,
                          const MissionMetadata& meta,
                          std::vector<std::string>* notes) {
  const LoadedMesh loaded = LoadMesh(shape_file);
  const double radius_units = loaded.mesh.BoundingRadius();
  if (!meta.body_radii_km)
    throw InputError(shape_file +
                     ": the label gives no body radii, so the shape's unit cannot "
                     "be told; give it (--shape-unit km or m)");
  const double radius_km = meta.body_radii_km->maxCoeff();
  const double ratio_if_km = radius_units / radius_km;
  const double ratio_if_m = radius_units / (radius_km * 1000.0);
  char text[256];
  if (ratio_if_km > 0.5 && ratio_if_km < 2.0) {
    std::snprintf(text,
                  sizeof text,
                  "shape unit: km (bounding radius %.4g units vs. label radius %.4g km)",
                  radius_units,
                  radius_km);
    notes->push_back(text);
    return 1000.0;
  }
  if (ratio_if_m > 0.5 && ratio_if_m < 2.0) {
    std::snprintf(text,
                  sizeof text,
                  "shape unit: m (bounding radius %.4g units vs. label radius %.4g km)",
                  radius_units,
                  radius_km);
    notes->push_back(text);
    return 1.0;
  }
  std::snprintf(text,
                sizeof text,
                ": bounding radius %.6g units matches neither km nor m for the label's radius "
                "%.6g km (wrong body?); give the unit (--shape-unit)",
                radius_units,
                radius_km);
  throw InputError(shape_file + text);
}

}  // namespace

std::string DescribeMissingGeometry(const MissionImage& image) {
  const std::vector<std::string> missing = MissingGeometry(image);
  if (missing.empty()) return "";
  std::string text = image.path + ": cannot reproduce this image: ";
  if (image.metadata.utc) {
    text += "the file gives the epoch only (" + *image.metadata.utc + " UTC, from the " +
            image.metadata.utc_source + ")";
  } else {
    text += "the file gives no geometry";
  }
  text += "; missing:";
  for (const std::string& item : missing) text += "\n  - " + item;
  return text;
}

DerivedGeometry DeriveGeometry(const MissionImage& image) {
  const MissionMetadata& meta = image.metadata;
  if (!meta.geometry) throw InputError(DescribeMissingGeometry(image));
  const ObservationGeometry& g = *meta.geometry;
  DerivedGeometry d;
  d.range_km = g.spacecraft_from_body_km.norm();
  d.phase_deg = AngleDeg(g.sun_from_body_km, g.spacecraft_from_body_km);
  d.sun_distance_au = g.sun_from_body_km.norm() / kAuKm;
  d.spacecraft_in_body_km = g.body_from_j2000 * g.spacecraft_from_body_km;
  d.sun_direction_in_body = (g.body_from_j2000 * g.sun_from_body_km).normalized();
  LatLonDeg(d.spacecraft_in_body_km, &d.sub_spacecraft_lat_deg, &d.sub_spacecraft_lon_deg);
  LatLonDeg(d.sun_direction_in_body, &d.sub_solar_lat_deg, &d.sub_solar_lon_deg);
  const Eigen::Vector3d boresight = g.camera_from_j2000.transpose() * Eigen::Vector3d::UnitZ();
  RaDecDeg(boresight, &d.boresight_ra_deg, &d.boresight_dec_deg);
  d.boresight_off_centre_deg = AngleDeg(boresight, -g.spacecraft_from_body_km);
  return d;
}

ImportedScene ImportScene(const MissionImage& image, const ImportOptions& options) {
  const MissionMetadata& meta = image.metadata;
  if (!MissingGeometry(image).empty()) throw InputError(DescribeMissingGeometry(image));
  const ObservationGeometry& g = *meta.geometry;
  ImportedScene imported;
  imported.derived = DeriveGeometry(image);
  std::vector<std::string>& notes = imported.notes;
  notes.push_back("inertial frame: J2000 (EME2000) axes, origin at the centre of " +
                  (meta.target.empty() ? std::string("the target") : meta.target) +
                  ", metres (km from the file × 1000)");
  notes.insert(notes.end(), g.provenance.begin(), g.provenance.end());
  notes.push_back("camera model: " + meta.camera->source);
  if (meta.camera->rows_reversed || meta.camera->columns_reversed)
    notes.push_back(std::string("mirror: the stored frame's ") +
                    (meta.camera->rows_reversed ? "lines run along the instrument's -Y" : "") +
                    (meta.camera->rows_reversed && meta.camera->columns_reversed ? " and " : "") +
                    (meta.camera->columns_reversed ? "samples run along -X" : "") +
                    " (TRANSX/TRANSY < 0), so it is the camera view flipped; the scene "
                    "renders the camera view (principal point and tangential distortion "
                    "mirrored), and comparisons flip the real frame the same way");
  RenderJob& job = imported.job;
  SceneDesc& scene = job.scene;
  const CameraIntrinsics& k = *meta.camera;
  scene.camera =
      meta.line_scan
          ? meta.line_scan->line_camera
          : CameraModel(k.width_px, k.height_px, k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.distortion);
  scene.line_scan = meta.line_scan.has_value();
  if (meta.line_scan)
    notes.push_back("line scan: the scene's camera is the detector line (" +
                    std::to_string(k.width_px) +
                    " × 1 px, camera.line_scan); geometry.json has one sample per row, in row "
                    "order: celestim render makes them one frame");
  if (!k.camera_from_instrument.isIdentity())
    notes.push_back(
        "camera axes: the detector's samples run along the instrument's Y (TRANSY), so "
        "celestim's camera frame is the instrument frame turned about the boresight");
  if (k.fx_px != k.fy_px) {
    char text[160];
    std::snprintf(text,
                  sizeof text,
                  "non-square pixels: fx %.6f px, fy %.6f px (pixel_aspect %.6f)",
                  k.fx_px,
                  k.fy_px,
                  k.fx_px / k.fy_px);
    notes.push_back(text);
  }
  scene.sun.distance_au = imported.derived.sun_distance_au;
  scene.image.bit_depth = 16;
  scene.outputs.image_png = true;
  scene.outputs.radiance_tiff = true;
  scene.render.samples_per_pixel = options.samples_per_pixel;
  scene.render.shadows = true;

  const auto sample_of = [&](const ObservationGeometry& at) {
    GeometrySample sample;
    sample.camera.position_m = at.spacecraft_from_body_km * 1000.0;
    sample.camera.orientation =
        Eigen::Quaterniond(
            Eigen::Matrix3d(k.camera_from_instrument * at.camera_from_j2000).transpose())
            .normalized();
    sample.sun.position_m = at.sun_from_body_km * 1000.0;
    return sample;
  };
  GeometrySample sample = sample_of(g);
  if (!options.shape_file.empty()) {
    BodyDesc body;
    body.name = meta.target.empty() ? "target" : Lowercase(meta.target);
    body.shape.kind = ShapeDesc::Kind::kFile;
    body.shape.file = std::filesystem::absolute(options.shape_file).string();
    body.shape.scale_to_m = options.shape_scale_to_m > 0
                                ? options.shape_scale_to_m
                                : ShapeScaleToMetres(options.shape_file, meta, &notes);
    if (options.shape_scale_to_m > 0)
      notes.push_back("shape unit: " + std::to_string(options.shape_scale_to_m) +
                      " m per unit (given)");
    notes.push_back("shape frame: taken to be the body-fixed frame of the body orientation above");
    body.material = options.material;
    body.shape.smooth_normals = options.smooth_normals;
    body.shape.auto_smooth_normals = options.auto_smooth_normals;
    body.detail = options.detail;
    job.bodies.push_back(body);
    Pose body_pose;
    body_pose.orientation = Eigen::Quaterniond(g.body_from_j2000.transpose()).normalized();
    sample.bodies.push_back(body_pose);
  }
  if (!meta.line_scan) {
    job.geometry.samples.push_back(sample);
    return imported;
  }
  // One sample per row, each with the body as the tables give it at that row's time (origin at
  // the target's centre, J2000 axes).
  for (const ObservationGeometry& row : meta.row_geometry) {
    GeometrySample s = sample_of(row);
    if (!options.shape_file.empty()) {
      Pose body_pose;
      body_pose.orientation = Eigen::Quaterniond(row.body_from_j2000.transpose()).normalized();
      s.bodies.push_back(body_pose);
    }
    job.geometry.samples.push_back(s);
  }
  return imported;
}

void WriteImportedScene(const ImportedScene& scene,
                        const MissionImage& image,
                        const std::string& output_dir) {
  namespace fs = std::filesystem;
  const fs::path dir(output_dir);
  WriteTextAtomically((dir / "scene.json").string(), SceneToJson(scene.job.scene).dump(2) + "\n");
  WriteTextAtomically((dir / "geometry.json").string(),
                      GeometryToJson(scene.job.geometry).dump(2) + "\n");
  if (!scene.job.bodies.empty())
    WriteTextAtomically((dir / "body.json").string(),
                        BodyToJson(scene.job.bodies[0]).dump(2) + "\n");
  const DerivedGeometry& d = scene.derived;
  nlohmann::json record = {
      {"source", fs::absolute(image.path).string()},
      {"format", image.metadata.format},
      {"mission", image.metadata.mission},
      {"instrument", image.metadata.instrument},
      {"target", image.metadata.target},
      {"utc", image.metadata.utc.value_or("")},
      {"pixel_unit", PixelUnitName(image.unit)},
      {"derived",
       {{"range_km", d.range_km},
        {"phase_deg", d.phase_deg},
        {"sub_spacecraft_lat_deg", d.sub_spacecraft_lat_deg},
        {"sub_spacecraft_lon_deg", d.sub_spacecraft_lon_deg},
        {"sub_solar_lat_deg", d.sub_solar_lat_deg},
        {"sub_solar_lon_deg", d.sub_solar_lon_deg},
        {"boresight_ra_deg", d.boresight_ra_deg},
        {"boresight_dec_deg", d.boresight_dec_deg},
        {"boresight_off_centre_deg", d.boresight_off_centre_deg},
        {"sun_distance_au", d.sun_distance_au},
        {"spacecraft_in_body_km",
         {d.spacecraft_in_body_km.x(), d.spacecraft_in_body_km.y(), d.spacecraft_in_body_km.z()}}}},
      {"notes", scene.notes}};
  if (image.metadata.exposure_s) record["exposure_s"] = *image.metadata.exposure_s;
  if (image.metadata.reference_ra_deg) {
    record["label"]["RAAtReferencePixel_deg"] = *image.metadata.reference_ra_deg;
    record["label"]["DecAtReferencePixel_deg"] = *image.metadata.reference_dec_deg;
  }
  WriteTextAtomically((dir / "import.json").string(), record.dump(2) + "\n");
}

}  // namespace celestim
