#pragma once

#include <fcl/geometry/collision_geometry.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "tendril/geometry/feasibility_result.h"
#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"

namespace tendril::planner {

class ArcCover;
class MeshBvh;
struct PieceHit;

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
  /// Contacts only on an observed surface: a contact is reported only where
  /// the target triangle nearest to the backbone has all three vertices
  /// visible (scene.target.mesh_W.visible). For a perceived target, whose
  /// mesh closes over what was not seen yet, a contact on the unseen
  /// frontier is no contact. Feasibility (penetration included) still uses
  /// every triangle. Off: contacts on any triangle.
  bool contacts_on_visible_only = false;
};

/// The buffers one FeasibilityChecker query writes (chord covers, traversal
/// stacks). A workspace holds no result: any workspace serves any checker,
/// and a copy is a fresh, empty workspace. Use one per thread.
class FeasibilityWorkspace {
 public:
  /// An empty workspace; it grows to fit the first query that uses it.
  FeasibilityWorkspace();
  ~FeasibilityWorkspace();
  /// A fresh, empty workspace (buffers are never shared).
  FeasibilityWorkspace(const FeasibilityWorkspace&);
  FeasibilityWorkspace& operator=(const FeasibilityWorkspace&);
  FeasibilityWorkspace(FeasibilityWorkspace&&) noexcept;
  FeasibilityWorkspace& operator=(FeasibilityWorkspace&&) noexcept;

 private:
  friend class FeasibilityChecker;
  struct Buffers;
  std::unique_ptr<Buffers> buffers_;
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
/// The target and mesh obstacles are OBB hierarchies (MeshBvh, built in
/// O(T log T)) traversed directly; boxes and cylinders are fcl::Box and
/// fcl::Cylinder, tested with exact segment–box / segment–cylinder distances
/// (or fcl::collide, see FeasibilityOptions); any other fcl geometry (e.g. an
/// fcl::OcTree from perception) goes through fcl::collide with capsules of
/// radius r ± sagitta, so for those "exact" means up to FCL's own tolerance.
/// No test uses an inside/outside notion of the target.
///
/// Every query is const and writes only to the FeasibilityWorkspace it is
/// given, so one checker serves many threads when each passes its own
/// workspace (the check counter is atomic). The overloads without a
/// workspace use one inside the checker and are not thread-safe. Copies are
/// cheap (they share the immutable hierarchies and geometries, and get their
/// own internal workspace and counter, which starts at the original's count).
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

  /// Replaces the geometry and pose of obstacle `index`, one added by
  /// AddObstacle (e.g. a grown fcl::OcTree); copies made before keep the
  /// old one. Throws std::out_of_range on a bad index, std::invalid_argument
  /// on a null geometry or an obstacle that came from the scene.
  void ReplaceObstacle(int index,
                       std::shared_ptr<fcl::CollisionGeometryd> geometry,
                       const Eigen::Isometry3d& X_WO);

  /// Replaces the target by `mesh_W`, a changed version of it (e.g. the
  /// next fused mesh), keeping the obstacles (those added too) and the
  /// check count: the target's hierarchy is rebuilt only where the mesh
  /// changed (MeshBvh's incremental build: grid cells of `cell_size` metres
  /// whose triangles are unchanged keep their subtrees). Answers as a
  /// checker built on a scene with that target, but for which of two
  /// exactly-as-near triangles a contact comes from. Copies made before keep
  /// the old target. Throws std::invalid_argument when the mesh has no
  /// triangles, a triangle indexes a missing vertex, or cell_size is not
  /// positive.
  void ReplaceTarget(const TriangleMesh& mesh_W, double cell_size = 0.02);
  /// Grid cells of the target's hierarchy that the last ReplaceTarget kept,
  /// and all of them (0 and 0 before any).
  int num_target_cells_kept() const;
  int num_target_cells() const;

  /// Checks configuration C as the request asks (one "collision check").
  ///
  /// Limits are not checked (see WithinLimits). Throws std::invalid_argument
  /// when C has the wrong number of sections or a negative or non-finite
  /// length or curvature.
  FeasibilityResult Check(const Configuration& C,
                          const FeasibilityRequest& request = {}) const;
  /// Check() writing only to `workspace` (thread-safe with one per thread).
  FeasibilityResult Check(const Configuration& C,
                          const FeasibilityRequest& request,
                          FeasibilityWorkspace* workspace) const;

  /// True when C is feasible: no obstacle collision, no target penetration
  /// beyond the tolerance, no self-collision (one "collision check").
  ///
  /// Same verdict and exceptions as Check(); the fastest query.
  bool IsFeasible(const Configuration& C) const;
  /// IsFeasible() writing only to `workspace`.
  bool IsFeasible(const Configuration& C,
                  FeasibilityWorkspace* workspace) const;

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
  /// CheckMotion() writing only to `workspace`.
  MotionResult CheckMotion(const Configuration& A, const Configuration& B,
                           const MotionRequest& request,
                           FeasibilityWorkspace* workspace) const;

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
  std::int64_t num_checks() const { return num_checks_.value.load(); }
  void ResetCheckCount() { num_checks_.value = 0; }

  /// Boxes in W, one per section of C, each holding that section's solid
  /// grown by the self-collision test's resolution: when section a's and
  /// section b's boxes do not meet, Check() finds no self-collision between
  /// them (whatever the other sections). Section k's box depends on C[0..k]
  /// only. Throws like Check() on a configuration of the wrong size or with
  /// a negative or non-finite variable.
  std::vector<Eigen::AlignedBox3d> SolidBounds(const Configuration& C) const;

  /// Names the geometry's state (target and obstacles): unique in the
  /// process, new at every change of either; a copy shares its original's.
  /// Equal ids give equal answers for equal configurations.
  std::uint64_t state_id() const { return state_id_; }

  int num_obstacles() const { return static_cast<int>(obstacles_.size()); }
  /// Triangles of the target hierarchy (the scene target's, as given).
  int num_target_triangles() const;
  const std::string& obstacle_name(int index) const {
    return obstacles_.at(index).name;
  }
  const ArmModel& arm() const { return arm_; }
  const FeasibilityOptions& options() const { return options_; }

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
    std::shared_ptr<fcl::CollisionGeometryd> geometry;       // All but kMesh.
    Eigen::AlignedBox3d bounds_W;
  };

  // A copyable counter that concurrent queries may bump.
  struct CheckCounter {
    std::atomic<std::int64_t> value{0};
    CheckCounter() = default;
    CheckCounter(const CheckCounter& other) : value(other.value.load()) {}
    CheckCounter& operator=(const CheckCounter& other) {
      value = other.value.load();
      return *this;
    }
  };
  using Buffers = FeasibilityWorkspace::Buffers;

  // Throws std::invalid_argument, naming `who`, unless C has the arm's
  // sections, each with a finite length ≥ 0, curvature ≥ 0 and phi.
  void ValidateConfiguration(const Configuration& C, const char* who) const;
  bool CheckImpl(const Configuration& C, const FeasibilityRequest& request,
                 FeasibilityResult* result, Buffers* ws) const;
  // A hit of the cover's `tops` with obstacle o within `radius`.
  PieceHit FindObstacleHit(const ObstacleEntry& o, ArcCover* cover,
                           const std::vector<int>& tops, double radius,
                           Buffers* ws) const;
  bool SectionsCollide(int i, int j, Buffers* ws) const;
  // The section's gap to the target up to `range` (+∞ beyond), from the
  // cover Check() built.
  double TargetGap(int section, double range, Buffers* ws) const;
  void CollectContacts(int section, std::vector<Contact>* contacts,
                       Buffers* ws) const;
  // Section k's contacts and gap, as `request` asks, into `result`.
  void SectionDetails(int k, const FeasibilityRequest& request,
                      FeasibilityResult* result, Buffers* ws) const;

  // contact_triangles_ for `target` (the option contacts_on_visible_only).
  void SetContactTriangles(const TriangleMesh& target);
  // Points the workspace's memo_of_section at C's prefixes' memos (found, or
  // made empty for them).
  void FindMemos(const Configuration& C, Buffers* ws) const;
  // A new state_id_ (after a change of the geometry).
  void NewState();

  ArmModel arm_;
  ContactParams contact_;
  FeasibilityOptions options_;
  std::shared_ptr<const MeshBvh> target_;
  // Per target triangle, 1 when contacts may lie on it; empty: all may.
  std::shared_ptr<const std::vector<std::uint8_t>> contact_triangles_;
  std::vector<ObstacleEntry> obstacles_;
  int num_scene_obstacles_ = 0;  // The first ones, from the scene.
  // Names the geometry's state for the workspaces' memos (tests' outcomes
  // per configuration prefix): unique in the process, new at every change
  // of the target or obstacles; a copy shares its original's (same state).
  std::uint64_t state_id_ = 0;

  mutable CheckCounter num_checks_;
  // Used by the overloads without a workspace.
  mutable FeasibilityWorkspace own_workspace_;
};

}  // namespace tendril::planner
