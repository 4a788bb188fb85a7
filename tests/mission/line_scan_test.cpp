// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Line-scan (push-broom) frames: the LRO NAC crop of the shared data imported row by row (line
// times from its spacecraft clock, poses from its spiceinit tables) against an independent
// evaluation of ISIS's LRO NAC camera model, and RenderLineScan's stacking of rows.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/mesh_io.h"
#include "core/procedural_body.h"
#include "mission/fit.h"
#include "mission/isis_cube.h"
#include "mission/kernel_observation.h"
#include "mission/observation.h"
#include "mission/reproduce.h"
#include "render/line_scan.h"
#include "render/psf.h"
#include "spice/kernel_set.h"
#include "test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;
using testing_support::ScratchDir;
using testing_support::SharedData;

const std::string kCrop = SharedData("moon/lro-nac/M143947267L.cal.echo.crop.cub");
const std::string kLroKernels = SharedData("spice/lro_nac_M103595705LE");

// The two records of `table` around `et`, linearly interpolated (quaternions: slerp), as the
// cube's tables are meant to be read between records.
std::vector<double> Interpolated(const IsisTable& table, double et, bool quaternion) {
  const std::size_t t = table.Column("ET");
  std::size_t b = 1;
  while (b + 1 < table.records.size() && table.records[b][t] < et) ++b;
  const std::vector<double>&ra = table.records[b - 1], &rb = table.records[b];
  const double f = (et - ra[t]) / (rb[t] - ra[t]);
  std::vector<double> out = ra;
  if (quaternion) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(ra[0], ra[1], ra[2], ra[3])
                                     .slerp(f, Eigen::Quaterniond(rb[0], rb[1], rb[2], rb[3]));
    out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
  } else {
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = ra[k] + f * (rb[k] - ra[k]);
  }
  return out;
}

TEST(LineScan, LroNacCropRowsAgreeWithIsisCameraModelWithinATenthOfAPixel) {
  if (!fs::exists(kCrop) || !fs::exists(kLroKernels)) GTEST_SKIP() << "shared data absent";
  // Without the clock the line times are not known: named, with what gives them.
  const MissionImage bare = ReadMissionImage(kCrop);
  ASSERT_TRUE(bare.metadata.line_scan);
  const std::vector<std::string> missing = MissingGeometry(bare);
  ASSERT_FALSE(missing.empty());
  EXPECT_NE(missing[0].find("SCLK, clock -85"), std::string::npos) << missing[0];

  GeometrySources sources;
  sources.kernels.kernels = {kLroKernels + "/naif0012.tls",
                             kLroKernels + "/lro_clkcor_2019283_v00.tsc"};
  const MissionImage image = ReadMissionImageWithGeometry(kCrop, sources);
  ASSERT_EQ(image.metadata.row_geometry.size(), 400u);
  ImportOptions options;
  const ImportedScene scene = ImportScene(image, options);
  ASSERT_EQ(scene.job.geometry.samples.size(), 400u);
  const CameraModel& line = scene.job.scene.camera;
  ASSERT_EQ(line.height(), 1);

  // ISIS's LRO NAC model, evaluated here from the label: line l of the full image (first
  // line's centre at 1) is exposed at ET(preroll count) + 1024 lines + (l − 0.5) lines, one line
  // = 0.3632 ms × 1.0045; sample s looks along (0, 0.007 (s − 2548), 699.62) mm in LRO_LROCNACL.
  spice::KernelSet kernels;
  for (const std::string& k : sources.kernels.kernels) kernels.Load(k);
  const spice::SpacecraftClock& clock = kernels.Clock(-85);
  const double preroll_et = clock.EtFromTicks(clock.TicksFromString("1/311000799:63569"));
  const double line_s = 0.3632e-3 * 1.0045;
  const IsisCube cube = ReadIsisCube(kCrop);
  const IsisTable& pointing = cube.tables.at("InstrumentPointing");
  const IsisTable& position = cube.tables.at("InstrumentPosition");
  // spiceinit cached the tables from the crop's first line on: they start at that line's top
  // edge, half a line before its centre.
  const double first_row_et = preroll_et + (1024 + 16000 - 0.5) * line_s;
  const double table_start = pointing.records.front()[pointing.Column("ET")];
  std::printf("first row's centre at ET %.7f, the tables start at ET %.7f (%.4f lines before)\n",
              first_row_et,
              table_start,
              (first_row_et - table_start) / line_s);
  EXPECT_NEAR(first_row_et - 0.5 * line_s, table_start, 0.01 * line_s);
  // The import's rows are at the same times.
  EXPECT_NEAR(image.metadata.row_geometry.front().ephemeris_time_s, first_row_et, 1e-7);
  EXPECT_NEAR(
      image.metadata.row_geometry.back().ephemeris_time_s, first_row_et + 399 * line_s, 1e-7);

  const double moon_radius_km = 1737.4;
  double worst_px = 0;
  for (int row : {0, 133, 266, 399}) {
    for (int col : {0, 200, 399}) {
      const double et = preroll_et + (1024 + (16000 + row) - 0.5) * line_s;
      const std::vector<double> q = Interpolated(pointing, et, true);
      const std::vector<double> p = Interpolated(position, et, false);
      const Eigen::Matrix3d nac_from_j2000 =
          Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
      const Eigen::Vector3d spacecraft(
          p[position.Column("J2000X")], p[position.Column("J2000Y")], p[position.Column("J2000Z")]);
      const Eigen::Vector3d look =
          (nac_from_j2000.transpose() * Eigen::Vector3d(0, 0.007 * (3000 + col - 2548), 699.62))
              .normalized();
      // The ray meets the Moon's sphere.
      const double b = spacecraft.dot(look);
      const double c = spacecraft.squaredNorm() - moon_radius_km * moon_radius_km;
      ASSERT_GT(b * b - c, 0);
      const Eigen::Vector3d ground_km = spacecraft + (-b - std::sqrt(b * b - c)) * look;
      // Where the imported row's camera sees that point.
      const Pose& camera = scene.job.geometry.samples[row].camera;
      const Eigen::Vector3d in_camera =
          camera.orientation.conjugate() * (ground_km * 1000.0 - camera.position_m);
      const std::optional<Eigen::Vector2d> pixel = line.Project(in_camera);
      ASSERT_TRUE(pixel);
      const double error =
          std::hypot(pixel->x() - (col + 0.5), (pixel->y() - 0.5) * line.fy() / line.fx());
      worst_px = std::max(worst_px, error);
    }
  }
  std::printf("worst disagreement with the ISIS model: %.4f px\n", worst_px);
  EXPECT_LT(worst_px, 0.1);
}

// The spiceinit tables of the LRO NAC cube M103595705LE from its own kernel set (plus the binary
// lunar PCK of the Kaguya set, which the LRO set lacks): pointing, position, body rotation and
// Sun at the tables' records; and the tables' first record at the image's first line, as the
// LRO NAC timing rule puts it.
TEST(LineScan, LroNacCubeTablesFromItsKernels) {
  const std::string cube_path = kLroKernels + "/M103595705LE.cub";
  const std::string pck =
      SharedData("spice/kaguya_mi_MNA_2B2_01_04192S136E3573/moon_pa_de421_1900-2050.bpc");
  if (!fs::exists(cube_path) || !fs::exists(pck)) GTEST_SKIP() << "shared data absent";
  spice::KernelSet kernels;
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(kLroKernels)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".xsp" || ext == ".xc" || ext == ".tls" || ext == ".tsc" || ext == ".tf" ||
        ext == ".ti" || ext == ".tpc")
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) kernels.Load(f);
  kernels.Load(pck);
  const IsisCube cube = ReadIsisCube(cube_path);
  const IsisTable& pointing = cube.tables.at("InstrumentPointing");
  const IsisTable& position = cube.tables.at("InstrumentPosition");
  const IsisTable& rotation = cube.tables.at("BodyRotation");
  const IsisTable& sun = cube.tables.at("SunPosition");
  const auto column = [](const IsisTable& t, const char* name, const std::vector<double>& r) {
    return r[t.Column(name)];
  };
  const auto vector = [&](const IsisTable& t, const std::vector<double>& r) {
    return Eigen::Vector3d(column(t, "J2000X", r), column(t, "J2000Y", r), column(t, "J2000Z", r));
  };
  const auto quaternion = [&](const IsisTable& t, const std::vector<double>& r) {
    return Eigen::Quaterniond(column(t, "J2000Q0", r),
                              column(t, "J2000Q1", r),
                              column(t, "J2000Q2", r),
                              column(t, "J2000Q3", r))
        .toRotationMatrix();
  };
  // The kernels were sliced to the ISD's epochs (about 10 s of the 54 s image): records outside
  // are not compared.
  double worst_pointing = 0, worst_position = 0, worst_rotation = 0;
  int compared = 0;
  for (std::size_t i = 0; i < pointing.records.size(); ++i) {
    const std::vector<double>& r = pointing.records[i];
    Eigen::Matrix3d from_kernels;
    try {
      from_kernels = kernels.FrameFromJ2000(-85600, column(pointing, "ET", r));
    } catch (const InputError&) {
      continue;
    }
    ++compared;
    worst_pointing = std::max(
        worst_pointing,
        Eigen::AngleAxisd(Eigen::Matrix3d(from_kernels * quaternion(pointing, r).transpose()))
            .angle());
  }
  EXPECT_GT(compared, 50);
  int positions = 0;
  for (const std::vector<double>& r : position.records) {
    const Eigen::Vector3d table = vector(position, r);
    Eigen::Vector3d from_kernels;
    try {
      from_kernels = kernels.ephemeris()
                         .State(-85, 301, column(position, "ET", r), spice::Aberration::kNone)
                         .position_km;
    } catch (const InputError&) {
      continue;
    }
    ++positions;
    worst_position = std::max(worst_position, (from_kernels - table).norm() / table.norm());
  }
  const std::vector<double> constant = rotation.label.Numbers("ConstantRotation");
  Eigen::Matrix3d me_from_pa;
  for (int k = 0; k < 9; ++k) me_from_pa(k / 3, k % 3) = constant[k];
  for (const std::vector<double>& r : rotation.records) {
    const Eigen::Matrix3d table = me_from_pa * quaternion(rotation, r);
    const Eigen::Matrix3d from_kernels = kernels.FrameFromJ2000(31001, column(rotation, "ET", r));
    worst_rotation =
        std::max(worst_rotation,
                 Eigen::AngleAxisd(Eigen::Matrix3d(from_kernels * table.transpose())).angle());
  }
  // The Sun's one record is at the image's middle, outside the sliced kernels: the Moon's
  // position there is not in them.
  const std::vector<double>& s = sun.records.front();
  double sun_error = 0;
  bool sun_covered = true;
  try {
    const Eigen::Vector3d sun_table = vector(sun, s);
    const Eigen::Vector3d sun_kernels =
        kernels.ephemeris()
            .State(10, 301, column(sun, "ET", s), spice::Aberration::kLtS)
            .position_km;
    sun_error = (sun_kernels - sun_table).norm() / sun_table.norm();
  } catch (const InputError&) {
    sun_covered = false;
  }
  std::printf(
      "M103595705LE.cub tables from kernels: %d pointing records %.2g rad, %d positions %.2g, "
      "body rotation %.2g rad, Sun %s\n",
      compared,
      worst_pointing,
      positions,
      worst_position,
      worst_rotation,
      sun_covered ? std::to_string(sun_error).c_str() : "not covered by the sliced kernels");
  EXPECT_GE(positions, 1);
  EXPECT_LT(worst_pointing, 1e-9);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_rotation, 1e-9);
  if (sun_covered) {
    EXPECT_LT(sun_error, 1e-9);
  }
  // The tables start at the image's first line: the preroll count + 1024 lines of 1.0288 ms ×
  // 1.0045, as ISIS's LRO NAC camera times its lines.
  const spice::SpacecraftClock& clock = kernels.Clock(-85);
  const double line_s = 1.0288e-3 * 1.0045;
  const double first_line_edge =
      clock.EtFromTicks(clock.TicksFromString("1/270649237:07208")) + 1024 * line_s;
  const double table_start = pointing.records.front()[pointing.Column("ET")];
  std::printf("first line's edge at ET %.7f, table start %.7f (%.4f lines)\n",
              first_line_edge,
              table_start,
              (first_line_edge - table_start) / line_s);
  EXPECT_NEAR(first_line_edge, table_start, 0.01 * line_s);
}

// The LRO NAC crop reproduced as a push-broom frame: every template is the stacked rows (the
// crop's 400 × 400, not one detector line), with sub-facet detail built once per frame; the fit
// refuses line-scan frames by name.
TEST(LineScan, LroNacCropReproducesAsAPushBroomFrame) {
  if (!fs::exists(kCrop) || !fs::exists(kLroKernels)) GTEST_SKIP() << "shared data absent";
  ScratchDir dir;
  const std::string shape = dir.File("moon.ply");
  SavePly(MakeGeodesicSphere(48, 1737.4e3), shape);
  ReproduceOptions options;
  options.geometry.kernels.kernels = {kLroKernels + "/naif0012.tls",
                                      kLroKernels + "/lro_clkcor_2019283_v00.tsc"};
  options.import.shape_file = shape;
  options.import.shape_scale_to_m = 1.0;
  SurfaceDetailDesc detail;
  detail.seed = 1;
  detail.relief.rms_height_m = 0.1;
  detail.relief.wavelength_m = 2.0;
  detail.relief.max_wavelength_m = 32.0;
  options.import.detail = detail;
  options.models = {{"lambert", {{"albedo", 1.0}}}};
  options.albedos = {0.05, 0.1};
  options.num_intensities = 3;
  options.bin_factor = 4;
  options.progress = false;
  options.num_threads = 2;
  const ReproduceResult result = Reproduce(kCrop, options, dir.File("out"));
  EXPECT_EQ(result.num_renders, 1u);
  EXPECT_GT(result.best.ssim, 0.1);
  EXPECT_LT(result.best.ssim, 1.0);
  EXPECT_TRUE(std::isfinite(result.realism.psd_slope_synthetic));
  const cv::Mat synthetic = cv::imread(dir.File("out/synthetic.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(synthetic.rows, 400);
  EXPECT_EQ(synthetic.cols, 400);

  const RenderJob& job = result.scene.job;
  ASSERT_TRUE(job.scene.line_scan);
  try {
    FitPhotometry(job, cv::Mat::zeros(400, 400, CV_64F), FitOptions{});
    ADD_FAILURE() << "a line-scan frame was fitted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line-scan"), std::string::npos) << e.what();
  }
}

// A line-scan render is its rows stacked in order: each row equals a one-row render at that
// row's pose, and a camera sweeping across a sphere sees the disc appear and leave.
TEST(LineScan, RowsAreStackedInOrder) {
  Renderer renderer(1);
  renderer.AddBody(std::make_shared<const TriangleMesh>(MakeGeodesicSphere(24)),
                   ReflectanceDesc{"lambert", {{"albedo", 0.3}}},
                   1);
  SceneDesc scene;
  scene.camera = CameraModel(64, 1, 64.0, 64.0, 32.0, 0.5);
  scene.sun.irradiance_W_m2 = 1000;
  scene.outputs.labels = {"depth_range"};
  std::vector<GeometrySample> rows(48);
  for (int r = 0; r < 48; ++r) {
    rows[r].camera.position_m = {0, -2.4 + 0.1 * r, -5};  // sweeping along +Y, looking at +Z
    rows[r].bodies.push_back(Pose{});
    rows[r].sun.direction = Eigen::Vector3d(0, 0, -1);
  }
  const RenderedFrame frame = RenderLineScan(renderer, scene, rows);
  ASSERT_EQ(frame.radiance.rows, 48);
  ASSERT_EQ(frame.labels.at("depth_range").rows, 48);
  for (int r : {0, 20, 24, 47}) {
    const RenderedFrame one = renderer.Render(scene, rows[r]);
    EXPECT_EQ(cv::norm(one.radiance, frame.radiance.row(r), cv::NORM_INF), 0.0) << r;
    EXPECT_EQ(
        cv::norm(one.labels.at("depth_range"), frame.labels.at("depth_range").row(r), cv::NORM_INF),
        0.0);
  }
  // The unit sphere is under the line while |y| < 1: rows 15..32 (y = −0.9 … 0.8).
  EXPECT_EQ(cv::countNonZero(frame.radiance.row(10)), 0);
  EXPECT_GT(cv::countNonZero(frame.radiance.row(24)), 10);
  EXPECT_EQ(cv::countNonZero(frame.radiance.row(40)), 0);
  // An optical PSF spreads the stacked frame (along track too), not each one-row render: the
  // frame is the sharp frame spread, and it keeps its energy.
  scene.outputs.labels.clear();
  scene.optics = GaussianOptics(1.5);
  const RenderedFrame spread = RenderLineScan(renderer, scene, rows);
  const cv::Mat expected =
      PsfOperator(scene.optics, CameraModel(64, 48, 64.0, 64.0, 32.0, 24.0)).Apply(frame.radiance);
  EXPECT_LT(cv::norm(spread.radiance, expected, cv::NORM_INF),
            1e-6 * cv::norm(expected, cv::NORM_INF));
  EXPECT_NEAR(
      cv::sum(spread.radiance)[0], cv::sum(frame.radiance)[0], 1e-5 * cv::sum(frame.radiance)[0]);
  EXPECT_GT(cv::countNonZero(spread.radiance.row(13)), 0);  // spread along track, into row 13
  EXPECT_EQ(cv::countNonZero(frame.radiance.row(13)), 0);
  scene.optics.psf.push_back(FieldPsf(1.0, scene.optics.psf[0].psf));
  EXPECT_THROW(RenderLineScan(renderer, scene, rows), InputError);
  scene.optics.psf.clear();
  scene.camera = CameraModel(64, 2, 64.0, 64.0, 32.0, 1.0);
  EXPECT_THROW(RenderLineScan(renderer, scene, rows), InputError);
}

}  // namespace
}  // namespace celestim
