#include "tendril/perception/fusion/known_obstacle_filter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace tendril::perception::fusion {
namespace {

// Cells are keyed by 21 bits of each integer coordinate (±1e6 cells).
std::uint64_t Pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  return (std::uint64_t(x + kOffset) & kMask) |
         ((std::uint64_t(y + kOffset) & kMask) << 21) |
         ((std::uint64_t(z + kOffset) & kMask) << 42);
}

Eigen::AlignedBox3d WorldBounds(const Eigen::Isometry3d& X_WO,
                                const Eigen::Vector3d& half, double grow) {
  Eigen::AlignedBox3d b;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? half.x() : -half.x(),
                            (k & 2) ? half.y() : -half.y(),
                            (k & 4) ? half.z() : -half.z());
    b.extend(X_WO * c);
  }
  b.min().array() -= grow;
  b.max().array() += grow;
  return b;
}

}  // namespace

KnownObstacleFilter::KnownObstacleFilter(
    const std::vector<planner::Obstacle>& obstacles, double margin)
    : margin_(margin) {
  if (!std::isfinite(margin) || margin < 0.0) {
    throw std::invalid_argument(
        "KnownObstacleFilter: margin must be finite and >= 0, got " +
        std::to_string(margin));
  }
  cell_ = std::max(margin, 1e-3);
  for (const planner::Obstacle& o : obstacles) {
    if (o.shape == planner::Obstacle::Shape::kMesh) {
      for (const Eigen::Vector3i& t : o.mesh_W.triangles) {
        Eigen::AlignedBox3d b;
        for (int k = 0; k < 3; ++k) b.extend(o.mesh_W.vertices[t[k]]);
        const Eigen::Vector3d lo = (b.min().array() - margin) / cell_;
        const Eigen::Vector3d hi = (b.max().array() + margin) / cell_;
        for (std::int64_t x = std::floor(lo.x()); x <= std::floor(hi.x()); ++x)
          for (std::int64_t y = std::floor(lo.y()); y <= std::floor(hi.y());
               ++y)
            for (std::int64_t z = std::floor(lo.z()); z <= std::floor(hi.z());
                 ++z)
              mesh_cells_.insert(Pack(x, y, z));
      }
      continue;
    }
    Primitive p;
    p.X_OW = o.X_WO.inverse();
    if (o.shape == planner::Obstacle::Shape::kBox) {
      p.box = true;
      p.half = 0.5 * o.box_size;
    } else {
      p.box = false;
      p.radius = o.cylinder_radius;
      p.half_length = 0.5 * o.cylinder_length;
      p.half = Eigen::Vector3d(p.radius, p.radius, p.half_length);
    }
    p.bounds_W = WorldBounds(o.X_WO, p.half, margin);
    primitives_.push_back(p);
  }
}

std::uint64_t KnownObstacleFilter::CellKey(const Eigen::Vector3d& p_W) const {
  return Pack(std::int64_t(std::floor(p_W.x() / cell_)),
              std::int64_t(std::floor(p_W.y() / cell_)),
              std::int64_t(std::floor(p_W.z() / cell_)));
}

bool KnownObstacleFilter::Explains(const Eigen::Vector3d& p_W) const {
  for (const Primitive& p : primitives_) {
    if (!p.bounds_W.contains(p_W)) continue;
    const Eigen::Vector3d q = p.X_OW * p_W;
    double d2 = 0.0;
    if (p.box) {
      // Distance to the solid box: the part of |q| beyond the half extents.
      const Eigen::Vector3d out =
          (q.cwiseAbs() - p.half).cwiseMax(Eigen::Vector3d::Zero());
      d2 = out.squaredNorm();
    } else {
      const double radial = std::max(0.0, std::hypot(q.x(), q.y()) - p.radius);
      const double axial = std::max(0.0, std::abs(q.z()) - p.half_length);
      d2 = radial * radial + axial * axial;
    }
    if (d2 <= margin_ * margin_) return true;
  }
  return !mesh_cells_.empty() && mesh_cells_.count(CellKey(p_W)) > 0;
}

}  // namespace tendril::perception::fusion
