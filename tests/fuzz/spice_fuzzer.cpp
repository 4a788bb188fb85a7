// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

// SPICE kernels: text kernels (the pool, then leap seconds and a spacecraft clock read from it),
// and DAF files in either form (then every SPK or CK segment evaluated across its coverage),
// chosen by the first byte.

#include <cmath>

#include "spice/ck.h"
#include "spice/daf.h"
#include "spice/sclk.h"
#include "spice/spk.h"
#include "spice/text_kernel.h"
#include "spice/time.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace celestim;
  using namespace celestim::spice;
  const fuzz::Choice choice = fuzz::Choose(data, size, 2);
  return fuzz::ExpectOnlyInputErrors([&] {
    if (choice.which == 0) {
      KernelPool pool;
      pool.LoadText(fuzz::Text(choice.rest), "fuzz.tk");
      const LeapSeconds leap_seconds = LeapSeconds::FromPool(pool);
      leap_seconds.EtFromUtc("2016-12-31T23:59:60.5");
      leap_seconds.UtcFromEt(leap_seconds.EtFromUtc("2009-06-01T00:38:16.057"));
      const SpacecraftClock clock = SpacecraftClock::FromPool(pool, -5, leap_seconds);
      clock.TicksFromEt(clock.EtFromTicks(clock.TicksFromString("1/123:45")));
      return;
    }
    const std::string path = fuzz::WriteScratchFile(choice.rest, ".bsp");
    const DafFile file = ReadDaf(path);
    if (file.kind == "SPK") {
      for (const SpkSegment& segment : SpkSegments(file)) {
        for (const double f : {0.0, 0.37, 1.0}) {
          const double et = segment.start_et + f * (segment.stop_et - segment.start_et);
          if (std::isfinite(et)) segment.Evaluate(et);
        }
      }
    } else if (file.kind == "CK") {
      for (const CkSegment& segment : CkSegments(file)) {
        for (const double f : {0.0, 0.37, 1.0}) {
          const double ticks = segment.start_ticks + f * (segment.stop_ticks - segment.start_ticks);
          if (std::isfinite(ticks)) segment.Rotation(ticks);
        }
      }
    }
  });
}
