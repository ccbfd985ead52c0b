#include "tendril/geometry/surface_normals.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "tendril/model/vertex_welder.h"

namespace tendril::planner {

SurfaceNormals::SurfaceNormals(const TriangleMesh& mesh_W,
                               double weld_tolerance) {
  // The cross-sections' welding, so both agree on which vertices are one.
  rep_ = WeldVertices(mesh_W.vertices, weld_tolerance);
  Build(mesh_W);
}

SurfaceNormals::SurfaceNormals(const TriangleMesh& mesh_W,
                               std::vector<int> representatives)
    : rep_(std::move(representatives)) {
  const int nv = mesh_W.num_vertices();
  if (static_cast<int>(rep_.size()) != nv) {
    throw std::invalid_argument(
        "SurfaceNormals: " + std::to_string(rep_.size()) +
        " representatives for " + std::to_string(nv) + " vertices");
  }
  for (int v = 0; v < nv; ++v) {
    if (rep_[v] < 0 || rep_[v] >= nv) {
      throw std::invalid_argument("SurfaceNormals: representative " +
                                  std::to_string(rep_[v]) + " of vertex " +
                                  std::to_string(v) + " is not a vertex id");
    }
  }
  Build(mesh_W);
}

void SurfaceNormals::Build(const TriangleMesh& mesh_W) {
  const int nv = mesh_W.num_vertices();
  normals_.reserve(mesh_W.triangles.size());
  // A triangle is listed once per welded corner (twice-welded corners of a
  // degenerate one count once), in triangle order.
  auto corners = [&](int t, auto&& visit) {
    const Eigen::Vector3i& tri = mesh_W.triangles[t];
    for (int c = 0; c < 3; ++c) {
      const int r = rep_[tri[c]];
      bool repeated = false;
      for (int e = 0; e < c; ++e) repeated = repeated || rep_[tri[e]] == r;
      if (!repeated) visit(r);
    }
  };
  begin_.assign(nv + 1, 0);
  for (int t = 0; t < mesh_W.num_triangles(); ++t) {
    const Eigen::Vector3i& tri = mesh_W.triangles[t];
    const Eigen::Vector3d n =
        (mesh_W.vertices[tri[1]] - mesh_W.vertices[tri[0]])
            .cross(mesh_W.vertices[tri[2]] - mesh_W.vertices[tri[0]]);
    const double len = n.norm();
    normals_.push_back(len > 0.0 ? Eigen::Vector3d(n / len)
                                 : Eigen::Vector3d::Zero());
    corners(t, [&](int r) { ++begin_[r + 1]; });
  }
  for (int v = 0; v < nv; ++v) begin_[v + 1] += begin_[v];
  triangles_.resize(begin_[nv]);
  std::vector<int> fill(begin_.begin(), begin_.end() - 1);
  for (int t = 0; t < mesh_W.num_triangles(); ++t) {
    corners(t, [&](int r) { triangles_[fill[r]++] = t; });
  }
}

Eigen::Vector3d SurfaceNormals::Normal(int a, int b,
                                       const Eigen::Vector3d& toward) const {
  if (a < 0 || b < 0 || a >= static_cast<int>(rep_.size()) ||
      b >= static_cast<int>(rep_.size())) {
    return toward;
  }
  const int* ta = triangles_.data() + begin_[rep_[a]];
  const int* ta_end = triangles_.data() + begin_[rep_[a] + 1];
  const int* tb = triangles_.data() + begin_[rep_[b]];
  const int* tb_end = triangles_.data() + begin_[rep_[b] + 1];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const int* it = ta; it != ta_end; ++it) {
    const int t = *it;
    // On an edge only the triangles holding both ends count.
    if (rep_[a] != rep_[b] && std::find(tb, tb_end, t) == tb_end) {
      continue;
    }
    const Eigen::Vector3d& n = normals_[t];
    sum += n.dot(toward) >= 0.0 ? n : Eigen::Vector3d(-n);
  }
  const double len = sum.norm();
  return len > 1e-12 ? Eigen::Vector3d(sum / len) : toward;
}

}  // namespace tendril::planner
