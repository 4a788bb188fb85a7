// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT

#include "spice/daf.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/errors.h"

namespace celestim::spice {
namespace {

constexpr std::size_t kRecordBytes = 1024;
constexpr std::uint64_t kMaxDafBytes = std::uint64_t{4} << 30;

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the kernel");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<std::uint64_t>(size) > kMaxDafBytes) {
    throw InputError(path + ": cannot read the kernel's size, or it is above 4 GiB");
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(bytes.data(), size);
  if (!in) throw InputError(path + ": read error");
  return bytes;
}

std::string TrimRight(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0' || s.back() == '\r')) s.pop_back();
  return s;
}

std::string KindFromIdWord(const std::string& id_word, const std::string& path) {
  // "DAF/SPK", "DAF/CK", "DAF/PCK"; old files say "NAIF/DAF".
  const std::string id = TrimRight(id_word);
  if (id.rfind("DAF/", 0) == 0) return id.substr(4);
  if (id == "NAIF/DAF") return "";
  throw InputError(path + ": not a DAF kernel (identification word '" + id + "')");
}

// ---- binary --------------------------------------------------------------------------------

class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}

  DafFile Read() {
    if (bytes_.size() < kRecordBytes) Fail("shorter than one 1024-byte record: truncated");
    DafFile file;
    file.path = path_;
    file.kind = KindFromIdWord(bytes_.substr(0, 8), path_);
    const std::string format = TrimRight(bytes_.substr(88, 8));
    if (format == "BIG-IEEE") {
      swap_ = std::endian::native == std::endian::little;
    } else if (format == "LTL-IEEE" || format.empty()) {
      swap_ = std::endian::native == std::endian::big;
    } else {
      Fail("binary format '" + format + "' is neither BIG-IEEE nor LTL-IEEE");
    }
    file.nd = Int32(8);
    file.ni = Int32(12);
    if (file.nd < 0 || file.nd > 124 || file.ni < 2 || file.ni > 250 ||
        file.nd + (file.ni + 1) / 2 > 125) {
      Fail("ND = " + std::to_string(file.nd) + ", NI = " + std::to_string(file.ni) +
           " is not a DAF summary format");
    }
    file.internal_name = TrimRight(bytes_.substr(16, 60));
    const int summary_doubles = file.nd + (file.ni + 1) / 2;
    long record = Int32(76);  // FWARD: the first summary record
    int records_seen = 0;
    const long num_records = static_cast<long>(bytes_.size() / kRecordBytes);
    while (record != 0) {
      if (record < 2 || record > num_records) {
        Fail("summary record " + std::to_string(record) + " lies outside the file's " +
             std::to_string(num_records) + " records: truncated or corrupt");
      }
      if (++records_seen > num_records) Fail("the summary records form a loop");
      const std::size_t base = static_cast<std::size_t>(record - 1) * kRecordBytes;
      const double next = Double(base);
      const double count = Double(base + 16);
      if (!(count >= 0 && count <= 125.0 / summary_doubles) ||
          !(next >= 0 && next <= num_records)) {
        Fail("summary record " + std::to_string(record) + " is corrupt");
      }
      if (record >= num_records)
        Fail("the name record after summary record " + std::to_string(record) + " is missing");
      const std::size_t names = base + kRecordBytes;
      for (int s = 0; s < static_cast<int>(count); ++s) {
        const std::size_t at = base + 24 + static_cast<std::size_t>(s * summary_doubles) * 8;
        DafArray array;
        array.name =
            TrimRight(bytes_.substr(names + static_cast<std::size_t>(s * summary_doubles * 8),
                                    static_cast<std::size_t>(summary_doubles * 8)));
        for (int d = 0; d < file.nd; ++d) array.doubles.push_back(Double(at + 8 * d));
        std::vector<int> ints;
        for (int i = 0; i < file.ni; ++i) ints.push_back(Int32(at + 8 * file.nd + 4 * i));
        const long begin = ints[file.ni - 2], end = ints[file.ni - 1];
        ints.resize(file.ni - 2);
        array.ints = std::move(ints);
        const long available = static_cast<long>(bytes_.size() / 8);
        if (begin < 1 || end < begin - 1 || end > available) {
          Fail("array '" + array.name + "' claims addresses " + std::to_string(begin) + " … " +
               std::to_string(end) + " beyond the file's " + std::to_string(available) +
               " double words: truncated");
        }
        array.data.reserve(static_cast<std::size_t>(end - begin + 1));
        for (long a = begin; a <= end; ++a)
          array.data.push_back(Double(static_cast<std::size_t>(a - 1) * 8));
        file.arrays.push_back(std::move(array));
      }
      record = static_cast<long>(next);
    }
    return file;
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ": " + problem);
  }

  int Int32(std::size_t at) const {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes_.data() + at, 4);
    if (swap_) v = __builtin_bswap32(v);
    return static_cast<int>(v);
  }
  double Double(std::size_t at) const {
    if (at + 8 > bytes_.size()) Fail("truncated: a record ends early");
    std::uint64_t v = 0;
    std::memcpy(&v, bytes_.data() + at, 8);
    if (swap_) v = __builtin_bswap64(v);
    return std::bit_cast<double>(v);
  }

  const std::string& bytes_;
  const std::string& path_;
  bool swap_ = false;
};

// ---- transfer format ---------------------------------------------------------------------------

class TransferReader {
 public:
  TransferReader(const std::string& text, const std::string& path) : text_(text), path_(path) {}

  DafFile Read() {
    DafFile file;
    file.path = path_;
    NextLine();  // "DAFETF NAIF DAF ENCODED TRANSFER FILE"
    file.kind = KindFromIdWord(Unquote(NextLine()), path_);
    const double nd = Number(Unquote(NextLine())), ni = Number(Unquote(NextLine()));
    if (!(nd >= 0 && nd <= 124 && ni >= 2 && ni <= 250)) {
      Fail("ND, NI = " + std::to_string(nd) + ", " + std::to_string(ni) +
           " is not a DAF summary format");
    }
    file.nd = static_cast<int>(nd);
    file.ni = static_cast<int>(ni);
    if (file.nd < 0 || file.nd > 124 || file.ni < 2 || file.ni > 250) {
      Fail("ND = " + std::to_string(file.nd) + ", NI = " + std::to_string(file.ni) +
           " is not a DAF summary format");
    }
    file.internal_name = TrimRight(Unquote(NextLine()));
    while (true) {
      std::string line = NextLine(/*may_end=*/true);
      if (line.empty() && pos_ >= text_.size()) Fail("ends without TOTAL_ARRAYS: truncated");
      if (line.rfind("TOTAL_ARRAYS", 0) == 0) {
        const long total = std::strtol(line.c_str() + 12, nullptr, 10);
        if (total != static_cast<long>(file.arrays.size())) {
          Fail("TOTAL_ARRAYS says " + std::to_string(total) + " arrays, the file holds " +
               std::to_string(file.arrays.size()));
        }
        return file;
      }
      if (line.rfind("BEGIN_ARRAY", 0) != 0)
        Fail("expected BEGIN_ARRAY, read '" + line.substr(0, 40) + "'");
      long index = 0, count = 0;
      if (std::sscanf(line.c_str(), "BEGIN_ARRAY %ld %ld", &index, &count) != 2 || count < 0 ||
          count > 1L << 31) {
        Fail("bad array header '" + line.substr(0, 60) + "'");
      }
      DafArray array;
      array.name = TrimRight(Unquote(NextLine()));
      for (int d = 0; d < file.nd; ++d) array.doubles.push_back(Number(Unquote(NextLine())));
      for (int i = 0; i < file.ni - 2; ++i) {
        const double value = Number(Unquote(NextLine()));
        if (!(std::abs(value) <= std::numeric_limits<int>::max()))
          Fail("summary integer out of range");
        array.ints.push_back(static_cast<int>(value));
      }
      // Data in blocks: a count, then that many numbers; until END_ARRAY.
      while (true) {
        const std::string block = NextLine();
        if (block.rfind("END_ARRAY", 0) == 0) break;
        char* end = nullptr;
        const long n = std::strtol(block.c_str(), &end, 10);
        if (end == block.c_str() || n < 0 || static_cast<long>(array.data.size()) + n > count) {
          Fail("array " + std::to_string(index) + ": block of '" + block.substr(0, 20) +
               "' numbers where " + std::to_string(count) + " are declared");
        }
        for (long k = 0; k < n; ++k) array.data.push_back(Number(Unquote(NextLine())));
      }
      if (static_cast<long>(array.data.size()) != count) {
        Fail("array " + std::to_string(index) + " holds " + std::to_string(array.data.size()) +
             " numbers where " + std::to_string(count) + " are declared");
      }
      file.arrays.push_back(std::move(array));
    }
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ":" + std::to_string(line_) + ": " + problem);
  }

  std::string NextLine(bool may_end = false) {
    if (pos_ >= text_.size()) {
      if (may_end) return "";
      Fail("ends early: truncated");
    }
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    std::string line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    const auto first = line.find_first_not_of(' ');
    return first == std::string::npos ? "" : line.substr(first);
  }

  std::string Unquote(const std::string& s) const {
    if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') return s.substr(1, s.size() - 2);
    return s;
  }

  double Number(const std::string& token) const {
    return DecodeTransferNumber(token, path_ + ":" + std::to_string(line_));
  }

  const std::string& text_;
  const std::string& path_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

double DecodeTransferNumber(const std::string& token, const std::string& where) {
  const auto fail = [&]() -> double {
    throw InputError(where + ": '" + token.substr(0, 40) + "' is not a transfer-format number");
  };
  const std::size_t caret = token.find('^');
  const std::string mantissa = token.substr(0, caret);
  bool negative = false;
  std::size_t i = 0;
  if (i < mantissa.size() && mantissa[i] == '-') {
    negative = true;
    ++i;
  }
  if (i >= mantissa.size() || mantissa.size() - i > 16) return fail();
  // The hexadecimal digits as an integer: a double's 53 bits are at most 14 digits, so the 64-bit
  // integer holds them exactly and its conversion to double is exact too.
  std::uint64_t digits = 0;
  int num_digits = 0;
  for (; i < mantissa.size(); ++i) {
    const int d = HexDigit(mantissa[i]);
    if (d < 0) return fail();
    digits = digits * 16 + static_cast<std::uint64_t>(d);
    ++num_digits;
  }
  long exponent = num_digits;  // an integer: 0.DIGITS × 16^num_digits
  if (caret != std::string::npos) {
    const std::string e = token.substr(caret + 1);
    std::size_t j = 0;
    bool negative_exponent = false;
    if (j < e.size() && e[j] == '-') {
      negative_exponent = true;
      ++j;
    }
    if (j >= e.size() || e.size() - j > 4) return fail();
    long value = 0;
    for (; j < e.size(); ++j) {
      const int d = HexDigit(e[j]);
      if (d < 0) return fail();
      value = value * 16 + d;
    }
    exponent = negative_exponent ? -value : value;
  }
  // value = digits × 16^(exponent − num_digits), exact in binary (powers of two).
  const double value =
      std::ldexp(static_cast<double>(digits), static_cast<int>(4 * (exponent - num_digits)));
  if (!std::isfinite(value)) return fail();
  return negative ? -value : value;
}

DafFile ReadDaf(const std::string& path) {
  const std::string bytes = ReadWholeFile(path);
  if (bytes.rfind("DAFETF", 0) == 0) return TransferReader(bytes, path).Read();
  if (bytes.rfind("DAF/", 0) == 0 || bytes.rfind("NAIF/DAF", 0) == 0) {
    return BinaryReader(bytes, path).Read();
  }
  throw InputError(path + ": neither a binary DAF nor a DAF transfer file");
}

}  // namespace celestim::spice
