#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/arm_model.h"

namespace tendril::planner {

/// Remembers the aim points a section cannot reach from its configuration
/// prefix, so GenerateKnot does not check again what it already knows.
///
/// That section i cannot put its tip at an aim follows from C[0..i] alone
/// when its IK fails, when only the other bending direction reaches it, or
/// when C_r fails on an obstacle, on the target or on a pair of sections
/// 0..i. When the sections beyond i move and section i is asked again
/// (every sweep asks every section), the same prefix gives the same answer:
/// a fine mesh's many such candidates then cost their checks once, not at
/// every sweep. (Callers store only such answers; one that depends on a
/// later section, or a reachable aim, is checked again.) The memo keeps one
/// prefix per section; a different prefix, or a new checker state
/// (FeasibilityChecker::state_id), empties that section's aims. Keys compare
/// bit for bit, so plans do not change, only the checks they take. Not
/// thread-safe: one memo per planning thread.
class ReachabilityMemo {
 public:
  /// Makes section `section`'s aims those of C[0..section] under `checker`'s
  /// state and `variant` (the caller's options that change the answers),
  /// emptying them when any of that differs from their key. Throws
  /// std::out_of_range when `section` is not one of C's.
  void Select(const FeasibilityChecker& checker, const Configuration& C,
              int section, std::uint32_t variant);

  /// True when the selected section is known not to reach `aim_W`.
  bool KnownUnreachable(const Eigen::Vector3d& aim_W);

  /// Remembers that the selected section does not reach `aim_W`. Throws
  /// std::logic_error before any Select.
  void StoreUnreachable(const Eigen::Vector3d& aim_W);

  /// Answers given from the memo so far (KnownUnreachable calls that were
  /// true).
  std::int64_t num_hits() const { return num_hits_; }

 private:
  struct SectionAims {
    std::uint64_t checker_state = 0;
    std::uint32_t variant = 0;
    std::vector<SectionConfig> prefix;  // C[0..section]; empty: no key yet.
    std::vector<Eigen::Vector3d> unreachable_W;
  };
  std::vector<SectionAims> sections_;
  int selected_ = -1;
  std::int64_t num_hits_ = 0;
};

}  // namespace tendril::planner
