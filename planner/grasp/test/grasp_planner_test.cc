#include "tendril/planner/grasp_planner.h"

#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_path_check.h"
#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using brute::BruteMesh;
using brute::BruteObstacle;
using testing::ExpectMetricsConsistent;
using testing::Judge;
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

TEST(GraspPlannerTest, BlindArmProbesTipFirstThenStops) {
  // Nothing is ever seen: the tip section curls (and then extends) probe
  // step by probe step while the sections behind it hold; once the tip
  // cannot probe on, the sections behind it probe in turn (the one whose
  // tip is nearest the teapot first). Planning ends within the step
  // budgets without force closure. (Without touch: an arm that relies on
  // what it felt closes on it, see TouchClosesWhatABlindArmWraps.)
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.touch_radius = 0.0;
  const PlanResult r = PlanGrasp({scene}, options);
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  ASSERT_GT(r.metrics.knots, 0);
  const int tip = scene.arm.num_sections() - 1;
  std::vector<int> moves(tip + 1, 0);
  size_t first_behind = r.knots.size();
  for (size_t k = 1; k < r.knots.size(); ++k) {
    const PlannedKnot& knot = r.knots[k];
    EXPECT_TRUE(knot.probing) << k;
    ++moves[knot.moved_section];
    if (knot.moved_section != tip) {
      first_behind = std::min(first_behind, k);
    } else if (first_behind == r.knots.size()) {
      // Before any section behind it moves, only the tip does.
      for (int i = 0; i < tip; ++i) {
        EXPECT_EQ(knot.C[i].length, scene.initial[i].length) << k;
        EXPECT_EQ(knot.C[i].curvature, scene.initial[i].curvature) << k;
      }
    }
  }
  for (int i = 0; i <= tip; ++i) {
    EXPECT_LE(moves[i], StepBudget(scene.arm.sections[i], options.step)) << i;
  }
  ASSERT_GT(first_behind, 1u);
  // The tip's curl turned it toward the teapot (world -x at C0).
  const Eigen::Vector3d t0 =
      ComputeFrames(scene.arm, r.knots.front().C).X_WF.back().linear().col(2);
  const Eigen::Vector3d t1 =
      ComputeFrames(scene.arm, r.knots[first_behind - 1].C)
          .X_WF.back()
          .linear()
          .col(2);
  EXPECT_LT(t1.x(), t0.x() - 0.5);
}

TEST(GraspPlannerTest, WithoutProbingBehindOnlyTheTipProbes) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.probe_with_any_section = false;
  options.touch_radius = 0.0;
  const PlanResult r = PlanGrasp({scene}, options);
  ASSERT_GT(r.metrics.knots, 0);
  for (size_t k = 1; k < r.knots.size(); ++k) {
    EXPECT_EQ(r.knots[k].moved_section, scene.arm.num_sections() - 1) << k;
  }
}

// The blind arm of BlindArmProbesTipFirstThenStops, with touch: after its
// probing sweep it relies on the vertices near its contacts, which then
// count as seen, and closes on them. Every vertex it takes as seen lies
// within the touch radius of a contact of some knot (brute force).
TEST(GraspPlannerTest, TouchClosesWhatABlindArmWraps) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  const PlannerOptions options = PlannerOptions::FromScene(scene);
  ASSERT_GT(options.touch_radius, 0.0);
  const PlanResult r = PlanGrasp({scene}, options);
  EXPECT_EQ(r.status, PlanResult::Status::kForceClosure) << r.message;
  EXPECT_GT(r.metrics.epsilon, 0.0);
  // The felt vertices by brute force over every knot's contacts.
  int felt = 0;
  for (const Eigen::Vector3d& v : scene.target.mesh_W.vertices) {
    bool near = false;
    for (const PlannedKnot& knot : r.knots) {
      for (const Contact& c : knot.contacts) {
        near = near || (v - c.point_W).norm() <= options.touch_radius;
      }
    }
    felt += near ? 1 : 0;
  }
  EXPECT_GT(felt, 0);
  EXPECT_EQ(r.felt_vertices, felt);
  EXPECT_TRUE(r.relied_on_touch);
  ExpectWholePathFeasible(scene, r);
  ExpectMetricsConsistent(scene, r);
}

// A box target centred at angle θ around the unit arm's stick (along +z,
// bending toward +x at φ = 0), at height z and distance r from the axis.
Scene TargetAround(double theta, double r = 0.1, double z = 0.15) {
  const Eigen::Vector3d c(r * std::cos(theta), r * std::sin(theta), z);
  const Eigen::Vector3d half(0.02, 0.02, 0.02);
  return testing::ArmScene(3, 0.01, c - half, c + half);
}

TEST(FacingPhiTest, TurnsTheBendingPlaneToFaceTheCentroid) {
  for (double theta : {0.3, 1.2, 2.0, 3.0, -0.7, -2.5}) {
    const Scene scene = TargetAround(theta);
    const std::optional<double> phi =
        FacingPhi(scene.arm, scene.initial, scene.target.mesh_W);
    ASSERT_TRUE(phi) << theta;
    Configuration turned = scene.initial;
    turned[0].phi = *phi;
    const SectionPlane plane =
        ComputeSectionPlane(ComputeFrames(scene.arm, turned), 0);
    // The plane now bends straight at the box's centre (its surface
    // centroid, by symmetry).
    EXPECT_NEAR(plane.x_W.x(), std::cos(theta), 1e-9) << theta;
    EXPECT_NEAR(plane.x_W.y(), std::sin(theta), 1e-9) << theta;
    EXPECT_LE(std::abs(*phi), M_PI + 1e-12) << theta;
  }
}

TEST(FacingPhiTest, NoTurnWhenNoneIsNeededOrPossible) {
  const Scene aligned = TargetAround(0.01);
  EXPECT_FALSE(
      FacingPhi(aligned.arm, aligned.initial, aligned.target.mesh_W, 0.05));
  EXPECT_TRUE(FacingPhi(aligned.arm, aligned.initial, aligned.target.mesh_W));

  Scene curved = TargetAround(2.0);
  curved.initial[1].curvature = 1.0;
  EXPECT_FALSE(FacingPhi(curved.arm, curved.initial, curved.target.mesh_W));

  const Scene on_axis = TargetAround(0.0, 0.0, 0.5);
  EXPECT_FALSE(FacingPhi(on_axis.arm, on_axis.initial, on_axis.target.mesh_W));

  // Three sections reach 1.2 m at most.
  const Scene far = TargetAround(2.0, 5.0);
  EXPECT_FALSE(FacingPhi(far.arm, far.initial, far.target.mesh_W));

  Scene limited = TargetAround(2.0);
  limited.arm.sections[0].phi_min = -0.5;
  limited.arm.sections[0].phi_max = 0.5;
  EXPECT_FALSE(FacingPhi(limited.arm, limited.initial, limited.target.mesh_W));
}

TEST(GraspPlannerTest, TurnKnotsOnlyTwistTheStraightStick) {
  // The target sits at 2 rad around the stick: the plan starts with knots
  // that turn only section 1's φ, each by at most max_twist_per_knot.
  const Scene scene = TargetAround(2.0);
  const PlannerOptions options = PlannerOptions::FromScene(scene);
  const PlanResult r = PlanGrasp({scene}, options);
  ASSERT_GE(r.knots.size(), 3u);
  int turns = 0;
  for (size_t k = 1; k < r.knots.size(); ++k) {
    const Configuration& a = r.knots[k - 1].C;
    const Configuration& b = r.knots[k].C;
    if (b[0].phi == a[0].phi) break;
    ++turns;
    EXPECT_LE(std::abs(b[0].phi - a[0].phi),
              options.max_twist_per_knot + 1e-12);
    for (size_t i = 0; i < b.size(); ++i) {
      EXPECT_EQ(b[i].length, a[i].length);
      EXPECT_EQ(b[i].curvature, 0.0);
      if (i > 0) {
        EXPECT_EQ(b[i].phi, a[i].phi);
      }
    }
  }
  EXPECT_EQ(turns,
            static_cast<int>(std::ceil(2.0 / options.max_twist_per_knot)));
}

TEST(GraspPlannerTest, NoProbingWhenEverythingIsVisible) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  for (const PlannedKnot& knot : r.knots) EXPECT_FALSE(knot.probing);
}

TEST(GraspPlannerTest, StopsWhenEverySectionPaused) {
  // The target is far off every section's plane: each section pauses at
  // once, the two behind the tip cannot probe either, and the first sweep
  // ends planning.
  Scene scene = testing::ArmScene(3, 0.01, {1.0, 1.0, 1.0}, {1.1, 1.1, 1.1});
  const PlanResult r = PlanGrasp({scene}, PlannerOptions::FromScene(scene));
  EXPECT_EQ(r.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(r.metrics.knots, 0);
  EXPECT_EQ(r.outcome_counts[static_cast<int>(KnotOutcome::kNoCrossSection)],
            3 + 2);
}

// `longer` has more knots than `prefix` and begins with all of them, bit for
// bit.
void ExpectStartsWith(const Scene& scene, const PlanResult& longer,
                      const PlanResult& prefix) {
  ASSERT_GT(longer.knots.size(), prefix.knots.size());
  for (size_t k = 0; k < prefix.knots.size(); ++k) {
    ASSERT_EQ(
        ConfigurationDistance(scene.arm, prefix.knots[k].C, longer.knots[k].C),
        0.0)
        << k;
  }
}

// teapot_u seen whole with nearly frictionless contacts, so that no attempt
// closes and the planner makes every one.
Scene UnclosableTeapotU() {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  scene.contact.friction = 1e-3;
  return scene;
}

// Only the sweeps (the phases after them would spend their whole budgets)
// and one fixed regrasp plane, 0.4 rad from the first.
PlannerOptions SweepsAndOneRegraspPlane(const Scene& scene) {
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.squeeze_rounds = 0;
  options.tighten_steps = 0;
  options.close_gap_rounds = 0;
  options.conform_steps = 0;
  options.approach_fit = false;
  options.explore_samples = 0;
  options.regrasp_ranked_plane = false;
  options.regrasp_phi_offsets = {0.4};
  options.return_to_best_attempt = false;  // The attempts as they were made.
  return options;
}

TEST(GraspPlannerTest, RegraspRetracesThePathAndTurnsThePlane) {
  // No attempt closes, so the planner makes every attempt. Each one after
  // the first starts with the arm retracing earlier knots (each within one
  // step of the last) back to the straight stick the first attempt started
  // from, then turns section 1's plane by the next offset.
  const Scene scene = UnclosableTeapotU();
  PlannerOptions options = SweepsAndOneRegraspPlane(scene);
  const PlanResult two = PlanGrasp({scene}, options);
  options.regrasp_phi_offsets.clear();
  const PlanResult one = PlanGrasp({scene}, options);
  ASSERT_EQ(one.status, PlanResult::Status::kNoForceClosure) << one.message;
  ASSERT_FALSE(one.contacts.empty());
  // The first attempt is the single-attempt plan, knot for knot.
  ASSERT_NO_FATAL_FAILURE(ExpectStartsWith(scene, two, one));
  // The stick facing the target: the last knot before any section curls.
  size_t start = 0;
  while (start + 1 < one.knots.size() &&
         one.knots[start + 1].C[0].curvature == 0.0 &&
         one.knots[start + 1].C[0].length == one.knots[0].C[0].length &&
         one.knots[start + 1].moved_section == 0) {
    ++start;
  }
  // Retracing: every knot an earlier one, farther back each time; a jump
  // over several earlier knots stays within one step (a single one back
  // is the reverse of a move already made).
  size_t k = one.knots.size();
  size_t at = one.knots.size() - 1;  // Where on the first path the arm is.
  for (; k < two.knots.size(); ++k) {
    size_t j = at;
    while (j > start && ConfigurationDistance(scene.arm, two.knots[k].C,
                                              one.knots[j - 1].C) != 0.0) {
      --j;
    }
    ASSERT_GT(at, start);
    ASSERT_EQ(
        ConfigurationDistance(scene.arm, two.knots[k].C, one.knots[j - 1].C),
        0.0)
        << "knot " << k << " is not an earlier knot of the first path";
    if (at - (j - 1) > 1) {
      const Configuration& a = two.knots[k - 1].C;
      const Configuration& b = two.knots[k].C;
      for (int i = 0; i < scene.arm.num_sections(); ++i) {
        EXPECT_LE(std::abs(b[i].length - a[i].length),
                  options.step.length + 1e-12);
        EXPECT_LE(std::abs(b[i].curvature - a[i].curvature),
                  options.step.curvature + 1e-12);
      }
    }
    at = j - 1;
    if (at == start) break;
  }
  ASSERT_LT(k + 1, two.knots.size()) << "the arm never got back to the stick";
  // Then the plane turns by the offset, the stick unchanged otherwise.
  const double phi = one.knots[start].C[0].phi + 0.4;
  bool turned = false;
  for (size_t j = k + 1; j < two.knots.size() && !turned; ++j) {
    turned = std::abs(two.knots[j].C[0].phi - phi) < 1e-12;
  }
  EXPECT_TRUE(turned);
  ExpectWholePathFeasible(scene, two);
  ExpectMetricsConsistent(scene, two);
}

// True when every section of C is straight (a stick).
bool IsStraight(const Configuration& C) {
  return std::all_of(C.begin(), C.end(),
                     [](const SectionConfig& s) { return s.curvature == 0.0; });
}

// The knots after the last straight stick of a plan: the regrasp's own
// sweeps, once its turn is done (a sweep never straightens the arm again).
std::vector<Configuration> AfterLastStick(const PlanResult& r) {
  size_t last = 0;
  for (size_t k = 0; k < r.knots.size(); ++k) {
    if (IsStraight(r.knots[k].C)) last = k;
  }
  std::vector<Configuration> after;
  for (size_t k = last; k < r.knots.size(); ++k) after.push_back(r.knots[k].C);
  return after;
}

// A regrasp retraces only the attempt before it, back to the facing stick,
// not every earlier attempt again: a bent knot that repeats an earlier one
// repeats one of the same attempt (after the last straight stick).
void ExpectRetracesStayInTheirAttempt(const Scene& scene, const PlanResult& r) {
  int last_straight = -1;
  int repeats = 0;
  for (size_t k = 0; k < r.knots.size(); ++k) {
    if (IsStraight(r.knots[k].C)) {
      last_straight = static_cast<int>(k);
      continue;
    }
    for (int j = static_cast<int>(k) - 1; j >= 0; --j) {  // The latest.
      if (ConfigurationDistance(scene.arm, r.knots[j].C, r.knots[k].C) != 0.0) {
        continue;
      }
      ++repeats;
      EXPECT_GT(j, last_straight)
          << "knot " << k << " retraces knot " << j
          << " of an earlier attempt (the stick at " << last_straight << ")";
      break;
    }
  }
  EXPECT_GT(repeats, 0) << "no knot was retraced";
}

// Hands the planner, at knot `at`, the target grown outward by scaling it
// about its centroid: a fused mesh's surface or frontier, grown by its
// margins, reaching into an arm that lies against the target.
class GrowingTargetObserver : public KnotObserver {
 public:
  GrowingTargetObserver(const TriangleMesh& mesh, int at, double scale)
      : at_(at) {
    grown_ = mesh;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : mesh.vertices) c += v;
    c /= double(mesh.vertices.size());
    for (auto& v : grown_.vertices) v = c + scale * (v - c);
  }
  void OnKnot(const PlannedKnot& knot, TargetUpdate* update) override {
    if (knot.index != at_) return;
    update->has_mesh = true;
    update->mesh_W = grown_;
  }
  TriangleMesh grown_;

 private:
  int at_;
};

// A regrasp's retrace after the target grew into the arm where it lies (a
// fused mesh's update): the arm goes back along its own knots through the
// grown target, since it has been there (retrace_through_target_updates);
// without it the plan ends where the first attempt did.
TEST(GraspPlannerTest, RetraceGoesBackThroughATargetThatGrewIntoTheArm) {
  const Scene scene = UnclosableTeapotU();
  PlannerOptions options = SweepsAndOneRegraspPlane(scene);
  options.regrasp_phi_offsets.clear();
  const PlanResult one = PlanGrasp({scene}, options);
  ASSERT_FALSE(one.contacts.empty());
  options.regrasp_phi_offsets = {0.4};
  const int last = static_cast<int>(one.knots.size()) - 1;
  // 4 % of the teapot's ~0.11 m radius: ~4 mm, beyond d_contact plus the
  // penetration tolerance, so the arm in contact now lies inside it.
  GrowingTargetObserver grow(scene.target.mesh_W, last, 1.04);
  const BruteMesh grown(grow.grown_);
  const std::vector<BruteObstacle> none;
  const double tol = scene.contact.penetration_tolerance;
  ASSERT_LT(Judge(scene, grown, none, one.knots[last].C).target_gap, -tol);

  options.retrace_through_target_updates = false;
  const PlanResult ends = PlanGrasp({scene}, options, &grow);
  EXPECT_EQ(ends.attempts, 1);
  EXPECT_EQ(ends.knots.size(), one.knots.size());
  EXPECT_EQ(ends.back_out_knots, 0);

  options.retrace_through_target_updates = true;
  const PlanResult goes = PlanGrasp({scene}, options, &grow);
  EXPECT_GE(goes.attempts, 2);  // The regrasps and their second round.
  ASSERT_GT(goes.back_out_knots, 0);
  ASSERT_GT(goes.knots.size(), one.knots.size() + goes.back_out_knots);
  // Every knot inside the grown target is one the arm had been at before
  // it grew; every knot and the lines between them clear of the true one.
  int inside = 0;
  for (size_t k = one.knots.size(); k < goes.knots.size(); ++k) {
    const Configuration& C = goes.knots[k].C;
    if (Judge(scene, grown, none, C).target_gap >= -tol) continue;
    ++inside;
    bool earlier = false;
    for (size_t j = 0; j < one.knots.size() && !earlier; ++j) {
      earlier = ConfigurationDistance(scene.arm, one.knots[j].C, C) == 0.0;
    }
    EXPECT_TRUE(earlier) << "knot " << k << " lies in the grown target";
  }
  EXPECT_GT(inside, 0);
  EXPECT_LE(inside, goes.back_out_knots);
  ExpectWholePathFeasible(scene, goes);
}

TEST(GraspPlannerTest, RegraspSweepsWithTheRegraspStrategy) {
  // The case above: a nearest first attempt that cannot close, then one
  // regrasp plane. With regrasp_strategy farthest, the nearest round is
  // the plan without it, knot for knot, and a second round follows: the
  // first plane and the regrasp plane again, swept farthest. From the same
  // turned stick a regrasp's sweeps depend on their strategy, not on what
  // came before: its last attempt is a farthest plan's regrasp knot for
  // knot, and differs from the nearest regrasp.
  const Scene scene = UnclosableTeapotU();
  PlannerOptions options = SweepsAndOneRegraspPlane(scene);
  options.strategy = VertexStrategy::kNearest;
  options.regrasp_strategy = VertexStrategy::kFarthest;
  const PlanResult nearest_then_farthest = PlanGrasp({scene}, options);
  options.regrasp_strategy = std::nullopt;
  const PlanResult nearest_only = PlanGrasp({scene}, options);
  options.strategy = VertexStrategy::kFarthest;
  options.regrasp_strategy = VertexStrategy::kFarthest;
  const PlanResult farthest_only = PlanGrasp({scene}, options);
  for (const PlanResult* r :
       {&nearest_then_farthest, &nearest_only, &farthest_only}) {
    ASSERT_EQ(r->status, PlanResult::Status::kNoForceClosure) << r->message;
  }
  // First plane, one regrasp; then both planes again, swept farthest.
  EXPECT_EQ(nearest_only.attempts, 2);
  EXPECT_EQ(nearest_only.last_sweep_strategy, VertexStrategy::kNearest);
  EXPECT_EQ(farthest_only.attempts, 2);
  EXPECT_EQ(nearest_then_farthest.attempts, 4);
  EXPECT_EQ(nearest_then_farthest.last_sweep_strategy,
            VertexStrategy::kFarthest);
  // Round one is the plan without a second round.
  ASSERT_NO_FATAL_FAILURE(
      ExpectStartsWith(scene, nearest_then_farthest, nearest_only));
  const std::vector<Configuration> a = AfterLastStick(nearest_then_farthest);
  const std::vector<Configuration> b = AfterLastStick(farthest_only);
  const std::vector<Configuration> c = AfterLastStick(nearest_only);
  ASSERT_GT(a.size(), 10u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(ConfigurationDistance(scene.arm, a[k], b[k]), 0.0) << k;
  }
  // The turned stick is the same in all three; what follows is not.
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(ConfigurationDistance(scene.arm, a.front(), c.front()), 0.0);
  bool differs = a.size() != c.size();
  for (size_t k = 0; !differs && k < a.size(); ++k) {
    differs = ConfigurationDistance(scene.arm, a[k], c[k]) != 0.0;
  }
  EXPECT_TRUE(differs);
  ExpectWholePathFeasible(scene, nearest_then_farthest);

  ExpectRetracesStayInTheirAttempt(scene, nearest_then_farthest);
  ExpectRetracesStayInTheirAttempt(scene, nearest_only);
}

// Every knot within the limits and within one step of the last: φ by the
// twist bound, and the length by Tighten's largest move (tighten_scale_max
// half steps).
void ExpectKnotsWithinAStepAndTheLimits(const Scene& scene,
                                        const PlannerOptions& options,
                                        const PlanResult& r) {
  StepSizes knot_step = options.step;
  knot_step.phi = options.max_twist_per_knot;
  knot_step.length *= 0.5 * options.tighten_scale_max;
  for (size_t k = 1; k < r.knots.size(); ++k) {
    EXPECT_TRUE(WithinLimits(scene.arm, r.knots[k].C)) << "knot " << k;
    EXPECT_LE(StepDistance(r.knots[k - 1].C, r.knots[k].C, knot_step),
              1.0 + 1e-9)
        << "knot " << k;
  }
}

// The knot where each excursion from the straight stick turned back: the
// last bent knot of the run between two sticks that repeats no earlier knot
// (a retrace only repeats). One per attempt whose sweeps moved the arm.
std::vector<Configuration> ExcursionEnds(const Scene& scene,
                                         const PlanResult& r) {
  std::vector<Configuration> ends;
  bool in_excursion = false;
  for (size_t k = 0; k < r.knots.size(); ++k) {
    if (IsStraight(r.knots[k].C)) {
      in_excursion = false;
      continue;
    }
    bool repeats = false;
    for (size_t j = 0; j < k && !repeats; ++j) {
      repeats =
          ConfigurationDistance(scene.arm, r.knots[j].C, r.knots[k].C) == 0.0;
    }
    if (repeats) continue;
    if (!in_excursion) ends.emplace_back();
    in_excursion = true;
    ends.back() = r.knots[k].C;
  }
  return ends;
}

TEST(GraspPlannerTest, AnOpenPlanEndsInTheAttemptThatCameNearest) {
  // No attempt closes. Without return_to_best_attempt the plan ends where
  // its last attempt left the arm; with it, the same knots come first, then
  // the arm retraces the last attempt, turns back to an earlier attempt's
  // plane and ends where that attempt ended, bit for bit, every knot and
  // straight line between them feasible by the brute force.
  const Scene scene = UnclosableTeapotU();
  PlannerOptions options = SweepsAndOneRegraspPlane(scene);
  options.regrasp_phi_offsets = {0.4, -0.4};
  const PlanResult as_made = PlanGrasp({scene}, options);
  options.return_to_best_attempt = true;
  const PlanResult returned = PlanGrasp({scene}, options);
  ASSERT_EQ(as_made.status, PlanResult::Status::kNoForceClosure);
  ASSERT_EQ(returned.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(as_made.returned_to_attempt, 0);
  ASSERT_EQ(returned.attempts, as_made.attempts);
  ASSERT_GE(returned.returned_to_attempt, 1);
  ASSERT_LT(returned.returned_to_attempt, as_made.attempts);
  ASSERT_NO_FATAL_FAILURE(ExpectStartsWith(scene, returned, as_made));
  const std::vector<Configuration> ends = ExcursionEnds(scene, as_made);
  ASSERT_EQ(static_cast<int>(ends.size()), as_made.attempts);
  EXPECT_EQ(ConfigurationDistance(scene.arm, returned.knots.back().C,
                                  ends[returned.returned_to_attempt - 1]),
            0.0);
  EXPECT_NE(ConfigurationDistance(scene.arm, returned.knots.back().C,
                                  as_made.knots.back().C),
            0.0);
  // The way back adds no excursion: every bent knot after the plan as made
  // repeats an earlier one.
  EXPECT_EQ(ExcursionEnds(scene, returned).size(), ends.size());
  ExpectWholePathFeasible(scene, returned);
  ExpectMetricsConsistent(scene, returned);
}

TEST(GraspPlannerTest, ApproachFitClosesWhatTheSweepsLeaveOpen) {
  // A generated scene (tendril-scenes seed 8, s0024: a lying 12-sided
  // cylinder between posts, 4-section arm) where the sweeps and the closing
  // phases leave the grasp open: the arm reaches the fit of the contour on a
  // planned path (knots one step apart at most, within the limits, every
  // knot and straight line between them feasible by the brute force), and
  // it closes there.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/planner/grasp/test/data/posts_cylinder.yaml");
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.approach_fit = false;
  options.regrasp_ranked_plane = false;
  options.explore_samples = 0;  // It closes this grasp on its own too.
  const PlanResult without = PlanGrasp({scene}, options);
  options.approach_fit = true;
  options.regrasp_ranked_plane = true;
  const PlanResult with = PlanGrasp({scene}, options);
  EXPECT_EQ(without.status, PlanResult::Status::kNoForceClosure);
  EXPECT_EQ(with.status, PlanResult::Status::kForceClosure) << with.message;
  ExpectKnotsWithinAStepAndTheLimits(scene, options, with);
  ExpectWholePathFeasible(scene, with);
  ExpectMetricsConsistent(scene, with);
}

TEST(GraspPlannerTest, ExploringClosesWhatTheSweepsLeaveOpen) {
  // The scene above, with neither the approach nor the ranked regrasp: the
  // exploring tree (explore_samples) closes the grasp the other phases
  // leave open, on knots at most one step apart, every knot and straight
  // line between them feasible by the brute force.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/planner/grasp/test/data/posts_cylinder.yaml");
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.approach_fit = false;
  options.regrasp_ranked_plane = false;
  options.explore_samples = 0;
  const PlanResult without = PlanGrasp({scene}, options);
  options.explore_samples = PlannerOptions{}.explore_samples;
  const PlanResult with = PlanGrasp({scene}, options);
  EXPECT_EQ(without.status, PlanResult::Status::kNoForceClosure);
  ASSERT_EQ(with.status, PlanResult::Status::kForceClosure) << with.message;
  EXPECT_GT(with.metrics.epsilon, 0.0);
  ExpectKnotsWithinAStepAndTheLimits(scene, options, with);
  ExpectWholePathFeasible(scene, with);
  ExpectMetricsConsistent(scene, with);

  // With 5000 samples drawn as before the adaptive share, the sparse
  // samples and the suffix fits, the tree with every edge checked as it
  // grows (explore_lazy_edges off) and the lazy one both close, the lazy
  // one with fewer checks: it checks no edge that no path takes.
  options.explore_samples = 5000;
  options.explore_adaptive_fit_share = false;
  options.explore_sparse_share = 0.0;
  options.explore_suffix_fits = false;
  const PlanResult lazy = PlanGrasp({scene}, options);
  options.explore_lazy_edges = false;
  const PlanResult eager = PlanGrasp({scene}, options);
  ASSERT_EQ(lazy.status, PlanResult::Status::kForceClosure) << lazy.message;
  ASSERT_EQ(eager.status, PlanResult::Status::kForceClosure) << eager.message;
  ExpectKnotsWithinAStepAndTheLimits(scene, options, lazy);
  ExpectWholePathFeasible(scene, lazy);
  ExpectKnotsWithinAStepAndTheLimits(scene, options, eager);
  ExpectWholePathFeasible(scene, eager);
  EXPECT_LT(lazy.total_collision_checks, eager.total_collision_checks);
}

TEST(GraspPlannerTest, BendInFitsWrapAnArmThatHangsAlongATallTarget) {
  // bottle_bin: the 3-section arm hangs straight down beside a standing
  // bottle, so every section's plane at the stick is vertical and no fit
  // in those planes wraps the body. Without the bend-in fits every tree
  // ends open; with them the tree grows on toward fits that bend one
  // section so the next starts across the stick, and the grasp closes
  // with the tip section wrapped round the body in a plane within 45° of
  // horizontal (its plane's normal near world z), every knot and straight
  // line between them feasible by the brute force.
  Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                          "/deploy/scenes/bottle_bin.yaml");
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.explore_bend_in_fits = false;
  const PlanResult without = PlanGrasp({scene}, options);
  options.explore_bend_in_fits = true;
  const PlanResult with = PlanGrasp({scene}, options);
  EXPECT_EQ(without.status, PlanResult::Status::kNoForceClosure);
  ASSERT_EQ(with.status, PlanResult::Status::kForceClosure) << with.message;
  EXPECT_GT(with.metrics.epsilon, 0.0);
  const Configuration& end = with.knots.back().C;
  const int tip = scene.arm.num_sections() - 1;
  const SectionPlane plane =
      ComputeSectionPlane(ComputeFrames(scene.arm, end), tip);
  EXPECT_GT(std::abs(plane.normal_W.z()), std::cos(M_PI / 4.0));
  EXPECT_GT(std::abs(end[tip].curvature), 0.0);
  // (Not ExpectKnotsWithinAStepAndTheLimits: here Algorithm 3's repairs
  // move a section several steps in one knot, as the paper's repair does.)
  ExpectWholePathFeasible(scene, with);
  ExpectMetricsConsistent(scene, with);
}

TEST(GraspPlannerTest, ExploringCountsItsSamplesAndKeepsTheFitsFloor) {
  // The exploring case above with 5000 samples a search: the samples drawn
  // (around the fits and around the best node) are at most 5000 for each
  // growth of a tree (two when the first ends open: the second around the
  // bend-in fits), one tree for each attempt that explored and one last
  // tree (final_explore), the feasible ones among them, and with the
  // fits' share following their yield they keep at least about the floor.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/planner/grasp/test/data/posts_cylinder.yaml");
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.approach_fit = false;
  options.regrasp_ranked_plane = false;
  options.explore_samples = 5000;
  const PlanResult r = PlanGrasp({scene}, options);
  const std::int64_t drawn = r.explore_fit_samples + r.explore_best_samples;
  const int attempts = 1 + static_cast<int>(options.regrasp_phi_offsets.size());
  EXPECT_GT(drawn, 0);
  EXPECT_LE(drawn, std::int64_t{5000} * 2 * (attempts + 1));
  EXPECT_LE(r.explore_fit_feasible, r.explore_fit_samples);
  EXPECT_LE(r.explore_best_feasible, r.explore_best_samples);
  EXPECT_GT(r.explore_best_feasible, 0);
  EXPECT_GT(r.explore_fit_samples, 0.5 * options.explore_min_fit_share * drawn);
  EXPECT_LE(r.explore_fit_samples, 0.55 * drawn);
  ExpectKnotsWithinAStepAndTheLimits(scene, options, r);
  ExpectWholePathFeasible(scene, r);
  // Off, the planner draws none.
  options.explore_samples = 0;
  const PlanResult off = PlanGrasp({scene}, options);
  EXPECT_EQ(off.explore_fit_samples + off.explore_best_samples, 0);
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

// An observer that takes `work` of wall time on every knot (as a camera
// simulation would), hands the same mesh over as new at knot 3, and sums
// the time spent in it.
class SlowObserver : public KnotObserver {
 public:
  SlowObserver(TriangleMesh mesh, std::chrono::milliseconds work)
      : mesh_(std::move(mesh)), work_(work) {}
  void OnKnot(const PlannedKnot& knot, TargetUpdate* update) override {
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(work_);
    if (knot.index == 3) {
      update->has_mesh = true;
      update->mesh_W = mesh_;
    }
    observer_s_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
  }
  double observer_s_ = 0.0;

 private:
  TriangleMesh mesh_;
  std::chrono::milliseconds work_;
};

// The observer's time is not planning time: the planning total and the
// observer's time are disjoint parts of the call's wall time (an accounting
// identity, whatever the machine's load), the knots' times sum to the
// total less the preparation before C0, and the rebuild on the new mesh is
// counted once, in the knots.
TEST(GraspPlannerTest, KnotTimesLeaveTheObserversTimeOut) {
  // The scene of the approach test above: its closing phases emit knots
  // of their own (GraspRun::Advance), not only the sweeps.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/planner/grasp/test/data/posts_cylinder.yaml");
  SlowObserver slow(scene.target.mesh_W, std::chrono::milliseconds(3));
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r =
      PlanGrasp({scene}, PlannerOptions::FromScene(scene), &slow);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  ASSERT_GT(r.metrics.knots, 20);
  EXPECT_EQ(r.target_rebuilds, 1);
  EXPECT_GE(slow.observer_s_, 0.003 * r.knots.size());
  EXPECT_LE(r.metrics.total_planning_time_s + slow.observer_s_, wall_s)
      << "planning " << r.metrics.total_planning_time_s << " s, observer "
      << slow.observer_s_ << " s, wall " << wall_s << " s";
  double knots_s = 0.0;
  for (const PlannedKnot& k : r.knots) knots_s += k.planning_time_s;
  EXPECT_LE(knots_s, r.metrics.total_planning_time_s + 1e-9);
  EXPECT_GE(knots_s, r.target_rebuild_time_s);
}

// This thread's CPU time, seconds.
double ThreadCpu() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// An observer that spends `work_s` of this thread's CPU time on each knot.
class BusyObserver : public KnotObserver {
 public:
  explicit BusyObserver(double work_s) : work_s_(work_s) {}
  void OnKnot(const PlannedKnot&, TargetUpdate*) override {
    const double t0 = ThreadCpu();
    volatile double sink = 0.0;
    while (ThreadCpu() - t0 < work_s_) sink = sink + 1.0;
    observer_s_ += ThreadCpu() - t0;
  }
  double observer_s_ = 0.0;

 private:
  double work_s_;
};

// PlanCost splits the call's CPU time: the phases and the observer are
// disjoint parts of it (an accounting identity, whatever the load), the
// observer's part is what it spent, the phases hold nearly all the rest,
// and the hulls' time lies within the phases.
TEST(GraspPlannerTest, PlanCostSplitsTheCallsCpuTimeByPhase) {
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/planner/grasp/test/data/posts_cylinder.yaml");
  BusyObserver busy(0.001);
  const double cpu0 = ThreadCpu();
  const PlanResult r =
      PlanGrasp({scene}, PlannerOptions::FromScene(scene), &busy);
  const double call_s = ThreadCpu() - cpu0;
  ASSERT_GT(r.metrics.knots, 20);
  const PlanCost& c = r.cost;
  const double phases = c.prepare_s + c.turn_s + c.sweep_s + c.squeeze_s +
                        c.tighten_s + c.close_gap_s + c.approach_fit_s +
                        c.conform_s + c.explore_s + c.regrasp_s + c.final_s;
  EXPECT_NEAR(c.observer_s, busy.observer_s_, 1e-3 + 0.05 * busy.observer_s_);
  EXPECT_GE(c.observer_s, 0.001 * r.knots.size());
  EXPECT_LE(phases + c.observer_s, call_s + 1e-4)
      << "phases " << phases << " s, observer " << c.observer_s << " s, call "
      << call_s << " s";
  EXPECT_GE(phases, 0.5 * (call_s - c.observer_s));
  EXPECT_GT(c.sweep_s, 0.0);
  // The grasp is closed and tested: hulls ran, within the phases.
  EXPECT_EQ(r.status, PlanResult::Status::kForceClosure);
  EXPECT_GE(c.force_closure_tests, 1);
  EXPECT_LE(c.force_closure_cached, c.force_closure_tests);
  EXPECT_GE(c.hulls, 1);
  EXPECT_GT(c.hull_cpu_s, 0.0);
  EXPECT_LE(c.hull_cpu_s, phases);
}

TEST(GraspPlannerTest, TightenBoundsGiveTheKnotsOfWeighingEveryMove) {
  // Tighten with hulls skipped by the bound, and with every move's hull:
  // the same plan, knot for knot, on teapot_u with each strategy, every
  // vertex visible, and on the scene of
  // the approach test (regrasps and approaches, so Tighten runs often);
  // and the exploring phase's nodes, bounded and each weighed, on the
  // scene of ExploringClosesWhatTheSweepsLeaveOpen.
  struct Case {
    Scene scene;
    VertexStrategy strategy;
    bool explore = false;  // Without the approach and the ranked regrasp.
  };
  std::vector<Case> cases;
  for (VertexStrategy s : {VertexStrategy::kFarthest, VertexStrategy::kNearest,
                           VertexStrategy::kRandom}) {
    Scene scene = TeapotU();
    scene.target.mesh_W.SetAllVisible();
    cases.push_back({scene, s});
  }
  cases.push_back({LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                             "/planner/grasp/test/data/posts_cylinder.yaml"),
                   VertexStrategy::kNearest});
  cases.push_back({cases.back().scene, VertexStrategy::kNearest, true});
  int knots = 0;
  for (const Case& c : cases) {
    PlannerOptions options = PlannerOptions::FromScene(c.scene);
    options.strategy = c.strategy;
    if (c.explore) {
      options.approach_fit = false;
      options.regrasp_ranked_plane = false;
    }
    const PlanResult bounded = PlanGrasp({c.scene}, options);
    options.tighten_bound_hulls = false;
    const PlanResult every = PlanGrasp({c.scene}, options);
    ASSERT_EQ(bounded.knots.size(), every.knots.size());
    for (size_t k = 0; k < every.knots.size(); ++k) {
      EXPECT_EQ(bounded.knots[k].C, every.knots[k].C) << "knot " << k;
    }
    EXPECT_EQ(bounded.status, every.status);
    EXPECT_EQ(bounded.force_closure.epsilon, every.force_closure.epsilon);
    EXPECT_EQ(bounded.total_collision_checks, every.total_collision_checks);
    // The exploring case closes only through the exploring tree.
    if (c.explore) {
      EXPECT_EQ(bounded.status, PlanResult::Status::kForceClosure);
    }
    knots += static_cast<int>(every.knots.size());
  }
  EXPECT_GT(knots, 400);
}

}  // namespace
}  // namespace tendril::planner
