#pragma once

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "arc_cover.h"
#include "tendril/geometry/huge_page_allocator.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {

/// Reusable work space of MeshBvh queries (one per thread).
struct MeshBvhScratch {
  std::vector<std::pair<int, int>> stack;  ///< (piece, node) pairs to visit.
  /// CollectNear: piece → record (≥ 0), not searched yet (−1), or searched
  /// with nothing in reach (−2).
  std::vector<int> record_of_piece;
  /// NearestTriangle: (lower bound, node) pairs, a min-heap.
  std::vector<std::pair<double, int>> heap;
};

/// A triangle mesh in W with an OBB hierarchy, queried against the chord
/// capsules of an ArcCover without going through fcl::collide.
///
/// The hierarchy is built here in O(T log T) (see Hierarchy::kMedianObb;
/// FCL's OBB tree, several times slower to build, stays available as the
/// reference), into compact arrays so that the traversal touches little
/// memory. A (piece, node) pair is pruned when the capsule of
/// radius r + h around the piece's chord misses the node's OBB (a separating
/// axis test on the OBB's 3 axes and the 3 axes chord × OBB axis: exact for
/// "disjoint", conservative otherwise); at a triangle the exact
/// segment–triangle distance d decides with the bounds of ArcCover:
/// d ≥ r + h is a miss, d < r − h a hit, anything between splits the piece.
class MeshBvh {
 public:
  /// How the hierarchy is built.
  enum class Hierarchy {
    /// Median split along the axis of largest variance, each node an OBB
    /// fitted to the covariance of its vertices (extents from every vertex),
    /// one triangle per leaf: O(T log T).
    kMedianObb,
    /// FCL's own OBB tree (the one its OBBRSS model builds): several times
    /// slower to build; kept as the reference the default is tested against.
    kFclObb,
  };

  /// Builds the hierarchy of `mesh_W`.
  ///
  /// Throws std::invalid_argument when the mesh has no triangles or a
  /// triangle indexes a missing vertex.
  explicit MeshBvh(const TriangleMesh& mesh_W,
                   Hierarchy hierarchy = Hierarchy::kMedianObb);
  /// Options of the incremental build; every field has a default.
  struct UpdateRequest {
    /// Edge of the world grid cells that group the triangles, metres.
    double cell_size = 0.02;
  };
  /// Builds the hierarchy of `mesh_W` (a changed version of the mesh
  /// `previous` was built from), rebuilding only what changed: triangles are
  /// grouped by the world grid cell of their centroid; a cell whose
  /// triangles are those of the same cell of `previous` (as many, with the
  /// same corners bit for bit in the same order) keeps its subtree, copied
  /// with its triangle ids renumbered; the other cells' subtrees are built
  /// as the median tree builds its nodes; a tree of OBBs over the cells'
  /// roots joins them. A `previous` built otherwise, or null, has no cells
  /// to give, so every cell is built. Answers as a fresh build does (every
  /// box holds its triangles); a contact's triangle may differ where two
  /// are exactly as near, since ties follow this tree's order.
  ///
  /// Throws as the other constructor, and std::invalid_argument when
  /// cell_size is not positive and finite, or a triangle has a corner that
  /// is not finite or lies 10^9 cells or more from the origin.
  MeshBvh(const TriangleMesh& mesh_W, const MeshBvh* previous,
          const UpdateRequest& request);
  /// Cells of an incremental build, and how many of them were kept from
  /// the previous one (0 and 0 for the other constructor).
  int num_cells() const { return static_cast<int>(cells_.size()); }
  int num_reused_cells() const { return reused_cells_; }

  /// FCL's OBBRSS model of the mesh's triangles (for fcl::collide /
  /// fcl::distance callers such as the benchmarks' baselines), built on the
  /// first call (thread-safe). No query of this class uses it.
  const std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>& model() const;

  int num_triangles() const { return static_cast<int>(triangles_.size()); }

  /// Whether some backbone point of the cover's `tops` lies closer than
  /// `radius` to a triangle, and which piece showed it.
  ///
  /// Returns "not found" when every point is at distance ≥ radius (exact up
  /// to rounding), otherwise a piece whose sub-arc has a point closer than
  /// radius + 2·leaf_sagitta (a piece with sagitta ≤ leaf_sagitta that is
  /// still undecided counts as a hit) and where along its chord the nearest
  /// triangle is. Splits pieces of `cover` as needed.
  PieceHit FindWithin(ArcCover* cover, const std::vector<int>& tops,
                      double radius, double leaf_sagitta,
                      MeshBvhScratch* scratch) const;

  /// One leaf piece near the mesh: its nearest triangle and closest points.
  struct NearRecord {
    int piece = -1;
    int triangle = -1;
    double distance = 0.0;  ///< Chord-to-triangle distance.
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< On the chord.
    Eigen::Vector3d q_W = Eigen::Vector3d::Zero();  ///< On the triangle.
    /// The triangle's place in the hierarchy's left-first depth-first order
    /// (leaf by leaf): of equally near triangles the first in that order is
    /// kept.
    int rank = -1;
  };

  /// Every leaf piece (sagitta ≤ leaf_sagitta and length ≤ leaf_length) of
  /// `tops` whose sub-arc may come closer than `radius` to the mesh (chord
  /// distance − sagitta < radius), with its nearest triangle.
  ///
  /// Complete: a leaf piece with a backbone point closer than radius is
  /// always listed. Records are appended to `records` in no order. Pieces
  /// are split down to leaves along the nodes in reach; a leaf piece, once
  /// reached, finds its nearest triangle in one best-first search from the
  /// root (nodes in order of their exact distance to the chord, stopping at
  /// the first farther than the nearest triangle so far), so its cost grows
  /// with the tree's depth, not with the triangles or nodes in reach.
  /// branch_and_bound = false visits every node in reach, in the
  /// hierarchy's order (the reference the bounded search is tested against;
  /// same records).
  void CollectNear(ArcCover* cover, const std::vector<int>& tops, double radius,
                   double leaf_sagitta, double leaf_length,
                   MeshBvhScratch* scratch, std::vector<NearRecord>* records,
                   bool branch_and_bound = true) const;

  /// The point of triangle `index` nearest to p_W.
  Eigen::Vector3d ClosestPointOnTriangle(int index,
                                         const Eigen::Vector3d& p_W) const;

  /// The unit normal of triangle `index` (orientation as in the mesh; zero
  /// for a degenerate triangle).
  const Eigen::Vector3d& TriangleNormal(int index) const {
    return triangles_[index].n;
  }

  /// A world AABB of the mesh.
  const Eigen::AlignedBox3d& bounds_W() const { return bounds_W_; }

 private:
  struct Node {
    // Not zeroed (the build writes every field): nodes are many.
    Node() {}
    Eigen::Matrix3d R_WB;      // OBB axes (columns) in W.
    Eigen::Vector3d center_W;  // OBB centre.
    Eigen::Vector3d half_extents;
    double radius = 0.0;  // |half_extents|.
    // ≥ 0: first child (the second is child + 1); < 0: a leaf holding the
    // `count` triangles order_[−child − 1, ...).
    int child = 0;
    int count = 0;
  };
  // Triangles per leaf of the median tree.
  static constexpr int kLeafTriangles = 4;
  struct Triangle {
    Eigen::Vector3d a, b, c;
    Eigen::Vector3d n;  // Unit normal, zero when degenerate.
    // A ball holding the triangle (centroid, widened radius): a lower bound
    // far cheaper than the exact distance.
    Eigen::Vector3d center;
    double ball_radius = 0.0;
  };

  void BuildFclTree(const TriangleMesh& mesh_W);
  void BuildMedianTree();
  // The median tree over triangles `ids` (a subset), its root at nodes_[root]
  // (already there), its other nodes appended to nodes_.
  void BuildMedianSubtree(const std::vector<int>& ids, int root);
  // triangles_ from the mesh (throws on a bad index).
  void FillTriangles(const TriangleMesh& mesh_W);
  // Leaves renumbered in left-first depth-first order, order_ and
  // rank_of_triangle_ to match, and bounds_W_.
  void FinishTree(const TriangleMesh& mesh_W);
  // A grid cell of an incremental build: its key, its triangles
  // (cell_triangles_[tri_begin, tri_end), increasing ids), its root node and
  // the contiguous range of its other nodes.
  struct Cell {
    Eigen::Vector3i key;
    int tri_begin = 0, tri_end = 0;
    int root = -1;
    int block_begin = 0, block_end = 0;
  };
  std::vector<Cell> cells_;
  std::vector<int> cell_triangles_;
  double cell_size_ = 0.0;
  int reused_cells_ = 0;
  // Whether the capsule [p0, p1] ⊕ radius may overlap the node's OBB.
  static bool CapsuleMayOverlap(const Node& node, const Eigen::Vector3d& p0_W,
                                const Eigen::Vector3d& p1_W, double radius);
  // The triangle nearest to the chord [p0, p1] among those closer than
  // `reach` (ties to the lowest rank), found best-first from the root with
  // the exact chord–OBB distance as the bound; false when none is closer.
  // Triangle `hint` (≥ 0), measured first, gives the search a bound from
  // the start, and the search then runs bottom up from its leaf (any hint
  // gives the same answer).
  bool NearestTriangle(const Eigen::Vector3d& p0_W, const Eigen::Vector3d& p1_W,
                       double reach, int hint, MeshBvhScratch* scratch,
                       NearRecord* nearest) const;
  // The same test with the chord [a, b] given in the box frame of a box of
  // half extents e.
  static bool CapsuleMayOverlapBox(const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& e, double radius);
  // Exact chord–triangle distance, or +∞ early when it is ≥ `beyond`.
  double TriangleDistance(int index, const Eigen::Vector3d& p0_W,
                          const Eigen::Vector3d& p1_W, double beyond,
                          Eigen::Vector3d* p_W, Eigen::Vector3d* q_W) const;

  mutable std::once_flag model_once_;
  mutable std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model_;
  // Huge-page blocks when large (see HugePageAllocator): the build's page
  // faults.
  std::vector<Node, HugePageAllocator<Node>> nodes_;
  std::vector<Triangle, HugePageAllocator<Triangle>> triangles_;
  // Triangle ids, leaf by leaf in left-first depth-first order: a
  // triangle's place here is its rank (ties go to the lower one).
  std::vector<int> order_;
  std::vector<int> rank_of_triangle_;
  // Per triangle its leaf node, per node its parent (−1 at the root): the
  // bottom-up start of NearestTriangle from a hint.
  std::vector<int> leaf_of_triangle_;
  std::vector<int> parent_;
  Eigen::AlignedBox3d bounds_W_;
};

}  // namespace tendril::planner
