#pragma once

#include <string>

#include "tendril/model/arm_model.h"

namespace tendril::executor {

/// How far one knot may jump from the previous one and still count as
/// continuous; every field has a default.
struct KnotValidatorOptions {
  double max_length_jump = 0.05;    ///< Metres, per section.
  double max_curvature_jump = 3.0;  ///< 1/metres, per section.
  double max_phi_jump = 0.5;        ///< Radians, per section (wrapped).
};

/// The verdict on one knot.
struct KnotVerdict {
  bool ok = false;
  std::string reason;  ///< Empty when ok; names the section and variable.
};

/// Checks a knot before the executor moves toward it: the right number of
/// sections, finite values, within the arm's limits, and continuous with the
/// previous knot (no variable jumps more than the options allow).
///
/// Never throws; a rejected knot says why.
class KnotValidator {
 public:
  KnotValidator(planner::ArmModel arm,
                const KnotValidatorOptions& options = {});

  /// Checks `knot`; `previous` is the last accepted knot (or the measured
  /// configuration), or nullptr for no continuity check.
  KnotVerdict Check(const planner::Configuration& knot,
                    const planner::Configuration* previous) const;

 private:
  planner::ArmModel arm_;
  KnotValidatorOptions options_;
};

}  // namespace tendril::executor
