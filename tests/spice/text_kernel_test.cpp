// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// Text kernels (spice/text_kernel.h) and leap seconds (spice/time.h): parsing, @dates, errors
// with line numbers, UTC → TDB against SPICE's published values, leap-second edges.

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "spice/text_kernel.h"
#include "spice/time.h"
#include "spice_test_support.h"

namespace celestim::spice {
namespace {

const char* kLeapSeconds = R"(KPL/LSK
Comment text outside data is ignored: DELTET/K = 99
\begindata
DELTET/DELTA_T_A       =   32.184
DELTET/K               =    1.657D-3
DELTET/EB              =    1.671D-2
DELTET/M               = (  6.239996D0   1.99096871D-7 )
DELTET/DELTA_AT        = ( 10,   @1972-JAN-1
                           32,   @1999-JAN-1
                           33,   @2006-JAN-1
                           34,   @2009-JAN-1
                           35,   @2012-JUL-1
                           36,   @2015-JUL-1
                           37,   @2017-JAN-1 )
\begintext
)";

TEST(TextKernel, ReadsNumbersStringsDatesAndAppends) {
  KernelPool pool;
  pool.LoadText(kLeapSeconds, "lsk");
  pool.LoadText(R"(\begindata
NAME = 'it''s'
LIST = ( 'a', 'b' )
LIST += 'c'
FRAME_-203126_NAME = 'DAWN_FC2_FILTER_6'
X = -1.5E+03
\begintext
)",
                "other");
  EXPECT_DOUBLE_EQ(*pool.Number("DELTET/K"), 1.657e-3);
  EXPECT_DOUBLE_EQ(*pool.Number("DELTET/M", 1), 1.99096871e-7);
  EXPECT_EQ(pool.Numbers("DELTET/DELTA_AT").size(), 14u);
  // @1972-JAN-1: 28 years minus 7 leap days... as calendar seconds past J2000 (no leap seconds).
  EXPECT_DOUBLE_EQ(pool.Numbers("DELTET/DELTA_AT")[1], -883656000.0);
  EXPECT_EQ(*pool.String("NAME"), "it's");
  EXPECT_EQ(pool.Strings("LIST"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(*pool.String("FRAME_-203126_NAME"), "DAWN_FC2_FILTER_6");
  EXPECT_DOUBLE_EQ(*pool.Number("X"), -1500.0);
  EXPECT_FALSE(pool.Has("DELTET/K = 99"));
}

TEST(TextKernel, ErrorsNameTheKernelAndLine) {
  KernelPool pool;
  const auto message = [&](const std::string& text) {
    try {
      pool.LoadText(text, "bad.tk");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("\\begindata\nA = ( 1 2\n"), "bad.tk:2: A: the list is not closed with ')'");
  EXPECT_EQ(message("\\begindata\n\nB = 1.5Q\n"), "bad.tk:3: B: '1.5Q' is not a number");
  EXPECT_EQ(message("\\begindata\nC = 'open\n"), "bad.tk:2: C: a string is not closed");
  EXPECT_EQ(message("\\begindata\nD = ( 1 'x' )\n"), "bad.tk:2: D mixes numbers and strings");
  EXPECT_NE(message("\\begindata\nE = @2015-13-40\n").find("cannot read the date"),
            std::string::npos);
  EXPECT_FALSE(pool.Has("A"));  // nothing of a refused kernel is kept
}

TEST(CalendarDates, FormsSpiceAndPdsLabelsWrite) {
  EXPECT_DOUBLE_EQ(CalendarSecondsPastJ2000("2000-01-01T12:00:00", "t"), 0.0);
  EXPECT_DOUBLE_EQ(CalendarSecondsPastJ2000("2000-JAN-01 12:00:00", "t"), 0.0);
  EXPECT_DOUBLE_EQ(CalendarSecondsPastJ2000("2000-01-01", "t"), -43200.0);
  // Day of year (PDS): 2015-170 is 19 June.
  EXPECT_DOUBLE_EQ(CalendarSecondsPastJ2000("2015-170T16:15:46.345", "t"),
                   CalendarSecondsPastJ2000("2015-06-19T16:15:46.345", "t"));
  EXPECT_DOUBLE_EQ(CalendarSecondsPastJ2000("2018-OCT-01/01:15:03.00", "t"),
                   CalendarSecondsPastJ2000("2018-10-01T01:15:03", "t"));
  EXPECT_DOUBLE_EQ(
      CalendarSecondsPastJ2000("2004-03-01", "t") - CalendarSecondsPastJ2000("2004-02-28", "t"),
      2 * 86400.0);  // 2004 is a leap year
}

LeapSeconds Lsk() {
  KernelPool pool;
  pool.LoadText(kLeapSeconds, "lsk");
  return LeapSeconds::FromPool(pool);
}

TEST(LeapSeconds, EphemerisTimeMatchesSpice) {
  const LeapSeconds lsk = Lsk();
  // SPICE str2et("2000-01-01T12:00:00") = 64.18392728473108 s; ET 0 is 11:58:55.816 UTC.
  EXPECT_NEAR(lsk.EtFromUtc("2000-01-01T12:00:00"), 64.18392728473108, 1e-9);
  EXPECT_NEAR(lsk.EtFromUtc("2000-01-01T11:58:55.816"), 0.0, 1e-3);
  // The periodic term stays within ±1.7 ms.
  for (double tt = -1e9; tt < 1e9; tt += 1.23e7) EXPECT_LE(std::abs(lsk.TdbMinusTt(tt)), 1.658e-3);
}

TEST(LeapSeconds, SecondsAroundALeapSecondAreOneSecondApart) {
  const LeapSeconds lsk = Lsk();
  const double before = lsk.EtFromUtc("2016-12-31T23:59:59");
  const double leap = lsk.EtFromUtc("2016-12-31T23:59:60");
  const double after = lsk.EtFromUtc("2017-01-01T00:00:00");
  EXPECT_NEAR(leap - before, 1.0, 1e-9);
  EXPECT_NEAR(after - leap, 1.0, 1e-9);
  EXPECT_NEAR(lsk.EtFromUtc("2016-12-31T23:59:60.5") - before, 1.5, 1e-9);
  // No leap second at the end of 2017-06-30: second 60 is refused.
  EXPECT_THROW(lsk.EtFromUtc("2017-06-30T23:59:60"), InputError);
  // And back: the leap second reads :60.
  EXPECT_EQ(lsk.UtcFromEt(leap + 0.25, 3), "2016-12-31T23:59:60.250");
  EXPECT_EQ(lsk.UtcFromEt(after, 3), "2017-01-01T00:00:00.000");
  EXPECT_EQ(lsk.UtcFromEt(lsk.EtFromUtc("2015-06-19T16:15:47.245"), 6),
            "2015-06-19T16:15:47.245000");
}

TEST(LeapSeconds, MissingVariablesAreNamed) {
  KernelPool pool;
  pool.LoadText("\\begindata\nDELTET/DELTA_T_A = 32.184\n", "partial.tls");
  try {
    LeapSeconds::FromPool(pool);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("DELTET/K"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace celestim::spice
