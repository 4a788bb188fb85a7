// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// From a mission image's metadata to celestim's Scene / Geometry / Body records.
//
// Frames and units of the imported scene (also written to import.json):
//   inertial frame  J2000 (EME2000) axes, origin at the target's centre, metres
//   body            at the origin, orientation = BodyRotation (J2000 → body-fixed), transposed
//   camera          at the InstrumentPosition (target → spacecraft), orientation from
//                   InstrumentPointing and the instrument's ConstantRotation; the instrument
//                   frame (+X along samples, +Y along lines, +Z boresight) is celestim's camera
//                   frame
//   Sun             SunPosition (target → Sun), metres; irradiance 1361 W/m² at 1 au scaled by
//                   the heliocentric distance unless a sweep sets it
//   shape           the mesh in its own body-fixed frame; its unit (km or m) is taken from the
//                   label's triaxial radii unless given

#include <optional>
#include <string>
#include <vector>

#include "core/render_job.h"
#include "mission/mission_image.h"

namespace celestim {

// The values a label's geometry implies (SPICE's "derived" quantities), for checks.
struct DerivedGeometry {
  double range_km = 0;   // spacecraft to target centre
  double phase_deg = 0;  // Sun–target centre–spacecraft angle
  double sub_spacecraft_lat_deg = 0, sub_spacecraft_lon_deg = 0;  // planetocentric, east [0, 360)
  double sub_solar_lat_deg = 0, sub_solar_lon_deg = 0;
  double boresight_ra_deg = 0, boresight_dec_deg = 0;  // camera +Z in J2000
  double boresight_off_centre_deg = 0;                 // boresight vs. direction to the centre
  double sun_distance_au = 0;                          // target to Sun
  Eigen::Vector3d spacecraft_in_body_km = Eigen::Vector3d::Zero();
  Eigen::Vector3d sun_direction_in_body = Eigen::Vector3d::Zero();
};

// Throws InputError listing MissingGeometry() when the image has no geometry.
DerivedGeometry DeriveGeometry(const MissionImage& image);

struct ImportOptions {
  std::string shape_file;  // "" : the scene is written without a body file
  // Metres per mesh unit; 0: decided from the label's radii (km or m), error if it cannot be.
  double shape_scale_to_m = 0;
  ReflectanceDesc material{"lambert", {{"albedo", 0.044}}};
  // Shading normals of the shape model: per frame by facet size (auto, as Body files' shape
  // files: flat facets while a facet spans up to ShapeDesc::smooth_above_facet_px pixels), or
  // always interpolated / always flat.
  bool auto_smooth_normals = true;
  bool smooth_normals = false;  // when not auto
  int samples_per_pixel = 9;    // k² = 9: a reduced frame averages many detector pixels
  // Sub-facet detail added to the shape model (BodyDesc::detail); none by default.
  std::optional<SurfaceDetailDesc> detail;
};

struct ImportedScene {
  RenderJob job;  // one sample, one body (when a shape was given)
  DerivedGeometry derived;
  std::vector<std::string> notes;  // frames, units and conversions, in words
};

// Throws InputError naming what is missing (MissingGeometry) or the bad shape/unit.
ImportedScene ImportScene(const MissionImage& image, const ImportOptions& options);

// DIR/scene.json, geometry.json, body.json (with a shape) and import.json (derived values,
// notes, the source file). Files are written atomically.
void WriteImportedScene(const ImportedScene& scene,
                        const MissionImage& image,
                        const std::string& output_dir);

// "the epoch only; missing: ..." for a file without geometry, or "" when complete.
std::string DescribeMissingGeometry(const MissionImage& image);

}  // namespace celestim
