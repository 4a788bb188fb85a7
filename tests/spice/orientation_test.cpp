// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Spacecraft clocks (spice/sclk.h) and CK orientations (spice/ck.h, KernelSet::CkFrameFromJ2000)
// against the shared data: clock strings and ETs from the labels, and every ISD's instrument
// pointing whose frames are CK frames down to J2000.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "spice/kernel_set.h"
#include "spice_test_support.h"

namespace celestim::spice {
namespace {

using testing::KernelSet;

spice::KernelSet LoadSet(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (ext == ".xsp" || ext == ".xc" || ext == ".tls" || ext == ".tsc" || ext == ".tf") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  spice::KernelSet kernels;
  for (const std::string& file : files) kernels.Load(file);
  return kernels;
}

TEST(SpacecraftClock, StringsAndTimesMatchTheLabels) {
  struct Case {
    const char* set;
    int clock;
    const char* text;
    double ticks, et;
  };
  // The labels' SPACECRAFT_CLOCK_START_COUNT and the ET SPICE's scs2e gives for it.
  const Case cases[] = {
      {"dawn_fc2_ceres_FC21A0038582", -203, "488002612:246", 124928668918.0, 488002613.52994484},
      {"hayabusa_amica_itokawa_st_2458542208",
       -130,
       "2457499394",
       629119844864.0,
       182502855.8667798},
      {"lro_nac_M103595705LE", -85, "1/270649238:11024", 17737268472592.0, 302228504.36824435},
      {"mro_ctx_B10_013341_1010", -74, "0928283918:060", 237640681832.0, 297088762.2415841},
  };
  for (const Case& c : cases) {
    const std::string dir = testing::KernelSet(c.set);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
    SCOPED_TRACE(c.set);
    const spice::KernelSet kernels = LoadSet(dir);
    const SpacecraftClock& clock = kernels.Clock(c.clock);
    EXPECT_EQ(clock.TicksFromString(c.text), c.ticks);
    EXPECT_NEAR(clock.EtFromTicks(c.ticks), c.et, 1e-6);
    EXPECT_NEAR(clock.TicksFromEt(clock.EtFromTicks(c.ticks)), c.ticks, 1e-3);
  }
}

// The angle of the rotation between two rotation matrices.
double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

TEST(CkOrientation, ReproducesTheIsdsInstrumentPointing) {
  struct Case {
    const char* set;
    const char* isd;
  };
  // MRO CTX's CK is relative to a dynamic frame (MRO_MME_OF_DATE), not read yet.
  const Case cases[] = {{"dawn_fc2_ceres_FC21A0038582", "dawnfc_isd.json"},
                        {"hayabusa_amica_itokawa_st_2458542208", "hayabusaamica_isd.json"},
                        {"kaguya_mi_MNA_2B2_01_04192S136E3573", "kaguyami_isis_isd.json"},
                        {"lro_nac_M103595705LE", "lrolroc_isd.json"},
                        {"orex_mapcam_20190303T100344", "osirisrex_isd.json"}};
  for (const Case& c : cases) {
    const std::string dir = testing::KernelSet(c.set);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
    SCOPED_TRACE(c.isd);
    const spice::KernelSet kernels = LoadSet(dir);
    std::ifstream in(dir + "/" + c.isd);
    const nlohmann::json pointing = nlohmann::json::parse(in)["instrument_pointing"];
    const int frame = pointing["time_dependent_frames"][0];
    double worst_rad = 0;
    for (std::size_t i = 0; i < pointing["ephemeris_times"].size(); ++i) {
      const double et = pointing["ephemeris_times"][i];
      std::vector<double> q = pointing["quaternions"][i];
      const Eigen::Matrix3d truth = RotationFromSpiceQuaternion(q.data());
      worst_rad = std::max(worst_rad, AngleBetween(kernels.CkFrameFromJ2000(frame, et), truth));
    }
    std::printf("%-24s frame %d, %zu epochs: worst pointing difference %.1e rad\n",
                c.isd,
                frame,
                pointing["ephemeris_times"].size(),
                worst_rad);
    EXPECT_LT(worst_rad, 1e-9);
  }
}

TEST(CkOrientation, NoCoverageNamesTheFrameTheTimeAndTheCoverage) {
  const std::string dir = testing::KernelSet("dawn_fc2_ceres_FC21A0038582");
  SKIP_WITHOUT_KERNEL_SET(dir);
  const spice::KernelSet kernels = LoadSet(dir);
  try {
    kernels.CkFrameFromJ2000(-203000, 0.0);
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("no CK segment gives frame -203000 at ET 0.000000 (clock -203"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("coverage [124928263937.000, 124929171497.000] ticks"),
              std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace celestim::spice
