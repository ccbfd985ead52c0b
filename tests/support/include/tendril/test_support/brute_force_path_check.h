#pragma once

// Independent whole-path checks of a PlanResult for tests: every knot and
// every straight-line interpolation between successive knots judged by the
// brute force of brute_force_geometry.h (not by the engine that planned
// them), and the metrics recomputed from the knots.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tendril/model/configuration.h"
#include "tendril/model/kinematics.h"
#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/test_support/brute_force_geometry.h"

namespace tendril::planner::testing {

using brute::BruteMesh;
using brute::BruteObstacle;
using brute::PointGroups;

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

inline BruteVerdict Judge(const Scene& scene, const BruteMesh& target,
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

inline void ExpectWholePathFeasible(const Scene& scene,
                                    const PlanResult& result) {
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

inline void ExpectMetricsConsistent(const Scene& scene, const PlanResult& r) {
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

}  // namespace tendril::planner::testing
