// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// Reading JSON config files with errors that name the file, the JSON path of the field and the
// bad value. Every key of an object must be read: CheckAllKeysRead() reports the first unknown
// (e.g. misspelt) key, so no setting is silently ignored.
//
// JSON paths are JSON Pointers (RFC 6901): "/samples/2/camera/orientation".

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace celestim {

// Parses a JSON file. Bare NaN, Infinity and -Infinity tokens (which Python's json module writes)
// are accepted here so that the field holding them can be reported by name later. Throws
// InputError for a missing file or a syntax error (with line and column).
nlohmann::json ParseJsonFile(const std::string& path);
nlohmann::json ParseJsonText(const std::string& text, const std::string& source_name);

class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string file, std::string path = "");

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& value() const { return *value_; }
  std::string ChildPath(const std::string& key) const { return path_ + "/" + key; }

  bool Has(const std::string& key) const;
  // Object member (required or optional); throws when this is not an object.
  JsonReader Child(const std::string& key) const;
  std::optional<JsonReader> OptionalChild(const std::string& key) const;
  // Array elements.
  std::size_t ArraySize() const;
  JsonReader Element(std::size_t index) const;

  // Scalars of this node.
  double AsFiniteNumber() const;
  int AsInt() const;
  bool AsBool() const;
  std::string AsString() const;

  // Members: required, or with a default when absent.
  double Number(const std::string& key) const { return Child(key).AsFiniteNumber(); }
  double NumberOr(const std::string& key, double fallback) const;
  int Int(const std::string& key) const { return Child(key).AsInt(); }
  int IntOr(const std::string& key, int fallback) const;
  bool BoolOr(const std::string& key, bool fallback) const;
  std::string String(const std::string& key) const { return Child(key).AsString(); }
  std::string StringOr(const std::string& key, const std::string& fallback) const;

  // Fixed-size numeric arrays.
  std::vector<double> AsNumbers(std::size_t expected_size) const;
  Eigen::Vector3d AsVector3() const;
  // A nonzero 3-vector, normalised.
  Eigen::Vector3d AsDirection() const;
  // [w, x, y, z]; normalised, with an error if its norm is zero or differs from 1 by more than
  // `norm_tolerance` (relative).
  Eigen::Quaterniond AsQuaternion(double norm_tolerance = 1e-3) const;

  // Error about this node or one of its members.
  [[noreturn]] void Fail(const std::string& problem) const;
  [[noreturn]] void FailMember(const std::string& key, const std::string& problem) const;
  // Throws ConfigError for the first member of this object that no Child/Has call has read.
  void CheckAllKeysRead() const;
  // Marks a member as read without interpreting it (for importers that skip known fields).
  void Ignore(const std::string& key) const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_keys_;
};

// Short text of a JSON value for messages (truncated when long).
std::string JsonValueText(const nlohmann::json& value);

}  // namespace celestim
