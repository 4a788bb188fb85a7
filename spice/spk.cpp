// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/spk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "core/errors.h"

namespace celestim::spice {
namespace {

[[noreturn]] void Corrupt(const SpkSegment& s, const std::string& problem) {
  throw InputError(s.file + ": SPK segment '" + s.name + "' (body " + std::to_string(s.target) +
                   ", type " + std::to_string(s.type) + "): " + problem);
}

// Σ c_k T_k(x) and its derivative in x, by Clenshaw's recurrence, making its additions in the
// order SPICE's CHBINT makes them. Bodies 1.5e8 km from the barycentre round at 3e-8 km, and a
// spacecraft's state is a difference of such states: evaluated in SPICE's order, the ISDs'
// positions agree within 1e-15 (Dawn, OSIRIS-REx) to 1e-12 (Kaguya, CTX) relative; a forward sum
// of c_k T_k(x) left 3e-11 to 3e-9.
void Chebyshev(const double* c, int n, double x, double& value, double& derivative) {
  const double x2 = 2.0 * x;
  double w0 = 0, w1 = 0, dw0 = 0, dw1 = 0;
  for (int j = n - 1; j > 0; --j) {
    const double w2 = w1;
    w1 = w0;
    w0 = c[j] + (x2 * w1 - w2);
    const double dw2 = dw1;
    dw1 = dw0;
    dw0 = w1 * 2.0 + dw1 * x2 - dw2;
  }
  value = n > 0 ? c[0] + (x * w0 - w1) : 0.0;
  derivative = w0 + x * dw0 - dw1;
}

// Types 2 and 3: fixed-length records [MID, RADIUS, coefficients], trailer INIT, INTLEN, RSIZE, N.
StateVector EvaluateChebyshev(const SpkSegment& s, double et) {
  const std::vector<double>& d = s.data;
  if (d.size() < 4) Corrupt(s, "shorter than its trailer");
  const double init = d[d.size() - 4], intlen = d[d.size() - 3];
  const double rsize_d = d[d.size() - 2], n_d = d[d.size() - 1];
  const int components = s.type == 2 ? 3 : 6;
  if (!(rsize_d >= 2 + components && rsize_d < 1e6 && n_d >= 1 && intlen > 0) ||
      static_cast<double>(d.size()) != rsize_d * n_d + 4) {
    Corrupt(s, "record size and count do not match its length");
  }
  const auto rsize = static_cast<std::size_t>(rsize_d);
  const int coefficients = static_cast<int>((rsize - 2) / components);
  if (static_cast<std::size_t>(coefficients * components) + 2 != rsize) {
    Corrupt(s,
            "record size " + std::to_string(rsize) + " is not 2 + a multiple of " +
                std::to_string(components));
  }
  const double index_d = std::floor((et - init) / intlen);
  if (!std::isfinite(index_d)) Corrupt(s, "its trailer is not finite");
  const std::size_t index = static_cast<std::size_t>(std::clamp(index_d, 0.0, n_d - 1));
  const double* record = d.data() + index * rsize;
  const double mid = record[0], radius = record[1];
  if (!(radius > 0)) Corrupt(s, "a record has radius " + std::to_string(radius));
  const double x = (et - mid) / radius;
  StateVector state;
  for (int axis = 0; axis < 3; ++axis) {
    double value = 0, derivative = 0;
    Chebyshev(record + 2 + axis * coefficients, coefficients, x, value, derivative);
    state.position_km[axis] = value;
    if (s.type == 2) {
      state.velocity_km_s[axis] = derivative / radius;
    } else {
      double velocity = 0, unused = 0;
      Chebyshev(record + 2 + (axis + 3) * coefficients, coefficients, x, velocity, unused);
      state.velocity_km_s[axis] = velocity;
    }
  }
  return state;
}

// Type 1 (and 21): modified difference arrays, NAIF's SPKE01 algorithm. Records of 71 doubles
// (21: 4·MAXDIM + 11), then the records' final epochs, a directory of every 100th, and N.
StateVector EvaluateDifferenceLine(const SpkSegment& s, double et) {
  const std::vector<double>& d = s.data;
  if (d.empty()) Corrupt(s, "empty");
  int maxdim = 15;
  std::size_t count_at = d.size() - 1;
  if (s.type == 21) {
    if (d.size() < 2) Corrupt(s, "shorter than its trailer");
    maxdim = static_cast<int>(d[d.size() - 2]);
    if (maxdim < 1 || maxdim > 25)
      Corrupt(s, "MAXDIM " + std::to_string(maxdim) + " is outside 1 … 25");
  }
  const std::size_t record_size = 4 * static_cast<std::size_t>(maxdim) + 11;
  const double n_d = d[count_at];
  if (!(n_d >= 1 && n_d < 1e8)) Corrupt(s, "record count " + std::to_string(n_d));
  const auto n = static_cast<std::size_t>(n_d);
  const std::size_t trailer = s.type == 21 ? 2 : 1;
  if (d.size() != n * record_size + n + (n / 100) + trailer) {
    Corrupt(s, "its length does not match " + std::to_string(n) + " records");
  }
  const double* epochs = d.data() + n * record_size;
  const std::size_t index = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
      std::lower_bound(epochs, epochs + n, et) - epochs, static_cast<std::ptrdiff_t>(n) - 1));
  const double* r = d.data() + index * record_size;
  const double tl = r[0];
  const double* g = r + 1;                  // stepsize function, maxdim values
  const double* ref = r + 1 + maxdim;       // x, vx, y, vy, z, vz
  const double* dt = r + 7 + maxdim;        // difference table, maxdim per axis
  const double* tail = r + 7 + 4 * maxdim;  // kqmax1, kq[3]
  const int kqmax1 = static_cast<int>(tail[0]);
  const int kq[3] = {
      static_cast<int>(tail[1]), static_cast<int>(tail[2]), static_cast<int>(tail[3])};
  if (kqmax1 < 2 || kqmax1 > maxdim + 1) Corrupt(s, "KQMAX1 " + std::to_string(kqmax1));
  for (const int k : kq) {
    if (k < 0 || k > maxdim) Corrupt(s, "a difference-table order of " + std::to_string(k));
  }
  const double delta = et - tl;
  // 1-based arrays as in SPKE01.
  std::vector<double> fc(static_cast<std::size_t>(maxdim) + 2, 0.0),
      wc(static_cast<std::size_t>(maxdim) + 2, 0.0), w(static_cast<std::size_t>(maxdim) + 5, 0.0);
  double tp = delta;
  const int mq2 = kqmax1 - 2;
  int ks = kqmax1 - 1;
  fc[1] = 1.0;
  for (int j = 1; j <= mq2; ++j) {
    if (g[j - 1] == 0) Corrupt(s, "a zero stepsize");
    fc[j + 1] = tp / g[j - 1];
    wc[j] = delta / g[j - 1];
    tp = delta + g[j - 1];
  }
  for (int j = 1; j <= kqmax1; ++j) w[j] = 1.0 / j;
  int jx = 0, ks1 = ks - 1;
  while (ks >= 2) {
    ++jx;
    for (int j = 1; j <= jx; ++j) w[j + ks] = fc[j + 1] * w[j + ks1] - wc[j] * w[j + ks];
    ks = ks1;
    --ks1;
  }
  StateVector state;
  for (int axis = 0; axis < 3; ++axis) {
    double sum = 0;
    for (int j = kq[axis]; j >= 1; --j) sum += dt[axis * maxdim + j - 1] * w[j + ks];
    state.position_km[axis] = ref[2 * axis] + delta * (ref[2 * axis + 1] + delta * sum);
  }
  for (int j = 1; j <= jx; ++j) w[j + ks] = fc[j + 1] * w[j + ks1] - wc[j] * w[j + ks];
  --ks;
  for (int axis = 0; axis < 3; ++axis) {
    double sum = 0;
    for (int j = kq[axis]; j >= 1; --j) sum += dt[axis * maxdim + j - 1] * w[j + ks];
    state.velocity_km_s[axis] = ref[2 * axis + 1] + delta * sum;
  }
  return state;
}

// Types 9 and 13: N states, N epochs, a directory of every 100th, then P and N (type 9: P is the
// Lagrange degree, the window P + 1; type 13: the Hermite window is P + 1). The window holds the
// epochs around `et`: for an even size W, W/2 on each side; for an odd one, centred on the
// nearest epoch; both moved inside the segment at its ends.
std::size_t WindowStart(const double* epochs, std::size_t n, double et, std::size_t window) {
  const auto below = static_cast<std::size_t>(std::lower_bound(epochs, epochs + n, et) - epochs);
  std::ptrdiff_t first = 0;
  if (window % 2 == 0) {
    first = static_cast<std::ptrdiff_t>(below) - static_cast<std::ptrdiff_t>(window / 2);
  } else {
    std::size_t nearest = below;
    if (nearest >= n || (nearest > 0 && et - epochs[nearest - 1] <= epochs[nearest] - et)) {
      nearest = nearest > 0 ? nearest - 1 : 0;
    }
    first = static_cast<std::ptrdiff_t>(nearest) - static_cast<std::ptrdiff_t>((window - 1) / 2);
  }
  return static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(first, 0, static_cast<std::ptrdiff_t>(n - window)));
}

// Lagrange value at x through (xs, ys), Neville's scheme.
double Lagrange(
    const double* xs, const double* ys, std::size_t stride, std::size_t count, double x) {
  double p[32] = {};
  for (std::size_t i = 0; i < count; ++i) p[i] = ys[i * stride];
  for (std::size_t level = 1; level < count; ++level) {
    for (std::size_t i = 0; i + level < count; ++i) {
      p[i] = ((x - xs[i + level]) * p[i] + (xs[i] - x) * p[i + 1]) / (xs[i] - xs[i + level]);
    }
  }
  return p[0];
}

// Hermite value and derivative at x through positions and velocities at xs (divided differences
// on doubled nodes, Newton form).
void Hermite(const double* xs,
             const double* f,
             const double* df,
             std::size_t stride,
             std::size_t count,
             double x,
             double& value,
             double& derivative) {
  double z[64] = {}, column[64] = {}, coefficients[64] = {};
  const std::size_t m = 2 * count;
  for (std::size_t i = 0; i < count; ++i) {
    z[2 * i] = z[2 * i + 1] = xs[i];
    column[2 * i] = column[2 * i + 1] = f[i * stride];
  }
  coefficients[0] = column[0];
  for (std::size_t level = 1; level < m; ++level) {
    for (std::size_t i = 0; i + level < m; ++i) {
      column[i] = z[i + level] == z[i] ? df[(i / 2) * stride]
                                       : (column[i + 1] - column[i]) / (z[i + level] - z[i]);
    }
    coefficients[level] = column[0];
  }
  value = coefficients[m - 1];
  derivative = 0;
  for (std::size_t k = m - 1; k-- > 0;) {
    derivative = derivative * (x - z[k]) + value;
    value = value * (x - z[k]) + coefficients[k];
  }
}

// The state at `et` from `window` states (6 values each) at `epochs`: Lagrange interpolation of
// positions and velocities separately (types 8, 9), or Hermite on positions and velocities
// (types 12, 13).
StateVector StateInWindow(
    const double* epochs, const double* states, std::size_t window, double et, bool lagrange) {
  StateVector state;
  for (int axis = 0; axis < 3; ++axis) {
    const double* p = states + axis;
    if (lagrange) {
      state.position_km[axis] = Lagrange(epochs, p, 6, window, et);
      state.velocity_km_s[axis] = Lagrange(epochs, p + 3, 6, window, et);
    } else {
      Hermite(epochs, p, p + 3, 6, window, et, state.position_km[axis], state.velocity_km_s[axis]);
    }
  }
  return state;
}

StateVector EvaluateInterpolated(const SpkSegment& s, double et) {
  const std::vector<double>& d = s.data;
  if (d.size() < 2) Corrupt(s, "shorter than its trailer");
  const double n_d = d[d.size() - 1], p_d = d[d.size() - 2];
  if (!(n_d >= 1 && n_d < 1e8)) Corrupt(s, "state count " + std::to_string(n_d));
  const auto n = static_cast<std::size_t>(n_d);
  if (!(p_d >= 0 && p_d + 1 <= n_d && p_d < 27)) {
    char text[96];
    std::snprintf(text, sizeof(text), "a window of %.17g states over %zu", p_d + 1, n);
    Corrupt(s, text);
  }
  const auto window = static_cast<std::size_t>(p_d) + 1;
  if (d.size() != 7 * n + (n - 1) / 100 + 2)
    Corrupt(s, "its length does not match " + std::to_string(n) + " states");
  const double* states = d.data();
  const double* epochs = d.data() + 6 * n;
  const std::size_t first = WindowStart(epochs, n, et, window);
  for (std::size_t k = first + 1; k < first + window; ++k) {
    if (!(epochs[k] > epochs[k - 1])) Corrupt(s, "epochs are not increasing");
  }
  return StateInWindow(epochs + first, states + 6 * first, window, et, s.type == 9);
}

// Types 8 (Lagrange) and 12 (Hermite): equally spaced states, trailer BEGIN, STEP, WINDOW − 1, N.
// The window is chosen as for types 9 and 13 with the epochs BEGIN + k · STEP.
StateVector EvaluateEqualSteps(const SpkSegment& s, double et) {
  const std::vector<double>& d = s.data;
  if (d.size() < 4) Corrupt(s, "shorter than its trailer");
  const double begin = d[d.size() - 4], step = d[d.size() - 3];
  const double p_d = d[d.size() - 2], n_d = d[d.size() - 1];
  if (!(n_d >= 1 && n_d < 1e8)) Corrupt(s, "state count " + std::to_string(n_d));
  const auto n = static_cast<std::size_t>(n_d);
  if (!(step > 0) || !std::isfinite(begin)) Corrupt(s, "its step is not positive");
  if (!(p_d >= 0 && p_d + 1 <= n_d && p_d < 27)) {
    char text[96];
    std::snprintf(text, sizeof(text), "a window of %.17g states over %zu", p_d + 1, n);
    Corrupt(s, text);
  }
  if (d.size() != 6 * n + 4)
    Corrupt(s, "its length does not match " + std::to_string(n) + " states");
  const auto window = static_cast<std::size_t>(p_d) + 1;
  // The window's epochs only: WindowStart on them, offset by where they start.
  const double u = std::clamp((et - begin) / step, -1.0, n_d);
  const auto centre = static_cast<std::ptrdiff_t>(std::floor(u));
  const std::ptrdiff_t lo = std::clamp<std::ptrdiff_t>(
      centre - static_cast<std::ptrdiff_t>(window), 0, static_cast<std::ptrdiff_t>(n - 1));
  const std::size_t span = std::min<std::size_t>(n - static_cast<std::size_t>(lo), 2 * window + 2);
  double epochs[64];
  for (std::size_t k = 0; k < span; ++k) epochs[k] = begin + static_cast<double>(lo + k) * step;
  std::size_t first =
      static_cast<std::size_t>(lo) + WindowStart(epochs, span, et, std::min(window, span));
  first = std::min(first, n - window);
  double window_epochs[32];
  for (std::size_t k = 0; k < window; ++k)
    window_epochs[k] = begin + static_cast<double>(first + k) * step;
  return StateInWindow(window_epochs, d.data() + 6 * first, window, et, s.type == 8);
}

// Type 14: Chebyshev polynomials over unequal intervals, stored as a DAF generic segment. The
// segment ends with its meta data (the last word is the count of meta items; items 1…17 are
// CONBAS, NCON, RDRBAS, NRDR, RDRTYP, REFBAS, NREF, PDRBAS, NPDR, PDRTYP, PKTBAS, NPKT, RSVBAS,
// NRSV, PKTSZ, PKTOFF, NMETA; item k of a partition is word BASE + k). The one constant is the
// number of coefficients per component; the reference values are the intervals' start times; a
// packet is [MID, RADIUS, X…, Y…, Z…, X'…, Y'…, Z'…], as SPICE's SPKR14 / SPKE14 read them.
StateVector EvaluateType14(const SpkSegment& s, double et) {
  const std::vector<double>& d = s.data;
  const auto n = static_cast<std::int64_t>(d.size());
  if (n < 16) Corrupt(s, "shorter than a generic segment's meta data");
  const double count_d = d.back();
  if (!(count_d >= 15 && count_d <= 1000))
    Corrupt(s, "its meta data count is " + std::to_string(count_d));
  std::int64_t count = std::llround(count_d);
  if (count == 15) count = 16;  // older files did not count the count itself
  if (count > n) Corrupt(s, "its meta data is longer than the segment");
  std::int64_t meta[18] = {};
  for (std::int64_t i = 1; i <= std::min<std::int64_t>(count, 17); ++i) {
    const double v = d[static_cast<std::size_t>(n - count + i - 1)];
    if (!std::isfinite(v) || std::abs(v) > 1e15) Corrupt(s, "a meta data item is not an integer");
    meta[i] = std::llround(v);
  }
  if (count < 17) meta[16] = 0;
  const std::int64_t conbas = meta[1], ncon = meta[2], refbas = meta[6], nref = meta[7];
  const std::int64_t pktbas = meta[11], npkt = meta[12], pktsz = meta[15], pktoff = meta[16];
  const auto inside = [&](std::int64_t base, std::int64_t length) {
    return base >= 0 && length >= 0 && base + length <= n - count;
  };
  if (ncon < 1 || !inside(conbas, ncon)) Corrupt(s, "its constants are outside it");
  const double ncoeff_d = d[static_cast<std::size_t>(conbas)];
  if (!(ncoeff_d >= 1 && ncoeff_d <= 1000))
    Corrupt(s, "coefficient count " + std::to_string(ncoeff_d));
  const auto ncoeff = static_cast<int>(std::llround(ncoeff_d));
  if (npkt < 1 || nref != npkt || !inside(refbas, nref))
    Corrupt(s, "its reference epochs do not match its packets");
  if (pktsz < 2 + 6 * ncoeff || pktoff < 0 || !inside(pktbas, npkt * pktsz))
    Corrupt(s, "its packets are outside it or smaller than 2 + 6 × " + std::to_string(ncoeff));
  // The last interval starting at or before et (the first when et precedes them all).
  const double* refs = d.data() + refbas;
  const auto after = std::upper_bound(refs, refs + nref, et) - refs;
  const std::int64_t index = std::clamp<std::int64_t>(after - 1, 0, npkt - 1);
  const double* packet = d.data() + pktbas + pktoff + index * pktsz;
  const double mid = packet[0], radius = packet[1];
  if (!(radius > 0)) Corrupt(s, "a packet has radius " + std::to_string(radius));
  const double x = (et - mid) / radius;
  StateVector state;
  for (int axis = 0; axis < 3; ++axis) {
    double value = 0, unused = 0;
    Chebyshev(packet + 2 + axis * ncoeff, ncoeff, x, value, unused);
    state.position_km[axis] = value;
    Chebyshev(packet + 2 + (axis + 3) * ncoeff, ncoeff, x, value, unused);
    state.velocity_km_s[axis] = value;
  }
  return state;
}

}  // namespace

StateVector SpkSegment::Evaluate(double et) const {
  switch (type) {
    case 1:
    case 21:
      return EvaluateDifferenceLine(*this, et);
    case 2:
    case 3:
      return EvaluateChebyshev(*this, et);
    case 8:
    case 12:
      return EvaluateEqualSteps(*this, et);
    case 9:
    case 13:
      return EvaluateInterpolated(*this, et);
    case 14:
      return EvaluateType14(*this, et);
    default:
      Corrupt(*this, "SPK type " + std::to_string(type) + " is not supported");
  }
}

std::vector<SpkSegment> SpkSegments(const DafFile& file) {
  if (file.kind != "SPK")
    throw InputError(file.path + ": a DAF/" + file.kind + " file, not an SPK");
  if (file.nd != 2 || file.ni != 6) {
    throw InputError(file.path + ": SPK summaries have ND = 2, NI = 6; this file has " +
                     std::to_string(file.nd) + ", " + std::to_string(file.ni));
  }
  std::vector<SpkSegment> segments;
  for (const DafArray& array : file.arrays) {
    SpkSegment s;
    s.file = file.path;
    s.name = array.name;
    s.start_et = array.doubles[0];
    s.stop_et = array.doubles[1];
    s.target = array.ints[0];
    s.center = array.ints[1];
    s.frame = array.ints[2];
    s.type = array.ints[3];
    s.data = array.data;
    if (!(s.start_et <= s.stop_et)) Corrupt(s, "its start time is after its stop time");
    segments.push_back(std::move(s));
  }
  return segments;
}

}  // namespace celestim::spice
