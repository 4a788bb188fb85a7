// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/text_kernel.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace celestim::spice {
namespace {

constexpr std::size_t kMaxTextKernelBytes = 64u << 20;

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

// Reads the text between \begindata and \begintext markers (the data sections).
class Parser {
 public:
  Parser(const std::string& text, std::string source) : text_(text), source_(std::move(source)) {}

  bool saw_data() const { return saw_data_; }

  void Parse(std::map<std::string, PoolValues>& values) {
    bool in_data = false;
    while (pos_ < text_.size()) {
      const std::size_t line_end = std::min(text_.find('\n', pos_), text_.size());
      std::string line = text_.substr(pos_, line_end - pos_);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const std::string trimmed = Trim(line);
      if (trimmed == "\\begindata") {
        in_data = true;
        saw_data_ = true;
        pos_ = line_end + 1;
        ++line_number_;
        continue;
      }
      if (trimmed == "\\begintext") {
        in_data = false;
        pos_ = line_end + 1;
        ++line_number_;
        continue;
      }
      if (!in_data || trimmed.empty()) {
        pos_ = line_end + 1;
        ++line_number_;
        continue;
      }
      ParseAssignment(values);
    }
  }

 private:
  static std::string Trim(const std::string& s) {
    const auto begin = s.find_first_not_of(" \t\r");
    if (begin == std::string::npos) return "";
    const auto end = s.find_last_not_of(" \t\r");
    return s.substr(begin, end - begin + 1);
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(source_ + ":" + std::to_string(line_number_) + ": " + problem);
  }

  void SkipSpace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_number_;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != ',') {
        return;
      }
      ++pos_;
    }
  }

  void ParseAssignment(std::map<std::string, PoolValues>& values) {
    SkipSpace();
    const std::size_t name_start = pos_;
    // Names may hold '+' (FRAME_DAWN_SA+Y); "NAME+=" without a space is still an append.
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
           text_[pos_] != '=') {
      ++pos_;
    }
    std::string name = text_.substr(name_start, pos_ - name_start);
    if (!name.empty() && name.back() == '+' && pos_ < text_.size() && text_[pos_] == '=') {
      name.pop_back();
      --pos_;
    }
    if (name.empty()) Fail("expected a variable name");
    if (name.size() > 32)
      Fail("variable name '" + name.substr(0, 40) + "' is longer than 32 characters");
    SkipSpace();
    bool append = false;
    if (text_.compare(pos_, 2, "+=") == 0) {
      append = true;
      pos_ += 2;
    } else if (pos_ < text_.size() && text_[pos_] == '=') {
      ++pos_;
    } else {
      Fail("expected '=' or '+=' after " + name);
    }
    SkipSpace();
    PoolValues parsed;
    parsed.source = source_;
    if (pos_ < text_.size() && text_[pos_] == '(') {
      ++pos_;
      const int list_line = line_number_;
      while (true) {
        SkipSpace();
        if (pos_ >= text_.size()) {
          line_number_ = list_line;
          Fail(name + ": the list is not closed with ')'");
        }
        if (text_[pos_] == ')') {
          ++pos_;
          break;
        }
        ParseValue(name, parsed);
      }
    } else {
      ParseValue(name, parsed);
    }
    if (!parsed.numbers.empty() && !parsed.strings.empty()) {
      Fail(name + " mixes numbers and strings");
    }
    PoolValues& target = values[name];
    if (append && !target.numbers.empty() && !parsed.strings.empty()) {
      Fail(name + " += appends strings to numbers");
    }
    if (append && !target.strings.empty() && !parsed.numbers.empty()) {
      Fail(name + " += appends numbers to strings");
    }
    if (!append) target = PoolValues{};
    target.source = source_;
    target.numbers.insert(target.numbers.end(), parsed.numbers.begin(), parsed.numbers.end());
    target.strings.insert(target.strings.end(), parsed.strings.begin(), parsed.strings.end());
  }

  void ParseValue(const std::string& name, PoolValues& out) {
    const char c = text_[pos_];
    if (c == '\'') {
      std::string value;
      ++pos_;
      while (true) {
        if (pos_ >= text_.size() || text_[pos_] == '\n') Fail(name + ": a string is not closed");
        if (text_[pos_] == '\'') {
          if (pos_ + 1 < text_.size() && text_[pos_ + 1] == '\'') {
            value += '\'';
            pos_ += 2;
            continue;
          }
          ++pos_;
          break;
        }
        value += text_[pos_++];
      }
      out.strings.push_back(std::move(value));
      return;
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
           text_[pos_] != ',' && text_[pos_] != ')') {
      ++pos_;
    }
    const std::string token = text_.substr(start, pos_ - start);
    if (token.empty()) Fail(name + ": expected a value");
    if (token[0] == '@') {
      out.numbers.push_back(
          CalendarSecondsPastJ2000(token.substr(1), source_ + ":" + std::to_string(line_number_)));
      return;
    }
    std::string number = token;
    std::replace(number.begin(), number.end(), 'D', 'E');
    std::replace(number.begin(), number.end(), 'd', 'E');
    char* end = nullptr;
    const double value = std::strtod(number.c_str(), &end);
    if (end != number.c_str() + number.size() || !std::isfinite(value)) {
      Fail(name + ": '" + token.substr(0, 40) + "' is not a number");
    }
    out.numbers.push_back(value);
  }

  const std::string& text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_number_ = 1;
  bool saw_data_ = false;
};

int MonthFromName(const std::string& name) {
  static const char* kMonths[] = {
      "JAN", "FEB", "MAR", "APR", "MAY", "JUN", "JUL", "AUG", "SEP", "OCT", "NOV", "DEC"};
  const std::string upper = Upper(name.substr(0, 3));
  for (int m = 0; m < 12; ++m) {
    if (upper == kMonths[m]) return m + 1;
  }
  return 0;
}

// Days from 2000-01-01 to the given civil date (proleptic Gregorian).
long DaysFromJ2000Date(long year, int month, int day) {
  // Howard Hinnant's days_from_civil, shifted to 2000-01-01.
  year -= month <= 2;
  const long era = (year >= 0 ? year : year - 399) / 400;
  const long yoe = year - era * 400;
  const long doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468 - 10957;
}

}  // namespace

int IntegerValue(double value, const std::string& what) {
  if (!(std::abs(value) <= 2147483647.0) || value != std::floor(value)) {
    char text[64];
    std::snprintf(text, sizeof(text), "%.17g", value);
    throw InputError(what + ": " + text + " is not an integer in the range of a NAIF id");
  }
  return static_cast<int>(value);
}

double CalendarSecondsPastJ2000(const std::string& text, const std::string& source) {
  // Day of year: "2015-170T16:15:46.345" (PDS labels), "2015-170 // 16:15".
  bool day_of_year = false;
  if (text.size() >= 8 && text[4] == '-' && std::isdigit(static_cast<unsigned char>(text[5])) &&
      std::isdigit(static_cast<unsigned char>(text[6])) &&
      std::isdigit(static_cast<unsigned char>(text[7])) &&
      (text.size() == 8 || !std::isdigit(static_cast<unsigned char>(text[8])))) {
    day_of_year = true;
  }
  // Split into fields on '-', '/', 'T', ':', ' ' and ','.
  std::vector<std::string> fields;
  std::string current;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    // 'T' separates date and time only between digits (not inside "OCT").
    const bool time_mark = c == 'T' && i > 0 && i + 1 < text.size() &&
                           std::isdigit(static_cast<unsigned char>(text[i - 1])) &&
                           std::isdigit(static_cast<unsigned char>(text[i + 1]));
    if (c == '-' || c == '/' || c == ':' || c == ' ' || c == ',' || time_mark || c == '\t') {
      if (!current.empty()) fields.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) fields.push_back(current);
  const auto fail = [&]() -> double {
    throw InputError(source + ": cannot read the date '" + text.substr(0, 60) +
                     "' (expected e.g. 2015-06-16T15:46:15.123 or 1972-JAN-1)");
  };
  if (day_of_year) fields.insert(fields.begin() + 1, "1");  // month 1, day = day of year
  if (fields.size() < 3 || fields.size() > 6) return fail();
  const auto integer = [&](const std::string& field, long low, long high) -> long {
    char* end = nullptr;
    const long value = std::strtol(field.c_str(), &end, 10);
    if (field.empty() || *end != '\0' || value < low || value > high) fail();
    return value;
  };
  const long year = integer(fields[0], -9999, 9999);
  int month = MonthFromName(fields[1]);
  if (month == 0) month = static_cast<int>(integer(fields[1], 1, 12));
  const int day = static_cast<int>(integer(fields[2], 1, day_of_year ? 366 : 31));
  const long hour = fields.size() > 3 ? integer(fields[3], 0, 23) : 0;
  const long minute = fields.size() > 4 ? integer(fields[4], 0, 59) : 0;
  double second = 0;
  if (fields.size() > 5) {
    char* end = nullptr;
    second = std::strtod(fields[5].c_str(), &end);
    if (*end != '\0' || !(second >= 0 && second < 61)) return fail();
  }
  const long days = DaysFromJ2000Date(year, month, day);
  return (static_cast<double>(days) - 0.5) * 86400.0 + hour * 3600.0 + minute * 60.0 + second;
}

void KernelPool::LoadTextKernel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the text kernel");
  std::string text;
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0));
  if (size > kMaxTextKernelBytes) {
    throw InputError(path + ": " + std::to_string(size) +
                     " bytes, more than a text kernel holds (64 MiB)");
  }
  text.resize(size);
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(size));
  LoadText(text, path);
}

void KernelPool::LoadText(const std::string& text, const std::string& source) {
  std::map<std::string, PoolValues> parsed = values_;
  Parser parser(text, source);
  parser.Parse(parsed);
  values_ = std::move(parsed);  // nothing half-loaded when the kernel is refused
  has_data_section_ = has_data_section_ || parser.saw_data();
}

const PoolValues* KernelPool::Find(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? nullptr : &it->second;
}

std::optional<double> KernelPool::Number(const std::string& name, std::size_t index) const {
  const PoolValues* v = Find(name);
  if (v == nullptr || index >= v->numbers.size()) return std::nullopt;
  return v->numbers[index];
}

std::vector<double> KernelPool::Numbers(const std::string& name) const {
  const PoolValues* v = Find(name);
  return v ? v->numbers : std::vector<double>{};
}

std::optional<std::string> KernelPool::String(const std::string& name, std::size_t index) const {
  const PoolValues* v = Find(name);
  if (v == nullptr || index >= v->strings.size()) return std::nullopt;
  return v->strings[index];
}

std::vector<std::string> KernelPool::Strings(const std::string& name) const {
  const PoolValues* v = Find(name);
  return v ? v->strings : std::vector<std::string>{};
}

std::vector<std::string> KernelPool::NamesWithPrefix(const std::string& prefix) const {
  std::vector<std::string> names;
  for (auto it = values_.lower_bound(prefix);
       it != values_.end() && it->first.rfind(prefix, 0) == 0;
       ++it) {
    names.push_back(it->first);
  }
  return names;
}

}  // namespace celestim::spice
