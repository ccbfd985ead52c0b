#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "tendril/planner/feasibility_checker.h"
#include "tendril/planner/force_closure.h"
#include "tendril/planner/knot_generator.h"
#include "tendril/planner/scene.h"
#include "tendril/planner/vertex_strategy.h"

namespace tendril::planner {

/// A grasp problem: the arm, C0, obstacles, contact parameters and the target
/// mesh with its per-vertex visibility flags (scene.target.mesh_W.visible).
struct GraspProblem {
  Scene scene;
};

/// Planner options; FromScene() takes the scene's planner block.
struct PlannerOptions {
  VertexStrategy strategy = VertexStrategy::kNearest;
  std::uint64_t seed = 1;
  double step_length = 0.005;
  double step_curvature = 0.25;
  double step_phi = 0.05;
  int repair_tries = 8;
  double aim_gap = 0.002;  ///< See KnotRequest::aim_gap.
  double motion_resolution = 1e-3;
  int cone_edges = 8;  ///< Friction cone edges of the force-closure test.
  /// Sweep the sections from the tip to the base (the order the paper's
  /// introduction describes) instead of base to tip (its Algorithm 1).
  bool tip_first = false;
  /// Safety cap on generated knots (the paper's per-section step budget
  /// ends planning long before on any sane scene).
  int max_knots = 20000;
  FeasibilityOptions feasibility;

  /// The options a scene's planner block asks for. Throws
  /// std::invalid_argument on an unknown strategy name.
  static PlannerOptions FromScene(const Scene& scene);
};

/// One knot configuration of the path (C0 is knot 0).
struct PlannedKnot {
  int index = 0;
  Configuration C;
  int moved_section = -1;               ///< 0-based; −1 for C0.
  std::vector<Eigen::Vector3d> tips_W;  ///< p_1 … p_n.
  std::vector<Contact> contacts;        ///< Contacts of C with the target.
  std::int64_t collision_checks = 0;    ///< Checks spent since the last knot.
  double planning_time_s = 0.0;         ///< Planner time since the last knot.
};

/// A change of the target that an observer hands back between knots.
struct TargetUpdate {
  bool has_mesh = false;
  TriangleMesh mesh_W;  ///< New geometry (its own visible flags are used).
  bool has_visibility = false;
  std::vector<std::uint8_t> visible;  ///< New flags for the current mesh.
};

/// Receives each knot as it is generated (the planner service streams them).
class KnotObserver {
 public:
  virtual ~KnotObserver() = default;
  /// Called with C0 first, then with every new knot. The observer may fill
  /// `update`; it is applied before the next knot is planned. Time spent here
  /// is not planning time.
  virtual void OnKnot(const PlannedKnot& knot, TargetUpdate* update) = 0;
  /// Polled between knots: true ends planning with status kFailed.
  virtual bool StopRequested() { return false; }
};

/// The paper's five metrics plus ε (plan-result.md).
struct PlanMetrics {
  int knots = 0;  ///< Generated knots, C0 excluded.
  double planning_time_per_knot_ms = 0.0;
  double total_planning_time_s = 0.0;
  double avg_collision_checks_per_knot = 0.0;
  double path_length_m = 0.0;
  double epsilon = 0.0;
};

/// Outcome of PlanGrasp.
struct PlanResult {
  enum class Status { kForceClosure, kNoForceClosure, kFailed };
  Status status = Status::kFailed;
  std::string message;
  std::vector<PlannedKnot> knots;  ///< C0 first.
  std::vector<Contact> contacts;   ///< Of the last knot.
  ForceClosureResult force_closure;
  PlanMetrics metrics;
  std::int64_t total_collision_checks = 0;
  double force_closure_time_s = 0.0;  ///< Included in total planning time.
  /// Algorithm 2 calls that ended each way, indexed by KnotOutcome.
  std::vector<int> outcome_counts;
};

/// "force_closure", "no_force_closure" or "failed".
const char* PlanStatusName(PlanResult::Status status);

/// Algorithm 1 (GenGrasp): plans a progressive contour-following grasp.
///
/// From C0, sweeps sections 1 … n, each making one small feasible move
/// (Algorithm 2, repaired by Algorithm 3) per sweep, until a whole sweep has
/// every section paused ("wrapping paused" or its step budget spent); then
/// tests force closure on the contacts of the final knot. Section i may move
/// at most max_i = ceil((s_max_i − s_min_i)/step_length +
/// κ_max_i/step_curvature) times: the steps one move takes in length and in
/// curvature to sweep both ranges (the paper's "max", per section since the
/// ranges differ). Deterministic for a given problem, options and seed.
/// Never throws on bad problems: an infeasible C0, a C0 outside the limits or
/// a malformed scene give status kFailed with a message.
PlanResult PlanGrasp(const GraspProblem& problem, const PlannerOptions& options,
                     KnotObserver* observer = nullptr);

/// The target's area-weighted surface centroid and its radius about it (the
/// largest vertex distance): the force-closure test's torque reference.
void TargetCentroidAndRadius(const TriangleMesh& mesh_W,
                             Eigen::Vector3d* centroid_W, double* radius);

}  // namespace tendril::planner
