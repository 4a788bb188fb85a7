// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Plain records of a render job, as read from the Scene, Geometry and Body JSON files
// (docs/config.md) or from CORTO's files (core/corto_import.h). They hold no heavy data: meshes
// are loaded by LoadBodyMeshes once everything has been validated.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/camera_model.h"
#include "core/frames.h"
#include "core/model_config.h"
#include "core/optics.h"
#include "core/procedural_body.h"
#include "core/spectral.h"
#include "core/surface_detail_desc.h"

namespace celestim {

// ---- Body -----------------------------------------------------------------------------------

struct ShapeDesc {
  enum class Kind { kFile, kProcedural, kSphere, kGenerated };
  Kind kind = Kind::kProcedural;
  std::string file;         // kFile: resolved path of an OBJ or PLY file
  double scale_to_m = 1.0;  // kFile: metres per mesh unit (1000 for a mesh in km)
  // kFile, glTF: the file's base-colour texture becomes the body's albedo map (UV mapping) unless
  // the Body sets albedo_map or this is false ("base_color": false in the shape).
  bool gltf_base_color = true;
  ProceduralAsteroidOptions procedural;  // kProcedural
  double sphere_radius_m = 1.0;          // kSphere: geodesic sphere, vertices on the sphere
  int sphere_frequency = 100;            // kSphere: 20·frequency² faces
  // kGenerated: the Model JSON of the surface, craters and boulders (docs/model.md); shared and
  // immutable, so that copies of a body description stay cheap.
  std::shared_ptr<const ModelConfig> model;
  // Shade with vertex normals interpolated across faces (area-weighted face normals at each
  // vertex) instead of flat facet normals; cast shadows still follow the facets.
  bool smooth_normals = false;
  // Decide per frame instead (Body files' default for shape files, kFile): interpolated normals
  // when the body's mean facet, at its nearest vertex in view, spans more than
  // smooth_above_facet_px pixels, flat facets otherwise (smooth_normals is then ignored). Flat
  // facets carry the model's measured slopes and a few pixels wide they do not read as
  // triangles; much wider, they show as a mosaic (docs/mission.md, "Optics and realism").
  bool auto_smooth_normals = false;
  double smooth_above_facet_px = 8.0;
};

// A reflectance model by name with its numeric parameters, checked against the models celestim
// knows (core/reflectance_catalog.h: KnownReflectanceModels).
struct ReflectanceDesc {
  std::string model = "lambert";
  std::map<std::string, double> parameters = {{"albedo", 0.1}};
  double Parameter(const std::string& name) const { return parameters.at(name); }
};

// A map that scales the radiance factor I/F of a body's reflectance model point by point:
// I/F = I/F_model · scale · texel, texel = DN / (2^bits − 1) for 8/16-bit images, or the value of
// a float image. Colour images are read as their luminance.
struct TextureDesc {
  enum class Mapping {
    kEquirectangular,  // longitude/latitude of the body-fixed frame: column 0 at the west edge
                       // of the longitude range, row 0 at +90° latitude
    kUv,               // the mesh's texture coordinates (OBJ vt; v = 0 at the bottom row)
  };
  std::string file;
  Mapping mapping = Mapping::kEquirectangular;
  double scale = 1.0;
  // Equirectangular only: longitudes (east-positive, atan2(y, x)) span [0°, 360°) when true,
  // [−180°, 180°) when false.
  bool longitude_from_zero = true;
};

// An integer class map in body-fixed longitude/latitude (e.g. craters or boulders), read with
// nearest-neighbour lookup into the class_texture label: value = DN of an 8/16-bit image.
struct LabelTextureDesc {
  std::string file;
  bool longitude_from_zero = true;  // as TextureDesc
};

struct BodyDesc {
  std::string name = "body";
  ShapeDesc shape;
  ReflectanceDesc material;
  std::optional<TextureDesc> albedo_map;      // loaded only when given
  std::optional<LabelTextureDesc> label_map;  // for the class_texture label, loaded only then
  // class_group label: OBJ group name → class value; groups not listed get (group index + 1).
  std::map<std::string, int> group_classes;
  // Relief, craters and boulders below the shape's resolution, built per frame for the view.
  std::optional<SurfaceDetailDesc> detail;
  int pass_index = 1;             // instance id in labels; 0 is the background
  bool pass_index_given = false;  // set in the Body JSON (else a CORTO scene may set it)
  std::string source_file;        // the Body JSON it came from ("" when built in code)
};

// ---- Scene ----------------------------------------------------------------------------------

struct SunDesc {
  // Solar irradiance at the bodies, normal to the Sun direction. nullopt: 1361 W/m² × (1 au/d)²,
  // with d the body's heliocentric distance (from a geometry Sun position, else distance_au).
  std::optional<double> irradiance_W_m2;
  std::optional<double> distance_au;  // heliocentric distance when the geometry gives a direction
  // Soft shadows: shadow rays sample the solar disk of its true angular size at the body's
  // heliocentric distance (1 au when unknown). false: a point Sun, hard shadows.
  bool extended_disk = false;
};

struct ImageDesc {
  int bit_depth = 16;  // 8 or 16 (PNG)
  // Radiance mapped to the largest digital number; nullopt: irradiance/π (a white Lambertian
  // surface lit at normal incidence is exactly full scale). Ignored with a sensor: then the
  // sensor's full well is full scale.
  std::optional<double> radiance_full_scale_W_m2_sr;
};

// Radiometric camera: turns radiance at the aperture into photo-electrons per pixel.
struct SensorDesc {
  double aperture_diameter_m = 0.01;
  double exposure_s = 0.01;
  double transmission = 1.0;        // optics, in (0, 1]
  double quantum_efficiency = 1.0;  // in (0, 1]
  double wavelength_nm = 550.0;     // effective wavelength of the band (photon energy h c / λ)
  double full_well_e = 20000.0;     // electrons mapped to the largest digital number
  // In-band radiometry (core/spectral.h): none keeps the grey model, all of 1361 W/m² at
  // wavelength_nm. With a band, wavelength_nm is the detected photons' mean wavelength (for the
  // Airy PSF) and quantum_efficiency the QE of a band without a QE table.
  std::optional<BandDesc> band;
  std::shared_ptr<const BandRadiometry> band_radiometry;  // computed from `band` when read
  // Electrons per joule of (in-band) energy at the aperture, optics transmission excluded.
  double ElectronsPerJoule() const {
    if (band_radiometry) return band_radiometry->electrons_per_joule;
    return quantum_efficiency * wavelength_nm * 1e-9 / (6.62607015e-34 * 299792458.0);
  }
};

// A star background (docs/stars.md) from Stellarium's Hipparcos and Tycho-2 star files.
struct StarsDesc {
  std::string catalog_directory = "/usr/share/stellarium/stars/default";  // stellarium-data
  double magnitude_limit = 7.0;       // V; stars fainter are not read
  double epoch_julian_year = 2000.0;  // TT, of every sample: proper motion from J2000.0
  // The Geometry's inertial frame in ICRS axes: identity ("icrs"), or the J2000 ecliptic
  // ("ecliptic_j2000", obliquity 84381.448″).
  Eigen::Matrix3d icrs_from_inertial = Eigen::Matrix3d::Identity();
  std::string inertial_frame = "icrs";
  // Barycentric position and velocity of the Geometry's origin (ICRS axes); the camera's pose
  // and velocity add to them. Parallax needs the position, stellar aberration the velocity.
  Eigen::Vector3d origin_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d origin_velocity_m_s = Eigen::Vector3d::Zero();
  bool aberration = true;
  // A star is a Gaussian of this σ integrated over pixels when the scene has no optical PSF;
  // with one (or σ = 0) it is split bilinearly and spread by the PSF.
  double psf_sigma_px = 0.6;
};

// Exposure timing (docs/config.md, "Exposure timing"): what the detector integrates over time.
// Every row integrates for duration_s; the Geometry's poses hold at the middle of the frame's
// exposure (for a rolling shutter, of its middle row's), and its rates (core/frames.h) move the
// camera and the bodies over it.
struct ExposureDesc {
  double duration_s = 0;
  bool rolling_shutter = false;
  double row_time_s = 0;        // rolling: row r + 1 starts row_time_s after row r
  double frame_transfer_s = 0;  // frame-transfer readout: the charge crosses the whole image area
                                // in this time, lit all the while (smear); 0: none
  // Time samples per row window: as many as keep the image's motion between two of them at most
  // max_step_px (bounded by max_time_samples; always odd, so one of them is the window's middle).
  double max_step_px = 0.25;
  int max_time_samples = 129;
};

// The L2 label maps a run can ask for (docs/config.md, "Labels"), and "l1" for the per-image JSON.
const std::vector<std::string>& KnownLabels();

struct OutputsDesc {
  std::set<std::string> labels;  // names from KnownLabels(); empty: no labels
  bool image_png = true;         // img/NNNNNN.png, bit_depth bits
  bool radiance_tiff = false;    // radiance/NNNNNN.tiff, float32 W m⁻² sr⁻¹
  bool electrons_tiff = false;   // electrons/NNNNNN.tiff, float32 e⁻ (needs a sensor)
};

// Adaptive sampling to an error target (docs/config.md, "Adaptive sampling"): a pass of one
// pixel-centre sample, then, where a pixel's 3×3 neighbourhood disagrees (another body or the
// background, lit against shadowed, or a second difference above the target), stratified levels
// of 16, 64, 256, ... samples until the error estimate from four interleaved sub-grids is within
// the target at the confidence, or max_samples_per_pixel is reached.
struct ErrorTargetDesc {
  double relative = 0.05;           // error / max(radiance, floor · full scale)
  double confidence = 0.95;         // two-sided normal quantile of the estimate
  double floor = 0.02;              // of the image's full-scale radiance: dark pixels' error scale
  int max_samples_per_pixel = 256;  // 16 · 4^k
  double z = 1.959963984540054;     // the confidence's normal quantile (set when read)
};

struct RenderSettings {
  bool shadows = true;           // trace shadow rays towards the Sun
  int samples_per_pixel = 1;     // k² stratified samples per pixel; 1 = the pixel centre
  bool gaussian_filter = false;  // false: box filter over the pixel; true: Gaussian
  double filter_sigma_px = 0.5;  // Gaussian filter standard deviation (support ±3σ)
  int bounces = 0;               // diffuse inter-reflections between surface facets (0: direct)
  std::uint64_t seed = 0;        // sampling seed; the image depends on nothing else
  // A body whose projected diameter is below this is not ray traced: its disk-integrated flux
  // is deposited as a point source at its sub-pixel position.
  double min_resolved_diameter_px = 2.0;
  // Instead of samples_per_pixel: samples where the image needs them (none: uniform sampling).
  std::optional<ErrorTargetDesc> error_target;
};

struct SceneDesc {
  CameraModel camera = CameraModel::FromFieldOfView(1024, 1024, 0.1745329251994330);
  // A line-scan (push-broom) camera: `camera` is the detector line (width × 1 px) and a
  // Geometry's samples are the rows of one frame, in order, each at its own pose.
  bool line_scan = false;
  SunDesc sun;
  ImageDesc image;
  std::optional<SensorDesc> sensor;
  OpticsDesc optics;                     // the PSF spreading focal-plane radiance; none by default
  std::optional<ExposureDesc> exposure;  // none: an instant, without smear
  std::optional<StarsDesc> stars;        // none: a black sky
  OutputsDesc outputs;
  RenderSettings render;
  std::string source_file;

  // Solar irradiance at 1 au that the render uses: in the sensor's band when it has one, else
  // 1361 W/m² (the total).
  double SolarConstant_W_m2() const {
    return sensor && sensor->band_radiometry ? sensor->band_radiometry->solar_irradiance_W_m2
                                             : 1361.0;
  }
  // Irradiance used for the default full scale: the given one, else SolarConstant_W_m2() at
  // distance_au (1 au when absent).
  double NominalIrradiance() const {
    if (sun.irradiance_W_m2) return *sun.irradiance_W_m2;
    const double d_au = sun.distance_au.value_or(1.0);
    return SolarConstant_W_m2() / (d_au * d_au);
  }
  double RadianceFullScale() const {
    return image.radiance_full_scale_W_m2_sr.value_or(NominalIrradiance() / 3.14159265358979323846);
  }
};

// ---- Geometry -------------------------------------------------------------------------------

// Where the Sun is: a direction towards the Sun in the inertial frame (the same for every body),
// or a position (the direction is then taken from each body's centre).
struct SunGeometry {
  std::optional<Eigen::Vector3d> direction;  // unit vector towards the Sun
  std::optional<Eigen::Vector3d> position_m;
  Eigen::Vector3d DirectionFrom(const Eigen::Vector3d& point_m) const {
    return direction ? *direction : (*position_m - point_m).normalized();
  }
};

// One pose set: one image.
struct GeometrySample {
  Pose camera;
  std::vector<Pose> bodies;  // one per body, in the order the bodies are given
  SunGeometry sun;
};

struct GeometryDesc {
  std::vector<GeometrySample> samples;
  std::string source_file;
};

}  // namespace celestim
