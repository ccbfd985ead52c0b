#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tendril/geometry/huge_page_allocator.h"
#include "tendril/model/kinematics.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {

/// Options of ComputeCrossSection and CrossSectionMesh.
struct CrossSectionRequest {
  /// Mesh vertices closer than this (metres) are one vertex, so duplicated
  /// vertices (split normals, unindexed files) chain as if shared. 0 welds
  /// only bit-identical positions.
  double weld_tolerance = 1e-9;
};

/// One vertex of a cross-section polyline: where the plane cuts a mesh edge.
struct CrossSectionVertex {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// In-plane coordinates in the section frame: (p_W − origin_W)·x_W and
  /// (p_W − origin_W)·z_W.
  double x = 0.0;
  double z = 0.0;
  /// The mesh edge cut, as mesh vertex ids with vertex_a < vertex_b, so that
  /// p_W = (1 − t)·v_a + t·v_b. When the plane passes through a mesh vertex,
  /// vertex_a == vertex_b is that vertex and t = 0. Welded duplicates are
  /// reported by their smallest id.
  int vertex_a = -1;
  int vertex_b = -1;
  double t = 0.0;
  /// Both edge ends visible (for a vertex on the plane: its own flag; for a
  /// welded vertex: any of its duplicates).
  bool visible = false;

  /// True when this vertex is a mesh vertex lying on the plane.
  bool on_mesh_vertex() const { return vertex_a == vertex_b; }
};

/// An ordered cross-section polyline: a closed loop or an open chain.
///
/// Vertices run in the wrapping direction, positive rotation about the
/// plane's normal_W (z_W turning toward x_W). A closed loop has positive
/// signed area about normal_W; its last vertex connects to its first. An open
/// chain (the mesh is open there) is oriented so that its turning sense about
/// the centroid of its vertices is positive, i.e. Σ_j ((p_j − c) × (p_{j+1} −
/// c))·normal_W > 0 over its segments; a straight chain keeps an arbitrary but
/// deterministic order. Consecutive vertices are distinct cuts (a mesh vertex
/// on the plane appears once), and every polyline has at least 2 vertices: a
/// plane that only touches the mesh at a vertex yields no polyline there, and
/// a loop that collapses to one edge (the plane touching along it) is
/// reported as an open chain of its 2 vertices.
struct CrossSectionPolyline {
  std::vector<CrossSectionVertex> vertices;
  bool closed = false;

  /// Polyline vertices (a closed loop does not repeat its first one).
  int num_vertices() const { return static_cast<int>(vertices.size()); }
  /// Segments: n for a closed loop, n − 1 for an open chain.
  int num_segments() const {
    const int n = num_vertices();
    return closed ? n : (n > 0 ? n - 1 : 0);
  }
};

/// poly_i: every polyline in which a section plane cuts a mesh.
struct CrossSection {
  std::vector<CrossSectionPolyline> polylines;
};

/// A mesh prepared for many cross-sections: welded vertices, edge adjacency
/// and a bounding-box tree over the triangles, built once in O(V + T log T).
///
/// The plane cut uses a symbolic perturbation: a vertex at signed distance
/// exactly 0 counts as on the positive (normal_W) side. So every triangle
/// yields zero or one segment, a plane through vertices or along edges never
/// makes chains branch on a manifold mesh, and a triangle lying in the plane
/// yields nothing. Degenerate triangles (two welded corners equal) and
/// repeated triangles are dropped. Non-manifold edges are chained greedily;
/// every triangle is used at most once, so chaining always ends.
///
/// Compute() is const and keeps no state between calls (thread-safe).
class CrossSectionMesh {
 public:
  /// Prepares mesh_W (the data it needs is copied).
  ///
  /// Throws std::invalid_argument when a triangle index is out of range, a
  /// vertex is not finite, mesh_W.visible and mesh_W.vertices differ in size,
  /// or weld_tolerance is negative or not finite.
  explicit CrossSectionMesh(const TriangleMesh& mesh_W,
                            const CrossSectionRequest& request = {});

  /// Replaces the visibility flags (e.g. after the camera saw more), keeping
  /// the geometry. Throws std::invalid_argument when the size differs from
  /// the mesh's vertex count.
  void UpdateVisibility(const std::vector<std::uint8_t>& visible);

  /// The cross-section of the mesh by `plane`.
  ///
  /// Visits only the tree's boxes that the plane may cut, so it costs about
  /// O(k log k + log T) for k triangles crossed (not O(V + T)); the result
  /// is the one ComputeByScan gives, polyline for polyline and vertex for
  /// vertex. Throws std::invalid_argument when plane.normal_W is zero or any
  /// plane vector is not finite. normal_W need not be unit (only its
  /// direction is used); x_W and z_W are used as given for the in-plane
  /// coordinates.
  CrossSection Compute(const SectionPlane& plane) const;

  /// The same cross-section as Compute, its crossed triangles found by
  /// testing every triangle, in O(V + T): the reference the tree's pruning
  /// is checked against. Throws as Compute.
  CrossSection ComputeByScan(const SectionPlane& plane) const;

  /// Vertices of the mesh as given (before welding).
  int num_vertices() const { return static_cast<int>(positions_.size()); }
  /// Per vertex as given, the smallest id at its welded position (what
  /// WeldVertices gives; SurfaceNormals can take it).
  const std::vector<int>& representatives() const { return rep_; }
  /// Distinct positions after welding.
  int num_welded_vertices() const { return static_cast<int>(welded_.size()); }
  /// Triangles kept (non-degenerate, not repeated).
  int num_triangles() const { return static_cast<int>(tri_edges_.size()); }
  /// Distinct edges of the kept triangles.
  int num_edges() const { return static_cast<int>(edge_vertices_.size()); }
  /// Edges used by exactly one kept triangle (where the surface is open).
  int num_boundary_edges() const;

 private:
  // The large arrays are on HugePageAllocator: at 297k triangles the build
  // touches about 40 MB of fresh memory, and with 4 KiB pages its faults were
  // a large part of it.
  HugePageVector<Eigen::Vector3d> positions_;  // Original vertex positions.
  std::vector<int> rep_;        // Original id → smallest id at its position.
  HugePageVector<int> welded_;  // The representative ids.
  HugePageVector<std::uint8_t> rep_visible_;       // Per original id; at reps.
  HugePageVector<Eigen::Vector2i> edge_vertices_;  // Rep ids, first < second.
  HugePageVector<Eigen::Vector3i> tri_vertices_;   // Rep ids per kept triangle.
  HugePageVector<Eigen::Vector3i> tri_edges_;  // Edge k joins corners k, k+1.
  HugePageVector<int> edge_tri_begin_;         // CSR: edge → kept triangles.
  HugePageVector<int> edge_tris_;
  // Bounding-box tree over the kept triangles (at their representatives'
  // positions). A node holds tree_order_[begin, end); an inner node's
  // children are `left` and left + 1, a leaf has left < 0.
  struct TreeNode {
    Eigen::Vector3d center;
    Eigen::Vector3d half;
    int begin = 0;
    int end = 0;
    int left = -1;
  };
  HugePageVector<TreeNode> tree_;
  HugePageVector<int> tree_order_;

  void BuildTree();
  // The kept triangles the plane crosses (vertices on both sides, distance 0
  // counting as positive), in increasing order.
  std::vector<int> CrossedTriangles(const Eigen::Vector3d& n,
                                    const Eigen::Vector3d& o) const;
  // The cross-section through the `crossed` triangles (increasing ids): cut
  // edges chained into polylines, oriented about plane.normal_W.
  CrossSection CutCrossed(const SectionPlane& plane,
                          const std::vector<int>& crossed) const;
};

/// The cross-section of mesh_W by `plane` (builds a CrossSectionMesh; use
/// one directly when cutting the same mesh many times).
///
/// Throws as CrossSectionMesh's constructor and Compute do.
CrossSection ComputeCrossSection(const TriangleMesh& mesh_W,
                                 const SectionPlane& plane,
                                 const CrossSectionRequest& request = {});

/// The point of a polyline nearest to a query point.
struct PolylinePoint {
  /// The segment holding it, from vertex `segment` to the next one (index
  /// modulo n for a closed loop); 0 for a single-vertex polyline.
  int segment = -1;
  /// Fraction along the segment in [0, 1); 1 only at the end of an open
  /// chain.
  double u = 0.0;
  /// segment + u: grows in the wrapping direction.
  double parameter = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  double distance = 0.0;  ///< |p_W − query|.
  /// The first vertex strictly ahead in the wrapping direction (segment + 1,
  /// modulo n when closed), or −1 at the end of an open chain.
  int next_vertex = -1;
};

/// The closest point of `polyline` to p_W, by brute force over its segments.
///
/// On equal distances the earliest segment wins, and a point at the very end
/// of a segment is reported as the start (u = 0) of the next one.
/// Throws std::invalid_argument when the polyline has no vertex.
PolylinePoint ClosestPointOnPolyline(const CrossSectionPolyline& polyline,
                                     const Eigen::Vector3d& p_W);

/// The vertex indices ahead of `from` in the wrapping direction, nearest
/// first: from.next_vertex to the end of an open chain, or once round a
/// closed loop up to (excluding) vertex from.segment, which is at or behind
/// the point. Throws std::invalid_argument when from.segment is not a vertex
/// index of polyline.
std::vector<int> VerticesAhead(const CrossSectionPolyline& polyline,
                               const PolylinePoint& from);

/// Options of SelectWrappedPolyline.
struct PolylineSelectionRequest {
  /// Distances (metres) closer than this count as a tie.
  double tie_tolerance = 1e-9;
};

/// Which polyline of a cross-section a section wraps, and where its tip is.
struct PolylineSelection {
  int index = -1;  ///< Into CrossSection::polylines; −1 when there is none.
  PolylinePoint closest;  ///< Closest point of that polyline to the query.
};

/// Picks the polyline a section wraps: the one nearest to p_W (normally the
/// section's tip point p_i), by point-to-polyline distance.
///
/// All polylines lie in the plane, so a p_W off the plane ranks them as its
/// projection would. On a tie (within tie_tolerance) the larger polyline wins
/// (larger bounding-box diagonal), then the lower index. Never throws.
PolylineSelection SelectWrappedPolyline(
    const CrossSection& section, const Eigen::Vector3d& p_W,
    const PolylineSelectionRequest& request = {});

}  // namespace tendril::planner
