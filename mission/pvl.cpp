// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#include "mission/pvl.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

#include "core/errors.h"

namespace celestim {
namespace {

bool EqualNoCase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::string Trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::optional<double> ParseNumber(const std::string& text) {
  std::string t = Trim(text);
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  double value = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
  return value;
}

// Splits "12.5 <km>" into value and unit.
void SplitUnit(std::string* element, std::string* unit) {
  const auto open = element->rfind('<');
  const auto close = element->rfind('>');
  if (open != std::string::npos && close != std::string::npos && close > open &&
      Trim(element->substr(close + 1)).empty()) {
    *unit = Trim(element->substr(open + 1, close - open - 1));
    *element = Trim(element->substr(0, open));
  }
}

class PvlParser {
 public:
  PvlParser(const std::string& text, std::string source)
      : text_(text), source_(std::move(source)) {}

  PvlNode Parse() {
    PvlNode root;
    root.source = source_;
    ParseBody(&root, /*top=*/true);
    return root;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(source_ + ": label line " + std::to_string(line_) + ": " + problem);
  }

  bool AtEnd() const { return pos_ >= text_.size(); }
  char Peek() const { return AtEnd() ? '\0' : text_[pos_]; }
  void Advance() {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }

  void SkipSpaceAndComments() {
    while (!AtEnd()) {
      const char c = Peek();
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f') {
        Advance();
      } else if (c == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') {
        const auto end = text_.find("*/", pos_ + 2);
        if (end == std::string::npos) Fail("unterminated comment");
        while (pos_ < end + 2) Advance();
      } else if (c == '#') {
        while (!AtEnd() && Peek() != '\n') Advance();
      } else {
        return;
      }
    }
  }

  void SkipInlineSpace() {
    while (!AtEnd() && (Peek() == ' ' || Peek() == '\t' || Peek() == '\r')) Advance();
  }

  std::string ReadName() {
    std::string name;
    while (!AtEnd()) {
      const char c = Peek();
      if (std::isspace(static_cast<unsigned char>(c)) || c == '=') break;
      if (c == '\0') Fail("binary data inside the label (missing END?)");
      name.push_back(c);
      Advance();
    }
    return name;
  }

  // A quoted string; the opening quote is at pos_.
  std::string ReadQuoted() {
    const char quote = Peek();
    Advance();
    std::string value;
    while (!AtEnd() && Peek() != quote) {
      value.push_back(Peek());
      Advance();
    }
    if (AtEnd()) Fail("unterminated quoted string");
    Advance();
    return value;
  }

  // "(a, b, c)" or "{a, b}", nesting flattened; a '-' ending a line joins the next line.
  PvlValue ReadArray() {
    PvlValue value;
    value.is_array = true;
    int depth = 0;
    std::string element;
    bool quoted = false;
    auto flush = [&] {
      std::string e = quoted ? element : Trim(element);
      if (!e.empty() || quoted) {
        if (!quoted) SplitUnit(&e, &value.unit);
        value.elements.push_back(e);
      }
      element.clear();
      quoted = false;
    };
    while (true) {
      if (AtEnd()) Fail("unterminated array (missing ')')");
      const char c = Peek();
      if (c == '(' || c == '{') {
        ++depth;
        Advance();
      } else if (c == ')' || c == '}') {
        --depth;
        Advance();
        if (depth == 0) {
          flush();
          break;
        }
      } else if (c == ',') {
        flush();
        Advance();
      } else if (c == '"' || c == '\'') {
        element = ReadQuoted();
        quoted = true;
      } else if (c == '\n') {
        const std::string so_far = Trim(element);
        if (!so_far.empty() && so_far.back() == '-') {
          element = so_far.substr(0, so_far.size() - 1);
          Advance();
          SkipInlineSpace();
        } else {
          element.push_back(' ');
          Advance();
        }
      } else {
        element.push_back(c);
        Advance();
      }
    }
    SkipInlineSpace();
    if (Peek() == '<') {
      Advance();
      std::string unit;
      while (!AtEnd() && Peek() != '>' && Peek() != '\n') {
        unit.push_back(Peek());
        Advance();
      }
      if (Peek() != '>') Fail("unterminated unit (missing '>')");
      Advance();
      value.unit = Trim(unit);
    }
    return value;
  }

  PvlValue ReadScalar() {
    PvlValue value;
    std::string text;
    while (!AtEnd()) {
      if (Peek() == '\n') {
        const std::string so_far = Trim(text);
        // ISIS wraps a long value with a trailing '-'; a value that is just "-" is not wrapped.
        if (so_far.size() > 1 && so_far.back() == '-') {
          text = so_far.substr(0, so_far.size() - 1);
          Advance();
          SkipInlineSpace();
          continue;
        }
        break;
      }
      if (Peek() == '/' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '*') break;
      text.push_back(Peek());
      Advance();
    }
    text = Trim(text);
    SplitUnit(&text, &value.unit);
    value.elements.push_back(text);
    return value;
  }

  PvlValue ReadValue() {
    SkipSpaceAndComments();
    if (AtEnd()) Fail("missing value after '='");
    const char c = Peek();
    if (c == '(' || c == '{') return ReadArray();
    if (c == '"' || c == '\'') {
      PvlValue value;
      value.elements.push_back(ReadQuoted());
      SkipInlineSpace();
      if (Peek() == '<') {
        PvlValue rest = ReadScalar();
        value.unit = rest.unit;
      }
      return value;
    }
    return ReadScalar();
  }

  // Reads statements into `node` until its End_Object / End_Group (or END at the top). `depth`
  // counts the enclosing Objects and Groups: real labels nest a handful, and a bound keeps a
  // hostile label from exhausting the stack.
  void ParseBody(PvlNode* node, bool top, int depth = 0) {
    constexpr int kMaxPvlDepth = 64;
    if (depth > kMaxPvlDepth) {
      Fail("Objects and Groups nested deeper than " + std::to_string(kMaxPvlDepth) + " levels");
    }
    while (true) {
      SkipSpaceAndComments();
      if (AtEnd()) {
        if (top) return;  // a label without END (a detached label may stop so)
        Fail("missing End_" + node->kind + " for " + node->name);
      }
      const std::string name = ReadName();
      if (name.empty()) Fail("expected a keyword");
      SkipInlineSpace();
      const bool has_value = Peek() == '=';
      if (EqualNoCase(name, "END") && !has_value) {
        if (!top) Fail("END inside " + node->kind + " " + node->name);
        return;
      }
      if (EqualNoCase(name, "End_Object") || EqualNoCase(name, "End_Group") ||
          EqualNoCase(name, "EndObject") || EqualNoCase(name, "EndGroup")) {
        if (has_value) {
          Advance();
          ReadValue();
        }
        if (top) Fail("unexpected " + name);
        return;
      }
      if (!has_value) Fail("expected '=' after " + name);
      Advance();
      if (EqualNoCase(name, "Object") || EqualNoCase(name, "Group") ||
          EqualNoCase(name, "Begin_Object") || EqualNoCase(name, "Begin_Group")) {
        PvlNode child;
        child.kind =
            EqualNoCase(name, "Object") || EqualNoCase(name, "Begin_Object") ? "Object" : "Group";
        const PvlValue value = ReadValue();
        child.name = value.elements.empty() ? "" : value.elements[0];
        child.path = node->path.empty() ? child.name : node->path + "/" + child.name;
        child.source = source_;
        ParseBody(&child, false, depth + 1);
        node->children.push_back(std::move(child));
      } else {
        node->keywords.push_back({name, ReadValue()});
      }
    }
  }

  const std::string& text_;
  std::string source_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

}  // namespace

const PvlKeyword* PvlNode::FindKeyword(const std::string& name) const {
  for (const PvlKeyword& keyword : keywords) {
    if (EqualNoCase(keyword.name, name)) return &keyword;
  }
  return nullptr;
}

const PvlNode* PvlNode::FindChild(const std::string& name) const {
  for (const PvlNode& child : children) {
    if (EqualNoCase(child.name, name)) return &child;
  }
  return nullptr;
}

std::vector<const PvlNode*> PvlNode::Children(const std::string& kind_or_name) const {
  std::vector<const PvlNode*> found;
  for (const PvlNode& child : children) {
    if (EqualNoCase(child.kind, kind_or_name) || EqualNoCase(child.name, kind_or_name))
      found.push_back(&child);
  }
  return found;
}

std::string PvlNode::Where() const { return source + ": " + (path.empty() ? "label" : path); }

const PvlNode& PvlNode::Child(const std::string& name) const {
  const PvlNode* child = FindChild(name);
  if (!child) throw InputError(Where() + ": missing object or group " + name);
  return *child;
}

std::string PvlNode::String(const std::string& name) const {
  const PvlKeyword* keyword = FindKeyword(name);
  if (!keyword || keyword->value.elements.empty())
    throw InputError(Where() + ": missing keyword " + name);
  std::string joined;
  for (std::size_t i = 0; i < keyword->value.elements.size(); ++i)
    joined += (i ? ", " : "") + keyword->value.elements[i];
  return joined;
}

std::optional<std::string> PvlNode::OptionalString(const std::string& name) const {
  if (!Has(name)) return std::nullopt;
  return String(name);
}

double PvlNode::Number(const std::string& name) const {
  const PvlKeyword* keyword = FindKeyword(name);
  if (!keyword || keyword->value.elements.empty())
    throw InputError(Where() + ": missing keyword " + name);
  if (keyword->value.elements.size() != 1)
    throw InputError(Where() + ": keyword " + name + " is an array, expected one number");
  const std::optional<double> value = ParseNumber(keyword->value.elements[0]);
  if (!value || !std::isfinite(*value))
    throw InputError(Where() + ": keyword " + name + " = '" + keyword->value.elements[0] +
                     "' is not a number");
  return *value;
}

std::optional<double> PvlNode::OptionalNumber(const std::string& name) const {
  if (!Has(name)) return std::nullopt;
  return Number(name);
}

long long PvlNode::Integer(const std::string& name) const {
  const double value = Number(name);
  if (value != std::floor(value) || std::abs(value) > 9e15)
    throw InputError(Where() + ": keyword " + name + " = " + String(name) + " is not an integer");
  return static_cast<long long>(value);
}

std::vector<double> PvlNode::Numbers(const std::string& name) const {
  const PvlKeyword* keyword = FindKeyword(name);
  if (!keyword) throw InputError(Where() + ": missing keyword " + name);
  std::vector<double> values;
  for (const std::string& element : keyword->value.elements) {
    const std::optional<double> value = ParseNumber(element);
    if (!value || !std::isfinite(*value))
      throw InputError(Where() + ": keyword " + name + " element '" + element +
                       "' is not a number");
    values.push_back(*value);
  }
  return values;
}

PvlNode ParsePvl(const std::string& text, const std::string& source) {
  return PvlParser(text, source).Parse();
}

PvlNode ReadPvlFile(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::string text(max_bytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(max_bytes));
  text.resize(static_cast<std::size_t>(in.gcount()));
  // Attached labels end at END; binary data after it is never parsed. Padding NULs after END
  // in an ISIS label are cut here so the parser sees only text.
  const auto nul = text.find('\0');
  if (nul != std::string::npos) text.resize(nul);
  return ParsePvl(text, path);
}

}  // namespace celestim
