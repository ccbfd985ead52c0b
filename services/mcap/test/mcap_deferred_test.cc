// McapReader with check_chunks_on_open = false: Open indexes chunks from
// their Message Index records without decompressing them, ForEachMessage
// decompresses and checks each chunk. The messages must equal the ones
// written, and a bad chunk must give the error the eager Open gives.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "mcap_test_util.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"

namespace tendril::mcap {
namespace {

using test::GetLe;
using test::PutLe;
using Bytes = std::vector<std::uint8_t>;

constexpr McapReaderOptions kDeferred{.check_chunks_on_open = false};

struct Seen {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log_time;
  std::uint64_t publish_time;
  Bytes data;
  bool operator==(const Seen&) const = default;
};

std::vector<Seen> ReadAll(const McapReader& r) {
  std::vector<Seen> out;
  r.ForEachMessage([&](const MessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time,
                   Bytes(m.data.begin(), m.data.end())});
  });
  return out;
}

// What the writer was given, in log-time order, ties in write order.
std::vector<Seen> Expected(const std::vector<test::TestMessage>& written) {
  std::vector<Seen> out;
  for (const auto& m : written) {
    out.push_back({m.channel, m.sequence, m.log_time, m.publish_time, m.data});
  }
  std::stable_sort(out.begin(), out.end(), [](const Seen& a, const Seen& b) {
    return a.log_time < b.log_time;
  });
  return out;
}

// The error message of an eager Open of `b` ("" if none).
std::string EagerError(const Bytes& b, McapReaderOptions o = {}) {
  try {
    McapReader::FromBytes(b, o);
  } catch (const McapError& e) {
    return e.what();
  }
  return "";
}

// The error of a deferred read of `b`: Open must succeed and
// ForEachMessage throw ("" if it does not). `visited` counts the messages
// seen before the error.
std::string DeferredError(const Bytes& b, McapReaderOptions o,
                          std::size_t* visited = nullptr) {
  o.check_chunks_on_open = false;
  const McapReader r = McapReader::FromBytes(b, o);
  EXPECT_GT(r.deferred_chunk_count(), 0u);
  std::size_t n = 0;
  try {
    r.ForEachMessage([&](const MessageView&) { ++n; });
  } catch (const McapError& e) {
    if (visited != nullptr) *visited = n;
    return e.what();
  }
  return "";
}

// Zeroes the Data End record's CRC ("none"); false when there is none.
bool ZeroDataEndCrc(Bytes* b) {
  // Data End: opcode 0x0F, length 4, the CRC.
  for (std::uint64_t at = 8; at + 13 <= b->size();) {
    const std::uint64_t len = GetLe(*b, at + 1, 8);
    if ((*b)[at] == 0x0F) {
      for (int i = 0; i < 4; ++i) (*b)[at + 9 + i] = 0;
      return true;
    }
    at += 9 + len;
  }
  return false;
}

class McapDeferredTest : public ::testing::Test {
 protected:
  Bytes Write(McapWriterOptions o, std::uint32_t count = 300) {
    const std::string path = dir_.File("f.mcap");
    written_ = test::WriteTestFile(path, o, count);
    return test::ReadAll(path);
  }
  // An uncompressed file of 2000-byte chunks with one payload byte of
  // chunk `n` flipped; `ci` gets that chunk's index.
  Bytes WriteWithAFlippedByte(std::size_t n, ChunkIndex* ci) {
    McapWriterOptions o;
    o.chunk_size = 2000;
    o.compression = "";
    Bytes b = Write(o);
    *ci = McapReader::FromBytes(b).chunk_indexes()[n];
    b[ci->chunk_start_offset + ci->chunk_length - 5] ^= 0x01;
    return b;
  }
  test::TempDir dir_;
  std::vector<test::TestMessage> written_;
};

TEST_F(McapDeferredTest, SameMessagesAndCountsAsWrittenForEveryCompression) {
  for (const std::string compression : {"zstd", "lz4", ""}) {
    SCOPED_TRACE("compression '" + compression + "'");
    McapWriterOptions o;
    o.compression = compression;
    o.chunk_size = 1500;  // many chunks; log times overlap across them
    const Bytes b = Write(o);
    const McapReader eager = McapReader::FromBytes(b);
    const McapReader lazy = McapReader::FromBytes(b, kDeferred);
    ASSERT_GT(lazy.chunk_indexes().size(), 10u);
    EXPECT_EQ(eager.deferred_chunk_count(), 0u);
    EXPECT_EQ(lazy.deferred_chunk_count(), lazy.chunk_indexes().size());
    const std::vector<Seen> expected = Expected(written_);
    EXPECT_EQ(ReadAll(lazy), expected);
    EXPECT_EQ(ReadAll(lazy), expected);  // a second pass reads again
    EXPECT_EQ(ReadAll(eager), expected);
    EXPECT_EQ(lazy.statistics(), eager.statistics());
    ASSERT_TRUE(lazy.stored_statistics().has_value());
    EXPECT_EQ(lazy.statistics(), *lazy.stored_statistics());
    EXPECT_EQ(lazy.channels(), eager.channels());
    EXPECT_EQ(lazy.schemas(), eager.schemas());
    EXPECT_EQ(lazy.metadata(), eager.metadata());
  }
}

TEST_F(McapDeferredTest, UnchunkedFileReadsTheSame) {
  McapWriterOptions o;
  o.use_chunks = false;
  const Bytes b = Write(o);
  const McapReader lazy = McapReader::FromBytes(b, kDeferred);
  EXPECT_EQ(lazy.deferred_chunk_count(), 0u);
  EXPECT_EQ(ReadAll(lazy), Expected(written_));
}

TEST_F(McapDeferredTest, ChunkCrcMismatchIsTheEagerErrorInForEachMessage) {
  ChunkIndex ci;
  const Bytes b = WriteWithAFlippedByte(2, &ci);
  // The data section CRC catches the flip in Open; the deferred Open then
  // checks the chunks as the eager one does, so both name the chunk.
  const std::string eager = EagerError(b);
  ASSERT_NE(eager.find("chunk CRC mismatch"), std::string::npos) << eager;
  EXPECT_EQ(EagerError(b, kDeferred), eager);
  // Without the data section CRC (Data End's set to 0), the chunk CRC.
  Bytes b2 = b;
  ASSERT_TRUE(ZeroDataEndCrc(&b2));
  const std::string eager2 = EagerError(b2);
  EXPECT_EQ(eager2, eager);
  ASSERT_NE(eager2.find("offset " + std::to_string(ci.chunk_start_offset)),
            std::string::npos)
      << eager2;
  std::size_t visited = 0;
  EXPECT_EQ(DeferredError(b2, {}, &visited), eager2);
  // The messages of the chunks before it were visited first.
  EXPECT_GT(visited, 0u);
  EXPECT_LT(visited, written_.size());
}

// Chunks decompressed ahead on a second thread (prefetch_chunks) or on the
// caller's: the same messages in the same order, and a bad chunk the same
// error after the same messages.
TEST_F(McapDeferredTest, PrefetchingChunksChangesNeitherMessagesNorErrors) {
  for (const bool deferred : {false, true}) {
    SCOPED_TRACE(deferred ? "deferred" : "checked on open");
    McapWriterOptions o;
    o.chunk_size = 1500;  // many chunks; log times overlap across them
    const Bytes b = Write(o);
    McapReaderOptions on{.check_chunks_on_open = !deferred};
    McapReaderOptions off = on;
    off.prefetch_chunks = false;
    const McapReader a = McapReader::FromBytes(b, on);
    ASSERT_GT(a.chunk_indexes().size(), 10u);
    EXPECT_EQ(ReadAll(a), Expected(written_));
    EXPECT_EQ(ReadAll(McapReader::FromBytes(b, off)), Expected(written_));
  }
  ChunkIndex ci;
  Bytes b = WriteWithAFlippedByte(4, &ci);
  ASSERT_TRUE(ZeroDataEndCrc(&b));
  std::size_t visited_on = 0, visited_off = 0;
  const std::string on = DeferredError(b, {}, &visited_on);
  const std::string off =
      DeferredError(b, {.prefetch_chunks = false}, &visited_off);
  ASSERT_NE(on.find("chunk CRC mismatch"), std::string::npos) << on;
  EXPECT_EQ(on, off);
  EXPECT_EQ(visited_on, visited_off);
  EXPECT_GT(visited_on, 0u);
}

TEST_F(McapDeferredTest, CorruptZstdIsTheEagerErrorInForEachMessage) {
  McapWriterOptions o;
  o.chunk_size = 2000;
  Bytes b = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(b).chunk_indexes()[1];
  // Inside the zstd frame, past its header.
  const std::uint64_t records_at =
      ci.chunk_start_offset + ci.chunk_length - ci.compressed_size;
  for (std::uint64_t i = 8; i < 40; ++i) b[records_at + i] ^= 0x5A;
  const McapReaderOptions o2{.validate_crcs = false};
  const std::string eager = EagerError(b, o2);
  ASSERT_NE(eager.find("offset " + std::to_string(ci.chunk_start_offset)),
            std::string::npos)
      << eager;
  EXPECT_EQ(DeferredError(b, o2), eager);
}

TEST_F(McapDeferredTest, OpenStillRefusesUnknownCompressionAndTruncation) {
  McapWriterOptions o;
  o.compression = "lz4";
  o.chunk_size = 2000;
  const Bytes full = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(full).chunk_indexes()[0];
  Bytes b = full;
  const std::uint64_t name_at = ci.chunk_start_offset + 9 + 28 + 4;
  ASSERT_EQ(b[name_at], 'l');
  b[name_at] = 'x';
  const std::string eager = EagerError(b, {.validate_crcs = false});
  ASSERT_NE(eager.find("unknown compression 'xz4'"), std::string::npos);
  EXPECT_EQ(
      EagerError(b, {.validate_crcs = false, .check_chunks_on_open = false}),
      eager);
  const ChunkIndex c3 = McapReader::FromBytes(full).chunk_indexes()[3];
  const Bytes cut(full.begin(),
                  full.begin() + c3.chunk_start_offset + c3.chunk_length / 2);
  const std::string truncated = EagerError(cut);
  ASSERT_NE(truncated.find("truncated"), std::string::npos);
  EXPECT_EQ(EagerError(cut, kDeferred), truncated);
}

// The offset of the first entry of `channel`'s Message Index record of
// chunk `ci` (after opcode, length, channel id and the entries' length).
std::uint64_t FirstEntry(const ChunkIndex& ci, std::uint16_t channel) {
  return ci.message_index_offsets.at(channel) + 9 + 2 + 4;
}

TEST_F(McapDeferredTest, IndexThatDisagreesWithTheRecordsIsAnError) {
  McapWriterOptions o;
  o.chunk_size = 2000;
  Bytes b = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(b).chunk_indexes()[2];
  const std::uint16_t channel = ci.message_index_offsets.begin()->first;
  const std::uint64_t at = FirstEntry(ci, channel);
  const std::uint64_t t = GetLe(b, at, 8);
  Bytes changed(b.begin(), b.begin() + at);
  PutLe(&changed, t + 1, 8);
  changed.insert(changed.end(), b.begin() + at + 8, b.end());
  const McapReaderOptions no_crc{.validate_crcs = false};
  EXPECT_EQ(EagerError(changed, no_crc), "");  // eager ignores indexes
  const std::string e = DeferredError(changed, no_crc);
  EXPECT_NE(e.find("offset " + std::to_string(ci.chunk_start_offset)),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("not listed so by the chunk's Message Index"),
            std::string::npos)
      << e;
}

TEST_F(McapDeferredTest, UnusableIndexFallsBackToCheckingInOpen) {
  McapWriterOptions o;
  o.chunk_size = 2000;
  Bytes b = Write(o);
  const ChunkIndex ci = McapReader::FromBytes(b).chunk_indexes()[2];
  const std::uint16_t channel = ci.message_index_offsets.begin()->first;
  const std::uint64_t at = FirstEntry(ci, channel);
  // An entry past the end of the chunk: Open cannot use the index.
  Bytes changed(b.begin(), b.begin() + at + 8);
  PutLe(&changed, ci.uncompressed_size + 100, 8);
  changed.insert(changed.end(), b.begin() + at + 16, b.end());
  const McapReader r = McapReader::FromBytes(
      changed, {.validate_crcs = false, .check_chunks_on_open = false});
  EXPECT_EQ(r.deferred_chunk_count(), 0u);
  EXPECT_EQ(ReadAll(r), Expected(written_));
}

}  // namespace
}  // namespace tendril::mcap
