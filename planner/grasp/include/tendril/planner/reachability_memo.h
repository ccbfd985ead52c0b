#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/arm_model.h"
#include "tendril/planner/configuration_repair.h"

namespace tendril::planner {

/// Remembers what GenerateKnot learnt about a section's candidate aims from
/// its configuration prefix, so a later visit does not check again what it
/// already knows.
///
/// Every sweep asks every section again; a section whose prefix C[0..i] has
/// not moved while the sections beyond it did used to re-check the same
/// candidates at each visit. What the checks found depends on the sections
/// beyond i only through self-collisions with them. So the memo keeps, per
/// aim: that it is unreachable for a reason in the prefix (IK, bending
/// direction, C_r failing on an obstacle, the target or a pair of sections
/// 0..i); or that it is reachable, with the boxes of C_r's sections 0..i
/// (FeasibilityChecker::SolidBounds); or that the step toward it failed in
/// its repair for reasons in sections 0..m, with those sections' boxes in
/// each configuration the repair examined. A remembered answer is used only
/// when the sections beyond lie clear of those boxes now, so it is the
/// answer a check would give, and plans do not change, only the checks they
/// take. The memo keeps one prefix per section; a different prefix, or a
/// new checker state (FeasibilityChecker::state_id), empties that section's
/// records. Keys compare bit for bit. Not thread-safe: one memo per
/// planning thread.
class ReachabilityMemo {
 public:
  /// What is known of one aim of the selected section.
  struct AimRecord {
    enum class Reach { kUnknown, kUnreachable, kReachable };
    Eigen::Vector3d aim_W = Eigen::Vector3d::Zero();
    Reach reach = Reach::kUnknown;
    /// kReachable: the section's configuration in C_r, and the boxes of
    /// C_r's sections 0..i.
    SectionConfig config;
    std::vector<Eigen::AlignedBox3d> reach_bounds_W;
    /// A step toward the aim whose repair failed, deciding on sections
    /// 0..m alone: each examined configuration's sections 0..m (the first
    /// is the step's knot C_new[0..m]) and their boxes, and the failure.
    bool step_failed = false;
    std::vector<Configuration> examined_prefixes;
    std::vector<std::vector<Eigen::AlignedBox3d>> examined_bounds_W;
    int step_outcome = 0;
    std::string step_detail;
  };

  /// Makes section `section`'s records those of C[0..section] under
  /// `checker`'s state and `variant` (the caller's options that change the
  /// answers), emptying them when any of that differs from their key. Throws
  /// std::out_of_range when `section` is not one of C's.
  void Select(const FeasibilityChecker& checker, const Configuration& C,
              int section, std::uint32_t variant);

  /// The selected section's record of `aim_W` (bit for bit), made empty
  /// (kUnknown) when there was none. Throws std::logic_error before any
  /// Select. The reference holds until the next Select or Record.
  AimRecord& Record(const Eigen::Vector3d& aim_W);

  /// True when, for every pair of a section a ≤ `last` and a section
  /// b > `last` (b − a ≥ 2, the pairs Check() tests), near_W[a] and
  /// now_W[b] do not meet: those sections cannot collide.
  static bool ClearBeyond(const std::vector<Eigen::AlignedBox3d>& near_W,
                          const std::vector<Eigen::AlignedBox3d>& now_W,
                          int last);

  /// Records in `record` a step of section `section` whose repair failed
  /// (`repair`, begun at the step's knot, repair.examined[0]) with
  /// `outcome` and `detail`, when that failure was decided on sections
  /// 0..m (m: the larger of `section` and repair.deepest_section) and some
  /// section lies beyond m; otherwise leaves `record` as it is.
  static void RememberFailedStep(const FeasibilityChecker& checker, int section,
                                 const RepairResult& repair, int outcome,
                                 const std::string& detail, AimRecord* record);

  /// True when the step `record` holds fails again from the knot C_new:
  /// C_new[0..m] is the recorded knot's, every section is within its limits,
  /// and in each configuration the repair examined (its sections 0..m with
  /// C_new's beyond) the sections beyond m are clear of sections 0..m.
  static bool FailsAgain(const FeasibilityChecker& checker,
                         const AimRecord& record, const Configuration& C_new);

  /// What a remembered answer saved: an unreachable aim's check, a
  /// reachable aim's check, a failed step's checks.
  enum class Hit { kUnreachable, kReachable, kFailedStep };
  void CountHit(Hit hit) { ++num_hits_[static_cast<int>(hit)]; }
  /// Answers of one kind given from the memo so far, without a check.
  std::int64_t num_hits(Hit hit) const {
    return num_hits_[static_cast<int>(hit)];
  }
  /// Answers of every kind given from the memo so far.
  std::int64_t num_hits() const {
    return num_hits_[0] + num_hits_[1] + num_hits_[2];
  }

 private:
  struct SectionRecords {
    std::uint64_t checker_state = 0;
    std::uint32_t variant = 0;
    std::vector<SectionConfig> prefix;  // C[0..section]; empty: no key yet.
    std::vector<AimRecord> aims;
  };
  std::vector<SectionRecords> sections_;
  int selected_ = -1;
  std::int64_t num_hits_[3] = {0, 0, 0};
};

}  // namespace tendril::planner
