#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "mcap_test_util.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_info.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/mcap/mcap_writer.h"

namespace tendril::mcap {
namespace {

using test::GetLe;
using test::TestMessage;

std::vector<TestMessage> ReadMessages(const McapReader& r) {
  std::vector<TestMessage> out;
  r.ForEachMessage([&](const MessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time,
                   std::vector<std::uint8_t>(m.data.begin(), m.data.end())});
  });
  return out;
}

// The expected reading order: log time, ties in the order written.
std::vector<TestMessage> LogTimeOrder(std::vector<TestMessage> v) {
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) {
    return a.log_time < b.log_time;
  });
  return v;
}

struct Variant {
  const char* name;
  std::string compression;
  bool use_chunks;
  std::uint64_t chunk_size;
};

class RoundTripTest : public ::testing::TestWithParam<Variant> {};

TEST_P(RoundTripTest, MessagesComeBackInLogTimeOrder) {
  const Variant& v = GetParam();
  test::TempDir dir;
  const std::string path = dir.File("a.mcap");
  McapWriterOptions o;
  o.compression = v.compression;
  o.use_chunks = v.use_chunks;
  o.chunk_size = v.chunk_size;
  const auto written = test::WriteTestFile(path, o, 500);
  const McapReader r = McapReader::Open(path);
  EXPECT_EQ(r.header().profile, "ros2");
  ASSERT_EQ(r.schemas().size(), 2u);
  EXPECT_EQ(r.schemas().at(1).name, "std_msgs/msg/String");
  EXPECT_EQ(
      std::string(r.schemas().at(2).data.begin(), r.schemas().at(2).data.end()),
      "float64 x\nint32 y\n");
  ASSERT_EQ(r.channels().size(), 2u);
  EXPECT_EQ(r.channels().at(0).topic, "/tendril/a");
  EXPECT_EQ(r.channels().at(0).metadata.at("offered_qos_profiles"),
            "- depth: 1\n");
  EXPECT_EQ(r.channels().at(1).schema_id, 2);
  const auto read = ReadMessages(r);
  const auto expected = LogTimeOrder(written);
  ASSERT_EQ(read.size(), expected.size());
  EXPECT_TRUE(read == expected);
  // The input really had out-of-order and equal times.
  EXPECT_FALSE(std::is_sorted(
      written.begin(), written.end(),
      [](const auto& a, const auto& b) { return a.log_time < b.log_time; }));
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].name, "recorder");
  EXPECT_EQ(r.metadata()[0].metadata.at("lost_samples"), "0");

  // Stored statistics equal what was read and what was written.
  ASSERT_TRUE(r.stored_statistics().has_value());
  const Statistics& st = *r.stored_statistics();
  EXPECT_EQ(st, r.statistics());
  EXPECT_EQ(st.message_count, 500u);
  std::uint64_t on_b = 0;
  for (const auto& m : written) on_b += m.channel == 1;
  EXPECT_EQ(st.channel_message_counts.at(1), on_b);
  EXPECT_EQ(st.channel_message_counts.at(0), 500 - on_b);
  EXPECT_EQ(st.message_start_time, expected.front().log_time);
  EXPECT_EQ(st.message_end_time, expected.back().log_time);
  EXPECT_EQ(st.metadata_count, 1u);
  if (v.use_chunks) {
    EXPECT_GT(st.chunk_count, v.chunk_size < 4096 ? 10u : 0u);
    EXPECT_EQ(r.chunk_indexes().size(), st.chunk_count);
  } else {
    EXPECT_EQ(st.chunk_count, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Variants, RoundTripTest,
    ::testing::Values(Variant{"zstd", "zstd", true, 4 << 20},
                      Variant{"zstd_small", "zstd", true, 2000},
                      Variant{"lz4_small", "lz4", true, 2000},
                      Variant{"none_small", "", true, 2000},
                      Variant{"unchunked", "zstd", false, 2000}),
    [](const auto& p) { return std::string(p.param.name); });

// Checks the file's structure byte by byte with this test's own parsing and
// CRC: magic, footer, summary offsets, chunk and message indexes, CRCs.
TEST(RoundTripTest, IndexesAndCrcsPointWhereTheSpecSays) {
  test::TempDir dir;
  const std::string path = dir.File("a.mcap");
  McapWriterOptions o;
  o.chunk_size = 3000;
  test::WriteTestFile(path, o, 300);
  const auto b = test::ReadAll(path);
  const std::size_t n = b.size();
  const std::vector<std::uint8_t> magic = {0x89, 'M', 'C',  'A',
                                           'P',  '0', '\r', '\n'};
  ASSERT_TRUE(std::equal(magic.begin(), magic.end(), b.begin()));
  ASSERT_TRUE(std::equal(magic.begin(), magic.end(), b.end() - 8));
  // Footer: opcode, length 20, summary_start, summary_offset_start, crc.
  const std::size_t footer = n - 8 - 29;
  ASSERT_EQ(b[footer], 0x02);
  ASSERT_EQ(GetLe(b, footer + 1, 8), 20u);
  const std::uint64_t summary_start = GetLe(b, footer + 9, 8);
  const std::uint64_t offsets_start = GetLe(b, footer + 17, 8);
  EXPECT_EQ(GetLe(b, footer + 25, 4),
            test::BitwiseCrc32(b.data() + summary_start,
                               footer + 25 - summary_start));
  // Data End just before the summary, with the CRC of everything before it.
  const std::size_t data_end = summary_start - 13;
  ASSERT_EQ(b[data_end], 0x0F);
  EXPECT_EQ(GetLe(b, data_end + 9, 4), test::BitwiseCrc32(b.data(), data_end));
  // Summary offsets: each group starts with its opcode and the groups tile
  // the summary section exactly.
  std::set<int> groups;
  std::uint64_t covered = 0;
  for (std::uint64_t p = offsets_start; p < footer;) {
    ASSERT_EQ(b[p], 0x0E);
    const int op = b[p + 9];
    const std::uint64_t start = GetLe(b, p + 10, 8);
    const std::uint64_t len = GetLe(b, p + 18, 8);
    EXPECT_EQ(b[start], op);
    covered += len;
    groups.insert(op);
    p += 9 + GetLe(b, p + 1, 8);
  }
  EXPECT_EQ(covered, offsets_start - summary_start);
  EXPECT_EQ(groups, (std::set<int>{0x03, 0x04, 0x08, 0x0B, 0x0D}));
  // Every chunk index points at a chunk followed by its message indexes.
  const McapReader r = McapReader::Open(path);
  ASSERT_GT(r.chunk_indexes().size(), 3u);
  for (const ChunkIndex& ci : r.chunk_indexes()) {
    EXPECT_EQ(b[ci.chunk_start_offset], 0x06);
    EXPECT_EQ(9 + GetLe(b, ci.chunk_start_offset + 1, 8), ci.chunk_length);
    EXPECT_EQ(ci.compression, "zstd");
    std::uint64_t total = 0;
    for (const auto& [channel, off] : ci.message_index_offsets) {
      EXPECT_EQ(b[off], 0x07);
      EXPECT_EQ(GetLe(b, off + 9, 2), channel);
      total += 9 + GetLe(b, off + 1, 8);
    }
    EXPECT_EQ(total, ci.message_index_length);
  }
}

TEST(RoundTripTest, EmptyFileIsValid) {
  test::TempDir dir;
  const std::string path = dir.File("e.mcap");
  { McapWriter w(path); }  // the destructor finishes the file
  const McapReader r = McapReader::Open(path);
  EXPECT_EQ(r.statistics().message_count, 0u);
  int visited = 0;
  r.ForEachMessage([&](const MessageView&) { ++visited; });
  EXPECT_EQ(visited, 0);
}

TEST(RoundTripTest, WriterRejectsUnknownIds) {
  test::TempDir dir;
  McapWriter w(dir.File("x.mcap"));
  EXPECT_THROW(w.AddChannel(3, "/t", "cdr", {}), McapError);
  const std::uint8_t d[1] = {1};
  EXPECT_THROW(w.WriteMessage(0, 0, 0, 0, d), McapError);
  EXPECT_THROW(McapWriter(dir.File("y.mcap"), {.compression = "brotli"}),
               McapError);
}

TEST(McapInfoTest, SummaryCountsTopicsAndRates) {
  test::TempDir dir;
  const std::string path = dir.File("a.mcap");
  McapWriter w(path);
  const auto s =
      w.AddSchema("std_msgs/msg/String", "ros2msg", std::string("string data"));
  const auto a = w.AddChannel(s, "/tendril/a", "cdr", {});
  const auto b = w.AddChannel(s, "/tendril/b", "cdr", {});
  const std::uint8_t d[4] = {0, 1, 0, 0};
  // 2 s long: /a at 10 Hz (21 messages), /b 5 messages.
  for (int i = 0; i <= 20; ++i)
    w.WriteMessage(a, i, 5'000'000'000ull + i * 100'000'000ull, 0, d);
  for (int i = 0; i < 5; ++i)
    w.WriteMessage(b, i, 5'500'000'000ull + i * 1000, 0, d);
  w.Close();
  const McapSummary sum = SummarizeMcap(McapReader::Open(path));
  EXPECT_EQ(sum.message_count, 26u);
  EXPECT_DOUBLE_EQ(sum.duration_s, 2.0);
  ASSERT_EQ(sum.topics.size(), 2u);
  EXPECT_EQ(sum.topics[0].topic, "/tendril/a");
  EXPECT_EQ(sum.topics[0].message_count, 21u);
  EXPECT_DOUBLE_EQ(sum.topics[0].rate_hz, 10.5);
  EXPECT_EQ(sum.topics[1].message_count, 5u);
  EXPECT_EQ(sum.topics[1].schema_name, "std_msgs/msg/String");
  const std::string text = FormatMcapSummary(sum);
  EXPECT_NE(text.find("/tendril/b"), std::string::npos);
  EXPECT_NE(text.find("duration:  2.000 s"), std::string::npos);
  EXPECT_NE(text.find("zstd: 1"), std::string::npos);
}

}  // namespace
}  // namespace tendril::mcap
