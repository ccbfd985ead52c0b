#include "tendril/model/vertex_welder.h"

#include <gtest/gtest.h>

#include <random>

namespace tendril::planner {
namespace {

// The definition, by brute force: the smallest earlier representative
// within the tolerance.
std::vector<int> BruteWeld(const std::vector<Eigen::Vector3d>& p, double tol) {
  std::vector<int> rep(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    rep[i] = static_cast<int>(i);
    for (size_t j = 0; j < i; ++j) {
      if (rep[j] == static_cast<int>(j) && (p[j] - p[i]).norm() <= tol) {
        rep[i] = static_cast<int>(j);
        break;
      }
    }
  }
  return rep;
}

TEST(VertexWelderTest, ExactWeldsBitIdenticalPositionsAndSignedZeros) {
  const std::vector<Eigen::Vector3d> p = {
      {0, 0, 0}, {1, 2, 3}, {-0.0, 0, 0}, {1, 2, 3}, {1, 2, 3.0000000001}};
  EXPECT_EQ(WeldVertices(p, 0.0), (std::vector<int>{0, 1, 0, 1, 4}));
}

TEST(VertexWelderTest, ToleranceWeldsFirstComeFirstServed) {
  // 0 and 1 are within 1e-3, 1 and 2 too, 0 and 2 not: 2 stays its own
  // (1 is no representative), so welding is not transitive.
  const std::vector<Eigen::Vector3d> p = {
      {0, 0, 0}, {8e-4, 0, 0}, {1.6e-3, 0, 0}};
  EXPECT_EQ(WeldVertices(p, 1e-3), (std::vector<int>{0, 0, 2}));
}

TEST(VertexWelderTest, AgreesWithBruteForceOnRandomClusters) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);  // Test data only.
  for (double tol : {1e-9, 1e-4, 1e-2}) {
    std::vector<Eigen::Vector3d> p;
    for (int c = 0; c < 200; ++c) {
      const Eigen::Vector3d centre(u(rng), u(rng), u(rng));
      for (int k = 0; k < 3; ++k) {
        p.push_back(centre +
                    0.4 * tol * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      }
    }
    EXPECT_EQ(WeldVertices(p, tol), BruteWeld(p, tol)) << tol;
  }
}

// Repeated corners (as in an unindexed file) and points on and beside the
// grid's cell faces and cell middles, where a cell search most easily misses
// a neighbour: still exactly the definition.
TEST(VertexWelderTest, AgreesWithBruteForceOnRepeatsAndCellBorders) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> grid(-6, 6);  // Test data only.
  std::uniform_int_distribution<int> jitter(-3, 3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double tol : {1e-4, 1e-3, 0.37}) {
    std::vector<Eigen::Vector3d> p;
    for (int c = 0; c < 300; ++c) {
      Eigen::Vector3d q;
      for (int k = 0; k < 3; ++k) {
        // Multiples of tol/2: faces and middles of cells of size 2·tol (and
        // of size tol), nudged by a few ulps-sized steps or by up to tol.
        q[k] = 0.5 * tol * grid(rng) + jitter(rng) * 1e-12 * tol +
               (c % 3 == 0 ? 0.9 * tol * u(rng) : 0.0);
      }
      p.push_back(q);
      if (c % 2 == 0) p.push_back(q);  // An exact repeat, right away ...
    }
    for (int c = 0; c < 200; ++c) {  // ... and later ones, out of order.
      p.push_back(p[std::uniform_int_distribution<int>(
          0, static_cast<int>(p.size()) - 1)(rng)]);
    }
    EXPECT_EQ(WeldVertices(p, tol), BruteWeld(p, tol)) << tol;
  }
}

}  // namespace
}  // namespace tendril::planner
