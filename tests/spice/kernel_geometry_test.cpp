// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Geometry from kernels (spice/kernel_geometry.h): the Dawn and OSIRIS-REx frames' poses against
// their ISDs, spans of times, and errors naming the file and field.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "spice/ck.h"
#include "spice/kernel_geometry.h"
#include "spice_test_support.h"

namespace celestim::spice {
namespace {

using testing::KernelSet;
using testing::ScratchDir;

Eigen::Vector3d Vector(const nlohmann::json& v) {
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

nlohmann::json ReadIsd(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// Every kernel of a set's folder (the generic PCK first), as a list for the geometry file.
nlohmann::json KernelList(const std::string& dir) { return KernelFilesIn(dir); }

TEST(KernelGeometry, DawnAndOsirisRexFramesMatchTheirIsds) {
  struct Case {
    const char* set;
    const char* isd;
    const char* observer;
    const char* camera_frame;
    const char* body;
    const char* body_frame;
    double position_tolerance;  // relative to the range
    bool isd_in_body_frame;     // ALE asked SPICE for the state in body_frame
  };
  // The ISD of OSIRIS-REx holds −(Bennu seen from the spacecraft), as the scene does. Dawn's holds
  // the spacecraft seen from Ceres: swapping observer and target turns the stellar aberration
  // (v/c ≈ 6e-5 at Ceres' 18 km/s) the other way, up to 2 v/c ≈ 1.2e-4 of the range.
  const Case cases[] = {{"dawn_fc2_ceres_FC21A0038582",
                         "dawnfc_isd.json",
                         "DAWN",
                         "DAWN_FC2",
                         "CERES",
                         "CERES_FIXED",
                         1.2e-4,
                         false},
                        {"orex_mapcam_20190303T100344",
                         "osirisrex_isd.json",
                         "OSIRIS-REX",
                         "ORX_OCAMS_MAPCAM",
                         "BENNU",
                         "IAU_BENNU",
                         1e-9,
                         true}};
  for (const Case& c : cases) {
    const std::string dir = KernelSet(c.set);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
    SCOPED_TRACE(c.isd);
    const nlohmann::json isd = ReadIsd(dir + "/" + c.isd);
    const double et = isd["instrument_position"]["ephemeris_times"][0];
    char time[64];
    std::snprintf(time, sizeof(time), "ET %.9f", et);
    const nlohmann::json file = {{"kernels", KernelList(dir)},
                                 {"times", {time}},
                                 {"observer", c.observer},
                                 {"camera_frame", c.camera_frame},
                                 {"bodies", {{{"body", c.body}, {"frame", c.body_frame}}}}};
    const GeometryDesc geometry = GeometryFromKernels(file, "kernels.json");
    ASSERT_EQ(geometry.samples.size(), 1u);
    const GeometrySample& s = geometry.samples[0];
    EXPECT_EQ(s.bodies[0].position_m, Eigen::Vector3d::Zero());
    // The camera relative to the body: the ISD's instrument position (km).
    const Eigen::Vector3d truth = 1000.0 * Vector(isd["instrument_position"]["positions"][0]);
    Eigen::Vector3d camera = s.camera.position_m - s.bodies[0].position_m;
    if (c.isd_in_body_frame) {
      StateVector state;
      state.position_km = camera / 1000.0;
      const double light_time_s = state.position_km.norm() / kSpeedOfLight_km_s;
      camera = 1000.0 *
               testing::StateAsAleWritesIt(dir, c.body_frame, et, light_time_s, state).position_km;
    }
    EXPECT_LT((camera - truth).norm() / truth.norm(), c.position_tolerance);
    // Camera axes: the ISD's pointing of the camera frame (frame → J2000 in the scene).
    std::vector<double> q = isd["instrument_pointing"]["quaternions"][0];
    const Eigen::Matrix3d camera_from_j2000 = RotationFromSpiceQuaternion(q.data());
    EXPECT_LT(
        Eigen::AngleAxisd(s.camera.orientation.toRotationMatrix() * camera_from_j2000).angle(),
        1e-9);
    // The body at the light-time-corrected epoch: within its rotation over the light time of the
    // ISD's, which is taken at the image's epoch.
    std::vector<double> b = isd["body_rotation"]["quaternions"][0];
    const Eigen::Vector3d spin = Vector(isd["body_rotation"]["angular_velocities"][0]);
    const double light_time_s = truth.norm() / 1000.0 / 299792.458;
    EXPECT_LT(Eigen::AngleAxisd(s.bodies[0].orientation.toRotationMatrix() *
                                RotationFromSpiceQuaternion(b.data()))
                  .angle(),
              spin.norm() * light_time_s * 1.01 + 1e-9);
    // The Sun where the body sees it.
    const Eigen::Vector3d sun = 1000.0 * Vector(isd["sun_position"]["positions"][0]);
    EXPECT_LT((*s.sun.position_m - sun).norm() / sun.norm(), 1e-12);
  }
}

TEST(KernelGeometry, ASpanGivesOneSamplePerStepAndErrorsNameTheField) {
  const std::string dir = KernelSet("dawn_fc2_ceres_FC21A0038582");
  SKIP_WITHOUT_KERNEL_SET(dir);
  nlohmann::json file = {
      {"kernels", KernelList(dir)},
      {"span", {{"start", "ET 488002610"}, {"stop", "ET 488002620"}, {"step_s", 2.5}}},
      {"observer", "DAWN"},
      {"camera_frame", "DAWN_FC2"},
      {"bodies", {{{"body", "CERES"}, {"frame", "CERES_FIXED"}}}}};
  EXPECT_EQ(GeometryFromKernels(file, "span.json").samples.size(), 5u);
  const auto message = [&](nlohmann::json f) {
    try {
      GeometryFromKernels(f, "span.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json bad = file;
  bad["bodies"][0]["body"] = "VULCAN";
  EXPECT_NE(message(bad).find("span.json: /bodies/0/body: no body named 'VULCAN'"),
            std::string::npos)
      << message(bad);
  bad = file;
  bad["camera_frame"] = "NO_SUCH_FRAME";
  EXPECT_NE(message(bad).find("span.json: /camera_frame: no frame named 'NO_SUCH_FRAME'"),
            std::string::npos)
      << message(bad);
  bad = file;
  bad["span"]["stop"] = "ET 488009999";
  EXPECT_NE(message(bad).find("no SPK segment gives body"), std::string::npos) << message(bad);
  bad = file;
  bad["kernels"].push_back("missing.bsp");
  EXPECT_NE(message(bad).find("/kernels/"), std::string::npos) << message(bad);
  EXPECT_NE(message(bad).find("missing.bsp: no such kernel file"), std::string::npos)
      << message(bad);
  bad = file;
  bad["times"] = {"ET 0"};
  EXPECT_NE(message(bad).find("give either \"times\" or \"span\""), std::string::npos)
      << message(bad);
}

}  // namespace
}  // namespace celestim::spice
