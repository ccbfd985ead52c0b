#include "tendril/model/section_ik.h"

#include <cmath>
#include <sstream>

#include "tendril/model/configuration.h"

namespace tendril::planner {
namespace {

constexpr double kLimitTolerance = 1e-12;

std::string Describe(const char* what, double value, double lo, double hi) {
  std::ostringstream out;
  out << what << " " << value << " outside [" << lo << ", " << hi << "]";
  return out.str();
}

}  // namespace

SectionIkResult SolveSectionIk(const Eigen::Isometry3d& X_WBase,
                               const Eigen::Vector3d& p_W,
                               const SectionLimits& limits,
                               const SectionIkRequest& request) {
  SectionIkResult result;
  if (!p_W.allFinite()) {
    result.reason = "target point is not finite";
    return result;
  }
  const Eigen::Vector3d q = X_WBase.inverse() * p_W;  // In F_{i-1}.

  // Choose the plane: keep the current one when the point already lies in
  // it on the bending side, else turn φ so the plane contains the point.
  double phi = request.current_phi;
  const double c = std::cos(phi), s = std::sin(phi);
  const double off_plane = -q.x() * s + q.y() * c;
  double rho = q.x() * c + q.y() * s;
  if (std::abs(off_plane) > request.in_plane_tolerance || rho < 0.0) {
    rho = std::hypot(q.x(), q.y());
    if (rho > 0.0) phi = std::atan2(q.y(), q.x());
  }
  phi = WrapAngle(phi);
  const double z = q.z();

  SectionConfig& sol = result.unconstrained;
  sol.phi = phi;
  if (rho <= 0.0) {
    if (z <= 0.0) {
      result.reason = "target lies on or behind the section's base";
      return result;
    }
    sol.length = z;
    sol.curvature = 0.0;
  } else {
    // Circle through the base, tangent to z: κ = 2ρ/d²; bending angle θ from
    // sin θ = κz, cos θ = 1 − κρ, taken in [0, 2π).
    const double kappa = 2.0 * rho / (rho * rho + z * z);
    double theta = std::atan2(kappa * z, 1.0 - kappa * rho);
    if (theta < 0.0) theta += 2.0 * M_PI;
    sol.curvature = kappa;
    sol.length = theta / kappa;
  }

  if (sol.phi < limits.phi_min - kLimitTolerance ||
      sol.phi > limits.phi_max + kLimitTolerance) {
    result.reason = Describe("phi", sol.phi, limits.phi_min, limits.phi_max);
  } else if (sol.curvature > limits.curvature_max + kLimitTolerance) {
    result.reason =
        Describe("curvature", sol.curvature, 0.0, limits.curvature_max);
  } else if (sol.length < limits.length_min - kLimitTolerance ||
             sol.length > limits.length_max + kLimitTolerance) {
    result.reason =
        Describe("length", sol.length, limits.length_min, limits.length_max);
  } else if (sol.curvature * sol.length >= 2.0 * M_PI) {
    result.reason = "the section would close into a ring";
  } else {
    result.reachable = true;
    result.config = sol;
  }
  return result;
}

}  // namespace tendril::planner
