#include "tendril/replay/recorded_scene_view.h"

#include <algorithm>
#include <exception>

#include "tendril/model/io/scene_loader.h"
#include "tendril/replay/recorded_run.h"
#include "tendril/scene_view/foxglove_scene.h"

namespace tendril::replay {

namespace {

// Blocks of later frames kept at most (then applied, oldest first), so a
// long recording after the plan's end does not grow without bound.
constexpr std::size_t kMaxWaitingBlocks = 4096;

}  // namespace

RecordedSceneView::RecordedSceneView(std::string scene_path)
    : scene_path_(std::move(scene_path)) {}

void RecordedSceneView::Note(const std::string& what) {
  if (std::find(notes_.begin(), notes_.end(), what) == notes_.end()) {
    notes_.push_back(what);
  }
}

std::optional<std::string> RecordedSceneView::Take(
    const std::string& topic, std::span<const std::uint8_t> cdr,
    std::uint64_t log_time_ns) {
  if (topic == "/tendril/planner/request") {
    msg::GraspRequest request;
    if (!DecodeGraspRequest(cdr, &request)) {
      Note("a grasp request did not decode");
      return std::nullopt;
    }
    const std::string path =
        scene_path_.empty() ? request.scene() : scene_path_;
    plan_id_ = request.plan_id();
    first_knot_ = true;
    mesh_changed_ = true;  // The plan's first knot draws the mesh there is.
    scene_.reset();
    try {
      scene_ = planner::LoadScene(path);
    } catch (const std::exception& e) {
      Note("scene " + path + " of plan " + std::to_string(plan_id_) +
           " did not load, its knots are not drawn: " + e.what());
    }
  } else if (topic == "/tendril/perception/mesh") {
    msg::PartialMesh m;
    if (!DecodePartialMesh(cdr, &m)) {
      Note("a partial mesh message did not decode");
      return std::nullopt;
    }
    try {
      services::ApplyMeshMsg(m, &mesh_);
      mesh_changed_ = true;
    } catch (const services::CodecError& e) {
      Note(std::string("a partial mesh message did not apply: ") + e.what());
    }
  } else if (topic == "/tendril/perception/mesh_blocks") {
    msg::MeshBlocks m;
    if (!DecodeMeshBlocks(cdr, &m)) {
      Note("a mesh-block message did not decode");
      return std::nullopt;
    }
    fused_ = true;
    // In the writer's order: a recorder joining late gets the transient-
    // local history after newer messages.
    auto at = std::upper_bound(waiting_blocks_.begin(), waiting_blocks_.end(),
                               m.sequence_number(),
                               [](std::uint64_t s, const msg::MeshBlocks& b) {
                                 return s < b.sequence_number();
                               });
    waiting_blocks_.insert(at, std::move(m));
    while (waiting_blocks_.size() > kMaxWaitingBlocks) {
      try {
        blocks_.Apply(waiting_blocks_.front());
      } catch (const services::CodecError& e) {
        Note(std::string("a mesh-block message did not apply: ") + e.what());
      }
      waiting_blocks_.pop_front();
    }
  } else if (topic == "/tendril/planner/knots") {
    msg::KnotConfiguration k;
    if (!DecodeKnot(cdr, &k)) {
      Note("a knot did not decode");
      return std::nullopt;
    }
    if (!scene_ || k.plan_id() != plan_id_) return std::nullopt;
    planner::PlannedKnot knot;
    try {
      knot = services::FromMsg(k, scene_->arm);
    } catch (const services::CodecError& e) {
      Note("knot " + std::to_string(k.index()) + " of plan " +
           std::to_string(plan_id_) +
           " does not fit the scene's arm: " + e.what());
      return std::nullopt;
    }
    const planner::TriangleMesh* mesh = nullptr;
    if (fused_) {
      // The fused mesh the planner was handed before this knot: the
      // recorded blocks up to the view's frame count.
      if (k.view().updated()) {
        fused_due_ = true;
        due_frames_ = k.view().frames();
      }
      while (fused_due_ && !waiting_blocks_.empty() &&
             waiting_blocks_.front().frames() <= due_frames_) {
        try {
          blocks_.Apply(waiting_blocks_.front());
        } catch (const services::CodecError& e) {
          Note(std::string("a mesh-block message did not apply: ") + e.what());
        }
        waiting_blocks_.pop_front();
      }
      if (fused_due_ && blocks_.consistent() &&
          blocks_.mesh().num_triangles() > 0) {
        mesh = &blocks_.mesh();
        fused_due_ = false;
      }
    } else if (mesh_changed_ && mesh_.valid) {
      mesh = &mesh_.mesh_W;
      mesh_changed_ = false;
    }
    std::string json = scene_view::SceneUpdateJson(*scene_, knot, mesh,
                                                   first_knot_, log_time_ns);
    first_knot_ = false;
    return json;
  }
  return std::nullopt;
}

}  // namespace tendril::replay
