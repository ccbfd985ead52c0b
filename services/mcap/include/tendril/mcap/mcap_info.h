#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_reader.h"

namespace tendril::mcap {

/// One channel of an MCAP file, as `mcap info` shows it.
struct TopicSummary {
  std::uint16_t channel_id = 0;
  std::string topic;
  std::string schema_name;  ///< Empty for a channel without schema.
  std::string message_encoding;
  std::uint64_t message_count = 0;
  double rate_hz = 0;  ///< message_count over the file's duration.
};

/// What is in an MCAP file: header, time span, topics and counts.
struct McapSummary {
  std::string profile;
  std::string library;
  std::uint64_t file_size = 0;
  std::uint64_t message_count = 0;
  std::uint64_t chunk_count = 0;
  std::map<std::string, std::uint64_t> chunks_by_compression;
  std::uint64_t start_time = 0;  ///< Earliest log_time, ns.
  std::uint64_t end_time = 0;    ///< Latest log_time, ns.
  double duration_s = 0;
  std::vector<TopicSummary> topics;  ///< By topic name.
  std::vector<Metadata> metadata;
};

/// Summarizes an opened (so validated) file from what its reader counted.
McapSummary SummarizeMcap(const McapReader& reader);

/// Formats a summary like `mcap info`: one line per field, then a table
/// of topics with counts, rates and types.
std::string FormatMcapSummary(const McapSummary& summary);

}  // namespace tendril::mcap
