#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "tendril/geometry/cross_section.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/geometry/surface_normals.h"
#include "tendril/model/arm_model.h"
#include "tendril/planner/configuration_repair.h"
#include "tendril/planner/reachability_memo.h"
#include "tendril/planner/vertex_strategy.h"

namespace tendril::planner {

/// Options of GenerateKnot (Algorithm 2); every field has a default.
struct KnotRequest {
  VertexStrategy strategy = VertexStrategy::kNearest;
  StepSizes step;  ///< Largest |Δs|, |Δκ|, |Δφ| of one move.
  int repair_tries = 8;
  /// The tip aims at the vertex pushed out of the contour, in the section's
  /// plane, by w_i + aim_gap: the backbone cannot lie on the surface, so this
  /// is the paper's "tip at v" for a solid arm. Keep 0 < aim_gap < d_contact
  /// so the tip touches the target there. The default, 2.5 mm (with
  /// d_contact = 4 mm), leaves a tip that stops up to 1.5 mm short of its
  /// aim still in contact, and room for what the offset's tangent-plane
  /// estimate misses: the surface curving across the tube's height (a body
  /// that widens above the plane, a spout's underside) and the checker's
  /// conservative margins. On teapot_u's perturbation grid 2.5–3 mm reach
  /// force closure clearly more often than 1–2 mm.
  double aim_gap = 0.0025;
  /// A vertex whose aim point is closer than this to the tip is reached.
  double reached_tolerance = 5e-4;
  /// The motion from C_current to C_new is checked at samples no backbone
  /// point moves more than this between (see CheckMotion).
  double motion_resolution = 1e-3;
  /// When V is empty but vertices ahead are unseen, probe: one step that
  /// curls the section further (and extends it at the curl limit) toward
  /// the contour, so a camera it carries turns along the object.
  bool explore_unseen = false;
  /// With explore_unseen: probe too when V has vertices but none of those
  /// tried is reachable (what was seen lies out of the section's reach).
  bool probe_when_unreachable = false;
  /// A probing step that needed no repair moves even when its tip travels
  /// less than reached_tolerance (the test that catches a repair undoing
  /// the step): one curvature step of a short tip section, e.g. 0.25/m on
  /// 0.06 m, moves its tip 0.45 mm, and without this such a section can
  /// never curl to look (false: the test applies to every step).
  bool probe_small_steps = false;
  /// The cut contour's vertices are evened out to about this spacing
  /// (ResamplePolyline) before candidates are taken, so their number does
  /// not grow with the mesh's resolution (0: every cut vertex, as the
  /// paper).
  double candidate_spacing = 0.0;
  /// At most this many candidates are tested for reachability per call, and
  /// at most max_steps_tried of them get a step (with its repair and motion
  /// check): the checks per knot stay bounded whatever the mesh.
  int max_candidates_tried = 24;
  int max_steps_tried = 24;
  /// Within one call, a candidate whose aim point lies closer than this to
  /// the aim point of one already tried without success is skipped without a
  /// check and does not count toward max_candidates_tried: a fine mesh cuts
  /// into vertices a millimetre apart, which fail alike, so the tries spread
  /// over that many different places of the contour. Where the aim points
  /// lie farther apart, the tries are the strategy's order unchanged (0: no
  /// candidate is skipped, the default). Off until it keeps every closure:
  /// at 3 mm the 24-scene suite kept all 24 but the 60-scene one lost 2
  /// (s0035, s0051), at 5 mm the 24 lost s0001_corner's (docs/planner.md).
  double try_spacing = 0.0;
  /// A vertex nearer the section's base than its shortest length is still
  /// a target: the section, at its shortest, curls so that its arc passes
  /// through the aim point and its tip goes on beyond it (false: only the
  /// tip aims, as the paper).
  bool aim_along_section = true;
};

/// `polyline` with its vertices evened out to the contour's scale: cut
/// vertices closer than `spacing` along the contour to the last one kept are
/// dropped (corners, turns over 30 degrees, and an open chain's ends are
/// kept), and stretches longer than 4 × spacing get evenly spaced vertices,
/// visible when both ends are, each taking the mesh edge of the nearer end
/// (for its surface normal). So a fine mesh offers about the candidates a
/// coarse one does, and a box's side is not one long gap. Throws
/// std::invalid_argument unless spacing > 0.
CrossSectionPolyline ResamplePolyline(const CrossSectionPolyline& polyline,
                                      double spacing);

/// Why GenerateKnot moved or paused.
enum class KnotOutcome {
  kMoved,              ///< C_new is a new feasible knot.
  kNoCrossSection,     ///< P_i misses the target: "wrapping paused".
  kNoVisibleVertex,    ///< V = ∅: "wrapping paused".
  kNoReachableVertex,  ///< No vertex of V is reachable: "wrapping paused".
  kRepairFailed,       ///< Algorithm 3 failed: "wrapping paused".
  kMotionInfeasible,   ///< The straight line to C_new is not feasible.
};

/// "moved", "no_cross_section", … for logs.
const char* KnotOutcomeName(KnotOutcome outcome);

/// One call of Algorithm 2 for one section.
struct KnotAttempt {
  KnotOutcome outcome = KnotOutcome::kNoCrossSection;
  Configuration C_new;            ///< The new knot when kMoved.
  std::vector<Contact> contacts;  ///< Contacts of C_new when kMoved.
  int num_candidates = 0;         ///< m = |V|.
  int chosen = -1;                ///< Index into V of the target vertex.
  Eigen::Vector3d aim_W = Eigen::Vector3d::Zero();  ///< Where the tip aims.
  std::vector<RepairAction> repairs;  ///< Algorithm 3's actions, if any.
  std::string detail;                 ///< Human-readable reason.
  /// kMoved by a probing step (KnotRequest::explore_unseen), not toward a
  /// vertex of V.
  bool explored = false;
  /// The aim points of the candidates tried, in the order tried (the chosen
  /// one last when kMoved); not those that KnotRequest::try_spacing
  /// skipped.
  std::vector<Eigen::Vector3d> tried_aims_W;

  bool moved() const { return outcome == KnotOutcome::kMoved; }
};

/// Algorithm 2: one small feasible step of section `section` along poly_i.
///
/// Cuts the target by the section's plane P_i (the polyline nearest its tip
/// point is the one it wraps), lists V — the visible vertices ahead of the
/// tip in the wrapping direction, at most half a closed loop's perimeter
/// ahead (the rest lies behind the tip) and at most s_max_i along the
/// contour, and not already reached — and tries them in the strategy's
/// order. An unseen vertex between two seen ones does not hide the seen one
/// beyond: the camera looks ahead of the tip, so the contour right beside it
/// is often the last part it sees.
///
/// Where the paper is silent, these decisions hold:
///  * "Reached" is judged on aim points, not on the contour: the vertex just
///    behind the contour point nearest the tip is still unreached when its
///    aim point lies ahead of the tip along the contour (the tip floated out
///    past it while other sections moved; aiming there brings the section
///    back onto the object, where it makes contact).
///  * Reachable means: the single-section IK puts the tip on v's aim point
///    within limits and without turning P_i (the section curls and extends
///    in its plane; a vertex reachable only by bending the other way, φ + π,
///    is not), and sections 1 … i are feasible at that C_r. The sections
///    beyond i ride along rigidly and are put right by Algorithm 3 after
///    each step, so they do not veto the target (judging C_r's distal part,
///    rigid or repaired, rejects every long extension that the distal
///    sections would in fact follow step by step).
///  * C_new is one step along the straight line from C_current toward C_r,
///    repaired by Algorithm 3 when infeasible, and accepted when the
///    repaired knot differs from C_current (a repair that undoes the step is
///    no move) and the straight-line motion to it is feasible. When any of
///    that fails, the next candidate in the strategy's order is tried: the
///    vertex chosen is the first (nearest, farthest, random) one toward
///    which a feasible knot exists, and "wrapping paused" means no vertex of
///    V admits one. (Pausing at the first failure lets the nearest strategy
///    stall on a near vertex that only a strong curl reaches, e.g. sec_1
///    aiming beside its tip and swinging the arm into the object.)
///
///  * Probing (only with request.explore_unseen): V empty while the contour
///    ahead still has unseen vertices means the section has not looked, not
///    that it is done. The section then curls one step further toward the
///    contour (extending instead once at its curl limit), repaired and
///    checked as any other step; the paper's "probe an object with its tip"
///    when the object is "not fully visible initially". The step must turn
///    the tip toward the side the contour lies on; when it cannot be made,
///    wrapping pauses as usual. Probing never uses the positions of unseen
///    vertices, only that some exist.
///
/// Every whole-configuration check counts in checker.num_checks(). With a
/// `memo` (one per plan, kept across calls), candidates it knows the section
/// cannot reach from C_current's prefix are passed over without a check;
/// the answer is the same as without it. Throws std::invalid_argument when
/// request.try_spacing is negative or not finite.
KnotAttempt GenerateKnot(const FeasibilityChecker& checker,
                         const CrossSectionMesh& target,
                         const SurfaceNormals& normals,
                         const Configuration& C_current, int section,
                         const KnotRequest& request, std::mt19937_64* rng,
                         ReachabilityMemo* memo = nullptr);

/// The aim point for the tip at polyline vertex `index`: the vertex pushed out
/// along the in-plane outward direction u (the mean of its adjacent segments'
/// normals, segment direction × plane normal) so far that its distance to the
/// surface's local tangent plane is `offset`: offset / (u·n), with n the
/// target's surface normal there (from `normals`; u·n is floored at 0.25).
/// The section's tube reaches ±w out of its plane, where a surface that is
/// not perpendicular to the plane stands farther out than the cut shows; an
/// offset measured in the plane alone would press the tube into it.
Eigen::Vector3d AimPoint(const CrossSectionPolyline& polyline, int index,
                         const Eigen::Vector3d& normal_W, double offset,
                         const SurfaceNormals* normals = nullptr);

}  // namespace tendril::planner
