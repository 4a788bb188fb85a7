// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// The reflectance models a Body file may name, and the parameters each takes (names, defaults,
// valid ranges). The config reader checks materials against this table; render/photometry.h
// implements the models.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace celestim {

struct ReflectanceParameterSpec {
  std::string name;
  std::optional<double> default_value;  // nullopt: required
  double min_value;                     // inclusive
  double max_value;                     // inclusive
};

// Model name → its parameters, in documentation order.
const std::map<std::string, std::vector<ReflectanceParameterSpec>>& KnownReflectanceModels();

}  // namespace celestim
