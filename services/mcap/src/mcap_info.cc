#include "tendril/mcap/mcap_info.h"

#include <algorithm>
#include <cstdio>

namespace tendril::mcap {

McapSummary SummarizeMcap(const McapReader& reader) {
  McapSummary s;
  s.profile = reader.header().profile;
  s.library = reader.header().library;
  s.file_size = reader.file_size();
  const Statistics& st = reader.statistics();
  s.message_count = st.message_count;
  s.chunk_count = st.chunk_count;
  for (const ChunkIndex& c : reader.chunk_indexes()) {
    ++s.chunks_by_compression[c.compression.empty() ? "none" : c.compression];
  }
  s.start_time = st.message_start_time;
  s.end_time = st.message_end_time;
  s.duration_s = static_cast<double>(s.end_time - s.start_time) * 1e-9;
  for (const auto& [id, c] : reader.channels()) {
    TopicSummary t;
    t.channel_id = id;
    t.topic = c.topic;
    auto schema = reader.schemas().find(c.schema_id);
    if (schema != reader.schemas().end()) t.schema_name = schema->second.name;
    t.message_encoding = c.message_encoding;
    auto count = st.channel_message_counts.find(id);
    if (count != st.channel_message_counts.end())
      t.message_count = count->second;
    if (s.duration_s > 0) t.rate_hz = t.message_count / s.duration_s;
    s.topics.push_back(t);
  }
  std::sort(s.topics.begin(), s.topics.end(),
            [](const TopicSummary& a, const TopicSummary& b) {
              return a.topic != b.topic ? a.topic < b.topic
                                        : a.channel_id < b.channel_id;
            });
  s.metadata = reader.metadata();
  return s;
}

std::string FormatMcapSummary(const McapSummary& s) {
  std::string out;
  char buf[512];
  auto line = [&](const char* fmt, auto... args) {
    std::snprintf(buf, sizeof(buf), fmt, args...);
    out += buf;
  };
  line("library:   %s\n", s.library.c_str());
  line("profile:   %s\n", s.profile.c_str());
  line("size:      %llu bytes\n", static_cast<unsigned long long>(s.file_size));
  line("messages:  %llu\n", static_cast<unsigned long long>(s.message_count));
  line("duration:  %.3f s\n", s.duration_s);
  line("start:     %llu.%09llu\n",
       static_cast<unsigned long long>(s.start_time / 1000000000ull),
       static_cast<unsigned long long>(s.start_time % 1000000000ull));
  line("end:       %llu.%09llu\n",
       static_cast<unsigned long long>(s.end_time / 1000000000ull),
       static_cast<unsigned long long>(s.end_time % 1000000000ull));
  line("chunks:    %llu", static_cast<unsigned long long>(s.chunk_count));
  if (!s.chunks_by_compression.empty()) {
    out += " (";
    bool first = true;
    for (const auto& [name, n] : s.chunks_by_compression) {
      line("%s%s: %llu", first ? "" : ", ", name.c_str(),
           static_cast<unsigned long long>(n));
      first = false;
    }
    out += ")";
  }
  out += "\n";
  std::size_t width = 5;
  for (const TopicSummary& t : s.topics)
    width = std::max(width, t.topic.size());
  line("channels:  %zu\n", s.topics.size());
  for (const TopicSummary& t : s.topics) {
    line("  (%u) %-*s %8llu msgs (%.2f Hz) : %s [%s]\n",
         static_cast<unsigned>(t.channel_id), static_cast<int>(width),
         t.topic.c_str(), static_cast<unsigned long long>(t.message_count),
         t.rate_hz,
         t.schema_name.empty() ? "(no schema)" : t.schema_name.c_str(),
         t.message_encoding.c_str());
  }
  if (!s.metadata.empty()) {
    line("metadata:  %zu\n", s.metadata.size());
    for (const Metadata& m : s.metadata) {
      line("  %s:", m.name.c_str());
      for (const auto& [k, v] : m.metadata)
        line(" %s=%s", k.c_str(), v.c_str());
      out += "\n";
    }
  }
  return out;
}

}  // namespace tendril::mcap
