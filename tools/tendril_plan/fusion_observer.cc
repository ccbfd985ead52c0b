#include "tendril_plan/fusion_observer.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

#include "tendril/perception/mesh_offset.h"

namespace tendril::tools {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// The world as the task's camera sees it: the world's geometry with the
// task's camera block (the camera belongs to the arm, which the task
// describes).
planner::Scene RenderScene(const planner::Scene& task,
                           const planner::Scene& world) {
  if (!task.target.unknown) {
    throw std::invalid_argument(
        "'" + task.name +
        "' is not a task scene: its target has a mesh (give the task scene, "
        "whose target is unknown, as TASK)");
  }
  if (world.target.unknown || world.target.mesh_W.triangles.empty()) {
    throw std::invalid_argument(
        "'" + world.name +
        "' is not a world scene: its target is unknown (give the world "
        "scene, whose target has a mesh, as WORLD)");
  }
  if (!task.camera.present) {
    throw std::invalid_argument("task scene '" + task.name +
                                "' has no camera block to simulate");
  }
  const planner::ArmModel& a = task.arm;
  const planner::ArmModel& b = world.arm;
  bool same = a.sections.size() == b.sections.size() &&
              a.X_WBase.isApprox(b.X_WBase, 1e-9);
  for (size_t k = 0; same && k < a.sections.size(); ++k) {
    const auto& p = a.sections[k];
    const auto& q = b.sections[k];
    same = p.radius == q.radius && p.length_min == q.length_min &&
           p.length_max == q.length_max && p.curvature_max == q.curvature_max;
  }
  if (!same) {
    throw std::invalid_argument("the arms of task '" + task.name +
                                "' and world '" + world.name +
                                "' differ (base pose or sections)");
  }
  planner::Scene scene = world;
  scene.camera = task.camera;
  return scene;
}

}  // namespace

FusionObserver::FusionObserver(const planner::Scene& task,
                               const planner::Scene& world,
                               const FusionObserverOptions& options)
    : free_at_c0_(perception::ArmSolidBalls(task.arm, task.initial)),
      renderer_(RenderScene(task, world)),
      noise_(options.noise),
      fusion_(options.fusion),
      options_(options) {
  fusion_.Reset(task);
}

perception::SensorFrame ToSensorFrame(perception::CameraFrame&& c,
                                      const perception::CameraIntrinsics& k,
                                      perception::DepthNoiseModel* noise,
                                      const planner::Configuration& C,
                                      std::int64_t stamp_ns) {
  perception::SensorFrame f;
  f.width = c.width;
  f.height = c.height;
  f.depth = std::move(c.depth);
  f.rgb = std::move(c.rgb);
  f.fx = k.fx;
  f.fy = k.fy;
  f.cx = k.cx;
  f.cy = k.cy;
  f.X_WC = noise->PerturbPose(c.X_WC);
  f.arm = C;
  f.stamp_ns = stamp_ns;
  return f;
}

bool FusionObserver::Observe(const planner::Configuration& C,
                             double insertion) {
  const Clock::time_point t0 = Clock::now();
  perception::CameraFrame c = renderer_.Render(C, insertion);
  noise_.Apply(&c.depth);
  const perception::SensorFrame f = ToSensorFrame(
      std::move(c), renderer_.intrinsics(), &noise_, C, stamp_ns_);
  stamp_ns_ += 33'000'000;
  const Clock::time_point t1 = Clock::now();
  const bool changed = fusion_.OnFrame(f);
  render_time_s_ += Seconds(t0, t1);
  fusion_time_s_ += Seconds(t1, Clock::now());
  ++num_frames_;
  mesh_dirty_ |= changed;
  return changed;
}

int FusionObserver::ObserveInsertion(const planner::Configuration& C0,
                                     double distance, double step) {
  const int steps = step > 0.0 ? static_cast<int>(distance / step) : 0;
  for (int k = steps; k >= 0; --k) Observe(C0, k * step);
  return steps + 1;
}

void FusionObserver::OnKnot(const planner::PlannedKnot& knot,
                            planner::TargetUpdate* update) {
  // C0 was seen at the end of the insertion; every later knot is new.
  if (knot.index > 0 || num_frames_ == 0) Observe(knot.C, 0.0);
  const Clock::time_point t0 = Clock::now();
  ++knots_since_mesh_;
  if (mesh_dirty_) {
    // Rebuilding the planner's models of a ~10^5-triangle mesh costs far
    // more than a knot, so a changed mesh goes out when its observed part
    // grew enough, or after enough knots.
    const int observed = NumObserved();
    const bool grew =
        observed >=
        std::max((1.0 + options_.min_observed_growth) * observed_at_last_mesh_,
                 observed_at_last_mesh_ + 50.0);
    if (grew || knots_since_mesh_ >= options_.max_knots_between_meshes) {
      update->has_mesh = true;
      update->mesh_W = TakeMesh();
      ++num_mesh_updates_;
    }
  }
  const std::uint64_t signature = OccupiedSignature();
  if (signature != map_signature_) {
    update->obstacles = ObstacleGeometry();
    map_signature_ = signature;
    ++num_map_updates_;
  }
  fusion_time_s_ += Seconds(t0, Clock::now());
}

planner::TriangleMesh FusionObserver::PlannerMesh() const {
  return perception::OffsetAlongVertexNormals(FusedMesh(), options_.margins,
                                              free_at_c0_);
}

planner::TriangleMesh FusionObserver::FusedMesh() const {
  const planner::TriangleMesh& m = fusion_.mesh();
  std::vector<int> index(m.vertices.size(), -1);
  planner::TriangleMesh out;
  out.triangles.reserve(m.triangles.size());
  for (const Eigen::Vector3i& t : m.triangles) {
    Eigen::Vector3i u;
    for (int j = 0; j < 3; ++j) {
      int& i = index[t[j]];
      if (i < 0) {
        i = static_cast<int>(out.vertices.size());
        out.vertices.push_back(m.vertices[t[j]]);
        out.visible.push_back(m.visible.empty() ? 0 : m.visible[t[j]]);
      }
      u[j] = i;
    }
    out.triangles.push_back(u);
  }
  return out;
}

planner::TriangleMesh FusionObserver::TakeMesh() {
  mesh_dirty_ = false;
  knots_since_mesh_ = 0;
  observed_at_last_mesh_ = NumObserved();
  delivered_ = PlannerMesh();
  return delivered_;
}

int FusionObserver::NumObserved() const {
  int n = 0;
  for (std::uint8_t v : fusion_.mesh().visible) n += v != 0;
  return n;
}

std::vector<std::uint32_t> FusionObserver::PlannerObservations() const {
  const planner::TriangleMesh& m = fusion_.mesh();
  const std::vector<std::uint32_t>& counts = fusion_.observations();
  std::vector<char> used(m.vertices.size(), 0);
  std::vector<std::uint32_t> out;
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int j = 0; j < 3; ++j) {
      if (used[t[j]]) continue;
      used[t[j]] = 1;
      out.push_back(counts[t[j]]);
    }
  }
  return out;
}

std::shared_ptr<fcl::OcTreed> FusionObserver::ObstacleGeometry() const {
  auto tree =
      std::make_shared<const octomap::OcTree>(fusion_.obstacle_map().tree());
  return std::make_shared<fcl::OcTreed>(tree);
}

std::uint64_t FusionObserver::OccupiedSignature() const {
  const octomap::OcTree& tree = fusion_.obstacle_map().tree();
  std::uint64_t sum = 0, count = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::OcTreeKey key = it.getKey();
    std::uint64_t h = (std::uint64_t(key[0]) << 40) ^
                      (std::uint64_t(key[1]) << 20) ^ key[2] ^
                      (std::uint64_t(it.getDepth()) << 60);
    // splitmix64's finaliser, so that the sum does not cancel.
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    h ^= h >> 31;
    sum += h;
    ++count;
  }
  return count == 0 ? 0 : sum ^ (count * 0x9e3779b97f4a7c15ULL);
}

}  // namespace tendril::tools
