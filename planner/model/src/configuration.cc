#include "tendril/model/configuration.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

constexpr double kLimitTolerance = 1e-12;

}  // namespace

double WrapAngle(double a) {
  // Most angles are already wrapped; std::remainder costs tens of ns (it
  // saves and restores the rounding mode) and returns such an a unchanged.
  if (a > -M_PI && a <= M_PI) return a;
  if (!std::isfinite(a)) return a;
  double w = std::remainder(a, 2.0 * M_PI);  // In [−π, π].
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

bool WithinLimits(const ArmModel& arm, const Configuration& C,
                  std::string* why) {
  auto fail = [&](size_t k, const std::string& text) {
    if (why != nullptr) {
      std::ostringstream out;
      out << "section " << k + 1 << ": " << text;
      *why = out.str();
    }
    return false;
  };
  if (static_cast<int>(C.size()) != arm.num_sections()) {
    if (why != nullptr) {
      *why = "configuration has " + std::to_string(C.size()) +
             " sections, the arm has " + std::to_string(arm.num_sections());
    }
    return false;
  }
  for (size_t k = 0; k < C.size(); ++k) {
    const SectionLimits& lim = arm.sections[k];
    const SectionConfig& q = C[k];
    std::ostringstream value;
    if (!std::isfinite(q.length) || !std::isfinite(q.curvature) ||
        !std::isfinite(q.phi)) {
      return fail(k, "a value is not finite");
    }
    if (q.length < lim.length_min - kLimitTolerance ||
        q.length > lim.length_max + kLimitTolerance) {
      value << "length " << q.length << " outside [" << lim.length_min << ", "
            << lim.length_max << "]";
      return fail(k, value.str());
    }
    if (q.curvature < -kLimitTolerance ||
        q.curvature > lim.curvature_max + kLimitTolerance) {
      value << "curvature " << q.curvature << " outside [0, "
            << lim.curvature_max << "]";
      return fail(k, value.str());
    }
    if (q.phi < lim.phi_min - kLimitTolerance ||
        q.phi > lim.phi_max + kLimitTolerance) {
      value << "phi " << q.phi << " outside [" << lim.phi_min << ", "
            << lim.phi_max << "]";
      return fail(k, value.str());
    }
    if (q.curvature * q.length >= 2.0 * M_PI) {
      return fail(k, "curvature * length reaches 2*pi (a closed ring)");
    }
  }
  return true;
}

Configuration Clamp(const ArmModel& arm, const Configuration& C) {
  Configuration out = C;
  const size_t n = std::min(C.size(), arm.sections.size());
  for (size_t k = 0; k < n; ++k) {
    const SectionLimits& lim = arm.sections[k];
    SectionConfig& q = out[k];
    q.length = std::clamp(q.length, lim.length_min, lim.length_max);
    q.curvature = std::clamp(q.curvature, 0.0, lim.curvature_max);
    q.phi = std::clamp(WrapAngle(q.phi), lim.phi_min, lim.phi_max);
    const double ring = std::nextafter(2.0 * M_PI, 0.0);
    if (q.length > 0.0 && q.curvature * q.length >= ring) {
      q.curvature = std::nextafter(ring / q.length, 0.0);
    }
  }
  return out;
}

Configuration Interpolate(const Configuration& A, const Configuration& B,
                          double u) {
  if (A.size() != B.size()) {
    throw std::invalid_argument("Interpolate: configurations differ in size");
  }
  Configuration out(A.size());
  for (size_t k = 0; k < A.size(); ++k) {
    out[k].length = A[k].length + u * (B[k].length - A[k].length);
    out[k].curvature = A[k].curvature + u * (B[k].curvature - A[k].curvature);
    out[k].phi = WrapAngle(A[k].phi + u * WrapAngle(B[k].phi - A[k].phi));
  }
  if (u == 1.0) return B;  // Exact end point despite wrapping arithmetic.
  return out;
}

double StepDistance(const Configuration& A, const Configuration& B,
                    const StepSizes& step) {
  if (A.size() != B.size()) {
    throw std::invalid_argument("StepDistance: configurations differ in size");
  }
  return StepDistanceBelow(A, B, step, INFINITY);
}

double StepDistanceBelow(const Configuration& A, const Configuration& B,
                         const StepSizes& step, double bound) {
  double d = 0.0;
  for (size_t i = 0; i < A.size(); ++i) {
    d = std::max(d, std::abs(B[i].length - A[i].length) / step.length);
    d = std::max(d, std::abs(B[i].curvature - A[i].curvature) / step.curvature);
    d = std::max(d, std::abs(WrapAngle(B[i].phi - A[i].phi)) / step.phi);
    if (d >= bound) return d;
  }
  return d;
}

double ConfigurationDistance(const ArmModel& arm, const Configuration& A,
                             const Configuration& B) {
  const std::vector<Eigen::Vector3d> tips_a = TipPoints(arm, A);
  const std::vector<Eigen::Vector3d> tips_b = TipPoints(arm, B);
  double sum = 0.0;
  for (size_t k = 0; k < tips_a.size(); ++k) {
    sum += (tips_b[k] - tips_a[k]).norm();
  }
  return sum;
}

double PathLength(const ArmModel& arm, const std::vector<Configuration>& path) {
  double sum = 0.0;
  for (size_t j = 1; j < path.size(); ++j) {
    sum += ConfigurationDistance(arm, path[j - 1], path[j]);
  }
  return sum;
}

}  // namespace tendril::planner
