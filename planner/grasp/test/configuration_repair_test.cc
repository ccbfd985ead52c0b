#include "tendril/planner/configuration_repair.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using testing::ArmScene;
using testing::BoxAt;
using Kind = RepairAction::Kind;

// The target sits far away unless a case needs it.
Scene FarTarget(int sections) {
  return ArmScene(sections, 0.01, {1.0, 1.0, 1.0}, {1.1, 1.1, 1.1});
}

RepairResult Repair(const Scene& scene, const Configuration& C,
                    RepairRequest request = {}) {
  FeasibilityChecker checker(scene);
  const FeasibilityResult check = checker.Check(C);
  EXPECT_FALSE(check.feasible) << "the constructed failure is feasible";
  RepairResult r = RepairConfiguration(checker, C, check, request);
  if (r.repaired) {
    EXPECT_TRUE(checker.IsFeasible(r.C));
  }
  return r;
}

TEST(ConfigurationRepairTest, Case1ObstacleAtTipCurlsTheSection) {
  Scene scene = FarTarget(1);
  // A straight section of length 0.2 ends inside a box that a curl toward +x
  // leaves (κ s²/2 > 0.015 needs κ ≥ 0.75).
  scene.obstacles.push_back(
      BoxAt("block", {-0.05, -0.05, 0.19}, {0.005, 0.05, 0.25}));
  const RepairResult r = Repair(scene, {{0.2, 0.0, 0.0}});
  ASSERT_TRUE(r.repaired) << r.message;
  ASSERT_FALSE(r.actions.empty());
  for (const RepairAction& a : r.actions) EXPECT_EQ(a.kind, Kind::kCurlTip);
  EXPECT_GE(r.C[0].curvature, 0.75 - 1e-12);
  EXPECT_EQ(r.C[0].length, 0.2);
}

TEST(ConfigurationRepairTest, Case2ObstacleInTheBodyCurlsBothSections) {
  Scene scene = FarTarget(2);
  // Section 2 (z from 0.1 to 0.3) grazes a box at z 0.15–0.17: its body.
  scene.obstacles.push_back(
      BoxAt("block", {-0.05, -0.05, 0.15}, {0.004, 0.05, 0.17}));
  const Configuration C = {{0.1, 0.0, 0.0}, {0.2, 0.0, 0.0}};
  const RepairResult r = Repair(scene, C);
  ASSERT_TRUE(r.repaired) << r.message;
  ASSERT_FALSE(r.actions.empty());
  EXPECT_EQ(r.actions.front().kind, Kind::kCurlBody);
  EXPECT_EQ(r.actions.front().section, 1);
  EXPECT_GT(r.C[0].curvature, 0.0);
  EXPECT_GT(r.C[1].curvature, 0.0);
}

TEST(ConfigurationRepairTest, Case3PenetrationAtTipFlattensTheSection) {
  // A section bent by κ = 2 reaches x = 0.04 at its tip, inside the target.
  Scene scene = ArmScene(1, 0.01, {0.035, -0.05, 0.15}, {0.1, 0.05, 0.25});
  const RepairResult r = Repair(scene, {{0.2, 2.0, 0.0}});
  ASSERT_TRUE(r.repaired) << r.message;
  for (const RepairAction& a : r.actions) EXPECT_EQ(a.kind, Kind::kFlattenTip);
  EXPECT_LT(r.C[0].curvature, 2.0);
  EXPECT_EQ(r.C[0].length, 0.2);
}

TEST(ConfigurationRepairTest, AFlatteningStepStopsAtStraight) {
  // Bent by κ = 0.1 (less than one 0.25 step), the tip presses 1.5 mm into
  // the target; straight it clears it by 0.5 mm. The step stops at κ = 0.
  Scene scene = ArmScene(1, 0.01, {0.0105, -0.05, 0.15}, {0.1, 0.05, 0.25});
  const RepairResult r = Repair(scene, {{0.2, 0.1, 0.0}});
  ASSERT_TRUE(r.repaired) << r.message;
  ASSERT_EQ(r.actions.size(), 1u);
  EXPECT_EQ(r.actions.front().kind, Kind::kFlattenTip);
  EXPECT_EQ(r.C[0].curvature, 0.0);
}

TEST(ConfigurationRepairTest, Case4PenetrationInTheBodyFlattensAndExtends) {
  // Section 1 bent by 0.2 rad tilts section 2 into the target at z ≈ 0.16,
  // far from section 2's tip (z ≈ 0.3).
  Scene scene = ArmScene(2, 0.01, {0.028, -0.05, 0.15}, {0.1, 0.05, 0.18});
  const Configuration C = {{0.1, 2.0, 0.0}, {0.2, 0.0, 0.0}};
  const RepairResult r = Repair(scene, C);
  ASSERT_TRUE(r.repaired) << r.message;
  ASSERT_FALSE(r.actions.empty());
  EXPECT_EQ(r.actions.front().kind, Kind::kFlattenBody);
  EXPECT_LT(r.C[0].curvature, 2.0);
  EXPECT_GT(r.C[0].length, 0.1);
  EXPECT_EQ(r.C[1].curvature, 0.0);
}

TEST(ConfigurationRepairTest, SelfCollisionTwistsTheDistalSection) {
  // Section 2 turns the arm back (a half circle of radius 0.035); section 3,
  // bent toward −x, comes back onto section 1.
  Scene scene = FarTarget(3);
  for (auto& s : scene.arm.sections) s.radius = 0.03;
  scene.arm.sections[1].curvature_max = 1 / 0.035 + 1e-9;
  const Configuration C = {
      {0.3, 0.0, 0.0}, {M_PI * 0.035, 1 / 0.035, 0.0}, {0.2, 3.0, 0.0}};
  RepairRequest request;
  request.step.phi = 0.3;
  const RepairResult r = Repair(scene, C, request);
  ASSERT_TRUE(r.repaired) << r.message;
  ASSERT_FALSE(r.actions.empty());
  for (const RepairAction& a : r.actions) {
    EXPECT_EQ(a.kind, Kind::kTwist);
    EXPECT_EQ(a.section, 2);
  }
  EXPECT_GT(std::abs(r.C[2].phi), 0.0);
  EXPECT_EQ(r.C[0].phi, 0.0);
}

TEST(ConfigurationRepairTest, FailsAtTheLimitsOrAfterTheTries) {
  // Flattening a straight section that penetrates leaves κ ≥ 0: repair fails.
  Scene scene = ArmScene(1, 0.01, {-0.005, -0.05, 0.15}, {0.1, 0.05, 0.25});
  RepairResult r = Repair(scene, {{0.2, 0.0, 0.0}});
  EXPECT_FALSE(r.repaired);
  EXPECT_NE(r.message.find("limits"), std::string::npos) << r.message;
  // A box too wide to curl out of within 2 tries.
  scene = FarTarget(1);
  scene.obstacles.push_back(
      BoxAt("wide", {-0.05, -0.05, 0.19}, {0.2, 0.05, 0.25}));
  RepairRequest request;
  request.max_tries = 2;
  r = Repair(scene, {{0.2, 0.0, 0.0}}, request);
  EXPECT_FALSE(r.repaired);
  EXPECT_EQ(r.actions.size(), 2u);
}

}  // namespace
}  // namespace tendril::planner
