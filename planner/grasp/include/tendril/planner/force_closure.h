#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace tendril::planner {

/// One point contact on the target: where, and the target's outward normal.
struct GraspContact {
  Eigen::Vector3d p_W;  ///< Contact point on the target surface.
  Eigen::Vector3d n_W;  ///< Outward unit surface normal of the target.
};

/// Options of the force-closure test; every field has a default.
struct ForceClosureRequest {
  double friction = 0.5;  ///< Coulomb μ ≥ 0.
  int cone_edges = 8;     ///< Edges of the linearised friction cone (≥ 3).
  /// Torques are taken about this point (the target's centroid)…
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
  /// …and divided by this length (the target's radius about it), so forces
  /// and torques have the same unit.
  double radius = 1.0;
  /// ε at or below this counts as no force closure (numerical floor).
  double epsilon_tolerance = 1e-9;
};

/// What the force-closure test found.
struct ForceClosureResult {
  bool force_closure = false;
  /// Radius of the largest origin-centred ball inside the convex hull of the
  /// primitive wrenches; 0 without force closure.
  double epsilon = 0.0;
  int num_wrenches = 0;
  int wrench_rank = 0;  ///< Rank of the wrench set (6 needed).
  /// With full rank: the origin's smallest signed distance to the planes of
  /// the hull's facets (> 0 inside, where it equals epsilon; ≤ 0 outside,
  /// how far the grasp is from closing); 0 otherwise.
  double margin = 0.0;
  std::string message;  ///< Why not, when not force closure.
  /// With a hull: the unit outward normals of its (up to kNearFacets)
  /// facets nearest the origin, nearest first; what MarginUpperBound needs
  /// to bound a nearby grasp's margin without a hull. Empty otherwise.
  std::vector<Eigen::Matrix<double, 6, 1>> near_facet_normals;
  /// The vertices of those facets (same order), as indices of the primitive
  /// wrenches (PrimitiveWrenches' columns): a moved grasp's wrenches of the
  /// same indices span a hyperplane whose support bounds its margin, tight
  /// while its hull keeps the facet (MarginUpperBound).
  std::vector<std::array<int, 6>> near_facet_vertices;
  static constexpr int kNearFacets = 16;
};

/// Tests whether point contacts with Coulomb friction form a force closure.
///
/// Each contact contributes `cone_edges` primitive wrenches: forces pushing
/// into the target along the edges of its linearised friction cone, with
/// torques about `centroid_W` divided by `radius`. The grasp is force closure
/// when the origin lies strictly inside their convex hull (computed with
/// Qhull in 6-D); ε is the smallest distance from the origin to a hull facet.
/// Never throws: degenerate inputs (no contacts, rank < 6, Qhull precision
/// failures) give force_closure = false with a message.
///
/// Each thread keeps the results of its last 32 tests, keyed by the exact
/// bits of the contacts and the request, and returns a stored result for
/// the same input again (the test is deterministic, so a stored result is
/// what the test would compute): the planner weighs the same contacts many
/// times, and a test costs milliseconds from 4 contacts up.
ForceClosureResult EvaluateForceClosure(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request = {});

/// What this thread's force-closure tests have cost since it started:
/// monotone counters a caller differences over a span of work (the planner
/// reports a plan's hulls and their CPU time this way).
struct ForceClosureStats {
  std::int64_t tests = 0;   ///< EvaluateForceClosure calls.
  std::int64_t cached = 0;  ///< Of those, answered from the stored results.
  std::int64_t hulls = 0;   ///< Qhull runs (a joggled retry counts again).
  double hull_cpu_s = 0.0;  ///< This thread's CPU time inside Qhull runs.
};

/// This thread's ForceClosureStats.
const ForceClosureStats& ForceClosureThreadStats();

/// The rank of the contacts' primitive wrenches (ForceClosureResult's
/// wrench_rank, without the hull): 0 for input the test rejects.
int WrenchRank(const std::vector<GraspContact>& contacts,
               const ForceClosureRequest& request);

/// EvaluateForceClosure without the stored results: the test itself (the
/// reference the cached one is tested against).
ForceClosureResult EvaluateForceClosureUncached(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request = {});

/// What MarginUpperBound proves about a grasp without its hull.
struct MarginBound {
  /// The grasp's ForceClosureResult::margin is at most this (and so is its
  /// ε when it is in force closure).
  double margin_upper = INFINITY;
  /// False when the grasp is proved not in force closure.
  bool may_close = true;
};

/// Bounds the margin of `contacts` with the facet normals of another
/// grasp's hull (ForceClosureResult::near_facet_normals, usually a nearby
/// one): for any unit direction u, a ball of radius ε about the origin
/// inside the wrench hull reaches u·w = ε, so ε ≤ max over the primitive
/// wrenches w of u·w; without closure the margin is at most
/// epsilon_tolerance. So margin ≤ max(min over u of max_w u·w, tolerance),
/// up to a slack of 1e-7 for Qhull's rounding and joggling, and a bound at
/// or below the tolerance proves there is no closure. Costs
/// O(normals × wrenches), no hull; exact as a bound, never an estimate.
/// With no normals, or contacts the test would reject, it proves nothing
/// (margin_upper = +∞, may_close = true).
MarginBound MarginUpperBound(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request,
    const std::vector<Eigen::Matrix<double, 6, 1>>& normals);

/// MarginUpperBound with `nearby`'s facet normals and, as further
/// directions, the unit normals of the hyperplanes through `contacts`'
/// wrenches of the indices of `nearby`'s near facets
/// (ForceClosureResult::near_facet_vertices). Every direction's support
/// bounds the margin, so this is as exact a bound as the other and never
/// looser; while the moved hull keeps one of those facets as its nearest,
/// the bound is its margin up to rounding (and the 1e-7 slack). A
/// hyperplane with no wrench beyond it (within 1e-10) is a facet of the
/// moved hull, so its offset bounds the margin also when it is negative
/// (the origin outside), where directions alone bound nothing below the
/// tolerance. A margin_upper below 0 is such a proof; a caller must then
/// not read a failed hull (message "Qhull failed") as margin 0. Costs one
/// 5×6 LU and one pass over the wrenches per facet, no hull.
MarginBound NearbyMarginUpperBound(const std::vector<GraspContact>& contacts,
                                   const ForceClosureRequest& request,
                                   const ForceClosureResult& nearby);

/// The primitive wrenches (columns: force; torque / radius) of the contacts.
Eigen::Matrix<double, 6, Eigen::Dynamic> PrimitiveWrenches(
    const std::vector<GraspContact>& contacts,
    const ForceClosureRequest& request);

}  // namespace tendril::planner
