#include "tendril/model/kinematics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tendril::planner {

Eigen::Vector3d ArcPoint(double curvature, double t) {
  if (curvature == 0.0) return Eigen::Vector3d(0.0, 0.0, t);
  // 1 − cos u = 2 sin²(u/2) keeps full precision as κt → 0.
  const double u = curvature * t;
  const double half_sin = std::sin(0.5 * u);
  return Eigen::Vector3d(2.0 * half_sin * half_sin / curvature, 0.0,
                         std::sin(u) / curvature);
}

Eigen::Vector3d ArcTangent(double curvature, double t) {
  const double u = curvature * t;
  return Eigen::Vector3d(std::sin(u), 0.0, std::cos(u));
}

Eigen::Isometry3d ArcFrame(double curvature, double t) {
  Eigen::Isometry3d X_SF = Eigen::Isometry3d::Identity();
  X_SF.linear() =
      Eigen::AngleAxisd(curvature * t, Eigen::Vector3d::UnitY()).matrix();
  X_SF.translation() = ArcPoint(curvature, t);
  return X_SF;
}

Eigen::Isometry3d SectionRotation(double phi) {
  Eigen::Isometry3d X_PS = Eigen::Isometry3d::Identity();
  X_PS.linear() = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()).matrix();
  return X_PS;
}

ArmFrames ComputeFrames(const ArmModel& arm, const Configuration& C) {
  if (static_cast<int>(C.size()) != arm.num_sections()) {
    throw std::invalid_argument(
        "ComputeFrames: configuration has " + std::to_string(C.size()) +
        " sections, the arm has " + std::to_string(arm.num_sections()));
  }
  ArmFrames frames;
  frames.X_WF.reserve(C.size() + 1);
  frames.X_WS.reserve(C.size());
  frames.X_WF.push_back(arm.X_WBase);
  for (const SectionConfig& q : C) {
    const Eigen::Isometry3d X_WS = frames.X_WF.back() * SectionRotation(q.phi);
    frames.X_WS.push_back(X_WS);
    frames.X_WF.push_back(X_WS * ArcFrame(q.curvature, q.length));
  }
  return frames;
}

std::vector<Eigen::Vector3d> TipPoints(const ArmModel& arm,
                                       const Configuration& C) {
  const ArmFrames frames = ComputeFrames(arm, C);
  std::vector<Eigen::Vector3d> tips;
  tips.reserve(C.size());
  for (size_t k = 0; k < C.size(); ++k) tips.push_back(frames.tip(k));
  return tips;
}

Eigen::Vector3d BackbonePoint(const ArmFrames& frames, const Configuration& C,
                              int k, double t) {
  return frames.X_WS[k] * ArcPoint(C[k].curvature, t);
}

Eigen::Vector3d BackbonePointAlongArm(const ArmFrames& frames,
                                      const Configuration& C, double arc) {
  if (C.empty()) return frames.X_WF.front().translation();
  double start = 0.0;
  for (size_t k = 0; k < C.size(); ++k) {
    const double end = start + C[k].length;
    if (arc <= end || k + 1 == C.size()) {
      const double t = std::clamp(arc - start, 0.0, C[k].length);
      return BackbonePoint(frames, C, static_cast<int>(k), t);
    }
    start = end;
  }
  return frames.X_WF.back().translation();
}

SectionPlane ComputeSectionPlane(const ArmFrames& frames, int k) {
  const Eigen::Isometry3d& X_WS = frames.X_WS[k];
  SectionPlane plane;
  plane.origin_W = X_WS.translation();
  plane.x_W = X_WS.linear().col(0);
  plane.normal_W = X_WS.linear().col(1);
  plane.z_W = X_WS.linear().col(2);
  return plane;
}

std::optional<SectionCircle> ComputeSectionCircle(const ArmFrames& frames,
                                                  const Configuration& C,
                                                  int k) {
  const double kappa = C[k].curvature;
  if (!(kappa > 0.0)) return std::nullopt;
  const Eigen::Isometry3d& X_WS = frames.X_WS[k];
  SectionCircle circle;
  circle.radius = 1.0 / kappa;
  circle.center_W = X_WS * Eigen::Vector3d(circle.radius, 0.0, 0.0);
  circle.normal_W = X_WS.linear().col(1);
  return circle;
}

}  // namespace tendril::planner
