// End to end: teapot_u planned as tendril-plan does by default, with vertex
// visibility from the simulated tip camera, for every strategy.

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/planner/force_closure.h"
#include "tendril/test_support/brute_force_path_check.h"
#include "tendril_plan/plan_runner.h"

namespace tendril::tools {
namespace {

using planner::PlanResult;
using planner::Scene;

Scene TeapotU() {
  return planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                            "/deploy/scenes/teapot_u.yaml");
}

// A scene of tools/tendril_plan/test/data.
Scene TestScene(const std::string& file) {
  return planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                            "/tools/tendril_plan/test/data/" + file);
}

// True when p_W lies inside the camera's frustum (range and both half
// angles) at pose X_WC: the camera looks along +z, x across the width.
bool InFrustum(const planner::CameraParams& camera,
               const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  const double tan_y = std::tan(0.5 * camera.fov_y);
  const double tan_x = tan_y * camera.width / camera.height;
  return p_C.z() >= camera.range_min && p_C.z() <= camera.range_max &&
         std::abs(p_C.x()) <= p_C.z() * tan_x &&
         std::abs(p_C.y()) <= p_C.z() * tan_y;
}

struct Case {
  std::string strategy;
  std::uint64_t seed;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.strategy << " seed " << c.seed;
}

class TipCameraPlanTest : public ::testing::TestWithParam<Case> {};

void ExpectAValidForceClosureGrasp(const Scene& scene, const PlanResult& r);

TEST_P(TipCameraPlanTest, ReachesForceClosureSeeingOnlyPartOfTheTarget) {
  const Scene scene = TeapotU();
  PlanRunRequest request;
  request.strategy = GetParam().strategy;
  request.seed = GetParam().seed;
  const PlanRun run = RunPlan(scene, request);
  ASSERT_EQ(run.visibility, VisibilityMode::kTipCamera);  // The default.
  const PlanResult& r = run.result;
  ASSERT_EQ(r.status, PlanResult::Status::kForceClosure) << r.message;
  EXPECT_GT(r.metrics.epsilon, 0.0);

  // Only part of the teapot was ever seen, and the tip had to probe for it.
  EXPECT_GT(run.visible_vertices, 0);
  EXPECT_LT(run.visible_vertices, run.target_vertices / 2);
  int probing = 0;
  for (const planner::PlannedKnot& k : r.knots) probing += k.probing;
  EXPECT_GT(probing, 0);

  // Every vertex marked visible lay in the camera's frustum at some pose it
  // took: at a knot or on the insertion path (the base slid back along its
  // z axis by up to request.insertion_distance).
  std::vector<Eigen::Isometry3d> poses;
  for (const planner::PlannedKnot& k : r.knots) {
    poses.push_back(planner::ComputeFrames(scene.arm, k.C).X_WF.back());
  }
  planner::ArmModel slid = scene.arm;
  const Eigen::Vector3d back_W = -scene.arm.X_WBase.linear().col(2);
  for (double d = 0.0; d <= request.insertion_distance + 1e-9;
       d += request.insertion_step) {
    slid.X_WBase = scene.arm.X_WBase;
    slid.X_WBase.translation() += d * back_W;
    poses.push_back(planner::ComputeFrames(slid, scene.initial).X_WF.back());
  }
  ASSERT_EQ(run.visible.size(), scene.target.mesh_W.vertices.size());
  for (size_t v = 0; v < run.visible.size(); ++v) {
    if (!run.visible[v]) continue;
    bool in_view = false;
    for (const Eigen::Isometry3d& X_WC : poses) {
      if (InFrustum(scene.camera, X_WC, scene.target.mesh_W.vertices[v])) {
        in_view = true;
        break;
      }
    }
    EXPECT_TRUE(in_view) << "vertex " << v << " marked visible, never in view";
  }

  planner::testing::ExpectMetricsConsistent(scene, r);
  planner::testing::ExpectWholePathFeasible(scene, r);
}

INSTANTIATE_TEST_SUITE_P(
    Strategies, TipCameraPlanTest,
    ::testing::Values(Case{"nearest", 1}, Case{"farthest", 1},
                      Case{"random", 1}, Case{"random", 2}, Case{"random", 3}),
    [](const ::testing::TestParamInfo<Case>& param_info) {
      return param_info.param.strategy + std::to_string(param_info.param.seed);
    });

// A generated scene (tendril-scenes --seed 8, s0032: a 26-triangle
// polyhedron in a shelf niche under a roof) whose tip-camera grasp every
// other phase leaves open: the exploring tree (PlannerOptions::
// explore_samples) closes it, and the plan stays feasible throughout.
// PlannerOptions::regrasp_strategy's second round of regrasps closes it
// without the tree, so both run without that round here; the test below
// checks the round on the same scene.
TEST(TipCameraPlanTest, ExploringForClosureClosesWhatTheOtherPhasesLeaveOpen) {
  const Scene scene = TestScene("s0032_shelf_niche.yaml");
  PlanRunRequest request;
  request.strategy = "nearest";
  request.regrasp_strategy = "none";
  request.explore_samples = 0;
  const PlanRun without = RunPlan(scene, request);
  ASSERT_EQ(without.visibility, VisibilityMode::kTipCamera);
  EXPECT_EQ(without.result.status, PlanResult::Status::kNoForceClosure)
      << without.result.message;

  request.explore_samples.reset();  // The default.
  const PlanRun with = RunPlan(scene, request);
  ExpectAValidForceClosureGrasp(scene, with.result);
}

// The same scene with the default second round and no exploring tree: the
// nearest round leaves it open as above, and the farthest round (its
// attempts after the first round's) closes it.
TEST(TipCameraPlanTest, TheSecondRoundClosesWhatTheNearestRoundLeavesOpen) {
  const Scene scene = TestScene("s0032_shelf_niche.yaml");
  PlanRunRequest request;
  request.strategy = "nearest";
  request.explore_samples = 0;
  request.regrasp_strategy = "none";
  // The first round as it was made, without the return to its best attempt.
  request.return_to_best_attempt = false;
  const PlanRun first = RunPlan(scene, request);
  ASSERT_EQ(first.result.status, PlanResult::Status::kNoForceClosure);
  request.return_to_best_attempt.reset();
  request.regrasp_strategy.reset();  // The default: farthest.
  const PlanRun both = RunPlan(scene, request);
  ExpectAValidForceClosureGrasp(scene, both.result);
  EXPECT_GT(both.result.attempts, first.result.attempts);
  EXPECT_EQ(both.result.last_sweep_strategy,
            planner::VertexStrategy::kFarthest);
  // The first round is kept knot for knot.
  ASSERT_GT(both.result.knots.size(), first.result.knots.size());
  for (size_t k = 0; k < first.result.knots.size(); ++k) {
    ASSERT_EQ(planner::ConfigurationDistance(scene.arm, both.result.knots[k].C,
                                             first.result.knots[k].C),
              0.0)
        << "knot " << k;
  }
}

// A generated scene (tendril-scenes --seed 8, s0000: an 8-vertex box on an
// open table, a 5-section arm) whose corners the tip camera never sees: the
// arm wraps the box by probing, but with nothing seen no closing phase may
// run. Touch (PlannerOptions::touch_radius) makes the felt corners known,
// and the grasp closes.
TEST(TipCameraPlanTest, TouchMakesKnownWhatTheCameraNeverSaw) {
  const Scene scene = TestScene("s0000_table.yaml");
  PlanRunRequest request;
  request.strategy = "nearest";
  request.touch_radius = 0.0;
  const PlanRun without = RunPlan(scene, request);
  ASSERT_EQ(without.visibility, VisibilityMode::kTipCamera);
  EXPECT_EQ(without.visible_vertices, 0);
  EXPECT_EQ(without.result.felt_vertices, 0);
  EXPECT_FALSE(without.result.relied_on_touch);
  EXPECT_EQ(without.result.status, PlanResult::Status::kNoForceClosure)
      << without.result.message;
  EXPECT_GE(without.result.contacts.size(), 3u);  // Touching, not knowing.

  request.touch_radius.reset();  // The default.
  const PlanRun with = RunPlan(scene, request);
  EXPECT_GT(with.result.felt_vertices, 0);
  EXPECT_TRUE(with.result.relied_on_touch);
  ExpectAValidForceClosureGrasp(scene, with.result);
}

// The grasp closes (ε > 0), closure holds again when tested independently,
// and every knot and motion of the plan is feasible.
void ExpectAValidForceClosureGrasp(const Scene& scene, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanResult::Status::kForceClosure) << r.message;
  EXPECT_GT(r.metrics.epsilon, 0.0);
  // Force closure tested again, on the contacts the plan reports, with the
  // uncached test and torques about another point: whether the origin lies
  // inside the wrench hull does not depend on the point (a change of it is
  // an invertible linear map of the wrenches).
  std::vector<planner::GraspContact> contacts;
  for (const planner::Contact& c : r.contacts) {
    contacts.push_back({c.point_W, c.normal_W});
  }
  planner::ForceClosureRequest fc;
  fc.friction = scene.contact.friction;
  for (const Eigen::Vector3d& v : scene.target.mesh_W.vertices) {
    fc.centroid_W +=
        v / static_cast<double>(scene.target.mesh_W.vertices.size());
  }
  fc.radius = 0.1;
  EXPECT_TRUE(
      planner::EvaluateForceClosureUncached(contacts, fc).force_closure);
  planner::testing::ExpectMetricsConsistent(scene, r);
  planner::testing::ExpectWholePathFeasible(scene, r);
}

}  // namespace
}  // namespace tendril::tools
