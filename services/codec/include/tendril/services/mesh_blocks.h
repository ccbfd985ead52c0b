#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "octomap_msgs/msg/Octomap.h"
#include "tendril/model/triangle_mesh.h"
#include "tendril/msg/MeshBlocks.h"

namespace tendril::services {

/// The surface in one block of a fused volume, as it travels on
/// rt/tendril/perception/mesh_blocks: per vertex its volume-wide edge id
/// (for welding across blocks), position in W and observation count.
/// No triangles: the block is deleted.
struct MeshBlockData {
  std::uint32_t block_id = 0;
  std::vector<std::uint64_t> edge_ids;
  std::vector<Eigen::Vector3d> vertices_W;
  std::vector<std::uint32_t> observations;
  std::vector<Eigen::Vector3i> triangles;  ///< Into vertices_W.
};

/// One block as a message.
msg::MeshBlock ToMsg(const MeshBlockData& block);

/// A delta: the blocks one frame changed (empty ones delete), stamped by
/// the caller. `num_blocks` is the volume's block count.
msg::MeshBlocks ToMeshBlocksDelta(const std::vector<MeshBlockData>& changed,
                                  std::uint32_t num_blocks,
                                  std::uint64_t sequence_number);

/// A snapshot of every non-empty block, split into parts of at most
/// `max_vertices_per_part` vertices (at least one block per part, and one
/// part when there is no block), with sequence numbers first_sequence,
/// first_sequence + 1, … and the same snapshot_id.
std::vector<msg::MeshBlocks> ToMeshBlocksSnapshot(
    const std::vector<MeshBlockData>& blocks, std::uint32_t num_blocks,
    std::uint64_t snapshot_id, std::uint64_t first_sequence,
    int max_vertices_per_part);

/// The receiving side of rt/tendril/perception/mesh_blocks: keeps the newest
/// surface of every block and welds them into one mesh.
///
/// A delta replaces the blocks it carries (an empty block deletes). A
/// snapshot's parts replace their blocks as they come; when every part of a
/// snapshot has come, the blocks neither it nor a delta since its first
/// part carried are deleted, so a lost delta is repaired by the next
/// snapshot (parts are sent a few at a time, deltas between them). A late
/// joiner applies deltas at once and is complete() after its first whole
/// snapshot. A snapshot with a sequence number not above the newest one (the
/// publisher restarted) starts over; an older delta is ignored.
class MeshBlockAssembler {
 public:
  /// Applies one message. Throws CodecError naming what is wrong (a block
  /// id out of range, a triangle index past its block's vertices, a
  /// non-finite position, an edge id twice in a block, part >= parts), the
  /// state left as it was. Returns false when the message was ignored (an
  /// old delta), true when applied.
  bool Apply(const msg::MeshBlocks& m);

  /// Every block's surface welded: vertices shared by blocks (same edge id)
  /// once, visible = observed (count >= 1), only vertices some triangle
  /// uses; vertices ordered by edge id, so the same blocks give the same
  /// mesh. Rebuilt on the first call after a change.
  const planner::TriangleMesh& mesh() const;
  /// Per vertex of mesh(): its observation count.
  const std::vector<std::uint32_t>& observations() const;

  /// True once a whole snapshot has been applied.
  bool complete() const { return complete_; }
  /// complete(), and no message was lost since the first part of the last
  /// whole snapshot: the blocks are then all as current as the newest
  /// message. A lost delta may have carried a block's new surface while a
  /// later one deleted its old one (the surface moves into the next block
  /// as unseen space is seen), leaving a hole through which an arm planned
  /// on the mesh would pass into the target; so after a loss the mesh is not
  /// consistent until a snapshot begun after it is whole.
  bool consistent() const { return complete_ && consistent_; }
  /// Grows whenever a block's surface changes.
  std::uint64_t version() const { return version_; }
  /// Messages skipped between sequence numbers (lost), over the life.
  std::uint64_t lost() const { return lost_; }
  int num_blocks() const { return int(blocks_.size()); }
  /// Observed vertices (count >= 1) summed over the blocks: a vertex on a
  /// block's border counts once per block (cheap, for growth tests).
  std::uint64_t num_observed() const { return num_observed_; }
  /// The block with this id, or nullptr.
  const MeshBlockData* block(std::uint32_t id) const;

 private:
  void Rebuild() const;

  std::map<std::uint32_t, MeshBlockData> blocks_;
  std::uint64_t newest_sequence_ = 0;
  bool any_ = false;
  bool complete_ = false;
  std::uint64_t version_ = 0;
  std::uint64_t lost_ = 0;
  bool consistent_ = true;
  // The sequence number of the message after the newest loss, and of the
  // first part of the snapshot being collected.
  std::uint64_t loss_sequence_ = 0;
  std::uint64_t snapshot_first_sequence_ = 0;
  std::uint64_t num_observed_ = 0;
  // The snapshot being collected.
  bool collecting_ = false;
  std::uint64_t snapshot_id_ = 0;
  std::vector<bool> parts_seen_;
  std::vector<std::uint32_t> snapshot_blocks_;
  mutable bool stale_ = true;
  mutable planner::TriangleMesh mesh_;
  mutable std::vector<std::uint32_t> observations_;
};

/// An octree as octomap_msgs/Octomap (binary = true: `data` is
/// OcTree::writeBinaryData), with its resolution, stamped `stamp_ns`.
octomap_msgs::msg::Octomap ToOctomapMsg(const std::string& binary_data,
                                        double resolution,
                                        std::int64_t stamp_ns);

/// The binary stream of an octomap_msgs/Octomap. Throws CodecError unless
/// it is binary, an "OcTree", with a positive finite resolution.
std::string FromOctomapMsg(const octomap_msgs::msg::Octomap& m);

}  // namespace tendril::services
