// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// SPICE text kernels (leap seconds, SCLK, frames, instrument, text PCK, meta-kernels): the
// assignments between `\begindata` and `\begintext`, gathered in a kernel pool as SPICE keeps
// it. `NAME = value`, `NAME = ( v1 v2 … )` (commas optional), `NAME += …` appends; values are
// numbers (Fortran `D` exponents too), 'strings' ('' for a quote) or @dates (calendar dates as
// seconds past J2000, without leap seconds, as SPICE's TPARSE reads them). Later kernels replace
// a name's values, as in SPICE.

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace celestim::spice {

struct PoolValues {
  std::vector<double> numbers;       // numeric values (and @dates)
  std::vector<std::string> strings;  // string values
  std::string source;                // the kernel that set them
};

class KernelPool {
 public:
  // Reads the assignments of a text kernel file. Throws InputError naming the file and line.
  void LoadTextKernel(const std::string& path);
  // The same for text already read (`source` names it in errors).
  void LoadText(const std::string& text, const std::string& source);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  // Whether any loaded text had a \begindata section (an empty one counts).
  bool HasDataSection() const { return has_data_section_; }
  const PoolValues* Find(const std::string& name) const;
  std::optional<double> Number(const std::string& name, std::size_t index = 0) const;
  std::vector<double> Numbers(const std::string& name) const;
  std::optional<std::string> String(const std::string& name, std::size_t index = 0) const;
  std::vector<std::string> Strings(const std::string& name) const;
  // Names starting with `prefix`, sorted.
  std::vector<std::string> NamesWithPrefix(const std::string& prefix) const;

 private:
  std::map<std::string, PoolValues> values_;
  bool has_data_section_ = false;
};

// A kernel value that must be an integer (a NAIF id, an axis, a count): throws InputError naming
// `what` when it is not one within the range of int.
int IntegerValue(double value, const std::string& what);

// Seconds past J2000 (2000-01-01 12:00:00) of a calendar date, without leap seconds: "1972-JAN-1",
// "2018-09-28/01:15:03.00", "2015-06-16T15:46:15.123", "2015 JUN 16 15:46:15". Throws
// InputError naming `source` for text it cannot read.
double CalendarSecondsPastJ2000(const std::string& text, const std::string& source);

}  // namespace celestim::spice
