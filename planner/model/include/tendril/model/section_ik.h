#pragma once

#include <Eigen/Geometry>
#include <string>

#include "tendril/model/arm_model.h"

namespace tendril::planner {

/// Options of the closed-form inverse kinematics of one section.
struct SectionIkRequest {
  /// φ of the section now; kept when the target lies in its current plane
  /// on the side the section bends toward (or on the axis).
  double current_phi = 0.0;
  /// How far (metres) from the current plane a target may be and still count
  /// as in it.
  double in_plane_tolerance = 1e-12;
};

/// The answer of SolveSectionIk: a reachable configuration or the reason not.
struct SectionIkResult {
  bool reachable = false;
  SectionConfig config;  ///< Valid (limits respected) only when reachable.
  /// The unconstrained solution, filled even when a limit forbids it.
  SectionConfig unconstrained;
  std::string reason;  ///< Empty when reachable.
};

/// Closed-form IK: the (s, κ, φ) that put a section's tip on p_W.
///
/// X_WBase is the section's base frame F_{i-1}, held fixed. Every point not on
/// the base tangent's backward ray has exactly one solution with κ ≥ 0,
/// κ s < 2π: φ turns the plane to contain the point, then κ = 2ρ/d² and
/// s = θ/κ, with ρ the distance from the tangent axis, d the chord and θ the
/// bending angle. Points on the forward axis give the straight section.
/// Never throws; an unreachable target (limits, or behind the base) comes back
/// with reachable = false and a reason.
SectionIkResult SolveSectionIk(const Eigen::Isometry3d& X_WBase,
                               const Eigen::Vector3d& p_W,
                               const SectionLimits& limits,
                               const SectionIkRequest& request = {});

}  // namespace tendril::planner
