// Tests of the suite's plan checks on hand-made plans of a generated scene.

#include "tendril_suite/suite_runner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"

namespace tendril::tools::suite {
namespace {

using planner::PlannedKnot;
using planner::PlanResult;

planner::Scene OneScene() {
  scenes::SceneGenRequest req;
  req.count = 1;
  req.seed = 5;
  req.family = scenes::ClutterFamily::kUChannel;
  req.arm_sections = 4;
  req.out_dir =
      (std::filesystem::path(::testing::TempDir()) / "suite_scene").string();
  const auto gen = scenes::GenerateScenes(req);
  return planner::LoadScene(gen.at(0).yaml_path);
}

PlannedKnot Knot(const planner::Scene& scene, const planner::Configuration& C,
                 int moved) {
  PlannedKnot k;
  k.C = C;
  k.moved_section = moved;
  k.tips_W = planner::TipPoints(scene.arm, C);
  return k;
}

TEST(SuiteRunnerTest, C0AloneIsValid) {
  const planner::Scene scene = OneScene();
  PlanResult r;
  r.knots.push_back(Knot(scene, scene.initial, -1));
  int judged = 0;
  EXPECT_EQ(CheckPlanValidity(scene, r, &judged), "");
  EXPECT_EQ(judged, 1);
}

TEST(SuiteRunnerTest, ExtendingStraightAlongTheSlotIsValid) {
  // A 2 mm longer straight section 1 keeps the arm on the slot's line; the
  // generator leaves at least 3 mm between the tip and the back wall.
  const planner::Scene scene = OneScene();
  planner::Configuration C = scene.initial;
  C[0].length += 0.002;
  PlanResult r;
  r.knots.push_back(Knot(scene, scene.initial, -1));
  r.knots.push_back(Knot(scene, C, 0));
  int judged = 0;
  EXPECT_EQ(CheckPlanValidity(scene, r, &judged), "");
  // Four tips move 2 mm each: 8 mm of path at 1 mm steps, plus C0.
  EXPECT_GE(judged, 9);
}

TEST(SuiteRunnerTest, CurlingIntoTheTargetIsCaught) {
  // Section 1 curls fully toward the target (φ = 0 bends toward base x,
  // which the generator points at the target) across a 4–20 mm gap.
  const planner::Scene scene = OneScene();
  planner::Configuration C = scene.initial;
  C[0].length = scene.arm.sections[0].length_max;
  C[0].curvature = 0.9 * scene.arm.sections[0].curvature_max;
  PlanResult r;
  r.knots.push_back(Knot(scene, scene.initial, -1));
  r.knots.push_back(Knot(scene, C, 0));
  int judged = 0;
  const std::string why = CheckPlanValidity(scene, r, &judged);
  EXPECT_NE(why.find("knot 1 step"), std::string::npos) << why;
}

TEST(SuiteRunnerTest, KnotOutsideTheLimitsIsCaught) {
  const planner::Scene scene = OneScene();
  planner::Configuration C = scene.initial;
  C[2].length = scene.arm.sections[2].length_max + 0.01;
  PlanResult r;
  r.knots.push_back(Knot(scene, scene.initial, -1));
  r.knots.push_back(Knot(scene, C, 2));
  int judged = 0;
  EXPECT_NE(CheckPlanValidity(scene, r, &judged).find("knot 1 outside"),
            std::string::npos);
}

TEST(SuiteRunnerTest, FailureCauses) {
  const planner::Scene scene = OneScene();
  PlanResult r;
  r.status = PlanResult::Status::kFailed;
  r.message = "C0 is infeasible: section 1 collides with an obstacle";
  EXPECT_EQ(FailureCause(scene, r),
            "failed: C0 is infeasible: section 1 collides with an obstacle");

  r = PlanResult();
  r.status = PlanResult::Status::kNoForceClosure;
  r.knots.push_back(Knot(scene, scene.initial, -1));
  r.knots.push_back(Knot(scene, scene.initial, 3));
  r.metrics.knots = 1;
  r.contacts.resize(2);
  r.force_closure.message = "the contact wrenches span only 5 of 6 dimensions";
  r.outcome_counts = {1, 2, 0, 7, 1, 0};  // Indexed by KnotOutcome.
  EXPECT_EQ(FailureCause(scene, r),
            "wrench rank short (5/6); no reachable vertex");

  // Every section moved as often as PlanGrasp's budget allows:
  // ceil((s_max − s_min)/step_length + κ_max/step_curvature).
  for (int i = 0; i < scene.arm.num_sections(); ++i) {
    const auto& lim = scene.arm.sections[i];
    const int budget = static_cast<int>(std::ceil(
        (lim.length_max - lim.length_min) / 0.005 + lim.curvature_max / 0.25));
    for (int m = 0; m < budget; ++m) {
      r.knots.push_back(Knot(scene, scene.initial, i));
    }
  }
  r.contacts.clear();
  r.force_closure.message = "no contacts";
  EXPECT_EQ(FailureCause(scene, r), "no contacts; budget exhausted");

  r.status = PlanResult::Status::kForceClosure;
  EXPECT_EQ(FailureCause(scene, r), "");
}

TEST(SuiteRunnerTest, OnlyPlansTheNamedScenesAsTheWholeRunDoes) {
  // Three scenes, then only the second: its one run is the whole run's
  // run of that scene, knot for knot; a name not generated is refused.
  SuiteRequest request;
  request.scenes = 3;
  request.seed = 8;
  request.strategies = {"farthest"};
  request.png = false;
  request.progress = false;
  request.jobs = 1;
  request.explore_samples = 0;  // Sweeps and the local phases: seconds.
  request.out_dir =
      (std::filesystem::path(::testing::TempDir()) / "suite_all").string();
  const SuiteReport all = RunSuite(request);
  ASSERT_EQ(all.runs.size(), 3u);
  const std::string name = all.runs[1].scene.name;
  request.only_scenes = {name};
  request.out_dir =
      (std::filesystem::path(::testing::TempDir()) / "suite_one").string();
  const SuiteReport one = RunSuite(request);
  ASSERT_EQ(one.runs.size(), 1u);
  EXPECT_EQ(one.runs[0].scene.name, name);
  EXPECT_EQ(one.runs[0].knots, all.runs[1].knots);
  EXPECT_EQ(one.runs[0].force_closure, all.runs[1].force_closure);
  EXPECT_EQ(one.runs[0].epsilon, all.runs[1].epsilon);
  EXPECT_TRUE(one.runs[0].valid);
  request.only_scenes = {name, "s9999_nowhere"};
  EXPECT_THROW(
      {
        try {
          RunSuite(request);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("s9999_nowhere"),
                    std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace tendril::tools::suite
