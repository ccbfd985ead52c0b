#pragma once

#include <fcl/geometry/collision_geometry.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tendril/planner/arc_cover.h"
#include "tendril/planner/arm_model.h"
#include "tendril/planner/mesh_bvh.h"
#include "tendril/planner/scene.h"

namespace tendril::planner {

/// Options of a FeasibilityChecker, fixed when it is built.
struct FeasibilityOptions {
  /// The error bound ε of every answer, metres (see FeasibilityChecker).
  /// Must be in (0, 0.5 mm]; the project requires ≤ 0.5 mm.
  double resolution = 1e-4;
  /// Section i's tip zone is its last max(tip_zone_radii · w_i,
  /// tip_zone_fraction · s_i) of arc length (all of it when that is ≥ s_i).
  double tip_zone_radii = 2.0;
  double tip_zone_fraction = 0.15;
  /// Contacts: the longest arc piece whose nearest target point is kept.
  double contact_piece_length = 0.005;
  /// Contacts: a contiguous touching stretch gives one contact per this much
  /// arc length (at least one per stretch).
  double contact_cluster_length = 0.05;
  /// Test boxes and cylinders with fcl::collide on their fcl::Box /
  /// fcl::Cylinder instead of the exact built-in segment tests. Slower; for
  /// cross-checks.
  bool use_fcl_for_primitives = false;
};

/// What one Check() computes.
struct FeasibilityRequest {
  /// Stop at the first infeasibility found: the result's `feasible` and
  /// `first_infeasible_section` are right, the per-section details hold only
  /// the one issue found (contacts, if asked, only for the sections before).
  bool verdict_only = false;
  /// Check sections from the base and stop after the first infeasible one,
  /// whose details are complete; later sections stay unchecked.
  bool stop_at_first_infeasible_section = false;
  /// Also list the contacts with the target of every checked section.
  bool compute_contacts = false;
};

/// The part of a section where an offending backbone point lies.
enum class SectionZone {
  kTip,   ///< Within the tip zone (Algorithm 3 cases 1 and 3).
  kBody,  ///< Between the base and the tip zone (cases 2 and 4).
};

/// Where along one section an infeasibility (collision or penetration) is.
///
/// An offending backbone point is one closer than the threshold (w_i for
/// obstacles, w_i − penetration_tolerance for the target) to the object.
struct SectionIssue {
  bool at_tip = false;   ///< Some offending point lies in the tip zone.
  bool at_body = false;  ///< Some offending point lies before the tip zone.
  /// Arc length t of one offending point (the point of the deciding arc
  /// piece nearest the object; within that piece, which is short where it
  /// matters); the body one when at_body.
  double arc_length = 0.0;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< c_i(arc_length).

  bool found() const { return at_tip || at_body; }
  /// kBody when any offending point is in the body (the body case's repair
  /// also moves this section), else kTip. Meaningful only when found().
  SectionZone zone() const {
    return at_body ? SectionZone::kBody : SectionZone::kTip;
  }
};

/// The verdict on one section.
struct SectionFeasibility {
  bool checked = false;        ///< False when the check stopped before it.
  SectionIssue obstacle;       ///< Collision with obstacles.
  std::vector<int> obstacles;  ///< The obstacles it collides with.
  SectionIssue penetration;    ///< Penetration into the target.
  /// The sections (0-based, |i − j| ≥ 2) whose solid meets this one.
  std::vector<int> self_collisions;

  bool feasible() const {
    return !obstacle.found() && !penetration.found() && self_collisions.empty();
  }
};

/// One contact between a section and the target (gap < d_contact).
struct Contact {
  int section = -1;         ///< 0-based.
  double arc_length = 0.0;  ///< t of the backbone point.
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< On the target.
  /// The target's outward normal there: the unit vector from point_W toward
  /// the backbone point (the arm is outside the target).
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d backbone_point_W = Eigen::Vector3d::Zero();
  /// |backbone_point_W − point_W| − w_i; negative when pressing in.
  double gap = 0.0;
};

/// The answer of FeasibilityChecker::Check().
struct FeasibilityResult {
  bool feasible = true;
  int first_infeasible_section = -1;         ///< 0-based; −1 when feasible.
  std::vector<SectionFeasibility> sections;  ///< One per section.
  /// Sorted by section, then arc length.
  std::vector<Contact> contacts;
};

/// Options of FeasibilityChecker::CheckMotion().
struct MotionRequest {
  /// No backbone point moves more than this between successive samples.
  double max_displacement = 1e-3;
  /// Also check the start configuration (usually already known feasible).
  bool check_start = false;
};

/// The answer of FeasibilityChecker::CheckMotion().
struct MotionResult {
  bool feasible = true;
  int num_samples = 0;    ///< Configurations checked.
  int num_intervals = 0;  ///< The motion was cut into this many steps.
  /// Largest u such that every sample in [0, u] is feasible (0 when the
  /// first checked sample fails).
  double last_feasible_u = 0.0;
  /// u of the first infeasible sample; −1 when feasible.
  double first_infeasible_u = -1.0;
};

/// The feasibility engine: collisions with obstacles, penetration into the
/// target, self-collision, and contacts, of a whole-arm configuration.
///
/// Geometry follows arm-kinematics.md: section i's solid is every point
/// within w_i of its backbone arc. Each backbone arc is covered by chord
/// capsules (ArcCover) refined only where a test is undecided, so no solid is
/// approximated by more than the chord's sagitta at any decision, and
/// decisions are taken only when the capsule bounds agree:
///
/// Error bound (ε = options.resolution, 0.1 mm by default):
///  * "free" answers are exact (up to rounding): a reported collision-free,
///    penetration-free or self-collision-free section truly is.
///  * "infeasible" answers are conservative by at most ε: a reported
///    collision / penetration / self-collision has true gap < ε (resp.
///    < −penetration_tolerance + ε; self: distance < w_i + w_j + ε).
///    Undecided pieces are split until their sagitta is ≤ ε/2 (the
///    inflation never exceeds ε/2 = 0.05 mm), then counted as infeasible.
///  * contact gaps are realised by a real pair of points, so they are never
///    below the true gap, and exceed it by at most ε.
///
/// The target and mesh obstacles are FCL BVHModel<OBBRSS> hierarchies
/// traversed directly (MeshBvh); boxes and cylinders are fcl::Box and
/// fcl::Cylinder, tested with exact segment–box / segment–cylinder distances
/// (or fcl::collide, see FeasibilityOptions); any other fcl geometry (e.g. an
/// fcl::OcTree from perception) goes through fcl::collide with capsules of
/// radius r ± sagitta, so for those "exact" means up to FCL's own tolerance.
/// No test uses an inside/outside notion of the target.
///
/// Not thread-safe (Check reuses internal buffers and counts checks): use one
/// checker per thread. Copies are cheap (they share the immutable
/// hierarchies and geometries, and get their own buffers and counter).
class FeasibilityChecker {
 public:
  /// Prepares the scene's target, obstacles, arm and contact parameters.
  ///
  /// Throws std::invalid_argument when the scene's target has no triangles,
  /// an obstacle is malformed (non-positive size, empty mesh), a section's
  /// radius does not exceed penetration_tolerance, or an option is out of
  /// range.
  explicit FeasibilityChecker(const Scene& scene,
                              const FeasibilityOptions& options = {});

  /// Adds an obstacle of any FCL geometry (e.g. fcl::OcTree) posed at X_WO;
  /// returns its obstacle index.
  ///
  /// It is tested with fcl::collide against chord capsules under the same
  /// error bound as the rest. Calls geometry->computeLocalAABB(). Throws
  /// std::invalid_argument on a null geometry.
  int AddObstacle(const std::string& name,
                  std::shared_ptr<fcl::CollisionGeometryd> geometry,
                  const Eigen::Isometry3d& X_WO);

  /// Checks configuration C as the request asks (one "collision check").
  ///
  /// Limits are not checked (see WithinLimits). Throws std::invalid_argument
  /// when C has the wrong number of sections or a negative or non-finite
  /// length or curvature.
  FeasibilityResult Check(const Configuration& C,
                          const FeasibilityRequest& request = {}) const;

  /// True when C is feasible: no obstacle collision, no target penetration
  /// beyond the tolerance, no self-collision (one "collision check").
  ///
  /// Same verdict and exceptions as Check(); the fastest query.
  bool IsFeasible(const Configuration& C) const;

  /// Checks the straight line Interpolate(A, B, u), u ∈ [0, 1], at samples
  /// so close that no backbone point (identified by section and fraction of
  /// its length) travels more than request.max_displacement = δ between two
  /// of them (steps from MotionStepLength).
  ///
  /// Guarantee: when every sample is feasible, every backbone point of every
  /// configuration on the line is within δ/2 of the same point in a feasible
  /// sample, so no obstacle is ever deeper than δ/2 inside the arm, the
  /// target never deeper than penetration_tolerance + δ/2, and sections
  /// i, j with |i − j| ≥ 2 never closer than w_i + w_j − δ. Stops at the
  /// first infeasible sample. Throws like Check, and std::invalid_argument
  /// when δ ≤ 0 or the motion would need more than 10^6 samples.
  MotionResult CheckMotion(const Configuration& A, const Configuration& B,
                           const MotionRequest& request = {}) const;

  /// An upper bound on how fast (metres per unit u) any backbone point moves
  /// anywhere along Interpolate(A, B, u), from the arc lengths alone.
  double MotionSpeedBound(const Configuration& A, const Configuration& B) const;

  /// A step Δ > 0 such that no backbone point travels (path length) more
  /// than `max_displacement` along Interpolate(A, B, ·) over [u, u + Δ].
  ///
  /// Uses the lever arms of the configuration at u (how far downstream
  /// points are from each joint) and how much they can grow within the step,
  /// so it is much less pessimistic than max_displacement /
  /// MotionSpeedBound. Returns +∞ when A and B are the same.
  double MotionStepLength(const Configuration& A, const Configuration& B,
                          double u, double max_displacement) const;

  /// Length of section `section`'s tip zone when its arc length is `length`.
  double TipZoneLength(int section, double length) const;

  /// Whole-configuration checks so far (Check, IsFeasible, CheckMotion
  /// samples): the planner's "collision checks".
  std::int64_t num_checks() const { return num_checks_; }
  void ResetCheckCount() { num_checks_ = 0; }

  int num_obstacles() const { return static_cast<int>(obstacles_.size()); }
  const std::string& obstacle_name(int index) const {
    return obstacles_.at(index).name;
  }
  const ArmModel& arm() const { return arm_; }
  const ContactParams& contact_params() const { return contact_; }
  const FeasibilityOptions& options() const { return options_; }
  /// The target's hierarchy (its model() is the FCL BVHModel).
  const MeshBvh& target() const { return *target_; }

 private:
  struct ObstacleEntry {
    enum class Kind { kBox, kCylinder, kMesh, kFcl };
    std::string name;
    Kind kind = Kind::kFcl;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d X_OW = Eigen::Isometry3d::Identity();
    Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // Box.
    double radius = 0.0;                                     // Cylinder.
    double half_length = 0.0;                                // Cylinder.
    std::shared_ptr<const MeshBvh> mesh;                     // Mesh.
    std::shared_ptr<fcl::CollisionGeometryd> geometry;       // All kinds.
    Eigen::AlignedBox3d bounds_W;
  };

  bool CheckImpl(const Configuration& C, const FeasibilityRequest& request,
                 FeasibilityResult* result) const;
  // A hit of the cover's `tops` with obstacle o within `radius`.
  PieceHit FindObstacleHit(const ObstacleEntry& o, ArcCover* cover,
                           const std::vector<int>& tops, double radius) const;
  bool SectionsCollide(int i, int j) const;
  void CollectContacts(int section, std::vector<Contact>* contacts) const;

  ArmModel arm_;
  ContactParams contact_;
  FeasibilityOptions options_;
  std::shared_ptr<const MeshBvh> target_;
  std::vector<ObstacleEntry> obstacles_;

  // Per-check work space.
  mutable std::int64_t num_checks_ = 0;
  mutable std::vector<ArcCover> covers_;
  mutable std::vector<Eigen::AlignedBox3d> section_bounds_;
  mutable std::vector<signed char> pair_state_;
  mutable MeshBvhScratch mesh_scratch_;
  mutable std::vector<int> piece_stack_;
  mutable std::vector<std::pair<int, int>> pair_stack_;
  mutable std::vector<MeshBvh::NearRecord> near_records_;
};

}  // namespace tendril::planner
