// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

#include <stdexcept>
#include <string>

namespace celestim {

// Bad input from a user: a config file, a mesh, a CLI argument. The message names the file, the
// field (JSON path) and the offending value. The `celestim` command maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An InputError for a file that is named but does not exist (or is not a regular file), so that
// callers (the Python module: FileNotFoundError) can tell it from a file that is there but wrong.
class MissingFileError : public InputError {
 public:
  using InputError::InputError;
};

// An InputError raised while reading a JSON config, with its parts kept for tests and tools.
class ConfigError : public InputError {
 public:
  ConfigError(std::string file, std::string json_path, std::string value, std::string problem);

  const std::string& file() const { return file_; }
  const std::string& json_path() const { return json_path_; }
  const std::string& value() const { return value_; }

 private:
  std::string file_;
  std::string json_path_;
  std::string value_;
};

}  // namespace celestim
