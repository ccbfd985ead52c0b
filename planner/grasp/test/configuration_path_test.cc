#include "tendril/planner/configuration_path.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using testing::ArmScene;
using testing::BoxAt;

// One section along +z (w = 1 cm), the target far away, and a block where
// the tip passes when the section, 0.3 m long, curls from straight to κ = 5
// toward +x at its full length. Contracting to 0.2 m, curling and extending
// again passes wide of it.
Scene BlockedCurl() {
  Scene scene = ArmScene(1, 0.01, {1.0, 1.0, 1.0}, {1.1, 1.1, 1.1});
  scene.obstacles.push_back(
      BoxAt("block", {0.097, -0.05, 0.263}, {0.117, 0.05, 0.283}));
  return scene;
}

const Configuration kStraight = {{0.3, 0.0, 0.0}};
const Configuration kCurled = {{0.3, 5.0, 0.0}};

// Independent of the search: every configuration within the limits and
// feasible, neighbours within one step, and every edge feasible at 200
// samples by IsFeasible (not CheckMotion).
void ExpectValidPath(const Scene& scene, const ConfigurationPathResult& r,
                     const Configuration& start, const Configuration& goal,
                     const StepSizes& step) {
  ASSERT_TRUE(r.found) << r.message;
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  FeasibilityChecker checker(scene);
  for (size_t k = 0; k < r.path.size(); ++k) {
    EXPECT_TRUE(WithinLimits(scene.arm, r.path[k])) << "knot " << k;
    EXPECT_TRUE(checker.IsFeasible(r.path[k])) << "knot " << k;
    if (k == 0) continue;
    EXPECT_LE(StepDistance(r.path[k - 1], r.path[k], step), 1.0 + 1e-9)
        << "knot " << k;
    for (int q = 1; q < 200; ++q) {
      ASSERT_TRUE(
          checker.IsFeasible(Interpolate(r.path[k - 1], r.path[k], q / 200.0)))
          << "edge " << k << " at " << q / 200.0;
    }
  }
}

TEST(ConfigurationPathTest, TheDirectCurlIsBlocked) {
  // The premise of the next tests, checked by the engine itself.
  const Scene scene = BlockedCurl();
  FeasibilityChecker checker(scene);
  EXPECT_TRUE(checker.IsFeasible(kStraight));
  EXPECT_TRUE(checker.IsFeasible(kCurled));
  EXPECT_FALSE(checker.CheckMotion(kStraight, kCurled).feasible);
}

TEST(ConfigurationPathTest, FindsAWayRoundABlock) {
  const Scene scene = BlockedCurl();
  FeasibilityChecker checker(scene);
  ConfigurationPathRequest request;
  request.max_samples = 2000;
  std::mt19937_64 rng(7);
  const ConfigurationPathResult r =
      PlanConfigurationPath(checker, kStraight, kCurled, request, &rng);
  ExpectValidPath(scene, r, kStraight, kCurled, request.step);
  // It cannot have gone the direct way: somewhere it is shorter than 0.3 m
  // or turned out of the plane of the block.
  bool detoured = false;
  for (const Configuration& C : r.path) {
    detoured = detoured || C[0].length < 0.29 || std::abs(C[0].phi) > 0.05;
  }
  EXPECT_TRUE(detoured);
}

TEST(ConfigurationPathTest, AFreeLineIsTakenDirectly) {
  Scene scene = ArmScene(2, 0.01, {1.0, 1.0, 1.0}, {1.1, 1.1, 1.1});
  FeasibilityChecker checker(scene);
  const Configuration start = {{0.1, 0.0, 0.0}, {0.1, 0.0, 0.0}};
  const Configuration goal = {{0.12, 2.0, 0.3}, {0.1, 3.0, -0.2}};
  ConfigurationPathRequest request;
  std::mt19937_64 rng(1);
  const ConfigurationPathResult r =
      PlanConfigurationPath(checker, start, goal, request, &rng);
  ExpectValidPath(scene, r, start, goal, request.step);
  EXPECT_EQ(r.samples, 0);
  // 3.0 / 0.25 = 12 curvature steps on section 2: 12 knots after the start.
  EXPECT_EQ(r.path.size(), 13u);
}

TEST(ConfigurationPathTest, SameSeedSamePath) {
  const Scene scene = BlockedCurl();
  FeasibilityChecker checker(scene);
  ConfigurationPathRequest request;
  request.max_samples = 2000;
  std::mt19937_64 a(3), b(3);
  const ConfigurationPathResult ra =
      PlanConfigurationPath(checker, kStraight, kCurled, request, &a);
  const ConfigurationPathResult rb =
      PlanConfigurationPath(checker, kStraight, kCurled, request, &b);
  ASSERT_TRUE(ra.found) << ra.message;
  EXPECT_EQ(ra.path, rb.path);
}

TEST(ConfigurationPathTest, InfeasibleEndsGiveNoPath) {
  const Scene scene = BlockedCurl();
  FeasibilityChecker checker(scene);
  ConfigurationPathRequest request;
  std::mt19937_64 rng(1);
  // Halfway through the direct curl the tip is inside the block.
  const Configuration into_block = {{0.3, 2.5, 0.0}};
  ASSERT_FALSE(checker.IsFeasible(into_block));
  ConfigurationPathResult r =
      PlanConfigurationPath(checker, kStraight, into_block, request, &rng);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.message.find("goal"), std::string::npos) << r.message;
  r = PlanConfigurationPath(checker, into_block, kStraight, request, &rng);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.message.find("start"), std::string::npos) << r.message;
  // A limit broken is refused the same way.
  r = PlanConfigurationPath(checker, kStraight, {{0.5, 0.0, 0.0}}, request,
                            &rng);
  EXPECT_FALSE(r.found);
  EXPECT_THROW(
      PlanConfigurationPath(checker, kStraight,
                            {{0.3, 0.0, 0.0}, {0.1, 0.0, 0.0}}, request, &rng),
      std::invalid_argument);
}

}  // namespace
}  // namespace tendril::planner
