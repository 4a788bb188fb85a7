// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// What every celestim fuzzer shares. A reader may refuse its input only with an InputError (the
// `celestim` command's exit 2, naming the file); any other exception escapes the harness, and
// libFuzzer reports it as a crash, as it does a sanitizer report or a signal.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <span>
#include <string>
#include <string_view>

#include "core/errors.h"

namespace celestim::fuzz {

// The input as text.
inline std::string Text(std::span<const std::uint8_t> data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

// The first byte chooses among `count` readers ('0' the first, '1' the next, …, so that text seeds
// stay readable); the rest is the input.
struct Choice {
  unsigned which = 0;
  std::span<const std::uint8_t> rest;
};
inline Choice Choose(const std::uint8_t* data, std::size_t size, unsigned count) {
  if (size == 0) return {0, {}};
  return {static_cast<unsigned>(static_cast<std::uint8_t>(data[0] - '0') % count),
          {data + 1, size - 1}};
}

// The readers that take a path read this file: one per process, rewritten for every input, in a
// directory the fuzzer's caller chooses (TMPDIR, or /tmp).
inline std::string WriteScratchFile(std::span<const std::uint8_t> data,
                                    std::string_view extension) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string path = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                           "/celestim-fuzz-" + std::to_string(::getpid()) + std::string(extension);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
  return path;
}

// CELESTIM_FUZZ_VERBOSE=1 prints each refusal: how to check that the seeds are inputs the
// readers accept, and so reach past the first check.
inline void NoteRefusal(const std::exception& error) {
  static const bool verbose = std::getenv("CELESTIM_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", error.what());
}

// Runs `read`; an InputError is a correct refusal.
template <class Read>
int ExpectOnlyInputErrors(Read&& read) {
  try {
    read();
  } catch (const InputError& error) {
    NoteRefusal(error);
  }
  return 0;
}

}  // namespace celestim::fuzz
