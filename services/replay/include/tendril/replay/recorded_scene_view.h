#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/msg/MeshBlocks.h"
#include "tendril/services/codec.h"
#include "tendril/services/mesh_blocks.h"

namespace tendril::replay {

/// Builds the 3D view of a grasp from the topics a recording carries, as
/// they are recorded: a grasp request (/tendril/planner/request) names the
/// scene (its arm and obstacles), the partial mesh messages
/// (/tendril/perception/mesh) give perception's mesh, and each knot of the
/// requested plan (/tendril/planner/knots) becomes one foxglove.SceneUpdate
/// (scene_view::SceneUpdateJson): the arm, the knot's contacts, the partial
/// mesh as it was when the knot arrived (when it changed since the knot
/// before) and, with the plan's first knot, the obstacles. The recorder
/// writes these on /tendril/scene beside the raw topics.
///
/// A task scene's run (the fusion plugin) carries the fused mesh per block
/// (/tendril/perception/mesh_blocks) instead: the view assembles the
/// recorded blocks (services::MeshBlockAssembler, as the live planner
/// does) and draws the fused mesh at each knot whose recorded view says a
/// new mesh was handed to the planner, as it was at that view's frame
/// count (the blocks of later frames wait), observed and unseen parts in
/// their colours; when the recorded blocks are not whole there (a lost
/// message), the mesh is drawn at the next knot where they are.
class RecordedSceneView {
 public:
  /// `scene_path`: the scene file to draw; empty: the one each request
  /// names.
  explicit RecordedSceneView(std::string scene_path = "");

  /// Takes one recorded message (ROS 2 topic name, CDR payload with its
  /// encapsulation, log time in ns). Returns the SceneUpdate JSON to log at
  /// the same time when it is a knot of the requested plan; nullopt for any
  /// other message, one that does not decode, or a knot with no scene to
  /// draw it in (see notes()).
  std::optional<std::string> Take(const std::string& topic,
                                  std::span<const std::uint8_t> cdr,
                                  std::uint64_t log_time_ns);

  /// Why messages were not drawn (a scene that did not load, payloads that
  /// did not decode), each said once.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  void Note(const std::string& what);

  std::string scene_path_;
  std::optional<planner::Scene> scene_;  // Of the current request.
  std::uint64_t plan_id_ = 0;
  bool first_knot_ = true;  // The plan's first knot draws the obstacles.
  services::ReceivedMesh mesh_;
  bool mesh_changed_ = false;
  // The fused mesh: the recorded blocks applied up to the last drawn
  // view, and those of later frames.
  services::MeshBlockAssembler blocks_;
  std::deque<msg::MeshBlocks> waiting_blocks_;
  bool fused_ = false;      // Mesh blocks were recorded.
  bool fused_due_ = false;  // A handed-over fused mesh is not drawn yet.
  std::uint32_t due_frames_ = 0;
  std::vector<std::string> notes_;
};

}  // namespace tendril::replay
