#include "tendril/geometry/cross_section.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include "tendril/model/vertex_welder.h"

namespace tendril::planner {
namespace {

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

void CheckPlane(const SectionPlane& plane) {
  if (!plane.origin_W.allFinite() || !plane.x_W.allFinite() ||
      !plane.z_W.allFinite() || !plane.normal_W.allFinite()) {
    throw std::invalid_argument("CrossSectionMesh::Compute: plane not finite");
  }
  if (plane.normal_W.squaredNorm() == 0.0) {
    throw std::invalid_argument("CrossSectionMesh::Compute: zero normal");
  }
}

// Triangles per leaf of the cross-section tree.
constexpr int kTreeLeafSize = 8;

}  // namespace

CrossSectionMesh::CrossSectionMesh(const TriangleMesh& mesh_W,
                                   const CrossSectionRequest& request) {
  if (!(request.weld_tolerance >= 0.0) ||
      !std::isfinite(request.weld_tolerance)) {
    throw std::invalid_argument(
        "CrossSectionMesh: weld_tolerance must be finite and >= 0");
  }
  const int nv = mesh_W.num_vertices();
  if (mesh_W.visible.size() != mesh_W.vertices.size()) {
    throw std::invalid_argument(
        "CrossSectionMesh: mesh has " + std::to_string(nv) + " vertices but " +
        std::to_string(mesh_W.visible.size()) + " visibility flags");
  }
  for (int i = 0; i < nv; ++i) {
    if (!AllFinite(mesh_W.vertices[i])) {
      throw std::invalid_argument("CrossSectionMesh: vertex " +
                                  std::to_string(i) + " is not finite");
    }
  }
  positions_.assign(mesh_W.vertices.begin(), mesh_W.vertices.end());
  rep_ = WeldVertices(mesh_W.vertices, request.weld_tolerance);
  for (int i = 0; i < nv; ++i) {
    if (rep_[i] == i) welded_.push_back(i);
  }
  UpdateVisibility(mesh_W.visible);

  // Kept triangles: mapped to representatives, degenerate and repeated ones
  // dropped (a repeated triangle would let a chain turn back on itself); of
  // repeated ones the first is kept. Grouped by their smallest
  // representative (a counting sort, O(V + T)), so that repeats meet in a
  // group of the vertex's few triangles.
  const int nt_in = mesh_W.num_triangles();
  HugePageVector<std::array<int, 3>> keys(nt_in);
  HugePageVector<int> group_begin(nv + 1, 0);
  HugePageVector<std::uint8_t> keep(nt_in, 0);
  for (int t = 0; t < nt_in; ++t) {
    const Eigen::Vector3i& tri = mesh_W.triangles[t];
    std::array<int, 3>& r = keys[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= nv) {
        throw std::invalid_argument("CrossSectionMesh: triangle " +
                                    std::to_string(t) + " has vertex index " +
                                    std::to_string(tri[k]) + " out of range");
      }
      r[k] = rep_[tri[k]];
    }
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
    if (r[0] > r[1]) std::swap(r[0], r[1]);
    if (r[1] > r[2]) std::swap(r[1], r[2]);
    if (r[0] > r[1]) std::swap(r[0], r[1]);
    keep[t] = 1;
    ++group_begin[r[0] + 1];
  }
  for (int v = 0; v < nv; ++v) group_begin[v + 1] += group_begin[v];
  HugePageVector<int> group(group_begin[nv]);
  {
    HugePageVector<int> fill(group_begin.begin(), group_begin.end() - 1);
    for (int t = 0; t < nt_in; ++t) {
      if (keep[t]) group[fill[keys[t][0]]++] = t;
    }
  }
  for (int v = 0; v < nv; ++v) {
    // In triangle order: a triangle repeats one before it in its group.
    const int b = group_begin[v], e = group_begin[v + 1];
    if (e - b < 2) continue;
    std::sort(group.begin() + b, group.begin() + e, [&](int x, int y) {
      return keys[x] != keys[y] ? keys[x] < keys[y] : x < y;
    });
    for (int i = b + 1; i < e; ++i) {
      if (keys[group[i]] == keys[group[i - 1]]) keep[group[i]] = 0;
    }
  }
  tri_vertices_.reserve(group.size());
  for (int t = 0; t < nt_in; ++t) {  // The mesh's triangle order.
    if (!keep[t]) continue;
    const Eigen::Vector3i& tri = mesh_W.triangles[t];
    tri_vertices_.emplace_back(rep_[tri[0]], rep_[tri[1]], rep_[tri[2]]);
  }
  const int nt = static_cast<int>(tri_vertices_.size());

  // Unique edges, numbered by (smaller, larger) representative, and the
  // edge → triangle adjacency (CSR, triangles increasing): corners grouped
  // by their edge's smaller end (a counting sort), each group sorted by the
  // other end.
  struct Corner {
    int b;
    int tri;
    int slot;
  };
  HugePageVector<int> corner_begin(nv + 1, 0);
  for (int t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      ++corner_begin[std::min(tri_vertices_[t][k],
                              tri_vertices_[t][(k + 1) % 3]) +
                     1];
    }
  }
  for (int v = 0; v < nv; ++v) corner_begin[v + 1] += corner_begin[v];
  HugePageVector<Corner> corners(corner_begin[nv]);
  {
    HugePageVector<int> fill(corner_begin.begin(), corner_begin.end() - 1);
    for (int t = 0; t < nt; ++t) {
      for (int k = 0; k < 3; ++k) {
        const int a = tri_vertices_[t][k];
        const int b = tri_vertices_[t][(k + 1) % 3];
        corners[fill[std::min(a, b)]++] = {std::max(a, b), t, k};
      }
    }
  }
  tri_edges_.assign(nt, Eigen::Vector3i::Constant(-1));
  edge_tris_.reserve(corners.size());
  edge_vertices_.reserve(corners.size() / 2 + 1);
  edge_tri_begin_.reserve(corners.size() / 2 + 2);
  for (int a = 0; a < nv; ++a) {
    const int b0 = corner_begin[a], b1 = corner_begin[a + 1];
    // Filled in triangle order: a stable sort by the far end keeps it.
    // The groups are a vertex's few edges: insertion sort (stable).
    for (int i = b0 + 1; i < b1; ++i) {
      const Corner c = corners[i];
      int j = i;
      for (; j > b0 && corners[j - 1].b > c.b; --j) corners[j] = corners[j - 1];
      corners[j] = c;
    }
    for (int i = b0; i < b1; ++i) {
      if (i == b0 || corners[i].b != corners[i - 1].b) {
        edge_vertices_.emplace_back(a, corners[i].b);
        edge_tri_begin_.push_back(static_cast<int>(edge_tris_.size()));
      }
      tri_edges_[corners[i].tri][corners[i].slot] =
          static_cast<int>(edge_vertices_.size()) - 1;
      edge_tris_.push_back(corners[i].tri);
    }
  }
  edge_tri_begin_.push_back(static_cast<int>(edge_tris_.size()));
  BuildTree();
}

void CrossSectionMesh::UpdateVisibility(
    const std::vector<std::uint8_t>& visible) {
  if (visible.size() != positions_.size()) {
    throw std::invalid_argument("CrossSectionMesh::UpdateVisibility: " +
                                std::to_string(visible.size()) + " flags for " +
                                std::to_string(positions_.size()) +
                                " vertices");
  }
  rep_visible_.assign(positions_.size(), 0);
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (visible[i]) rep_visible_[rep_[i]] = 1;
  }
}

int CrossSectionMesh::num_boundary_edges() const {
  int count = 0;
  for (int e = 0; e < num_edges(); ++e) {
    if (edge_tri_begin_[e + 1] - edge_tri_begin_[e] == 1) ++count;
  }
  return count;
}

CrossSection CrossSectionMesh::ComputeByScan(const SectionPlane& plane) const {
  CheckPlane(plane);
  const Eigen::Vector3d& n = plane.normal_W;
  const Eigen::Vector3d& o = plane.origin_W;
  // Every triangle tested, in increasing id: the tree's reference.
  std::vector<int> crossed;
  for (int t = 0; t < num_triangles(); ++t) {
    const Eigen::Vector3i& tv = tri_vertices_[t];
    const bool s0 = n.dot(positions_[tv[0]] - o) >= 0.0;
    const bool s1 = n.dot(positions_[tv[1]] - o) >= 0.0;
    const bool s2 = n.dot(positions_[tv[2]] - o) >= 0.0;
    if (s0 != s1 || s1 != s2) crossed.push_back(t);
  }
  return CutCrossed(plane, crossed);
}

void CrossSectionMesh::BuildTree() {
  const int nt = num_triangles();
  tree_.clear();
  tree_order_.resize(nt);
  if (nt == 0) return;
  // The triangles in the Z order of their centroids (a Morton code of 10
  // bits per axis over the centroids' box, radix sorted in O(T)); a node
  // halves its range of that order, so nodes are compact in space. The
  // tree's shape only decides which boxes a plane visits, never the answer
  // (CrossedTriangles tests every triangle of the boxes it visits).
  HugePageVector<Eigen::Vector3d> centroids(nt);
  Eigen::AlignedBox3d all;
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3i& tv = tri_vertices_[t];
    centroids[t] =
        (positions_[tv[0]] + positions_[tv[1]] + positions_[tv[2]]) / 3.0;
    all.extend(centroids[t]);
  }
  const Eigen::Vector3d extent = all.sizes().cwiseMax(1e-300);
  auto spread = [](std::uint32_t x) {  // 10 bits to every third of 30.
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
  };
  HugePageVector<std::uint32_t> code(nt);
  for (int t = 0; t < nt; ++t) {
    std::uint32_t q[3];
    for (int k = 0; k < 3; ++k) {
      const double u = (centroids[t][k] - all.min()[k]) / extent[k];
      q[k] = static_cast<std::uint32_t>(std::clamp(u, 0.0, 1.0) * 1023.0);
    }
    code[t] = spread(q[0]) | (spread(q[1]) << 1) | (spread(q[2]) << 2);
  }
  // LSD radix sort of the ids by code, 3 passes of 10 bits (stable).
  HugePageVector<int> order(nt), next(nt);
  for (int t = 0; t < nt; ++t) order[t] = t;
  for (int shift = 0; shift < 30; shift += 10) {
    std::array<int, 1025> count{};
    for (int t = 0; t < nt; ++t) ++count[((code[t] >> shift) & 0x3ff) + 1];
    for (int b = 0; b < 1024; ++b) count[b + 1] += count[b];
    for (int i = 0; i < nt; ++i) {
      const int t = order[i];
      next[count[(code[t] >> shift) & 0x3ff]++] = t;
    }
    order.swap(next);
  }
  tree_order_ = std::move(order);
  tree_.reserve(2 * (nt / kTreeLeafSize + 1));
  tree_.push_back(
      {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0, nt, -1});
  std::vector<int> pending = {0};
  while (!pending.empty()) {
    const int ni = pending.back();
    pending.pop_back();
    const int begin = tree_[ni].begin, end = tree_[ni].end;
    if (end - begin <= kTreeLeafSize) continue;
    const int mid = begin + (end - begin) / 2;
    const int left = static_cast<int>(tree_.size());
    tree_[ni].left = left;
    tree_.push_back(
        {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), begin, mid, -1});
    tree_.push_back(
        {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), mid, end, -1});
    pending.push_back(left + 1);
    pending.push_back(left);
  }
  // Bottom up (children come after their parent): a leaf's box holds its
  // triangles' vertices, a node's the union of its children's, which is
  // the box of all its vertices (min and max are exact).
  HugePageVector<Eigen::AlignedBox3d> boxes(tree_.size());
  for (int ni = static_cast<int>(tree_.size()) - 1; ni >= 0; --ni) {
    TreeNode& node = tree_[ni];
    Eigen::AlignedBox3d& box = boxes[ni];
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const Eigen::Vector3i& tv = tri_vertices_[tree_order_[i]];
        for (int k = 0; k < 3; ++k) box.extend(positions_[tv[k]]);
      }
    } else {
      box = boxes[node.left];
      box.extend(boxes[node.left + 1]);
    }
    node.center = box.center();
    node.half = 0.5 * box.sizes();
  }
}

std::vector<int> CrossSectionMesh::CrossedTriangles(
    const Eigen::Vector3d& n, const Eigen::Vector3d& o) const {
  std::vector<int> crossed;
  if (tree_.empty()) return crossed;
  const Eigen::Vector3d abs_n = n.cwiseAbs();
  const double n1 = abs_n.sum();
  const double o_max = o.cwiseAbs().maxCoeff();
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const TreeNode& node = tree_[stack.back()];
    stack.pop_back();
    // Every vertex in the box has n·(p − o) within dc ± r; a box wholly on
    // one side by more than a rounding margin (far above the error of the
    // per-vertex dot products) holds no crossed triangle.
    const Eigen::Vector3d rel = node.center - o;
    const double dc = n.dot(rel);
    const double r = abs_n.dot(node.half);
    const double margin =
        1e-9 * n1 *
        (rel.cwiseAbs().maxCoeff() + node.half.maxCoeff() + o_max + 1e-300);
    if (dc - r > margin || dc + r < -margin) continue;
    if (node.left >= 0) {
      stack.push_back(node.left + 1);
      stack.push_back(node.left);
      continue;
    }
    for (int i = node.begin; i < node.end; ++i) {
      const int t = tree_order_[i];
      const Eigen::Vector3i& tv = tri_vertices_[t];
      const bool s0 = n.dot(positions_[tv[0]] - o) >= 0.0;
      const bool s1 = n.dot(positions_[tv[1]] - o) >= 0.0;
      const bool s2 = n.dot(positions_[tv[2]] - o) >= 0.0;
      if (s0 != s1 || s1 != s2) crossed.push_back(t);
    }
  }
  std::sort(crossed.begin(), crossed.end());
  return crossed;
}

CrossSection CrossSectionMesh::Compute(const SectionPlane& plane) const {
  CheckPlane(plane);
  return CutCrossed(plane, CrossedTriangles(plane.normal_W, plane.origin_W));
}

CrossSection CrossSectionMesh::CutCrossed(
    const SectionPlane& plane, const std::vector<int>& crossed) const {
  const Eigen::Vector3d& n = plane.normal_W;
  const Eigen::Vector3d& o = plane.origin_W;
  // Signed distance (scaled by |n|) of a representative; 0 counts as
  // positive (the symbolic perturbation), as in the crossing tests.
  auto dist = [&](int v) { return n.dot(positions_[v] - o); };

  // Each crossed triangle is known by its position in `crossed`, with its
  // two cut edges.
  const int num_crossed = static_cast<int>(crossed.size());
  std::vector<Eigen::Vector2i> cut(num_crossed);
  std::vector<std::uint8_t> used(num_crossed, 0);
  for (int li = 0; li < num_crossed; ++li) {
    const int t = crossed[li];
    const Eigen::Vector3i& tv = tri_vertices_[t];
    const bool s0 = dist(tv[0]) >= 0.0, s1 = dist(tv[1]) >= 0.0,
               s2 = dist(tv[2]) >= 0.0;
    int m = 0;
    if (s0 != s1) cut[li][m++] = tri_edges_[t][0];
    if (s1 != s2) cut[li][m++] = tri_edges_[t][1];
    if (s2 != s0) cut[li][m++] = tri_edges_[t][2];
  }
  // Triangle id → its position in `crossed`: a per-thread table over every
  // kept triangle, only grown, its entries for the crossed triangles set
  // here (O(k) a call, not O(T); a binary search of `crossed` at every
  // step of the walks was a tenth of a plan's time at 297k triangles). Only
  // crossed triangles are ever looked up (a triangle on a cut edge has ends
  // on both sides, so it is crossed), so entries left by other calls are
  // never read. Same positions, so the same chains.
  thread_local std::vector<int> local_of;
  if (local_of.size() < tri_vertices_.size()) {
    local_of.resize(tri_vertices_.size(), -1);
  }
  for (int li = 0; li < num_crossed; ++li) local_of[crossed[li]] = li;
  auto local = [&](int t) { return local_of[t]; };

  auto degree = [&](int e) {
    return edge_tri_begin_[e + 1] - edge_tri_begin_[e];
  };
  // A crossed, not yet chained triangle at edge e (as a position in
  // `crossed`), or −1.
  auto unused_tri_at = [&](int e) {
    for (int i = edge_tri_begin_[e]; i < edge_tri_begin_[e + 1]; ++i) {
      const int li = local(edge_tris_[i]);
      if (li >= 0 && !used[li]) return li;
    }
    return -1;
  };
  // Walks from edge `start` through crossed triangle `li` until a dead end
  // or back at `start`; returns the cut edges visited (start first) and
  // whether closed.
  auto walk = [&](int start, int li, std::vector<int>* nodes) {
    nodes->assign(1, start);
    int e = start;
    while (li >= 0) {
      used[li] = 1;
      e = cut[li][0] == e ? cut[li][1] : cut[li][0];
      if (e == start) return true;
      nodes->push_back(e);
      li = unused_tri_at(e);
    }
    return false;
  };

  std::vector<std::pair<std::vector<int>, bool>> chains;
  std::vector<int> forward, backward;
  auto trace = [&](int start, int li) {
    if (walk(start, li, &forward)) {
      chains.emplace_back(forward, true);
      return;
    }
    // Open: extend backwards from the start, where a chain begun mid-way
    // (or at a non-manifold edge) may continue.
    for (int lb = unused_tri_at(start); lb >= 0; lb = unused_tri_at(start)) {
      if (walk(start, lb, &backward)) {
        chains.emplace_back(backward, true);  // A separate loop.
        continue;
      }
      std::reverse(backward.begin(), backward.end());
      backward.insert(backward.end(), forward.begin() + 1, forward.end());
      forward.swap(backward);
      break;
    }
    chains.emplace_back(forward, false);
  };
  // Chain ends first (odd degree: open or non-manifold edges), then loops.
  for (int li = 0; li < num_crossed; ++li) {
    for (int k = 0; k < 2; ++k) {
      if (!used[li] && degree(cut[li][k]) % 2 == 1) trace(cut[li][k], li);
    }
  }
  for (int li = 0; li < num_crossed; ++li) {
    if (!used[li]) trace(cut[li][0], li);
  }

  CrossSection result;
  const double n_norm = n.norm();
  for (auto& [nodes, closed_walk] : chains) {
    CrossSectionPolyline poly;
    poly.closed = closed_walk;
    int last_vertex = -1;  // Mesh vertex of the previous cut, if on one.
    for (int e : nodes) {
      const int a = edge_vertices_[e][0];
      const int b = edge_vertices_[e][1];
      const double da = dist(a), db = dist(b);
      CrossSectionVertex cv;
      // Only a positive end can be at distance 0, so at most one is.
      const int on = da == 0.0 ? a : (db == 0.0 ? b : -1);
      if (on >= 0) {
        if (on == last_vertex) continue;
        cv.vertex_a = cv.vertex_b = on;
        cv.t = 0.0;
        cv.p_W = positions_[on];
        cv.visible = rep_visible_[on];
      } else {
        cv.vertex_a = a;
        cv.vertex_b = b;
        cv.t = da / (da - db);
        cv.p_W = positions_[a] + cv.t * (positions_[b] - positions_[a]);
        cv.visible = rep_visible_[a] && rep_visible_[b];
      }
      last_vertex = on;
      const Eigen::Vector3d r = cv.p_W - o;
      cv.x = r.dot(plane.x_W);
      cv.z = r.dot(plane.z_W);
      poly.vertices.push_back(cv);
    }
    auto& vs = poly.vertices;
    if (poly.closed && vs.size() > 1 && vs.front().on_mesh_vertex() &&
        vs.back().on_mesh_vertex() &&
        vs.front().vertex_a == vs.back().vertex_a) {
      vs.pop_back();
    }
    if (vs.size() < 2) continue;             // The plane only touches a vertex.
    if (vs.size() < 3) poly.closed = false;  // A sliver along one edge.

    // Orientation: turning sense about the vertex centroid (for a loop, twice
    // its signed area) must be positive about normal_W.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : vs) c += v.p_W;
    c /= static_cast<double>(vs.size());
    double turning = 0.0;
    const int m = poly.num_segments();
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector3d& p = vs[j].p_W;
      const Eigen::Vector3d& q = vs[(j + 1) % vs.size()].p_W;
      turning += ((p - c).cross(q - c)).dot(n) / n_norm;
    }
    if (turning < 0.0) {
      std::reverse(vs.begin(), vs.end());
      // Keep the loop's start vertex first.
      if (poly.closed) std::rotate(vs.begin(), vs.end() - 1, vs.end());
    }
    result.polylines.push_back(std::move(poly));
  }
  return result;
}

CrossSection ComputeCrossSection(const TriangleMesh& mesh_W,
                                 const SectionPlane& plane,
                                 const CrossSectionRequest& request) {
  return CrossSectionMesh(mesh_W, request).Compute(plane);
}

PolylinePoint ClosestPointOnPolyline(const CrossSectionPolyline& polyline,
                                     const Eigen::Vector3d& p_W) {
  const int n = polyline.num_vertices();
  if (n == 0) {
    throw std::invalid_argument("ClosestPointOnPolyline: empty polyline");
  }
  const auto& vs = polyline.vertices;
  PolylinePoint best;
  if (n == 1) {
    best.segment = 0;
    best.p_W = vs[0].p_W;
    best.distance = (best.p_W - p_W).norm();
    return best;
  }
  double best_d2 = std::numeric_limits<double>::infinity();
  const int m = polyline.num_segments();
  for (int j = 0; j < m; ++j) {
    const Eigen::Vector3d& a = vs[j].p_W;
    const Eigen::Vector3d ab = vs[(j + 1) % n].p_W - a;
    const double len2 = ab.squaredNorm();
    const double u =
        len2 > 0.0 ? std::clamp((p_W - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = a + u * ab;
    const double d2 = (q - p_W).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.segment = j;
      best.u = u;
      best.p_W = q;
    }
  }
  // The end of a segment is the start of the next one, if there is one.
  if (best.u == 1.0 && (polyline.closed || best.segment + 1 < m)) {
    best.segment = (best.segment + 1) % n;
    best.u = 0.0;
  }
  best.parameter = best.segment + best.u;
  best.distance = std::sqrt(best_d2);
  if (polyline.closed) {
    best.next_vertex = (best.segment + 1) % n;
  } else {
    best.next_vertex = best.u < 1.0 ? best.segment + 1 : -1;
  }
  return best;
}

std::vector<int> VerticesAhead(const CrossSectionPolyline& polyline,
                               const PolylinePoint& from) {
  const int n = polyline.num_vertices();
  if (from.segment < 0 || from.segment >= n) {
    throw std::invalid_argument(
        "VerticesAhead: segment " + std::to_string(from.segment) +
        " is not a vertex of a polyline of " + std::to_string(n));
  }
  std::vector<int> ahead;
  if (polyline.closed) {
    for (int i = 1; i < n; ++i) ahead.push_back((from.segment + i) % n);
  } else if (from.next_vertex >= 0) {
    for (int i = from.next_vertex; i < n; ++i) ahead.push_back(i);
  }
  return ahead;
}

PolylineSelection SelectWrappedPolyline(
    const CrossSection& section, const Eigen::Vector3d& p_W,
    const PolylineSelectionRequest& request) {
  PolylineSelection best;
  double best_extent = -1.0;
  for (int i = 0; i < static_cast<int>(section.polylines.size()); ++i) {
    const CrossSectionPolyline& poly = section.polylines[i];
    if (poly.vertices.empty()) continue;
    const PolylinePoint closest = ClosestPointOnPolyline(poly, p_W);
    Eigen::Vector3d lo = poly.vertices[0].p_W, hi = lo;
    for (const auto& v : poly.vertices) {
      lo = lo.cwiseMin(v.p_W);
      hi = hi.cwiseMax(v.p_W);
    }
    const double extent = (hi - lo).norm();
    bool better = best.index < 0;
    if (!better) {
      const double gap = closest.distance - best.closest.distance;
      better = gap < -request.tie_tolerance ||
               (std::abs(gap) <= request.tie_tolerance && extent > best_extent);
    }
    if (better) {
      best.index = i;
      best.closest = closest;
      best_extent = extent;
    }
  }
  return best;
}

}  // namespace tendril::planner
