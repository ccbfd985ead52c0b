#include "tendril/planner/knot_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/test_support/planner_test_scenes.h"

namespace tendril::planner {
namespace {

using testing::ArmScene;

const std::string kTeapotU =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/teapot_u.yaml";

// One straight section along +z beside a box target on its +x side (the side
// it bends toward), 5 mm clear of it.
Scene BesideABox() {
  return ArmScene(1, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
}

TEST(KnotGeneratorTest, OneSmallFeasibleStepTowardAVertex) {
  const Scene scene = BesideABox();
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  std::mt19937_64 rng(1);
  const KnotAttempt a =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  ASSERT_TRUE(a.moved()) << a.detail;
  EXPECT_GT(a.num_candidates, 0);
  EXPECT_GE(a.chosen, 0);
  const SectionConfig& from = scene.initial[0];
  const SectionConfig& to = a.C_new[0];
  EXPECT_LE(std::abs(to.length - from.length), request.step.length + 1e-12);
  EXPECT_LE(std::abs(to.curvature - from.curvature),
            request.step.curvature + 1e-12);
  EXPECT_EQ(to.phi, from.phi);  // Curls and extends in its plane.
  EXPECT_TRUE(checker.IsFeasible(a.C_new));
  EXPECT_TRUE(checker.CheckMotion(scene.initial, a.C_new).feasible);
}

TEST(KnotGeneratorTest, AVertexNearerThanTheShortestLengthIsAimedAlong) {
  // A short box beside the section's first 9 cm, the section at its
  // shortest (10 cm): its tip is past every vertex of the cut.
  Scene scene = ArmScene(1, 0.01, {0.015, -0.05, -0.05}, {0.1, 0.05, 0.04});
  scene.arm.sections[0].length_min = 0.1;
  scene.initial[0].length = 0.1;
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  request.aim_along_section = false;
  std::mt19937_64 rng(1);
  const KnotAttempt tip_only =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  EXPECT_EQ(tip_only.outcome, KnotOutcome::kNoReachableVertex)
      << tip_only.detail;
  request.aim_along_section = true;
  const KnotAttempt along =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  ASSERT_TRUE(along.moved()) << along.detail;
  // It curls toward the box at its shortest, one step at most.
  EXPECT_EQ(along.C_new[0].length, 0.1);
  EXPECT_GT(along.C_new[0].curvature, 0.0);
  EXPECT_LE(along.C_new[0].curvature, request.step.curvature + 1e-12);
  EXPECT_TRUE(checker.IsFeasible(along.C_new));
  // The aim lies on the arc of the curl it steps toward: within the
  // section's length of its base, on the bending side, short of the tip.
  const Eigen::Vector3d aim_local = along.aim_W;  // Base frame is W here.
  EXPECT_GT(aim_local.x(), 0.0);
  EXPECT_LT(aim_local.z(), 0.1);
}

TEST(KnotGeneratorTest, ProbesWhenWhatItHasSeenIsOutOfReach) {
  // The short box beside the section's first 9 cm (above): the tip is past
  // every vertex of the cut, and its far side (x > 5 cm) was never seen.
  Scene scene = ArmScene(1, 0.01, {0.015, -0.05, -0.05}, {0.1, 0.05, 0.04});
  scene.arm.sections[0].length_min = 0.1;
  scene.initial[0].length = 0.1;
  TriangleMesh& mesh = scene.target.mesh_W;
  int unseen = 0;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    mesh.visible[v] = mesh.vertices[v].x() < 0.05 ? 1 : 0;
    unseen += mesh.visible[v] == 0;
  }
  ASSERT_EQ(unseen, 4);
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  request.aim_along_section = false;
  request.explore_unseen = true;
  std::mt19937_64 rng(1);
  const KnotAttempt pauses =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  EXPECT_EQ(pauses.outcome, KnotOutcome::kNoReachableVertex) << pauses.detail;
  EXPECT_GT(pauses.num_candidates, 0);  // It has seen vertices ahead.
  request.probe_when_unreachable = true;
  const KnotAttempt probes =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  ASSERT_TRUE(probes.moved()) << probes.detail;
  EXPECT_TRUE(probes.explored);
  // One step of curl toward the box (+x), in its plane, feasible.
  EXPECT_DOUBLE_EQ(probes.C_new[0].curvature, request.step.curvature);
  EXPECT_EQ(probes.C_new[0].length, 0.1);
  EXPECT_EQ(probes.C_new[0].phi, scene.initial[0].phi);
  EXPECT_GT(TipPoints(scene.arm, probes.C_new)[0].x(), 0.0);
  EXPECT_TRUE(checker.IsFeasible(probes.C_new));
  // With every vertex seen there is nothing unseen to probe for.
  scene.target.mesh_W.SetAllVisible();
  const CrossSectionMesh all(scene.target.mesh_W);
  const FeasibilityChecker all_checker(scene);
  const KnotAttempt none =
      GenerateKnot(all_checker, all, normals, scene.initial, 0, request, &rng);
  EXPECT_EQ(none.outcome, KnotOutcome::kNoReachableVertex) << none.detail;
}

TEST(KnotGeneratorTest, AShortTipSectionProbesWithSmallSteps) {
  // The short box and its unseen far side (above), the section at 6 cm:
  // one curvature step moves its tip s^2 dk / 2 = 0.45 mm, under the
  // 0.5 mm below which a step counts as undone.
  Scene scene = ArmScene(1, 0.01, {0.015, -0.05, -0.05}, {0.1, 0.05, 0.04});
  scene.arm.sections[0].length_min = 0.06;
  scene.initial[0].length = 0.06;
  TriangleMesh& mesh = scene.target.mesh_W;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    mesh.visible[v] = mesh.vertices[v].x() < 0.05 ? 1 : 0;
  }
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  request.aim_along_section = false;
  request.explore_unseen = true;
  request.probe_when_unreachable = true;
  std::mt19937_64 rng(1);
  const KnotAttempt stuck =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  // Its probe's one step counts as undone: the section pauses.
  EXPECT_FALSE(stuck.moved());
  EXPECT_EQ(stuck.outcome, KnotOutcome::kNoReachableVertex) << stuck.detail;
  request.probe_small_steps = true;
  const KnotAttempt probes =
      GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
  ASSERT_TRUE(probes.moved()) << probes.detail;
  EXPECT_TRUE(probes.explored);
  EXPECT_DOUBLE_EQ(probes.C_new[0].curvature, request.step.curvature);
  EXPECT_EQ(probes.C_new[0].length, 0.06);
  const double moved =
      ConfigurationDistance(scene.arm, scene.initial, probes.C_new);
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(moved, request.reached_tolerance);  // The case this is for.
  EXPECT_NEAR(moved, 0.5 * 0.06 * 0.06 * request.step.curvature, 2e-5);
  EXPECT_GT(TipPoints(scene.arm, probes.C_new)[0].x(), 0.0);  // Toward it.
  EXPECT_TRUE(checker.IsFeasible(probes.C_new));
}

TEST(KnotGeneratorTest, AVertexOnlyReachableByBendingAwayIsNotReachable) {
  // The box lies on the section's −x side: reaching it would turn φ by π.
  const Scene scene =
      ArmScene(1, 0.01, {-0.1, -0.05, 0.02}, {-0.015, 0.05, 0.3});
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  std::mt19937_64 rng(1);
  for (VertexStrategy strategy :
       {VertexStrategy::kNearest, VertexStrategy::kFarthest,
        VertexStrategy::kRandom}) {
    KnotRequest request;
    request.strategy = strategy;
    const KnotAttempt a =
        GenerateKnot(checker, target, normals, scene.initial, 0, request, &rng);
    EXPECT_GT(a.num_candidates, 0) << VertexStrategyName(strategy);
    EXPECT_EQ(a.outcome, KnotOutcome::kNoReachableVertex)
        << VertexStrategyName(strategy) << ": " << a.detail;
  }
}

// A closed cylinder of radius r with `sides` sides, its axis along y from
// y = -0.05 to 0.05 through (cx, ·, cz): the section's plane y = 0 cuts it
// in a loop of about 2 × sides vertices (the sides' edges and diagonals).
TriangleMesh CylinderAlongY(double cx, double cz, double r, int sides) {
  TriangleMesh mesh;
  for (double y : {-0.05, 0.05}) {
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * M_PI * k / sides;
      mesh.vertices.emplace_back(cx + r * std::cos(a), y, cz + r * std::sin(a));
    }
  }
  mesh.vertices.emplace_back(cx, -0.05, cz);  // The caps' centres.
  mesh.vertices.emplace_back(cx, 0.05, cz);
  const int c0 = 2 * sides, c1 = 2 * sides + 1;
  for (int k = 0; k < sides; ++k) {
    const int a = k, b = (k + 1) % sides;
    mesh.triangles.emplace_back(a, b, sides + b);
    mesh.triangles.emplace_back(a, sides + b, sides + a);
    mesh.triangles.emplace_back(c0, b, a);
    mesh.triangles.emplace_back(c1, sides + a, sides + b);
  }
  mesh.SetAllVisible();
  return mesh;
}

// What GenerateKnot tries beside a cylinder on the section's -x side, where
// every candidate fails (reaching it would turn φ by π), with the given
// spacing and bound of tries; the random order from the same seed each time.
KnotAttempt TriesBesideACylinder(int sides, VertexStrategy strategy,
                                 double try_spacing, int max_tried) {
  Scene scene = ArmScene(1, 0.01, {-0.1, -0.05, 0.02}, {-0.015, 0.05, 0.3});
  scene.target.mesh_W = CylinderAlongY(-0.06, 0.1, 0.04, sides);
  const FeasibilityChecker checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  request.strategy = strategy;
  request.try_spacing = try_spacing;
  request.max_candidates_tried = max_tried;
  request.max_steps_tried = max_tried;
  std::mt19937_64 rng(7);
  return GenerateKnot(checker, target, normals, scene.initial, 0, request,
                      &rng);
}

TEST(KnotGeneratorTest, TriesOnADenseContourSpreadTheSpacingApart) {
  const double spacing = 0.003;  // What was measured (docs/planner.md).
  for (VertexStrategy strategy :
       {VertexStrategy::kNearest, VertexStrategy::kFarthest,
        VertexStrategy::kRandom}) {
    const std::string what = VertexStrategyName(strategy);
    // 720 sides: aim points about 0.2 mm apart. Every candidate, in order.
    const KnotAttempt all = TriesBesideACylinder(720, strategy, 0.0, 1 << 30);
    ASSERT_EQ(all.outcome, KnotOutcome::kNoReachableVertex) << what;
    ASSERT_GT(all.num_candidates, 500) << what;
    ASSERT_EQ(static_cast<int>(all.tried_aims_W.size()), all.num_candidates);
    // Independently: walk that order and keep each aim at least one spacing
    // from every aim kept, until 24 are kept.
    std::vector<Eigen::Vector3d> expected;
    for (const Eigen::Vector3d& aim : all.tried_aims_W) {
      if (expected.size() == 24) break;
      bool apart = true;
      for (const Eigen::Vector3d& kept : expected) {
        apart = apart && (aim - kept).norm() >= spacing;
      }
      if (apart) expected.push_back(aim);
    }
    ASSERT_EQ(expected.size(), 24u) << what;
    const KnotAttempt spread = TriesBesideACylinder(720, strategy, spacing, 24);
    EXPECT_EQ(spread.outcome, KnotOutcome::kNoReachableVertex) << what;
    ASSERT_EQ(spread.tried_aims_W.size(), expected.size()) << what;
    for (size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(spread.tried_aims_W[k], expected[k]) << what << " try " << k;
      for (size_t j = 0; j < k; ++j) {
        EXPECT_GE((spread.tried_aims_W[k] - spread.tried_aims_W[j]).norm(),
                  spacing)
            << what << " tries " << j << ", " << k;
      }
    }
    // Without the spacing, the 24 tries are the order's first 24: for the
    // nearest strategy, all within 6 mm of contour (0.2 mm apart).
    const KnotAttempt packed = TriesBesideACylinder(720, strategy, 0.0, 24);
    ASSERT_EQ(packed.tried_aims_W.size(), 24u) << what;
    for (size_t k = 0; k < 24; ++k) {
      EXPECT_EQ(packed.tried_aims_W[k], all.tried_aims_W[k]) << what;
    }
    if (strategy == VertexStrategy::kNearest) {
      EXPECT_LT((packed.tried_aims_W[23] - packed.tried_aims_W[0]).norm(),
                0.006);
      EXPECT_GT((spread.tried_aims_W[23] - spread.tried_aims_W[0]).norm(),
                0.04);
    }
  }
}

TEST(KnotGeneratorTest, TriesOnACoarseContourAreTheStrategysOrder) {
  // 12 sides: aim points centimetres apart, farther than the spacing, so
  // nothing is skipped and the tries are the order's, as without it.
  for (VertexStrategy strategy :
       {VertexStrategy::kNearest, VertexStrategy::kFarthest,
        VertexStrategy::kRandom}) {
    const std::string what = VertexStrategyName(strategy);
    const KnotAttempt plain = TriesBesideACylinder(12, strategy, 0.0, 24);
    const KnotAttempt spread = TriesBesideACylinder(12, strategy, 0.003, 24);
    ASSERT_GT(plain.num_candidates, 3) << what;
    EXPECT_EQ(static_cast<int>(plain.tried_aims_W.size()),
              std::min(24, plain.num_candidates))
        << what;
    EXPECT_EQ(spread.outcome, plain.outcome) << what;
    EXPECT_EQ(spread.tried_aims_W, plain.tried_aims_W) << what;
  }
}

TEST(KnotGeneratorTest, ABadTrySpacingIsAClearError) {
  for (double bad : {-0.001, std::nan(""), HUGE_VAL}) {
    try {
      TriesBesideACylinder(12, VertexStrategy::kNearest, bad, 24);
      ADD_FAILURE() << "no error for try_spacing " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("try_spacing"), std::string::npos)
          << e.what();
    }
  }
}

// Plans teapot_u with its base moved by (dx, ·, z) and checks the plan:
// force closure, and every knot and every straight line between successive
// knots feasible.
void ExpectForceClosure(VertexStrategy strategy, std::uint64_t seed, double dx,
                        double z) {
  Scene scene = LoadScene(kTeapotU);
  scene.arm.X_WBase.translation().x() += dx;
  scene.arm.X_WBase.translation().z() = z;
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.strategy = strategy;
  options.seed = seed;
  const PlanResult r = PlanGrasp(GraspProblem{scene}, options);
  const std::string what = std::string(VertexStrategyName(strategy)) +
                           " seed " + std::to_string(seed) + " dx " +
                           std::to_string(dx) + " z " + std::to_string(z);
  EXPECT_EQ(r.status, PlanResult::Status::kForceClosure)
      << what << ": " << r.message;
  EXPECT_GT(r.metrics.epsilon, 0.0) << what;
  const FeasibilityChecker checker(scene);
  for (size_t k = 1; k < r.knots.size(); ++k) {
    ASSERT_TRUE(checker.IsFeasible(r.knots[k].C)) << what << " knot " << k;
    ASSERT_TRUE(checker.CheckMotion(r.knots[k - 1].C, r.knots[k].C).feasible)
        << what << " motion into knot " << k;
  }
}

// What ExpectTheMemoChangesNoAnswer saw: the checks the memo saved and its
// answers by kind.
struct MemoSavings {
  std::int64_t checks = 0;
  std::int64_t unreachable = 0, reachable = 0, failed_steps = 0;
};

// Sweeps of GenerateKnot over the scene's sections, tip first, with and
// without a ReachabilityMemo, in lockstep: the memo must change no answer
// (outcome, chosen vertex, detail, knot, bit for bit; the random strategy's
// draws too). A remembered reachable aim saves its check, a remembered
// failed step at least its first check.
void ExpectTheMemoChangesNoAnswer(const Scene& scene, VertexStrategy strategy,
                                  int min_moves, MemoSavings* savings) {
  const FeasibilityChecker plain_checker(scene), memo_checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  request.strategy = strategy;
  std::mt19937_64 plain_rng(7), memo_rng(7);
  ReachabilityMemo memo;
  Configuration C = scene.initial;
  const int n = static_cast<int>(C.size());
  int moves = 0, calls = 0;
  for (int sweep = 0; sweep < 40; ++sweep) {
    for (int i = n - 1; i >= 0; --i) {
      const KnotAttempt plain = GenerateKnot(plain_checker, target, normals, C,
                                             i, request, &plain_rng);
      const KnotAttempt with_memo = GenerateKnot(
          memo_checker, target, normals, C, i, request, &memo_rng, &memo);
      ++calls;
      ASSERT_EQ(plain.outcome, with_memo.outcome) << "call " << calls;
      ASSERT_EQ(plain.chosen, with_memo.chosen) << "call " << calls;
      ASSERT_EQ(plain.detail, with_memo.detail) << "call " << calls;
      ASSERT_TRUE(plain.C_new == with_memo.C_new) << "call " << calls;
      ASSERT_EQ(plain.contacts.size(), with_memo.contacts.size());
      if (plain.moved()) {
        C = plain.C_new;
        ++moves;
      }
    }
  }
  EXPECT_GE(moves, min_moves);
  EXPECT_EQ(plain_rng(), memo_rng());
  using Hit = ReachabilityMemo::Hit;
  savings->checks = plain_checker.num_checks() - memo_checker.num_checks();
  savings->unreachable = memo.num_hits(Hit::kUnreachable);
  savings->reachable = memo.num_hits(Hit::kReachable);
  savings->failed_steps = memo.num_hits(Hit::kFailedStep);
  EXPECT_GE(savings->checks, savings->reachable + savings->failed_steps);
}

TEST(KnotGeneratorTest, AReachabilityMemoSavesChecksAndChangesNoAnswer) {
  // Two sections beside a box, a wall between the base section and the box
  // (2 mm clear of the straight arm, up to the base section's tip): every
  // arc of the base section to the box crosses the wall, while the tip
  // section can curl over it. Then the repo's three scenes, where sections
  // also keep reachable aims and failed steps.
  Scene walled = ArmScene(2, 0.01, {0.04, -0.05, 0.02}, {0.1, 0.05, 0.3});
  walled.obstacles.push_back(
      testing::BoxAt("wall", {0.012, -0.05, -0.05}, {0.03, 0.05, 0.1}));
  const std::string scenes =
      std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/";
  MemoSavings total;
  for (VertexStrategy strategy :
       {VertexStrategy::kNearest, VertexStrategy::kFarthest,
        VertexStrategy::kRandom}) {
    SCOPED_TRACE(VertexStrategyName(strategy));
    MemoSavings s;
    ExpectTheMemoChangesNoAnswer(walled, strategy, 20, &s);
    // Most of the base section's checks there are the wall's, once each.
    EXPECT_GT(s.checks, 150);
    EXPECT_GT(s.unreachable, 150);
    for (const char* name : {"teapot_u", "duck_posts", "bottle_bin"}) {
      SCOPED_TRACE(name);
      ExpectTheMemoChangesNoAnswer(LoadScene(scenes + name + ".yaml"), strategy,
                                   1, &s);
      total.checks += s.checks;
      total.reachable += s.reachable;
      total.failed_steps += s.failed_steps;
    }
  }
  // Every kind of remembered answer was used (and changed nothing).
  EXPECT_GT(total.reachable, 100);
  EXPECT_GT(total.failed_steps, 20);
  EXPECT_GT(total.checks, total.reachable + total.failed_steps);
}

TEST(KnotGeneratorTest,
     ARememberedReachableAimIsCheckedAgainNearALaterSection) {
  // Three sections beside a box; the base section is asked four times with
  // the same prefix. Straight, its aims are reachable (and remembered).
  // With section 1 curled by 4.5 rad, section 2 comes back across the base
  // section: its aims are not reachable, which only a new check can tell.
  // Straight again, the remembered answers hold.
  Scene scene = ArmScene(3, 0.01, {0.015, -0.05, 0.02}, {0.1, 0.05, 0.3});
  const FeasibilityChecker plain_checker(scene), memo_checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  ReachabilityMemo memo;
  std::mt19937_64 rng(1);
  const Configuration straight = scene.initial;
  Configuration curled = straight;
  curled[1] = {0.15, 30.0, 0.0};
  curled[2] = {0.1, 0.0, 0.0};
  int visit = 0;
  for (const Configuration& C : {straight, curled, straight, curled}) {
    ++visit;
    const KnotAttempt plain =
        GenerateKnot(plain_checker, target, normals, C, 0, request, &rng);
    const KnotAttempt with_memo =
        GenerateKnot(memo_checker, target, normals, C, 0, request, &rng, &memo);
    EXPECT_EQ(plain.outcome, with_memo.outcome) << "visit " << visit;
    EXPECT_EQ(plain.detail, with_memo.detail) << "visit " << visit;
    EXPECT_TRUE(plain.C_new == with_memo.C_new) << "visit " << visit;
    EXPECT_EQ(plain.outcome, visit % 2 == 1 ? KnotOutcome::kMoved
                                            : KnotOutcome::kNoReachableVertex)
        << "visit " << visit;
  }
  EXPECT_GE(memo.num_hits(ReachabilityMemo::Hit::kReachable), 1);
  EXPECT_LT(memo_checker.num_checks(), plain_checker.num_checks());
}

TEST(KnotGeneratorTest, ARememberedFailedStepIsTriedAgainNearALaterSection) {
  // bottle_bin's sweeps (nearest), with and without a memo in lockstep.
  // Whenever a section passed over a step it knew to fail, the same section
  // is also asked with its prefix kept and the sections beyond curled hard
  // (every later section at its curl limit, four bending planes), so that
  // they may come back to the sections the failure was decided on: the memo
  // must then try the step again and answer as a check would.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/bottle_bin.yaml");
  const FeasibilityChecker plain_checker(scene), memo_checker(scene);
  const CrossSectionMesh target(scene.target.mesh_W);
  const SurfaceNormals normals(scene.target.mesh_W);
  KnotRequest request;
  std::mt19937_64 rng(1);  // Unused by the nearest strategy.
  ReachabilityMemo memo;
  using Hit = ReachabilityMemo::Hit;
  Configuration C = scene.initial;
  const int n = static_cast<int>(C.size());
  int perturbed = 0;
  for (int sweep = 0; sweep < 40; ++sweep) {
    for (int i = n - 1; i >= 0; --i) {
      const std::int64_t hits = memo.num_hits(Hit::kFailedStep);
      const KnotAttempt plain =
          GenerateKnot(plain_checker, target, normals, C, i, request, &rng);
      const KnotAttempt with_memo = GenerateKnot(memo_checker, target, normals,
                                                 C, i, request, &rng, &memo);
      ASSERT_EQ(plain.detail, with_memo.detail);
      ASSERT_TRUE(plain.C_new == with_memo.C_new);
      if (memo.num_hits(Hit::kFailedStep) > hits) {
        for (double phi : {0.0, 0.5 * M_PI, M_PI, -0.5 * M_PI}) {
          Configuration Q = C;
          for (int j = i + 1; j < n; ++j) {
            Q[j].curvature = scene.arm.sections[j].curvature_max;
            Q[j].phi = phi;
          }
          const KnotAttempt p =
              GenerateKnot(plain_checker, target, normals, Q, i, request, &rng);
          const KnotAttempt m = GenerateKnot(memo_checker, target, normals, Q,
                                             i, request, &rng, &memo);
          EXPECT_EQ(p.outcome, m.outcome) << "section " << i << " phi " << phi;
          EXPECT_EQ(p.detail, m.detail) << "section " << i << " phi " << phi;
          EXPECT_TRUE(p.C_new == m.C_new) << "section " << i << " phi " << phi;
          ++perturbed;
        }
      }
      if (plain.moved()) C = plain.C_new;
    }
  }
  EXPECT_GT(perturbed, 20);
}

TEST(KnotGeneratorTest, TeapotUReachesForceClosureWithEveryStrategy) {
  const double z = LoadScene(kTeapotU).arm.X_WBase.translation().z();
  ExpectForceClosure(VertexStrategy::kNearest, 1, 0.0, z);
  ExpectForceClosure(VertexStrategy::kFarthest, 1, 0.0, z);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    ExpectForceClosure(VertexStrategy::kRandom, seed, 0.0, z);
  }
}

TEST(KnotGeneratorTest, TeapotUIsRobustToSmallPerturbations) {
  // The deterministic strategies over x ± 2 mm, z 0.030 … 0.035.
  for (double dx : {-0.002, 0.0, 0.002}) {
    for (double z : {0.030, 0.0325, 0.035}) {
      ExpectForceClosure(VertexStrategy::kNearest, 1, dx, z);
      ExpectForceClosure(VertexStrategy::kFarthest, 1, dx, z);
    }
  }
}

}  // namespace
}  // namespace tendril::planner
