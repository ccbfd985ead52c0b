#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/scene.h"
#include "tendril/planner/force_closure.h"
#include "tendril/planner/knot_generator.h"
#include "tendril/planner/prepared_scene.h"
#include "tendril/planner/vertex_strategy.h"

namespace tendril::planner {

/// A grasp problem: the arm, C0, obstacles, contact parameters and the target
/// mesh with its per-vertex visibility flags (scene.target.mesh_W.visible).
struct GraspProblem {
  GraspProblem() = default;
  /// The scene, with or without structures already built from it.
  GraspProblem(Scene scene_in, PreparedScene prepared_in = {})  // NOLINT
      : scene(std::move(scene_in)), prepared(std::move(prepared_in)) {}

  Scene scene;
  /// Structures already built from `scene` (PrepareScene): the plan uses
  /// them instead of building its own; null members it builds. Empty by
  /// default.
  PreparedScene prepared;
};

/// Planner options; FromScene() takes the scene's planner block.
struct PlannerOptions {
  VertexStrategy strategy = VertexStrategy::kNearest;
  std::uint64_t seed = 1;
  StepSizes step;
  int repair_tries = 8;
  double aim_gap = 0.0025;  ///< See KnotRequest::aim_gap.
  double motion_resolution = 1e-3;
  /// The cut contour's vertices are evened out (ResamplePolyline) to this
  /// many step lengths (step.length) before candidates are taken, so that a
  /// fine mesh offers about the candidates a coarse one does; 0 keeps every
  /// cut vertex, as the paper. See KnotRequest::candidate_spacing. One step
  /// (5 mm) since issue 8's resampling round (docs/planner.md).
  double candidate_spacing_steps = 1.0;
  int cone_edges = 8;  ///< Friction cone edges of the force-closure test.
  /// Sweep the sections from the tip to the base, the order the paper's
  /// introduction describes ("the tip of the manipulator is made to move a
  /// small step along the contour ... by extending and curling every arm
  /// section, starting from the tip section"; "led by the tip"), instead of
  /// base to tip as its Algorithm 1 lists them. Its Algorithm 1 is silent on
  /// why; tip first lets the tip take its step along the contour before the
  /// proximal sections, whose steps carry it rigidly, feed length behind it
  /// (and their repairs, case 4's "flatten and extend sec_{i−1}", are what
  /// extends the arm along a tight slot). Both orders reach force closure on
  /// teapot_u's perturbation grid; tip first did so for every cell with the
  /// deterministic strategies.
  bool tip_first = true;
  /// The tip section, which carries the camera, probes when it sees no
  /// vertex ahead but the contour ahead has unseen ones (see
  /// KnotRequest::explore_unseen). With every vertex visible it never
  /// triggers.
  bool probe_with_tip = true;
  /// When a whole sweep moves no section, a section behind the tip probes the
  /// same way, the one whose tip is nearest the target's centroid first: a
  /// long arm's tip often reaches past the target, which then lies unseen
  /// beside the sections behind it.
  bool probe_with_any_section = true;
  /// Those sections probe also when what they have seen ahead is out of
  /// their reach (KnotRequest::probe_when_unreachable), not only when they
  /// have seen nothing ahead.
  bool probe_when_unreachable = true;
  /// See KnotRequest::probe_small_steps (set for a fused target, whose
  /// unseen space is solid, so a tip that cannot curl to look is stuck).
  bool probe_small_steps = false;
  /// Before wrapping, turn the straight stick's bending planes to the
  /// target's side, and on to face its centroid (FacingPhi) when they miss
  /// it by more than min_facing_turn radians and the facing plane cuts a
  /// contour at least (1 + min_facing_gain) times longer; in knots of at
  /// most max_twist_per_knot radians of φ (the stick itself does not move).
  bool bend_toward_target = true;
  double min_facing_turn = 0.05;
  double min_facing_gain = 0.1;
  double max_twist_per_knot = 0.45;
  /// After wrapping, while the contacts fall short of force closure: up to
  /// squeeze_rounds rounds in which each section, tip first, curls (then
  /// extends) by up to squeeze_steps quarter steps until it gains a contact
  /// (0 rounds: the paper's Algorithm 1 alone).
  /// Squeeze, Tighten, Conform and Regrasp need an arm that touches a
  /// target it has seen; with close_when_near, one whose sections come
  /// within tighten_range of it is enough.
  bool close_when_near = true;
  int squeeze_rounds = 3;
  int squeeze_steps = 12;
  /// Then, while short of force closure with contacts that all push the
  /// target one way: up to close_gap_rounds rounds in which the section
  /// nearest the open side moves by up to close_gap_steps small steps
  /// (its own or the previous section's length or curvature) toward the
  /// target's extreme point there, until within d_contact of it
  /// (0 rounds: off).
  int close_gap_rounds = 3;
  int close_gap_steps = 24;
  /// Then, while short of force closure: up to tighten_steps knots of a
  /// pattern search that moves the arm to shrink the sum of its sections'
  /// gaps to the target (each gap counted up to tighten_range metres), one
  /// feasible move of one or two sections' curvature, length or φ per knot,
  /// of tighten_scale_max times the quarter steps at most (0 steps: off).
  /// When Squeeze, Tighten and CloseGap leave the grasp open: up to
  /// conform_steps knots that step the whole arm toward FitArmToContour's
  /// fit of its contour in section 1's plane (seen parts only), refitted at
  /// every knot, then Tighten and CloseGap again (0 steps: off;
  /// docs/planner.md).
  int conform_steps = 200;
  /// Conform stops when this many knots in a row close no millimetre of the
  /// sum of the sections' gaps to the target (each up to tighten_range).
  int conform_patience = 40;
  int tighten_steps = 60;
  /// Tighten skips a move's force-closure hull when a bound without it
  /// (MarginUpperBound from the current grasp's hull) proves the move
  /// cannot be the one taken, and the exploring phase a node's when the
  /// bound from its best node's hull proves the node cannot beat it: the
  /// same knots as weighing every move and node (false), which the tests
  /// compare it with.
  bool tighten_bound_hulls = true;
  double tighten_range = 0.03;
  double tighten_scale_max = 4.0;
  /// A grasp already closed is tightened on (by moves that keep it closed)
  /// while its ε is below this: a grasp at the edge of closure is one a
  /// small error in the model undoes.
  double tighten_epsilon = 0.01;
  /// When an attempt ends short of force closure, the arm goes back along
  /// its own path to the straight stick facing the target (every step
  /// checked again) and tries again with section 1's bending plane turned by
  /// the next of these offsets (radians) from the first attempt's; it stops
  /// at the first closed grasp (empty: one attempt, as the paper).
  std::vector<double> regrasp_phi_offsets = {0.5, -0.5};
  /// Before those offsets, one regrasp in the plane, of regrasp_planes
  /// around section 1's axis (at least regrasp_plane_separation radians
  /// from the planes tried), whose fit of the seen contour from the stick
  /// promises most: its contacts in force closure, then feasible, then the
  /// contour it follows; none when no fit is feasible or closed.
  bool regrasp_ranked_plane = true;
  int regrasp_planes = 36;
  double regrasp_plane_separation = 0.3;
  /// When the regrasps above, swept with the plan's strategy, all leave the
  /// grasp open: a second round, the first attempt's plane and the regrasp
  /// planes again, whose sweeps use this strategy (nullopt or the plan's
  /// own strategy: no second round). Farthest, the default, closes 15 of
  /// nearest's 29 open plans on the suite's 200, at up to twice a failing
  /// plan's time (docs/planner.md, "A second round of regrasps, swept
  /// farthest").
  std::optional<VertexStrategy> regrasp_strategy = VertexStrategy::kFarthest;
  /// When every attempt leaves the grasp open and the last one did not come
  /// nearest to closure: the arm retraces the last attempt to the stick,
  /// turns to the plane of the attempt whose end came nearest (the lowest
  /// Tighten cost: contacts and hull margin, then gaps) and goes along that
  /// attempt's knots again, each checked again with its motion. So an open
  /// plan ends in its best partial grasp, not wherever its last attempt
  /// left the arm (often curled in free space). Closed plans are unchanged.
  bool return_to_best_attempt = true;
  /// With return_to_best_attempt, an open plan at the end of the attempt
  /// that came nearest grows one more exploring tree from there
  /// (explore_samples fresh samples), then Tighten and CloseGap: on the
  /// suite's 14 open nearest plans of 200 it closed 2 (docs/planner.md).
  bool final_explore = true;
  /// When a newer target mesh (a fused one, growing) reaches into knots the
  /// arm has already been at, so that a retrace or a return to the best
  /// attempt cannot check its way along them: the arm goes on along its own
  /// way knot by knot, allowed to penetrate the target (it was not there,
  /// up to the tolerance, when the arm was), every motion sample still
  /// clear of obstacles and of itself, until a knot is feasible against the
  /// newest mesh (false: the plan ends there, as before). Only after a new
  /// target mesh (TargetUpdate::has_mesh): a fixed one never triggers it.
  /// docs/planner.md.
  bool retrace_through_target_updates = true;
  /// When Squeeze, Tighten and CloseGap leave an attempt open, and after
  /// each regrasp's turn: the arm moves along a path planned in
  /// configuration space (PlanConfigurationPath, up to approach_samples
  /// samples) to FitArmToContour's fit of the seen contour in section 1's
  /// plane, at the smallest of approach_gap_factors × d_contact off the
  /// contour whose fit is feasible; then Tighten and CloseGap again (false:
  /// off; docs/planner.md).
  bool approach_fit = true;
  int approach_samples = 600;
  std::vector<double> approach_gap_factors = {0.75, 1.5, 2.5, 4.0};
  /// When an attempt ends open with the arm near a seen target: a tree of
  /// feasible configurations grown from the arm (each edge a feasible
  /// motion), this many samples around the fits of the seen contour and
  /// around its best node, each node weighed as Tighten weighs a grasp; the
  /// arm goes to the best node along the tree, then Tighten and CloseGap
  /// (0: off; docs/planner.md).
  int explore_samples = 40000;
  /// Check the tree's edges as motions only on the way to a node that would
  /// become the best (a lazy tree: an edge that fails removes its node and
  /// the nodes grown from it); false checks every edge as it is added.
  /// The path the arm takes is checked either way.
  bool explore_lazy_edges = true;
  /// Spread (standard deviation) of those samples around their centre, in
  /// steps of each variable (φ: half a step).
  double explore_spread_steps = 6.0;
  /// The share of samples around the fits follows how often they give a
  /// feasible configuration against the samples around the best node: the
  /// ratio of the two yields, kept within [explore_min_fit_share, 0.5]
  /// (false: always 0.5). A fit deep in the clutter yields almost nothing.
  bool explore_adaptive_fit_share = true;
  double explore_min_fit_share = 0.05;
  /// The share of the samples around the best node that move only two
  /// neighbouring sections (one drawn at random and the next), the others
  /// kept: an arm pressed between target and clutter has few directions
  /// in which all its sections can move at once (0: every sample moves
  /// every section).
  double explore_sparse_share = 0.5;
  /// Besides the fits of the whole arm in section 1's plane, the exploring
  /// phase's attractors include fits of the sections from k on (k ≥ 2),
  /// the sections before k kept where the arm is, in section k's plane as
  /// it is and turned about section k's base tangent to face the target's
  /// centroid: a wrap the distal sections make in a plane of their own.
  bool explore_suffix_fits = true;
  /// When an exploring tree ends without a closed node, it grows on by
  /// explore_samples more samples around the bend-in fits: section k−1
  /// (k ≥ 2) bent over a grid of curvatures, bending planes and lengths,
  /// and the sections from k on fitted in section k's plane turned to
  /// face the target's centroid, so that the distal sections wrap across
  /// the stick (an arm hanging along a tall target). A tree that closes in
  /// its first growth is unchanged (docs/planner.md).
  bool explore_bend_in_fits = true;
  /// Touch as perception: the target's vertices within this distance
  /// (metres) of a knot's contacts are felt. When a sweep ends with the arm
  /// touching the target but nothing seen near it, the felt vertices count
  /// as seen from then on (each later knot's too), and the camera's flags
  /// never take them back; a plan that sees what it touches is planned from
  /// the camera alone (0: only what the observer reports is seen, as the
  /// paper). Off when feasibility.contacts_on_visible_only (a fused mesh's
  /// unseen frontier is no surface to feel). docs/planner.md.
  double touch_radius = 0.02;
  /// A new target mesh from the observer (TargetUpdate::has_mesh) updates
  /// the checker's target hierarchy by grid cells of this size (metres):
  /// cells whose triangles did not change keep their subtrees
  /// (FeasibilityChecker::ReplaceTarget); 0 rebuilds the whole checker.
  double target_update_cell_size = 0.02;
  /// Safety cap on generated knots (the paper's per-section step budget
  /// ends planning long before on any sane scene).
  int max_knots = 20000;
  FeasibilityOptions feasibility;

  /// The options a scene's planner block asks for.
  static PlannerOptions FromScene(const Scene& scene);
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

/// One knot configuration of the path (C0 is knot 0).
struct PlannedKnot {
  int index = 0;
  Configuration C;
  int moved_section = -1;               ///< 0-based; −1 for C0.
  std::vector<Eigen::Vector3d> tips_W;  ///< p_1 … p_n.
  std::vector<Contact> contacts;        ///< Contacts of C with the target.
  std::int64_t collision_checks = 0;    ///< Checks spent since the last knot.
  double planning_time_s = 0.0;         ///< Planner time since the last knot.
  /// A probing step of the tip section (no vertex seen ahead), not a step
  /// toward a vertex.
  bool probing = false;
  /// Sections whose latest attempt did not move (wrapping paused) or that
  /// have spent their step budget, when this knot was emitted.
  int sections_paused = 0;
  /// The plan's metrics up to and including this knot (epsilon stays 0:
  /// force closure is tested at the end), so whoever streams the knots need
  /// not recompute them.
  PlanMetrics so_far;
};

/// A change of the target that an observer hands back between knots.
struct TargetUpdate {
  bool has_mesh = false;
  TriangleMesh mesh_W;  ///< New geometry (its own visible flags are used).
  bool has_visibility = false;
  std::vector<std::uint8_t> visible;  ///< New flags for the current mesh.
  /// Perceived obstacles (e.g. perception's fcl::OcTree of the clutter),
  /// posed at X_WObstacles, checked beside the scene's own obstacles. Each
  /// non-null one replaces the last and is kept across mesh updates; null
  /// leaves the last as it is.
  std::shared_ptr<fcl::CollisionGeometryd> obstacles;
  Eigen::Isometry3d X_WObstacles = Eigen::Isometry3d::Identity();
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

/// Where a plan's time went: this thread's CPU seconds in each phase of
/// PlanGrasp (docs/planner.md names them), and its force-closure tests. CPU
/// time, so a loaded machine does not inflate it; the phases add up to the
/// planner's CPU time but for the bookkeeping between them.
struct PlanCost {
  double prepare_s = 0.0;  ///< Checker, cutter, normals, C0.
  double turn_s = 0.0;     ///< Turning the stick to the target's side.
  double sweep_s = 0.0;    ///< Algorithms 2 and 3.
  double squeeze_s = 0.0;
  double tighten_s = 0.0;
  double close_gap_s = 0.0;
  double approach_fit_s = 0.0;
  double conform_s = 0.0;
  double explore_s = 0.0;  ///< ExploreForClosure.
  double regrasp_s = 0.0;  ///< Choosing a new plane, retracing, turning.
  double final_s = 0.0;    ///< The final force-closure test, metrics.
  /// The observer's CPU time (KnotObserver::OnKnot: a camera simulation,
  /// fusion), left out of every phase above.
  double observer_s = 0.0;
  std::int64_t force_closure_tests = 0;   ///< EvaluateForceClosure calls.
  std::int64_t force_closure_cached = 0;  ///< Of those, stored answers.
  std::int64_t hulls = 0;                 ///< Qhull runs.
  double hull_cpu_s = 0.0;  ///< CPU time in them (within the phases).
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
  /// New target meshes from the observer (TargetUpdate::has_mesh) and the
  /// time spent rebuilding the checker, cutter and normals on them: wall
  /// clock (included in total planning time) and this thread's CPU time.
  int target_rebuilds = 0;
  double target_rebuild_time_s = 0.0;
  double target_rebuild_cpu_s = 0.0;
  /// Over those rebuilds: grid cells of the target hierarchy kept from the
  /// mesh before, and all cells (PlannerOptions::target_update_cell_size).
  std::int64_t target_cells_kept = 0;
  std::int64_t target_cells = 0;
  /// Target vertices felt (PlannerOptions::touch_radius), and whether the
  /// plan relied on them as seen (a sweep ended touching a target it had
  /// seen nothing of).
  int felt_vertices = 0;
  bool relied_on_touch = false;
  /// Attempts made (the first, then one per regrasp that got to sweep),
  /// and the vertex strategy the last one swept with (regrasp_strategy).
  int attempts = 0;
  VertexStrategy last_sweep_strategy = VertexStrategy::kNearest;
  /// The attempt (1-based) the open plan returned to and ended in
  /// (PlannerOptions::return_to_best_attempt); 0 when it did not return.
  int returned_to_attempt = 0;
  /// The exploring phase's samples, around the fits and around the best
  /// node, and how many of each gave a feasible configuration (the tree's
  /// candidate nodes), over every attempt.
  std::int64_t explore_fit_samples = 0;
  std::int64_t explore_fit_feasible = 0;
  std::int64_t explore_best_samples = 0;
  std::int64_t explore_best_feasible = 0;
  /// Knots a retrace or return took through a newer target mesh that
  /// reached into them (PlannerOptions::retrace_through_target_updates).
  int back_out_knots = 0;
  /// Algorithm 2 calls that ended each way, indexed by KnotOutcome.
  std::vector<int> outcome_counts;
  PlanCost cost;  ///< Where the time went.
};

/// "force_closure", "no_force_closure" or "failed".
const char* PlanStatusName(PlanResult::Status status);

/// Algorithm 1 (GenGrasp): plans a progressive contour-following grasp.
///
/// From C0, sweeps the sections (n … 1 by default, see
/// PlannerOptions::tip_first), each making one small feasible move
/// (Algorithm 2, repaired by Algorithm 3) per sweep, until a whole sweep has
/// every section paused ("wrapping paused" or its step budget spent); then
/// tests force closure on the contacts of the final knot. Section i may move
/// at most StepBudget() = ceil((s_max_i − s_min_i)/step.length +
/// κ_max_i/step.curvature) times: the steps one move takes in length and in
/// curvature to sweep both ranges (the paper's "max", per section since the
/// ranges differ). Deterministic for a given problem, options and seed.
///
/// Where the paper is silent the planner decides as follows (details at
/// PlannerOptions::tip_first, GenerateKnot, KnotRequest::aim_gap and
/// RepairConfiguration): sweeps go tip first; a section curls and extends in
/// its own plane only (φ changes only by Algorithm 3's twist); a target is
/// reachable when sections 1 … i are feasible with the tip on it, the distal
/// sections riding along to be repaired after each step; the vertex taken is
/// the first in the strategy's order toward which a feasible, moving knot
/// exists (a section pauses only when no vertex of V admits one); "reached"
/// compares the tip with aim points, so a tip that floated off the contour
/// aims back onto it; Algorithm 3's steps stop at the limits instead of
/// stepping past them. Together these let a tight slot's arm first extend
/// along the slot (sec_1 straight up to the body's tangent point, mostly by
/// case 4's "flatten and extend sec_{i−1}") and then wrap the distal
/// sections round, so teapot_u reaches force closure with every strategy
/// for base shifts of x ± 2 mm and z 0.030 … 0.035 m
/// (knot_generator_test.cc checks the deterministic ones).
/// Never throws on bad problems: an infeasible C0, a C0 outside the limits or
/// a malformed scene give status kFailed with a message.
PlanResult PlanGrasp(const GraspProblem& problem, const PlannerOptions& options,
                     KnotObserver* observer = nullptr);

/// The φ for section 1 that turns a straight stick C so that every section's
/// bending plane passes through the target's centroid and the sections bend
/// toward it: the plane that cuts the target across its middle, where a wrap
/// has the most contour to follow. nullopt when C is not straight, the
/// target lies beyond the arm's reach, the centroid lies on the stick's axis,
/// the planes already face it within `min_turn` radians, or no φ within section
/// 1's limits faces it better.
std::optional<double> FacingPhi(const ArmModel& arm, const Configuration& C,
                                const TriangleMesh& target_W,
                                double min_turn = 0.0);

/// Section moves allowed to a section with these limits (Algorithm 1's
/// "max"): ceil((length_max − length_min)/step.length +
/// curvature_max/step.curvature), the moves that sweep both ranges.
int StepBudget(const SectionLimits& limits, const StepSizes& step);

/// The target's area-weighted surface centroid and its radius about it (the
/// largest vertex distance): the force-closure test's torque reference.
void TargetCentroidAndRadius(const TriangleMesh& mesh_W,
                             Eigen::Vector3d* centroid_W, double* radius);

}  // namespace tendril::planner
