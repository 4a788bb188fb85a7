// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// SPK ephemerides (spice/spk.h, spice/ephemeris.h) against the ground truth of the shared data's
// ISDs (positions and velocities written by SPICE through USGS ALE): SPK types 1, 2, 3, 9 and 13,
// chained through barycentres, with and without light time and stellar aberration.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "spice/daf.h"
#include "spice/ephemeris.h"
#include "spice_test_support.h"

namespace celestim::spice {
namespace {

using testing::KernelSet;

Ephemeris LoadSpks(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".xsp") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  Ephemeris ephemeris;
  for (const std::string& file : files) ephemeris.Add(SpkSegments(ReadDaf(file)));
  return ephemeris;
}

Eigen::Vector3d Vector(const nlohmann::json& v) {
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

struct IsdCase {
  const char* set;
  const char* isd;
  int spacecraft, body;
  Aberration correction;
  bool observer_is_spacecraft;  // the ISD holds −(body seen from the spacecraft)
  double position_tolerance;    // relative
  double velocity_tolerance;    // relative
  // The body-fixed frame ALE asked SPICE for the state in before turning it to J2000 at the
  // image's epoch (testing::StateAsAleWritesIt), or nullptr where it asked for J2000.
  const char* isd_body_frame;
};

// The rule each ISD was written with (its instrument kernel's LIGHTTIME_CORRECTION and
// SWAP_OBSERVER_TARGET keywords, as ALE reads them).
const IsdCase kCases[] = {
    {"dawn_fc2_ceres_FC21A0038582",
     "dawnfc_isd.json",
     -203,
     2000001,
     Aberration::kLtS,
     false,
     1e-9,
     1e-9,
     nullptr},
    {"dawn_fc2_ceres_FC21A0038582",
     "dawnfc_isis_isd.json",
     -203,
     2000001,
     Aberration::kLtS,
     false,
     1e-9,
     1e-9,
     nullptr},
    {"hayabusa_amica_itokawa_st_2458542208",
     "hayabusaamica_isd.json",
     -130,
     2025143,
     Aberration::kNone,
     false,
     1e-9,
     1e-9,
     nullptr},
    {"kaguya_mi_MNA_2B2_01_04192S136E3573",
     "kaguyami_isis_isd.json",
     -131,
     301,
     Aberration::kLtS,
     false,
     1e-9,
     1e-9,
     nullptr},
    {"lro_nac_M103595705LE",
     "lrolroc_isd.json",
     -85,
     301,
     Aberration::kNone,
     false,
     1e-9,
     1e-9,
     nullptr},
    {"mro_ctx_B10_013341_1010",
     "ctx_isd.json",
     -74,
     499,
     Aberration::kLtS,
     false,
     1e-9,
     1e-9,
     nullptr},
    // 6 km from Bennu, whose ISD holds the state ALE asked for in IAU_BENNU: the J2000 vector
    // turned by Bennu's spin over the light time, 8.6e-9 of the range. The velocity, 2.8 cm/s,
    // agrees within 1e-13 km/s: the rounding of the barycentric velocities (30 km/s) it is the
    // difference of, and of the stellar aberration's rate.
    {"orex_mapcam_20190303T100344",
     "osirisrex_isd.json",
     -64,
     2101955,
     Aberration::kLtS,
     true,
     1e-9,
     1e-8,
     "IAU_BENNU"},
};

TEST(Ephemeris, ReproducesEveryIsdsSpacecraftAndSunVectors) {
  for (const IsdCase& c : kCases) {
    const std::string dir = KernelSet(c.set);
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not found (shared data absent)";
    SCOPED_TRACE(c.isd);
    const Ephemeris ephemeris = LoadSpks(dir);
    std::ifstream in(dir + "/" + c.isd);
    const nlohmann::json isd = nlohmann::json::parse(in);
    const nlohmann::json& position = isd["instrument_position"];
    double worst_position = 0, worst_velocity = 0;
    int epochs = 0;
    for (std::size_t i = 0; i < position["ephemeris_times"].size(); ++i) {
      const double et = position["ephemeris_times"][i];
      if (i > 1 && std::string(c.isd) == "lro_isis_isd.json") break;
      double light_time_s = 0;
      StateVector state =
          c.observer_is_spacecraft
              ? ephemeris.State(c.body, c.spacecraft, et, c.correction, &light_time_s)
              : ephemeris.State(c.spacecraft, c.body, et, c.correction, &light_time_s);
      if (c.observer_is_spacecraft) {
        state.position_km = -state.position_km;
        state.velocity_km_s = -state.velocity_km_s;
      }
      if (c.isd_body_frame) {
        state = testing::StateAsAleWritesIt(dir, c.isd_body_frame, et, light_time_s, state);
      }
      const Eigen::Vector3d p = Vector(position["positions"][i]),
                            v = Vector(position["velocities"][i]);
      worst_position = std::max(worst_position, (state.position_km - p).norm() / p.norm());
      worst_velocity = std::max(worst_velocity, (state.velocity_km_s - v).norm() / v.norm());
      ++epochs;
    }
    const nlohmann::json& sun = isd["sun_position"];
    double worst_sun = 0;
    for (std::size_t i = 0; i < sun["ephemeris_times"].size(); ++i) {
      const StateVector state =
          ephemeris.State(10, c.body, sun["ephemeris_times"][i], Aberration::kLtS);
      const Eigen::Vector3d p = Vector(sun["positions"][i]);
      worst_sun = std::max(worst_sun, (state.position_km - p).norm() / p.norm());
    }
    std::printf("%-24s %3d epochs: spacecraft position %.1e, velocity %.1e; Sun %.1e (relative)\n",
                c.isd,
                epochs,
                worst_position,
                worst_velocity,
                worst_sun);
    EXPECT_LT(worst_position, c.position_tolerance);
    EXPECT_LT(worst_velocity, c.velocity_tolerance);
    EXPECT_LT(worst_sun, 1e-12);
  }
}

TEST(Ephemeris, NoCoverageNamesTheBodyTheTimeAndTheCoverage) {
  const std::string dir = KernelSet("dawn_fc2_ceres_FC21A0038582");
  SKIP_WITHOUT_KERNEL_SET(dir);
  const Ephemeris ephemeris = LoadSpks(dir);
  try {
    ephemeris.State(-203, 2000001, 0.0, Aberration::kNone);
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("body -203 at ET 0.000000"), std::string::npos) << message;
    EXPECT_NE(message.find("coverage [488001146."), std::string::npos) << message;
    EXPECT_NE(message.find("FC21A0038582_15170161546F6F_0.xsp"), std::string::npos) << message;
  }
}

TEST(Ephemeris, LaterSegmentsTakePriority) {
  // Two one-record type-2 segments for the same body and time: the one loaded last is used.
  const auto segment = [](double x_km) {
    SpkSegment s;
    s.file = "test";
    s.name = "constant";
    s.target = 5;
    s.center = 0;
    s.frame = 1;
    s.type = 2;
    s.start_et = -100;
    s.stop_et = 100;
    s.data = {0.0, 100.0, x_km, 0.0, 1.0, 0.0, 2.0, 0.0, -100.0, 200.0, 8.0, 1.0};
    return s;
  };
  Ephemeris ephemeris;
  ephemeris.Add({segment(10.0)});
  ephemeris.Add({segment(20.0)});
  const StateVector state = ephemeris.SsbState(5, 50.0);
  EXPECT_DOUBLE_EQ(state.position_km.x(), 20.0);
  EXPECT_DOUBLE_EQ(state.position_km.y(), 1.0);
  EXPECT_DOUBLE_EQ(state.position_km.z(), 2.0);
}

TEST(Ephemeris, UnsupportedAndCorruptSegmentsNameTheFileSegmentAndType) {
  SpkSegment s;
  s.file = "odd.bsp";
  s.name = "odd";
  s.target = -999;
  s.type = 17;
  s.start_et = -1;
  s.stop_et = 1;
  s.data = {1, 2, 3};
  const auto message = [&] {
    try {
      s.Evaluate(0.0);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(),
            "odd.bsp: SPK segment 'odd' (body -999, type 17): SPK type 17 is not supported");
  s.type = 2;  // a type-2 trailer that does not match the data
  s.data = {0.0, 100.0, 1.0, 2.0, 3.0, -100.0, 200.0, 5.0, 7.0};
  EXPECT_NE(message().find("record size and count do not match its length"), std::string::npos)
      << message();
  s.type = 13;
  s.data = {1, 2, 3, 4, 5, 6, 0.0, 3.0, 1.0};  // one state, a window of 4
  EXPECT_NE(message().find("a window of 4 states over 1"), std::string::npos) << message();
}

// Types 8 and 12 (equally spaced states, Lagrange and Hermite windows) against a cubic
// trajectory they must reproduce exactly: type 8 with 4-state windows fits a cubic's positions
// and velocities (each a polynomial of degree ≤ 3); type 12 with 2-state Hermite windows fits a
// cubic position from its values and derivatives. Each equals type 9 / 13 on the same epochs.
TEST(Ephemeris, EquallySpacedTypesEightAndTwelveReproduceACubic) {
  const auto position = [](double t, int axis) {
    return 100.0 * (axis + 1) + 3.0 * t - 0.02 * (axis + 2) * t * t + 1e-4 * t * t * t;
  };
  const auto velocity = [](double t, int axis) {
    return 3.0 - 0.04 * (axis + 2) * t + 3e-4 * t * t;
  };
  const double begin = -50.0, step = 10.0;
  const int n = 11;
  const auto segment = [&](int type, int window) {
    SpkSegment s;
    s.file = "test";
    s.name = "cubic";
    s.target = 7;
    s.frame = 1;
    s.type = type;
    s.start_et = begin;
    s.stop_et = begin + (n - 1) * step;
    for (int k = 0; k < n; ++k) {
      const double t = begin + k * step;
      for (int axis = 0; axis < 3; ++axis) s.data.push_back(position(t, axis));
      for (int axis = 0; axis < 3; ++axis) s.data.push_back(velocity(t, axis));
    }
    if (type == 9 || type == 13) {
      for (int k = 0; k < n; ++k) s.data.push_back(begin + k * step);
      s.data.push_back(window - 1);
      s.data.push_back(n);
    } else {
      s.data.insert(s.data.end(), {begin, step, double(window - 1), double(n)});
    }
    return s;
  };
  const SpkSegment lagrange = segment(8, 4), hermite = segment(12, 2);
  const SpkSegment lagrange9 = segment(9, 4), hermite13 = segment(13, 2);
  for (double t : {-50.0, -43.3, -5.0, 0.0, 17.5, 49.999, 50.0}) {
    const StateVector a = lagrange.Evaluate(t), b = hermite.Evaluate(t);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(a.position_km[axis], position(t, axis), 1e-9) << t;
      EXPECT_NEAR(a.velocity_km_s[axis], velocity(t, axis), 1e-12) << t;
      EXPECT_NEAR(b.position_km[axis], position(t, axis), 1e-9) << t;
      EXPECT_NEAR(b.velocity_km_s[axis], velocity(t, axis), 1e-11) << t;
    }
    EXPECT_LT((a.position_km - lagrange9.Evaluate(t).position_km).norm(), 1e-12) << t;
    EXPECT_LT((b.position_km - hermite13.Evaluate(t).position_km).norm(), 1e-12) << t;
  }
  SpkSegment bad = segment(8, 4);
  bad.data.pop_back();
  bad.data.push_back(12.0);  // 12 states claimed, 11 stored
  EXPECT_THROW(bad.Evaluate(0.0), InputError);
}

// Type 14 (Chebyshev over unequal intervals, a DAF generic segment) laid out as SPICE's SPKW14
// writes it: constants [NCOEFF], packets [MID, RADIUS, 6 × NCOEFF coefficients], reference epochs
// (interval starts), then the 17 meta items. Two intervals of 40 s and 100 s, each a quadratic in
// its own scaled time T0 = 1, T1 = x, T2 = 2x² − 1: the state at any time is known exactly.
TEST(Ephemeris, TypeFourteenReadsItsGenericSegment) {
  const int ncoeff = 3;
  std::vector<double> d = {double(ncoeff)};  // constants, base 0
  const double starts[] = {0.0, 40.0}, lengths[] = {40.0, 100.0};
  const auto coefficient = [](int packet, int component, int k) {
    return 10.0 * packet + component + 0.5 * k + 1.0;
  };
  const std::int64_t pktbas = static_cast<std::int64_t>(d.size());
  for (int p = 0; p < 2; ++p) {
    d.push_back(starts[p] + 0.5 * lengths[p]);
    d.push_back(0.5 * lengths[p]);
    for (int c = 0; c < 6; ++c) {
      for (int k = 0; k < ncoeff; ++k) d.push_back(coefficient(p, c, k));
    }
  }
  const std::int64_t refbas = static_cast<std::int64_t>(d.size());
  d.push_back(starts[0]);
  d.push_back(starts[1]);
  const std::int64_t rdrbas = static_cast<std::int64_t>(d.size());
  const double meta[17] = {0,
                           1,
                           double(rdrbas),
                           0,
                           3,
                           double(refbas),
                           2,
                           double(rdrbas),
                           0,
                           0,
                           double(pktbas),
                           2,
                           double(rdrbas),
                           0,
                           2.0 + 6 * ncoeff,
                           0,
                           17};
  d.insert(d.end(), meta, meta + 17);
  SpkSegment s;
  s.file = "test";
  s.name = "type 14";
  s.target = 8;
  s.frame = 1;
  s.type = 14;
  s.start_et = 0;
  s.stop_et = 140;
  s.data = d;
  const auto expected = [&](double et, int component) {
    const int p = et < 40.0 ? 0 : 1;
    const double x = (et - (starts[p] + 0.5 * lengths[p])) / (0.5 * lengths[p]);
    return coefficient(p, component, 0) + coefficient(p, component, 1) * x +
           coefficient(p, component, 2) * (2 * x * x - 1);
  };
  for (double et : {0.0, 13.0, 39.999, 40.0, 77.7, 140.0}) {
    const StateVector state = s.Evaluate(et);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(state.position_km[axis], expected(et, axis), 1e-12) << et;
      EXPECT_NEAR(state.velocity_km_s[axis], expected(et, axis + 3), 1e-12) << et;
    }
  }
  // Meta data that points outside the segment is refused, naming it.
  s.data[s.data.size() - 7] = 1e6;  // PKTBAS
  try {
    s.Evaluate(10.0);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("type 14"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim::spice
