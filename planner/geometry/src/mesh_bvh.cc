#include "mesh_bvh.h"

#include <fcl/math/bv/OBB.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>

#include "tendril/geometry/segment_distance.h"

namespace tendril::planner {

namespace {

// Triangles' vertex moments, for the OBB fit of a set of them.
struct Moments {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();    // Σ v.
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  // Σ v vᵀ.
  double count = 0.0;
};

// Orthonormal OBB axes (columns) of the vertices with these moments: the
// eigenvectors of their covariance, largest variance first; any orthonormal
// frame is valid (the extents are measured in it), so degenerate sets get
// the identity.
Eigen::Matrix3d FitAxes(const Moments& m) {
  const Eigen::Vector3d mean = m.sum / m.count;
  const Eigen::Matrix3d cov = m.outer / m.count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (eig.info() == Eigen::Success && eig.eigenvectors().allFinite()) {
    // Eigen sorts eigenvalues in increasing order.
    Eigen::Vector3d x = eig.eigenvectors().col(2);
    Eigen::Vector3d y = eig.eigenvectors().col(1);
    if (x.norm() > 0.5) {
      x.normalize();
      y -= y.dot(x) * x;
      if (y.norm() > 0.5) {
        y.normalize();
        R.col(0) = x;
        R.col(1) = y;
        R.col(2) = x.cross(y);
      }
    }
  }
  return R;
}

}  // namespace

MeshBvh::MeshBvh(const TriangleMesh& mesh_W, Hierarchy hierarchy) {
  FillTriangles(mesh_W);
  order_.clear();
  if (hierarchy == Hierarchy::kFclObb) {
    BuildFclTree(mesh_W);
  } else {
    BuildMedianTree();
  }
  FinishTree(mesh_W);
}

void MeshBvh::FillTriangles(const TriangleMesh& mesh_W) {
  if (mesh_W.triangles.empty()) {
    throw std::invalid_argument("MeshBvh: the mesh has no triangles");
  }
  const int nv = mesh_W.num_vertices();
  const int nt = mesh_W.num_triangles();
  // Filled one by one (resize() would first zero the whole array).
  triangles_.reserve(nt);
  for (int i = 0; i < nt; ++i) {
    const Eigen::Vector3i& t = mesh_W.triangles[i];
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= nv) {
        throw std::invalid_argument("MeshBvh: triangle vertex index " +
                                    std::to_string(t[k]) + " out of range");
      }
    }
    Triangle& tri = triangles_.emplace_back();
    tri.a = mesh_W.vertices[t[0]];
    tri.b = mesh_W.vertices[t[1]];
    tri.c = mesh_W.vertices[t[2]];
    const Eigen::Vector3d n = (tri.b - tri.a).cross(tri.c - tri.a);
    const double len = n.norm();
    tri.n = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
    tri.center = (tri.a + tri.b + tri.c) / 3.0;
    const double rho = std::sqrt(std::max(
        {(tri.a - tri.center).squaredNorm(), (tri.b - tri.center).squaredNorm(),
         (tri.c - tri.center).squaredNorm()}));
    // Widened far above rounding, so that the ball surely holds the corners.
    tri.ball_radius =
        rho * (1.0 + 1e-9) + 1e-12 * (1.0 + tri.center.cwiseAbs().maxCoeff());
  }
}

void MeshBvh::FinishTree(const TriangleMesh& mesh_W) {
  // Leaves renumbered in left-first depth-first order, their triangles
  // listed in that order in order_: a triangle's rank is its place there.
  std::vector<int> leaf_triangles;  // As the build left them.
  leaf_triangles.swap(order_);
  order_.reserve(triangles_.size());
  rank_of_triangle_.assign(triangles_.size(), -1);
  leaf_of_triangle_.assign(triangles_.size(), -1);
  parent_.assign(nodes_.size(), -1);
  std::vector<int> pending = {0};
  while (!pending.empty()) {
    const int ni = pending.back();
    Node& node = nodes_[ni];
    pending.pop_back();
    if (node.child < 0) {
      const int begin = -node.child - 1;
      node.child = -static_cast<int>(order_.size()) - 1;
      for (int k = begin; k < begin + node.count; ++k) {
        rank_of_triangle_[leaf_triangles[k]] = static_cast<int>(order_.size());
        leaf_of_triangle_[leaf_triangles[k]] = ni;
        order_.push_back(leaf_triangles[k]);
      }
    } else {
      parent_[node.child] = parent_[node.child + 1] = ni;
      pending.push_back(node.child + 1);
      pending.push_back(node.child);
    }
  }
  bounds_W_.setEmpty();
  for (const Eigen::Vector3d& v : mesh_W.vertices) bounds_W_.extend(v);
}

void MeshBvh::BuildFclTree(const TriangleMesh& mesh_W) {
  std::vector<fcl::Vector3d> vertices(mesh_W.vertices.begin(),
                                      mesh_W.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh_W.triangles.size());
  for (const Eigen::Vector3i& t : mesh_W.triangles) {
    triangles.emplace_back(t[0], t[1], t[2]);
  }
  fcl::BVHModel<fcl::OBBd> model;
  if (model.beginModel(static_cast<int>(triangles.size()),
                       mesh_W.num_vertices()) != fcl::BVH_OK ||
      model.addSubModel(vertices, triangles) != fcl::BVH_OK ||
      model.endModel() != fcl::BVH_OK) {
    throw std::invalid_argument("MeshBvh: FCL could not build the hierarchy");
  }
  // Leaves name the triangle by its index in tri_indices, which FCL keeps in
  // input order.
  order_.clear();
  nodes_.resize(model.getNumBVs());
  for (int i = 0; i < model.getNumBVs(); ++i) {
    const fcl::BVNode<fcl::OBBd>& bv = model.getBV(i);
    Node& node = nodes_[i];
    node.R_WB = bv.bv.axis;
    node.center_W = bv.bv.To;
    node.half_extents = bv.bv.extent;
    node.radius = node.half_extents.norm();
    if (bv.isLeaf()) {
      node.child = -static_cast<int>(order_.size()) - 1;
      node.count = 1;
      order_.push_back(bv.primitiveId());
    } else {
      node.child = bv.leftChild();
      if (bv.rightChild() != node.child + 1) {
        throw std::logic_error("MeshBvh: unexpected FCL node layout");
      }
    }
  }
}

void MeshBvh::BuildMedianTree() {
  std::vector<int> ids(triangles_.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  nodes_.clear();
  nodes_.reserve(2 * (ids.size() / kLeafTriangles + 1));
  nodes_.emplace_back();
  BuildMedianSubtree(ids, 0);
}

void MeshBvh::BuildMedianSubtree(const std::vector<int>& ids, int root) {
  const int nt = static_cast<int>(ids.size());
  // Per triangle, what the median split moves: its key (its centroid × 3 on
  // the current split axis) and its id. Sixteen bytes rather than the
  // corners: the passes over a node's triangles read the corners from
  // triangles_ by id (a node's triangles are near each other in the mesh,
  // so mostly in cache), and std::nth_element, whose steps depend only on
  // the comparisons, permutes these records exactly as it would permute the
  // corners, so sums are taken in the same order and the tree is the same
  // bit for bit.
  struct Item {
    Item() {}  // Not zeroed: every field is written before use.
    double key;
    int triangle;
  };
  std::vector<Item, HugePageAllocator<Item>> items(nt);
  for (int i = 0; i < nt; ++i) items[i].triangle = ids[i];
  const Triangle* const tris = triangles_.data();
  // (node, begin, end): the node holds items[begin, end).
  struct Range {
    int node, begin, end;
  };
  std::vector<Range> pending = {{root, 0, nt}};
  pending.reserve(64);
  while (!pending.empty()) {
    const Range r = pending.back();
    pending.pop_back();
    double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0,
           szz = 0;
    for (int i = r.begin; i < r.end; ++i) {
      const Triangle& t = tris[items[i].triangle];
      for (const Eigen::Vector3d* pv : {&t.a, &t.b, &t.c}) {
        const Eigen::Vector3d& v = *pv;
        sx += v.x();
        sy += v.y();
        sz += v.z();
        sxx += v.x() * v.x();
        sxy += v.x() * v.y();
        sxz += v.x() * v.z();
        syy += v.y() * v.y();
        syz += v.y() * v.z();
        szz += v.z() * v.z();
      }
    }
    Moments m;
    m.sum << sx, sy, sz;
    m.outer << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
    m.count = 3.0 * (r.end - r.begin);
    const Eigen::Matrix3d R = FitAxes(m);
    // Extents: every vertex projected on the axes.
    // In the same pass, the split key of every triangle: its centroid (×3)
    // on the axis of largest variance (unused at a leaf).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
    double scale = 0.0;
    const Eigen::Matrix3d R_BW = R.transpose();
    const Eigen::Vector3d axis = R.col(0);
    const bool leaf = r.end - r.begin <= kLeafTriangles;
    for (int i = r.begin; i < r.end; ++i) {
      Item& item = items[i];
      const Triangle& t = tris[item.triangle];
      for (const Eigen::Vector3d* pv : {&t.a, &t.b, &t.c}) {
        const Eigen::Vector3d& v = *pv;
        const Eigen::Vector3d p = R_BW * v;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        scale = std::max(scale, v.cwiseAbs().maxCoeff());
      }
      if (!leaf) item.key = axis.dot(t.a + t.b + t.c);
    }
    Node& node = nodes_[r.node];
    node.R_WB = R;
    node.center_W = R * (0.5 * (lo + hi));
    // Widened far above the rounding of the projections and of the centre's
    // round trip, so that the box surely holds every vertex.
    node.half_extents = (0.5 * (hi - lo)).array() + 1e-12 * (1.0 + scale);
    node.radius = node.half_extents.norm();
    if (leaf) {
      node.child = -static_cast<int>(order_.size()) - 1;
      node.count = r.end - r.begin;
      for (int i = r.begin; i < r.end; ++i) {
        order_.push_back(items[i].triangle);
      }
      continue;
    }
    // Split at the median of the centroids along the axis of largest
    // variance (balanced: depth about log2(T / leaf size), O(T log T)).
    const int mid = r.begin + (r.end - r.begin) / 2;
    std::nth_element(items.begin() + r.begin, items.begin() + mid,
                     items.begin() + r.end, [](const Item& x, const Item& y) {
                       // x.key != y.key ? x.key < y.key : x.triangle <
                       // y.triangle, without branches (the same answer for
                       // every pair, NaN keys included).
                       return (x.key < y.key) |
                              ((x.key == y.key) & (x.triangle < y.triangle));
                     });
    const int child = static_cast<int>(nodes_.size());
    node.child = child;  // `node` is not used after the next line.
    nodes_.emplace_back();
    nodes_.emplace_back();
    pending.push_back({child + 1, mid, r.end});
    pending.push_back({child, r.begin, mid});
  }
}

namespace {

// An OBB (axes from the points' covariance, extents from every point)
// holding `points`, widened far above rounding.
void FitBox(const std::vector<Eigen::Vector3d>& points, Eigen::Matrix3d* R,
            Eigen::Vector3d* center, Eigen::Vector3d* half) {
  Moments m;
  for (const Eigen::Vector3d& v : points) {
    m.sum += v;
    m.outer += v * v.transpose();
  }
  m.count = static_cast<double>(points.size());
  *R = FitAxes(m);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  double scale = 0.0;
  for (const Eigen::Vector3d& v : points) {
    const Eigen::Vector3d p = R->transpose() * v;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    scale = std::max(scale, v.cwiseAbs().maxCoeff());
  }
  *center = *R * (0.5 * (lo + hi));
  *half = (0.5 * (hi - lo)).array() + 1e-12 * (1.0 + scale);
}

bool KeyLess(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
}

}  // namespace

MeshBvh::MeshBvh(const TriangleMesh& mesh_W, const MeshBvh* previous,
                 const UpdateRequest& request) {
  if (!(request.cell_size > 0.0) || !std::isfinite(request.cell_size)) {
    throw std::invalid_argument("MeshBvh: cell_size must be positive");
  }
  FillTriangles(mesh_W);
  cell_size_ = request.cell_size;
  const int nt = num_triangles();
  // Triangles by cell (then id): cells in key order, ids increasing.
  std::vector<std::pair<Eigen::Vector3i, int>> keyed(nt);
  for (int t = 0; t < nt; ++t) {
    const Eigen::Vector3d c = triangles_[t].center / cell_size_;
    // A cell index must be an int (and a corner a number).
    if (!(c.cwiseAbs().maxCoeff() < 1e9)) {
      throw std::invalid_argument(
          "MeshBvh: triangle " + std::to_string(t) +
          " has a corner that is not finite or is too far for the cells");
    }
    keyed[t] = {Eigen::Vector3i(static_cast<int>(std::floor(c.x())),
                                static_cast<int>(std::floor(c.y())),
                                static_cast<int>(std::floor(c.z()))),
                t};
  }
  std::sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) {
    if (a.first != b.first) return KeyLess(a.first, b.first);
    return a.second < b.second;
  });
  cell_triangles_.resize(nt);
  for (int k = 0; k < nt; ++k) {
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      Cell cell;
      cell.key = keyed[k].first;
      cell.tri_begin = k;
      cells_.push_back(cell);
    }
    cell_triangles_[k] = keyed[k].second;
    cells_.back().tri_end = k + 1;
  }
  const int nc = num_cells();
  // The cell of `previous` each cell keeps (-1: built here): the same key
  // and the same triangles, corner for corner.
  std::vector<int> kept(nc, -1);
  const bool comparable = previous != nullptr &&
                          previous->cell_size_ == cell_size_ &&
                          !previous->cells_.empty();
  if (comparable) {
    const std::vector<Cell>& old = previous->cells_;
    std::size_t j = 0;
    for (int c = 0; c < nc; ++c) {
      const Cell& cell = cells_[c];
      while (j < old.size() && KeyLess(old[j].key, cell.key)) ++j;
      if (j == old.size() || old[j].key != cell.key) continue;
      const Cell& o = old[j];
      if (o.tri_end - o.tri_begin != cell.tri_end - cell.tri_begin) continue;
      bool same = true;
      for (int k = 0; same && k < cell.tri_end - cell.tri_begin; ++k) {
        const Triangle& a = triangles_[cell_triangles_[cell.tri_begin + k]];
        const Triangle& b =
            previous->triangles_[previous->cell_triangles_[o.tri_begin + k]];
        same = a.a == b.a && a.b == b.b && a.c == b.c;
      }
      if (same) kept[c] = static_cast<int>(j);
    }
  }
  // Each cell's root box, for the tree over the cells: the kept root's, or
  // one fitted to the cell's corners.
  std::vector<Eigen::Matrix3d> cell_R(nc);
  std::vector<Eigen::Vector3d> cell_center(nc), cell_half(nc);
  std::vector<Eigen::Vector3d> points;
  for (int c = 0; c < nc; ++c) {
    if (kept[c] >= 0) {
      const Node& root = previous->nodes_[previous->cells_[kept[c]].root];
      cell_R[c] = root.R_WB;
      cell_center[c] = root.center_W;
      cell_half[c] = root.half_extents;
      continue;
    }
    points.clear();
    for (int k = cells_[c].tri_begin; k < cells_[c].tri_end; ++k) {
      const Triangle& t = triangles_[cell_triangles_[k]];
      points.push_back(t.a);
      points.push_back(t.b);
      points.push_back(t.c);
    }
    FitBox(points, &cell_R[c], &cell_center[c], &cell_half[c]);
  }
  // The tree over the cells, top down: median split of the cells' centres
  // along the axis of largest variance; a node's box holds its cells' root
  // boxes (all 8 corners of each), so it holds their triangles.
  nodes_.clear();
  nodes_.reserve(2 * (triangles_.size() / kLeafTriangles + nc + 1));
  nodes_.emplace_back();
  order_.clear();
  std::vector<int> cell_order(nc);
  for (int c = 0; c < nc; ++c) cell_order[c] = c;
  struct Range {
    int node, begin, end;
  };
  std::vector<Range> pending = {{0, 0, nc}};
  std::vector<int> ids;
  while (!pending.empty()) {
    const Range r = pending.back();
    pending.pop_back();
    if (r.end - r.begin == 1) {
      const int c = cell_order[r.begin];
      Cell& cell = cells_[c];
      cell.root = r.node;
      cell.block_begin = static_cast<int>(nodes_.size());
      if (kept[c] < 0) {
        ids.assign(cell_triangles_.begin() + cell.tri_begin,
                   cell_triangles_.begin() + cell.tri_end);
        BuildMedianSubtree(ids, r.node);
      } else {
        // The kept subtree: its nodes copied as one block (children keep
        // their offsets), its leaves' triangles renumbered (the k-th of the
        // old cell is the k-th of this one).
        const Cell& o = previous->cells_[kept[c]];
        const int shift = cell.block_begin - o.block_begin;
        auto renumber = [&](Node n) {
          if (n.child >= 0) {
            n.child += shift;
          } else {
            const int first = -n.child - 1;
            n.child = -static_cast<int>(order_.size()) - 1;
            for (int k = first; k < first + n.count; ++k) {
              const int old_id = previous->order_[k];
              const auto at = std::lower_bound(
                  previous->cell_triangles_.begin() + o.tri_begin,
                  previous->cell_triangles_.begin() + o.tri_end, old_id);
              const int place = static_cast<int>(
                  at - (previous->cell_triangles_.begin() + o.tri_begin));
              order_.push_back(cell_triangles_[cell.tri_begin + place]);
            }
          }
          return n;
        };
        nodes_[r.node] = renumber(previous->nodes_[o.root]);
        for (int k = o.block_begin; k < o.block_end; ++k) {
          nodes_.push_back(renumber(previous->nodes_[k]));
        }
        ++reused_cells_;
      }
      cell.block_end = static_cast<int>(nodes_.size());
      continue;
    }
    points.clear();
    for (int k = r.begin; k < r.end; ++k) {
      const int c = cell_order[k];
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d s((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1,
                                (corner & 4) ? 1 : -1);
        points.push_back(cell_center[c] +
                         cell_R[c] * s.cwiseProduct(cell_half[c]));
      }
    }
    Node& node = nodes_[r.node];
    FitBox(points, &node.R_WB, &node.center_W, &node.half_extents);
    node.radius = node.half_extents.norm();
    const Eigen::Vector3d axis = node.R_WB.col(0);
    const int mid = r.begin + (r.end - r.begin) / 2;
    std::nth_element(cell_order.begin() + r.begin, cell_order.begin() + mid,
                     cell_order.begin() + r.end, [&](int x, int y) {
                       const double kx = axis.dot(cell_center[x]);
                       const double ky = axis.dot(cell_center[y]);
                       return kx != ky ? kx < ky : x < y;
                     });
    const int child = static_cast<int>(nodes_.size());
    node.child = child;  // `node` is not used after the next line.
    node.count = 0;
    nodes_.emplace_back();
    nodes_.emplace_back();
    pending.push_back({child + 1, mid, r.end});
    pending.push_back({child, r.begin, mid});
  }
  FinishTree(mesh_W);
}

const std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>& MeshBvh::model() const {
  std::call_once(model_once_, [this]() {
    std::vector<fcl::Vector3d> vertices;
    std::vector<fcl::Triangle> triangles;
    vertices.reserve(3 * triangles_.size());
    triangles.reserve(triangles_.size());
    for (const Triangle& t : triangles_) {
      const int first = static_cast<int>(vertices.size());
      vertices.push_back(t.a);
      vertices.push_back(t.b);
      vertices.push_back(t.c);
      triangles.emplace_back(first, first + 1, first + 2);
    }
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    model->beginModel(static_cast<int>(triangles.size()),
                      static_cast<int>(vertices.size()));
    model->addSubModel(vertices, triangles);
    model->endModel();
    model->computeLocalAABB();
    model_ = std::move(model);
  });
  return model_;
}

bool MeshBvh::CapsuleMayOverlap(const Node& node, const Eigen::Vector3d& p0_W,
                                const Eigen::Vector3d& p1_W, double radius) {
  const Eigen::Vector3d a = node.R_WB.transpose() * (p0_W - node.center_W);
  const Eigen::Vector3d b = node.R_WB.transpose() * (p1_W - node.center_W);
  return CapsuleMayOverlapBox(a, b, node.half_extents, radius);
}

bool MeshBvh::CapsuleMayOverlapBox(const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& e, double radius) {
  const Eigen::Vector3d m = 0.5 * (a + b);
  const Eigen::Vector3d u = 0.5 * (b - a);
  // The capsule's projection on any axis is the segment's widened by r.
  for (int k = 0; k < 3; ++k) {
    if (std::abs(m[k]) > e[k] + std::abs(u[k]) + radius) return false;
  }
  const Eigen::Vector3d au = u.cwiseAbs();
  // Axes u × x̂, u × ŷ, u × ẑ, on which the segment projects to one point.
  if (std::abs(m.y() * u.z() - m.z() * u.y()) >
      e.y() * au.z() + e.z() * au.y() +
          radius * std::sqrt(u.y() * u.y() + u.z() * u.z())) {
    return false;
  }
  if (std::abs(m.z() * u.x() - m.x() * u.z()) >
      e.x() * au.z() + e.z() * au.x() +
          radius * std::sqrt(u.x() * u.x() + u.z() * u.z())) {
    return false;
  }
  if (std::abs(m.x() * u.y() - m.y() * u.x()) >
      e.x() * au.y() + e.y() * au.x() +
          radius * std::sqrt(u.x() * u.x() + u.y() * u.y())) {
    return false;
  }
  return true;
}

double MeshBvh::TriangleDistance(int index, const Eigen::Vector3d& p0_W,
                                 const Eigen::Vector3d& p1_W, double beyond,
                                 Eigen::Vector3d* p_W,
                                 Eigen::Vector3d* q_W) const {
  const Triangle& t = triangles_[index];
  // The chord far from the triangle's ball.
  const Eigen::Vector3d d = p1_W - p0_W;
  const double dd = d.squaredNorm();
  const double s =
      dd > 0.0 ? std::clamp((t.center - p0_W).dot(d) / dd, 0.0, 1.0) : 0.0;
  if ((p0_W + s * d - t.center).norm() - t.ball_radius >= beyond) {
    return std::numeric_limits<double>::infinity();
  }
  // Both ends far on one side of the plane: the plane distance bounds it.
  const double da = t.n.dot(p0_W - t.a);
  const double db = t.n.dot(p1_W - t.a);
  if ((da >= beyond && db >= beyond) || (da <= -beyond && db <= -beyond)) {
    if (t.n.squaredNorm() > 0.0) {
      return std::numeric_limits<double>::infinity();
    }
  }
  const ClosestPoints cp = SegmentTriangleClosest(p0_W, p1_W, t.a, t.b, t.c);
  if (p_W != nullptr) *p_W = cp.p;
  if (q_W != nullptr) *q_W = cp.q;
  return cp.distance;
}

PieceHit MeshBvh::FindWithin(ArcCover* cover, const std::vector<int>& tops,
                             double radius, double leaf_sagitta,
                             MeshBvhScratch* scratch) const {
  auto& stack = scratch->stack;
  stack.clear();
  for (auto it = tops.rbegin(); it != tops.rend(); ++it) {
    stack.emplace_back(*it, 0);
  }
  while (!stack.empty()) {
    const auto [pi, ni] = stack.back();
    stack.pop_back();
    const ArcCover::Piece& piece = cover->piece(pi);
    const double h = piece.sagitta;
    const double r_out = radius + h;
    const Node& node = nodes_[ni];
    if (!CapsuleMayOverlap(node, piece.p0_W, piece.p1_W, r_out)) continue;
    if (node.child < 0) {
      const int begin = -node.child - 1;
      for (int k = begin; k < begin + node.count; ++k) {
        Eigen::Vector3d p;
        const double d = TriangleDistance(order_[k], piece.p0_W, piece.p1_W,
                                          r_out, &p, nullptr);
        if (d >= r_out) continue;
        if (d < radius - h || h <= leaf_sagitta) {
          return {pi, piece.ChordFraction(p)};
        }
        // Undecided: the halves test the whole leaf again.
        const int c = cover->Split(pi);  // Invalidates `piece`.
        stack.emplace_back(c + 1, ni);
        stack.emplace_back(c, ni);
        break;
      }
    } else if (piece.bounding_radius > node.radius && piece.length() > 1e-6) {
      const int c = cover->Split(pi);
      stack.emplace_back(c + 1, ni);
      stack.emplace_back(c, ni);
    } else {
      stack.emplace_back(pi, node.child + 1);
      stack.emplace_back(pi, node.child);
    }
  }
  return {};
}

void MeshBvh::CollectNear(ArcCover* cover, const std::vector<int>& tops,
                          double radius, double leaf_sagitta,
                          double leaf_length, MeshBvhScratch* scratch,
                          std::vector<NearRecord>* records,
                          bool branch_and_bound) const {
  auto& stack = scratch->stack;
  auto& record_of_piece = scratch->record_of_piece;
  stack.clear();
  record_of_piece.assign(cover->num_pieces(), -1);
  // A non-leaf piece this traversal split into two leaves (its slot in
  // record_of_piece, which only leaves use otherwise).
  constexpr int kSplitIntoLeaves = -3;
  // The nearest triangle of the last leaf piece settled: pieces are settled
  // in order along the arc, so it is near the next one's and bounds its
  // search from the start.
  int hint = -1;
  auto is_leaf = [&](const ArcCover::Piece& p) {
    return p.sagitta <= leaf_sagitta && p.length() <= leaf_length;
  };
  // Splits piece `pi`, pushes its children with node `ni`, and marks it
  // when both are leaves.
  auto split = [&](int pi, int ni) {
    const int c = cover->Split(pi);
    stack.emplace_back(c + 1, ni);
    stack.emplace_back(c, ni);
    if (branch_and_bound && is_leaf(cover->piece(c)) &&
        is_leaf(cover->piece(c + 1))) {
      if (static_cast<int>(record_of_piece.size()) <= pi) {
        record_of_piece.resize(cover->num_pieces(), -1);
      }
      record_of_piece[pi] = kSplitIntoLeaves;
    }
  };
  for (auto it = tops.rbegin(); it != tops.rend(); ++it) {
    stack.emplace_back(*it, 0);
  }
  while (!stack.empty()) {
    const auto [pi, ni] = stack.back();
    stack.pop_back();
    const ArcCover::Piece& piece = cover->piece(pi);
    const double h = piece.sagitta;
    const double r_out = radius + h;
    const Node& node = nodes_[ni];
    const bool leaf = is_leaf(piece);
    if (branch_and_bound && !leaf &&
        pi < static_cast<int>(record_of_piece.size()) &&
        record_of_piece[pi] == kSplitIntoLeaves) {
      // Split here into two leaf pieces, whose first visit settled them: the
      // piece's other nodes can add nothing.
      continue;
    }
    if (branch_and_bound && leaf) {
      // The first visit of a leaf piece settles it: one search from the
      // root over every triangle (any node it meets later adds nothing).
      if (static_cast<int>(record_of_piece.size()) <= pi) {
        record_of_piece.resize(cover->num_pieces(), -1);
      }
      if (record_of_piece[pi] != -1) continue;
      NearRecord near;
      if (NearestTriangle(piece.p0_W, piece.p1_W, r_out, hint, scratch,
                          &near)) {
        near.piece = pi;
        hint = near.triangle;
        record_of_piece[pi] = static_cast<int>(records->size());
        records->push_back(near);
      } else {
        record_of_piece[pi] = -2;
      }
      continue;
    }
    // Without branch and bound (the reference), every node in reach.
    const double reach = r_out;
    // The chord in the node's box frame, for both tests.
    const Eigen::Vector3d a =
        node.R_WB.transpose() * (piece.p0_W - node.center_W);
    const Eigen::Vector3d b =
        node.R_WB.transpose() * (piece.p1_W - node.center_W);
    if (!CapsuleMayOverlapBox(a, b, node.half_extents, reach)) continue;
    if (branch_and_bound && node.child >= 0) {
      // The exact chord–OBB distance bounds every triangle below the node;
      // on a smooth surface it prunes the many nodes just out of reach that
      // the separating axes cannot. A piece that may still split must keep
      // every node where a piece of its sub-arc could find a triangle: such
      // a piece (sagitta h_c ≤ h) records only triangles within r + h_c of
      // its chord, so within r + 2h_c of the arc and r + 3h of this chord.
      if (SegmentBoxClosest(a, b, node.half_extents).distance >
          (radius + 3.0 * h) * (1.0 + 1e-9)) {
        continue;
      }
    }
    if (node.child < 0) {
      const int begin = -node.child - 1;
      for (int k = begin; k < begin + node.count; ++k) {
        const int tri = order_[k];
        Eigen::Vector3d p, q;
        const double d =
            TriangleDistance(tri, piece.p0_W, piece.p1_W, reach, &p, &q);
        if (d >= r_out) continue;
        if (!leaf) {
          split(pi, ni);  // The halves test the whole leaf again.
          break;
        }
        if (static_cast<int>(record_of_piece.size()) <= pi) {
          record_of_piece.resize(cover->num_pieces(), -1);
        }
        int& slot = record_of_piece[pi];
        if (slot < 0) {
          slot = static_cast<int>(records->size());
          records->push_back({pi, tri, d, p, q, k});
        } else {
          NearRecord& best = (*records)[slot];
          // Ties go to the lower rank, whatever order the traversal met
          // them in.
          if (d < best.distance || (d == best.distance && k < best.rank)) {
            best = {pi, tri, d, p, q, k};
          }
        }
      }
    } else if (!leaf && piece.bounding_radius > node.radius) {
      split(pi, ni);
    } else {
      stack.emplace_back(pi, node.child + 1);
      stack.emplace_back(pi, node.child);
    }
  }
}

bool MeshBvh::NearestTriangle(const Eigen::Vector3d& p0_W,
                              const Eigen::Vector3d& p1_W, double reach,
                              int hint, MeshBvhScratch* scratch,
                              NearRecord* nearest) const {
  // Lower bound of every triangle below node `ni`: the exact chord–OBB
  // distance (after the cheaper separating-axis test, both conservative).
  auto bound = [&](int ni, double limit) {
    const Node& node = nodes_[ni];
    const Eigen::Vector3d a = node.R_WB.transpose() * (p0_W - node.center_W);
    const Eigen::Vector3d b = node.R_WB.transpose() * (p1_W - node.center_W);
    if (!CapsuleMayOverlapBox(a, b, node.half_extents, limit)) {
      return std::numeric_limits<double>::infinity();
    }
    return SegmentBoxClosest(a, b, node.half_extents).distance;
  };
  auto& heap = scratch->heap;
  heap.clear();
  const auto later = [](const std::pair<double, int>& x,
                        const std::pair<double, int>& y) {
    return x.first > y.first;
  };
  // Nodes and triangles up to `limit` may hold the answer: reach (with a
  // relative margin far above rounding) until one is found, then the
  // nearest distance so far, so that exact ties stay in and go to the
  // lowest rank. The absolute margin keeps ties at distance 0 (a chord
  // through the surface) in too, where the tests' "≥ limit" would not be
  // conservative.
  constexpr double kTieMargin = 1e-12;
  double limit = reach * (1.0 + 1e-9);
  bool found = false;
  auto consider = [&](int tri, int rank) {
    Eigen::Vector3d p, q;
    const double d = TriangleDistance(tri, p0_W, p1_W, limit, &p, &q);
    if (d >= reach) return;
    if (!found || d < nearest->distance ||
        (d == nearest->distance && rank < nearest->rank)) {
      *nearest = {-1, tri, d, p, q, rank};
      found = true;
      limit = std::min(limit, d * (1.0 + 1e-9) + kTieMargin);
    }
  };
  // A candidate known beforehand only tightens the bound: the search below
  // still meets every triangle as near, and ties still go by rank.
  if (hint >= 0 && leaf_of_triangle_[hint] >= 0) {
    // Bottom up from the hint: the other triangles of its leaf, then, at
    // every ancestor, the child off the path. Every other node of the tree
    // lies below exactly one of those, so the search is as complete as one
    // from the root, and the answer (the nearest, ties to the lowest rank)
    // does not depend on the order the triangles are met in; but it skips
    // the bounds of the path's nodes, which near the root all hold the
    // chord, and starts where the answer most likely is.
    consider(hint, rank_of_triangle_[hint]);
    int ni = leaf_of_triangle_[hint];
    const Node& leaf = nodes_[ni];
    const int begin = -leaf.child - 1;
    for (int k = begin; k < begin + leaf.count; ++k) {
      if (order_[k] != hint) consider(order_[k], k);
    }
    for (int up = parent_[ni]; up >= 0; ni = up, up = parent_[up]) {
      const int first = nodes_[up].child;
      const int other = ni == first ? first + 1 : first;
      const double lower = bound(other, limit);
      if (lower <= limit) {
        heap.emplace_back(lower, other);
        std::push_heap(heap.begin(), heap.end(), later);
      }
    }
  } else {
    const double root = bound(0, limit);
    if (root <= limit) heap.emplace_back(root, 0);
  }
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [lower, ni] = heap.back();
    heap.pop_back();
    if (lower > limit) break;  // Every node left is farther still.
    const Node& node = nodes_[ni];
    if (node.child >= 0) {
      for (int c = node.child; c <= node.child + 1; ++c) {
        const double lc = bound(c, limit);
        if (lc <= limit) {
          heap.emplace_back(lc, c);
          std::push_heap(heap.begin(), heap.end(), later);
        }
      }
      continue;
    }
    const int begin = -node.child - 1;
    for (int k = begin; k < begin + node.count; ++k) {
      if (order_[k] != hint) consider(order_[k], k);
    }
  }
  return found;
}

Eigen::Vector3d MeshBvh::ClosestPointOnTriangle(
    int index, const Eigen::Vector3d& p_W) const {
  const Triangle& t = triangles_[index];
  return PointTriangleClosest(p_W, t.a, t.b, t.c);
}

}  // namespace tendril::planner
