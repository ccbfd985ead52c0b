#include "tendril/planner/explore_sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace tendril::planner {
namespace {

TEST(ExploreFitShareTest, FollowsTheRatioOfTheYieldsWithinItsBounds) {
  // No sample yet: both yields are 1/2, an even share.
  EXPECT_DOUBLE_EQ(ExploreFitShare({}, 0.05), 0.5);
  // Fits 50 of 1000 feasible, best node 200 of 1000: (51/1002) over
  // (51/1002 + 201/1002) = 51/252.
  EXPECT_NEAR(ExploreFitShare({1000, 50, 1000, 200}, 0.05), 51.0 / 252.0,
              1e-15);
  // Unequal counts: (101/2002) over (101/2002 + 31/502).
  EXPECT_NEAR(ExploreFitShare({2000, 100, 500, 30}, 0.0),
              (101.0 / 2002) / (101.0 / 2002 + 31.0 / 502), 1e-15);
  // A fit that never yields falls to the floor, never below it.
  EXPECT_DOUBLE_EQ(ExploreFitShare({20000, 0, 20000, 1000}, 0.05), 0.05);
  EXPECT_NEAR(ExploreFitShare({20000, 0, 20000, 1000}, 0.0),
              (1.0 / 20002) / (1.0 / 20002 + 1001.0 / 20002), 1e-15);
  // A fit that yields more than the best node keeps half, never more.
  EXPECT_DOUBLE_EQ(ExploreFitShare({1000, 900, 1000, 10}, 0.05), 0.5);
  // A floor above one half is one half.
  EXPECT_DOUBLE_EQ(ExploreFitShare({1000, 0, 1000, 900}, 0.8), 0.5);
}

Configuration Centre() {
  return {
      {0.10, 2.0, 0.1}, {0.09, -1.0, 0.2}, {0.08, 0.5, -3.1}, {0.07, 4.0, 3.1}};
}

TEST(PerturbSectionsTest, MovesExactlyTheSectionsAskedFor) {
  const StepSizes step{0.005, 0.25, 0.05};
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 6.0);
  const Configuration centre = Centre();
  for (int first = 0; first < 4; ++first) {
    for (int last = first; last < 4; ++last) {
      const Configuration q =
          PerturbSections(centre, first, last, step, &gauss, &rng);
      ASSERT_EQ(q.size(), centre.size());
      for (int i = 0; i < 4; ++i) {
        const bool moved = i >= first && i <= last;
        EXPECT_EQ(q[i].length != centre[i].length, moved) << first << last;
        EXPECT_EQ(q[i].curvature != centre[i].curvature, moved);
        EXPECT_EQ(q[i].phi != centre[i].phi, moved);
      }
    }
  }
}

TEST(PerturbSectionsTest, SpreadIsTheDrawTimesTheStepAndHalfForPhi) {
  // The sample standard deviation of each variable's move, in its step,
  // is the distribution's (6), and 3 for φ.
  const StepSizes step{0.005, 0.25, 0.05};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 6.0);
  const Configuration centre = Centre();
  const int n = 20000;
  double ss_length = 0, ss_curvature = 0, ss_phi = 0;
  for (int k = 0; k < n; ++k) {
    const Configuration q = PerturbSections(centre, 1, 1, step, &gauss, &rng);
    ss_length += std::pow((q[1].length - centre[1].length) / step.length, 2);
    ss_curvature +=
        std::pow((q[1].curvature - centre[1].curvature) / step.curvature, 2);
    ss_phi += std::pow((q[1].phi - centre[1].phi) / step.phi, 2);
  }
  // 20000 draws: the standard deviation's relative error is about 0.5 %.
  EXPECT_NEAR(std::sqrt(ss_length / n), 6.0, 0.15);
  EXPECT_NEAR(std::sqrt(ss_curvature / n), 6.0, 0.15);
  EXPECT_NEAR(std::sqrt(ss_phi / n), 3.0, 0.075);
}

TEST(PerturbSectionsTest, RefusesAnEmptyOrOutsideRange) {
  const StepSizes step;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  EXPECT_THROW(PerturbSections(Centre(), 2, 1, step, &gauss, &rng),
               std::invalid_argument);
  EXPECT_THROW(PerturbSections(Centre(), -1, 1, step, &gauss, &rng),
               std::invalid_argument);
  EXPECT_THROW(PerturbSections(Centre(), 0, 4, step, &gauss, &rng),
               std::invalid_argument);
}

}  // namespace
}  // namespace tendril::planner
