#include "tendril/perception/mesh_offset.h"

#include <vector>

namespace tendril::perception {

planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin) {
  return OffsetAlongVertexNormals(mesh, margin, margin);
}

planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin, double frontier_margin) {
  planner::TriangleMesh out = mesh;
  if (margin == 0.0 && frontier_margin == 0.0) return out;
  const bool flags = mesh.visible.size() == mesh.vertices.size();
  std::vector<Eigen::Vector3d> normals(out.vertices.size(),
                                       Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& t : out.triangles) {
    const Eigen::Vector3d n =
        (out.vertices[t[1]] - out.vertices[t[0]])
            .cross(out.vertices[t[2]] - out.vertices[t[0]]);  // 2 x area.
    for (int j = 0; j < 3; ++j) normals[t[j]] += n;
  }
  for (size_t v = 0; v < out.vertices.size(); ++v) {
    const double len = normals[v].norm();
    const double m = flags && !mesh.visible[v] ? frontier_margin : margin;
    if (len > 0.0) out.vertices[v] += m / len * normals[v];
  }
  return out;
}

}  // namespace tendril::perception
