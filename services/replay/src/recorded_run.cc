#include "tendril/replay/recorded_run.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <map>

#include "fastdds/rtps/common/SerializedPayload.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/MeshBlocksPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/services/codec.h"

namespace tendril::replay {

namespace {

// Decodes one CDR payload (encapsulation header included) with the type's
// generated code; false when it does not decode.
template <class PubSub, class T>
bool Decode(std::span<const std::uint8_t> data, T* out) {
  // One per type: constructing one registers its type object (costly).
  static PubSub type;
  // The payload borrows the recorded bytes (deserialize only reads them)
  // and gives them back before its destructor would free them.
  eprosima::fastrtps::rtps::SerializedPayload_t payload;
  payload.data = const_cast<std::uint8_t*>(data.data());
  payload.length = static_cast<std::uint32_t>(data.size());
  payload.max_size = payload.length;
  bool ok = false;
  try {
    ok = type.deserialize(&payload, out);
  } catch (...) {  // Fast CDR's exceptions for a malformed payload.
    ok = false;
  }
  payload.data = nullptr;
  return ok;
}

// A header stamp as ns, or nullopt for a malformed one.
std::optional<std::int64_t> Stamp(const std_msgs::msg::Header& h) {
  try {
    return services::FromTimeMsg(h.stamp());
  } catch (const services::CodecError&) {
    return std::nullopt;
  }
}

// The header stamp at the start of a CDR payload (after the 4-byte
// encapsulation: int32 sec, uint32 nanosec), or −1.
std::int64_t PeekStamp(std::span<const std::uint8_t> cdr) {
  if (cdr.size() < 12 || cdr[0] != 0 || cdr[1] > 1) return -1;
  const bool little = cdr[1] == 1;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t b = cdr[at + (little ? i : 3 - i)];
      v |= b << (8 * i);
    }
    return v;
  };
  const std::int32_t sec = static_cast<std::int32_t>(u32(4));
  const std::uint32_t nanosec = u32(8);
  if (nanosec >= 1'000'000'000u) return -1;
  return std::int64_t{sec} * 1'000'000'000 + nanosec;
}

RawMessage Raw(const mcap::MessageView& m) {
  return {m.log_time, PeekStamp(m.data),
          std::vector<std::uint8_t>(m.data.begin(), m.data.end()), m.sequence};
}

// The last uint32 of a CDR payload, or −1.
std::int64_t TrailingU32(std::span<const std::uint8_t> cdr) {
  if (cdr.size() < 8 || cdr[0] != 0 || cdr[1] > 1) return -1;
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t b = cdr[cdr.size() - 4 + (cdr[1] == 1 ? i : 3 - i)];
    v |= b << (8 * i);
  }
  return v;
}

void SortRaw(std::vector<RawMessage>* v) {
  std::stable_sort(v->begin(), v->end(),
                   [](const RawMessage& a, const RawMessage& b) {
                     return a.stamp_ns < b.stamp_ns;
                   });
}

// Sorts by header stamp, ties (and malformed stamps, first) in log order.
template <class T>
void SortByStamp(std::vector<Logged<T>>* v) {
  std::stable_sort(v->begin(), v->end(),
                   [](const Logged<T>& a, const Logged<T>& b) {
                     return Stamp(a.msg.header()).value_or(-1) <
                            Stamp(b.msg.header()).value_or(-1);
                   });
}

}  // namespace

RecordedRun LoadRecordedRun(const std::string& path,
                            const LoadOptions& options) {
  RecordedRun run;
  run.file = path;
  // Without payloads: once a decoded mesh-block message's frame count is
  // its trailing uint32, the rest are not copied (nullopt: not checked yet).
  std::optional<bool> trailing_is_frames;
  if (options.mesh_block_payloads) trailing_is_frames = false;
  std::optional<mcap::McapReader> reader;
  try {
    // One pass reads the file: chunks are decompressed and checked once, by
    // ForEachMessage, whose errors are reported as Open's are.
    reader.emplace(
        mcap::McapReader::Open(path, {.check_chunks_on_open = false}));
  } catch (const mcap::McapError& e) {
    throw ReplayError(path + ": " + e.what());
  }
  enum class Topic {
    kRequest,
    kKnots,
    kState,
    kInfo,
    kDepth,
    kColor,
    kMesh,
    kMeshBlocks,
    kStatus
  };
  const std::map<std::string, Topic> wanted = {
      {"/tendril/planner/request", Topic::kRequest},
      {"/tendril/planner/knots", Topic::kKnots},
      {"/tendril/arm/state", Topic::kState},
      {"/tendril/tip_camera/camera_info", Topic::kInfo},
      {"/tendril/tip_camera/depth", Topic::kDepth},
      {"/tendril/tip_camera/color", Topic::kColor},
      {"/tendril/perception/mesh", Topic::kMesh},
      {"/tendril/perception/mesh_blocks", Topic::kMeshBlocks},
      {"/tendril/planner/status", Topic::kStatus}};
  std::map<std::uint16_t, std::pair<Topic, std::string>> by_channel;
  for (const auto& [id, channel] : reader->channels()) {
    auto it = wanted.find(channel.topic);
    if (it == wanted.end()) continue;
    if (channel.message_encoding != "cdr") {
      throw ReplayError(path + ": channel " + channel.topic +
                        " is encoded as '" + channel.message_encoding +
                        "', not cdr");
    }
    by_channel[id] = {it->second, channel.topic};
  }
  std::vector<Logged<msg::KnotConfiguration>> all_knots;
  std::vector<Logged<msg::PlannerStatus>> finals;
  std::optional<Logged<msg::GraspRequest>> request;
  std::map<std::string, long> bad;
  auto keep = [&bad](bool ok, const std::string& topic) {
    if (!ok) ++bad[topic];
    return ok;
  };
  try {
    reader->ForEachMessage([&](const mcap::MessageView& m) {
      auto it = by_channel.find(m.channel_id);
      if (it == by_channel.end()) return;
      const std::string& topic = it->second.second;
      switch (it->second.first) {
        case Topic::kRequest: {
          Logged<msg::GraspRequest> r{m.log_time, {}};
          if (keep(Decode<msg::GraspRequestPubSubType>(m.data, &r.msg),
                   topic) &&
              !request) {
            request = r;
          }
          break;
        }
        case Topic::kKnots: {
          Logged<msg::KnotConfiguration> k{m.log_time, {}};
          if (keep(Decode<msg::KnotConfigurationPubSubType>(m.data, &k.msg),
                   topic)) {
            all_knots.push_back(std::move(k));
          }
          break;
        }
        case Topic::kState:
          run.states.push_back(Raw(m));
          break;
        case Topic::kInfo: {
          Logged<sensor_msgs::msg::CameraInfo> c{m.log_time, {}};
          if (keep(Decode<sensor_msgs::msg::CameraInfoPubSubType>(m.data,
                                                                  &c.msg),
                   topic)) {
            run.camera_info.push_back(std::move(c));
          }
          break;
        }
        case Topic::kDepth: {
          Logged<sensor_msgs::msg::Image> d{m.log_time, {}};
          if (keep(Decode<sensor_msgs::msg::ImagePubSubType>(m.data, &d.msg),
                   topic)) {
            run.depth.push_back(std::move(d));
          }
          break;
        }
        case Topic::kColor:
          run.color.push_back(Raw(m));
          break;
        case Topic::kMesh:
          run.meshes.push_back(Raw(m));
          break;
        case Topic::kMeshBlocks: {
          const std::int64_t trailing = TrailingU32(m.data);
          if (!trailing_is_frames && trailing > 0) {
            msg::MeshBlocks decoded;
            trailing_is_frames = DecodeMeshBlocks(m.data, &decoded) &&
                                 decoded.frames() == trailing;
          }
          RawMessage raw;
          if (trailing_is_frames.value_or(false)) {
            raw = {m.log_time, PeekStamp(m.data), {}, m.sequence};
          } else {
            raw = Raw(m);
          }
          raw.trailing_u32 = trailing;
          run.mesh_blocks.push_back(std::move(raw));
          break;
        }
        case Topic::kStatus: {
          Logged<msg::PlannerStatus> st{m.log_time, {}};
          if (keep(Decode<msg::PlannerStatusPubSubType>(m.data, &st.msg),
                   topic) &&
              (st.msg.state() == msg::PLANNER_FORCE_CLOSURE ||
               st.msg.state() == msg::PLANNER_NO_FORCE_CLOSURE ||
               st.msg.state() == msg::PLANNER_FAILED)) {
            finals.push_back(std::move(st));
          }
          break;
        }
      }
    });
  } catch (const mcap::McapError& e) {
    throw ReplayError(path + ": " + e.what());
  }
  for (const auto& [topic, n] : bad) {
    run.undecodable.push_back(topic + ": " + std::to_string(n) +
                              " messages did not decode");
  }
  if (!request) {
    throw ReplayError(path +
                      ": no message on /tendril/planner/request that "
                      "decodes: nothing says which grasp to replay");
  }
  if (run.depth.empty()) {
    throw ReplayError(path +
                      ": no depth image on /tendril/tip_camera/depth: "
                      "nothing to perceive");
  }
  run.request = *request;
  for (auto& k : all_knots) {
    if (k.msg.plan_id() == run.request.msg.plan_id()) {
      run.knots.push_back(std::move(k));
    }
  }
  for (auto& st : finals) {
    if (st.msg.plan_id() == run.request.msg.plan_id()) {
      run.final_status = std::move(st);
    }
  }
  std::stable_sort(run.knots.begin(), run.knots.end(),
                   [](const auto& a, const auto& b) {
                     return a.msg.index() < b.msg.index();
                   });
  SortRaw(&run.states);
  SortByStamp(&run.camera_info);
  SortByStamp(&run.depth);
  SortRaw(&run.meshes);
  SortRaw(&run.color);
  std::stable_sort(run.mesh_blocks.begin(), run.mesh_blocks.end(),
                   [](const RawMessage& a, const RawMessage& b) {
                     return a.sequence < b.sequence;
                   });
  if (!options.mesh_block_payloads && trailing_is_frames.value_or(false)) {
    for (RawMessage& raw : run.mesh_blocks) raw.cdr = {};
    run.mesh_block_payloads = false;
  }
  return run;
}

bool DecodeArmState(const RawMessage& raw, msg::ArmState* out) {
  return Decode<msg::ArmStatePubSubType>(raw.cdr, out);
}

bool DecodeImage(const RawMessage& raw, sensor_msgs::msg::Image* out) {
  return Decode<sensor_msgs::msg::ImagePubSubType>(raw.cdr, out);
}

bool DecodePartialMesh(const RawMessage& raw, msg::PartialMesh* out) {
  return Decode<msg::PartialMeshPubSubType>(raw.cdr, out);
}

bool DecodePartialMesh(std::span<const std::uint8_t> cdr,
                       msg::PartialMesh* out) {
  return Decode<msg::PartialMeshPubSubType>(cdr, out);
}

bool DecodeMeshBlocks(std::span<const std::uint8_t> cdr, msg::MeshBlocks* out) {
  return Decode<msg::MeshBlocksPubSubType>(cdr, out);
}

bool DecodeGraspRequest(std::span<const std::uint8_t> cdr,
                        msg::GraspRequest* out) {
  return Decode<msg::GraspRequestPubSubType>(cdr, out);
}

bool DecodeKnot(std::span<const std::uint8_t> cdr,
                msg::KnotConfiguration* out) {
  return Decode<msg::KnotConfigurationPubSubType>(cdr, out);
}

}  // namespace tendril::replay
