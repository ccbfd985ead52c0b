// Random mutations of valid files (seeded): the reader (checking chunks in
// Open or in ForEachMessage) and recovery either succeed or throw
// McapError, never crash, hang or throw anything else.
// Bounded for ctest; build with -DTENDRIL_SANITIZE=address,undefined to
// run it under ASan+UBSan. TENDRIL_MCAP_FUZZ_CASES overrides the count.

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <random>

#include "mcap_test_util.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/mcap/mcap_recover.h"

namespace tendril::mcap {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes Mutate(const Bytes& in, std::mt19937_64& rng) {
  Bytes b = in;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !b.empty(); ++e) {
    const std::size_t at = rng() % b.size();
    switch (rng() % 7) {
      case 0:  // flip one bit
        b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // random byte
        b[at] = static_cast<std::uint8_t>(rng());
        break;
      case 2: {  // overwrite a length-like field with a big or small value
        const std::uint64_t values[] = {0,
                                        1,
                                        0xFF,
                                        0xFFFFFFFFull,
                                        0xFFFFFFFFFFFFFFFFull,
                                        1ull << 40,
                                        static_cast<std::uint64_t>(rng())};
        const std::uint64_t v = values[rng() % 7];
        for (int k = 0; k < 8 && at + k < b.size(); ++k)
          b[at + k] = v >> (8 * k);
        break;
      }
      case 3:  // truncate
        b.resize(at);
        break;
      case 4: {  // delete a range
        const std::size_t n = std::min<std::size_t>(rng() % 64, b.size() - at);
        b.erase(b.begin() + at, b.begin() + at + n);
        break;
      }
      case 5: {  // insert random bytes
        const std::size_t n = 1 + rng() % 16;
        for (std::size_t k = 0; k < n; ++k) {
          b.insert(b.begin() + at, static_cast<std::uint8_t>(rng()));
        }
        break;
      }
      case 6: {  // duplicate a range elsewhere
        const std::size_t n =
            std::min<std::size_t>(1 + rng() % 128, b.size() - at);
        const Bytes piece(b.begin() + at, b.begin() + at + n);
        const std::size_t to = rng() % b.size();
        b.insert(b.begin() + to, piece.begin(), piece.end());
        break;
      }
    }
  }
  return b;
}

// FNV-1a over every message's fields and payload, in visiting order.
std::uint64_t Digest(const McapReader& r) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::uint64_t v) {
    for (int k = 0; k < 8; ++k) {
      h = (h ^ ((v >> (8 * k)) & 0xFF)) * 1099511628211ull;
    }
  };
  r.ForEachMessage([&](const MessageView& m) {
    mix(m.channel_id);
    mix(m.sequence);
    mix(m.log_time);
    mix(m.publish_time);
    mix(m.data.size());
    for (std::uint8_t b : m.data) h = (h ^ b) * 1099511628211ull;
  });
  return h;
}

TEST(McapFuzzTest, MutatedFilesNeverCrash) {
  test::TempDir dir;
  std::vector<Bytes> seeds;
  const std::vector<McapWriterOptions> variants = {
      {.compression = "zstd", .chunk_size = 700},
      {.compression = "lz4", .chunk_size = 700},
      {.compression = "", .chunk_size = 700},
      {.compression = "zstd", .chunk_size = 700, .use_chunks = false}};
  for (const auto& o : variants) {
    test::WriteTestFile(dir.File("seed.mcap"), o, 40);
    seeds.push_back(test::ReadAll(dir.File("seed.mcap")));
  }
  int cases = 10000;
  if (const char* env = std::getenv("TENDRIL_MCAP_FUZZ_CASES")) {
    cases = std::atoi(env);
  }
  std::mt19937_64 rng(20261215);
  int rejected = 0;
  int accepted = 0;
  int recovered = 0;
  int both_accepted = 0;
  std::size_t deferred_chunks = 0;
  for (int i = 0; i < cases; ++i) {
    const Bytes& seed = seeds[i % seeds.size()];
    const Bytes b = Mutate(seed, rng);
    McapReaderOptions options;
    options.validate_crcs = (i % 3) != 0;  // also reach past the CRCs
    options.require_footer = (i % 5) != 0;
    std::optional<std::uint64_t> eager_digest;
    try {
      const McapReader r = McapReader::FromBytes(b, options);
      eager_digest = Digest(r);
      ++accepted;
    } catch (const McapError& e) {
      EXPECT_TRUE(e.has_offset() || std::string(e.what()).size() > 0);
      ++rejected;
    }
    // The same file with chunks checked by ForEachMessage instead of Open:
    // no crash either, and the same messages when both accept it.
    options.check_chunks_on_open = false;
    try {
      const McapReader r = McapReader::FromBytes(b, options);
      const std::uint64_t digest = Digest(r);
      if (eager_digest) {
        EXPECT_EQ(digest, *eager_digest) << "case " << i;
        ++both_accepted;
        deferred_chunks += r.deferred_chunk_count();
      }
    } catch (const McapError& e) {
      EXPECT_TRUE(e.has_offset() || std::string(e.what()).size() > 0);
    }
    if (i % 20 == 0) {
      test::WriteAll(dir.File("in.mcap"), b);
      try {
        const RecoverResult res =
            RecoverMcap({dir.File("in.mcap"), dir.File("out.mcap"), {}});
        // What recovery writes must itself be a valid file.
        const McapReader out = McapReader::Open(dir.File("out.mcap"));
        EXPECT_EQ(out.statistics().message_count, res.messages);
        ++recovered;
      } catch (const McapError&) {
        // Only a file whose magic or Header is gone is unrecoverable.
        EXPECT_TRUE(b.size() < 41 ||
                    !std::equal(seed.begin(), seed.begin() + 41, b.begin()))
            << "case " << i;
      }
    }
  }
  // Both outcomes happen (the mutations are neither all fatal nor all
  // harmless).
  EXPECT_GT(rejected, cases / 4);
  EXPECT_GT(accepted, cases / 50);
  EXPECT_GT(recovered, cases / 40);
  EXPECT_GT(both_accepted, cases / 100);
  EXPECT_GT(deferred_chunks, 0u);  // the deferred path was reached
  RecordProperty("rejected", rejected);
  RecordProperty("accepted", accepted);
  std::printf(
      "fuzz: %d cases, %d rejected, %d accepted, %d recovered; %d accepted "
      "by both readers (%zu chunks deferred)\n",
      cases, rejected, accepted, recovered, both_accepted, deferred_chunks);
}

}  // namespace
}  // namespace tendril::mcap
