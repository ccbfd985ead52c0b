#include "tendril/geometry/surface_normals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tendril/geometry/cross_section.h"
#include "tendril/model/vertex_welder.h"

namespace tendril::planner {
namespace {

// A unit cube [0, 1]³ as an unindexed soup: every triangle has its own
// three vertices (36), so only welding joins the faces.
TriangleMesh CubeSoup() {
  const Eigen::Vector3d c[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  TriangleMesh mesh;
  for (const auto& f : faces) {
    const int quads[2][3] = {{f[0], f[1], f[2]}, {f[0], f[2], f[3]}};
    for (const auto& q : quads) {
      const int base = mesh.num_vertices();
      for (int k = 0; k < 3; ++k) mesh.vertices.push_back(c[q[k]]);
      mesh.triangles.emplace_back(base, base + 1, base + 2);
    }
  }
  mesh.SetAllVisible();
  return mesh;
}

// The id of the first soup vertex at position p.
int VertexAt(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (mesh.vertices[v] == p) return v;
  }
  return -1;
}

// Known normals of the welded cube: on the edge from (0,0,0) to (1,0,0)
// the bottom (−z) and front (−y) faces, each flipped toward `toward`; at
// the corner (0,0,0) its three faces.
TEST(SurfaceNormalsTest, WeldedCubeEdgeAndCornerNormalsAreTheFacesAverage) {
  const TriangleMesh cube = CubeSoup();
  const SurfaceNormals normals(cube);
  const int a = VertexAt(cube, {0, 0, 0});
  const int b = VertexAt(cube, {1, 0, 0});
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  const Eigen::Vector3d out(0, -1, -1);
  // Edge (a, b): one triangle of the bottom and one of the front face.
  EXPECT_TRUE(normals.Normal(a, b, out).isApprox(
      Eigen::Vector3d(0, -1, -1).normalized(), 1e-12));
  // Flipping toward the inside flips both.
  EXPECT_TRUE(normals.Normal(a, b, -out)
                  .isApprox(Eigen::Vector3d(0, 1, 1).normalized(), 1e-12));
  // Corner (0,0,0): both triangles of the bottom (−z), front (−y) and
  // left (−x) faces hold it: 2·(−z) + 2·(−y) + 2·(−x).
  EXPECT_TRUE(normals.Normal(a, a, Eigen::Vector3d(-1, -1, -1))
                  .isApprox(Eigen::Vector3d(-1, -1, -1).normalized(), 1e-12));
  // Without welding, the soup's vertex knows only its own triangle.
  const SurfaceNormals unwelded(cube, 0.0);
  std::vector<int> identity(cube.num_vertices());
  for (int v = 0; v < cube.num_vertices(); ++v) identity[v] = v;
  const SurfaceNormals own(cube, identity);
  EXPECT_EQ(own.Normal(a, a, out).cwiseAbs().maxCoeff(), 1.0);
}

// Normals built on a cutter's welding are those built with their own
// welding, bit for bit, at every edge and vertex of a welded soup and of
// random soups with duplicates; bad representatives are refused.
TEST(SurfaceNormalsTest, TheCuttersWeldingGivesTheSameNormals) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<TriangleMesh> meshes = {CubeSoup()};
  for (int k = 0; k < 3; ++k) {
    TriangleMesh soup;
    for (int i = 0; i < 30; ++i) {
      soup.vertices.emplace_back(u(rng), u(rng), u(rng));
    }
    for (int i = 0; i < 15; ++i) soup.vertices.push_back(soup.vertices[2 * i]);
    std::uniform_int_distribution<int> pick(0, soup.num_vertices() - 1);
    for (int t = 0; t < 120; ++t) {
      soup.triangles.emplace_back(pick(rng), pick(rng), pick(rng));
    }
    soup.SetAllVisible();
    meshes.push_back(soup);
  }
  int compared = 0;
  for (const TriangleMesh& mesh : meshes) {
    const CrossSectionMesh cutter(mesh);
    const SurfaceNormals own(mesh);
    const SurfaceNormals shared(mesh, cutter.representatives());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d toward(u(rng), u(rng), u(rng));
        for (const auto& [a, b] :
             {std::pair<int, int>{t[k], t[(k + 1) % 3]}, {t[k], t[k]}}) {
          EXPECT_EQ(own.Normal(a, b, toward), shared.Normal(a, b, toward));
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);

  const TriangleMesh cube = CubeSoup();
  EXPECT_THROW(SurfaceNormals(cube, std::vector<int>(3, 0)),
               std::invalid_argument);
  std::vector<int> out_of_range(cube.num_vertices(), 0);
  out_of_range[5] = cube.num_vertices();
  EXPECT_THROW(SurfaceNormals(cube, out_of_range), std::invalid_argument);
  out_of_range[5] = -1;
  EXPECT_THROW(SurfaceNormals(cube, out_of_range), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::planner
