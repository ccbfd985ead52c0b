#pragma once

#include <string>
#include <vector>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/arm_model.h"
#include "tendril/model/step_sizes.h"

namespace tendril::planner {

/// Options of RepairConfiguration (Algorithm 3); every field has a default.
struct RepairRequest {
  int max_tries = 8;  ///< #tries per infeasible section.
  /// Curl / flatten by step.curvature, extend by step.length (case 4), and
  /// |φ| grows by step.phi (self-collision).
  StepSizes step;
  /// Only sections below this index must become feasible (the rest are
  /// ignored); −1 means all.
  int num_sections = -1;
};

/// One action of the repair, for logs and tests.
struct RepairAction {
  enum class Kind {
    kCurlTip,     ///< Case 1: obstacle at the tip → curl sec_i.
    kCurlBody,    ///< Case 2: obstacle in the body → curl sec_{i−1}, sec_i.
    kFlattenTip,  ///< Case 3: penetration at the tip → flatten sec_i.
    kFlattenBody,  ///< Case 4: penetration in the body → flatten and
                   ///< extend sec_{i−1} (sec_i itself when i = 1).
    kTwist,        ///< Self-collision → |φ_i| += δφ.
  };
  Kind kind;
  int section;  ///< 0-based: the section repaired (i, or j for a twist).
};

/// What RepairConfiguration did.
struct RepairResult {
  bool repaired = false;
  Configuration C;          ///< The feasible configuration when repaired.
  FeasibilityResult check;  ///< The last check made (of C when repaired).
  std::vector<RepairAction> actions;
  int num_checks = 0;   ///< Whole-configuration checks made.
  std::string message;  ///< Why it failed.
  /// Every configuration whose check the repair read, in order: C itself
  /// (`initial`) first, then each changed one it checked.
  std::vector<Configuration> examined;
  /// The highest section the repair looked at or changed (each infeasible
  /// section it repaired, the sections those met, the sections changed).
  /// Sections beyond it change nothing in a failed repair as long as none
  /// of them meets one of sections 0..deepest_section in any of `examined`:
  /// the same C[0..deepest_section] then fails the same way. −1 when C was
  /// feasible.
  int deepest_section = -1;
};

/// Algorithm 3: repairs an infeasible configuration section by section.
///
/// Starts from the infeasible section of smallest index i and applies the
/// paper's case to it, re-checking after each change, until sec_i is
/// feasible; then re-examines the set of infeasible sections (which may have
/// changed) and goes on from the smallest index again. An obstacle collision
/// is repaired before a penetration of the same section (obstacles are hard,
/// the target is what the arm may touch); a self-collision adds a twist in
/// the same step, to the more distal section of the colliding pair (where
/// the loop closes). A case is "at the tip" when the tip zone of the section
/// is offending (FeasibilityChecker's tip zone), else "between base and
/// tip"; case 2 and case 4 of sec_1, which has no sec_0, curl resp. flatten
/// and extend sec_1 itself. Every change is one small step that stops at the
/// variable's limit (κ at 0 or κ_max, s at s_max) rather than stepping past
/// it; a case none of whose variables can move any more is "out of the
/// physical limits of the arm". Fails ("repair fails") when one section stays
/// infeasible after max_tries changes, when a change leaves the arm's limits,
/// or after n·(max_tries+1)·2 changes in all (so it always ends).
///
/// `initial` must be checker.Check(C) with details (not verdict_only).
RepairResult RepairConfiguration(const FeasibilityChecker& checker,
                                 const Configuration& C,
                                 const FeasibilityResult& initial,
                                 const RepairRequest& request = {});

}  // namespace tendril::planner
