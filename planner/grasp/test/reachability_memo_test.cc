#include "tendril/planner/reachability_memo.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "tendril/model/kinematics.h"
#include "tendril/planner/configuration_repair.h"
#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using testing::ArmScene;
using Reach = ReachabilityMemo::AimRecord::Reach;

Scene ThreeSections() {
  return ArmScene(3, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
}

TEST(ReachabilityMemoTest, KeepsRecordsWhileThePrefixStaysAndForgetsThemAfter) {
  const Scene scene = ThreeSections();
  const FeasibilityChecker checker(scene);
  const Eigen::Vector3d aim(0.01, 0.02, 0.03);
  const Eigen::Vector3d other(0.01, 0.02, 0.03 + 1e-12);
  ReachabilityMemo memo;
  Configuration C = scene.initial;
  // Whether section 1 knows `aim` unreachable after selecting C for it.
  auto known = [&](const FeasibilityChecker& ch, const Configuration& Q,
                   std::uint32_t variant) {
    memo.Select(ch, Q, 1, variant);
    return memo.Record(aim).reach == Reach::kUnreachable;
  };
  auto store = [&]() { memo.Record(aim).reach = Reach::kUnreachable; };
  EXPECT_FALSE(known(checker, C, 0));
  store();
  EXPECT_TRUE(known(checker, C, 0));
  EXPECT_EQ(memo.Record(other).reach, Reach::kUnknown);  // Bit for bit.
  // The section beyond moves: section 1's records stay.
  C[2].curvature += 1.0;
  C[2].length += 0.01;
  EXPECT_TRUE(known(checker, C, 0));
  // Another section has records of its own.
  memo.Select(checker, C, 2, 0);
  EXPECT_EQ(memo.Record(aim).reach, Reach::kUnknown);
  // Section 1 itself moves: forgotten.
  Configuration moved = C;
  moved[1].curvature += 1e-9;
  EXPECT_FALSE(known(checker, moved, 0));
  store();
  // A section before it moves: forgotten.
  Configuration base_moved = moved;
  base_moved[0].phi += 1e-9;
  EXPECT_FALSE(known(checker, base_moved, 0));
  store();
  // Other options: forgotten.
  EXPECT_FALSE(known(checker, base_moved, 1));
  store();
  // A copy of the checker is the same geometry; a new checker is not.
  const FeasibilityChecker copy(checker);
  EXPECT_TRUE(known(copy, base_moved, 1));
  const FeasibilityChecker rebuilt(scene);
  EXPECT_FALSE(known(rebuilt, base_moved, 1));
}

TEST(ReachabilityMemoTest, SectionsApartAreClearAndSectionsTouchingAreNot) {
  const Scene scene = ThreeSections();
  const FeasibilityChecker checker(scene);
  // Straight along z: section 0 and section 2 are 10 cm apart, clear.
  const Configuration straight = scene.initial;
  const std::vector<Eigen::AlignedBox3d> boxes = checker.SolidBounds(straight);
  ASSERT_EQ(boxes.size(), 3u);
  EXPECT_TRUE(ReachabilityMemo::ClearBeyond(boxes, boxes, 0));
  EXPECT_TRUE(ReachabilityMemo::ClearBeyond(boxes, boxes, 1));  // No pair.
  // Each box holds its section's solid: the backbone's points grown by w.
  const ArmFrames frames = ComputeFrames(scene.arm, straight);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d base = frames.X_WS[k].translation();
    const Eigen::Vector3d tip = frames.tip(k);
    for (const Eigen::Vector3d& p : {base, tip}) {
      for (int axis = 0; axis < 3; ++axis) {
        Eigen::Vector3d q = p;
        q[axis] += 0.01;
        EXPECT_TRUE(boxes[k].contains(q)) << "section " << k;
        q[axis] -= 0.02;
        EXPECT_TRUE(boxes[k].contains(q)) << "section " << k;
      }
    }
  }
  // Curled so that section 2 comes back across section 0 (section 1 turns
  // by 4.5 rad at radius 3.3 cm, section 2 crosses z at about 6 cm): the
  // checker finds them colliding, and their boxes meet.
  Configuration curled = straight;
  curled[1] = {0.15, 30.0, 0.0};
  curled[2] = {0.1, 0.0, 0.0};
  FeasibilityRequest all;
  const FeasibilityResult r = checker.Check(curled, all);
  bool pair = false;
  for (int j : r.sections[0].self_collisions) pair |= j == 2;
  ASSERT_TRUE(pair);
  EXPECT_FALSE(ReachabilityMemo::ClearBeyond(checker.SolidBounds(curled),
                                             checker.SolidBounds(curled), 0));
  // Unknown boxes are never clear.
  EXPECT_FALSE(ReachabilityMemo::ClearBeyond({}, boxes, 0));
}

TEST(ReachabilityMemoTest,
     AFailedStepFailsAgainOnlyWhileTheSectionsBeyondStayClear) {
  // The base section's body runs through the target (x from -5 mm, z 5 to
  // 9 cm): its repair cannot get it out (straight already, extending keeps
  // it in), and that is decided on section 0 alone.
  const Scene scene =
      ArmScene(3, 0.01, {-0.005, -0.05, 0.05}, {0.1, 0.05, 0.09});
  const FeasibilityChecker checker(scene);
  const Configuration C = scene.initial;
  const FeasibilityResult check = checker.Check(C);
  ASSERT_FALSE(check.feasible);
  ASSERT_EQ(check.first_infeasible_section, 0);
  const RepairResult repair = RepairConfiguration(checker, C, check);
  ASSERT_FALSE(repair.repaired);
  EXPECT_EQ(repair.deepest_section, 0);
  ASSERT_GE(repair.examined.size(), 1u);
  EXPECT_TRUE(repair.examined.front() == C);
  ReachabilityMemo::AimRecord record;
  ReachabilityMemo::RememberFailedStep(checker, 0, repair, 4, repair.message,
                                       &record);
  ASSERT_TRUE(record.step_failed);
  EXPECT_EQ(record.examined_prefixes.front().size(), 1u);  // The knot.
  EXPECT_EQ(record.step_detail, repair.message);
  EXPECT_TRUE(ReachabilityMemo::FailsAgain(checker, record, C));
  // The tip section bends a little: still clear of section 0, the same
  // failure (as a repair from there finds).
  Configuration bent = C;
  bent[2] = {0.1, 5.0, 1.0};
  EXPECT_TRUE(ReachabilityMemo::FailsAgain(checker, record, bent));
  const RepairResult bent_repair =
      RepairConfiguration(checker, bent, checker.Check(bent));
  EXPECT_FALSE(bent_repair.repaired);
  EXPECT_EQ(bent_repair.message, repair.message);
  // Section 1 curled by 4.5 rad: section 2 comes back across section 0,
  // the repair then has section 2 to turn too (its outcome depends on it),
  // and the memo must not answer.
  Configuration crossing = C;
  crossing[1] = {0.15, 30.0, 0.0};
  const RepairResult crossing_repair =
      RepairConfiguration(checker, crossing, checker.Check(crossing));
  EXPECT_GE(crossing_repair.deepest_section, 2);
  EXPECT_FALSE(ReachabilityMemo::FailsAgain(checker, record, crossing));
  // Another knot of section 0, or a section beyond its limits: no answer.
  Configuration longer = C;
  longer[0].length += 1e-9;
  EXPECT_FALSE(ReachabilityMemo::FailsAgain(checker, record, longer));
  Configuration too_long = C;
  too_long[2].length = 0.5;  // s_max is 0.4.
  EXPECT_FALSE(ReachabilityMemo::FailsAgain(checker, record, too_long));
  // Nothing is kept for a repair decided on the last section (nothing lies
  // beyond) or for a repair that succeeded.
  ReachabilityMemo::AimRecord untouched;
  ReachabilityMemo::RememberFailedStep(checker, 2, repair, 4, "", &untouched);
  EXPECT_FALSE(untouched.step_failed);
  RepairResult repaired = repair;
  repaired.repaired = true;
  ReachabilityMemo::RememberFailedStep(checker, 0, repaired, 4, "", &untouched);
  EXPECT_FALSE(untouched.step_failed);
  EXPECT_FALSE(ReachabilityMemo::FailsAgain(checker, untouched, C));
}

TEST(ReachabilityMemoTest, BadUseIsAClearError) {
  const Scene scene = ArmScene(2, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
  const FeasibilityChecker checker(scene);
  ReachabilityMemo memo;
  EXPECT_THROW(memo.Record(Eigen::Vector3d::Zero()), std::logic_error);
  EXPECT_THROW(memo.Select(checker, scene.initial, 2, 0), std::out_of_range);
  EXPECT_THROW(memo.Select(checker, scene.initial, -1, 0), std::out_of_range);
  Configuration bad = scene.initial;
  bad[1].length = -1.0;
  EXPECT_THROW(checker.SolidBounds(bad), std::invalid_argument);
  bad.pop_back();
  EXPECT_THROW(checker.SolidBounds(bad), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::planner
