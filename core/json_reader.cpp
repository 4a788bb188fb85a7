// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/json_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace celestim {
namespace {

// Bare non-finite tokens become strings with this prefix, so that the number reader can name them.
constexpr std::string_view kNonFinitePrefix = "__celestim_non_finite__:";

// Replaces NaN, Infinity and -Infinity outside of strings by marked strings.
std::string QuoteNonFiniteTokens(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    bool replaced = false;
    for (std::string_view token : {"-Infinity", "Infinity", "NaN"}) {
      if (text.compare(i, token.size(), token) == 0) {
        out += '"';
        out += kNonFinitePrefix;
        out += token;
        out += '"';
        i += token.size() - 1;
        replaced = true;
        break;
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

std::string LineAndColumn(const std::string& text, std::size_t byte) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

bool IsNonFiniteMarker(const nlohmann::json& value) {
  return value.is_string() && value.get_ref<const std::string&>().starts_with(kNonFinitePrefix);
}

std::string TypeName(const nlohmann::json& value) {
  if (IsNonFiniteMarker(value)) return "non-finite number";
  return value.type_name();
}

}  // namespace

std::string JsonValueText(const nlohmann::json& value) {
  if (IsNonFiniteMarker(value)) {
    return value.get_ref<const std::string&>().substr(kNonFinitePrefix.size());
  }
  std::string text = value.dump();
  constexpr std::size_t kMaxLength = 80;
  if (text.size() > kMaxLength) text = text.substr(0, kMaxLength) + "...";
  return text;
}

nlohmann::json ParseJsonText(const std::string& text, const std::string& source_name) {
  const std::string quoted = QuoteNonFiniteTokens(text);
  try {
    return nlohmann::json::parse(quoted);
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offsets shift by the quoting only after a non-finite token; report on the original.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(source_name + ": invalid JSON at " + LineAndColumn(quoted, e.byte) + ": " +
                     what);
  }
}

nlohmann::json ParseJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read file");
  return ParseJsonText(buffer.str(), path);
}

JsonReader::JsonReader(const nlohmann::json& value, std::string file, std::string path)
    : value_(&value),
      file_(std::move(file)),
      path_(std::move(path)),
      read_keys_(std::make_shared<std::set<std::string>>()) {}

void JsonReader::Fail(const std::string& problem) const {
  throw ConfigError(file_, path_.empty() ? "/" : path_, JsonValueText(*value_), problem);
}

void JsonReader::FailMember(const std::string& key, const std::string& problem) const {
  if (value_->is_object() && value_->contains(key)) {
    throw ConfigError(file_, ChildPath(key), JsonValueText(value_->at(key)), problem);
  }
  throw ConfigError(file_, ChildPath(key), "", problem);
}

bool JsonReader::Has(const std::string& key) const {
  if (!value_->is_object()) Fail("expected an object, got " + TypeName(*value_));
  return value_->contains(key);
}

JsonReader JsonReader::Child(const std::string& key) const {
  if (!Has(key)) FailMember(key, "missing required field");
  read_keys_->insert(key);
  return JsonReader(value_->at(key), file_, ChildPath(key));
}

std::optional<JsonReader> JsonReader::OptionalChild(const std::string& key) const {
  if (!Has(key)) return std::nullopt;
  return Child(key);
}

void JsonReader::Ignore(const std::string& key) const { read_keys_->insert(key); }

std::size_t JsonReader::ArraySize() const {
  if (!value_->is_array()) Fail("expected an array, got " + TypeName(*value_));
  return value_->size();
}

JsonReader JsonReader::Element(std::size_t index) const {
  if (index >= ArraySize()) {
    Fail("array has " + std::to_string(ArraySize()) + " elements, element " +
         std::to_string(index) + " is missing");
  }
  return JsonReader(value_->at(index), file_, path_ + "/" + std::to_string(index));
}

double JsonReader::AsFiniteNumber() const {
  if (IsNonFiniteMarker(*value_)) Fail("expected a finite number");
  if (!value_->is_number()) Fail("expected a number, got " + TypeName(*value_));
  const double number = value_->get<double>();
  if (!std::isfinite(number)) Fail("expected a finite number");
  return number;
}

int JsonReader::AsInt() const {
  if (!value_->is_number_integer()) Fail("expected an integer, got " + TypeName(*value_));
  const auto number = value_->get<std::int64_t>();
  if (number < INT32_MIN || number > INT32_MAX) Fail("integer out of range");
  return static_cast<int>(number);
}

bool JsonReader::AsBool() const {
  if (!value_->is_boolean()) Fail("expected true or false, got " + TypeName(*value_));
  return value_->get<bool>();
}

std::string JsonReader::AsString() const {
  if (!value_->is_string() || IsNonFiniteMarker(*value_)) {
    Fail("expected a string, got " + TypeName(*value_));
  }
  return value_->get<std::string>();
}

double JsonReader::NumberOr(const std::string& key, double fallback) const {
  return Has(key) ? Number(key) : fallback;
}

int JsonReader::IntOr(const std::string& key, int fallback) const {
  return Has(key) ? Int(key) : fallback;
}

bool JsonReader::BoolOr(const std::string& key, bool fallback) const {
  return Has(key) ? Child(key).AsBool() : fallback;
}

std::string JsonReader::StringOr(const std::string& key, const std::string& fallback) const {
  return Has(key) ? String(key) : fallback;
}

std::vector<double> JsonReader::AsNumbers(std::size_t expected_size) const {
  if (ArraySize() != expected_size) {
    Fail("expected an array of " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(ArraySize()) + " elements");
  }
  std::vector<double> numbers(expected_size);
  for (std::size_t i = 0; i < expected_size; ++i) numbers[i] = Element(i).AsFiniteNumber();
  return numbers;
}

Eigen::Vector3d JsonReader::AsVector3() const {
  const auto v = AsNumbers(3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d JsonReader::AsDirection() const {
  const Eigen::Vector3d v = AsVector3();
  if (!(v.norm() > 0)) Fail("direction vector has zero norm");
  return v.normalized();
}

Eigen::Quaterniond JsonReader::AsQuaternion(double norm_tolerance) const {
  const auto q = AsNumbers(4);
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 0)) Fail("quaternion [w, x, y, z] has zero norm");
  if (std::abs(norm - 1.0) > norm_tolerance) {
    Fail("quaternion [w, x, y, z] must have unit norm (norm " + std::to_string(norm) + ")");
  }
  return Eigen::Quaterniond(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
}

void JsonReader::CheckAllKeysRead() const {
  if (!value_->is_object()) return;
  for (const auto& [key, member] : value_->items()) {
    if (!read_keys_->contains(key)) {
      throw ConfigError(file_, ChildPath(key), JsonValueText(member), "unknown field");
    }
  }
}

}  // namespace celestim
