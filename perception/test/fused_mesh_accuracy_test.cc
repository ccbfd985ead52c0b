#include "tendril/perception/fused_mesh_accuracy.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "tendril/model/io/scene_loader.h"
#include "tendril/test_support/brute_force_geometry.h"

namespace tendril::perception {
namespace {

// An axis-aligned box [0, s]^3 as 12 triangles.
planner::TriangleMesh Box(double s) {
  planner::TriangleMesh m;
  for (int c = 0; c < 8; ++c) {
    m.vertices.emplace_back(s * (c & 1), s * (c >> 1 & 1), s * (c >> 2 & 1));
  }
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  m.SetAllVisible();
  return m;
}

// Points at known distances from a 10 cm box: 1 mm and 2.5 mm above its top
// face, 4 mm beyond a corner along the diagonal, 2 mm inside; one
// unobserved vertex 1 cm away is not counted.
TEST(FusedMeshAccuracyTest, DistancesToABoxAreExact) {
  const planner::TriangleMesh box = Box(0.1);
  planner::TriangleMesh fused;
  fused.vertices = {{0.05, 0.05, 0.101},
                    {0.02, 0.07, 0.1025},
                    Eigen::Vector3d::Constant(0.1 + 0.004 / std::sqrt(3.0)),
                    {0.05, 0.098, 0.05},
                    {0.05, 0.05, 0.11}};
  fused.visible = {1, 1, 1, 1, 0};
  const FusedMeshAccuracy a = MeasureFusedMeshAccuracy(fused, box, 0.003);
  EXPECT_EQ(a.observed, 4);
  EXPECT_EQ(a.within, 3);  // All but the corner's 4 mm.
  EXPECT_DOUBLE_EQ(a.fraction(), 0.75);
  // Sorted: 1, 2, 2.5, 4 mm; the median is the upper middle one.
  EXPECT_NEAR(a.median_m, 0.0025, 1e-12);
  EXPECT_NEAR(a.p95_m, 0.0025, 1e-12);  // Index int(0.95 * 3) = 2.
}

// On the duck of duck_posts (a real mesh of thousands of triangles), the
// grid search agrees with the brute force over every triangle for random
// points near and far (up to the 5 cm cap).
TEST(FusedMeshAccuracyTest, AgreesWithTheBruteForceOnARealMesh) {
  const planner::Scene world =
      planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                         "/deploy/scenes/pairs/duck_posts.world.yaml");
  const planner::TriangleMesh& duck = world.target.mesh_W;
  ASSERT_GT(duck.num_triangles(), 1000);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> pick(0, duck.num_vertices() - 1);
  std::normal_distribution<double> off(0.0, 0.004);
  const double tolerances[] = {0.001, 0.003, 0.01};
  for (double tolerance : tolerances) {
    planner::TriangleMesh fused;
    for (int i = 0; i < 400; ++i) {
      fused.vertices.push_back(duck.vertices[pick(rng)] +
                               Eigen::Vector3d(off(rng), off(rng), off(rng)));
    }
    fused.vertices.emplace_back(0.5, 0.5, 0.5);  // Far: capped at 5 cm.
    fused.SetAllVisible();
    int within = 0;
    for (const Eigen::Vector3d& p : fused.vertices) {
      double best = 1e300;
      for (const Eigen::Vector3i& t : duck.triangles) {
        best = std::min(best, planner::brute::PointTriangleDistance(
                                  p, duck.vertices[t[0]], duck.vertices[t[1]],
                                  duck.vertices[t[2]]));
      }
      within += best <= tolerance;
    }
    const FusedMeshAccuracy a =
        MeasureFusedMeshAccuracy(fused, duck, tolerance);
    EXPECT_EQ(a.observed, 401);
    EXPECT_EQ(a.within, within) << "tolerance " << tolerance;
    EXPECT_GT(a.within, 0);
    EXPECT_LT(a.within, 401);
  }
}

// live_only counts only vertices some triangle uses.
TEST(FusedMeshAccuracyTest, LiveOnlySkipsVerticesNoTriangleUses) {
  planner::TriangleMesh fused = Box(0.1);
  fused.vertices.emplace_back(0.5, 0.5, 0.5);  // Dead and far.
  fused.visible.push_back(1);
  const planner::TriangleMesh truth = Box(0.1);
  EXPECT_EQ(MeasureFusedMeshAccuracy(fused, truth).observed, 9);
  EXPECT_EQ(MeasureFusedMeshAccuracy(fused, truth).within, 8);
  const FusedMeshAccuracy live =
      MeasureFusedMeshAccuracy(fused, truth, 0.003, true);
  EXPECT_EQ(live.observed, 8);
  EXPECT_EQ(live.within, 8);
}

TEST(FusedMeshAccuracyTest, BadInputIsRefused) {
  const planner::TriangleMesh box = Box(0.1);
  planner::TriangleMesh fused = box;
  EXPECT_THROW(MeasureFusedMeshAccuracy(fused, planner::TriangleMesh()),
               std::invalid_argument);
  EXPECT_THROW(MeasureFusedMeshAccuracy(fused, box, 0.0),
               std::invalid_argument);
  fused.visible.pop_back();
  EXPECT_THROW(MeasureFusedMeshAccuracy(fused, box), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception
