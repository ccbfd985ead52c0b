#pragma once

// Helpers shared by the tendril_mcap tests: temporary files, whole-file
// reads and writes, a test file with known content, and little-endian
// encoding written independently of the library's own.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_writer.h"

namespace tendril::mcap::test {

/// A fresh directory under $TMPDIR, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / "tendril_mcap_XXXXXX")
            .string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::vector<std::uint8_t> ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void WriteAll(const std::string& path,
                     const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

/// One message the tests write and expect back.
struct TestMessage {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  std::vector<std::uint8_t> data;
  bool operator==(const TestMessage&) const = default;
};

/// The payload of message i: deterministic, length 1..300, non-trivial.
inline std::vector<std::uint8_t> Payload(std::uint32_t i) {
  std::vector<std::uint8_t> d(1 + (i * 37) % 300);
  for (std::size_t k = 0; k < d.size(); ++k) {
    d[k] = static_cast<std::uint8_t>((i * 131 + k * 7) ^ (k >> 3));
  }
  return d;
}

/// Writes `count` messages over two channels (one schema each) with log
/// times that go backwards now and then and repeat (to exercise ordering),
/// and returns them in the order written.
inline std::vector<TestMessage> WriteTestFile(const std::string& path,
                                              McapWriterOptions options,
                                              std::uint32_t count) {
  McapWriter w(path, options);
  const std::uint16_t s1 = w.AddSchema("std_msgs/msg/String", "ros2msg",
                                       std::string("string data\n"));
  const std::uint16_t s2 = w.AddSchema("tendril/msg/Thing", "ros2msg",
                                       std::string("float64 x\nint32 y\n"));
  const std::uint16_t c1 = w.AddChannel(
      s1, "/tendril/a", "cdr", {{"offered_qos_profiles", "- depth: 1\n"}});
  const std::uint16_t c2 = w.AddChannel(s2, "/tendril/b", "cdr", {});
  std::vector<TestMessage> out;
  for (std::uint32_t i = 0; i < count; ++i) {
    TestMessage m;
    m.channel = (i % 3 == 0) ? c2 : c1;
    m.sequence = i;
    // Mostly increasing; every 7th goes 5 steps back, every 5th repeats.
    m.log_time = 1000000000ull + 1000ull * (i - (i % 7 == 6 ? 5 : 0)) -
                 (i % 5 == 4 ? 1000 : 0);
    m.publish_time = m.log_time - 17;
    m.data = Payload(i);
    w.WriteMessage(m.channel, m.sequence, m.log_time, m.publish_time, m.data);
    out.push_back(m);
  }
  w.WriteMetadata({"recorder", {{"lost_samples", "0"}}});
  w.Close();
  return out;
}

/// Little-endian appenders, separate from the library's.
inline void PutLe(std::vector<std::uint8_t>* b, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i)
    b->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void PutStr(std::vector<std::uint8_t>* b, const std::string& s) {
  PutLe(b, s.size(), 4);
  b->insert(b->end(), s.begin(), s.end());
}
inline void PutRecord(std::vector<std::uint8_t>* b, std::uint8_t op,
                      const std::vector<std::uint8_t>& content) {
  b->push_back(op);
  PutLe(b, content.size(), 8);
  b->insert(b->end(), content.begin(), content.end());
}
inline std::uint64_t GetLe(const std::vector<std::uint8_t>& b, std::uint64_t at,
                           int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= std::uint64_t{b.at(at + i)} << (8 * i);
  return v;
}

/// Bit-at-a-time CRC-32 (zlib's), the definition the tables must match.
inline std::uint32_t BitwiseCrc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

}  // namespace tendril::mcap::test
