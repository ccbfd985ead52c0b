#include "tendril/perception/fusion/arm_self_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tendril/model/kinematics.h"

namespace tendril::perception::fusion {

ArmSelfFilter::ArmSelfFilter(const planner::ArmModel& arm,
                             const SelfFilterOptions& options)
    : arm_(arm), options_(options) {
  if (!std::isfinite(options.padding) || options.padding < 0) {
    throw std::invalid_argument("self-filter padding must be >= 0, got " +
                                std::to_string(options.padding));
  }
}

std::vector<float> ArmSelfFilter::RenderArmDepth(
    const PinholeCamera& camera, const planner::Configuration& C) const {
  std::vector<float> out;
  RenderArmDepth(camera, C, &out);
  return out;
}

void ArmSelfFilter::RenderArmDepth(const PinholeCamera& camera,
                                   const planner::Configuration& C,
                                   std::vector<float>* out_image) const {
  const planner::ArmFrames frames = planner::ComputeFrames(arm_, C);
  // The camera frame is F_n: place the arm relative to it.
  const Eigen::Isometry3d X_CW = frames.X_WF.back().inverse();
  const int w = camera.width, h = camera.height;
  std::vector<float>& out = *out_image;
  out.assign(size_t(w) * h, std::numeric_limits<float>::infinity());
  for (size_t k = 0; k < C.size(); ++k) {
    const double r = arm_.sections[k].radius;
    const double R0 = r + options_.padding;
    // Spheres of radius R at spacing s cover the solid swept by radius R0
    // when R^2 = R0^2 + (s/2)^2.
    const double s_max = std::max(0.5 * r, 1e-4);
    const int n = std::max(1, int(std::ceil(C[k].length / s_max)));
    const double s = C[k].length / n;
    const double R = std::sqrt(R0 * R0 + 0.25 * s * s);
    for (int j = 0; j <= n; ++j) {
      const Eigen::Vector3d c =
          X_CW * planner::BackbonePoint(frames, C, int(k), C[k].length * j / n);
      if (c.norm() <= R) continue;  // Holds the camera: it looks out of it.
      if (c.z() <= -R) continue;    // Wholly behind the camera.
      int u0 = 0, u1 = w - 1, v0 = 0, v1 = h - 1;
      if (c.z() - R > 1e-6) {
        // x/z and y/z over the sphere's bounding box (z > 0 throughout).
        double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
        for (double dz : {-R, R}) {
          for (double d : {-R, R}) {
            xmin = std::min(xmin, (c.x() + d) / (c.z() + dz));
            xmax = std::max(xmax, (c.x() + d) / (c.z() + dz));
            ymin = std::min(ymin, (c.y() + d) / (c.z() + dz));
            ymax = std::max(ymax, (c.y() + d) / (c.z() + dz));
          }
        }
        u0 = std::max(0, int(std::floor(camera.fx * xmin + camera.cx - 1)));
        u1 = std::min(w - 1, int(std::ceil(camera.fx * xmax + camera.cx)));
        v0 = std::max(0, int(std::floor(camera.fy * ymin + camera.cy - 1)));
        v1 = std::min(h - 1, int(std::ceil(camera.fy * ymax + camera.cy)));
      }
      const double cc = c.squaredNorm() - R * R;  // > 0: c is outside.
      for (int v = v0; v <= v1; ++v) {
        const double dy = (v + 0.5 - camera.cy) / camera.fy;
        // Ray d = (x, dy, 1) meets the sphere when (d.c)^2 >= |d|^2 cc: a
        // quadratic a x^2 + b x + q >= 0 in x, solved for this row's span.
        const double e = dy * c.y() + c.z();
        const double a = c.x() * c.x() - cc;
        const double b = 2.0 * c.x() * e;
        const double q = e * e - (dy * dy + 1.0) * cc;
        int ua = u0, ub = u1;
        if (a < 0) {
          const double disc = b * b - 4.0 * a * q;
          if (disc < 0) continue;
          const double root = std::sqrt(disc);
          const double x1 = (-b + root) / (2.0 * a);
          const double x2 = (-b - root) / (2.0 * a);
          const double lo = camera.fx * std::min(x1, x2) + camera.cx - 0.5;
          const double hi = camera.fx * std::max(x1, x2) + camera.cx - 0.5;
          if (hi < u0 - 1 || lo > u1 + 1) continue;
          ua = std::max(u0, int(std::floor(lo)) - 1);
          ub = std::min(u1, int(std::ceil(hi)) + 1);
        }
        for (int u = ua; u <= ub; ++u) {
          // Ray p = t d with d_z = 1, so t is the depth.
          const double dx = (u + 0.5 - camera.cx) / camera.fx;
          const double dd = dx * dx + dy * dy + 1.0;
          const double dc = dx * c.x() + dy * c.y() + c.z();
          const double disc = dc * dc - dd * cc;
          if (disc < 0) continue;
          const double t = (dc - std::sqrt(disc)) / dd;
          if (t <= 0) continue;
          float& o = out[size_t(v) * w + u];
          o = std::min(o, float(t));
        }
      }
    }
  }
}

std::vector<std::uint8_t> ArmSelfFilter::Mask(
    const PinholeCamera& camera, const std::vector<float>& depth,
    const planner::Configuration& C) const {
  std::vector<std::uint8_t> mask;
  Mask(camera, depth, C, &mask);
  return mask;
}

void ArmSelfFilter::Mask(const PinholeCamera& camera,
                         const std::vector<float>& depth,
                         const planner::Configuration& C,
                         std::vector<std::uint8_t>* mask) const {
  thread_local std::vector<float> arm;  // Reused frame to frame.
  RenderArmDepth(camera, C, &arm);
  if (depth.size() != arm.size()) {
    throw std::invalid_argument("depth image does not match the camera");
  }
  mask->resize(arm.size());
  for (size_t i = 0; i < arm.size(); ++i) {
    (*mask)[i] = std::isfinite(arm[i]) && depth[i] >= arm[i];
  }
}

}  // namespace tendril::perception::fusion
