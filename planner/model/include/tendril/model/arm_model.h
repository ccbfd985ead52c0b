#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace tendril::planner {

/// Limits and size of one constant-curvature section (arm-kinematics.md).
///
/// Sections are indexed from 0 (base) to n-1 (tip) in C++; files and reports
/// number them 1..n as the paper does.
struct SectionLimits {
  double radius = 0.0;         ///< w_i, metres.
  double length_min = 0.0;     ///< s_min_i, metres.
  double length_max = 0.0;     ///< s_max_i, metres.
  double curvature_max = 0.0;  ///< κ_max_i, 1/metres; κ ∈ [0, κ_max].
  double phi_min = -M_PI;      ///< φ lower limit, radians.
  double phi_max = M_PI;       ///< φ upper limit, radians.
};

/// The controllable variables (s_i, κ_i, φ_i) of one section.
struct SectionConfig {
  double length = 0.0;     ///< s_i, arc length of the backbone.
  double curvature = 0.0;  ///< κ_i ≥ 0; 0 is straight.
  double phi = 0.0;        ///< φ_i, rotation about the base tangent.

  bool operator==(const SectionConfig& o) const {
    return length == o.length && curvature == o.curvature && phi == o.phi;
  }
};

/// A whole-arm configuration C = {(s_1, κ_1, φ_1), …, (s_n, κ_n, φ_n)}.
using Configuration = std::vector<SectionConfig>;

/// The arm: its base pose in the world and its sections, base to tip.
struct ArmModel {
  /// X_WBase: the base frame F_0 in W; its z axis is section 1's tangent.
  Eigen::Isometry3d X_WBase = Eigen::Isometry3d::Identity();
  std::vector<SectionLimits> sections;

  int num_sections() const { return static_cast<int>(sections.size()); }
};

/// The arm with its base slid back along the base's own z axis by
/// `insertion` metres: where an arm on an insertion stage stands before it
/// is fully in (0 gives `arm` unchanged).
inline ArmModel InsertedArm(const ArmModel& arm, double insertion) {
  ArmModel moved = arm;
  moved.X_WBase.translation() -= insertion * arm.X_WBase.linear().col(2);
  return moved;
}

}  // namespace tendril::planner
