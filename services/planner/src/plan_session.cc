#include "tendril/planner_service/plan_session.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "tendril/model/io/scene_loader.h"
#include "tendril/perception/mesh_offset.h"

#if TENDRIL_HAVE_FUSION
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <sstream>
#endif

namespace tendril::planner_service {

PreparedPlan PreparePlan(const std::string& scene_path,
                         const std::string& strategy, std::uint64_t seed,
                         bool mesh_visibility) {
  PreparedPlan p;
  p.scene = planner::LoadScene(scene_path);
  p.options = planner::PlannerOptions::FromScene(p.scene);
  if (!strategy.empty()) {
    const auto s = planner::ParseVertexStrategy(strategy);
    if (!s) throw std::invalid_argument("unknown strategy " + strategy);
    p.options.strategy = *s;
  }
  if (seed != 0) p.options.seed = seed;
  // A contact counts only on an observed surface of the fused mesh.
  // Its unseen space is solid: a short tip section must curl to look
  // (PlannerOptions::probe_small_steps).
  if (p.scene.target.unknown) {
    p.options.feasibility.contacts_on_visible_only = true;
    p.options.probe_small_steps = true;
  }
  if (mesh_visibility) {
    p.scene.target.mesh_W.visible.assign(p.scene.target.mesh_W.num_vertices(),
                                         0);
  } else {
    p.scene.target.mesh_W.SetAllVisible();
  }
  return p;
}

std::shared_ptr<fcl::CollisionGeometryd> ObstacleGeometryFromBinary(
    const std::string& binary, double resolution) {
#if TENDRIL_HAVE_FUSION
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  // An empty tree's writeBinaryData writes nothing, which readBinaryData
  // refuses: it is a map with nothing in it.
  std::istringstream data(binary);
  if (!binary.empty() && !tree->readBinaryData(data)) {
    throw std::runtime_error("its binary data does not read");
  }
  return std::make_shared<fcl::OcTreed>(
      std::shared_ptr<const octomap::OcTree>(tree));
#else
  (void)binary;
  (void)resolution;
  throw std::runtime_error("this build has no OctoMap");
#endif
}

std::uint64_t SessionLink::NumObserved() const {
  const planner::TriangleMesh* m = mesh();
  std::uint64_t n = 0;
  if (m != nullptr) {
    for (std::uint8_t v : m->visible) n += v != 0;
  }
  return n;
}

PlanSession::PlanSession(const planner::Scene& scene,
                         const SessionOptions& options, SessionLink* link)
    : scene_(scene),
      free_at_c0_(perception::ArmSolidBalls(scene.arm, scene.initial)),
      options_(options),
      link_(link),
      last_heard_s_(link->MonotonicSeconds()),
      last_mesh_s_(link->MonotonicSeconds()) {}

void PlanSession::OnKnot(const planner::PlannedKnot& knot,
                         planner::TargetUpdate* update) {
  metrics_ = knot.so_far;  // The planner carries them on each knot.
  const double t0 = link_->MonotonicSeconds();
  link_->PublishKnot(knot, metrics_, view_);
  // Set again when TakeMesh hands over a new view.
  view_.updated = false;
  view_.map_updated = false;
  link_->PublishStatus(SessionState::kProbing, "", metrics_);
  const double t1 = link_->MonotonicSeconds();
  WaitForExecutor(knot.index);
  const double t2 = link_->MonotonicSeconds();
  if (options_.mesh_visibility) WaitForFreshView();
  const double t3 = link_->MonotonicSeconds();
  TakeMesh(update);
  const double t4 = link_->MonotonicSeconds();
  if (options_.mesh_visibility) WaitForPerception(update);
  // What the service adds per knot to the planner library's own time:
  // publishing and taking the mesh; not the arm's motion, not the wait for
  // a camera frame (reported apart), not a pause for perception.
  overhead_s_.push_back((t1 - t0) + (t4 - t3));
  camera_wait_s_.push_back(t3 - t2);
}

bool PlanSession::StopRequested() {
  return link_->StopRequested() || !failure_.empty();
}

void PlanSession::WaitForExecutor(int index) {
  const int wanted = index - options_.lookahead;
  if (wanted < 0) return;
  bool paused = false;
  while (!link_->StopRequested()) {
    if (const std::optional<ExecutorProgress> st =
            link_->TakeExecutorStatus(0.1)) {
      if (rejected_at_start_ < 0) rejected_at_start_ = st->rejected_knots;
      if (st->rejected_knots > rejected_at_start_) {
        failure_ = "the executor rejected a knot: " + st->message;
        link_->Log(failure_);
        return;
      }
      reached_ = std::max<long>(reached_, st->knot_index);
      last_heard_s_ = link_->MonotonicSeconds();
    }
    if (reached_ >= wanted) break;
    if (!paused && link_->MonotonicSeconds() - last_heard_s_ >
                       options_.executor_silence_s) {
      link_->PublishStatus(
          SessionState::kPaused,
          "waiting for the executor to reach knot " + std::to_string(wanted),
          metrics_);
      paused = true;
    }
  }
}

std::optional<bool> PlanSession::ApplyOne(double timeout_s,
                                          std::int64_t* stamp) {
  const std::optional<MeshSample> sample = link_->TakeMesh(timeout_s);
  if (!sample) return std::nullopt;
  if (!sample->applied) return false;
  *stamp = sample->frame_stamp_ns;
  newest_ = *sample;
  last_mesh_s_ = link_->MonotonicSeconds();
  mesh_changed_ = true;
  fused_dirty_ |= sample->changed;
  return true;
}

void PlanSession::WaitForFreshView() {
  const std::int64_t reached_ns = link_->NowNanoseconds();
  // Before the first snapshot nothing is known: wait longer for it.
  const double give_up =
      link_->MonotonicSeconds() + (link_->mesh() != nullptr
                                       ? options_.fresh_view_wait_s
                                       : options_.perception_timeout_s);
  while (!link_->StopRequested() && link_->MonotonicSeconds() < give_up) {
    std::int64_t stamp = 0;
    if (ApplyOne(0.05, &stamp).value_or(false) && stamp >= reached_ns) return;
  }
}

void PlanSession::WaitForPerception(planner::TargetUpdate* update) {
  if (link_->MonotonicSeconds() - last_mesh_s_ <=
      options_.perception_timeout_s) {
    return;
  }
  link_->Log("no partial mesh for " +
             std::to_string(options_.perception_timeout_s) +
             " s: paused until the perception service is back");
  link_->PublishStatus(SessionState::kPaused,
                       "waiting for the perception service (no partial mesh)",
                       metrics_);
  std::int64_t stamp = 0;
  while (!link_->StopRequested() && !ApplyOne(0.2, &stamp).value_or(false)) {
  }
  if (link_->StopRequested()) return;
  TakeMesh(update);  // Hands the mesh applied above to the planner.
  link_->Log("the partial mesh is back: planning again");
  link_->PublishStatus(SessionState::kProbing, "", metrics_);
}

std::optional<planner::TriangleMesh> PlanSession::WaitForFirstFusedMesh(
    double timeout_s) {
  const std::int64_t asked_ns = link_->NowNanoseconds();
  const double give_up = link_->MonotonicSeconds() + timeout_s;
  bool fresh = false;
  while (!link_->StopRequested() && link_->MonotonicSeconds() < give_up) {
    std::int64_t stamp = 0;
    if (ApplyOne(0.05, &stamp).value_or(false) && stamp >= asked_ns) {
      fresh = true;
    }
    const planner::TriangleMesh* mesh = link_->mesh();
    if (fresh && mesh != nullptr && mesh->num_triangles() > 0) {
      mesh_changed_ = false;
      ViewNewest();
      return Deliver();
    }
  }
  return std::nullopt;
}

planner::TriangleMesh PlanSession::Deliver() {
  fused_dirty_ = false;
  knots_since_mesh_ = 0;
  observed_at_last_mesh_ = link_->NumObserved();
  delivered_ = perception::OffsetAlongVertexNormals(
      *link_->mesh(), options_.margins, free_at_c0_);
  ++num_mesh_updates_;
  return delivered_;
}

void PlanSession::TakeFusedMesh(planner::TargetUpdate* update) {
  ++knots_since_mesh_;
  if (std::optional<ObstacleMap> map = link_->TakeObstacles()) {
    update->obstacles = std::move(map->geometry);
    view_.map_updated = true;
    view_.map_stamp_ns = map->stamp_ns;
    ++num_map_updates_;
  }
  // mesh() may assemble the whole mesh: only when it is to be handed over.
  if (!fused_dirty_) return;
  const double observed = double(link_->NumObserved());
  const double before = double(observed_at_last_mesh_);
  const bool grew =
      observed >=
      std::max((1.0 + options_.min_observed_growth) * before, before + 50.0);
  if (!grew && knots_since_mesh_ < options_.max_knots_between_meshes) return;
  const planner::TriangleMesh* mesh = link_->mesh();
  if (mesh == nullptr || mesh->num_triangles() == 0) return;
  update->has_mesh = true;
  update->mesh_W = Deliver();
  ViewNewest();
}

void PlanSession::TakeMesh(planner::TargetUpdate* update) {
  std::int64_t stamp = 0;
  while (ApplyOne(0.0, &stamp).has_value()) {
  }
  if (options_.fused_target) {
    mesh_changed_ = false;
    if (options_.mesh_visibility) TakeFusedMesh(update);
    return;
  }
  const bool changed = mesh_changed_;
  mesh_changed_ = false;
  const planner::TriangleMesh* mesh = link_->mesh();
  if (!changed || !options_.mesh_visibility || mesh == nullptr) return;
  if (mesh->num_vertices() == scene_.target.mesh_W.num_vertices()) {
    // Visibility only grows within a plan: a restarted perception service
    // starts from nothing, but what was seen stays seen.
    known_visible_.resize(mesh->visible.size(), 0);
    for (size_t v = 0; v < known_visible_.size(); ++v) {
      known_visible_[v] = known_visible_[v] || mesh->visible[v];
    }
    update->has_visibility = true;
    update->visible = known_visible_;
  } else if (mesh->num_triangles() > 0) {
    update->has_mesh = true;
    update->mesh_W = *mesh;
  } else {
    return;
  }
  ViewNewest();
}

void PlanSession::ViewNewest() {
  view_.updated = true;
  view_.frame_stamp_ns = newest_.frame_stamp_ns;
  view_.frames = newest_.frames;
}

std::optional<planner::PlanResult> PlanSession::Plan(
    planner::Scene* scene, const planner::PlannerOptions& options,
    double first_mesh_timeout_s) {
  if (options_.fused_target) {
    // The planner starts from what perception has fused so far, from a
    // frame taken after the request (the arm's place at C0 seen).
    link_->Log("waiting for the fused mesh of " + scene->name);
    std::optional<planner::TriangleMesh> first =
        WaitForFirstFusedMesh(first_mesh_timeout_s);
    if (!first) return std::nullopt;
    scene->target.mesh_W = std::move(*first);
    link_->Log(
        "fused mesh: " + std::to_string(scene->target.mesh_W.num_vertices()) +
        " vertices, " + std::to_string(link_->NumObserved()) + " observed");
  }
  planner::PlanResult r = planner::PlanGrasp({*scene}, options, this);
  // Files show the target as the planner last had it.
  if (options_.fused_target) scene->target.mesh_W = delivered_;
  return r;
}

std::string PlanSession::TimingSummary() const {
  auto stats = [](std::vector<double> v) {
    if (v.empty()) return std::string("n/a");
    std::sort(v.begin(), v.end());
    auto at = [&v](double q) {
      return 1e3 * v[std::min(v.size() - 1, size_t(q * (v.size() - 1)))];
    };
    char text[96];
    std::snprintf(text, sizeof text, "p50 %.3f ms, p99 %.3f ms, max %.3f ms",
                  at(0.5), at(0.99), 1e3 * v.back());
    return std::string(text);
  };
  return "service overhead per knot " + stats(overhead_s_) +
         "; camera wait per knot " + stats(camera_wait_s_) + " (" +
         std::to_string(overhead_s_.size()) + " knots)";
}

}  // namespace tendril::planner_service
