#include "tendril/planner/grasp_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "brute_force_geometry.h"
#include "planner_test_scenes.h"
#include "tendril/planner/configuration.h"
#include "tendril/planner/kinematics.h"
#include "tendril/planner/scene_loader.h"

namespace tendril::planner {
namespace {

using brute::BruteMesh;
using brute::BruteObstacle;
using brute::PointGroups;

Scene TeapotU() {
  return LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                   "/deploy/scenes/teapot_u.yaml");
}

// The engine's stated error bound (FeasibilityOptions::resolution) plus the
// motion sampling bound (half of KnotRequest::motion_resolution) and the
// brute force's own sample spacing.
constexpr double kSlack = 1e-4 + 0.5e-3 + 0.5e-3;
constexpr double kSpacing = 5e-4;

// Independent verdict on C: the smallest obstacle gap, target gap and
// self-distance margin over dense backbone samples.
struct BruteVerdict {
  double obstacle_gap = brute::kInf;
  double target_gap = brute::kInf;
  double self_margin = brute::kInf;
};

BruteVerdict Judge(const Scene& scene, const BruteMesh& target,
                   const std::vector<BruteObstacle>& obstacles,
                   const Configuration& C) {
  const ArmFrames frames = ComputeFrames(scene.arm, C);
  const int n = scene.arm.num_sections();
  std::vector<PointGroups> samples;
  for (int k = 0; k < n; ++k) {
    samples.emplace_back(
        brute::SampleArc(frames, C, k, 0.0, C[k].length, kSpacing));
  }
  BruteVerdict v;
  for (int k = 0; k < n; ++k) {
    const double w = scene.arm.sections[k].radius;
    v.target_gap =
        std::min(v.target_gap, target.MinDistance(samples[k], 1.0) - w);
    for (const BruteObstacle& o : obstacles) {
      v.obstacle_gap =
          std::min(v.obstacle_gap, o.MinDistance(samples[k], 1.0) - w);
    }
    for (int j = k + 2; j < n; ++j) {
      const double d = brute::MinDistance(samples[k], samples[j], 1.0);
      v.self_margin =
          std::min(v.self_margin, d - w - scene.arm.sections[j].radius);
    }
  }
  return v;
}

void ExpectWholePathFeasible(const Scene& scene, const PlanResult& result) {
  const BruteMesh target(scene.target.mesh_W);
  std::vector<BruteObstacle> obstacles;
  for (const Obstacle& o : scene.obstacles) obstacles.emplace_back(o);
  const double tol = scene.contact.penetration_tolerance;
  int judged = 0;
  for (size_t j = 0; j < result.knots.size(); ++j) {
    const Configuration& B = result.knots[j].C;
    ASSERT_TRUE(WithinLimits(scene.arm, B)) << "knot " << j;
    // The knot, and the straight line from the previous one at samples no
    // tip moves more than 1 mm apart.
    int steps = 1;
    if (j > 0) {
      const Configuration& A = result.knots[j - 1].C;
      steps = std::max(1, static_cast<int>(std::ceil(
                              ConfigurationDistance(scene.arm, A, B) / 1e-3)));
    }
    for (int s = 1; s <= steps; ++s) {
      const Configuration C =
          j == 0 ? B : Interpolate(result.knots[j - 1].C, B, double(s) / steps);
      const BruteVerdict v = Judge(scene, target, obstacles, C);
      ++judged;
      ASSERT_GT(v.obstacle_gap, -kSlack) << "knot " << j << " step " << s;
      ASSERT_GT(v.target_gap, -tol - kSlack) << "knot " << j << " step " << s;
      ASSERT_GT(v.self_margin, -kSlack) << "knot " << j << " step " << s;
    }
  }
  EXPECT_GT(judged, static_cast<int>(result.knots.size()) - 1);
}

void ExpectMetricsConsistent(const Scene& scene, const PlanResult& r) {
  ASSERT_FALSE(r.knots.empty());
  EXPECT_EQ(r.metrics.knots, static_cast<int>(r.knots.size()) - 1);
  EXPECT_EQ(r.knots.front().moved_section, -1);
  std::vector<Configuration> path;
  std::int64_t checks = 0;
  for (const PlannedKnot& k : r.knots) {
    path.push_back(k.C);
    checks += k.collision_checks;
    const auto tips = TipPoints(scene.arm, k.C);
    for (size_t i = 0; i < tips.size(); ++i) {
      EXPECT_LT((tips[i] - k.tips_W[i]).norm(), 1e-12);
    }
  }
  EXPECT_NEAR(r.metrics.path_length_m, PathLength(scene.arm, path), 1e-12);
  EXPECT_LE(checks, r.total_collision_checks);
  if (r.metrics.knots > 0) {
    EXPECT_NEAR(r.metrics.avg_collision_checks_per_knot,
                double(r.total_collision_checks) / r.metrics.knots, 1e-9);
    EXPECT_NEAR(r.metrics.planning_time_per_knot_ms,
                1e3 * r.metrics.total_planning_time_s / r.metrics.knots, 1e-9);
  }
  EXPECT_EQ(r.metrics.epsilon, r.force_closure.epsilon);
  EXPECT_EQ(r.status == PlanResult::Status::kForceClosure,
            r.force_closure.force_closure);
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
  ASSERT_EQ(a.knots.size(), b.knots.size());
  for (size_t k = 0; k < a.knots.size(); ++k) {
    EXPECT_EQ(a.knots[k].C, b.knots[k].C) << "knot " << k;
  }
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
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(r.metrics.knots, 0);
  EXPECT_EQ(r.outcome_counts[static_cast<int>(KnotOutcome::kNoVisibleVertex)],
            scene.arm.num_sections());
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
