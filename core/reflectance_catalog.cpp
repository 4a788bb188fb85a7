// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/reflectance_catalog.h"

namespace celestim {

const std::map<std::string, std::vector<ReflectanceParameterSpec>>& KnownReflectanceModels() {
  static const std::map<std::string, std::vector<ReflectanceParameterSpec>> models = {
      {"lambert", {{"albedo", std::nullopt, 0.0, 1.0}}},
  };
  return models;
}

}  // namespace celestim
