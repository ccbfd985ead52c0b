// OffsetAlongVertexNormals against a regular octahedron, whose vertex
// normals point along the axes by symmetry: each vertex moves along its
// axis by its margin, observed (visible) and frontier ones apart, and
// observed ones beside the frontier with it (MeshMargins::observed_border).

#include "tendril/perception/mesh_offset.h"

#include <gtest/gtest.h>

#include <limits>

namespace tendril::perception {
namespace {

planner::TriangleMesh Octahedron() {
  planner::TriangleMesh m;
  m.vertices = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  // Outward faces: for each octant (sx, sy, sz), counter-clockwise seen
  // from outside.
  for (int sx : {0, 1}) {
    for (int sy : {2, 3}) {
      for (int sz : {4, 5}) {
        const bool flip = (sx == 1) ^ (sy == 3) ^ (sz == 5);
        m.triangles.push_back(flip ? Eigen::Vector3i(sx, sz, sy)
                                   : Eigen::Vector3i(sx, sy, sz));
      }
    }
  }
  m.visible = {1, 0, 1, 0, 1, 0};
  return m;
}

// Every frontier vertex gets the frontier margin, however far from a
// visible one.
constexpr double kEvery = std::numeric_limits<double>::infinity();

TEST(MeshOffsetTest, ObservedAndFrontierVerticesMoveByTheirOwnMargins) {
  const planner::TriangleMesh m = Octahedron();
  // The faces face outward: each normal has a positive dot with its centre.
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d n = (m.vertices[t[1]] - m.vertices[t[0]])
                                  .cross(m.vertices[t[2]] - m.vertices[t[0]]);
    ASSERT_GT(n.dot(m.vertices[t[0]] + m.vertices[t[1]] + m.vertices[t[2]]), 0);
  }
  const planner::TriangleMesh grown =
      OffsetAlongVertexNormals(m, {0.002, 0.006, kEvery});
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const double expected = m.visible[v] ? 1.002 : 1.006;
    EXPECT_LT((grown.vertices[v] - expected * m.vertices[v]).norm(), 1e-12)
        << v;
  }
  // One margin: every vertex by it, the same as the one-margin overload.
  const planner::TriangleMesh same = OffsetAlongVertexNormals(m, 0.003);
  const planner::TriangleMesh both =
      OffsetAlongVertexNormals(m, {0.003, 0.003, kEvery});
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT((same.vertices[v] - 1.003 * m.vertices[v]).norm(), 1e-12);
    EXPECT_EQ(same.vertices[v], both.vertices[v]);
  }
  // Without visible flags every vertex counts as observed.
  planner::TriangleMesh bare = m;
  bare.visible.clear();
  const planner::TriangleMesh b =
      OffsetAlongVertexNormals(bare, {0.002, 0.006, kEvery});
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT((b.vertices[v] - 1.002 * m.vertices[v]).norm(), 1e-12);
  }
  // A radius: only frontier vertices that close to a visible one get the
  // frontier margin. Neighbours are sqrt(2) apart, opposite vertices 2.
  const auto near = OffsetAlongVertexNormals(m, {0.002, 0.006, 1.5});
  const auto far = OffsetAlongVertexNormals(m, {0.002, 0.006, 1.0});
  const auto none = OffsetAlongVertexNormals(m, {0.002, 0.006, 0.0});
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT((near.vertices[v] - grown.vertices[v]).norm(), 1e-12) << v;
    EXPECT_LT((far.vertices[v] - 1.002 * m.vertices[v]).norm(), 1e-12) << v;
    EXPECT_LT((none.vertices[v] - 1.002 * m.vertices[v]).norm(), 1e-12) << v;
  }
  // Proven-free balls: an unseen vertex inside one goes out to its surface
  // (vertex 1, grown to (-1.006, 0, 0), inside the ball of radius 0.5 at
  // (-1.3, 0, 0), ends at (-0.8, 0, 0)); a visible vertex inside one stays
  // (vertex 0 in the ball at (1.1, 0, 0)); the others move as before.
  const std::vector<FreeBall> free = {{{-1.3, 0, 0}, 0.5}, {{1.1, 0, 0}, 0.2}};
  const auto cut = OffsetAlongVertexNormals(m, {0.002, 0.006, 1.5}, free);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const Eigen::Vector3d want =
        v == 1 ? Eigen::Vector3d(-0.8, 0, 0) : grown.vertices[v];
    EXPECT_LT((cut.vertices[v] - want).norm(), 1e-12) << v;
  }
  EXPECT_EQ(grown.triangles, m.triangles);
  EXPECT_EQ(grown.visible, m.visible);
}

// observed_border: an observed vertex within that distance of a frontier
// vertex that gets the frontier margin moves by the frontier margin too.
// On the octahedron every vertex's four neighbours are sqrt(2) away and of
// the other kind, the opposite vertex (2 away) of its own kind.
TEST(MeshOffsetTest, TheObservedBorderRisesWithTheFrontierBesideIt) {
  const planner::TriangleMesh m = Octahedron();
  MeshMargins margins{0.002, 0.006, 1.5};
  margins.observed_border = 1.5;
  // Every frontier vertex gets 6 mm, and so every observed vertex does.
  const auto raised = OffsetAlongVertexNormals(m, margins);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT((raised.vertices[v] - 1.006 * m.vertices[v]).norm(), 1e-12) << v;
  }
  // A border narrower than the neighbours' distance: observed ones keep 2 mm.
  margins.observed_border = 1.0;
  const auto narrow = OffsetAlongVertexNormals(m, margins);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const double expected = m.visible[v] ? 1.002 : 1.006;
    EXPECT_LT((narrow.vertices[v] - expected * m.vertices[v]).norm(), 1e-12)
        << v;
  }
  // Only frontier vertices that got the frontier margin raise a border:
  // with frontier_radius 0 none does, and every vertex moves 2 mm.
  margins = {0.002, 0.006, 0.0};
  margins.observed_border = 1.5;
  const auto flat = OffsetAlongVertexNormals(m, margins);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT((flat.vertices[v] - 1.002 * m.vertices[v]).norm(), 1e-12) << v;
  }
  // A frontier margin below the surface one never lowers observed vertices.
  margins = {0.004, 0.001, 1.5};
  margins.observed_border = 1.5;
  const auto lower = OffsetAlongVertexNormals(m, margins);
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    const double expected = m.visible[v] ? 1.004 : 1.001;
    EXPECT_LT((lower.vertices[v] - expected * m.vertices[v]).norm(), 1e-12)
        << v;
  }
}

}  // namespace
}  // namespace tendril::perception
