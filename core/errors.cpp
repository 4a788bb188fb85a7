// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/errors.h"

#include <utility>

namespace celestim {
namespace {

std::string FormatConfigError(const std::string& file,
                              const std::string& json_path,
                              const std::string& value,
                              const std::string& problem) {
  std::string message = file + ": " + json_path + ": " + problem;
  if (!value.empty()) message += " (value: " + value + ")";
  return message;
}

}  // namespace

ConfigError::ConfigError(std::string file,
                         std::string json_path,
                         std::string value,
                         std::string problem)
    : InputError(FormatConfigError(file, json_path, value, problem)),
      file_(std::move(file)),
      json_path_(std::move(json_path)),
      value_(std::move(value)) {}

}  // namespace celestim
