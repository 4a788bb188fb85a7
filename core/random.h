// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Counter-based random numbers: the n-th number of a stream is a pure function of the stream's
// key and n, so results never depend on the thread that draws them or on the order of draws in
// other streams. Used by the renderer (per pixel and sample) and by noise models (per pixel).

#include <cstdint>

namespace celestim {

// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
inline std::uint64_t MixBits(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A stream keyed by up to three integers (e.g. seed, pixel, sample).
class SampleStream {
 public:
  SampleStream(std::uint64_t a, std::uint64_t b, std::uint64_t c)
      : key_(MixBits(MixBits(MixBits(a) ^ b) ^ c)) {}
  // Uniform in [0, 1), 53 random bits.
  double Next() { return static_cast<double>(NextBits() >> 11) * 0x1.0p-53; }
  // 64 random bits.
  std::uint64_t NextBits() { return MixBits(key_ + counter_++); }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace celestim
