#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {

/// Unoriented triangle normals around each mesh edge and vertex, for asking
/// "which way does the surface face here" at a cross-section vertex.
///
/// Vertices within weld_tolerance (duplicates of a file's split normals) are
/// one vertex, identified by their smallest id, welded by the same
/// WeldVertices and default tolerance as CrossSectionMesh, so the ids a
/// CrossSectionVertex reports are the ones this knows.
/// The mesh may be open and inconsistently wound: a normal is only ever
/// oriented toward a caller-given direction, never by inside/outside.
class SurfaceNormals {
 public:
  /// Precomputes vertex → triangle adjacency of mesh_W (expected O(V + T)).
  explicit SurfaceNormals(const TriangleMesh& mesh_W,
                          double weld_tolerance = 1e-9);

  /// The same, with the welding already done: `representatives` as
  /// WeldVertices gives it for mesh_W (e.g. CrossSectionMesh's
  /// representatives() of the same mesh), which saves welding twice.
  /// Throws std::invalid_argument when its size is not the vertex count or
  /// an entry is not a vertex id.
  SurfaceNormals(const TriangleMesh& mesh_W, std::vector<int> representatives);

  /// The unit surface normal at the mesh edge (a, b) (a == b: at vertex a),
  /// averaged over the triangles there after flipping each toward `toward`;
  /// `toward` itself when no non-degenerate triangle is found.
  Eigen::Vector3d Normal(int a, int b, const Eigen::Vector3d& toward) const;

 private:
  void Build(const TriangleMesh& mesh_W);

  std::vector<int> rep_;  // Vertex id → welded id.
  // Welded id → its triangles (CSR: triangles_[begin_[v], begin_[v + 1])).
  std::vector<int> begin_;
  std::vector<int> triangles_;
  std::vector<Eigen::Vector3d> normals_;  // Per triangle, unit or zero.
};

}  // namespace tendril::planner
