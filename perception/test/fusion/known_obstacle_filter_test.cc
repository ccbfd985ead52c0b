#include "tendril/perception/fusion/known_obstacle_filter.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "fusion_test_util.h"

namespace tendril::perception::fusion {
namespace {

planner::Obstacle Box(const Eigen::Vector3d& size, const Eigen::Isometry3d& X) {
  planner::Obstacle o;
  o.name = "box";
  o.shape = planner::Obstacle::Shape::kBox;
  o.box_size = size;
  o.X_WO = X;
  return o;
}

TEST(KnownObstacleFilterTest, BoxAndCylinderAgreeWithSampledDistances) {
  // A rotated box and a tilted cylinder; the expected answer is the distance
  // to the solid measured by dense sampling of its volume (brute force).
  const Eigen::Isometry3d X_box(
      Eigen::Translation3d(0.1, 0.0, 0.05) *
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  planner::Obstacle cyl;
  cyl.name = "cyl";
  cyl.shape = planner::Obstacle::Shape::kCylinder;
  cyl.cylinder_radius = 0.03;
  cyl.cylinder_length = 0.1;
  cyl.X_WO = Eigen::Translation3d(-0.1, 0.05, 0.0) *
             Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX());
  const double margin = 0.01;
  const KnownObstacleFilter filter({Box({0.08, 0.04, 0.06}, X_box), cyl},
                                   margin);
  std::vector<Eigen::Vector3d> solid;  // Points of both solids.
  for (int i = 0; i <= 16; ++i)
    for (int j = 0; j <= 16; ++j)
      for (int k = 0; k <= 16; ++k) {
        const Eigen::Vector3d u(i / 16.0 - 0.5, j / 16.0 - 0.5, k / 16.0 - 0.5);
        solid.push_back(X_box * Eigen::Vector3d(u.cwiseProduct(
                                    Eigen::Vector3d(0.08, 0.04, 0.06))));
        const double r = 0.03 * (i / 16.0), a = 2 * M_PI * j / 16.0;
        solid.push_back(cyl.X_WO * Eigen::Vector3d(r * std::cos(a),
                                                   r * std::sin(a),
                                                   0.1 * (k / 16.0 - 0.5)));
      }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  int near = 0, far = 0;
  for (int n = 0; n < 3000; ++n) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double d = 1e9;
    for (const auto& s : solid) d = std::min(d, (p - s).norm());
    // Sampling spacing is at most 5 mm (box) and 6 mm (cylinder rim), so
    // the sampled distance overestimates the true one by at most ~4 mm.
    if (d <= margin - 1e-9) {
      EXPECT_TRUE(filter.Explains(p)) << p.transpose() << " d " << d;
      ++near;
    } else if (d > margin + 0.004) {
      EXPECT_FALSE(filter.Explains(p)) << p.transpose() << " d " << d;
      ++far;
    }
  }
  EXPECT_GT(near, 30);
  EXPECT_GT(far, 1000);
}

TEST(KnownObstacleFilterTest, MeshCellsCoverTheMarginAndNotFarBeyond) {
  planner::Obstacle mesh;
  mesh.name = "tri";
  mesh.shape = planner::Obstacle::Shape::kMesh;
  mesh.mesh_W.vertices = {{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  mesh.mesh_W.triangles = {Eigen::Vector3i(0, 1, 2)};
  const double margin = 0.01;
  const KnownObstacleFilter filter({mesh}, margin);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.15);
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector3d p(u(rng), u(rng), 0.3 * (u(rng) - 0.05));
    const double d = testing::PointTriangleDistance(p, mesh.mesh_W.vertices[0],
                                                    mesh.mesh_W.vertices[1],
                                                    mesh.mesh_W.vertices[2]);
    if (d <= margin) {
      EXPECT_TRUE(filter.Explains(p)) << p.transpose();
    }
    // The documented bound: explained points lie within 2 sqrt(3) margin of
    // the triangle's bounding box (a corner of the grown box, then a cell's
    // diagonal), which here is the plane patch [0, 0.1]^2.
    if (filter.Explains(p)) {
      const Eigen::Vector3d box_gap =
          (p - Eigen::Vector3d(0.1, 0.1, 0)).cwiseMax(0) + (-p).cwiseMax(0);
      EXPECT_LE(box_gap.norm(), 2 * std::sqrt(3.0) * margin + 1e-12);
    }
  }
}

TEST(KnownObstacleFilterTest, NoObstaclesExplainNothingAndBadMarginThrows) {
  const KnownObstacleFilter none({}, 0.01);
  EXPECT_TRUE(none.empty());
  EXPECT_FALSE(none.Explains(Eigen::Vector3d::Zero()));
  EXPECT_THROW(KnownObstacleFilter({}, -0.01), std::invalid_argument);
  EXPECT_THROW(KnownObstacleFilter({}, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception::fusion
