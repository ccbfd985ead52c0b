#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/perception/mesh_offset.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::planner_service {

/// What the planner service tells the world about a plan in progress.
enum class SessionState { kProbing, kPaused };

/// The executor's progress as its status reports it.
struct ExecutorProgress {
  std::uint32_t knot_index = 0;  ///< The last knot the arm reached.
  std::uint32_t rejected_knots = 0;
  std::string message;
};

/// One partial mesh sample as the link took it.
struct MeshSample {
  bool applied =
      false;  ///< False: refused (bad, or a delta before a snapshot).
  std::int64_t frame_stamp_ns = 0;  ///< The newest camera frame behind it.
  std::uint32_t frames = 0;  ///< Depth frames perception had folded into it.
  /// False when it left the mesh as it was (a frame that changed nothing).
  bool changed = true;
};

/// The view a knot was planned on: whether a new partial mesh was handed to
/// the planner just before it, and which (its newest frame and frame
/// count); with a fused target also whether a new obstacle map was, and
/// which (its stamp, the newest frame folded into it). Published with the
/// knot, so a lockstep replay can hand over the same view.
struct KnotView {
  bool updated = false;
  std::int64_t frame_stamp_ns = 0;
  std::uint32_t frames = 0;
  bool map_updated = false;
  std::int64_t map_stamp_ns = 0;
};

/// A perceived obstacle map as a link took it: FCL geometry in W and the
/// map's stamp (the newest camera frame folded into it).
struct ObstacleMap {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  std::int64_t stamp_ns = 0;
};

/// An obstacle map as FCL geometry from OcTree::writeBinaryData's bytes
/// (octomap_msgs/Octomap's `data`, binary) at `resolution`; empty bytes are
/// an empty map (writeBinaryData writes nothing for one). Throws
/// std::runtime_error when the bytes do not read, or when this build has
/// no OctoMap. The planner service and lockstep replay share it.
std::shared_ptr<fcl::CollisionGeometryd> ObstacleGeometryFromBinary(
    const std::string& binary, double resolution);

/// The outside world of a PlanSession: where knots and status go, where
/// executor progress and partial meshes come from, and the clocks. The
/// planner service implements it over DDS; tests implement it by hand.
class SessionLink {
 public:
  virtual ~SessionLink() = default;
  /// Publishes a knot with the plan's metrics so far (knot.so_far) and the
  /// view it was planned on.
  virtual void PublishKnot(const planner::PlannedKnot& knot,
                           const planner::PlanMetrics& so_far,
                           const KnotView& view) = 0;
  /// Publishes the plan's state.
  virtual void PublishStatus(SessionState state, const std::string& message,
                             const planner::PlanMetrics& so_far) = 0;
  /// Waits up to timeout_s for an executor status; nullopt on timeout.
  virtual std::optional<ExecutorProgress> TakeExecutorStatus(
      double timeout_s) = 0;
  /// Waits up to timeout_s for a partial mesh sample and applies it;
  /// nullopt when none came.
  virtual std::optional<MeshSample> TakeMesh(double timeout_s) = 0;
  /// The newest applied partial mesh (visible flags: observed), or nullptr
  /// before the first snapshot.
  virtual const planner::TriangleMesh* mesh() const = 0;
  /// Observed vertices of the newest mesh; links whose mesh() is costly to
  /// assemble may count them more cheaply (approximately).
  virtual std::uint64_t NumObserved() const;
  /// The newest perceived obstacle map that came since the last call, or
  /// nullopt when none came (or it did not read). Default: none ever.
  virtual std::optional<ObstacleMap> TakeObstacles() { return std::nullopt; }
  /// Seconds on a monotonic clock.
  virtual double MonotonicSeconds() = 0;
  /// Nanoseconds on the clock of message stamps.
  virtual std::int64_t NowNanoseconds() = 0;
  /// True once the service is asked to stop.
  virtual bool StopRequested() = 0;
  /// A line for the service's log.
  virtual void Log(const std::string& line) = 0;
};

/// A grasp request made ready to plan: the scene (with every target vertex
/// unseen under mesh visibility, else all visible) and the planner's
/// options from the scene, the strategy (empty: the scene's) and the seed
/// (0: the scene's). The planner service and lockstep replay share it.
struct PreparedPlan {
  planner::Scene scene;
  planner::PlannerOptions options;
};

/// A task scene (its target unknown) is planned from the fused mesh: the
/// target mesh stays empty until PlanSession::WaitForFirstFusedMesh, and a
/// contact counts only on an observed surface
/// (FeasibilityOptions::contacts_on_visible_only).
///
/// Loads and prepares a request. Throws std::exception (the loader's, or
/// std::invalid_argument for an unknown strategy) naming what is wrong.
PreparedPlan PreparePlan(const std::string& scene_path,
                         const std::string& strategy, std::uint64_t seed,
                         bool mesh_visibility);

/// Options of PlanSession; every field has a default.
struct SessionOptions {
  /// Plan up to this many knots ahead of the executor.
  int lookahead = 1;
  /// Vertices become visible from the partial mesh (else all are).
  bool mesh_visibility = true;
  /// With mesh visibility: no partial mesh for this long pauses planning
  /// until one comes, since every further knot would be planned blind.
  double perception_timeout_s = 5.0;
  /// How long to wait after a knot is reached for a mesh built from a
  /// camera frame taken since. Perception answers every frame (15 Hz), so
  /// the wait normally ends within 0.1 s; the deadline is generous because
  /// a knot planned on a stale view is a different plan: under load the
  /// view came after 0.4 s (p99), and with 0.3 s a teapot_u grasp over
  /// three namespaces once ended without force closure.
  double fresh_view_wait_s = 2.0;
  /// Executor silence before the status says the plan waits for it.
  double executor_silence_s = 1.0;
  /// The target is unknown (a task scene): the partial mesh is perception's
  /// fused mesh, which replaces the planner's target whenever it is handed
  /// over. The planner rebuilds its models of the whole mesh (about 10^5
  /// triangles over the region) on each, so a changed mesh goes over only
  /// when its observed vertices grew by min_observed_growth (and by 50)
  /// or max_knots_between_meshes knots passed, grown outward by `margins`;
  /// the same rules as tendril-plan --simulate
  /// (docs/perception.md).
  bool fused_target = false;
  /// How the fused mesh is grown into the planner's target; the same rule
  /// as tendril-plan --simulate.
  perception::MeshMargins margins;
  double min_observed_growth = 0.05;
  int max_knots_between_meshes = 20;
};

/// The planner service's pacing of one plan, with no middleware: a
/// KnotObserver for planner::PlanGrasp that publishes each knot, waits
/// until the executor has reached the knot lookahead behind it, waits
/// briefly for a view of the object from there, hands the planner the
/// newest partial mesh (visibility only grows within a plan: what was seen
/// stays seen), and pauses while perception is silent. A knot the executor
/// rejects ends the plan: the executor would never reach it.
class PlanSession : public planner::KnotObserver {
 public:
  /// `scene` (the request's, whose target mesh the partial mesh refines)
  /// and `link` must outlive the session.
  PlanSession(const planner::Scene& scene, const SessionOptions& options,
              SessionLink* link);

  void OnKnot(const planner::PlannedKnot& knot,
              planner::TargetUpdate* update) override;
  bool StopRequested() override;

  /// Plans `scene` (the session's, which it may change) with `options`
  /// through this session: with a fused target it first waits up to
  /// first_mesh_timeout_s for the first fused mesh (WaitForFirstFusedMesh)
  /// and makes it the target, and at the end leaves the target as the
  /// planner last had it (delivered_mesh()). nullopt when no fused mesh
  /// came. tendril-planner and lockstep replay plan through it.
  std::optional<planner::PlanResult> Plan(
      planner::Scene* scene, const planner::PlannerOptions& options,
      double first_mesh_timeout_s);

  /// With a fused target: waits up to timeout_s for a whole partial mesh
  /// with triangles built from a camera frame taken after this call, and
  /// returns it as the planner's first target (grown by surface_margin);
  /// nullopt when none came in time or stop was requested.
  std::optional<planner::TriangleMesh> WaitForFirstFusedMesh(double timeout_s);
  /// With a fused target: the last mesh handed to the planner.
  const planner::TriangleMesh& delivered_mesh() const { return delivered_; }
  /// With a fused target: meshes and obstacle maps handed to the planner.
  int num_mesh_updates() const { return num_mesh_updates_; }
  int num_map_updates() const { return num_map_updates_; }

  /// The view the next knot is to be planned on (what was handed over
  /// since the last knot); at the end, what the planner had when it
  /// stopped.
  const KnotView& next_view() const { return view_; }
  /// Why the plan was ended early; empty when it was not.
  const std::string& failure() const { return failure_; }
  /// The plan's metrics so far.
  const planner::PlanMetrics& metrics() const { return metrics_; }
  /// Median, p99 and max of the per-knot service overhead (publishing and
  /// taking the mesh) and of the camera wait, for the log.
  std::string TimingSummary() const;

 private:
  void WaitForExecutor(int index);
  void WaitForFreshView();
  void WaitForPerception(planner::TargetUpdate* update);
  // Takes one sample: nullopt when none came, else whether it applied.
  std::optional<bool> ApplyOne(double timeout_s, std::int64_t* stamp);
  void TakeMesh(planner::TargetUpdate* update);
  void TakeFusedMesh(planner::TargetUpdate* update);
  planner::TriangleMesh Deliver();
  // Sets the mesh part of the next knot's view from the newest sample.
  void ViewNewest();

  const planner::Scene& scene_;
  // The arm's solid at C0 (proven free): the fused frontier is kept out of
  // it (perception::ArmSolidBalls), as tendril-plan --simulate does.
  std::vector<perception::FreeBall> free_at_c0_;
  SessionOptions options_;
  SessionLink* link_;
  planner::PlanMetrics metrics_;
  long reached_ = -1;
  long rejected_at_start_ = -1;
  std::string failure_;
  double last_heard_s_;
  double last_mesh_s_;
  bool mesh_changed_ = false;  // Applied since the planner last looked.
  MeshSample newest_;          // The last applied sample.
  KnotView view_;              // What the next knot is planned on.
  std::vector<std::uint8_t> known_visible_;
  std::vector<double> overhead_s_, camera_wait_s_;
  // Fused target.
  bool fused_dirty_ = false;  // The mesh changed since the last handover.
  std::uint64_t observed_at_last_mesh_ = 0;
  int knots_since_mesh_ = 0;
  planner::TriangleMesh delivered_;
  int num_mesh_updates_ = 0;
  int num_map_updates_ = 0;
};

}  // namespace tendril::planner_service
