#pragma once

#include <array>
#include <string_view>

// Every topic of Tendril in one table: its name (ROS 2 convention: "rt/" +
// the ROS topic name) and the QoS profiles of
// deploy/profiles/tendril_profiles.xml that its writers and its readers use.
// Node::MakeWriter/MakeReader take these, so a profile name is written once.

namespace tendril::services {

/// One topic: name, writer profile, reader profile.
struct TopicSpec {
  const char* name;
  const char* writer_profile;
  const char* reader_profile;
};

namespace topics {

inline constexpr TopicSpec kArmState{"rt/tendril/arm/state", "sensor_writer",
                                     "sensor_reader"};
/// The same topic for a reader that pairs states with camera frames by
/// stamp (perception): a deep history, so the state of a frame's stamp is
/// still kept when the frame arrives.
inline constexpr TopicSpec kArmStateHistory{
    "rt/tendril/arm/state", "sensor_writer", "state_history_reader"};
inline constexpr TopicSpec kArmCommand{"rt/tendril/arm/command",
                                       "command_writer", "command_reader"};
inline constexpr TopicSpec kTipColor{"rt/tendril/tip_camera/color",
                                     "sensor_writer", "sensor_reader"};
inline constexpr TopicSpec kTipDepth{"rt/tendril/tip_camera/depth",
                                     "sensor_writer", "sensor_reader"};
inline constexpr TopicSpec kTipCameraInfo{"rt/tendril/tip_camera/camera_info",
                                          "sensor_writer", "sensor_reader"};
/// Snapshots and cumulative deltas: the reader keeps a short history so a
/// snapshot is not pushed out by the deltas behind it.
inline constexpr TopicSpec kPartialMesh{"rt/tendril/perception/mesh",
                                        "latched_writer", "mesh_reader"};
/// The fused mesh of an unknown target per block (the `fusion` plugin): a
/// delta per frame and snapshots in parts; the reader keeps a deep history
/// so that a whole snapshot and the deltas behind it wait to be taken.
inline constexpr TopicSpec kMeshBlocks{"rt/tendril/perception/mesh_blocks",
                                       "blocks_writer", "blocks_reader"};
/// The fused obstacle map (octomap_msgs/Octomap, binary): the newest only.
inline constexpr TopicSpec kOctomap{"rt/tendril/perception/octomap",
                                    "latched_writer", "latched_reader"};
inline constexpr TopicSpec kGraspRequest{"rt/tendril/planner/request",
                                         "request_writer", "request_reader"};
inline constexpr TopicSpec kKnots{"rt/tendril/planner/knots", "knot_writer",
                                  "knot_reader"};
inline constexpr TopicSpec kPlannerStatus{"rt/tendril/planner/status",
                                          "latched_writer", "latched_reader"};
inline constexpr TopicSpec kExecutorControl{"rt/tendril/executor/control",
                                            "request_writer", "request_reader"};
inline constexpr TopicSpec kExecutorStatus{"rt/tendril/executor/status",
                                           "latched_writer", "latched_reader"};
inline constexpr TopicSpec kSimContacts{"rt/tendril/sim/contacts",
                                        "sensor_writer", "sensor_reader"};

/// Every topic above.
inline constexpr std::array<TopicSpec, 14> kAll = {
    kArmState,       kArmCommand,  kTipColor,      kTipDepth,
    kTipCameraInfo,  kPartialMesh, kMeshBlocks,    kOctomap,
    kGraspRequest,   kKnots,       kPlannerStatus, kExecutorControl,
    kExecutorStatus, kSimContacts};

/// The entry of kAll named `name`, or nullptr.
inline const TopicSpec* Find(std::string_view name) {
  for (const TopicSpec& t : kAll) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

}  // namespace topics
}  // namespace tendril::services
