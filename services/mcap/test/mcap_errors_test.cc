// Malformed files: every error names the right byte offset. Also the
// tolerant cases (unknown opcodes, records longer than the known fields).

#include <gtest/gtest.h>

#include <string>

#include "mcap_test_util.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"

namespace tendril::mcap {
namespace {

using test::GetLe;
using test::PutLe;
using test::PutRecord;
using test::PutStr;
using Bytes = std::vector<std::uint8_t>;

const Bytes kMagicBytes = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// The McapError thrown by reading `bytes` (fails the test if none is).
McapError ErrorOf(const Bytes& bytes) {
  try {
    McapReader::FromBytes(bytes);
  } catch (const McapError& e) {
    return e;
  }
  ADD_FAILURE() << "no McapError";
  return McapError("none");
}

Bytes SchemaRecord(std::uint16_t id, const Bytes& padding = {}) {
  Bytes c;
  PutLe(&c, id, 2);
  PutStr(&c, "pkg/msg/T");
  PutStr(&c, "ros2msg");
  PutStr(&c, "int32 x");
  c.insert(c.end(), padding.begin(), padding.end());
  return c;
}
Bytes ChannelRecord(std::uint16_t id, std::uint16_t schema,
                    const Bytes& padding = {}) {
  Bytes c;
  PutLe(&c, id, 2);
  PutLe(&c, schema, 2);
  PutStr(&c, "/tendril/t");
  PutStr(&c, "cdr");
  PutLe(&c, 0, 4);  // empty metadata map
  c.insert(c.end(), padding.begin(), padding.end());
  return c;
}
Bytes MessageRecord(std::uint16_t channel, std::uint64_t t,
                    const std::string& data) {
  Bytes c;
  PutLe(&c, channel, 2);
  PutLe(&c, 7, 4);
  PutLe(&c, t, 8);
  PutLe(&c, t, 8);
  c.insert(c.end(), data.begin(), data.end());
  return c;
}
// Ends a file: Data End (with a CRC when asked), an empty summary, Footer.
void Finish(Bytes* b, bool crc) {
  Bytes de;
  PutLe(&de, crc ? test::BitwiseCrc32(b->data(), b->size()) : 0, 4);
  PutRecord(b, 0x0F, de);
  Bytes f;
  PutLe(&f, 0, 8);
  PutLe(&f, 0, 8);
  PutLe(&f, 0, 4);
  PutRecord(b, 0x02, f);
  b->insert(b->end(), kMagicBytes.begin(), kMagicBytes.end());
}
Bytes Start() {
  Bytes b = kMagicBytes;
  Bytes h;
  PutStr(&h, "ros2");
  PutStr(&h, "hand-made");
  PutRecord(&b, 0x01, h);
  return b;
}

TEST(McapToleranceTest, SkipsUnknownOpcodesAndPadding) {
  Bytes b = kMagicBytes;
  Bytes h;
  PutStr(&h, "ros2");
  PutStr(&h, "hand-made");
  h.insert(h.end(), {1, 2, 3});  // a future header field
  PutRecord(&b, 0x01, h);
  PutRecord(&b, 0x80, {9, 9, 9, 9});  // private record
  PutRecord(&b, 0x42, {});            // reserved, unknown
  PutRecord(&b, 0x03, SchemaRecord(1, {0xAA, 0xBB, 0xCC, 0xDD, 0xEE}));
  PutRecord(&b, 0x04, ChannelRecord(0, 1, {0x01, 0x02}));
  PutRecord(&b, 0x05, MessageRecord(0, 20, "late"));
  // A chunk (no compression) holding an unknown record and a message, with
  // four bytes of a future field after `records`.
  Bytes inner;
  PutRecord(&inner, 0x81, {5, 5});
  PutRecord(&inner, 0x05, MessageRecord(0, 10, "early"));
  Bytes chunk;
  PutLe(&chunk, 10, 8);
  PutLe(&chunk, 10, 8);
  PutLe(&chunk, inner.size(), 8);
  PutLe(&chunk, test::BitwiseCrc32(inner.data(), inner.size()), 4);
  PutStr(&chunk, "");
  PutLe(&chunk, inner.size(), 8);
  chunk.insert(chunk.end(), inner.begin(), inner.end());
  chunk.insert(chunk.end(), {0, 0, 0, 0});
  PutRecord(&b, 0x06, chunk);
  Finish(&b, true);

  const McapReader r = McapReader::FromBytes(b);
  EXPECT_EQ(r.header().library, "hand-made");
  ASSERT_EQ(r.schemas().size(), 1u);
  EXPECT_EQ(
      std::string(r.schemas().at(1).data.begin(), r.schemas().at(1).data.end()),
      "int32 x");
  std::vector<std::string> got;
  r.ForEachMessage([&](const MessageView& m) {
    got.emplace_back(m.data.begin(), m.data.end());
  });
  EXPECT_EQ(got, (std::vector<std::string>{"early", "late"}));
  EXPECT_FALSE(r.has_summary());
}

TEST(McapErrorTest, ChannelWithMissingSchemaNamesItsOffset) {
  Bytes b = Start();
  PutRecord(&b, 0x03, SchemaRecord(1));
  const std::uint64_t at = b.size();
  PutRecord(&b, 0x04, ChannelRecord(3, 7));
  Finish(&b, false);
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), at);
  EXPECT_NE(std::string(e.what()).find("refers to schema 7"), std::string::npos)
      << e.what();
  EXPECT_NE(std::string(e.what()).find("offset " + std::to_string(at)),
            std::string::npos);
}

TEST(McapErrorTest, MessageOnUnknownChannelNamesItsOffset) {
  Bytes b = Start();
  const std::uint64_t at = b.size();
  PutRecord(&b, 0x05, MessageRecord(4, 1, "x"));
  Finish(&b, false);
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), at);
  EXPECT_NE(std::string(e.what()).find("channel 4"), std::string::npos);
}

TEST(McapErrorTest, BadMagicAndShortRecords) {
  Bytes b = Start();
  b[1] = 'X';
  EXPECT_EQ(ErrorOf(b).offset(), 0u);
  EXPECT_EQ(ErrorOf(Bytes{0x89, 'M'}).offset(), 0u);
  // A schema record too short for its name.
  Bytes c = Start();
  const std::uint64_t at = c.size();
  PutRecord(&c, 0x03, {1, 0, 50, 0, 0, 0, 'a'});
  Finish(&c, false);
  const McapError e = ErrorOf(c);
  EXPECT_EQ(e.offset(), at + 9 + 2 + 4);  // where the 50-byte name would be
  EXPECT_NE(std::string(e.what()).find("too short"), std::string::npos);
}

class McapFileErrorTest : public ::testing::Test {
 protected:
  Bytes Write(McapWriterOptions o) {
    const std::string path = dir_.File("f.mcap");
    test::WriteTestFile(path, o, 200);
    return test::ReadAll(path);
  }
  test::TempDir dir_;
};

TEST_F(McapFileErrorTest, TruncatedFileNamesTheIncompleteRecord) {
  McapWriterOptions o;
  o.chunk_size = 2000;
  const Bytes full = Write(o);
  const McapReader r = McapReader::FromBytes(full);
  ASSERT_GT(r.chunk_indexes().size(), 4u);
  const ChunkIndex& ci = r.chunk_indexes()[3];
  // Cut in the middle of chunk 3: the error is at the chunk's start.
  Bytes cut(full.begin(),
            full.begin() + ci.chunk_start_offset + ci.chunk_length / 2);
  McapError e = ErrorOf(cut);
  EXPECT_EQ(e.offset(), ci.chunk_start_offset);
  EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos)
      << e.what();
  // Cut inside the trailing magic.
  cut.assign(full.begin(), full.end() - 3);
  e = ErrorOf(cut);
  EXPECT_EQ(e.offset(), full.size() - 8);
  EXPECT_NE(std::string(e.what()).find("trailing magic"), std::string::npos);
  // Cut exactly after the last chunk's message indexes.
  const ChunkIndex& last = r.chunk_indexes().back();
  const std::uint64_t after =
      last.chunk_start_offset + last.chunk_length + last.message_index_length;
  cut.assign(full.begin(), full.begin() + after);
  // (A Metadata record follows the last chunk.)
  e = ErrorOf(cut);
  EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos);
  EXPECT_EQ(e.offset(), after);
}

TEST_F(McapFileErrorTest, ChunkCrcMismatchNamesTheChunk) {
  McapWriterOptions o;
  o.chunk_size = 2000;
  o.compression = "";
  Bytes b = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(b).chunk_indexes()[2];
  b[ci.chunk_start_offset + ci.chunk_length - 5] ^= 0x01;  // payload byte
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), ci.chunk_start_offset);
  EXPECT_NE(std::string(e.what()).find("chunk CRC mismatch"), std::string::npos)
      << e.what();
}

TEST_F(McapFileErrorTest, DataSectionCrcMismatchNamesDataEnd) {
  McapWriterOptions o;
  o.use_chunks = false;
  Bytes b = Write(o);
  const std::uint64_t footer = b.size() - 8 - 29;
  const std::uint64_t data_end = GetLe(b, footer + 9, 8) - 13;
  ASSERT_EQ(b[data_end], 0x0F);
  b[data_end - 300] ^= 0x40;  // inside some message payload
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), data_end);
  EXPECT_NE(std::string(e.what()).find("data section CRC mismatch"),
            std::string::npos)
      << e.what();
  // Without CRC validation the same file reads.
  EXPECT_NO_THROW(McapReader::FromBytes(b, {.validate_crcs = false}));
}

TEST_F(McapFileErrorTest, SummaryCrcMismatchNamesTheFooter) {
  Bytes b = Write({});
  const std::uint64_t footer = b.size() - 8 - 29;
  const std::uint64_t summary = GetLe(b, footer + 9, 8);
  b[summary + 20] ^= 0x01;  // inside the first summary Schema copy's name
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), footer);
  EXPECT_NE(std::string(e.what()).find("summary CRC mismatch"),
            std::string::npos)
      << e.what();
}

TEST_F(McapFileErrorTest, UnknownCompressionNamesTheChunk) {
  McapWriterOptions o;
  o.compression = "lz4";
  o.chunk_size = 2000;
  Bytes b = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(b).chunk_indexes()[0];
  // Chunk content: 3 x u64, u32 crc, then the string "lz4".
  const std::uint64_t name_at = ci.chunk_start_offset + 9 + 28 + 4;
  ASSERT_EQ(b[name_at], 'l');
  b[name_at] = 'x';
  const McapError e = ErrorOf(b);
  EXPECT_EQ(e.offset(), ci.chunk_start_offset);
  EXPECT_NE(std::string(e.what()).find("unknown compression 'xz4'"),
            std::string::npos)
      << e.what();
}

TEST(McapErrorTest, OpenNamesAMissingFile) {
  try {
    McapReader::Open("/nonexistent/dir/x.mcap");
    FAIL();
  } catch (const McapError& e) {
    EXPECT_FALSE(e.has_offset());
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.mcap"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace tendril::mcap
