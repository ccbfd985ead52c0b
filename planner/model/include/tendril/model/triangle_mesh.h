#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace tendril::planner {

/// An indexed triangle mesh with a per-vertex visibility flag.
///
/// Vertices are in whatever frame the owner says (scene meshes are in W).
/// A mesh need not be closed or manifold.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  /// visible[v] != 0 when vertex v has been seen; same size as vertices.
  std::vector<std::uint8_t> visible;

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }
  /// Marks every vertex visible.
  void SetAllVisible() { visible.assign(vertices.size(), 1); }
};

}  // namespace tendril::planner
