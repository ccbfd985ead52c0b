// Checks a recording made by tendril-cli record with tendril_mcap's reader:
// profile ros2; every channel has a ros2msg schema, cdr encoding and
// offered_qos_profiles; on reliable channels the writer's sequence numbers
// have no gaps; the lost-samples Metadata is there. The recorder's own
// /tendril/scene (the 3D view) is JSON with a jsonschema schema instead. Prints
// "TOPIC COUNT" per channel (for the calling test to check counts) and exits 1
// naming any problem. --unfinished: the recorder was killed (no end Metadata).
//
//   mcap_record_check FILE [--unfinished]

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"

int main(int argc, char** argv) {
  const bool unfinished = argc == 3 && std::string(argv[2]) == "--unfinished";
  if (argc != 2 && !unfinished) {
    std::fprintf(stderr, "usage: mcap_record_check FILE [--unfinished]\n");
    return 2;
  }
  using namespace tendril::mcap;
  int problems = 0;
  auto problem = [&](const std::string& what) {
    std::printf("PROBLEM: %s\n", what.c_str());
    ++problems;
  };
  try {
    const McapReader r = McapReader::Open(argv[1]);
    if (r.header().profile != "ros2")
      problem("profile is " + r.header().profile);
    std::map<std::uint16_t, std::vector<std::uint32_t>> sequences;
    r.ForEachMessage([&](const MessageView& m) {
      sequences[m.channel_id].push_back(m.sequence);
      const bool json =
          r.channels().at(m.channel_id).message_encoding == "json";
      if (!json &&
          (m.data.size() < 4 || m.data[0] != 0x00 || m.data[1] > 0x01)) {
        problem("message on channel " + std::to_string(m.channel_id) +
                " lacks a CDR encapsulation header");
      }
    });
    for (const auto& [id, c] : r.channels()) {
      auto s = r.schemas().find(c.schema_id);
      if (c.topic == "/tendril/scene") {
        if (s == r.schemas().end() || s->second.encoding != "jsonschema" ||
            s->second.name != "foxglove.SceneUpdate" ||
            c.message_encoding != "json") {
          problem("/tendril/scene is not JSON foxglove.SceneUpdate");
        }
        const std::vector<std::uint32_t>& seq = sequences[id];
        std::printf("%s %zu\n", c.topic.c_str(), seq.size());
        for (std::size_t i = 0; i < seq.size(); ++i) {
          if (seq[i] != i + 1) {
            problem("/tendril/scene: sequence " + std::to_string(seq[i]) +
                    " at message " + std::to_string(i + 1));
            break;
          }
        }
        continue;
      }
      if (s == r.schemas().end() || s->second.encoding != "ros2msg" ||
          s->second.data.empty()) {
        problem(c.topic + " has no ros2msg schema");
      }
      if (c.message_encoding != "cdr") problem(c.topic + " is not cdr");
      auto qos = c.metadata.find("offered_qos_profiles");
      if (qos == c.metadata.end() ||
          qos->second.find("reliability:") == std::string::npos) {
        problem(c.topic + " has no offered_qos_profiles");
        continue;
      }
      std::vector<std::uint32_t> seq = sequences[id];
      std::printf("%s %zu\n", c.topic.c_str(), seq.size());
      if (qos->second.find("reliability: 1") == std::string::npos) continue;
      // Reliable: in reception order, each sequence number follows the last.
      for (std::size_t i = 1; i < seq.size(); ++i) {
        if (seq[i] != seq[i - 1] + 1) {
          problem(c.topic + ": sequence gap " + std::to_string(seq[i - 1]) +
                  " -> " + std::to_string(seq[i]));
          break;
        }
      }
    }
    bool lost_metadata = false;
    for (const Metadata& m : r.metadata())
      lost_metadata |= m.name == "tendril_lost_samples";
    if (!lost_metadata && !unfinished)
      problem("no tendril_lost_samples metadata");
  } catch (const McapError& e) {
    std::printf("PROBLEM: %s: %s\n", argv[1], e.what());
    return 1;
  }
  return problems == 0 ? 0 : 1;
}
