// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Geometry from metadata (mission/observation.h) against analytic cases and against the values
// the TAGCAMS labels imply (SOURCES.md of the shared data, and the label's own boresight
// RA/Dec), and the reproduction of a real frame (mission/reproduce.h).
#include "mission/observation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <regex>

#include "core/frames.h"
#include "mission/reproduce.h"
#include "test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;
using testing_support::ErrorOf;
using testing_support::ScratchDir;
using testing_support::SharedData;

// A frame 100×80 px looking from 10 km above the north pole of a body at rest, Sun along +X.
MissionImage PolarFrame() {
  MissionImage image;
  image.path = "polar.cub";
  image.pixels = cv::Mat(80, 100, CV_32F, cv::Scalar(0));
  image.full_scale = 4095;
  MissionMetadata& meta = image.metadata;
  meta.target = "Test";
  meta.body_radii_km = Eigen::Vector3d(1, 1, 1);
  CameraIntrinsics camera;
  camera.width_px = 100, camera.height_px = 80;
  camera.fx_px = camera.fy_px = 200;
  camera.cx_px = 47.5, camera.cy_px = 41.0;
  camera.source = "test";
  meta.camera = camera;
  ObservationGeometry g;
  g.spacecraft_from_body_km = Eigen::Vector3d(0, 0, 10);
  g.sun_from_body_km = Eigen::Vector3d(1.495978707e8, 0, 0);
  g.body_from_j2000 = Eigen::Matrix3d::Identity();
  const Eigen::Quaterniond j2000_from_camera =
      LookAt(g.spacecraft_from_body_km, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY());
  g.camera_from_j2000 = j2000_from_camera.toRotationMatrix().transpose();
  meta.geometry = g;
  return image;
}

TEST(DeriveGeometry, AnalyticPolarView) {
  const DerivedGeometry d = DeriveGeometry(PolarFrame());
  EXPECT_DOUBLE_EQ(d.range_km, 10.0);
  EXPECT_NEAR(d.phase_deg, 90.0, 1e-12);
  EXPECT_NEAR(d.sub_spacecraft_lat_deg, 90.0, 1e-12);
  EXPECT_NEAR(d.sub_solar_lat_deg, 0.0, 1e-12);
  EXPECT_NEAR(d.sub_solar_lon_deg, 0.0, 1e-12);
  EXPECT_NEAR(d.boresight_dec_deg, -90.0, 1e-9);  // looking down −Z
  EXPECT_NEAR(d.boresight_off_centre_deg, 0.0, 1e-9);
  EXPECT_NEAR(d.sun_distance_au, 1.0, 1e-9);
}

TEST(ImportScene, TheBodyCentreProjectsOntoTheBoresightPixel) {
  MissionImage image = PolarFrame();
  const ImportedScene scene = ImportScene(image, {});
  ASSERT_EQ(scene.job.geometry.samples.size(), 1u);
  const GeometrySample& sample = scene.job.geometry.samples[0];
  EXPECT_NEAR((sample.camera.position_m - Eigen::Vector3d(0, 0, 10000)).norm(), 0.0, 1e-9);
  Pose body;  // at the origin, at rest
  const Eigen::Vector3d centre_in_camera = CameraFromBody(sample.camera, body).translation;
  const auto pixel = scene.job.scene.camera.Project(centre_in_camera);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR((*pixel - Eigen::Vector2d(47.5, 41.0)).norm(), 0.0, 1e-9);
  // A point 1 km along the image's +X (right) of the centre, seen from 10 km: 20 px right.
  const Eigen::Vector3d right_in_j2000 =
      image.metadata.geometry->camera_from_j2000.transpose() * Eigen::Vector3d::UnitX();
  const auto right = scene.job.scene.camera.Project(
      CameraFromBody(sample.camera, Pose{right_in_j2000 * 1000.0, {}}).translation);
  EXPECT_NEAR((*right - Eigen::Vector2d(67.5, 41.0)).norm(), 0.0, 1e-9);
}

TEST(ImportScene, MirroredFramesAreFlippedToTheCameraView) {
  MissionImage image = PolarFrame();
  image.metadata.camera->rows_reversed = true;
  image.pixels.at<float>(0, 3) = 7;
  const cv::Mat view = CameraViewImage(image, image.pixels);
  EXPECT_EQ(view.at<float>(79, 3), 7.0f);
  image.metadata.camera->rows_reversed = false;
  image.metadata.camera->columns_reversed = true;
  EXPECT_EQ(CameraViewImage(image, image.pixels).at<float>(0, 96), 7.0f);
}

TEST(ImportScene, SaysWhatIsMissingWithoutGeometry) {
  MissionImage image = PolarFrame();
  image.metadata.geometry.reset();
  image.metadata.utc = "2020-01-01T00:00:00";
  image.metadata.utc_source = "label";
  const std::string message = ErrorOf([&] { ImportScene(image, {}); });
  EXPECT_NE(message.find("polar.cub: cannot reproduce this image: the file gives the epoch only"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("camera attitude at 2020-01-01T00:00:00"), std::string::npos);
}

// ---- the real TAGCAMS frames ------------------------------------------------------------------

struct TagcamsTruth {
  const char* file;
  double range_km, phase_deg, lat_deg, lon_deg;  // SOURCES.md
  Eigen::Vector3d spacecraft_in_body_km;         // SOURCES.md, 5 decimals
  Eigen::Vector3d sun_in_body;                   // SOURCES.md, 4 decimals
  double boresight_off_centre_deg;
};

const TagcamsTruth kTagcams[] = {
    {"20200303T213031S138_ncm_L0-reduced.cub",
     0.4707,
     56.7,
     54.9,
     44.6,
     {0.19278, 0.18990, 0.38519},
     {0.7381, 0.6740, -0.0313},
     6.8},
    {"20201020T214241S004_nft_L0-reduced.cub",
     0.2608,
     62.4,
     53.5,
     45.6,
     {0.10862, 0.11083, 0.20966},
     {0.9968, 0.0770, 0.0193},
     23.4},
};

TEST(TagcamsGeometry, ReproducesTheLabelsDerivedValues) {
  for (const TagcamsTruth& truth : kTagcams) {
    const std::string path = SharedData(std::string("bennu/tagcams/") + truth.file);
    if (!fs::exists(path)) GTEST_SKIP() << path << " not found (shared data absent)";
    SCOPED_TRACE(truth.file);
    const MissionImage image = ReadMissionImage(path);
    const DerivedGeometry d = DeriveGeometry(image);
    // Acceptance: 0.1 % in range, 0.05° in angles (SOURCES.md rounds to 4 digits / 0.1°, so
    // the angle tolerance is also at least half its last digit).
    EXPECT_NEAR(d.range_km, truth.range_km, 1e-3 * truth.range_km);
    EXPECT_NEAR(d.phase_deg, truth.phase_deg, 0.05);
    EXPECT_NEAR(d.sub_spacecraft_lat_deg, truth.lat_deg, 0.05);
    EXPECT_NEAR(d.sub_spacecraft_lon_deg, truth.lon_deg, 0.05);
    EXPECT_NEAR((d.spacecraft_in_body_km - truth.spacecraft_in_body_km).norm(), 0.0, 1e-5);
    EXPECT_NEAR((d.sun_direction_in_body - truth.sun_in_body).norm(), 0.0, 2e-4);
    EXPECT_NEAR(d.boresight_off_centre_deg, truth.boresight_off_centre_deg, 0.05);
    // The label's own RA/Dec (Archive group) is the boresight's.
    ASSERT_TRUE(image.metadata.reference_ra_deg.has_value());
    EXPECT_NEAR(d.boresight_ra_deg, *image.metadata.reference_ra_deg, 0.05);
    EXPECT_NEAR(d.boresight_dec_deg, *image.metadata.reference_dec_deg, 0.05);
  }
}

// A card `NAME = value` of the FITS header the cube keeps verbatim (ISIS OriginalLabel blob).
double OriginalCard(const std::string& bytes, const std::string& name) {
  std::smatch m;
  const std::regex card("\\b" + name + "\\s*=\\s*([-+0-9.eE]+)");
  if (!std::regex_search(bytes, m, card)) throw std::runtime_error("no card " + name);
  return std::stod(m[1].str());
}

// The direction of a pixel under the label's own world coordinate system (SPOC's FITS WCS,
// gnomonic RA---TAN/DEC--TAN, CRVAL at CRPIX, CD in degrees per full-resolution pixel).
Eigen::Vector3d WcsDirection(const std::string& bytes, double d_sample_px, double d_line_px) {
  constexpr double kRad = std::numbers::pi / 180.0;
  const double ra = OriginalCard(bytes, "CRVAL1") * kRad;
  const double dec = OriginalCard(bytes, "CRVAL2") * kRad;
  const double xi =
      (OriginalCard(bytes, "CD1_1") * d_sample_px + OriginalCard(bytes, "CD1_2") * d_line_px) *
      kRad;
  const double eta =
      (OriginalCard(bytes, "CD2_1") * d_sample_px + OriginalCard(bytes, "CD2_2") * d_line_px) *
      kRad;
  const Eigen::Vector3d centre(
      std::cos(dec) * std::cos(ra), std::cos(dec) * std::sin(ra), std::sin(dec));
  const Eigen::Vector3d east(-std::sin(ra), std::cos(ra), 0);
  const Eigen::Vector3d north = centre.cross(east);
  return (centre + xi * east + eta * north).normalized();
}

// The label carries SPOC's own sky coordinates of the frame (computed by a different pipeline
// from the same attitude). The imported camera must put them where the label does: same
// boresight, same roll, same parity (the TRANSY mirror), same scale. For the NFT frame this
// rules out the camera import (frame, rotation, mirror, focal length) as the cause of its
// offset against the shape model.
TEST(TagcamsGeometry, ImportedCameraAgreesWithTheLabelsSkyCoordinates) {
  for (const TagcamsTruth& truth : kTagcams) {
    const std::string path = SharedData(std::string("bennu/tagcams/") + truth.file);
    if (!fs::exists(path)) GTEST_SKIP() << path << " not found (shared data absent)";
    SCOPED_TRACE(truth.file);
    const std::string bytes = testing_support::ReadBytes(path);
    const MissionImage image = ReadMissionImage(path);
    const Eigen::Matrix3d& camera_from_j2000 = image.metadata.geometry->camera_from_j2000;
    const CameraIntrinsics& k = *image.metadata.camera;
    // Full-resolution focal length: the reduced one times the AlphaCube reduction.
    const double f_full_px = std::sqrt(k.fx_px * k.reduction_x * k.fy_px * k.reduction_y);
    // Stored-frame pixel offsets from the boresight: +X along samples, lines along −Y
    // (TRANSY < 0).
    auto pinhole = [&](const Eigen::Vector3d& j2000, double* sample_px, double* line_px) {
      const Eigen::Vector3d c = camera_from_j2000 * j2000;
      *sample_px = f_full_px * c.x() / c.z();
      *line_px = (k.rows_reversed ? -1.0 : 1.0) * f_full_px * c.y() / c.z();
    };
    double ref_sample_px = 0, ref_line_px = 0;
    pinhole(WcsDirection(bytes, 0, 0), &ref_sample_px, &ref_line_px);
    // CRVAL is the instrument boresight (+Z).
    EXPECT_NEAR(std::hypot(ref_sample_px, ref_line_px), 0.0, 1e-3);
    // 300 full-resolution pixels along each axis and both ways: the label's WCS is linear, and
    // the step lands within 0.6 px of 300 px (0.1° of roll, 0.2 % of scale); a wrong mirror,
    // roll or focal length would miss by tens to hundreds of pixels.
    const double step_px = 300;
    const double steps[4][2] = {{step_px, 0}, {-step_px, 0}, {0, step_px}, {0, -step_px}};
    for (const auto& step : steps) {
      double sample_px = 0, line_px = 0;
      pinhole(WcsDirection(bytes, step[0], step[1]), &sample_px, &line_px);
      EXPECT_NEAR(sample_px - ref_sample_px, step[0], 0.6) << "step " << step[0] << ", " << step[1];
      EXPECT_NEAR(line_px - ref_line_px, step[1], 0.6) << "step " << step[0] << ", " << step[1];
    }
  }
}

TEST(TagcamsGeometry, ImportWritesTheSceneFilesAndTellsTheShapeUnit) {
  const std::string path = SharedData("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  const std::string shape = SharedData("bennu/bennu-osiris2019.ply");
  if (!fs::exists(path) || !fs::exists(shape)) GTEST_SKIP() << "shared data absent";
  const MissionImage image = ReadMissionImage(path);
  ImportOptions options;
  options.shape_file = shape;
  const ImportedScene scene = ImportScene(image, options);
  ASSERT_EQ(scene.job.bodies.size(), 1u);
  EXPECT_EQ(scene.job.bodies[0].shape.scale_to_m, 1000.0);  // km, from BODY2101955_RADII
  ScratchDir dir;
  WriteImportedScene(scene, image, dir.File("out"));
  for (const char* file : {"scene.json", "geometry.json", "body.json", "import.json"})
    EXPECT_TRUE(fs::exists(dir.File(std::string("out/") + file))) << file;
  // The Sun distance from SunPosition: Bennu was 0.909 au from the Sun on 2020-03-03.
  EXPECT_NEAR(scene.job.scene.sun.distance_au.value_or(0), 0.909, 0.001);
}

ReproduceOptions SmallSweep(const std::string& shape) {
  ReproduceOptions options;
  options.import.shape_file = shape;
  options.import.samples_per_pixel = 1;
  options.models = {{"lambert", {{"albedo", 0.05}}}};
  options.albedos = {0.05};
  options.num_intensities = 1;
  options.bin_factor = 4;
  options.validation.top_m = 1;
  options.validation.top_l = 1;
  options.validation.gaussian_means = {0.01};
  options.validation.gaussian_variances = {1e-5};
  options.validation.blur_sigmas_px = {0.8};
  options.validation.brightness_gains = {1.0};
  options.progress = false;
  return options;
}

TEST(TagcamsReproduce, RenderedBennuLandsOnTheRealSurface) {
  const std::string path = SharedData("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  const std::string shape = SharedData("bennu/bennu-osiris2019.ply");
  if (!fs::exists(path) || !fs::exists(shape)) GTEST_SKIP() << "shared data absent";
  const ReproduceResult result = Reproduce(path, SmallSweep(shape), "");
  EXPECT_FALSE(result.best.offset_at_search_limit);
  // The NCC match sits within a couple of frame pixels of where the labels put Bennu (a
  // mirrored or misplaced render matches nowhere: its peak stays below 0.2).
  EXPECT_GT(result.best.ncc_peak, 0.5);
  EXPECT_LT(std::hypot(result.best.offset_x_px, result.best.offset_y_px), 3.0);
}

// The NFT frame's "constant (−24, −11) px offset" was the search range, not a measurement: with
// the default margin (±24 px at bin 4) the best match sits on the search limit, and the
// reproduction now says so; with a wider search (±64 px) the maximum is found inside the range
// and elsewhere, while the NavCam frame's match stays where it was.
TEST(TagcamsReproduce, NftMatchOnTheSearchLimitIsFlaggedNotReported) {
  const std::string nft = SharedData("bennu/tagcams/20201020T214241S004_nft_L0-reduced.cub");
  const std::string ncm = SharedData("bennu/tagcams/20200303T213031S138_ncm_L0-reduced.cub");
  const std::string shape = SharedData("bennu/bennu-osiris2019.ply");
  if (!fs::exists(nft) || !fs::exists(ncm) || !fs::exists(shape))
    GTEST_SKIP() << "shared data absent";
  ReproduceOptions options = SmallSweep(shape);
  // As the frame was first analysed: interpolated normals (the default now shades its 24-px
  // facets flat, and that render's best match at bin 4 lies 20 px away, inside the range).
  options.import.auto_smooth_normals = false;
  options.import.smooth_normals = true;
  const PaperRow narrow = Reproduce(nft, options, "").best;
  EXPECT_DOUBLE_EQ(narrow.search_limit_x_px, 24.0);
  EXPECT_DOUBLE_EQ(std::abs(narrow.offset_x_px), narrow.search_limit_x_px);
  EXPECT_TRUE(narrow.offset_at_search_limit);
  EXPECT_NE(narrow.Markdown().find("at the search limit: not aligned"), std::string::npos);
  options.margin_fraction = 0.25;
  const PaperRow wide = Reproduce(nft, options, "").best;
  EXPECT_DOUBLE_EQ(wide.search_limit_x_px, 64.0);
  EXPECT_FALSE(wide.offset_at_search_limit);
  // The match moved by more than 4 px once the limit was lifted: the narrow one was no peak.
  EXPECT_GT(
      std::hypot(wide.offset_x_px - narrow.offset_x_px, wide.offset_y_px - narrow.offset_y_px),
      4.0);
  const PaperRow navcam = Reproduce(ncm, options, "").best;
  EXPECT_FALSE(navcam.offset_at_search_limit);
  EXPECT_LT(std::hypot(navcam.offset_x_px, navcam.offset_y_px), 3.0);
}

}  // namespace
}  // namespace celestim
