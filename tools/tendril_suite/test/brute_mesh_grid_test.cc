// BruteMeshGrid, the suite's capped brute-force distance, against the full
// scan of BruteMesh::MinDistance on random point groups near and far from
// a fine sphere and a sheet of a few large triangles.

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tendril/test_support/brute_force_geometry.h"
#include "tendril/test_support/test_meshes.h"

namespace tendril::planner::brute {
namespace {

// A polyline of `n` points from a random start near `center` in a random
// direction, spaced 0.5 mm as the suite samples a backbone.
PointGroups RandomStrand(std::mt19937& rng, const Eigen::Vector3d& center,
                         double spread, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d start =
      center + spread * Eigen::Vector3d(g(rng), g(rng), g(rng));
  const Eigen::Vector3d dir =
      Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) pts.push_back(start + 5e-4 * i * dir);
  return PointGroups(std::move(pts));
}

// Equal to the full scan wherever that is below the cap, else ≥ the cap;
// returns how many strands came within the cap.
int ExpectGridMatchesFullScan(const TriangleMesh& mesh, double cell,
                              const Eigen::Vector3d& center, double spread,
                              unsigned seed) {
  const BruteMesh full(mesh);
  const BruteMeshGrid grid(full, cell);
  std::mt19937 rng(seed);
  int below = 0;
  for (int t = 0; t < 300; ++t) {
    const PointGroups strand = RandomStrand(rng, center, spread, 20 + t % 90);
    for (double cap : {0.002, 0.01, 0.05}) {
      const double want = full.MinDistance(strand, cap);
      const double got = grid.MinDistance(strand, cap);
      if (want < cap) {
        ++below;
        EXPECT_EQ(got, want) << "strand " << t << " cap " << cap;
      } else {
        EXPECT_GE(got, cap) << "strand " << t << " cap " << cap;
      }
    }
  }
  return below;
}

TEST(BruteMeshGridTest, MatchesTheFullScanNearAFineSphere) {
  const Eigen::Vector3d c(0.3, -0.1, 0.2);
  const TriangleMesh sphere = test::IcoSphere(c, 0.08, 4);  // 5120 triangles.
  // Strands start within a few cm of the centre: inside, across and
  // outside the surface. Cells finer and coarser than the strands.
  for (double cell : {0.004, 0.01, 0.05}) {
    SCOPED_TRACE(cell);
    const int below = ExpectGridMatchesFullScan(sphere, cell, c, 0.06, 7);
    EXPECT_GT(below, 100);  // Enough strands near the surface to matter.
  }
}

TEST(BruteMeshGridTest, MatchesTheFullScanNearLargeTriangles) {
  // Two 0.4 m triangles per square: each is registered in many cells.
  const TriangleMesh sheet = test::FlatGrid(-0.2, 0.2, -0.2, 0.2, 1, 1);
  const int below =
      ExpectGridMatchesFullScan(sheet, 0.01, Eigen::Vector3d::Zero(), 0.1, 3);
  EXPECT_GT(below, 50);
}

TEST(BruteMeshGridTest, FarPointsAndAnEmptyMeshStayAtTheCap) {
  const BruteMesh sphere(test::IcoSphere(Eigen::Vector3d::Zero(), 0.05, 2));
  const BruteMeshGrid grid(sphere, 0.01);
  const PointGroups far(
      {Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.1, 0.0)});
  EXPECT_EQ(grid.MinDistance(far, 0.02), 0.02);
  // Within the cap of the sphere's pole: its exact distance.
  const PointGroups near({Eigen::Vector3d(0.0, 0.0, 0.06)});
  EXPECT_EQ(grid.MinDistance(near, 0.02), sphere.MinDistance(near, 0.02));
  EXPECT_LT(grid.MinDistance(near, 0.02), 0.011);
  const BruteMesh empty{TriangleMesh()};
  const BruteMeshGrid none(empty, 0.01);
  EXPECT_EQ(none.MinDistance(near, 0.02), 0.02);
}

}  // namespace
}  // namespace tendril::planner::brute
