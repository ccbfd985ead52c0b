// Prints every message of an MCAP file as read by tendril_mcap's reader, one
// line each in reading order: "TOPIC SEQUENCE LOG_TIME PUBLISH_TIME SIZE
// CRC32". The conformance test compares this with what @mcap/core wrote.
//
//   mcap_dump FILE

#include <cstdio>

#include "tendril/mcap/crc32.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mcap_dump FILE\n");
    return 2;
  }
  try {
    const auto reader = tendril::mcap::McapReader::Open(argv[1]);
    reader.ForEachMessage([&](const tendril::mcap::MessageView& m) {
      std::printf("%s %u %llu %llu %zu %u\n",
                  reader.channels().at(m.channel_id).topic.c_str(), m.sequence,
                  static_cast<unsigned long long>(m.log_time),
                  static_cast<unsigned long long>(m.publish_time),
                  m.data.size(),
                  tendril::mcap::ComputeCrc32(m.data.data(), m.data.size()));
    });
  } catch (const tendril::mcap::McapError& e) {
    std::fprintf(stderr, "mcap_dump: %s: %s\n", argv[1], e.what());
    return 1;
  }
  return 0;
}
