#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "tendril/msg/Arm.h"
#include "tendril/msg/MeshBlocks.h"
#include "tendril/msg/PartialMesh.h"
#include "tendril/msg/Plan.h"

namespace tendril::replay {

/// A recording that cannot be replayed; what() names the file, and the
/// topic and message (or byte offset) where the problem is.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A message with its MCAP log time (receive time, ns).
template <class T>
struct Logged {
  std::uint64_t log_time = 0;
  T msg;
};

/// A recorded message kept undecoded (CDR, encapsulation included), with
/// the header stamp read from its first bytes (every stamped type starts
/// with std_msgs/Header); stamp_ns is −1 when it cannot be read. Decoding
/// runs each generated constructor, which registers the type objects again
/// (costly), so replay decodes only the arm states and partial meshes it
/// uses.
struct RawMessage {
  std::uint64_t log_time = 0;
  std::int64_t stamp_ns = -1;
  std::vector<std::uint8_t> cdr;
  std::uint32_t sequence = 0;  ///< The writer's (MCAP sequence, low 32 bits).
  /// The payload's last uint32 (by its encapsulation's byte order), −1 when
  /// it cannot be read: a mesh-block message's frame count (its last
  /// member). Read for mesh-block messages only.
  std::int64_t trailing_u32 = -1;
};

/// Options of LoadRecordedRun.
struct LoadOptions {
  /// Keep the payloads of the mesh-block messages (what --trace compares
  /// the replayed fused mesh with). False keeps their stamps, sequences and
  /// frame counts only (RawMessage::trailing_u32, checked against one
  /// decoded message; when that check fails every payload is kept): what
  /// lockstep replay needs to tell which frames the live service folded,
  /// without copying the fused mesh snapshots out of the file.
  bool mesh_block_payloads = true;
};

/// What lockstep replay needs from a recording of one grasp, decoded from
/// its CDR payloads: the request, the sensor inputs of perception (arm
/// states, camera info, depth images, each sorted by header stamp, ties in
/// log-time order) and what the live services published about the plan
/// (its knots, which carry the view each was planned on, and the partial
/// mesh messages, which say which frames perception folded in).
struct RecordedRun {
  std::string file;
  Logged<msg::GraspRequest> request;  ///< The first grasp request.
  std::vector<Logged<msg::KnotConfiguration>> knots;  ///< Of that plan.
  /// That plan's last status with a final state (force closure, none,
  /// failed): its view is the one the planner had after the last knot.
  std::optional<Logged<msg::PlannerStatus>> final_status;
  std::vector<RawMessage> states;  ///< Sorted by stamp.
  std::vector<Logged<sensor_msgs::msg::CameraInfo>> camera_info;
  std::vector<Logged<sensor_msgs::msg::Image>> depth;
  /// Colour images (/tendril/tip_camera/color), sorted by stamp; kept
  /// undecoded, for a perception plugin that uses colour (DecodeImage).
  std::vector<RawMessage> color;
  std::vector<RawMessage> meshes;  ///< Sorted by stamp.
  /// The fused mesh per block (a task scene's run), in the writer's order
  /// (sequence): a recorder that joins late gets the transient-local
  /// history after newer messages, so log time is not publish order.
  std::vector<RawMessage> mesh_blocks;
  /// False when mesh_blocks hold no payloads (LoadOptions).
  bool mesh_block_payloads = true;
  /// Messages whose payload did not decode, by topic (skipped, as the
  /// services drop them).
  std::vector<std::string> undecodable;
};

/// Reads and decodes the topics lockstep replay uses (/tendril/planner/
/// request, /tendril/planner/knots and status, /tendril/arm/state,
/// /tendril/tip_camera/
/// camera_info and depth, /tendril/perception/mesh and mesh_blocks). Throws
/// ReplayError for an invalid MCAP file (the reader's message, with its offset)
/// or one without a grasp request or without depth images.
RecordedRun LoadRecordedRun(const std::string& path,
                            const LoadOptions& options = {});

/// Decodes a recorded arm state; false when it does not decode.
bool DecodeArmState(const RawMessage& raw, msg::ArmState* out);
/// Decodes an image (sensor_msgs/Image); false when it does not decode.
bool DecodeImage(const RawMessage& raw, sensor_msgs::msg::Image* out);
/// Decodes a recorded partial mesh message; false when it does not decode.
bool DecodePartialMesh(const RawMessage& raw, msg::PartialMesh* out);
/// Decodes a partial mesh payload (CDR, encapsulation included); false when
/// it does not decode.
bool DecodePartialMesh(std::span<const std::uint8_t> cdr,
                       msg::PartialMesh* out);
/// Decodes a recorded mesh-block message; false when it does not decode.
bool DecodeMeshBlocks(std::span<const std::uint8_t> cdr, msg::MeshBlocks* out);
/// Decodes a grasp request payload; false when it does not decode.
bool DecodeGraspRequest(std::span<const std::uint8_t> cdr,
                        msg::GraspRequest* out);
/// Decodes a knot payload; false when it does not decode.
bool DecodeKnot(std::span<const std::uint8_t> cdr, msg::KnotConfiguration* out);

}  // namespace tendril::replay
