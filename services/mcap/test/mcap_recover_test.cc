// Recovery of truncated and damaged files, and what a failed write leaves.

#include "tendril/mcap/mcap_recover.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include "mcap_test_util.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"

namespace tendril::mcap {
namespace {

// A file of many small chunks, with for every chunk the number of messages
// it holds (from the writer's counters) and its end offset (from the
// reader's chunk index).
struct ChunkedFile {
  std::vector<std::uint8_t> bytes;
  std::vector<test::TestMessage> messages;    // in file order
  std::vector<std::uint64_t> chunk_end;       // chunk k ends here
  std::vector<std::uint64_t> chunk_messages;  // cumulative through chunk k
};

ChunkedFile MakeChunkedFile(const test::TempDir& dir,
                            const std::string& compression) {
  const std::string path = dir.File("full.mcap");
  ChunkedFile f;
  McapWriterOptions o;
  o.chunk_size = 1500;
  o.compression = compression;
  McapWriter w(path, o);
  const auto s = w.AddSchema("pkg/msg/T", "ros2msg", std::string("uint8[] d"));
  const auto c = w.AddChannel(s, "/tendril/t", "cdr", {});
  for (std::uint32_t i = 0; i < 300; ++i) {
    test::TestMessage m;
    m.channel = c;
    m.sequence = i;
    m.log_time = 1000 + i;
    m.publish_time = 900 + i;
    m.data = test::Payload(i);
    const auto chunks_before = w.stats().chunks;
    w.WriteMessage(m.channel, m.sequence, m.log_time, m.publish_time, m.data);
    f.messages.push_back(m);
    if (w.stats().chunks != chunks_before) {
      f.chunk_messages.push_back(f.messages.size());
    }
  }
  w.Close();
  f.chunk_messages.push_back(f.messages.size());  // the chunk Close wrote
  f.bytes = test::ReadAll(path);
  const McapReader reader = McapReader::FromBytes(f.bytes);
  for (const ChunkIndex& ci : reader.chunk_indexes()) {
    f.chunk_end.push_back(ci.chunk_start_offset + ci.chunk_length);
  }
  return f;
}

std::vector<test::TestMessage> ReadAllMessages(const std::string& path) {
  std::vector<test::TestMessage> out;
  McapReader::Open(path).ForEachMessage([&](const MessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time,
                   std::vector<std::uint8_t>(m.data.begin(), m.data.end())});
  });
  return out;
}

class RecoverTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RecoverTest, FileCutAnywhereKeepsEveryCompleteChunk) {
  test::TempDir dir;
  const ChunkedFile f = MakeChunkedFile(dir, GetParam());
  ASSERT_GT(f.chunk_end.size(), 15u);
  ASSERT_EQ(f.chunk_end.size(), f.chunk_messages.size());
  const std::uint64_t data_end =
      test::GetLe(f.bytes, f.bytes.size() - 8 - 29 + 9, 8) - 13;
  ASSERT_EQ(f.bytes[data_end], 0x0F);
  const std::string cut_path = dir.File("cut.mcap");
  const std::string out_path = dir.File("out.mcap");
  int cuts = 0;
  // Cut inside the Header: nothing to recover.
  test::WriteAll(cut_path, std::vector<std::uint8_t>(f.bytes.begin(),
                                                     f.bytes.begin() + 30));
  EXPECT_THROW(RecoverMcap({cut_path, out_path, {}}), McapError);
  // Every 97th byte after the 41-byte magic and Header, plus each chunk's
  // last byte and one past it.
  std::vector<std::uint64_t> points;
  for (std::uint64_t p = 41; p < f.bytes.size(); p += 97) points.push_back(p);
  for (std::uint64_t e : f.chunk_end) {
    points.push_back(e - 1);
    points.push_back(e);
  }
  for (std::uint64_t cut : points) {
    test::WriteAll(cut_path, std::vector<std::uint8_t>(f.bytes.begin(),
                                                       f.bytes.begin() + cut));
    const RecoverResult r = RecoverMcap({cut_path, out_path, {}});
    // Expected: the messages of every chunk that ends at or before the cut.
    std::uint64_t expected = 0;
    std::uint64_t chunks = 0;
    for (std::size_t k = 0; k < f.chunk_end.size(); ++k) {
      if (f.chunk_end[k] <= cut) {
        expected = f.chunk_messages[k];
        chunks = k + 1;
      }
    }
    ASSERT_EQ(r.messages, expected) << "cut at " << cut;
    EXPECT_EQ(r.chunks_recovered, chunks);
    // Past the Data End record the input counts as complete.
    EXPECT_EQ(r.input_was_complete, cut >= data_end + 13) << cut;
    EXPECT_EQ(r.stop_reason.empty(), r.input_was_complete) << cut;
    const auto got = ReadAllMessages(out_path);  // valid and complete
    ASSERT_EQ(got.size(), expected);
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i], f.messages[i]) << "cut at " << cut << " message " << i;
    }
    ++cuts;
  }
  EXPECT_GT(cuts, 60);
}

INSTANTIATE_TEST_SUITE_P(Compressions, RecoverTest,
                         ::testing::Values("zstd", "lz4", ""),
                         [](const auto& p) {
                           return p.param.empty() ? std::string("none")
                                                  : p.param;
                         });

TEST(RecoverDamageTest, SkipsADamagedChunkAndKeepsTheRest) {
  test::TempDir dir;
  ChunkedFile f = MakeChunkedFile(dir, "");
  const auto ci = McapReader::FromBytes(f.bytes).chunk_indexes();
  f.bytes[ci[4].chunk_start_offset + ci[4].chunk_length - 3] ^= 0x10;
  test::WriteAll(dir.File("bad.mcap"), f.bytes);
  const RecoverResult r =
      RecoverMcap({dir.File("bad.mcap"), dir.File("out.mcap"), {}});
  EXPECT_TRUE(r.input_was_complete);
  EXPECT_EQ(r.chunks_dropped, 1u);
  const std::uint64_t lost = f.chunk_messages[4] - f.chunk_messages[3];
  EXPECT_EQ(r.messages, f.messages.size() - lost);
  EXPECT_EQ(ReadAllMessages(dir.File("out.mcap")).size(), r.messages);
}

TEST(RecoverDamageTest, RefusesNonMcapAndItsOwnInput) {
  test::TempDir dir;
  test::WriteAll(dir.File("junk"), {1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  EXPECT_THROW(RecoverMcap({dir.File("junk"), dir.File("o.mcap"), {}}),
               McapError);
  const ChunkedFile f = MakeChunkedFile(dir, "zstd");
  EXPECT_THROW(RecoverMcap({dir.File("full.mcap"), dir.File("full.mcap"), {}}),
               McapError);
}

TEST(DiskFullTest, DevFullGivesAClearError) {
  try {
    McapWriter w("/dev/full");
    FAIL() << "writing the header to /dev/full succeeded";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"),
              std::string::npos)
        << e.what();
  }
}

// A file-size limit stands in for a disk that fills mid-recording: the
// writer fails with a clear error and the file recovers to its last chunk.
TEST(DiskFullTest, FailedWriteLeavesARecoverableFile) {
  test::TempDir dir;
  const std::string path = dir.File("limited.mcap");
  constexpr rlim_t kLimit = 20000;
  struct rlimit old {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto old_handler = signal(SIGXFSZ, SIG_IGN);
  std::uint64_t chunks_before_failure = 0;
  std::uint64_t messages_in_chunks = 0;
  std::string error;
  {
    McapWriterOptions o;
    o.chunk_size = 1500;
    McapWriter w(path, o);
    const auto s =
        w.AddSchema("pkg/msg/T", "ros2msg", std::string("uint8[] d"));
    const auto c = w.AddChannel(s, "/tendril/t", "cdr", {});
    struct rlimit lim = old;
    lim.rlim_cur = kLimit;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &lim), 0);
    std::uint64_t written = 0;
    try {
      for (std::uint32_t i = 0; i < 100000; ++i) {
        const auto chunks = w.stats().chunks;
        // Random-looking payloads so compression cannot hide the size.
        std::vector<std::uint8_t> d(200);
        std::uint32_t x = i * 2654435761u + 1;
        for (auto& b : d)
          b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
        w.WriteMessage(c, i, i, i, d);
        ++written;
        if (w.stats().chunks != chunks) messages_in_chunks = written;
        chunks_before_failure = w.stats().chunks;
      }
    } catch (const McapError& e) {
      error = e.what();
    }
    EXPECT_TRUE(w.failed());
    EXPECT_THROW(w.WriteMessage(c, 0, 0, 0, {}), McapError);
  }
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, old_handler);
  EXPECT_NE(error.find("File too large"), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_GT(chunks_before_failure, 3u);
  EXPECT_THROW(McapReader::Open(path), McapError);  // not finished
  const RecoverResult r = RecoverMcap({path, dir.File("out.mcap"), {}});
  EXPECT_EQ(r.chunks_recovered, chunks_before_failure);
  EXPECT_EQ(r.messages, messages_in_chunks);
  EXPECT_EQ(ReadAllMessages(dir.File("out.mcap")).size(), messages_in_chunks);
}

}  // namespace
}  // namespace tendril::mcap
