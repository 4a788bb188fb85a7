// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "render/photometry.h"

#include "core/errors.h"

namespace celestim {

std::unique_ptr<ReflectanceModel> CreateReflectanceModel(const ReflectanceDesc& material) {
  if (material.model == "lambert") {
    return std::make_unique<LambertModel>(material.Parameter("albedo"));
  }
  throw InputError("unknown reflectance model: " + material.model);
}

}  // namespace celestim
