// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "core/json_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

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
  // Replace, not throw, on invalid UTF-8: this text goes into error messages.
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  constexpr std::size_t kMaxLength = 80;
  if (text.size() > kMaxLength) text = text.substr(0, kMaxLength) + "...";
  return text;
}

namespace {

// Limits every JSON input is held to: nesting depth (arrays and objects) and size. Config files
// nest fewer than 10 levels; the bound only keeps recursive consumers off the stack's end.
constexpr int kMaxJsonDepth = 128;
constexpr std::size_t kMaxJsonBytes = std::size_t{1} << 30;

// Checks made while parsing, before a value is built: nesting depth (deep documents overflow
// the stack of every recursive consumer, the serializer included) and duplicate keys (which
// nlohmann would silently resolve to the last).
class ParseLimits {
 public:
  explicit ParseLimits(const std::string& source_name) : source_name_(source_name) {}

  bool operator()(int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (depth >= kMaxJsonDepth) {
          throw InputError(source_name_ + ": JSON nested deeper than " +
                           std::to_string(kMaxJsonDepth) + " levels at " + Path());
        }
        open_.push_back({event == Event::object_start, {}, {}, 0});
        break;
      case Event::key: {
        Container& object = open_.back();
        const std::string& key = parsed.get_ref<const std::string&>();
        if (!object.keys.insert(key).second) {
          throw InputError(source_name_ + ": key \"" + Printable(key) + "\" appears twice in " +
                           (open_.size() == 1 ? std::string("the top-level object") : Path()) +
                           " (the second would silently replace the first)");
        }
        object.current_key = key;
        break;
      }
      case Event::object_end:
      case Event::array_end:
        open_.pop_back();
        ElementDone();
        break;
      case Event::value:
        ElementDone();
        break;
    }
    return true;
  }

 private:
  struct Container {
    bool is_object;
    std::set<std::string> keys;
    std::string current_key;
    std::size_t index;  // elements completed, for arrays
  };

  void ElementDone() {
    if (!open_.empty() && !open_.back().is_object) ++open_.back().index;
  }

  // JSON Pointer of the innermost open container.
  std::string Path() const {
    std::string path;
    for (std::size_t i = 0; i + 1 < open_.size(); ++i) {
      const Container& c = open_[i];
      path += "/" + (c.is_object ? Printable(c.current_key) : std::to_string(c.index));
    }
    return path.empty() ? "/" : path;
  }

  static std::string Printable(const std::string& key) {
    return key.size() > 80 ? key.substr(0, 80) + "..." : key;
  }

  const std::string& source_name_;
  std::vector<Container> open_;
};

// Where `token` first appears in `text` (for errors nlohmann reports without a position).
std::string WhereIs(const std::string& text, const std::string& token) {
  const std::size_t at = token.empty() ? std::string::npos : text.find(token);
  return at == std::string::npos ? std::string() : " at " + LineAndColumn(text, at);
}

}  // namespace

nlohmann::json ParseJsonText(const std::string& text, const std::string& source_name) {
  if (text.size() > kMaxJsonBytes) {
    throw InputError(source_name + ": JSON of " + std::to_string(text.size()) +
                     " bytes is above the limit of " + std::to_string(kMaxJsonBytes));
  }
  const std::string quoted = QuoteNonFiniteTokens(text);
  try {
    return nlohmann::json::parse(quoted, ParseLimits(source_name));
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offsets shift by the quoting only after a non-finite token; report on the original.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw InputError(source_name + ": invalid JSON at " + LineAndColumn(quoted, e.byte) + ": " +
                     what);
  } catch (const nlohmann::json::exception& e) {
    // Numbers beyond a double ("1e400", 400-digit integers): out_of_range.406 names the token.
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    std::string token;
    const auto open = what.find('\'');
    const auto close = what.rfind('\'');
    if (open != std::string::npos && close > open) token = what.substr(open + 1, close - open - 1);
    throw InputError(source_name + ": invalid JSON" + WhereIs(text, token) + ": " + what +
                     " (beyond the range of a double)");
  }
}

nlohmann::json ParseJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code error;
  if (!in && !std::filesystem::exists(path, error))
    throw MissingFileError(path + ": cannot open file");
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
