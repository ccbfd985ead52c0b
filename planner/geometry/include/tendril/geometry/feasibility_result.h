#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace tendril::planner {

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
  /// When > 0: also measure each checked section's gap to the target, up to
  /// this far (FeasibilityResult::target_gaps).
  double gap_range = 0.0;
  /// Contacts and gaps (above) only when the whole configuration is
  /// feasible: an infeasible result has none (no contacts, every gap +∞),
  /// a feasible one exactly those computed without this flag. For callers
  /// that drop an infeasible configuration's contacts: on fine meshes most
  /// of a check's cost is its contacts.
  bool details_only_when_feasible = false;
  /// When ≥ 0: check only sections 0..last_section (each with its
  /// self-collision pairs with every section, later ones included); the
  /// later sections stay unchecked and do not make the answer infeasible.
  /// For a caller that asks whether C fails at or before a section: the
  /// same verdict on those sections as a whole check, at less cost.
  int last_section = -1;
  /// False for a second look at a configuration the caller has just had
  /// checked (more of its details, e.g. its gaps after its contacts):
  /// num_checks() counts each configuration's check once.
  bool counts_as_check = true;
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
  /// With FeasibilityRequest::gap_range > 0, one per section: the smallest
  /// distance from its backbone to the target minus w_i (negative when
  /// pressing in), to within the checker's resolution; +∞ when farther than
  /// gap_range or not checked.
  std::vector<double> target_gaps;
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

}  // namespace tendril::planner
