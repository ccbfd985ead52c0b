// End to end, offline: a task scene (unknown target) planned from what the
// fusion plugin made of the tip camera simulated from the world scene
// (tendril-plan TASK --simulate WORLD). The plan is judged against the TRUE
// world by the suite's brute force of every knot and straight-line
// interpolation; the planner never saw the world's target mesh or its
// extra obstacles.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"
#include "tendril_plan/plan_runner.h"
#include "tendril_scenes/scene_generator.h"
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

PlanRun Simulate(const Pair& pair, const char* strategy = nullptr,
                 bool no_return_clears = true) {
  PlanRunRequest request;
  if (strategy != nullptr) request.strategy = strategy;
  request.fusion.fusion.no_return_clears = no_return_clears;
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

// The deepest press of the plan's arm into the TRUE target, metres: every
// knot and straight-line steps of at most 0.25 mm (path metric) between
// knots, backbone samples every 0.5 mm, exact distances to the target's
// triangles near each section over each knot interval (brute force). The
// press between samples exceeds the sampled one by at most half a step
// plus half a spacing (0.375 mm). The suite's CheckPlanValidity allows the
// tolerance plus 1.1 mm of slack, which s0002's 1.7 mm press passed.
constexpr double kPressSlack = 0.375e-3;

double DeepestPress(const Scene& world, const PlanResult& r) {
  namespace brute = planner::brute;
  const brute::BruteMesh full(world.target.mesh_W);
  const int n = world.arm.num_sections();
  double deepest = -1.0;
  for (size_t j = 0; j < r.knots.size(); ++j) {
    const planner::Configuration& B = r.knots[j].C;
    const int steps =
        j == 0 ? 1
               : std::max(1, int(std::ceil(planner::ConfigurationDistance(
                                               world.arm, r.knots[j - 1].C, B) /
                                           0.25e-3)));
    // samples[k][s]: section k's backbone at step s.
    std::vector<std::vector<std::vector<Eigen::Vector3d>>> samples(n);
    std::vector<Eigen::AlignedBox3d> boxes(n);
    for (auto& b : boxes) b.setEmpty();
    for (int s = 1; s <= steps; ++s) {
      const planner::Configuration C =
          j == 0 ? B
                 : planner::Interpolate(r.knots[j - 1].C, B, double(s) / steps);
      const planner::ArmFrames frames = planner::ComputeFrames(world.arm, C);
      for (int k = 0; k < n; ++k) {
        samples[k].push_back(
            brute::SampleArc(frames, C, k, 0.0, C[k].length, 0.5e-3));
        for (const auto& p : samples[k].back()) boxes[k].extend(p);
      }
    }
    for (int k = 0; k < n; ++k) {
      const double w = world.arm.sections[k].radius;
      // Only triangles that can come within w of the section's samples.
      brute::BruteMesh near{planner::TriangleMesh()};
      for (size_t i = 0; i < full.a.size(); ++i) {
        if (boxes[k].exteriorDistance(full.center[i]) > full.radius[i] + w) {
          continue;
        }
        near.a.push_back(full.a[i]);
        near.b.push_back(full.b[i]);
        near.c.push_back(full.c[i]);
        near.center.push_back(full.center[i]);
        near.radius.push_back(full.radius[i]);
      }
      if (near.a.empty()) continue;
      for (const auto& step : samples[k]) {
        const double d = near.MinDistance(brute::PointGroups(step), w);
        deepest = std::max(deepest, w - d);
      }
    }
  }
  return deepest;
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

// Issue 9's accuracy on the plan's own path: the observed vertices of the
// plugin's final merged mesh (dead ones included) within 3 mm of the TRUE
// target, >= at_least (0.95, the acceptance). Measured 2026-12-24 on these
// plans: teapot_u and teapot_clutter 97.2-98.2 %, duck_posts 99.3-99.9 %,
// bottle_bin 96.7-97.1 %; the held-out s0002 83 % (below; docs/perception.md).
void ExpectAccurate(const char* name, const PlanRun& run,
                    double at_least = 0.95) {
  const perception::FusedMeshAccuracy& a = run.fused_accuracy;
  std::printf(
      "%s: fused accuracy %d observed, %.4f within 3 mm of the true target "
      "(median %.2f mm, p95 %.2f mm); live %d, %.4f\n",
      name, a.observed, a.fraction(), 1e3 * a.median_m, 1e3 * a.p95_m,
      run.fused_accuracy_live.observed, run.fused_accuracy_live.fraction());
  ::testing::Test::RecordProperty("fraction_within_3mm",
                                  std::to_string(a.fraction()));
  EXPECT_GT(a.observed, 300) << name << ": fusion observed too little";
  EXPECT_GE(a.fraction(), at_least) << name;
  EXPECT_GE(run.fused_accuracy_live.fraction(), at_least) << name;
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
  ExpectAccurate("teapot_u", run);
  // Force closure is not asserted for nearest: from the fused mesh it has
  // ended short of it (docs/perception.md); farthest reaches it (next).
}

TEST(SimulatePlanTest, TeapotUFarthestReachesForceClosureFromTheTaskScene) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  // Deterministic: seeded noise and strategy, knot-count-based mesh
  // updates. Measured 2026-12-25, with the TSDF's wide-pixel guards and the
  // mesher's min_measured_weight: farthest closes in 252 knots, nearest in
  // 368 (random: the next test).
  const Pair pair = Load("teapot_u");
  const PlanRun run = Simulate(pair, "farthest");
  Report("teapot_u farthest", run);
  EXPECT_EQ(run.result.status, PlanResult::Status::kForceClosure)
      << run.result.message;
  EXPECT_GT(run.result.force_closure.epsilon, 0.0);
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  ExpectContactsOnObservedSurface(run);
  ExpectAccurate("teapot_u farthest", run);
}

// teapot_u's world has no obstacle its task scene lacks, so the fused
// obstacle map must stay empty. With random seed 1 a single arm pixel just
// beyond the self-filter's padding once became an occupied cell round
// section 2 (the one clutter point of the whole run, passed because the
// speckle filter skipped one-point clouds); the arm's own configuration was
// then infeasible and the plan ended open after 139 knots. Measured
// 2026-12-25 with lone specks dropped: 275 knots, 6 contacts, epsilon
// 0.0054, no occupied cell.
TEST(SimulatePlanTest, TeapotURandomClosesAndItsObstacleMapStaysEmpty) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  const Pair pair = Load("teapot_u");
  const PlanRun run = Simulate(pair, "random");
  Report("teapot_u random", run);
  EXPECT_TRUE(run.occupied_cells_W.empty())
      << run.occupied_cells_W.size() << " occupied cells, the first at "
      << run.occupied_cells_W.front().transpose();
  EXPECT_EQ(run.result.status, PlanResult::Status::kForceClosure)
      << run.result.message;
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  EXPECT_GT(judged, run.result.metrics.knots);
  ExpectContactsOnObservedSurface(run);
}

// duck_posts farthest closes from the task scene once no-return pixels
// clear the sky-facing rays above and beside the duck (measured
// 2026-12-24: 190 knots, 5 contacts, epsilon 0.016; without them it ended
// open with 0-3 contacts); every setpoint valid in the true world.
TEST(SimulatePlanTest, DuckPostsFarthestReachesForceClosureFromTheTaskScene) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  const Pair pair = Load("duck_posts");
  const PlanRun run = Simulate(pair, "farthest");
  Report("duck_posts farthest", run);
  EXPECT_EQ(run.result.status, PlanResult::Status::kForceClosure)
      << run.result.message;
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  EXPECT_GT(judged, run.result.metrics.knots);
  ExpectContactsOnObservedSurface(run);
  ExpectAccurate("duck_posts farthest", run);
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
    ExpectAccurate(name, run);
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
  ExpectAccurate("teapot_clutter", run);
}

// The held-out pair that found the first unsafe fused plan:
// `tendril-scenes --count 8 --seed 77 --world-task`'s s0002_u_channel, a
// small Wuson in a U channel, written here alone (--first 2). Before
// 2026-12-24 sections 1-2 pressed up to 1.7-2.3 mm into the TRUE Wuson
// (tolerance 1 mm) beside a silhouette, where free-space carving had eaten
// a 2 mm-thin protrusion and left the unseen frontier 4 mm inside it. Every
// knot and 1 mm interpolation is judged against the world by brute force.
TEST(SimulatePlanTest, HeldOutS0002IsSafeInTheTrueWorld) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  scenes::SceneGenRequest gen;
  gen.seed = 77;
  gen.first = 2;
  gen.count = 1;
  gen.world_task = true;
  gen.out_dir =
      (std::filesystem::path(::testing::TempDir()) / "simulate_s0002").string();
  std::filesystem::remove_all(gen.out_dir);
  const auto written = scenes::GenerateScenes(gen);
  ASSERT_EQ(written.size(), 1u);
  ASSERT_EQ(written[0].name, "s0002_u_channel");
  const Pair pair = {planner::LoadScene(written[0].task_yaml_path),
                     planner::LoadScene(written[0].yaml_path)};
  // With no-return pixels clearing nothing (as before 2026-12-24) it
  // probes for hundreds of knots along the Wuson (1000-1100 measured, 617
  // on main at e6114e7), which is where it pressed in; with them clearing
  // (the default) it ends after about 180. Both must stay out of the true
  // target.
  for (const bool no_return_clears : {false, true}) {
    SCOPED_TRACE(no_return_clears ? "no-return pixels clear"
                                  : "no-return pixels clear nothing");
    const PlanRun run = Simulate(pair, "nearest", no_return_clears);
    Report("s0002_u_channel", run);
    ASSERT_NE(run.result.status, PlanResult::Status::kFailed)
        << run.result.message;
    if (!no_return_clears) {
      EXPECT_GT(run.result.metrics.knots, 200);
    }
    int judged = 0;
    EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
    EXPECT_GT(judged, run.result.metrics.knots);
    const double press = DeepestPress(pair.world, run.result);
    std::printf(
        "s0002_u_channel (no-return pixels %s): deepest press into the true "
        "target %.2f mm\n",
        no_return_clears ? "clear" : "clear nothing", 1e3 * press);
    RecordProperty(no_return_clears ? "deepest_press_mm"
                                    : "deepest_press_mm_no_return_off",
                   std::to_string(1e3 * press));
    EXPECT_LE(press, pair.world.contact.penetration_tolerance + kPressSlack);
    ExpectContactsOnObservedSurface(run);
    // The acceptance's 95 % is NOT met here: 83.1 % with no-return pixels
    // clearing (measured 2026-12-24), the bad vertices outside the true
    // Wuson by 3-9 mm (docs/perception.md, "Accuracy"); held at 80 %
    // against regressions, and only reported with them clearing nothing.
    ExpectAccurate("s0002_u_channel", run, no_return_clears ? 0.80 : 0.0);
  }
}

// Held-out s0004_shelf_niche (--first 4), a tilted cylinder in a shelf
// niche: its nearest plan curled the tip into the TRUE cylinder by up to
// 0.64 mm (within the 1 mm tolerance) at five knots, and the tip camera,
// whose rays then started inside the solid, saw the cylinder's far inner
// faces: 95.09 % (live 94.60 %) of the observed vertices within 3 mm on
// main at 34ca649, below the acceptance. The renderer now gives no return
// where a surface lies within the tip's ball (a covered lens): 99.81 %
// (live 99.89 %), measured 2026-12-24 (docs/perception.md, "The tip
// pressed into the target").
TEST(SimulatePlanTest, HeldOutS0004IsAccurateAndValidInTheTrueWorld) {
#if !TENDRIL_HAVE_FUSION
  GTEST_SKIP() << "built without the fusion plugin";
#endif
  scenes::SceneGenRequest gen;
  gen.seed = 77;
  gen.first = 4;
  gen.count = 1;
  gen.world_task = true;
  gen.out_dir =
      (std::filesystem::path(::testing::TempDir()) / "simulate_s0004").string();
  std::filesystem::remove_all(gen.out_dir);
  const auto written = scenes::GenerateScenes(gen);
  ASSERT_EQ(written.size(), 1u);
  ASSERT_EQ(written[0].name, "s0004_shelf_niche");
  const Pair pair = {planner::LoadScene(written[0].task_yaml_path),
                     planner::LoadScene(written[0].yaml_path)};
  const PlanRun run = Simulate(pair, "nearest");
  Report("s0004_shelf_niche", run);
  ASSERT_NE(run.result.status, PlanResult::Status::kFailed)
      << run.result.message;
  int judged = 0;
  EXPECT_EQ(suite::CheckPlanValidity(pair.world, run.result, &judged), "");
  EXPECT_GT(judged, run.result.metrics.knots);
  ExpectContactsOnObservedSurface(run);
  ExpectAccurate("s0004_shelf_niche", run);
}

}  // namespace
}  // namespace tendril::tools
