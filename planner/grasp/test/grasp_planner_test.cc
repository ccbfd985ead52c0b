#include "tendril/planner/grasp_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_path_check.h"
#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using brute::BruteMesh;
using testing::ExpectMetricsConsistent;
using testing::ExpectWholePathFeasible;

Scene TeapotU() {
  return LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                   "/deploy/scenes/teapot_u.yaml");
}

class TeapotUStrategyTest : public ::testing::TestWithParam<const char*> {};

TEST_P(TeapotUStrategyTest, ReachesForceClosureOnAnIndependentlyFeasiblePath) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.strategy = *ParseVertexStrategy(GetParam());
  const PlanResult r = PlanGrasp({scene}, options);
  EXPECT_EQ(r.status, PlanResult::Status::kForceClosure)
      << PlanStatusName(r.status) << ": " << r.message;
  EXPECT_GT(r.metrics.epsilon, 0.0);
  EXPECT_GT(r.metrics.knots, 10);
  ExpectMetricsConsistent(scene, r);
  ExpectWholePathFeasible(scene, r);
  // Each knot carries the metrics so far; the last one's are the plan's
  // (its time leaves out the final force-closure test).
  const PlanMetrics& last = r.knots.back().so_far;
  EXPECT_EQ(last.knots, r.metrics.knots);
  EXPECT_NEAR(last.path_length_m, r.metrics.path_length_m, 1e-9);
  // Checks spent after the last knot (attempts that moved nothing) count
  // in the plan's total only.
  EXPECT_LE(last.avg_collision_checks_per_knot,
            r.metrics.avg_collision_checks_per_knot + 1e-12);
  EXPECT_NEAR(last.avg_collision_checks_per_knot * last.knots,
              std::round(last.avg_collision_checks_per_knot * last.knots),
              1e-6);  // A whole number of checks.
  EXPECT_LE(last.total_planning_time_s, r.metrics.total_planning_time_s);
  for (size_t k = 1; k < r.knots.size(); ++k) {
    EXPECT_EQ(r.knots[k].so_far.knots, static_cast<int>(k));
    EXPECT_GE(r.knots[k].so_far.path_length_m,
              r.knots[k - 1].so_far.path_length_m);
  }
  // The final contacts really touch the target (independent distances).
  const BruteMesh target(scene.target.mesh_W);
  for (const Contact& c : r.contacts) {
    EXPECT_LT(target.Distance(c.point_W), 1e-9);
    EXPECT_LT(c.gap, scene.contact.distance);
  }
}

INSTANTIATE_TEST_SUITE_P(AllStrategies, TeapotUStrategyTest,
                         ::testing::Values("farthest", "nearest", "random"));

TEST(GraspPlannerTest, SameSeedSamePlan) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.strategy = VertexStrategy::kRandom;
  options.seed = 7;
  const PlanResult a = PlanGrasp({scene}, options);
  const PlanResult b = PlanGrasp({scene}, options);
  // A plan that moved at all (C0 alone would compare equal trivially).
  ASSERT_GT(a.metrics.knots, 10);
  ASSERT_EQ(a.knots.size(), b.knots.size());
  for (size_t k = 0; k < a.knots.size(); ++k) {
    EXPECT_EQ(a.knots[k].C, b.knots[k].C) << "knot " << k;
  }
}

TEST(GraspPlannerTest, StepBudgetSweepsLengthAndCurvature) {
  SectionLimits limits;
  limits.length_min = 0.25;
  limits.length_max = 0.75;
  limits.curvature_max = 10.0;
  // 0.5 m in 0.125 m steps and 10 /m in 0.25 /m steps.
  EXPECT_EQ(StepBudget(limits, StepSizes{0.125, 0.25, 0.05}), 4 + 40);
  // 5/3 + 5/2 steps: the part steps count as one whole step.
  EXPECT_EQ(StepBudget(limits, StepSizes{0.3, 4.0, 0.05}), 5);
}

TEST(GraspPlannerTest, InfeasibleC0FailsWithAMessage) {
  Scene scene = TeapotU();
  // A post through the middle of the stick.
  Obstacle post =
      testing::BoxAt("post", {0.12, -0.10, 0.0}, {0.15, -0.08, 0.1});
  scene.obstacles.push_back(post);
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kFailed);
  EXPECT_NE(r.message.find("C0 is infeasible"), std::string::npos) << r.message;
  EXPECT_TRUE(r.knots.empty());
}

TEST(GraspPlannerTest, C0OutsideTheLimitsFails) {
  Scene scene = TeapotU();
  scene.initial[2].length = 1.0;
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kFailed);
  EXPECT_NE(r.message.find("section 3"), std::string::npos) << r.message;
}

TEST(GraspPlannerTest, NoVisibleVertexEndsWithoutForceClosure) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.probe_with_tip = false;
  const PlanResult r = PlanGrasp({scene}, options);
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(r.metrics.knots, 0);
  EXPECT_EQ(r.outcome_counts[static_cast<int>(KnotOutcome::kNoVisibleVertex)],
            scene.arm.num_sections());
}

TEST(GraspPlannerTest, BlindTipProbesAloneThenStops) {
  // Nothing is ever seen: the tip section curls (and then extends) probe
  // step by probe step, the sections behind it hold, and planning ends at
  // the tip's step budget or limits without force closure.
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  ASSERT_GT(r.metrics.knots, 0);
  const int tip = scene.arm.num_sections() - 1;
  const SectionLimits& limits = scene.arm.sections[tip];
  EXPECT_LE(r.metrics.knots,
            StepBudget(limits, PlannerOptions::FromScene(scene).step));
  for (size_t k = 1; k < r.knots.size(); ++k) {
    const PlannedKnot& knot = r.knots[k];
    EXPECT_TRUE(knot.probing) << k;
    EXPECT_EQ(knot.moved_section, tip) << k;
    // Curl first, never uncurl; length only grows once the curl is at its
    // limit or a repair flattened it.
    const SectionConfig& before = r.knots[k - 1].C[tip];
    const SectionConfig& after = knot.C[tip];
    EXPECT_GE(after.length, before.length - 1e-12) << k;
    for (int i = 0; i < tip; ++i) {
      EXPECT_EQ(knot.C[i].length, scene.initial[i].length) << k;
      EXPECT_EQ(knot.C[i].curvature, scene.initial[i].curvature) << k;
    }
  }
  // The curl turned the tip toward the teapot (world -x at C0).
  const Eigen::Vector3d t0 =
      ComputeFrames(scene.arm, r.knots.front().C).X_WF.back().linear().col(2);
  const Eigen::Vector3d t1 =
      ComputeFrames(scene.arm, r.knots.back().C).X_WF.back().linear().col(2);
  EXPECT_LT(t1.x(), t0.x() - 0.5);
}

TEST(GraspPlannerTest, NoProbingWhenEverythingIsVisible) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  for (const PlannedKnot& knot : r.knots) EXPECT_FALSE(knot.probing);
}

TEST(GraspPlannerTest, StopsWhenEverySectionPaused) {
  // The target is far off every section's plane: each section pauses at
  // once and the first sweep ends planning.
  Scene scene = testing::ArmScene(3, 0.01, {1.0, 1.0, 1.0}, {1.1, 1.1, 1.1});
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(r.metrics.knots, 0);
  EXPECT_EQ(r.outcome_counts[static_cast<int>(KnotOutcome::kNoCrossSection)],
            3);
}

// An observer that reveals the target only after the first knot, and can
// stop planning.
class RevealingObserver : public KnotObserver {
 public:
  explicit RevealingObserver(int vertices) : vertices_(vertices) {}
  void OnKnot(const PlannedKnot& knot, TargetUpdate* update) override {
    ++calls_;
    if (knot.index == 0) {
      update->has_visibility = true;
      update->visible.assign(vertices_, 1);
    }
  }
  bool StopRequested() override { return calls_ >= stop_after_; }
  int calls_ = 0;
  int stop_after_ = 1 << 30;

 private:
  int vertices_;
};

TEST(GraspPlannerTest, ObserverVisibilityUnpausesAndStopEnds) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  RevealingObserver reveal(scene.target.mesh_W.num_vertices());
  const PlanResult r =
      PlanGrasp({scene}, PlannerOptions::FromScene(scene), &reveal);
  EXPECT_GT(r.metrics.knots, 10);  // It moved once the camera saw the target.
  EXPECT_EQ(reveal.calls_, static_cast<int>(r.knots.size()));
  RevealingObserver stopper(scene.target.mesh_W.num_vertices());
  stopper.stop_after_ = 5;
  const PlanResult s =
      PlanGrasp({scene}, PlannerOptions::FromScene(scene), &stopper);
  EXPECT_EQ(s.status, PlanResult::Status::kFailed);
  EXPECT_EQ(s.knots.size(), 5u);
}

}  // namespace
}  // namespace tendril::planner
