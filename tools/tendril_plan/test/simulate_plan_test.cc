// End to end, offline: a task scene (unknown target) planned from what the
// fusion plugin made of the tip camera simulated from the world scene
// (tendril-plan TASK --simulate WORLD). The plan is judged against the TRUE
// world by the suite's brute force of every knot and straight-line
// interpolation; the planner never saw the world's target mesh or its
// extra obstacles.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/test_support/brute_force_geometry.h"
#include "tendril_plan/plan_runner.h"
#include "tendril_suite/suite_runner.h"

namespace tendril::tools {
namespace {

using planner::PlanResult;
using planner::Scene;

const std::string kPairs =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/pairs/";

struct Pair {
  Scene task, world;
};

Pair Load(const std::string& name) {
  return {planner::LoadScene(kPairs + name + ".task.yaml"),
          planner::LoadScene(kPairs + name + ".world.yaml")};
}

PlanRun Simulate(const Pair& pair, const char* strategy = nullptr) {
  PlanRunRequest request;
  if (strategy != nullptr) request.strategy = strategy;
  request.world = &pair.world;
  return RunPlan(pair.task, request);
}

// Exact distance from p to triangle abc, by sampling-free projection (the
// brute force's own point-triangle distance).
double Distance(const planner::TriangleMesh& m, const Eigen::Vector3i& t,
                const Eigen::Vector3d& p) {
  return planner::brute::PointTriangleDistance(
      p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
}

// Every contact lies on an observed part of the mesh the planner had: some
// triangle with its three vertices observed passes through the contact
// point (brute force over all triangles).
void ExpectContactsOnObservedSurface(const PlanRun& run) {
  const planner::TriangleMesh& m = run.planner_mesh;
  ASSERT_FALSE(m.triangles.empty());
  for (const planner::Contact& c : run.result.contacts) {
    double nearest = 1e300, nearest_observed = 1e300;
    for (const Eigen::Vector3i& t : m.triangles) {
      const double d = Distance(m, t, c.point_W);
      nearest = std::min(nearest, d);
      if (m.visible[t[0]] && m.visible[t[1]] && m.visible[t[2]]) {
        nearest_observed = std::min(nearest_observed, d);
      }
    }
    EXPECT_LT(nearest, 1e-6) << "contact not on the planner's mesh";
    EXPECT_LT(nearest_observed, 1e-6)
        << "contact of section " << c.section + 1 << " on an unseen part";
  }
}

void Report(const char* name, const PlanRun& run) {
  const PlanResult& r = run.result;
  std::printf(
      "%s: %s, %d knots, planning %.1f ms/knot, perception %.1f ms/frame "
      "(%d frames), %d/%d fused vertices observed, %zu contacts\n",
      name, planner::PlanStatusName(r.status), r.metrics.knots,
      r.metrics.planning_time_per_knot_ms,
      1e3 * run.camera_time_s / std::max(1, run.camera_observations),
      run.camera_observations, run.visible_vertices, run.target_vertices,
      r.contacts.size());
  ::testing::Test::RecordProperty("plan_status",
                                  planner::PlanStatusName(r.status));
  ::testing::Test::RecordProperty("knots", r.metrics.knots);
}

TEST(SimulatePlanTest, TeapotUFromTheTaskSceneIsValidInTheTrueWorld) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  const Pair pair = Load("teapot_u");
  const PlanRun run = Simulate(pair);
  Report("teapot_u", run);
  ASSERT_NE(run.result.status, PlanResult::Status::kFailed)
      << run.result.message;
  EXPECT_GT(run.result.metrics.knots, 10);
  EXPECT_GT(run.visible_vertices, 300) << "fusion observed too little";
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  EXPECT_GT(judged, run.result.metrics.knots);
  ExpectContactsOnObservedSurface(run);
  // Force closure is not asserted for nearest: from the fused mesh it ends
  // short of it (docs/perception.md); random with seed 1 reaches it (next).
}

TEST(SimulatePlanTest, TeapotURandomReachesForceClosureFromTheTaskScene) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  // Deterministic: seeded noise and strategy, knot-count-based mesh
  // updates; measured 366 knots, epsilon 0.0138, 7 contacts.
  const Pair pair = Load("teapot_u");
  const PlanRun run = Simulate(pair, "random");
  Report("teapot_u random", run);
  EXPECT_EQ(run.result.status, PlanResult::Status::kForceClosure)
      << run.result.message;
  EXPECT_GT(run.result.force_closure.epsilon, 0.0);
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  ExpectContactsOnObservedSurface(run);
}

// The other pairs, which end short of force closure (docs/perception.md),
// still plan only what is valid in the true world, with every contact on
// an observed surface. duck_posts' 6 cm tip section probes by curling in
// 0.45 mm steps (PlannerOptions::probe_small_steps) along the duck's flank.
TEST(SimulatePlanTest, DuckPostsAndBottleBinPlansAreValidInTheTrueWorld) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  for (const char* name : {"duck_posts", "bottle_bin"}) {
    SCOPED_TRACE(name);
    const Pair pair = Load(name);
    const PlanRun run = Simulate(pair, "nearest");
    Report(name, run);
    ASSERT_NE(run.result.status, PlanResult::Status::kFailed)
        << run.result.message;
    EXPECT_GT(run.result.metrics.knots, 10);
    int judged = 0;
    EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
    EXPECT_GT(judged, run.result.metrics.knots);
    ExpectContactsOnObservedSurface(run);
  }
}

TEST(SimulatePlanTest, UnmodelledCanIsMappedAndNeverHit) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  const Pair pair = Load("teapot_clutter");
  ASSERT_EQ(pair.world.obstacles.size(), pair.task.obstacles.size() + 1);
  const PlanRun run = Simulate(pair);
  Report("teapot_clutter", run);
  ASSERT_NE(run.result.status, PlanResult::Status::kFailed)
      << run.result.message;
  // The can (radius 0.02, height 0.12 at x = -0.15, y = 0.20) is in the
  // map: some occupied cell within a cell of its surface.
  int on_can = 0;
  for (const Eigen::Vector3d& c : run.occupied_cells_W) {
    on_can += std::hypot(c.x() + 0.15, c.y() - 0.20) < 0.02 + 0.03 &&
              c.z() < 0.12 + 0.03;
  }
  std::printf("teapot_clutter: %zu occupied cells, %d on the can\n",
              run.occupied_cells_W.size(), on_can);
  EXPECT_GT(on_can, 0) << "the unmodelled can is not in the map";
  // Never hit: the brute force judges against the world, can included.
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  ExpectContactsOnObservedSurface(run);
}

}  // namespace
}  // namespace tendril::tools
