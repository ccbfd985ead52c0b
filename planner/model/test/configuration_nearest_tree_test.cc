#include "tendril/model/configuration_nearest_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "tendril/model/configuration.h"

namespace tendril::planner {
namespace {

// The reference: a scan of the enabled nodes in order, as the searches did.
ConfigurationNearestTree::Neighbour Scan(
    const std::vector<Configuration>& nodes, const std::vector<char>& enabled,
    const Configuration& q, const StepSizes& step) {
  ConfigurationNearestTree::Neighbour best;
  for (size_t j = 0; j < nodes.size(); ++j) {
    if (!enabled[j]) continue;
    const double d = StepDistanceBelow(nodes[j], q, step, best.distance);
    if (d < best.distance) best = {static_cast<int>(j), d};
  }
  return best;
}

// Random configurations of `sections` sections around a few centres, with
// each variable rounded to `grain` steps when grain > 0 (so that many
// distances tie exactly), and φ across the ±π seam.
Configuration Sample(std::mt19937_64& rng, int sections, const StepSizes& step,
                     double grain) {
  std::normal_distribution<double> gauss(0.0, 6.0);
  std::uniform_int_distribution<int> centre(0, 2);
  const int c = centre(rng);
  Configuration C(sections);
  for (int i = 0; i < sections; ++i) {
    double s = 0.1 + 0.02 * c + gauss(rng) * step.length;
    double k = 2.0 * c + gauss(rng) * step.curvature;
    double p = (c == 2 ? M_PI - 0.05 : 0.3 * c) + gauss(rng) * step.phi;
    if (grain > 0) {
      s = std::round(s / (grain * step.length)) * grain * step.length;
      k = std::round(k / (grain * step.curvature)) * grain * step.curvature;
      p = std::round(p / (grain * step.phi)) * grain * step.phi;
    }
    C[i] = {s, k, WrapAngle(p)};
  }
  return C;
}

void ExpectEqualsTheScan(int sections, double grain, uint64_t seed) {
  const StepSizes step{0.005, 0.25, 0.05};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ConfigurationNearestTree tree(step);
  std::vector<Configuration> nodes;
  std::vector<char> enabled;
  int ties = 0;
  for (int k = 0; k < 3000; ++k) {
    const Configuration q = Sample(rng, sections, step, grain);
    const auto want = Scan(nodes, enabled, q, step);
    const auto got = tree.Nearest(q);
    ASSERT_EQ(got.index, want.index) << "sample " << k;
    ASSERT_EQ(got.distance, want.distance) << "sample " << k;
    if (want.index >= 0) {
      // Count samples whose nearest distance is shared by another node.
      for (size_t j = 0; j < nodes.size(); ++j) {
        if (enabled[j] && static_cast<int>(j) != want.index &&
            StepDistance(nodes[j], q, step) == want.distance) {
          ++ties;
          break;
        }
      }
    }
    ASSERT_EQ(tree.Add(q), static_cast<int>(nodes.size()));
    nodes.push_back(q);
    enabled.push_back(1);
    if (unit(rng) < 0.1) {
      const int j = static_cast<int>(unit(rng) * nodes.size());
      tree.Disable(j);
      enabled[j] = 0;
    }
  }
  EXPECT_EQ(tree.size(), 3000);
  // The rounded samples must exercise the tie rule (smallest index wins).
  if (grain > 0) {
    EXPECT_GT(ties, 100);
  }
}

TEST(ConfigurationNearestTreeTest, EqualsTheScanOfEveryNode) {
  ExpectEqualsTheScan(3, 0.0, 1);
  ExpectEqualsTheScan(5, 0.0, 2);
}

TEST(ConfigurationNearestTreeTest, TiesGoToTheSmallestIndexAsInTheScan) {
  ExpectEqualsTheScan(1, 4.0, 3);
  ExpectEqualsTheScan(4, 4.0, 4);
}

TEST(ConfigurationNearestTreeTest, EmptyOrAllDisabledAnswersNothing) {
  ConfigurationNearestTree tree(StepSizes{});
  const Configuration C = {{0.1, 1.0, 0.0}, {0.1, 2.0, 0.5}};
  EXPECT_EQ(tree.Nearest(C).index, -1);
  EXPECT_EQ(tree.Add(C), 0);
  EXPECT_EQ(tree.Nearest(C).index, 0);
  EXPECT_EQ(tree.Nearest(C).distance, 0.0);
  tree.Disable(0);
  EXPECT_EQ(tree.Nearest(C).index, -1);
  EXPECT_EQ(tree.Nearest(C).distance, INFINITY);
}

TEST(ConfigurationNearestTreeTest, RefusesMismatchedSizesAndUnknownIndices) {
  ConfigurationNearestTree tree(StepSizes{});
  EXPECT_THROW(tree.Add({}), std::invalid_argument);
  tree.Add({{0.1, 1.0, 0.0}, {0.1, 2.0, 0.5}});
  EXPECT_THROW(tree.Add({{0.1, 1.0, 0.0}}), std::invalid_argument);
  EXPECT_THROW(tree.Disable(1), std::out_of_range);
  EXPECT_THROW(tree.Disable(-1), std::out_of_range);
}

}  // namespace
}  // namespace tendril::planner
