#include "tendril/planner/felt_surface.h"

#include <cmath>
#include <stdexcept>

namespace tendril::planner {

FeltSurface::FeltSurface(const std::vector<Eigen::Vector3d>& vertices_W,
                         double radius)
    : vertices_W_(&vertices_W), radius_(radius), felt_(vertices_W.size(), 0) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw std::invalid_argument("FeltSurface: the radius must be positive");
  }
  for (int v = 0; v < static_cast<int>(vertices_W.size()); ++v) {
    const Eigen::Vector3d& p = vertices_W[v];
    if (!p.allFinite()) continue;
    cells_[CellKey(static_cast<int>(std::floor(p.x() / radius_)),
                   static_cast<int>(std::floor(p.y() / radius_)),
                   static_cast<int>(std::floor(p.z() / radius_)))]
        .push_back(v);
  }
}

std::int64_t FeltSurface::CellKey(int ix, int iy, int iz) const {
  // 21 bits a coordinate: ±10^6 cells, kilometres at centimetre radii.
  constexpr std::int64_t kMask = (1 << 21) - 1;
  return ((ix & kMask) << 42) | ((iy & kMask) << 21) | (iz & kMask);
}

int FeltSurface::Feel(const std::vector<Contact>& contacts,
                      std::vector<std::uint8_t>* visible) {
  const double r2 = radius_ * radius_;
  int newly = 0;
  for (const Contact& c : contacts) {
    const Eigen::Vector3d& p = c.point_W;
    if (!p.allFinite()) continue;
    const int cx = static_cast<int>(std::floor(p.x() / radius_));
    const int cy = static_cast<int>(std::floor(p.y() / radius_));
    const int cz = static_cast<int>(std::floor(p.z() / radius_));
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(CellKey(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (int v : it->second) {
            if (felt_[v] || ((*vertices_W_)[v] - p).squaredNorm() > r2) {
              continue;
            }
            felt_[v] = 1;
            felt_ids_.push_back(v);
            if ((*visible)[v] == 0) {
              (*visible)[v] = 1;
              ++newly;
            }
          }
        }
      }
    }
  }
  return newly;
}

void FeltSurface::Apply(std::vector<std::uint8_t>* visible) const {
  for (int v : felt_ids_) (*visible)[v] = 1;
}

}  // namespace tendril::planner
