// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// NAIF's Double precision Array Files (SPK, CK and binary PCK kernels), read whole: binary files
// in either byte order, and the SPICE transfer format (DAFETF: numbers as hexadecimal mantissa and
// exponent text) that kernels are exchanged in. Both give the same arrays, bit for bit.

#include <cstdint>
#include <string>
#include <vector>

namespace celestim::spice {

struct DafArray {
  std::string name;
  std::vector<double> doubles;  // the summary's ND doubles (SPK, CK: start and stop time)
  std::vector<int> ints;        // the summary's NI − 2 integers (the data addresses left out)
  std::vector<double> data;     // the array's elements
};

struct DafFile {
  std::string path;
  std::string kind;  // "SPK", "CK", "PCK" (from the file's "DAF/…" identification)
  int nd = 0, ni = 0;
  std::string internal_name;
  std::vector<DafArray> arrays;  // in file order
};

// Reads a DAF, binary or transfer format. Throws InputError naming the file and what is wrong
// (truncated file, bad record, a number that does not decode, more data than declared).
DafFile ReadDaf(const std::string& path);

// One transfer-format number: hexadecimal mantissa with an optional '^' and hexadecimal exponent
// (value = 0.MANTISSA₁₆ × 16^EXPONENT; without '^' an integer). Throws InputError naming `where`.
double DecodeTransferNumber(const std::string& token, const std::string& where);

}  // namespace celestim::spice
