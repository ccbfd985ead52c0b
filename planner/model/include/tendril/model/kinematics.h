#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "tendril/model/arm_model.h"

namespace tendril::planner {

/// r(κ, t): the backbone point at arc length t in the section frame S_i.
///
/// Numerically sound for κ → 0 (uses series expansions for small κt).
Eigen::Vector3d ArcPoint(double curvature, double t);

/// The unit tangent of the backbone at arc length t, in S_i.
Eigen::Vector3d ArcTangent(double curvature, double t);

/// X_SF: the pose of the frame at arc length t relative to S_i.
///
/// At t = s_i this is the tip frame F_i relative to S_i.
Eigen::Isometry3d ArcFrame(double curvature, double t);

/// X_PS: the section frame relative to its base frame, Rz(φ).
Eigen::Isometry3d SectionRotation(double phi);

/// All frames of an arm configuration, in W.
struct ArmFrames {
  /// X_WF[0] = F_0 (the base), X_WF[i] = F_i, the tip frame of section i
  /// (1-based section number i, so n+1 entries).
  std::vector<Eigen::Isometry3d> X_WF;
  /// X_WS[k] = S_{k+1}, the section frame of 0-based section k (n entries).
  std::vector<Eigen::Isometry3d> X_WS;

  /// p_W of the tip point of 0-based section k (p_{k+1}).
  Eigen::Vector3d tip(int k) const { return X_WF[k + 1].translation(); }
  /// p_W of the base point of 0-based section k (p_k).
  Eigen::Vector3d base(int k) const { return X_WF[k].translation(); }
};

/// Computes F_0 … F_n and S_1 … S_n for configuration C.
///
/// Precondition: C.size() == arm.num_sections(); throws std::invalid_argument
/// otherwise. Limits are not checked here (see WithinLimits).
ArmFrames ComputeFrames(const ArmModel& arm, const Configuration& C);

/// The tip points p_1 … p_n in W.
std::vector<Eigen::Vector3d> TipPoints(const ArmModel& arm,
                                       const Configuration& C);

/// The backbone point of 0-based section k at arc length t ∈ [0, s_k], in W.
Eigen::Vector3d BackbonePoint(const ArmFrames& frames, const Configuration& C,
                              int k, double t);

/// The backbone point at arc length `arc` measured from the base along the
/// whole arm, in W; clamped to [0, total length].
Eigen::Vector3d BackbonePointAlongArm(const ArmFrames& frames,
                                      const Configuration& C, double arc);

/// The plane P_i of a section: the x–z plane of its section frame S_i.
struct SectionPlane {
  Eigen::Vector3d origin_W;  ///< p_{i-1}, the section's base point.
  Eigen::Vector3d x_W;       ///< In-plane direction the section bends toward.
  Eigen::Vector3d z_W;       ///< In-plane base tangent.
  Eigen::Vector3d normal_W;  ///< y axis of S_i; the plane's normal.
};

/// P_i of 0-based section k.
SectionPlane ComputeSectionPlane(const ArmFrames& frames, int k);

/// The circle cir_i of a bent section (κ_i > 0); nullopt when straight.
struct SectionCircle {
  Eigen::Vector3d center_W;
  double radius = 0.0;
  Eigen::Vector3d normal_W;  ///< The plane's normal (y axis of S_i).
};

/// cir_i of 0-based section k, or nullopt when κ_k == 0.
std::optional<SectionCircle> ComputeSectionCircle(const ArmFrames& frames,
                                                  const Configuration& C,
                                                  int k);

}  // namespace tendril::planner
