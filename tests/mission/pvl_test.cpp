// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/pvl.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace celestim {
namespace {

using testing_support::ErrorOf;

const char* kLabel = R"(Object = IsisCube
  Object = Core
    StartByte   = 65537
    Group = Dimensions
      Samples = 259
      Lines   = 194
    End_Group
  End_Object
  Group = Instrument
    ExposureDuration = 0.0042976 <Sec>
    TargetName       = "Bennu"  /* a comment */
    Kernels          = ($osirisrex/kernels/ck/orx_sc_rel_200302_20030-
                        8_v01.bc, $osirisrex/kernels/fk/orx_v14.tf)
    Long             = orx_200127_200324_2003-
                       11_od232_v1.bsp
  End_Group
End_Object
Object = NaifKeywords
  BODY2101955_RADII = (0.283065, 0.271215,
                       0.24972) <km>
  CLOCK_ET_-64_3/0636542973.02560_COMPUTED = 06f3253e70f8c241
End_Object
End
)";

TEST(ParsePvl, ReadsObjectsGroupsArraysUnitsAndContinuations) {
  std::string text = kLabel;
  text += std::string("\0\0binary\x01\x02", 10);  // attached data after END is never read
  const PvlNode root = ParsePvl(text, "cube.cub");
  const PvlNode& core = root.Child("IsisCube").Child("Core");
  EXPECT_EQ(core.Integer("StartByte"), 65537);
  EXPECT_EQ(core.Child("Dimensions").Integer("samples"), 259);  // names are case-insensitive
  const PvlNode& instrument = root.Child("IsisCube").Child("Instrument");
  EXPECT_DOUBLE_EQ(instrument.Number("ExposureDuration"), 0.0042976);
  EXPECT_EQ(instrument.FindKeyword("ExposureDuration")->value.unit, "Sec");
  EXPECT_EQ(instrument.String("TargetName"), "Bennu");
  const PvlKeyword* kernels = instrument.FindKeyword("Kernels");
  ASSERT_EQ(kernels->value.elements.size(), 2u);
  EXPECT_EQ(kernels->value.elements[0], "$osirisrex/kernels/ck/orx_sc_rel_200302_200308_v01.bc");
  EXPECT_EQ(instrument.String("Long"), "orx_200127_200324_200311_od232_v1.bsp");
  const PvlNode& naif = root.Child("NaifKeywords");
  const std::vector<double> radii = naif.Numbers("BODY2101955_RADII");
  ASSERT_EQ(radii.size(), 3u);
  EXPECT_DOUBLE_EQ(radii[2], 0.24972);
  EXPECT_EQ(naif.FindKeyword("BODY2101955_RADII")->value.unit, "km");
  EXPECT_EQ(naif.String("CLOCK_ET_-64_3/0636542973.02560_COMPUTED"), "06f3253e70f8c241");
}

TEST(ParsePvl, Pds3StyleEndObjectWithName) {
  const PvlNode root = ParsePvl(
      "PDS_VERSION_ID = PDS3\r\nRECORD_BYTES = 512\r\n^IMAGE = 3\r\nOBJECT = IMAGE\r\n"
      "  LINES = 2\r\n  LINE_SAMPLES = 4\r\nEND_OBJECT = IMAGE\r\nEND\r\n",
      "a.img");
  EXPECT_EQ(root.Integer("RECORD_BYTES"), 512);
  EXPECT_EQ(root.Child("IMAGE").Integer("LINE_SAMPLES"), 4);
  EXPECT_EQ(root.String("^IMAGE"), "3");
}

TEST(ParsePvl, ErrorsNameTheFileKeywordAndValue) {
  const PvlNode root = ParsePvl(kLabel, "cube.cub");
  const PvlNode& dimensions = root.Child("IsisCube").Child("Core").Child("Dimensions");
  EXPECT_EQ(ErrorOf([&] { dimensions.Integer("Bands"); }),
            "cube.cub: IsisCube/Core/Dimensions: missing keyword Bands");
  EXPECT_EQ(ErrorOf([&] { root.Child("IsisCube").Child("Instrument").Number("TargetName"); }),
            "cube.cub: IsisCube/Instrument: keyword TargetName = 'Bennu' is not a number");
  EXPECT_EQ(ErrorOf([&] { root.Child("Nope"); }), "cube.cub: label: missing object or group Nope");
}

TEST(ParsePvl, RejectsMalformedLabels) {
  EXPECT_NE(ErrorOf([] { ParsePvl("A = (1, 2\n", "x.lbl"); }).find("unterminated array"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParsePvl("Object = A\n B = 1\n", "x.lbl"); }).find("missing End_Object"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParsePvl("A = \"open\n", "x.lbl"); }).find("unterminated quoted"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParsePvl("A 1\n", "x.lbl"); }).find("x.lbl: label line 1: expected '='"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParsePvl("End_Group\n", "x.lbl"); }).find("unexpected End_Group"),
            std::string::npos);
}

TEST(ParsePvl, DeepNestingIsAnErrorNotAStackOverflow) {
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "Object = o\n";
  for (int i = 0; i < 20000; ++i) text += "End_Object\n";
  text += "End\n";
  const std::string message = ErrorOf([&] { ParsePvl(text, "deep.lbl"); });
  EXPECT_NE(message.find("deep.lbl"), std::string::npos) << message;
  EXPECT_NE(message.find("nested deeper than 64"), std::string::npos) << message;
  std::string shallow;
  for (int i = 0; i < 10; ++i) shallow += "Object = o\n";
  for (int i = 0; i < 10; ++i) shallow += "End_Object\n";
  EXPECT_NO_THROW(ParsePvl(shallow + "End\n", "ok.lbl"));
}

}  // namespace
}  // namespace celestim
