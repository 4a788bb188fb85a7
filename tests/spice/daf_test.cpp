// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
// DAF files (spice/daf.h): transfer-format numbers, the real kernels of the shared data, the same
// arrays written here as binary DAFs in both byte orders, and truncated or corrupt files.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "spice/daf.h"
#include "spice_test_support.h"

namespace celestim::spice {
namespace {

using testing::KernelSet;
using testing::ScratchDir;

TEST(TransferNumbers, DecodeExactly) {
  EXPECT_EQ(DecodeTransferNumber("1E8481", "t"), 2000001.0);  // Ceres' NAIF id
  EXPECT_EQ(DecodeTransferNumber("A", "t"), 10.0);
  EXPECT_EQ(DecodeTransferNumber("-CB", "t"), -203.0);  // Dawn
  EXPECT_EQ(DecodeTransferNumber("0^0", "t"), 0.0);
  EXPECT_EQ(DecodeTransferNumber("1^1", "t"), 1.0);
  EXPECT_EQ(DecodeTransferNumber("23^2", "t"), 35.0);
  EXPECT_EQ(DecodeTransferNumber("8^0", "t"), 0.5);
  EXPECT_EQ(DecodeTransferNumber("-8^-1", "t"), -0.5 / 16);
  // 14 hexadecimal digits: every bit of a double.
  EXPECT_EQ(DecodeTransferNumber("1D164E7A93918D^8", "t"),
            std::ldexp(static_cast<double>(0x1D164E7A93918DULL), 4 * (8 - 14)));
  for (const char* bad : {"", "^", "G1^2", "1^", "1^G", "--1", "12345678901234567^1"}) {
    EXPECT_THROW(DecodeTransferNumber(bad, "t"), InputError) << bad;
  }
}

// A binary DAF of `file`'s arrays: file record, one summary and one name record, then the data.
std::string BinaryDaf(const DafFile& file, bool big_endian) {
  const int ss = file.nd + (file.ni + 1) / 2;
  EXPECT_LE(static_cast<int>(file.arrays.size()) * ss, 125 - 3);
  std::string bytes(3 * 1024, '\0');
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  const auto put32 = [&](std::size_t at, std::int32_t v) {
    auto u = static_cast<std::uint32_t>(v);
    if (swap) u = __builtin_bswap32(u);
    std::memcpy(bytes.data() + at, &u, 4);
  };
  const auto put64 = [&](std::size_t at, double v) {
    auto u = std::bit_cast<std::uint64_t>(v);
    if (swap) u = __builtin_bswap64(u);
    if (bytes.size() < at + 8) bytes.resize(at + 8, '\0');
    std::memcpy(bytes.data() + at, &u, 8);
  };
  const std::string id = "DAF/" + file.kind + std::string(8, ' ');
  bytes.replace(0, 8, id.substr(0, 8));
  put32(8, file.nd);
  put32(12, file.ni);
  bytes.replace(16, 60, (file.internal_name + std::string(60, ' ')).substr(0, 60));
  put32(76, 2);
  put32(80, 2);
  bytes.replace(88, 8, big_endian ? "BIG-IEEE" : "LTL-IEEE");
  // Summary record 2, names in record 3, data from record 4 (double-word address 385).
  put64(1024, 0);
  put64(1024 + 8, 0);
  put64(1024 + 16, static_cast<double>(file.arrays.size()));
  long address = 3 * 128 + 1;
  for (std::size_t a = 0; a < file.arrays.size(); ++a) {
    const DafArray& array = file.arrays[a];
    const std::size_t at = 1024 + 24 + a * ss * 8;
    for (int d = 0; d < file.nd; ++d) put64(at + 8 * d, array.doubles[d]);
    for (int i = 0; i < file.ni - 2; ++i) put32(at + 8 * file.nd + 4 * i, array.ints[i]);
    const long end = address + static_cast<long>(array.data.size()) - 1;
    put32(at + 8 * file.nd + 4 * (file.ni - 2), static_cast<std::int32_t>(address));
    put32(at + 8 * file.nd + 4 * (file.ni - 1), static_cast<std::int32_t>(end));
    bytes.replace(2048 + a * ss * 8, array.name.size(), array.name);
    for (std::size_t k = 0; k < array.data.size(); ++k) {
      put64(static_cast<std::size_t>(address - 1 + static_cast<long>(k)) * 8, array.data[k]);
    }
    address = end + 1;
  }
  bytes.resize((bytes.size() + 1023) / 1024 * 1024, '\0');
  return bytes;
}

TEST(Daf, TransferAndBinaryFormsGiveIdenticalArrays) {
  const std::string dir = KernelSet("dawn_fc2_ceres_FC21A0038582");
  SKIP_WITHOUT_KERNEL_SET(dir);
  const DafFile transfer = ReadDaf(dir + "/FC21A0038582_15170161546F6F_1.xsp");
  EXPECT_EQ(transfer.kind, "SPK");
  EXPECT_EQ(transfer.nd, 2);
  EXPECT_EQ(transfer.ni, 6);
  ASSERT_EQ(transfer.arrays.size(), 3u);
  const DafArray& ceres = transfer.arrays[0];
  EXPECT_EQ(ceres.ints, (std::vector<int>{2000001, 10, 1, 2}));  // Ceres − Sun, J2000, type 2
  EXPECT_EQ(transfer.arrays[1].ints[0], -203);                   // Dawn
  EXPECT_EQ(transfer.arrays[1].data.size(), 1009u);              // in two blocks
  ScratchDir scratch;
  for (const bool big_endian : {false, true}) {
    const DafFile binary = ReadDaf(
        scratch.Write(big_endian ? "big.bsp" : "little.bsp", BinaryDaf(transfer, big_endian)));
    ASSERT_EQ(binary.arrays.size(), transfer.arrays.size());
    for (std::size_t a = 0; a < binary.arrays.size(); ++a) {
      EXPECT_EQ(binary.arrays[a].name, transfer.arrays[a].name);
      EXPECT_EQ(binary.arrays[a].doubles, transfer.arrays[a].doubles);
      EXPECT_EQ(binary.arrays[a].ints, transfer.arrays[a].ints);
      EXPECT_EQ(binary.arrays[a].data, transfer.arrays[a].data) << "bit for bit";
    }
  }
}

TEST(Daf, ReadsARealBinaryPck) {
  const std::string dir = KernelSet("kaguya_mi_MNA_2B2_01_04192S136E3573");
  SKIP_WITHOUT_KERNEL_SET(dir);
  const DafFile pck = ReadDaf(dir + "/moon_pa_de421_1900-2050.bpc");
  EXPECT_EQ(pck.kind, "PCK");
  EXPECT_EQ(pck.nd, 2);
  EXPECT_EQ(pck.ni, 5);
  ASSERT_FALSE(pck.arrays.empty());
  EXPECT_EQ(pck.arrays[0].ints[0], 31006);  // MOON_PA_DE421
  EXPECT_EQ(pck.arrays[0].ints[2], 2);      // Chebyshev angles
  // 1900-01-01 … 2051-01-01 in TDB seconds past J2000.
  EXPECT_NEAR(pck.arrays.front().doubles[0], -3155716758.8, 1e5);
  EXPECT_NEAR(pck.arrays.back().doubles[1], 1609416000.0, 1e3);
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadDaf(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Daf, TruncatedAndCorruptFilesAreRefusedNamingTheFile) {
  const std::string dir = KernelSet("dawn_fc2_ceres_FC21A0038582");
  SKIP_WITHOUT_KERNEL_SET(dir);
  std::ifstream in(dir + "/FC21A0038582_15170161546F6F_0.xsp");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ScratchDir scratch;
  const std::string cut = scratch.Write("cut.xsp", text.substr(0, text.size() / 2));
  EXPECT_NE(ErrorOf(cut).find("cut.xsp"), std::string::npos) << ErrorOf(cut);
  EXPECT_NE(ErrorOf(cut).find("truncated"), std::string::npos) << ErrorOf(cut);
  std::string bad_number = text;
  bad_number.replace(bad_number.find("'1D141DC^8'"), 11, "'1D141XC^8'");
  EXPECT_NE(ErrorOf(scratch.Write("bad.xsp", bad_number))
                .find("'1D141XC^8' is not a transfer-format number"),
            std::string::npos);
  const DafFile file = ReadDaf(dir + "/FC21A0038582_15170161546F6F_0.xsp");
  const std::string binary = BinaryDaf(file, false);
  const std::string short_binary =
      scratch.Write("short.bsp", binary.substr(0, binary.size() - 1024));
  EXPECT_NE(ErrorOf(short_binary).find("truncated"), std::string::npos) << ErrorOf(short_binary);
  EXPECT_NE(ErrorOf(scratch.Write("text.bsp", "hello")).find("neither a binary DAF"),
            std::string::npos);
}

}  // namespace
}  // namespace celestim::spice
