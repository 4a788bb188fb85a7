// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
//
// Every JSON input's limits: duplicate keys, nesting depth, numbers beyond a double, invalid
// UTF-8 in error messages — each an InputError naming the source, never a crash or exit 1.

#include "core/json_reader.h"

#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"

namespace celestim {
namespace {

// The message of the InputError that parsing `text` throws ("" when it parses).
std::string ParseError(const std::string& text) {
  try {
    ParseJsonText(text, "input.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(JsonLimits, DuplicateKeysNameTheKeyAndItsObject) {
  const std::string top = ParseError(R"({"a": 1, "b": 2, "a": 3})");
  EXPECT_TRUE(Contains(top, "input.json")) << top;
  EXPECT_TRUE(Contains(top, "\"a\" appears twice in the top-level object")) << top;
  const std::string nested =
      ParseError(R"({"samples": [{"camera": {}}, {"camera": {"q": 1, "q": 2}}]})");
  EXPECT_TRUE(Contains(nested, "\"q\" appears twice in /samples/1/camera")) << nested;
  // The same key in sibling objects is no duplicate.
  EXPECT_EQ(ParseError(R"({"a": {"x": 1}, "b": {"x": 2}, "c": [{"x": 1}, {"x": 2}]})"), "");
}

TEST(JsonLimits, DeepNestingIsRefusedBeforeItOverflowsTheStack) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string error = ParseError(deep);
  EXPECT_TRUE(Contains(error, "nested deeper than 128 levels")) << error.substr(0, 200);
  const std::string objects = [] {
    std::string s;
    for (int i = 0; i < 50000; ++i) s += "{\"k\":";
    return s + "1" + std::string(50000, '}');
  }();
  EXPECT_TRUE(Contains(ParseError(objects), "nested deeper")) << ParseError(objects).substr(0, 200);
  // 100 levels are fine.
  EXPECT_EQ(ParseError(std::string(100, '[') + std::string(100, ']')), "");
}

TEST(JsonLimits, NumbersBeyondADoubleNameTheTokenAndItsPlace) {
  const std::string e400 = ParseError("{\"x\":\n  1e400}");
  EXPECT_TRUE(Contains(e400, "input.json")) << e400;
  EXPECT_TRUE(Contains(e400, "1e400")) << e400;
  EXPECT_TRUE(Contains(e400, "line 2")) << e400;
  const std::string digits = ParseError("[" + std::string(400, '9') + "]");
  EXPECT_TRUE(Contains(digits, "beyond the range of a double")) << digits;
  // The largest finite double still reads.
  EXPECT_EQ(ParseError("[1.7976931348623157e308, -1e-320]"), "");
}

TEST(JsonLimits, InvalidUtf8IsAnInputErrorAndMessagesStayPrintable) {
  const std::string error = ParseError("{\"name\": \"\xff\xfe\"}");
  EXPECT_TRUE(Contains(error, "input.json")) << error;
  // A value holding invalid UTF-8 (built in code, not parsed) still prints in a message.
  const nlohmann::json value = std::string("\xc3\x28 bad");
  EXPECT_NO_THROW(JsonValueText(value));
  EXPECT_TRUE(Contains(JsonValueText(value), "bad"));
}

}  // namespace
}  // namespace celestim
