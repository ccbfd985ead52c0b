#include "tendril/perception/fused_mesh_accuracy.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "tendril/geometry/segment_distance.h"

namespace tendril::perception {
namespace {

// Distances are capped here: triangles farther than this are not searched.
constexpr double kCap = 0.05;

// The true mesh's triangles binned by the grid cells their bounding boxes
// overlap, for the search of those within kCap of a point.
class TriangleGrid {
 public:
  TriangleGrid(const planner::TriangleMesh& m, double cell)
      : mesh_(m), cell_(cell) {
    for (int t = 0; t < m.num_triangles(); ++t) {
      Eigen::AlignedBox3d box;
      for (int k = 0; k < 3; ++k) box.extend(m.vertices[m.triangles[t][k]]);
      const Eigen::Vector3i lo = Key(box.min()), hi = Key(box.max());
      for (int z = lo.z(); z <= hi.z(); ++z) {
        for (int y = lo.y(); y <= hi.y(); ++y) {
          for (int x = lo.x(); x <= hi.x(); ++x) {
            cells_[Hash({x, y, z})].push_back(t);
          }
        }
      }
    }
  }

  // The distance from p to the nearest triangle, capped at kCap: the cells
  // are searched in growing cubic shells until the best distance found is
  // no more than the shell's inner distance.
  double Distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = Key(p);
    const int rings = int(std::ceil(kCap / cell_)) + 1;
    double best2 = kCap * kCap;
    for (int r = 0; r <= rings; ++r) {
      // Every point of a cell in shell r is at least (r - 1) cells away.
      const double inner = std::max(0, r - 1) * cell_;
      if (inner * inner >= best2) break;
      for (int z = -r; z <= r; ++z) {
        for (int y = -r; y <= r; ++y) {
          for (int x = -r; x <= r; ++x) {
            if (std::max({std::abs(x), std::abs(y), std::abs(z)}) != r) {
              continue;
            }
            const auto it = cells_.find(Hash(c + Eigen::Vector3i(x, y, z)));
            if (it == cells_.end()) continue;
            for (int t : it->second) {
              const Eigen::Vector3i& tr = mesh_.triangles[t];
              const Eigen::Vector3d q = planner::PointTriangleClosest(
                  p, mesh_.vertices[tr[0]], mesh_.vertices[tr[1]],
                  mesh_.vertices[tr[2]]);
              best2 = std::min(best2, (p - q).squaredNorm());
            }
          }
        }
      }
    }
    return std::sqrt(best2);
  }

 private:
  Eigen::Vector3i Key(const Eigen::Vector3d& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / cell_)),
                           int(std::floor(p.y() / cell_)),
                           int(std::floor(p.z() / cell_)));
  }
  static long long Hash(const Eigen::Vector3i& k) {
    return ((long long)(k.x() + (1 << 20)) << 42) ^
           ((long long)(k.y() + (1 << 20)) << 21) ^
           (long long)(k.z() + (1 << 20));
  }
  const planner::TriangleMesh& mesh_;
  double cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

}  // namespace

FusedMeshAccuracy MeasureFusedMeshAccuracy(const planner::TriangleMesh& fused,
                                           const planner::TriangleMesh& truth,
                                           double tolerance, bool live_only) {
  if (truth.triangles.empty()) {
    throw std::invalid_argument("fused mesh accuracy: the true mesh is empty");
  }
  if (fused.visible.size() != fused.vertices.size()) {
    throw std::invalid_argument(
        "fused mesh accuracy: the fused mesh's visible flags do not match "
        "its vertices");
  }
  if (!(tolerance > 0)) {
    throw std::invalid_argument(
        "fused mesh accuracy: the tolerance must be positive");
  }
  std::vector<std::uint8_t> live(fused.vertices.size(), !live_only);
  if (live_only) {
    for (const Eigen::Vector3i& t : fused.triangles) {
      for (int k = 0; k < 3; ++k) live.at(size_t(t[k])) = 1;
    }
  }
  const TriangleGrid grid(truth, 0.005);
  std::vector<double> d;
  FusedMeshAccuracy a;
  for (size_t v = 0; v < fused.vertices.size(); ++v) {
    if (!fused.visible[v] || !live[v]) continue;
    const double e = grid.Distance(fused.vertices[v]);
    d.push_back(e);
    a.within += e <= tolerance;
  }
  a.observed = int(d.size());
  if (!d.empty()) {
    std::sort(d.begin(), d.end());
    a.median_m = d[d.size() / 2];
    a.p95_m = d[size_t(0.95 * double(d.size() - 1))];
  }
  return a;
}

}  // namespace tendril::perception
