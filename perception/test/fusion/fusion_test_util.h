// Helpers shared by the fusion tests: brute-force geometry written here,
// independent of the code under test.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::perception::fusion::testing {

// Exact distance from p to triangle abc (closest point by regions).
inline double PointTriangleDistance(const Eigen::Vector3d& p,
                                    const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    return (p - (a + d1 / (d1 - d3) * ab)).norm();
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    return (p - (a + d2 / (d2 - d6) * ac)).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Brute force: distance from p to the nearest triangle of the mesh.
inline double PointMeshDistance(const planner::TriangleMesh& m,
                                const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& t : m.triangles) {
    best = std::min(best,
                    PointTriangleDistance(p, m.vertices[t[0]], m.vertices[t[1]],
                                          m.vertices[t[2]]));
  }
  return best;
}

// True when every undirected edge of the triangles is used by exactly two
// triangles, once in each direction (closed and consistently oriented).
inline bool IsWatertight(const planner::TriangleMesh& m, int* bad = nullptr) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  int wrong = 0;
  for (const auto& [e, count] : directed) {
    const auto back = directed.find({e.second, e.first});
    if (count != 1 || back == directed.end() || back->second != 1) ++wrong;
  }
  if (bad != nullptr) *bad = wrong;
  return wrong == 0 && !m.triangles.empty();
}

// Signed volume enclosed by the triangles (divergence theorem).
inline double EnclosedVolume(const planner::TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  }
  return v;
}

}  // namespace tendril::perception::fusion::testing
