// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Geometry from label keywords (mission/keyword_geometry.h) on small files written here in each
// convention — a FITS header with a quaternion and positions read through a user's map, PDS3
// geometry vectors, PDS4 geometry classes — and from SPICE kernels (mission/kernel_observation.h)
// for the Dawn FC PDS3 label against its ISD.
#include <fitsio.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "mission/kernel_observation.h"
#include "mission/keyword_geometry.h"
#include "mission/mission_image.h"
#include "mission/observation.h"
#include "mission/reproduce.h"
#include "spice/kernel_set.h"
#include "test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;
using testing_support::ErrorOf;
using testing_support::ReadBytes;
using testing_support::ScratchDir;
using testing_support::SharedData;
using testing_support::WriteBytes;

// A known geometry: Sun, target and spacecraft positions (J2000, km), and camera and body
// attitudes as unit quaternions (scalar first) whose q2m is the J2000 → camera / body matrix.
const Eigen::Vector3d kSpacecraftFromTarget(120.0, -35.0, 410.0);
const Eigen::Vector3d kSunFromTarget(-1.2e8, 7.5e7, 3.1e7);
const Eigen::Quaterniond kCamera =
    Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -1, 0.4).normalized()));
const Eigen::Quaterniond kBody =
    Eigen::Quaterniond(Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.1, 0.2, 1).normalized()));

void ExpectKnownGeometry(const ObservationGeometry& g, double tolerance) {
  EXPECT_LT((g.spacecraft_from_body_km - kSpacecraftFromTarget).norm(),
            tolerance * kSpacecraftFromTarget.norm());
  EXPECT_LT((g.sun_from_body_km - kSunFromTarget).norm(), tolerance * kSunFromTarget.norm());
  EXPECT_LT((g.camera_from_j2000 - kCamera.toRotationMatrix()).norm(), tolerance);
  EXPECT_LT((g.body_from_j2000 - kBody.toRotationMatrix()).norm(), tolerance);
}

// ---- FITS: a user's keyword map -----------------------------------------------------------

// A mission's FITS convention, as a user would describe it: the spacecraft → target and
// spacecraft → Sun vectors in metres in ECLIPJ2000, and the attitudes scalar last, the camera's
// as camera → J2000.
constexpr const char* kFitsMap = R"({
  "name": "test-fits", "format": "FITS", "match": {"INSTRUME": ["TESTCAM"]},
  "epoch": {"utc": ["DATE-OBS"], "exposure": {"keyword": "EXPTIME", "unit": "s"},
            "reference": "centre"},
  "vectors": {
    "target_from_spacecraft": {"keywords": ["TGT_X", "TGT_Y", "TGT_Z"], "unit": "m",
                               "frame": "ECLIPJ2000"},
    "sun_from_spacecraft": {"keywords": ["SUN_X", "SUN_Y", "SUN_Z"], "unit": "m",
                            "frame": "ECLIPJ2000"}},
  "camera_attitude": {"keywords": ["CQ_X", "CQ_Y", "CQ_Z", "CQ_W"], "order": "scalar_last",
                      "rotation": "camera_to_reference", "frame": "J2000"},
  "body_attitude": {"keywords": ["BQ_W", "BQ_X", "BQ_Y", "BQ_Z"],
                    "rotation": "reference_to_body", "frame": "J2000"}
})";

Eigen::Matrix3d EclipticFromJ2000() {
  const double obliquity = 84381.448 / 3600.0 * std::numbers::pi / 180.0;
  return Eigen::AngleAxisd(-obliquity, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

std::string WriteFitsFrame(const ScratchDir& dir, bool with_sun) {
  const std::string path = dir.File("frame.fits");
  int status = 0;
  fitsfile* file = nullptr;
  fits_create_file(&file, ("!" + path).c_str(), &status);
  long size[2] = {8, 6};
  fits_create_img(file, BYTE_IMG, 2, size, &status);
  char date[] = "2020-03-03T21:30:31.138", instrument[] = "TESTCAM";
  fits_update_key(file, TSTRING, "DATE-OBS", date, nullptr, &status);
  fits_update_key(file, TSTRING, "INSTRUME", instrument, nullptr, &status);
  double exposure = 0.5;
  fits_update_key(file, TDOUBLE, "EXPTIME", &exposure, nullptr, &status);
  const auto put = [&](const char* name, double value) {
    fits_update_key(file, TDOUBLE, name, &value, nullptr, &status);
  };
  const Eigen::Vector3d target_m = EclipticFromJ2000() * -kSpacecraftFromTarget * 1000.0;
  const Eigen::Vector3d sun_m =
      EclipticFromJ2000() * (kSunFromTarget - kSpacecraftFromTarget) * 1000.0;
  put("TGT_X", target_m.x()), put("TGT_Y", target_m.y()), put("TGT_Z", target_m.z());
  if (with_sun) put("SUN_X", sun_m.x()), put("SUN_Y", sun_m.y()), put("SUN_Z", sun_m.z());
  const Eigen::Quaterniond camera_to_j2000 = kCamera.conjugate();
  put("CQ_X", camera_to_j2000.x()), put("CQ_Y", camera_to_j2000.y());
  put("CQ_Z", camera_to_j2000.z()), put("CQ_W", camera_to_j2000.w());
  put("BQ_W", kBody.w()), put("BQ_X", kBody.x()), put("BQ_Y", kBody.y()), put("BQ_Z", kBody.z());
  std::vector<unsigned char> pixels(48, 7);
  fits_write_img(file, TBYTE, 1, 48, pixels.data(), &status);
  fits_close_file(file, &status);
  EXPECT_EQ(status, 0);
  return path;
}

TEST(KeywordGeometry, FitsQuaternionsAndPositionsThroughAUsersMap) {
  ScratchDir dir;
  const std::string map_file = dir.File("map.json");
  WriteBytes(map_file, kFitsMap);
  const std::vector<KeywordMap> maps = {ReadKeywordMap(map_file)};
  const MissionImage image = ReadMissionImage(WriteFitsFrame(dir, true), maps);
  EXPECT_EQ(image.metadata.keyword_map, "test-fits");
  ASSERT_TRUE(image.metadata.geometry) << testing::PrintToString(image.metadata.keyword_missing);
  ExpectKnownGeometry(*image.metadata.geometry, 1e-12);
  // The epoch: DATE-OBS plus half of EXPTIME.
  const std::optional<KeywordEpoch> epoch = ReadKeywordEpoch(image, maps[0]);
  ASSERT_TRUE(epoch);
  EXPECT_EQ(epoch->utc, "2020-03-03T21:30:31.138");
  EXPECT_DOUBLE_EQ(epoch->add_s, 0.25);
  // Without the map the file has no geometry; without the Sun keywords the Sun is named missing.
  EXPECT_FALSE(ReadMissionImage(WriteFitsFrame(dir, true)).metadata.geometry);
  const MissionImage no_sun = ReadMissionImage(WriteFitsFrame(dir, false), maps);
  EXPECT_FALSE(no_sun.metadata.geometry);
  const std::string message = DescribeMissingGeometry(no_sun);
  EXPECT_NE(message.find("Sun position relative to the target"), std::string::npos) << message;
  EXPECT_NE(message.find("SUN_X, SUN_Y, SUN_Z"), std::string::npos) << message;
  EXPECT_EQ(message.find("spacecraft position"), std::string::npos) << message;
}

TEST(KeywordGeometry, BadMapsAreRefusedNamingTheField) {
  const auto error = [](const std::string& text) {
    return ErrorOf([&] { ParseKeywordMap(text, "map.json"); });
  };
  EXPECT_NE(error(R"({"name": "x", "vectors": {"moon_from_target": {"keyword": "V"}}})")
                .find("map.json: /vectors/moon_from_target"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "x", "camera_attitude": {"keyword": "Q", "rotation": "sideways"}})")
                .find("/camera_attitude/rotation"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"name": "x", "vectors": {"sun_from_target": {"keyword": "V", "unit": "mi"}}})")
          .find("/vectors/sun_from_target/unit"),
      std::string::npos);
  EXPECT_NE(error(R"({"name": "x", "epoch": {"utc": ["T"], "reference": "middle"}})")
                .find("/epoch/reference"),
            std::string::npos);
  EXPECT_NE(error(R"({"name": "x", "typo": 1})").find("typo"), std::string::npos);
}

// ---- PDS3: the data dictionary's vectors ---------------------------------------------------

std::string VectorText(const Eigen::Vector3d& v) {
  char text[160];
  std::snprintf(text, sizeof text, "(%.17g, %.17g, %.17g) <KM>", v.x(), v.y(), v.z());
  return text;
}

std::string Pds3Frame(const std::string& geometry) {
  const std::string label =
      "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 8\r\n"
      "^IMAGE = \"FRAME.IMG\"\r\nINSTRUMENT_HOST_NAME = \"TESTCRAFT\"\r\n"
      "INSTRUMENT_ID = \"CAM\"\r\nTARGET_NAME = \"VESTA\"\r\n"
      "START_TIME = 2011-08-01T12:00:00.000\r\nEXPOSURE_DURATION = 250 <ms>\r\n" +
      geometry +
      "OBJECT = IMAGE\r\n  LINES = 3\r\n  LINE_SAMPLES = 4\r\n"
      "  SAMPLE_TYPE = MSB_UNSIGNED_INTEGER\r\n  SAMPLE_BITS = 16\r\nEND_OBJECT = IMAGE\r\nEND\r\n";
  return label;
}

TEST(KeywordGeometry, Pds3VectorsGivePositionsAndTheRestIsNamed) {
  ScratchDir dir;
  WriteBytes(dir.File("frame.img"), std::string(24, '\0'));
  const std::string label = dir.File("frame.lbl");
  const std::string vectors =
      "SC_TARGET_POSITION_VECTOR = " + VectorText(-kSpacecraftFromTarget) +
      "\r\nSC_SUN_POSITION_VECTOR = " + VectorText(kSunFromTarget - kSpacecraftFromTarget) +
      "\r\nTARGET_CENTER_DISTANCE = " + std::to_string(kSpacecraftFromTarget.norm()) + " <KM>\r\n";
  WriteBytes(label, Pds3Frame(vectors));
  const MissionImage image = ReadMissionImage(label);
  EXPECT_EQ(image.metadata.keyword_map, "pds3");
  EXPECT_FALSE(image.metadata.geometry);
  const KeywordGeometry found = ReadKeywordGeometry(image, *FindKeywordMap(image, {}));
  ASSERT_TRUE(found.spacecraft_from_target_km && found.sun_from_target_km);
  EXPECT_LT((*found.spacecraft_from_target_km - kSpacecraftFromTarget).norm(), 1e-9);
  EXPECT_LT((*found.sun_from_target_km - kSunFromTarget).norm(), 1e-3);
  // The attitudes are not in these keywords: each is named, with what would give it.
  const std::string message = DescribeMissingGeometry(image);
  EXPECT_NE(message.find("camera attitude: the map names no attitude keyword (keyword map 'pds3')"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("target body orientation"), std::string::npos) << message;
  EXPECT_NE(message.find("--kernels"), std::string::npos) << message;
  EXPECT_EQ(message.find("spacecraft position"), std::string::npos) << message;

  // A distance that disagrees with the vectors stops the import, naming the keyword.
  WriteBytes(label,
             Pds3Frame(vectors.substr(0, vectors.find("TARGET_CENTER")) +
                       "TARGET_CENTER_DISTANCE = 999.0 <KM>\r\n"));
  const std::string bad = ErrorOf([&] { ReadMissionImage(label); });
  EXPECT_NE(bad.find("TARGET_CENTER_DISTANCE"), std::string::npos) << bad;
  // "N/A" values (an EDR's "not computed") are absent, not errors.
  WriteBytes(label, Pds3Frame("SC_TARGET_POSITION_VECTOR = (\"N/A\", \"N/A\", \"N/A\")\r\n"));
  const std::string none = DescribeMissingGeometry(ReadMissionImage(label));
  EXPECT_NE(none.find("spacecraft position relative to the target: no usable vector among"),
            std::string::npos)
      << none;
  // A vector with two values is malformed.
  WriteBytes(label, Pds3Frame("SC_TARGET_POSITION_VECTOR = (1.0, 2.0) <KM>\r\n"));
  const std::string two = ErrorOf([&] { ReadMissionImage(label); });
  EXPECT_NE(two.find("keyword SC_TARGET_POSITION_VECTOR has 2 values"), std::string::npos) << two;
}

// ---- PDS4: the geometry dictionary's classes -----------------------------------------------

std::string WritePds4WithGeometry(const ScratchDir& dir, const std::string& frame) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("PDS4");
  if (!driver) return "";
  const std::string path = dir.File("frame.xml");
  GDALDataset* dataset = driver->Create(path.c_str(), 6, 4, 1, GDT_UInt16, nullptr);
  if (!dataset) throw std::runtime_error("GDAL's PDS4 driver cannot create " + path);
  std::vector<std::uint16_t> pixels(24, 100);
  const CPLErr written = dataset->GetRasterBand(1)->RasterIO(
      GF_Write, 0, 0, 6, 4, pixels.data(), 6, 4, GDT_UInt16, 0, 0);
  GDALClose(dataset);
  if (written != CE_None) throw std::runtime_error("GDAL's PDS4 driver cannot write " + path);
  const auto vector = [](const std::string& name, const Eigen::Vector3d& v) {
    char text[600];
    std::snprintf(text,
                  sizeof text,
                  "<geom:Vector_Cartesian_Position_%s><geom:x_position unit=\"km\">%.17g"
                  "</geom:x_position><geom:y_position unit=\"km\">%.17g</geom:y_position>"
                  "<geom:z_position unit=\"km\">%.17g</geom:z_position>"
                  "<geom:light_time_correction_applied>None</geom:light_time_correction_applied>"
                  "</geom:Vector_Cartesian_Position_%s>",
                  name.c_str(),
                  v.x(),
                  v.y(),
                  v.z(),
                  name.c_str());
    return std::string(text);
  };
  const std::string geometry =
      "<Discipline_Area><geom:Geometry xmlns:geom=\"http://pds.nasa.gov/pds4/geom/v1\">"
      "<geom:Geometry_Orbiter><geom:Coordinate_System_Identification>"
      "<geom:Reference_Frame_Identification><geom:frame_spice_name>" +
      frame +
      "</geom:frame_spice_name></geom:Reference_Frame_Identification>"
      "</geom:Coordinate_System_Identification><geom:Vectors><geom:Vectors_Cartesian_Specific>" +
      vector("Spacecraft_To_Target", -kSpacecraftFromTarget) +
      vector("Sun_To_Target", -kSunFromTarget) +
      "</geom:Vectors_Cartesian_Specific></geom:Vectors></geom:Geometry_Orbiter></geom:Geometry>"
      "</Discipline_Area>";
  std::string xml = ReadBytes(path);
  const auto area_end = xml.find("</Observation_Area>");
  if (area_end == std::string::npos) throw std::runtime_error("no Observation_Area in " + path);
  const auto discipline = xml.find("<Discipline_Area>");
  if (discipline != std::string::npos && discipline < area_end) {
    xml.insert(discipline + 17, geometry.substr(17, geometry.size() - 17 - 18));
  } else {
    xml.insert(area_end, geometry);
  }
  WriteBytes(path, xml);
  return path;
}

TEST(KeywordGeometry, Pds4GeometryClassesGivePositions) {
  ScratchDir dir;
  const std::string path = WritePds4WithGeometry(dir, "J2000");
  if (path.empty()) GTEST_SKIP() << "GDAL has no PDS4 driver";
  const MissionImage image = ReadMissionImage(path);
  EXPECT_EQ(image.metadata.keyword_map, "pds4-geometry");
  const KeywordGeometry found = ReadKeywordGeometry(image, *FindKeywordMap(image, {}));
  ASSERT_TRUE(found.spacecraft_from_target_km && found.sun_from_target_km)
      << testing::PrintToString(found.missing);
  EXPECT_LT((*found.spacecraft_from_target_km - kSpacecraftFromTarget).norm(), 1e-9);
  EXPECT_LT((*found.sun_from_target_km - kSunFromTarget).norm(), 1e-3);
  EXPECT_NE(DescribeMissingGeometry(image).find("camera attitude"), std::string::npos);
  // Vectors in another frame are refused, naming the element and the frame.
  const std::string other = WritePds4WithGeometry(dir, "IAU_VESTA");
  const std::string message = ErrorOf([&] { ReadMissionImage(other); });
  EXPECT_NE(message.find("frame_spice_name = 'IAU_VESTA'"), std::string::npos) << message;
}

// ---- Kernels: the Dawn FC label against its ISD --------------------------------------------

std::vector<std::string> DawnKernels(const std::string& dir) { return spice::KernelFilesIn(dir); }

TEST(KernelGeometry, DawnFcLabelPlusKernelsMatchesTheIsd) {
  const std::string dir = SharedData("spice/dawn_fc2_ceres_FC21A0038582");
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
  // The EDR's label with the image it describes (the pixels are not in the shared data): the
  // label's 24 records, the history record, then 1024 × 1024 16-bit pixels.
  ScratchDir scratch;
  const std::string label = ReadBytes(dir + "/FC21A0038582_15170161546F6F_pds3.lbl");
  ASSERT_LE(label.size(), 25u * 512u);
  const std::string frame = scratch.File("FC21A0038582_15170161546F6F.IMG");
  WriteBytes(frame, label + std::string(25 * 512 - label.size(), ' ') + std::string(1 << 21, '\0'));

  GeometrySources sources;
  sources.kernels.kernels = DawnKernels(dir);
  const MissionImage image = ReadMissionImageWithGeometry(frame, sources);
  ASSERT_TRUE(image.metadata.geometry);
  ASSERT_TRUE(image.metadata.camera);
  EXPECT_TRUE(MissingGeometry(image).empty());
  const ObservationGeometry& g = *image.metadata.geometry;
  std::ifstream in(dir + "/dawnfc_isd.json");
  const nlohmann::json isd = nlohmann::json::parse(in);
  // The epoch: the clock's start count + 193 ms + half the 1.8 s exposure, as ALE's.
  EXPECT_NEAR(g.ephemeris_time_s, isd["center_ephemeris_time"].get<double>(), 1e-6);
  const auto vector = [](const nlohmann::json& v) {
    return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  };
  const Eigen::Vector3d spacecraft = vector(isd["instrument_position"]["positions"][0]);
  const Eigen::Vector3d sun = vector(isd["sun_position"]["positions"][0]);
  EXPECT_LT((g.spacecraft_from_body_km - spacecraft).norm() / spacecraft.norm(), 1e-9);
  EXPECT_LT((g.sun_from_body_km - sun).norm() / sun.norm(), 1e-9);
  std::vector<double> q = isd["instrument_pointing"]["quaternions"][0];
  const Eigen::Matrix3d pointing = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  // The ISD's pointing is of DAWN_FC2; the filter's frame DAWN_FC2_FILTER_6 is that frame.
  EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(g.camera_from_j2000 * pointing.transpose())).angle(),
            1e-9);
  // Derived: range and phase as the ISD's vectors give them; boresight as its pointing.
  const DerivedGeometry d = DeriveGeometry(image);
  EXPECT_NEAR(d.range_km, spacecraft.norm(), 1e-9 * spacecraft.norm());
  const double phase_deg =
      std::atan2(sun.cross(spacecraft).norm(), sun.dot(spacecraft)) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(d.phase_deg, phase_deg, 1e-7);
  const Eigen::Vector3d boresight = pointing.transpose().col(2);
  const double ra = std::atan2(boresight.y(), boresight.x()) * 180.0 / std::numbers::pi + 360.0;
  EXPECT_NEAR(d.boresight_ra_deg, ra, 1e-7);
  // The camera model from the instrument kernel: 150.08 mm over 14.0088 × 14.0 µm pixels.
  EXPECT_NEAR(image.metadata.camera->fx_px, 150.08 / 0.0140088, 1e-6);
  EXPECT_NEAR(image.metadata.camera->fy_px, 150.08 / 0.014, 1e-6);
  EXPECT_DOUBLE_EQ(image.metadata.camera->cx_px, 512.0);  // CCD_CENTER 511.5 + 0.5

  // Without the clock kernel the CK cannot be read (its times are clock ticks): the epoch comes
  // from START_TIME (+ 193 ms + half the exposure, to the label's millisecond), the positions
  // from the SPKs, the attitude from the label's QUATERNION (2.4e-5 rad from the CK's), each
  // said in the provenance with the reason.
  GeometrySources label_attitude = sources;
  std::erase_if(label_attitude.kernels.kernels,
                [](const std::string& k) { return k.find(".tsc") != std::string::npos; });
  const MissionImage from_label = ReadMissionImageWithGeometry(frame, label_attitude);
  ASSERT_TRUE(from_label.metadata.geometry);
  const ObservationGeometry& lg = *from_label.metadata.geometry;
  EXPECT_NEAR(lg.ephemeris_time_s, isd["center_ephemeris_time"].get<double>(), 1e-3);
  EXPECT_LT((lg.spacecraft_from_body_km - spacecraft).norm() / spacecraft.norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(lg.camera_from_j2000 * pointing.transpose())).angle(),
            5e-5);
  std::string provenance;
  for (const std::string& line : lg.provenance) provenance += line + "\n";
  EXPECT_NE(provenance.find("SPACECRAFT_CLOCK_START_COUNT = "), std::string::npos) << provenance;
  EXPECT_NE(provenance.find("camera attitude: the label's"), std::string::npos) << provenance;
  EXPECT_NE(provenance.find("SCLK kernel"), std::string::npos) << provenance;
  // With a map that reads no attitude, nothing gives it: the import stops, naming the missing
  // clock kernel.
  const std::string map_file = scratch.File("no-attitude.json");
  WriteBytes(map_file, R"({"name": "no-attitude", "format": "PDS3",
    "match": {"INSTRUMENT_HOST_ID": ["DAWN"]}, "epoch": {"utc": ["START_TIME"]},
    "kernels": {"spacecraft": "DAWN", "instrument": "DAWN_FC2_FILTER_6", "target": "CERES"}})");
  GeometrySources no_attitude = label_attitude;
  no_attitude.keyword_map_files = {map_file};
  const std::string clockless = ErrorOf([&] { ReadMissionImageWithGeometry(frame, no_attitude); });
  EXPECT_NE(clockless.find("SCLK kernel"), std::string::npos) << clockless;

  // A time the kernels do not cover: the error names the image, the body and the coverage.
  std::string late = label;
  late.replace(late.find("488002612:246"), 13, "488009612:246");
  WriteBytes(frame, late + std::string(25 * 512 - late.size(), ' ') + std::string(1 << 21, '\0'));
  const std::string message = ErrorOf([&] { ReadMissionImageWithGeometry(frame, sources); });
  EXPECT_EQ(message.rfind(frame + ": geometry from kernels: ", 0), 0u) << message;
  EXPECT_NE(message.find("coverage"), std::string::npos) << message;
}

// The MapCam crop's pointing table ends at the spacecraft's frame: the import refuses it without
// the MapCam alignment, and the OCAMS frames kernel with the alignment CK (sliced to 2019-03-03,
// held constant for this 2019-04-25 frame) gives it: 4.64 mrad, 68 MapCam pixels. Reproduced with
// the shape model, the match is a few pixels from the real frame.
TEST(KernelGeometry, MapCamCropNeedsItsAlignmentAndMatchesWithIt) {
  const std::string crop = SharedData("bennu/mapcam/20190425T211232S312_map_iofL2pan-crop.cub");
  const std::string dir = SharedData("spice/orex_mapcam_20190303T100344");
  const std::string shape = SharedData("bennu/bennu-osiris2019.ply");
  if (!fs::exists(crop) || !fs::exists(dir) || !fs::exists(shape))
    GTEST_SKIP() << "shared data absent";
  const std::string missing = DescribeMissingGeometry(ReadMissionImage(crop));
  EXPECT_NE(missing.find("camera alignment: the pointing ends at frame -64000, the instrument is "
                         "frame -64361"),
            std::string::npos)
      << missing;
  GeometrySources sources;
  sources.kernels.kernels = {dir + "/naif0012.tls",
                             dir + "/orx_v14.tf",
                             dir + "/orx_sclkscet_00065.tsc",
                             dir + "/orx_struct_mapcam_v01_0_sliced_-64361.xc",
                             dir + "/orx_struct_mapcam_v01_1_sliced_-64361.xc"};
  // Outside the alignment CK's coverage without --constant-frame: named, with the coverage.
  const std::string uncovered = ErrorOf([&] { ReadMissionImageWithGeometry(crop, sources); });
  EXPECT_NE(uncovered.find("no CK segment gives frame -64361"), std::string::npos) << uncovered;
  sources.kernels.constant_frames = {"ORX_OCAMS_MAPCAM"};
  const MissionImage image = ReadMissionImageWithGeometry(crop, sources);
  ASSERT_TRUE(MissingGeometry(image).empty()) << DescribeMissingGeometry(image);
  // The aligned boresight against the spacecraft's +Z: the alignment's angle.
  const MissionImage table_only = ReadMissionImage(crop);
  const Eigen::Matrix3d turn = image.metadata.geometry->camera_from_j2000 *
                               table_only.metadata.geometry->camera_from_j2000.transpose();
  EXPECT_NEAR(Eigen::AngleAxisd(turn).angle(), 4.64e-3, 0.01e-3);

  ReproduceOptions options;
  options.geometry = sources;
  options.import.shape_file = shape;
  options.margin_fraction = 0.3;
  options.progress = false;
  options.num_threads = 2;
  ScratchDir out;
  const ReproduceResult result = Reproduce(crop, options, out.File("reproduce"));
  std::printf("MapCam crop with its alignment: NCC peak %.3f at (%+.2f, %+.2f) px, SSIM %.3f\n",
              result.best.ncc_peak,
              result.best.offset_x_px,
              result.best.offset_y_px,
              result.best.ssim);
  EXPECT_FALSE(result.best.offset_at_search_limit);
  EXPECT_GT(result.best.ncc_peak, 0.5);
  EXPECT_LT(std::hypot(result.best.offset_x_px, result.best.offset_y_px), 8.0);
}

}  // namespace
}  // namespace celestim
