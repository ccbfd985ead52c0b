#pragma once

// Small synthetic meshes for the feasibility tests.

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::planner::test {

// A geodesic sphere: an icosahedron subdivided `levels` times, vertices on
// the sphere of `radius` about `center` (so the mesh lies inside the ball).
inline TriangleMesh IcoSphere(const Eigen::Vector3d& center, double radius,
                              int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0},  {1, t, 0},   {-1, -t, 0},
                                    {1, -t, 0},  {0, -1, t},  {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t},  {t, 0, -1},
                                    {t, 0, 1},   {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {
      {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]);
      const int b = midpoint(tri[1], tri[2]);
      const int c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f = std::move(g);
  }
  TriangleMesh mesh;
  for (const auto& p : v) mesh.vertices.push_back(center + radius * p);
  mesh.triangles = f;
  mesh.SetAllVisible();
  return mesh;
}

// A flat open sheet z = 0, x ∈ [x0, x1], y ∈ [y0, y1], as nx × ny squares cut
// into two triangles each, then posed by X_WM.
inline TriangleMesh FlatGrid(
    double x0, double x1, double y0, double y1, int nx, int ny,
    const Eigen::Isometry3d& X_WM = Eigen::Isometry3d::Identity()) {
  TriangleMesh mesh;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      mesh.vertices.push_back(X_WM * Eigen::Vector3d(x0 + (x1 - x0) * i / nx,
                                                     y0 + (y1 - y0) * j / ny,
                                                     0.0));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      mesh.triangles.push_back({a, a + 1, a + nx + 2});
      mesh.triangles.push_back({a, a + nx + 2, a + nx + 1});
    }
  }
  mesh.SetAllVisible();
  return mesh;
}

}  // namespace tendril::planner::test
