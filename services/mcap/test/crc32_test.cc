#include "tendril/mcap/crc32.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "mcap_test_util.h"

namespace tendril::mcap {
namespace {

std::uint32_t Of(const std::string& s) {
  return ComputeCrc32(s.data(), s.size());
}

TEST(Crc32Test, KnownVectors) {
  // The CRC-32/ISO-HDLC check value and published zlib crc32 values.
  EXPECT_EQ(Of("123456789"), 0xCBF43926u);
  EXPECT_EQ(Of(""), 0u);
  EXPECT_EQ(Of("a"), 0xE8B7BE43u);
  EXPECT_EQ(Of("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  EXPECT_EQ(Of(std::string(32, '\0')), 0x190A55ADu);
  EXPECT_EQ(Of(std::string(32, '\xFF')), 0xFF6CAB0Bu);
}

TEST(Crc32Test, MatchesBitwiseDefinitionForAnySplit) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> data(rng() % 3000);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    const std::uint32_t expected = test::BitwiseCrc32(data.data(), data.size());
    EXPECT_EQ(ComputeCrc32(data.data(), data.size()), expected);
    Crc32 crc;
    std::size_t at = 0;
    while (at < data.size()) {
      const std::size_t n = std::min<std::size_t>(rng() % 29, data.size() - at);
      crc.Update(data.data() + at, n);
      at += n;
    }
    EXPECT_EQ(crc.Value(), expected);
  }
}

TEST(Crc32Test, ResetStartsOver) {
  Crc32 crc;
  crc.Update("xyz", 3);
  crc.Reset();
  crc.Update("123456789", 9);
  EXPECT_EQ(crc.Value(), 0xCBF43926u);
}

}  // namespace
}  // namespace tendril::mcap
