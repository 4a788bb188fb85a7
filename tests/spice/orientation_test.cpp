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

// Every kernel of a set, the generic planetary PCK (pck000NN.tpc) before the mission's own, as a
// meta-kernel lists them: later kernels take priority.
spice::KernelSet LoadSet(const std::string& dir) {
  spice::KernelSet kernels;
  for (const std::string& file : spice::KernelFilesIn(dir)) kernels.Load(file);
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

// An ISD rotation block (instrument_pointing or body_rotation): its first time-dependent frame
// against J2000 at every epoch, and its constant rotation (first constant frame ← that frame).
void CompareRotations(const spice::KernelSet& kernels,
                      const nlohmann::json& block,
                      const char* what,
                      const char* isd) {
  const int frame = block["time_dependent_frames"][0];
  double worst_rad = 0;
  for (std::size_t i = 0; i < block["ephemeris_times"].size(); ++i) {
    const double et = block["ephemeris_times"][i];
    std::vector<double> q = block["quaternions"][i];
    worst_rad = std::max(
        worst_rad,
        AngleBetween(kernels.FrameFromJ2000(frame, et), RotationFromSpiceQuaternion(q.data())));
  }
  double constant_rad = 0;
  if (block.contains("constant_frames") && block["constant_frames"].size() > 1) {
    const int sensor = block["constant_frames"][0];
    const double et = block["ephemeris_times"][0];
    const Eigen::Matrix3d ours =
        kernels.FrameFromJ2000(sensor, et) * kernels.FrameFromJ2000(frame, et).transpose();
    std::vector<double> m = block["constant_rotation"];
    const Eigen::Matrix3d truth =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.data());
    constant_rad = AngleBetween(ours, truth);
  }
  std::printf("%-24s %-19s frame %8d, %3zu epochs: worst %.1e rad; constant rotation %.1e rad\n",
              isd,
              what,
              frame,
              block["ephemeris_times"].size(),
              worst_rad,
              constant_rad);
  EXPECT_LT(worst_rad, 1e-9) << what;
  EXPECT_LT(constant_rad, 1e-12) << what;
}

TEST(Orientation, ReproducesEveryIsdsPointingAndBodyRotation) {
  struct Case {
    const char* set;
    const char* isd;
    const char* extra_kernel;  // a kernel of another set that this one needs
  };
  const Case cases[] = {
      {"dawn_fc2_ceres_FC21A0038582", "dawnfc_isd.json", nullptr},
      {"hayabusa_amica_itokawa_st_2458542208", "hayabusaamica_isd.json", nullptr},
      {"kaguya_mi_MNA_2B2_01_04192S136E3573", "kaguyami_isis_isd.json", nullptr},
      // The LRO set has no binary lunar PCK; the Kaguya set's is the one its ISD used.
      {"lro_nac_M103595705LE",
       "lrolroc_isd.json",
       "kaguya_mi_MNA_2B2_01_04192S136E3573/moon_pa_de421_1900-2050.bpc"},
      {"mro_ctx_B10_013341_1010", "ctx_isd.json", nullptr},
      {"orex_mapcam_20190303T100344", "osirisrex_isd.json", nullptr}};
  for (const Case& c : cases) {
    const std::string dir = testing::KernelSet(c.set);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
    SCOPED_TRACE(c.isd);
    spice::KernelSet kernels = LoadSet(dir);
    if (c.extra_kernel) kernels.Load(testing::KernelSet(c.extra_kernel));
    std::ifstream in(dir + "/" + c.isd);
    const nlohmann::json isd = nlohmann::json::parse(in);
    CompareRotations(kernels, isd["instrument_pointing"], "instrument pointing", c.isd);
    CompareRotations(kernels, isd["body_rotation"], "body rotation", c.isd);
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

// A frame held constant outside its CK's coverage: refused when its segment turns (the Dawn
// spacecraft's attitude); the alignment of an instrument on its spacecraft, from the link
// between them only (no spacecraft attitude needed), when it does not (OSIRIS-REx MapCam's).
TEST(CkOrientation, HeldConstantFramesAndPartialChains) {
  const std::string dawn = testing::KernelSet("dawn_fc2_ceres_FC21A0038582");
  const std::string orex = testing::KernelSet("orex_mapcam_20190303T100344");
  SKIP_WITHOUT_KERNEL_SET(dawn);
  SKIP_WITHOUT_KERNEL_SET(orex);
  spice::KernelSet spacecraft = LoadSet(dawn);
  spacecraft.HoldFrameConstant(-203000);
  try {
    spacecraft.FrameFromJ2000(-203000, 0.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is held constant, but its CK segment"), std::string::npos)
        << e.what();
  }
  spice::KernelSet mapcam;
  for (const char* f : {"naif0012.tls",
                        "orx_v14.tf",
                        "orx_sclkscet_00065.tsc",
                        "orx_struct_mapcam_v01_0_sliced_-64361.xc",
                        "orx_struct_mapcam_v01_1_sliced_-64361.xc"})
    mapcam.Load(orex + "/" + f);
  const double inside = 604882849.4327942;  // the ISD's epoch, 2019-03-03, within the alignment CK
  const Eigen::Matrix3d aligned = mapcam.FrameFromFrame(-64361, -64000, inside);
  EXPECT_THROW(mapcam.FrameFromFrame(-64361, -64000, inside + 5e6), InputError);
  mapcam.HoldFrameConstant(-64361);
  const Eigen::Matrix3d held = mapcam.FrameFromFrame(-64361, -64000, inside + 5e6);
  EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(aligned * held.transpose())).angle(), 1e-15);
  EXPECT_NEAR(Eigen::AngleAxisd(aligned).angle(), 4.64e-3, 0.01e-3);
  // Through J2000 the spacecraft's attitude is needed, and these kernels do not have it.
  EXPECT_THROW(mapcam.FrameFromJ2000(-64361, inside), InputError);
}

}  // namespace
}  // namespace celestim::spice
