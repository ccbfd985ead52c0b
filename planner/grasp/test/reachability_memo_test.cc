#include "tendril/planner/reachability_memo.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using testing::ArmScene;

TEST(ReachabilityMemoTest, KeepsAimsWhileThePrefixStaysAndForgetsThemAfter) {
  const Scene scene = ArmScene(3, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
  const FeasibilityChecker checker(scene);
  const Eigen::Vector3d aim(0.01, 0.02, 0.03);
  const Eigen::Vector3d other(0.01, 0.02, 0.03 + 1e-12);
  ReachabilityMemo memo;
  Configuration C = scene.initial;
  memo.Select(checker, C, 1, 0);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  memo.StoreUnreachable(aim);
  EXPECT_TRUE(memo.KnownUnreachable(aim));
  EXPECT_FALSE(memo.KnownUnreachable(other));  // Bit for bit.
  // The section beyond moves: section 1's aims stay.
  C[2].curvature += 1.0;
  C[2].length += 0.01;
  memo.Select(checker, C, 1, 0);
  EXPECT_TRUE(memo.KnownUnreachable(aim));
  // Another section has aims of its own.
  memo.Select(checker, C, 2, 0);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  // Section 1 itself moves: forgotten.
  Configuration moved = C;
  moved[1].curvature += 1e-9;
  memo.Select(checker, moved, 1, 0);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  memo.StoreUnreachable(aim);
  // A section before it moves: forgotten.
  Configuration base_moved = moved;
  base_moved[0].phi += 1e-9;
  memo.Select(checker, base_moved, 1, 0);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  memo.StoreUnreachable(aim);
  // Other options: forgotten.
  memo.Select(checker, base_moved, 1, 1);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  memo.StoreUnreachable(aim);
  // A copy of the checker is the same geometry; a new checker is not.
  const FeasibilityChecker copy(checker);
  memo.Select(copy, base_moved, 1, 1);
  EXPECT_TRUE(memo.KnownUnreachable(aim));
  const FeasibilityChecker rebuilt(scene);
  memo.Select(rebuilt, base_moved, 1, 1);
  EXPECT_FALSE(memo.KnownUnreachable(aim));
  EXPECT_EQ(memo.num_hits(), 3);  // The three true answers above.
}

TEST(ReachabilityMemoTest, BadUseIsAClearError) {
  const Scene scene = ArmScene(2, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
  const FeasibilityChecker checker(scene);
  ReachabilityMemo memo;
  EXPECT_THROW(memo.StoreUnreachable(Eigen::Vector3d::Zero()),
               std::logic_error);
  EXPECT_FALSE(memo.KnownUnreachable(Eigen::Vector3d::Zero()));
  EXPECT_THROW(memo.Select(checker, scene.initial, 2, 0), std::out_of_range);
  EXPECT_THROW(memo.Select(checker, scene.initial, -1, 0), std::out_of_range);
}

}  // namespace
}  // namespace tendril::planner
