#include "tendril/perception/mesh_offset.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "tendril/model/kinematics.h"

namespace tendril::perception {

planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin) {
  return OffsetAlongVertexNormals(mesh, MeshMargins{margin, margin, 0.0});
}

namespace {

// For each vertex: true when its visibility is `kind` (0: not visible, 1:
// visible) and it lies within `radius` of a vertex of the other kind that
// `others` marks (every vertex of the other kind when `others` is empty);
// all vertices of `kind` when radius is infinite.
std::vector<char> NearOtherKind(const planner::TriangleMesh& mesh, int kind,
                                double radius,
                                const std::vector<char>& others = {}) {
  const size_t n = mesh.vertices.size();
  std::vector<char> out(n, 0);
  if (mesh.visible.size() != n) return out;
  auto is_kind = [&](size_t v) {
    return (mesh.visible[v] != 0) == (kind != 0);
  };
  if (!std::isfinite(radius)) {
    for (size_t v = 0; v < n; ++v) out[v] = is_kind(v);
    return out;
  }
  if (!(radius > 0.0)) return out;
  auto key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const std::int64_t x = std::int64_t(std::floor(p.x() / radius)) + dx;
    const std::int64_t y = std::int64_t(std::floor(p.y() / radius)) + dy;
    const std::int64_t z = std::int64_t(std::floor(p.z() / radius)) + dz;
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::unordered_multimap<std::int64_t, int> grid;
  for (size_t v = 0; v < n; ++v) {
    if (is_kind(v) || (!others.empty() && !others[v])) continue;
    grid.emplace(key(mesh.vertices[v], 0, 0, 0), int(v));
  }
  if (grid.empty()) return out;
  for (size_t v = 0; v < n; ++v) {
    if (!is_kind(v)) continue;
    const Eigen::Vector3d& p = mesh.vertices[v];
    for (int c = 0; c < 27 && !out[v]; ++c) {
      const auto range =
          grid.equal_range(key(p, c % 3 - 1, c / 3 % 3 - 1, c / 9 - 1));
      for (auto it = range.first; it != range.second; ++it) {
        if ((mesh.vertices[it->second] - p).norm() <= radius) {
          out[v] = 1;
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace

planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, const MeshMargins& margins,
    const std::vector<FreeBall>& proven_free) {
  planner::TriangleMesh out = mesh;
  const double margin = margins.surface;
  const double frontier_margin = margins.frontier;
  if (margin == 0.0 && frontier_margin == 0.0) return out;
  // Unseen vertices beside a measured surface get the frontier margin, and
  // so do the observed vertices beside those (MeshMargins::observed_border).
  std::vector<char> frontier = NearOtherKind(mesh, 0, margins.frontier_radius);
  if (margins.observed_border > 0.0 && frontier_margin > margin) {
    const std::vector<char> border =
        NearOtherKind(mesh, 1, margins.observed_border, frontier);
    for (size_t v = 0; v < border.size(); ++v) frontier[v] |= border[v];
  }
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
    const double m = frontier[v] ? frontier_margin : margin;
    if (len > 0.0) out.vertices[v] += m / len * normals[v];
  }
  if (proven_free.empty()) return out;
  // Unseen vertices inside proven-free space go out to its surface.
  Eigen::AlignedBox3d bounds;
  bounds.setEmpty();
  for (const FreeBall& b : proven_free) {
    bounds.extend(b.center - Eigen::Vector3d::Constant(b.radius));
    bounds.extend(b.center + Eigen::Vector3d::Constant(b.radius));
  }
  for (size_t v = 0; v < out.vertices.size(); ++v) {
    if (!flags || mesh.visible[v]) continue;
    Eigen::Vector3d& p = out.vertices[v];
    if (!bounds.contains(p)) continue;
    for (int pass = 0; pass < 2; ++pass) {
      for (const FreeBall& b : proven_free) {
        const Eigen::Vector3d d = p - b.center;
        const double r = d.norm();
        if (r < b.radius && r > 0.0) p = b.center + (b.radius / r) * d;
      }
    }
  }
  return out;
}

std::vector<FreeBall> ArmSolidBalls(const planner::ArmModel& arm,
                                    const planner::Configuration& C) {
  std::vector<FreeBall> balls;
  if (C.size() != arm.sections.size()) return balls;
  const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
  for (size_t k = 0; k < arm.sections.size(); ++k) {
    const double w = arm.sections[k].radius;
    const double s = C[k].length;
    const int n = std::max(1, int(std::ceil(s / (0.5 * w))));
    for (int i = 0; i <= n; ++i) {
      balls.push_back(
          {planner::BackbonePoint(frames, C, int(k), s * i / n), w});
    }
  }
  return balls;
}

}  // namespace tendril::perception
