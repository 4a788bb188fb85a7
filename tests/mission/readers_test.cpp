// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Image readers (mission/mission_image.h, mission/isis_cube.h) on small files written here —
// well-formed, truncated, with wrong sizes and missing keywords — and on the real frames.
#include <fitsio.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "mission/isis_cube.h"
#include "mission/mission_image.h"
#include "mission/observation.h"
#include "test_support.h"

namespace celestim {
namespace {

namespace fs = std::filesystem;
using testing_support::ErrorOf;
using testing_support::ReadBytes;
using testing_support::ScratchDir;
using testing_support::SharedData;
using testing_support::WriteBytes;

std::string Pad(std::string text, std::size_t size) {
  text.resize(size, '\0');
  return text;
}

template <typename T>
std::string LittleEndian(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

// A 4×3 SignedWord cube, BandSequential, with Base/Multiplier, one special pixel and a
// 2-record table of doubles (x, y, ET).
struct SmallCube {
  std::string label_override;  // replaces the label when not empty
  std::string Label() const {
    if (!label_override.empty()) return label_override;
    return "Object = IsisCube\n  Object = Core\n    StartByte = 1025\n    Format = BandSequential\n"
           "    Group = Dimensions\n      Samples = 4\n      Lines = 3\n      Bands = 1\n"
           "    End_Group\n    Group = Pixels\n      Type = SignedWord\n      ByteOrder = Lsb\n"
           "      Base = 100.0\n      Multiplier = 0.5\n    End_Group\n  End_Object\n"
           "End_Object\nObject = Table\n  Name = Track\n  StartByte = 1049\n  Bytes = 48\n"
           "  Records = 2\n  ByteOrder = Lsb\n  Group = Field\n    Name = X\n    Type = Double\n"
           "    Size = 2\n  End_Group\n  Group = Field\n    Name = ET\n    Type = Double\n"
           "    Size = 1\n  End_Group\nEnd_Object\nEnd\n";
  }
  std::string Bytes() const {
    std::vector<std::int16_t> pixels = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, -32768};
    std::vector<double> table = {1.5, -2.5, 10.0, 3.5, 4.5, 20.0};
    return Pad(Label(), 1024) + LittleEndian(pixels) + LittleEndian(table);
  }
};

TEST(ReadIsisCube, AppliesBaseAndMultiplierAndReadsTables) {
  ScratchDir dir;
  const std::string path = dir.File("small.cub");
  WriteBytes(path, SmallCube().Bytes());
  const IsisCube cube = ReadIsisCube(path);
  ASSERT_EQ(cube.band.cols, 4);
  ASSERT_EQ(cube.band.rows, 3);
  EXPECT_FLOAT_EQ(cube.band.at<float>(0, 0), 100.0f);
  EXPECT_FLOAT_EQ(cube.band.at<float>(1, 2), 100.0f + 0.5f * 6);
  EXPECT_TRUE(std::isnan(cube.band.at<float>(2, 3)));  // ISIS NULL
  const IsisTable& table = cube.tables.at("Track");
  EXPECT_EQ(table.fields, (std::vector<std::string>{"X[0]", "X[1]", "ET"}));
  ASSERT_EQ(table.records.size(), 2u);
  EXPECT_DOUBLE_EQ(table.records[1][table.Column("X[1]")], 4.5);
  EXPECT_DOUBLE_EQ(table.records[1][table.Column("ET")], 20.0);
  EXPECT_NE(ErrorOf([&] { table.Column("Z"); }).find("table Track has no field Z"),
            std::string::npos);
}

TEST(ReadIsisCube, RejectsTruncatedCubesAndBadLabels) {
  ScratchDir dir;
  const std::string bytes = SmallCube().Bytes();
  const std::string truncated = dir.File("truncated.cub");
  WriteBytes(truncated, bytes.substr(0, 1024 + 10));
  std::string message = ErrorOf([&] { ReadIsisCube(truncated); });
  EXPECT_NE(message.find("needs 24 bytes of pixels from StartByte 1025"), std::string::npos)
      << message;
  EXPECT_NE(message.find("truncated cube"), std::string::npos) << message;

  const std::string table_cut = dir.File("table_cut.cub");
  WriteBytes(table_cut, bytes.substr(0, bytes.size() - 8));
  message = ErrorOf([&] { ReadIsisCube(table_cut); });
  EXPECT_NE(message.find("table Track (StartByte 1049, 48 bytes) runs past the end"),
            std::string::npos)
      << message;

  auto with_label = [&](const std::string& from, const std::string& to) {
    SmallCube cube;
    std::string label = cube.Label();
    label.replace(label.find(from), from.size(), to);
    cube.label_override = label;
    const std::string path = dir.File("edited.cub");
    WriteBytes(path, cube.Bytes());
    return ErrorOf([&] { ReadIsisCube(path); });
  };
  message = with_label("      Samples = 4\n", "");
  EXPECT_NE(message.find("IsisCube/Core/Dimensions: missing keyword Samples"), std::string::npos)
      << message;
  message = with_label("Type = SignedWord", "Type = Complex");
  EXPECT_NE(message.find("keyword Type = 'Complex' is not an ISIS pixel type"), std::string::npos)
      << message;
  message = with_label("Bytes = 48", "Bytes = 40");
  EXPECT_NE(message.find("Bytes = 40 but Records × record size = 2 × 24"), std::string::npos)
      << message;
  message = with_label("Lines = 3", "Lines = 0");
  EXPECT_NE(message.find("keyword Lines = 0 must be at least 1"), std::string::npos) << message;
  // Records × record size wraps to Bytes = 0 in 64 bits: refused before any allocation.
  message = with_label("Bytes = 48\n  Records = 2", "Bytes = 0\n  Records = 2147483648");
  EXPECT_NE(message.find("Bytes = 0 but Records"), std::string::npos) << message;
  message = with_label("    Size = 2\n", "    Size = 1073741824\n");
  EXPECT_NE(message.find("Size = 1073741824 is above"), std::string::npos) << message;
}

// ---- FITS ------------------------------------------------------------------------------------

void WriteFits(const std::string& path, bool with_keywords) {
  int status = 0;
  fitsfile* file = nullptr;
  fits_create_file(&file, ("!" + path).c_str(), &status);
  long size[2] = {5, 2};
  fits_create_img(file, USHORT_IMG, 2, size, &status);  // BITPIX 16, BZERO 32768
  if (with_keywords) {
    char date[] = "2020-03-03T21:30:31.138", unit[] = "DN", instrument[] = "NAVCAM";
    double exposure = 0.0043;
    fits_update_key(file, TSTRING, "DATE-OBS", date, nullptr, &status);
    fits_update_key(file, TSTRING, "BUNIT", unit, nullptr, &status);
    fits_update_key(file, TSTRING, "INSTRUME", instrument, nullptr, &status);
    fits_update_key(file, TDOUBLE, "EXPTIME", &exposure, nullptr, &status);
  }
  std::vector<unsigned short> pixels = {0, 1, 2, 3, 60000, 5, 6, 7, 8, 65535};
  fits_write_img(file, TUSHORT, 1, 10, pixels.data(), &status);
  fits_close_file(file, &status);
  ASSERT_EQ(status, 0);
}

TEST(ReadFitsImage, ReadsUnsignedPixelsAndKeywords) {
  ScratchDir dir;
  const std::string path = dir.File("frame.fits");
  WriteFits(path, true);
  const MissionImage image = ReadMissionImage(path);
  ASSERT_EQ(image.pixels.cols, 5);
  ASSERT_EQ(image.pixels.rows, 2);
  EXPECT_FLOAT_EQ(image.pixels.at<float>(0, 4), 60000.0f);  // BZERO applied
  EXPECT_FLOAT_EQ(image.pixels.at<float>(1, 4), 65535.0f);
  EXPECT_EQ(image.unit, PixelUnit::kDn);
  ASSERT_TRUE(image.full_scale.has_value());
  EXPECT_EQ(*image.full_scale, 65535.0);
  EXPECT_EQ(image.metadata.utc.value_or(""), "2020-03-03T21:30:31.138");
  EXPECT_DOUBLE_EQ(image.metadata.exposure_s.value_or(0), 0.0043);
  EXPECT_EQ(image.metadata.instrument, "NAVCAM");
  // A FITS frame alone carries no pose: what is missing is said.
  const std::string missing = DescribeMissingGeometry(image);
  EXPECT_NE(missing.find("the file gives the epoch only (2020-03-03T21:30:31.138 UTC"),
            std::string::npos)
      << missing;
  EXPECT_NE(missing.find("SPK kernel"), std::string::npos);
}

TEST(ReadFitsImage, RejectsTruncatedDataAndMissingKeywords) {
  ScratchDir dir;
  const std::string path = dir.File("frame.fits");
  WriteFits(path, false);
  const std::string truncated = dir.File("truncated.fits");
  WriteBytes(truncated, ReadBytes(path).substr(0, 2880 + 4));
  std::string message = ErrorOf([&] { ReadMissionImage(truncated); });
  EXPECT_EQ(message.rfind(truncated + ": FITS", 0), 0u) << message;

  // A header without NAXIS2.
  std::string header;
  for (const char* card : {"SIMPLE  =                    T",
                           "BITPIX  =                    8",
                           "NAXIS   =                    2",
                           "NAXIS1  =                    4",
                           "END"}) {
    std::string c = card;
    c.resize(80, ' ');
    header += c;
  }
  header.resize(2880, ' ');
  const std::string no_naxis2 = dir.File("no_naxis2.fits");
  WriteBytes(no_naxis2, header + std::string(2880, '\0'));
  message = ErrorOf([&] { ReadMissionImage(no_naxis2); });
  EXPECT_NE(message.find("NAXIS2"), std::string::npos) << message;
}

// ---- PDS3 ------------------------------------------------------------------------------------

std::string Pds3Label(const std::string& pointer, const std::string& extra = "") {
  return "PDS_VERSION_ID = PDS3\r\nRECORD_TYPE = FIXED_LENGTH\r\nRECORD_BYTES = 8\r\n"
         "^IMAGE = " +
         pointer +
         "\r\nSPACECRAFT_NAME = \"DAWN\"\r\nINSTRUMENT_ID = \"FC2\"\r\n"
         "TARGET_NAME = \"VESTA\"\r\nSTART_TIME = 2011-08-01T12:00:00.000\r\n"
         "EXPOSURE_DURATION = 250 <ms>\r\nOBJECT = IMAGE\r\n  LINES = 3\r\n"
         "  LINE_SAMPLES = 4\r\n  SAMPLE_TYPE = MSB_UNSIGNED_INTEGER\r\n  SAMPLE_BITS = 16\r\n" +
         extra + "END_OBJECT = IMAGE\r\nEND\r\n";
}

std::string BigEndian16(const std::vector<std::uint16_t>& values) {
  std::string bytes;
  for (std::uint16_t v : values) {
    bytes.push_back(static_cast<char>(v >> 8));
    bytes.push_back(static_cast<char>(v & 0xff));
  }
  return bytes;
}

const std::vector<std::uint16_t> kPds3Pixels = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 4095};

TEST(ReadPds3Image, AttachedAndDetachedLabels) {
  ScratchDir dir;
  // Attached: 512 bytes of label (64 records of 8 bytes), image from record 65.
  const std::string attached = dir.File("attached.img");
  WriteBytes(attached, Pad(Pds3Label("65"), 512) + BigEndian16(kPds3Pixels));
  // Detached, with scaling: value = 2 · stored + 1.
  const std::string detached_label = dir.File("detached.lbl");
  WriteBytes(detached_label,
             Pds3Label("\"detached.img\"", "  SCALING_FACTOR = 2.0\r\n  OFFSET = 1.0\r\n"));
  WriteBytes(dir.File("detached.img"), BigEndian16(kPds3Pixels));
  for (const std::string& path : {attached, dir.File("detached.img"), detached_label}) {
    SCOPED_TRACE(path);
    const MissionImage image = ReadMissionImage(path);
    ASSERT_EQ(image.pixels.cols, 4);
    ASSERT_EQ(image.pixels.rows, 3);
    const bool scaled = path != attached;
    EXPECT_FLOAT_EQ(image.pixels.at<float>(2, 3), scaled ? 2.0f * 4095 + 1 : 4095.0f);
    EXPECT_FLOAT_EQ(image.pixels.at<float>(1, 1), scaled ? 11.0f : 5.0f);
    EXPECT_EQ(image.metadata.format, "PDS3");
    EXPECT_EQ(image.metadata.instrument, "FC2");
    EXPECT_EQ(image.metadata.target, "VESTA");
    EXPECT_DOUBLE_EQ(image.metadata.exposure_s.value_or(0), 0.25);
  }
}

TEST(ReadPds3Image, PointerNamesTheFileInAnotherCaseOrInApostrophes) {
  ScratchDir dir;
  WriteBytes(dir.File("frame.img"), BigEndian16(kPds3Pixels));
  // Upper-case name for a lower-case file, double-quoted and single-quoted.
  for (const std::string& pointer : {std::string("\"FRAME.IMG\""), std::string("'FRAME.IMG'")}) {
    SCOPED_TRACE(pointer);
    const std::string label = dir.File("frame.lbl");
    WriteBytes(label, Pds3Label(pointer));
    const MissionImage image = ReadMissionImage(label);
    ASSERT_EQ(image.pixels.cols, 4);
    EXPECT_FLOAT_EQ(image.pixels.at<float>(2, 3), 4095.0f);
  }
}

TEST(ReadPds3Image, RejectsTruncatedDataAndMissingKeywords) {
  ScratchDir dir;
  const std::string truncated = dir.File("truncated.img");
  WriteBytes(truncated, Pad(Pds3Label("65"), 512) + BigEndian16(kPds3Pixels).substr(0, 20));
  std::string message = ErrorOf([&] { ReadMissionImage(truncated); });
  EXPECT_NE(message.find("the label needs 536 bytes"), std::string::npos) << message;
  EXPECT_NE(message.find("truncated image"), std::string::npos) << message;

  std::string label = Pds3Label("65");
  label.erase(label.find("  LINES = 3\r\n"), 13);
  const std::string no_lines = dir.File("no_lines.img");
  WriteBytes(no_lines, Pad(label, 512) + BigEndian16(kPds3Pixels));
  message = ErrorOf([&] { ReadMissionImage(no_lines); });
  EXPECT_NE(message.find("IMAGE: missing keyword LINES"), std::string::npos) << message;

  const std::string lonely = dir.File("lonely.img");
  WriteBytes(lonely, BigEndian16(kPds3Pixels));
  message = ErrorOf([&] { ReadMissionImage(lonely); });
  EXPECT_NE(message.find("no attached PDS3 label"), std::string::npos) << message;
}

// ---- PDS4 (written by GDAL's own PDS4 driver) -------------------------------------------------

// "" when GDAL has no PDS4 driver (the tests then skip); a driver that fails to write is a
// test failure, never a skip.
std::string WritePds4(const ScratchDir& dir) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("PDS4");
  if (!driver) return "";
  const std::string path = dir.File("frame.xml");
  GDALDataset* dataset = driver->Create(path.c_str(), 6, 4, 1, GDT_UInt16, nullptr);
  if (!dataset) throw std::runtime_error("GDAL's PDS4 driver cannot create " + path);
  std::vector<std::uint16_t> pixels(24);
  for (int i = 0; i < 24; ++i) pixels[i] = static_cast<std::uint16_t>(100 * i);
  const CPLErr written = dataset->GetRasterBand(1)->RasterIO(
      GF_Write, 0, 0, 6, 4, pixels.data(), 6, 4, GDT_UInt16, 0, 0);
  GDALClose(dataset);
  if (written != CE_None) throw std::runtime_error("GDAL's PDS4 driver cannot write " + path);
  return path;
}

TEST(ReadPds4Image, ReadsThroughGdal) {
  ScratchDir dir;
  const std::string path = WritePds4(dir);
  if (path.empty()) GTEST_SKIP() << "GDAL has no PDS4 driver";
  const MissionImage image = ReadMissionImage(path);
  ASSERT_EQ(image.pixels.cols, 6);
  ASSERT_EQ(image.pixels.rows, 4);
  EXPECT_FLOAT_EQ(image.pixels.at<float>(3, 5), 2300.0f);
  EXPECT_EQ(image.metadata.format, "PDS4");
}

TEST(ReadPds4Image, RejectsATruncatedDataFile) {
  ScratchDir dir;
  const std::string path = WritePds4(dir);
  if (path.empty()) GTEST_SKIP() << "GDAL has no PDS4 driver";
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path())) {
    if (entry.path().extension() != ".xml") fs::resize_file(entry.path(), 10);
  }
  const std::string message = ErrorOf([&] { ReadMissionImage(path); });
  EXPECT_EQ(message.rfind(path + ": GDAL", 0), 0u) << message;
}

TEST(ReadPds4Image, AHugeStartTimeIsReadWithoutRecursion) {
  ScratchDir dir;
  const std::string path = WritePds4(dir);
  if (path.empty()) GTEST_SKIP() << "GDAL has no PDS4 driver";
  std::string xml = ReadBytes(path);
  const std::string huge = "2020-" + std::string(100000, '1');
  const auto open = xml.find("<start_date_time");
  if (open != std::string::npos) {
    const auto text = xml.find('>', open) + 1;
    xml.replace(text, xml.find('<', text) - text, huge);
  } else {
    const auto area = xml.find("<Observation_Area>");
    ASSERT_NE(area, std::string::npos) << xml.substr(0, 400);
    xml.insert(
        area + 18,
        "<Time_Coordinates><start_date_time>" + huge + "</start_date_time></Time_Coordinates>");
  }
  WriteBytes(path, xml);
  // std::regex recursed once per character here and overflowed the stack.
  std::string utc;
  try {
    utc = ReadMissionImage(path).metadata.utc.value_or("");
  } catch (const InputError&) {
  }
  EXPECT_TRUE(utc.empty() || utc == huge) << utc.substr(0, 40);
}

// ---- TIFF / PNG and dispatch ---------------------------------------------------------------

TEST(ReadMissionImage, ProcessedFramesAndUnknownFormats) {
  ScratchDir dir;
  const std::string path = dir.File("hyb2_onc_20180710_060508_tvf_l2a.png");
  cv::Mat frame(2, 3, CV_8UC1, cv::Scalar(51));
  cv::imwrite(path, frame);
  const MissionImage image = ReadMissionImage(path);
  EXPECT_EQ(image.full_scale.value_or(0), 255.0);
  EXPECT_FLOAT_EQ(UnitImage(image).at<float>(1, 2), 0.2f);
  EXPECT_EQ(image.metadata.mission, "Hayabusa2");
  EXPECT_EQ(image.metadata.instrument, "ONC-T");
  EXPECT_EQ(image.metadata.utc.value_or(""), "2018-07-10T06:05:08");
  EXPECT_EQ(image.metadata.utc_source, "file name");

  const std::string other = dir.File("frame.jp2");
  WriteBytes(other, "x");
  EXPECT_NE(ErrorOf([&] { ReadMissionImage(other); }).find("unknown image format '.jp2'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadMissionImage(dir.File("none.cub")); }).find("no such file"),
            std::string::npos);
}

// ---- real frames ----------------------------------------------------------------------------

TEST(RealFrames, RyuguOncTifHasOnlyAnEpoch) {
  const std::string path = SharedData("ryugu/onc/hyb2_onc_20180710_060508_tvf_l2a.tif");
  if (!fs::exists(path)) GTEST_SKIP() << path << " not found (shared data absent)";
  const MissionImage image = ReadMissionImage(path);
  EXPECT_EQ(image.pixels.cols, 1024);
  EXPECT_EQ(image.pixels.rows, 1024);
  EXPECT_EQ(image.metadata.utc.value_or(""), "2018-07-10T06:05:08");
  const std::string message = ErrorOf([&] { ImportScene(image, {}); });
  for (const char* part :
       {"the file gives the epoch only (2018-07-10T06:05:08 UTC, from the file name)",
        "spacecraft position relative to the target at 2018-07-10T06:05:08 (HAYABUSA2 SPK",
        "camera attitude",
        "CK kernel",
        "target body orientation",
        "PCK kernel",
        "Sun position",
        "ONC-T instrument kernel IK",
        "target name"}) {
    EXPECT_NE(message.find(part), std::string::npos) << part << " not in " << message;
  }
}

TEST(RealFrames, TagcamsCubes) {
  const std::pair<const char*, double> frames[] = {
      {"20200303T213031S138_ncm_L0-reduced.cub", 0.0042976},  // ExposureDuration <Sec>
      {"20201020T214241S004_nft_L0-reduced.cub", 0.005894}};
  for (const auto& [name, exposure_s] : frames) {
    const std::string path = SharedData(std::string("bennu/tagcams/") + name);
    if (!fs::exists(path)) GTEST_SKIP() << path << " not found (shared data absent)";
    SCOPED_TRACE(name);
    const IsisCube cube = ReadIsisCube(path);
    ASSERT_EQ(cube.band.cols, 259);
    ASSERT_EQ(cube.band.rows, 194);
    double lo = 0, hi = 0;
    cv::minMaxLoc(cube.band, &lo, &hi);
    // 12-bit DN after Base 32768 (SOURCES.md: DN = stored + 32768).
    EXPECT_GE(lo, 0.0);
    EXPECT_LE(hi, 4095.0);
    EXPECT_GT(hi, 3000.0);
    for (const char* table :
         {"InstrumentPointing", "InstrumentPosition", "BodyRotation", "SunPosition"}) {
      ASSERT_TRUE(cube.tables.count(table)) << table;
      EXPECT_EQ(cube.tables.at(table).records.size(), 1u);
    }
    const MissionImage image = ReadMissionImage(path);
    EXPECT_EQ(image.full_scale.value_or(0), 4095.0);
    EXPECT_TRUE(MissingGeometry(image).empty());
    ASSERT_TRUE(image.metadata.camera.has_value());
    EXPECT_TRUE(image.metadata.camera->rows_reversed);  // TRANSY < 0
    EXPECT_FALSE(image.metadata.camera->columns_reversed);
    EXPECT_NEAR(image.metadata.camera->reduction_x, 2592.0 / 259.0, 1e-12);
    EXPECT_DOUBLE_EQ(image.metadata.exposure_s.value_or(0), exposure_s);
  }
}

}  // namespace
}  // namespace celestim
