#include "tendril/geometry/surface_normals.h"

#include <algorithm>

#include "tendril/model/vertex_welder.h"

namespace tendril::planner {

SurfaceNormals::SurfaceNormals(const TriangleMesh& mesh_W,
                               double weld_tolerance) {
  const int nv = mesh_W.num_vertices();
  // The cross-sections' welding, so both agree on which vertices are one.
  rep_ = WeldVertices(mesh_W.vertices, weld_tolerance);
  triangles_.resize(nv);
  normals_.reserve(mesh_W.triangles.size());
  for (int t = 0; t < mesh_W.num_triangles(); ++t) {
    const Eigen::Vector3i& tri = mesh_W.triangles[t];
    const Eigen::Vector3d n =
        (mesh_W.vertices[tri[1]] - mesh_W.vertices[tri[0]])
            .cross(mesh_W.vertices[tri[2]] - mesh_W.vertices[tri[0]]);
    const double len = n.norm();
    normals_.push_back(len > 0.0 ? Eigen::Vector3d(n / len)
                                 : Eigen::Vector3d::Zero());
    for (int c = 0; c < 3; ++c) {
      std::vector<int>& list = triangles_[rep_[tri[c]]];
      if (list.empty() || list.back() != t) list.push_back(t);
    }
  }
}

Eigen::Vector3d SurfaceNormals::Normal(int a, int b,
                                       const Eigen::Vector3d& toward) const {
  if (a < 0 || b < 0 || a >= static_cast<int>(rep_.size()) ||
      b >= static_cast<int>(rep_.size())) {
    return toward;
  }
  const std::vector<int>& ta = triangles_[rep_[a]];
  const std::vector<int>& tb = triangles_[rep_[b]];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int t : ta) {
    // On an edge only the triangles holding both ends count.
    if (rep_[a] != rep_[b] && std::find(tb.begin(), tb.end(), t) == tb.end()) {
      continue;
    }
    const Eigen::Vector3d& n = normals_[t];
    sum += n.dot(toward) >= 0.0 ? n : Eigen::Vector3d(-n);
  }
  const double len = sum.norm();
  return len > 1e-12 ? Eigen::Vector3d(sum / len) : toward;
}

}  // namespace tendril::planner
