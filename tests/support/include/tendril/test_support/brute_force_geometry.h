#pragma once

// Independent reference geometry for the feasibility tests: dense backbone
// samples and exact point distances, written without any of the engine's
// code (no ArcCover, MeshBvh or segment_distance). Only the shared
// kinematics places the samples.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "tendril/model/kinematics.h"
#include "tendril/model/scene.h"

namespace tendril::planner::brute {

constexpr double kInf = std::numeric_limits<double>::infinity();

inline double PointSegmentDistance(const Eigen::Vector3d& p,
                                   const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t =
      len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Exact: the foot on the plane when it falls inside, else the nearest edge.
inline double PointTriangleDistance(const Eigen::Vector3d& p,
                                    const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 1e-30) {
    const double h = (p - a).dot(n) / n2;
    const Eigen::Vector3d f = p - h * n;
    if (n.dot((b - a).cross(f - a)) >= 0.0 &&
        n.dot((c - b).cross(f - b)) >= 0.0 &&
        n.dot((a - c).cross(f - c)) >= 0.0) {
      return std::abs(h) * std::sqrt(n2);
    }
  }
  return std::min({PointSegmentDistance(p, a, b), PointSegmentDistance(p, b, c),
                   PointSegmentDistance(p, c, a)});
}

inline double PointBoxDistance(const Eigen::Vector3d& p_B,
                               const Eigen::Vector3d& half) {
  return (p_B.cwiseAbs() - half).cwiseMax(0.0).norm();
}

inline double PointCylinderDistance(const Eigen::Vector3d& p_C, double radius,
                                    double half_length) {
  const double dr = std::max(std::hypot(p_C.x(), p_C.y()) - radius, 0.0);
  const double dz = std::max(std::abs(p_C.z()) - half_length, 0.0);
  return std::hypot(dr, dz);
}

// Samples of c_k([t0, t1]) no farther apart than `spacing` in arc length.
inline std::vector<Eigen::Vector3d> SampleArc(const ArmFrames& frames,
                                              const Configuration& C, int k,
                                              double t0, double t1,
                                              double spacing) {
  const int n = std::max(1, static_cast<int>(std::ceil((t1 - t0) / spacing)));
  std::vector<Eigen::Vector3d> out;
  out.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    out.push_back(BackbonePoint(frames, C, k, t0 + (t1 - t0) * i / n));
  }
  return out;
}

// A point set split into groups with bounding balls, for culling.
struct PointGroups {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> centers;
  std::vector<double> radii;
  static constexpr int kSize = 32;

  explicit PointGroups(std::vector<Eigen::Vector3d> pts)
      : points(std::move(pts)) {
    for (size_t g = 0; g < points.size(); g += kSize) {
      const size_t e = std::min(points.size(), g + kSize);
      Eigen::AlignedBox3d box;
      box.setEmpty();
      for (size_t i = g; i < e; ++i) box.extend(points[i]);
      const Eigen::Vector3d c = box.center();
      double r = 0.0;
      for (size_t i = g; i < e; ++i) r = std::max(r, (points[i] - c).norm());
      centers.push_back(c);
      radii.push_back(r);
    }
  }
  size_t begin(size_t g) const { return g * kSize; }
  size_t end(size_t g) const {
    return std::min(points.size(), (g + 1) * kSize);
  }
};

// A triangle mesh with per-triangle bounding balls.
struct BruteMesh {
  std::vector<Eigen::Vector3d> a, b, c, center;
  std::vector<double> radius;

  explicit BruteMesh(const TriangleMesh& mesh) {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      a.push_back(mesh.vertices[t[0]]);
      b.push_back(mesh.vertices[t[1]]);
      c.push_back(mesh.vertices[t[2]]);
      const Eigen::Vector3d m = (a.back() + b.back() + c.back()) / 3.0;
      center.push_back(m);
      radius.push_back(std::max({(a.back() - m).norm(), (b.back() - m).norm(),
                                 (c.back() - m).norm()}));
    }
  }

  // Exact distance from p to the mesh.
  double Distance(const Eigen::Vector3d& p) const {
    double best = kInf;
    for (size_t i = 0; i < a.size(); ++i) {
      if ((p - center[i]).norm() - radius[i] >= best) continue;
      best = std::min(best, PointTriangleDistance(p, a[i], b[i], c[i]));
    }
    return best;
  }

  // min over the points of their distance to the mesh, exact when below
  // `cap`, otherwise some value ≥ cap.
  double MinDistance(const PointGroups& g, double cap) const {
    double best = cap;
    for (size_t k = 0; k < g.centers.size(); ++k) {
      for (size_t i = 0; i < a.size(); ++i) LowerToTriangle(g, k, i, &best);
    }
    return best;
  }

  // Lowers *best to the distance from group k's points to triangle i where
  // that is below it. The triangle lies in its ball, so a group or point
  // beyond the ball by *best cannot come nearer and is skipped.
  void LowerToTriangle(const PointGroups& g, size_t k, size_t i,
                       double* best) const {
    if ((g.centers[k] - center[i]).norm() - g.radii[k] - radius[i] >= *best) {
      return;
    }
    for (size_t j = g.begin(k); j < g.end(k); ++j) {
      const double reach = *best + radius[i];
      if ((g.points[j] - center[i]).squaredNorm() >= reach * reach) continue;
      *best =
          std::min(*best, PointTriangleDistance(g.points[j], a[i], b[i], c[i]));
    }
  }
};

// A BruteMesh's triangles binned into a uniform grid of cubes, for
// distances that only matter below a small cap (a verdict such as "deeper
// than the tolerance"): a group then tests only the triangles registered
// in the cells its ball plus the cap reaches, not every triangle. Exact
// below the cap, as BruteMesh::MinDistance: a triangle within `cap` of a
// point has its nearest point in a cell inside that reach, and every
// triangle is registered in each cell its bounding box overlaps. Not
// thread-safe (a per-query stamp marks triangles already tested).
class BruteMeshGrid {
 public:
  BruteMeshGrid(const BruteMesh& mesh, double cell) : mesh_(mesh) {
    const size_t n = mesh.a.size();
    stamp_.assign(n, 0);
    if (n == 0) return;
    box_.setEmpty();
    for (size_t i = 0; i < n; ++i) {
      box_.extend(mesh.a[i]);
      box_.extend(mesh.b[i]);
      box_.extend(mesh.c[i]);
    }
    // At most about 2M cells: a coarser cell for a larger mesh box.
    const Eigen::Vector3d extent = box_.sizes();
    cell_ = std::max({cell, std::cbrt(extent.prod() / 2e6), 1e-6});
    for (int d = 0; d < 3; ++d) {
      dims_[d] = 1 + static_cast<int>(std::floor(extent[d] / cell_));
    }
    const size_t cells = static_cast<size_t>(dims_[0]) * dims_[1] * dims_[2];
    std::vector<int> count(cells + 1, 0);
    auto each_cell = [&](size_t i, auto&& f) {
      Eigen::AlignedBox3d t;
      t.setEmpty();
      t.extend(mesh.a[i]);
      t.extend(mesh.b[i]);
      t.extend(mesh.c[i]);
      const Eigen::Array3i lo = CellOf(t.min()), hi = CellOf(t.max());
      for (int x = lo[0]; x <= hi[0]; ++x) {
        for (int y = lo[1]; y <= hi[1]; ++y) {
          for (int z = lo[2]; z <= hi[2]; ++z) f(Index(x, y, z));
        }
      }
    };
    for (size_t i = 0; i < n; ++i)
      each_cell(i, [&](size_t c) { ++count[c + 1]; });
    for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    start_ = count;
    ids_.resize(count.back());
    for (size_t i = 0; i < n; ++i) {
      each_cell(i, [&](size_t c) { ids_[count[c]++] = static_cast<int>(i); });
    }
  }

  // min over the points of their distance to the mesh, exact when below
  // `cap`, otherwise some value ≥ cap.
  double MinDistance(const PointGroups& g, double cap) const {
    double best = cap;
    if (ids_.empty()) return best;
    for (size_t k = 0; k < g.centers.size(); ++k) {
      if (++query_ == 0) {  // The stamp wrapped: start it again.
        std::fill(stamp_.begin(), stamp_.end(), 0);
        query_ = 1;
      }
      const double reach = g.radii[k] + best;
      const Eigen::Vector3d lo_W = g.centers[k].array() - reach;
      const Eigen::Vector3d hi_W = g.centers[k].array() + reach;
      if ((lo_W.array() > box_.max().array()).any() ||
          (hi_W.array() < box_.min().array()).any()) {
        continue;
      }
      const Eigen::Array3i lo = CellOf(lo_W), hi = CellOf(hi_W);
      for (int x = lo[0]; x <= hi[0]; ++x) {
        for (int y = lo[1]; y <= hi[1]; ++y) {
          for (int z = lo[2]; z <= hi[2]; ++z) {
            const size_t c = Index(x, y, z);
            for (int e = start_[c]; e < start_[c + 1]; ++e) {
              const int i = ids_[e];
              if (stamp_[i] == query_) continue;
              stamp_[i] = query_;
              mesh_.LowerToTriangle(g, k, i, &best);
            }
          }
        }
      }
    }
    return best;
  }

 private:
  // The cell of p, clamped into the grid.
  Eigen::Array3i CellOf(const Eigen::Vector3d& p) const {
    Eigen::Array3i c;
    for (int d = 0; d < 3; ++d) {
      const double f = std::floor((p[d] - box_.min()[d]) / cell_);
      c[d] = static_cast<int>(std::clamp(f, 0.0, double(dims_[d] - 1)));
    }
    return c;
  }
  size_t Index(int x, int y, int z) const {
    return (size_t(z) * dims_[1] + y) * dims_[0] + x;
  }

  const BruteMesh& mesh_;
  Eigen::AlignedBox3d box_;
  double cell_ = 1.0;
  int dims_[3] = {0, 0, 0};
  std::vector<int> start_, ids_;
  mutable std::vector<unsigned> stamp_;
  mutable unsigned query_ = 0;
};

// min distance between two point sets, exact below `cap`.
inline double MinDistance(const PointGroups& x, const PointGroups& y,
                          double cap) {
  double best = cap;
  for (size_t gx = 0; gx < x.centers.size(); ++gx) {
    for (size_t gy = 0; gy < y.centers.size(); ++gy) {
      if ((x.centers[gx] - y.centers[gy]).norm() - x.radii[gx] - y.radii[gy] >=
          best) {
        continue;
      }
      for (size_t i = x.begin(gx); i < x.end(gx); ++i) {
        for (size_t j = y.begin(gy); j < y.end(gy); ++j) {
          best = std::min(best, (x.points[i] - y.points[j]).norm());
        }
      }
    }
  }
  return best;
}

// Distance from p to an obstacle of the scene (boxes, cylinders, meshes).
class BruteObstacle {
 public:
  explicit BruteObstacle(const Obstacle& o)
      : o_(o),
        mesh_(o.shape == Obstacle::Shape::kMesh ? o.mesh_W : TriangleMesh()) {}

  double Distance(const Eigen::Vector3d& p) const {
    if (o_.shape == Obstacle::Shape::kMesh) return mesh_.Distance(p);
    const Eigen::Vector3d p_O = o_.X_WO.inverse() * p;
    return o_.shape == Obstacle::Shape::kBox
               ? PointBoxDistance(p_O, 0.5 * o_.box_size)
               : PointCylinderDistance(p_O, o_.cylinder_radius,
                                       0.5 * o_.cylinder_length);
  }

  double MinDistance(const PointGroups& g, double cap) const {
    if (o_.shape == Obstacle::Shape::kMesh) return mesh_.MinDistance(g, cap);
    const Eigen::Isometry3d X_OW = o_.X_WO.inverse();
    double best = cap;
    for (const Eigen::Vector3d& p : g.points) {
      const Eigen::Vector3d p_O = X_OW * p;
      const double d = o_.shape == Obstacle::Shape::kBox
                           ? PointBoxDistance(p_O, 0.5 * o_.box_size)
                           : PointCylinderDistance(p_O, o_.cylinder_radius,
                                                   0.5 * o_.cylinder_length);
      best = std::min(best, d);
    }
    return best;
  }

 private:
  Obstacle o_;
  BruteMesh mesh_;
};

}  // namespace tendril::planner::brute
