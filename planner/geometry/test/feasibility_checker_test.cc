#include "tendril/geometry/feasibility_checker.h"

#include <fcl/geometry/shape/box.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"
#include "tendril/test_support/planner_test_scenes.h"
#include "tendril/test_support/test_meshes.h"

namespace tendril::planner {
namespace {

// A configuration near scene.initial: each section's length within 5 cm
// (clamped to its limits), a curvature below half its maximum (biased
// low), phi within 0.3 rad.
Configuration RandomNearInitial(const Scene& scene, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Configuration C = scene.initial;
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    const SectionLimits& lim = scene.arm.sections[k];
    C[k].length = std::clamp(C[k].length + 0.1 * (unit(*rng) - 0.5),
                             lim.length_min, lim.length_max);
    C[k].curvature = unit(*rng) * unit(*rng) * 0.5 * lim.curvature_max;
    C[k].phi += 0.6 * (unit(*rng) - 0.5);
  }
  return C;
}

// An arm at the origin (section 1 leaves along +z), generous limits, and a
// far-away one-triangle target that nothing touches.
Scene BaseScene(const std::vector<double>& radii) {
  Scene scene;
  scene.name = "unit";
  for (double w : radii) {
    SectionLimits lim;
    lim.radius = w;
    lim.length_min = 0.01;
    lim.length_max = 0.5;
    lim.curvature_max = 0.9 / w;
    scene.arm.sections.push_back(lim);
    scene.initial.push_back({0.1, 0.0, 0.0});
  }
  scene.target.name = "far";
  scene.target.mesh_W.vertices = {{10, 10, 10}, {10.1, 10, 10}, {10, 10.1, 10}};
  scene.target.mesh_W.triangles = {{0, 1, 2}};
  scene.target.mesh_W.SetAllVisible();
  return scene;
}

Obstacle Box(const std::string& name, const Eigen::Vector3d& center,
             const Eigen::Vector3d& size) {
  Obstacle o;
  o.name = name;
  o.shape = Obstacle::Shape::kBox;
  o.box_size = size;
  o.X_WO = Eigen::Translation3d(center) * Eigen::Isometry3d::Identity();
  return o;
}

// Section 1 of BaseScene({w}) straight with length 0.2 runs along the z axis
// from 0 to 0.2; its tip zone is the last max(2w, 0.03) = 0.04 m (w = 0.02).
constexpr double kW = 0.02;
constexpr double kS = 0.2;

TEST(FeasibilityCheckerTest, StraightSectionBesideABoxAtKnownDistance) {
  for (const double gap : {2e-3, 1e-6, 0.0, -1e-6, -2e-3}) {
    Scene scene = BaseScene({kW});
    // Face at x = w + gap, spanning z in [-0.05, 0.25].
    scene.obstacles.push_back(
        Box("wall", {kW + gap + 0.05, 0, 0.1}, {0.1, 0.1, 0.3}));
    const FeasibilityChecker checker(scene);
    const Configuration C = {{kS, 0.0, 0.0}};
    const FeasibilityResult r = checker.Check(C);
    // A straight section's capsule is exact: the verdict flips at gap 0
    // (collision is gap < 0).
    EXPECT_EQ(r.feasible, gap >= 0.0) << gap;
    EXPECT_EQ(checker.IsFeasible(C), gap >= 0.0) << gap;
    if (gap < 0.0) {
      EXPECT_EQ(r.first_infeasible_section, 0);
      ASSERT_EQ(r.sections[0].obstacles.size(), 1u);
      EXPECT_EQ(checker.obstacle_name(r.sections[0].obstacles[0]), "wall");
      EXPECT_TRUE(r.sections[0].obstacle.at_body);
      EXPECT_TRUE(r.sections[0].obstacle.at_tip);
      EXPECT_EQ(r.sections[0].obstacle.zone(), SectionZone::kBody);
      EXPECT_FALSE(r.sections[0].penetration.found());
    }
  }
}

TEST(FeasibilityCheckerTest, TargetGapsMatchKnownDistances) {
  // Section 1 straight along z; a box target face at x = w + gap.
  for (const double gap : {0.02, 0.005, 0.0005}) {
    Scene scene = BaseScene({kW, kW});
    const Eigen::Vector3d lo(kW + gap, -0.05, -0.05),
        hi(kW + gap + 0.1, 0.05, 0.15);
    scene.target.mesh_W = ObstacleMesh(testing::BoxAt("target", lo, hi));
    scene.target.mesh_W.SetAllVisible();
    const FeasibilityChecker checker(scene);
    // Section 2 turned away (φ = π) and bent: its backbone leaves the face.
    const Configuration C = {{0.1, 0.0, 0.0}, {0.1, 5.0, M_PI}};
    FeasibilityRequest request;
    request.gap_range = 0.03;
    const FeasibilityResult r = checker.Check(C, request);
    ASSERT_TRUE(r.feasible);
    ASSERT_EQ(r.target_gaps.size(), 2u);
    // Bisection to 1/64 of [−penetration tolerance, range], and twice the
    // 0.25 mm sagitta allowed to the pieces.
    const double tolerance =
        (0.03 + scene.contact.penetration_tolerance) / 64 + 5e-4 + 1e-9;
    EXPECT_NEAR(r.target_gaps[0], gap, tolerance) << gap;
    // Section 2 is nearest at its base, where section 1 ends.
    EXPECT_NEAR(r.target_gaps[1], gap, tolerance) << gap;
    // Beyond the range: +inf; not asked: none.
    request.gap_range = 0.5 * gap;
    EXPECT_TRUE(std::isinf(checker.Check(C, request).target_gaps[0]));
    EXPECT_TRUE(checker.Check(C).target_gaps.empty());
  }
}

TEST(FeasibilityCheckerTest, TipAndBodyCollisionsAreTold) {
  const FeasibilityChecker probe(BaseScene({kW}));
  ASSERT_DOUBLE_EQ(probe.TipZoneLength(0, kS), 0.04);
  // A box 1 mm into the solid over z ∈ [z0, z1]: offending backbone points
  // reach about sqrt(2 w · 1 mm) ≈ 6.3 mm beyond its ends.
  struct Case {
    double z0, z1;
    bool tip, body;
  };
  for (const Case& c :
       {Case{0.19, 0.30, true, false}, Case{0.05, 0.10, false, true},
        Case{0.12, 0.18, true, true}}) {
    Scene scene = BaseScene({kW});
    scene.obstacles.push_back(Box("block",
                                  {kW - 1e-3 + 0.05, 0, 0.5 * (c.z0 + c.z1)},
                                  {0.1, 0.1, c.z1 - c.z0}));
    const FeasibilityChecker checker(scene);
    const FeasibilityResult r = checker.Check({{kS, 0.0, 0.0}});
    const SectionIssue& issue = r.sections[0].obstacle;
    EXPECT_EQ(issue.at_tip, c.tip) << c.z0;
    EXPECT_EQ(issue.at_body, c.body) << c.z0;
    EXPECT_EQ(issue.zone(), c.body ? SectionZone::kBody : SectionZone::kTip);
    // The named point offends: within 6.4 mm of the box's span.
    EXPECT_GT(issue.arc_length, c.z0 - 6.4e-3);
    EXPECT_LT(issue.arc_length, c.z1 + 6.4e-3);
    EXPECT_TRUE(
        issue.point_W.isApprox(Eigen::Vector3d(0, 0, issue.arc_length), 1e-12));
  }
}

TEST(FeasibilityCheckerTest, TipAndBodyPenetrationsAreTold) {
  // An open sheet (the target) in the plane x = w − 2 mm over z ∈ [z0, z1]:
  // penetration is distance < w − 1 mm, reached ≈ 6 mm beyond the sheet.
  struct Case {
    double z0, z1;
    bool tip, body;
  };
  for (const Case& c :
       {Case{0.17, 0.30, true, false}, Case{0.05, 0.10, false, true}}) {
    Scene scene = BaseScene({kW});
    Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
    X_WM.linear() =
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).matrix();
    X_WM.translation() = Eigen::Vector3d(kW - 2e-3, 0, 0);
    // Sheet coordinates (u, v) map to (x, y, z) = (w − 2 mm, v, −u).
    scene.target.mesh_W = test::FlatGrid(-c.z1, -c.z0, -0.05, 0.05, 6, 6, X_WM);
    const FeasibilityChecker checker(scene);
    const FeasibilityResult r = checker.Check({{kS, 0.0, 0.0}});
    EXPECT_FALSE(r.feasible);
    EXPECT_FALSE(r.sections[0].obstacle.found());
    EXPECT_EQ(r.sections[0].penetration.at_tip, c.tip) << c.z0;
    EXPECT_EQ(r.sections[0].penetration.at_body, c.body) << c.z0;
  }
}

// The sheet x = w + 2 mm along the whole straight one-section arm.
Scene TouchingSheetScene() {
  Scene scene = BaseScene({kW});
  Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
  X_WM.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).matrix();
  X_WM.translation() = Eigen::Vector3d(kW + 2e-3, 0, 0);
  scene.target.mesh_W = test::FlatGrid(-0.25, 0.05, -0.05, 0.05, 30, 10, X_WM);
  return scene;
}

TEST(FeasibilityCheckerTest, LongTouchingStretchGivesAFewContacts) {
  // The sheet x = w + 2 mm along the whole straight section.
  Scene scene = TouchingSheetScene();
  const FeasibilityChecker checker(scene);
  FeasibilityRequest request;
  request.compute_contacts = true;
  const FeasibilityResult r = checker.Check({{kS, 0.0, 0.0}}, request);
  EXPECT_TRUE(r.feasible);
  // One contact per 5 cm of the 20 cm stretch.
  ASSERT_EQ(r.contacts.size(), 4u);
  double last = -1.0;
  for (const Contact& c : r.contacts) {
    EXPECT_EQ(c.section, 0);
    EXPECT_NEAR(c.gap, 2e-3, 1e-12);
    EXPECT_NEAR(c.point_W.x(), kW + 2e-3, 1e-12);
    EXPECT_TRUE(c.normal_W.isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12));
    EXPECT_NEAR(c.backbone_point_W.x(), 0.0, 1e-12);
    EXPECT_GT(c.arc_length, last);  // Sorted along the section.
    last = c.arc_length;
  }
}

TEST(FeasibilityCheckerTest, ContactsOnlyOnVisibleTrianglesWhenAsked) {
  // The sheet of LongTouchingStretchGivesAFewContacts, seen only up to
  // z = 0.1 (its vertices above are unseen): with contacts_on_visible_only
  // every contact lies on the seen half, and with nothing seen there is
  // none; feasibility does not change.
  Scene scene = TouchingSheetScene();
  TriangleMesh& mesh = scene.target.mesh_W;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    mesh.visible[v] = mesh.vertices[v].z() <= 0.1 + 1e-9;
  }
  FeasibilityOptions options;
  options.contacts_on_visible_only = true;
  FeasibilityRequest request;
  request.compute_contacts = true;
  const Configuration C = {{kS, 0.0, 0.0}};
  const FeasibilityResult all = FeasibilityChecker(scene).Check(C, request);
  const FeasibilityResult seen =
      FeasibilityChecker(scene, options).Check(C, request);
  EXPECT_EQ(all.contacts.size(), 4u);
  ASSERT_FALSE(seen.contacts.empty());
  EXPECT_LT(seen.contacts.size(), all.contacts.size());
  for (const Contact& c : seen.contacts) {
    EXPECT_LE(c.point_W.z(), 0.1 + 1e-9);
    EXPECT_NEAR(c.gap, 2e-3, 1e-12);
  }
  EXPECT_EQ(seen.feasible, all.feasible);
  std::fill(mesh.visible.begin(), mesh.visible.end(), 0);
  const FeasibilityResult none =
      FeasibilityChecker(scene, options).Check(C, request);
  EXPECT_TRUE(none.contacts.empty());
  EXPECT_EQ(none.feasible, all.feasible);
}

TEST(FeasibilityCheckerTest, ReplaceObstacleSwapsAnAddedGeometry) {
  // A generic obstacle added far away, then replaced by one over the
  // section: the verdict follows the replacement; a copy taken before keeps
  // the old geometry; the scene's own obstacles cannot be replaced.
  Scene scene = BaseScene({kW});
  scene.obstacles.push_back(Box("far_wall", {5, 0, 0}, {0.1, 0.1, 0.1}));
  FeasibilityChecker checker(scene);
  const Configuration C = {{kS, 0.0, 0.0}};
  const Eigen::Isometry3d far(Eigen::Translation3d(1, 0, 0));
  const Eigen::Isometry3d over(Eigen::Translation3d(0, 0, 0.1));
  const int index = checker.AddObstacle(
      "map", std::make_shared<fcl::Boxd>(0.05, 0.05, 0.05), far);
  EXPECT_TRUE(checker.IsFeasible(C));
  const FeasibilityChecker before = checker;
  checker.ReplaceObstacle(index, std::make_shared<fcl::Boxd>(0.05, 0.05, 0.05),
                          over);
  EXPECT_FALSE(checker.IsFeasible(C));
  EXPECT_TRUE(before.IsFeasible(C));
  checker.ReplaceObstacle(index, std::make_shared<fcl::Boxd>(0.01, 0.01, 0.01),
                          far);
  EXPECT_TRUE(checker.IsFeasible(C));
  EXPECT_THROW(
      checker.ReplaceObstacle(0, std::make_shared<fcl::Boxd>(1, 1, 1), far),
      std::invalid_argument);
  EXPECT_THROW(checker.ReplaceObstacle(index, nullptr, far),
               std::invalid_argument);
  EXPECT_THROW(
      checker.ReplaceObstacle(7, std::make_shared<fcl::Boxd>(1, 1, 1), far),
      std::out_of_range);
}

TEST(FeasibilityCheckerTest, OpenMeshWorksFromBothSides) {
  // One big triangle, no inside: the section may come from either side.
  for (const double side : {1.0, -1.0}) {
    for (const double gap : {2e-3, -2e-3}) {
      Scene scene = BaseScene({kW});
      const double x = side * (kW + gap);
      scene.target.mesh_W.vertices = {{x, -1, -1}, {x, 1, -1}, {x, 0, 2}};
      const FeasibilityChecker checker(scene);
      FeasibilityRequest request;
      request.compute_contacts = true;
      const FeasibilityResult r = checker.Check({{kS, 0.0, 0.0}}, request);
      EXPECT_EQ(r.feasible, gap > 0.0);
      EXPECT_EQ(r.sections[0].penetration.found(), gap < 0.0);
      ASSERT_FALSE(r.contacts.empty());
      for (const Contact& c : r.contacts) {
        EXPECT_NEAR(c.gap, gap, 1e-12);
        EXPECT_TRUE(c.normal_W.isApprox(Eigen::Vector3d(-side, 0, 0), 1e-12));
      }
    }
  }
}

// A bent section (radius of curvature ρ = 0.1, bending 1.5 rad) and an
// icosphere target centred on the section's circle: every backbone point is
// exactly ρ from the sphere's centre.
struct WrapCase {
  Scene scene;
  Configuration C;
  Eigen::Vector3d center_W;
};

WrapCase SphereAtCircleCenter(double sphere_radius) {
  WrapCase out{BaseScene({0.015}), {{0.15, 10.0, 0.0}}, {0.1, 0, 0}};
  out.scene.target.mesh_W = test::IcoSphere(out.center_W, sphere_radius, 4);
  return out;
}

// The sampled exact gap (independent of the engine).
double SampledGap(const Scene& scene, const Configuration& C, int k) {
  const ArmFrames frames = ComputeFrames(scene.arm, C);
  const brute::BruteMesh mesh(scene.target.mesh_W);
  const brute::PointGroups pts(
      brute::SampleArc(frames, C, k, 0.0, C[k].length, 1e-4));
  return mesh.MinDistance(pts, 1.0) - scene.arm.sections[k].radius;
}

TEST(FeasibilityCheckerTest, BentSectionWrappedAroundASphereMesh) {
  // Ball gaps chosen so that the mesh gaps (a little larger, as facets lie
  // inside the ball) straddle d_contact = 4 mm and −tol = −1 mm.
  for (const double ball_gap : {4.3e-3, 3.5e-3, -0.6e-3, -1.5e-3}) {
    WrapCase w = SphereAtCircleCenter(0.1 - 0.015 - ball_gap);
    const double g = SampledGap(w.scene, w.C, 0);
    ASSERT_GE(g, ball_gap - 1e-9);
    ASSERT_LT(g, ball_gap + 1.5e-4);
    const FeasibilityChecker checker(w.scene);
    FeasibilityRequest request;
    request.compute_contacts = true;
    const FeasibilityResult r = checker.Check(w.C, request);
    EXPECT_EQ(r.feasible, g > -1e-3 + 1e-4) << ball_gap;
    EXPECT_EQ(r.sections[0].penetration.found(), g < -1e-3) << ball_gap;
    if (g >= 4e-3 + 1e-4) {
      EXPECT_TRUE(r.contacts.empty());
      continue;
    }
    // Touching along the whole 15 cm: a few contacts, spread along it.
    EXPECT_GE(r.contacts.size(), 3u);
    EXPECT_LE(r.contacts.size(), 4u);
    double min_gap = 1.0;
    for (const Contact& c : r.contacts) {
      min_gap = std::min(min_gap, c.gap);
      const Eigen::Vector3d radial =
          (c.backbone_point_W - w.center_W).normalized();
      EXPECT_GT(c.normal_W.dot(radial), 0.998);
    }
    EXPECT_NEAR(min_gap, g, 1.5e-4);
    EXPECT_GT(r.contacts.back().arc_length - r.contacts.front().arc_length,
              0.08);
  }
}

TEST(FeasibilityCheckerTest, BentSectionGrazingASphereMeshFromOutside) {
  // The sphere sits outside the circle on the ray through the arc's middle
  // (arc length 0.075, angle 0.75 rad); the nearest backbone point is there.
  const double rho = 0.1, w = 0.015, sphere_r = 0.03;
  for (const double ball_gap : {5e-3, 2e-3, -3e-3}) {
    Scene scene = BaseScene({w});
    const Eigen::Vector3d O(rho, 0, 0);
    const Eigen::Vector3d out_dir(-std::cos(0.75), 0, std::sin(0.75));
    const Eigen::Vector3d center =
        O + (rho + w + ball_gap + sphere_r) * out_dir;
    scene.target.mesh_W = test::IcoSphere(center, sphere_r, 4);
    const Configuration C = {{0.15, 1.0 / rho, 0.0}};
    const double g = SampledGap(scene, C, 0);
    const FeasibilityChecker checker(scene);
    FeasibilityRequest request;
    request.compute_contacts = true;
    const FeasibilityResult r = checker.Check(C, request);
    EXPECT_EQ(r.sections[0].penetration.found(), g < -1e-3) << ball_gap;
    if (g >= 4e-3) {
      EXPECT_TRUE(r.contacts.empty());
      continue;
    }
    ASSERT_EQ(r.contacts.size(), 1u) << ball_gap;
    EXPECT_NEAR(r.contacts[0].gap, g, 1.5e-4);
    EXPECT_NEAR(r.contacts[0].arc_length, 0.075, 2e-3);
    EXPECT_GT(r.contacts[0].normal_W.dot(-out_dir), 0.998);
    if (r.sections[0].penetration.found()) {
      // The middle of the section is its body.
      EXPECT_TRUE(r.sections[0].penetration.at_body);
      EXPECT_FALSE(r.sections[0].penetration.at_tip);
      EXPECT_NEAR(r.sections[0].penetration.arc_length, 0.075, 0.02);
    }
  }
}

TEST(FeasibilityCheckerTest, SelfCollisionOfACurledArm) {
  // Section 1 straight up, section 2 a half circle of diameter D, section 3
  // straight back down beside section 1, D apart.
  const double w1 = 0.02, w2 = 0.01, w3 = 0.014;
  for (const double clearance : {5e-4, 1e-6, -1e-6, -5e-4}) {
    const double D = w1 + w3 + clearance;
    const Scene scene = BaseScene({w1, w2, w3});
    const FeasibilityChecker checker(scene);
    const Configuration C = {
        {0.2, 0.0, 0.0}, {M_PI * D / 2, 2.0 / D, 0.0}, {0.15, 0.0, 0.0}};
    const FeasibilityResult r = checker.Check(C);
    // Parallel straight sections: exact.
    EXPECT_EQ(r.feasible, clearance >= 0.0) << clearance;
    const std::vector<int> expect_0 =
        clearance < 0 ? std::vector<int>{2} : std::vector<int>{};
    const std::vector<int> expect_2 =
        clearance < 0 ? std::vector<int>{0} : std::vector<int>{};
    EXPECT_EQ(r.sections[0].self_collisions, expect_0);
    EXPECT_EQ(r.sections[2].self_collisions, expect_2);
    EXPECT_TRUE(r.sections[1].self_collisions.empty());  // Only adjacent ones.
  }
}

TEST(FeasibilityCheckerTest, SelfCollisionOfBentSections) {
  // Two bent sections (1 and 3) compared with sampled distances.
  const Scene scene = BaseScene({0.02, 0.017, 0.014, 0.011});
  const FeasibilityChecker checker(scene);
  std::mt19937_64 rng(3);
  int colliding = 0;
  for (int i = 0; i < 300; ++i) {
    Configuration C;
    for (int k = 0; k < 4; ++k) {
      C.push_back({std::uniform_real_distribution<double>(0.05, 0.2)(rng),
                   std::uniform_real_distribution<double>(
                       0.0, 0.9 / scene.arm.sections[k].radius)(rng),
                   std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)});
    }
    const FeasibilityResult r = checker.Check(C);
    const ArmFrames frames = ComputeFrames(scene.arm, C);
    for (const auto& [i0, j0] : {std::pair{0, 2}, {0, 3}, {1, 3}}) {
      const brute::PointGroups a(
          brute::SampleArc(frames, C, i0, 0, C[i0].length, 2e-4));
      const brute::PointGroups b(
          brute::SampleArc(frames, C, j0, 0, C[j0].length, 2e-4));
      const double R =
          scene.arm.sections[i0].radius + scene.arm.sections[j0].radius;
      const double gap = brute::MinDistance(a, b, R + 0.01) - R;
      const auto& list = r.sections[i0].self_collisions;
      const bool listed = std::find(list.begin(), list.end(), j0) != list.end();
      if (listed) {
        ++colliding;
        EXPECT_LT(gap, 1e-4 + 2e-4 + 1e-9);
      } else {
        EXPECT_GE(gap, -1e-9);
      }
    }
  }
  EXPECT_GT(colliding, 10);  // The sample has both outcomes.
}

TEST(FeasibilityCheckerTest, RequestsStopWhereAsked) {
  // Section 1 collides with a wall; section 3 also does, farther up.
  Scene scene = BaseScene({0.02, 0.02, 0.02});
  scene.obstacles.push_back(Box("wall", {0.069, 0, 0.15}, {0.1, 0.1, 0.4}));
  const FeasibilityChecker checker(scene);
  const Configuration C = {{0.1, 0, 0}, {0.1, 0, 0}, {0.1, 0, 0}};
  const FeasibilityResult full = checker.Check(C);
  EXPECT_FALSE(full.feasible);
  EXPECT_EQ(full.first_infeasible_section, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(full.sections[k].checked);
    EXPECT_FALSE(full.sections[k].feasible());
  }
  FeasibilityRequest stop;
  stop.stop_at_first_infeasible_section = true;
  const FeasibilityResult first = checker.Check(C, stop);
  EXPECT_TRUE(first.sections[0].checked);
  EXPECT_FALSE(first.sections[1].checked);
  EXPECT_FALSE(first.sections[2].checked);
  EXPECT_EQ(first.sections[0].obstacles, full.sections[0].obstacles);
  FeasibilityRequest verdict;
  verdict.verdict_only = true;
  const FeasibilityResult v = checker.Check(C, verdict);
  EXPECT_FALSE(v.feasible);
  EXPECT_EQ(v.first_infeasible_section, 0);
  EXPECT_FALSE(v.sections[1].checked);
}

TEST(FeasibilityCheckerTest, CountsEveryWholeConfigurationCheck) {
  const Scene scene = BaseScene({0.02});
  FeasibilityChecker checker(scene);
  EXPECT_EQ(checker.num_checks(), 0);
  checker.Check({{0.1, 0, 0}});
  checker.IsFeasible({{0.1, 0, 0}});
  EXPECT_EQ(checker.num_checks(), 2);
  const MotionResult m =
      checker.CheckMotion({{0.1, 0, 0}}, {{0.2, 0, 0}}, MotionRequest{});
  EXPECT_EQ(checker.num_checks(), 2 + m.num_samples);
  checker.ResetCheckCount();
  EXPECT_EQ(checker.num_checks(), 0);
  // A second look at the same configuration for more details is not a
  // check of its own, and answers as a counted check does.
  FeasibilityRequest contacts;
  contacts.compute_contacts = true;
  const FeasibilityResult first = checker.Check({{0.1, 0, 0}}, contacts);
  FeasibilityRequest again = contacts;
  again.gap_range = 0.03;
  again.counts_as_check = false;
  const FeasibilityResult second = checker.Check({{0.1, 0, 0}}, again);
  EXPECT_EQ(checker.num_checks(), 1);
  again.counts_as_check = true;
  const FeasibilityResult counted = checker.Check({{0.1, 0, 0}}, again);
  EXPECT_EQ(checker.num_checks(), 2);
  EXPECT_EQ(second.feasible, first.feasible);
  EXPECT_EQ(second.contacts.size(), first.contacts.size());
  ASSERT_EQ(second.target_gaps.size(), counted.target_gaps.size());
  EXPECT_EQ(second.target_gaps, counted.target_gaps);
}

TEST(FeasibilityCheckerTest, CopiesAnswerAlikeAndCountApart) {
  Scene scene = BaseScene({kW});
  scene.obstacles.push_back(
      Box("wall", {kW + 1e-3 + 0.05, 0, 0.1}, {0.1, 0.1, 0.3}));
  const FeasibilityChecker original(scene);
  FeasibilityChecker copy = original;
  EXPECT_FALSE(copy.IsFeasible({{kS, 5.0, 0.0}}));  // Bends into the wall.
  EXPECT_TRUE(copy.IsFeasible({{kS, 5.0, M_PI}}));  // Bends away.
  EXPECT_EQ(copy.num_checks(), 2);
  EXPECT_EQ(original.num_checks(), 0);
}

TEST(FeasibilityCheckerTest, RejectsBadInput) {
  const Scene scene = BaseScene({0.02, 0.02});
  const FeasibilityChecker checker(scene);
  EXPECT_THROW(checker.Check({{0.1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(checker.Check({{0.1, -1.0, 0}, {0.1, 0, 0}}),
               std::invalid_argument);
  EXPECT_THROW(checker.IsFeasible({{NAN, 0, 0}, {0.1, 0, 0}}),
               std::invalid_argument);
  Scene thin = scene;
  thin.arm.sections[1].radius = thin.contact.penetration_tolerance;
  EXPECT_THROW(FeasibilityChecker{thin}, std::invalid_argument);
  Scene empty = scene;
  empty.target.mesh_W.triangles.clear();
  EXPECT_THROW(FeasibilityChecker{empty}, std::invalid_argument);
  FeasibilityOptions coarse;
  coarse.resolution = 1e-3;
  EXPECT_THROW(FeasibilityChecker(scene, coarse), std::invalid_argument);
  Scene flat_box = scene;
  flat_box.obstacles.push_back(Box("flat", {1, 0, 0}, {0.1, 0.0, 0.1}));
  EXPECT_THROW(FeasibilityChecker{flat_box}, std::invalid_argument);
}

TEST(FeasibilityCheckerTest, AnyFclGeometryCanBeAnObstacle) {
  // teapot_u's walls given as generic fcl::Box obstacles (the path an
  // fcl::OcTree would take) give the same verdicts as the scene's boxes.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/teapot_u.yaml");
  Scene bare = scene;
  bare.obstacles.clear();
  FeasibilityChecker generic(bare);
  for (const Obstacle& o : scene.obstacles) {
    ASSERT_EQ(o.shape, Obstacle::Shape::kBox);
    generic.AddObstacle(o.name, std::make_shared<fcl::Boxd>(o.box_size),
                        o.X_WO);
  }
  const FeasibilityChecker builtin(scene);
  ASSERT_EQ(generic.num_obstacles(), builtin.num_obstacles());
  std::mt19937_64 rng(11);
  int colliding = 0;
  for (int i = 0; i < 500; ++i) {
    Configuration C;
    for (const SectionLimits& lim : scene.arm.sections) {
      C.push_back(
          {std::uniform_real_distribution<double>(lim.length_min,
                                                  lim.length_max)(rng),
           std::uniform_real_distribution<double>(0, lim.curvature_max)(rng),
           std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)});
    }
    const FeasibilityResult a = generic.Check(C);
    const FeasibilityResult b = builtin.Check(C);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(a.sections[k].obstacles, b.sections[k].obstacles);
      colliding += !b.sections[k].obstacles.empty();
    }
  }
  EXPECT_GT(colliding, 100);
}

TEST(FeasibilityCheckerTest, TeapotInitialConfigurationAgreesWithSampling) {
  // C0 of teapot_u (a straight stick beside the teapot and the right wall),
  // against sampled gaps; the expectations come from the samples, not from
  // the scene's comments, so retuning the scene does not break this.
  Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                          "/deploy/scenes/teapot_u.yaml");
  const Configuration& C0 = scene.initial;
  const int n = scene.arm.num_sections();
  std::vector<double> target_gap(n);
  for (int k = 0; k < n; ++k) target_gap[k] = SampledGap(scene, C0, k);
  int nearest = 0;
  for (int k = 1; k < n; ++k) {
    if (target_gap[k] < target_gap[nearest]) nearest = k;
  }
  ASSERT_GT(target_gap[nearest], 0.0);
  {
    const FeasibilityChecker checker(scene);
    EXPECT_TRUE(checker.IsFeasible(C0));
  }
  // With d_contact just above the nearest section's gap, exactly the
  // sections below it touch, at the sampled gaps.
  scene.contact.distance = target_gap[nearest] + 5e-4;
  const FeasibilityChecker checker(scene);
  FeasibilityRequest request;
  request.compute_contacts = true;
  const FeasibilityResult r = checker.Check(C0, request);
  EXPECT_TRUE(r.feasible);
  std::vector<double> engine_gap(n, 1.0);
  for (const Contact& c : r.contacts) {
    engine_gap[c.section] = std::min(engine_gap[c.section], c.gap);
  }
  for (int k = 0; k < n; ++k) {
    if (target_gap[k] < scene.contact.distance - 1.5e-4) {
      EXPECT_NEAR(engine_gap[k], target_gap[k], 1.5e-4) << k;
    } else if (target_gap[k] > scene.contact.distance + 1e-4) {
      EXPECT_EQ(engine_gap[k], 1.0) << k;
    }
  }
  EXPECT_LT(engine_gap[nearest], 1.0);
  // The right wall: thickened toward the arm by its sampled gap ± 0.1 mm.
  int wall = -1;
  for (int o = 0; o < static_cast<int>(scene.obstacles.size()); ++o) {
    if (scene.obstacles[o].name == "wall_right") wall = o;
  }
  ASSERT_GE(wall, 0);
  const ArmFrames frames = ComputeFrames(scene.arm, C0);
  const brute::BruteObstacle wall_brute(scene.obstacles[wall]);
  double wall_gap = 1.0;
  for (int k = 0; k < n; ++k) {
    const brute::PointGroups pts(
        brute::SampleArc(frames, C0, k, 0.0, C0[k].length, 1e-4));
    wall_gap = std::min(wall_gap, wall_brute.MinDistance(pts, 1.0) -
                                      scene.arm.sections[k].radius);
  }
  ASSERT_GT(wall_gap, 2e-4);
  for (const double extra : {1e-4, -1e-4}) {
    Scene tight = scene;
    tight.obstacles[wall].box_size.x() += 2.0 * (wall_gap + extra);
    EXPECT_EQ(FeasibilityChecker(tight).IsFeasible(C0), extra < 0) << extra;
  }
}

TEST(FeasibilityCheckerTest, DetailsOnlyWhenFeasibleChangeNoFeasibleAnswer) {
  // Random configurations of teapot_u's arm near C0 (many touching or
  // pressing into the teapot, some into the walls or themselves): with
  // details_only_when_feasible a feasible answer is the one without it, bit
  // for bit (contacts, gaps, every section's details); an infeasible one
  // has the same verdict and details but no contacts and every gap +∞.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/teapot_u.yaml");
  const FeasibilityChecker checker(scene);
  FeasibilityRequest full;
  full.compute_contacts = true;
  full.gap_range = 0.03;
  FeasibilityRequest lazy = full;
  lazy.details_only_when_feasible = true;
  std::mt19937_64 rng(17);
  int feasible = 0, infeasible = 0, with_contacts = 0;
  for (int q = 0; q < 300; ++q) {
    const Configuration C = RandomNearInitial(scene, &rng);
    const FeasibilityResult a = checker.Check(C, full);
    const FeasibilityResult b = checker.Check(C, lazy);
    SCOPED_TRACE("configuration " + std::to_string(q));
    ASSERT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(a.first_infeasible_section, b.first_infeasible_section);
    ASSERT_EQ(a.sections.size(), b.sections.size());
    for (size_t k = 0; k < a.sections.size(); ++k) {
      const SectionFeasibility& x = a.sections[k];
      const SectionFeasibility& y = b.sections[k];
      EXPECT_EQ(x.checked, y.checked);
      EXPECT_EQ(x.obstacles, y.obstacles);
      EXPECT_EQ(x.self_collisions, y.self_collisions);
      EXPECT_EQ(x.penetration.at_tip, y.penetration.at_tip);
      EXPECT_EQ(x.penetration.at_body, y.penetration.at_body);
      EXPECT_EQ(x.penetration.arc_length, y.penetration.arc_length);
      EXPECT_EQ(x.obstacle.arc_length, y.obstacle.arc_length);
    }
    if (!a.feasible) {
      ++infeasible;
      EXPECT_TRUE(b.contacts.empty());
      for (double g : b.target_gaps) EXPECT_EQ(g, INFINITY);
      continue;
    }
    ++feasible;
    with_contacts += a.contacts.empty() ? 0 : 1;
    EXPECT_EQ(a.target_gaps, b.target_gaps);
    ASSERT_EQ(a.contacts.size(), b.contacts.size());
    for (size_t i = 0; i < a.contacts.size(); ++i) {
      const Contact& x = a.contacts[i];
      const Contact& y = b.contacts[i];
      EXPECT_EQ(x.section, y.section);
      EXPECT_EQ(x.arc_length, y.arc_length);
      EXPECT_EQ(x.point_W, y.point_W);
      EXPECT_EQ(x.normal_W, y.normal_W);
      EXPECT_EQ(x.backbone_point_W, y.backbone_point_W);
      EXPECT_EQ(x.gap, y.gap);
    }
  }
  // Both kinds, and feasible ones that touch.
  EXPECT_GT(feasible, 20);
  EXPECT_GT(infeasible, 20);
  EXPECT_GT(with_contacts, 5);
}

TEST(FeasibilityCheckerTest, ReplaceTargetAnswersAsABuiltChecker) {
  // teapot_u's teapot grown by 8 % above z = 0.05 (a fused mesh that
  // changed in part): a checker whose target was replaced by it gives, on
  // random configurations near C0, the verdicts, gaps and contacts of a
  // checker built on the scene with that teapot (contact points the same
  // unless two triangles are exactly as near; gaps within one step of
  // their bisection, range / 64, since a borderline "within" of the
  // bisection depends on the tree's order), keeps an added obstacle, and
  // keeps most of its hierarchy's cells; a copy made before keeps the old
  // target.
  Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                          "/deploy/scenes/teapot_u.yaml");
  Scene grown = scene;
  const Eigen::Vector3d c = scene.target.mesh_W.vertices.front();
  for (Eigen::Vector3d& v : grown.target.mesh_W.vertices) {
    if (v.z() > 0.05) v = c + 1.08 * (v - c);
  }
  FeasibilityChecker replaced(scene);
  const auto box = std::make_shared<fcl::Boxd>(0.02, 0.02, 0.02);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << 0.0, -0.12, 0.12;
  FeasibilityChecker built(grown);
  const FeasibilityChecker before = replaced;
  replaced.AddObstacle("box", box, X_WB);
  built.AddObstacle("box", box, X_WB);
  replaced.ReplaceTarget(grown.target.mesh_W);
  EXPECT_EQ(replaced.num_obstacles(), built.num_obstacles());
  EXPECT_EQ(replaced.num_target_cells_kept(), 0);  // Built fresh before.
  replaced.ReplaceTarget(grown.target.mesh_W);     // The same mesh again.
  EXPECT_EQ(replaced.num_target_cells_kept(), replaced.num_target_cells());
  EXPECT_GT(replaced.num_target_cells(), 10);
  FeasibilityRequest full;
  full.compute_contacts = true;
  full.gap_range = 0.03;
  std::mt19937_64 rng(29);
  int feasible = 0, infeasible = 0, contacts = 0, differs_from_old = 0;
  for (int q = 0; q < 200; ++q) {
    const Configuration C = RandomNearInitial(scene, &rng);
    const FeasibilityResult a = replaced.Check(C, full);
    const FeasibilityResult b = built.Check(C, full);
    SCOPED_TRACE("configuration " + std::to_string(q));
    ASSERT_EQ(a.feasible, b.feasible);
    EXPECT_EQ(a.first_infeasible_section, b.first_infeasible_section);
    const FeasibilityResult old = before.Check(C, full);
    differs_from_old += old.feasible != a.feasible ||
                        old.target_gaps != a.target_gaps ||
                        old.contacts.size() != a.contacts.size();
    if (!a.feasible) {
      ++infeasible;
      continue;
    }
    ++feasible;
    ASSERT_EQ(a.target_gaps.size(), b.target_gaps.size());
    for (size_t k = 0; k < a.target_gaps.size(); ++k) {
      if (std::isinf(a.target_gaps[k]) || std::isinf(b.target_gaps[k])) {
        EXPECT_EQ(a.target_gaps[k], b.target_gaps[k]);
      } else {
        EXPECT_NEAR(a.target_gaps[k], b.target_gaps[k], 0.03 / 64 + 1e-9);
      }
    }
    ASSERT_EQ(a.contacts.size(), b.contacts.size());
    for (size_t i = 0; i < a.contacts.size(); ++i) {
      EXPECT_EQ(a.contacts[i].section, b.contacts[i].section);
      EXPECT_EQ(a.contacts[i].gap, b.contacts[i].gap);
      EXPECT_LT((a.contacts[i].point_W - b.contacts[i].point_W).norm(), 1e-9);
    }
    contacts += static_cast<int>(a.contacts.size());
  }
  EXPECT_GT(feasible, 10);
  EXPECT_GT(infeasible, 20);
  EXPECT_GT(contacts, 5);
  EXPECT_GT(differs_from_old, 10);  // The change mattered to many.
}

// Every field of two results equal, bit for bit.
void ExpectSameResult(const FeasibilityResult& a, const FeasibilityResult& b) {
  EXPECT_EQ(a.feasible, b.feasible);
  EXPECT_EQ(a.first_infeasible_section, b.first_infeasible_section);
  ASSERT_EQ(a.sections.size(), b.sections.size());
  for (size_t k = 0; k < a.sections.size(); ++k) {
    SCOPED_TRACE("section " + std::to_string(k));
    const SectionFeasibility& x = a.sections[k];
    const SectionFeasibility& y = b.sections[k];
    EXPECT_EQ(x.checked, y.checked);
    EXPECT_EQ(x.obstacles, y.obstacles);
    EXPECT_EQ(x.self_collisions, y.self_collisions);
    for (const auto& [i, j] : {std::pair(&x.obstacle, &y.obstacle),
                               std::pair(&x.penetration, &y.penetration)}) {
      EXPECT_EQ(i->at_tip, j->at_tip);
      EXPECT_EQ(i->at_body, j->at_body);
      EXPECT_EQ(i->arc_length, j->arc_length);
      EXPECT_EQ(i->point_W, j->point_W);
    }
  }
  EXPECT_EQ(a.target_gaps, b.target_gaps);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    const Contact& x = a.contacts[i];
    const Contact& y = b.contacts[i];
    EXPECT_EQ(x.section, y.section);
    EXPECT_EQ(x.arc_length, y.arc_length);
    EXPECT_EQ(x.point_W, y.point_W);
    EXPECT_EQ(x.normal_W, y.normal_W);
    EXPECT_EQ(x.backbone_point_W, y.backbone_point_W);
    EXPECT_EQ(x.gap, y.gap);
  }
}

TEST(FeasibilityCheckerTest, MemoizedSectionsAnswerAsAFreshWorkspace) {
  // A workspace keeps each section's test outcomes per configuration prefix
  // C[0..k] and reuses them. Random walks of teapot_u's arm near C0 (with
  // an added FCL box), each step changing one section, returning to an
  // earlier configuration, or jumping anywhere, under every kind of
  // request: the answers through one long-lived workspace equal, field for
  // field, those of a fresh workspace per check (which has no memo), also
  // after the target (the teapot grown by 10 %) and the added obstacle are
  // replaced mid-walk (without a new memo state both would fail).
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/teapot_u.yaml");
  Scene grown = scene;
  const Eigen::Vector3d c = scene.target.mesh_W.vertices.front();
  for (Eigen::Vector3d& v : grown.target.mesh_W.vertices) {
    v = c + 1.1 * (v - c);
  }
  FeasibilityChecker checker(scene);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << 0.0, -0.12, 0.12;
  const int box = checker.AddObstacle(
      "box", std::make_shared<fcl::Boxd>(0.02, 0.02, 0.02), X_WB);
  std::vector<FeasibilityRequest> requests(7);
  requests[0].compute_contacts = true;
  requests[0].gap_range = 0.03;
  requests[1] = requests[0];
  requests[1].details_only_when_feasible = true;
  requests[2].verdict_only = true;
  requests[3].verdict_only = true;
  requests[3].stop_at_first_infeasible_section = true;
  requests[4].compute_contacts = true;
  requests[4].stop_at_first_infeasible_section = true;
  requests[5].gap_range = 0.02;
  requests[6] = requests[3];
  requests[6].last_section = 1;
  const int n = scene.arm.num_sections();
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FeasibilityWorkspace kept;
  // The walk goes on from its last feasible configuration.
  Configuration current = scene.initial;
  std::vector<Configuration> history = {current};
  int feasible = 0, infeasible = 0, contacts = 0;
  for (int q = 0; q < 1200; ++q) {
    if (q == 600) {
      checker.ReplaceTarget(grown.target.mesh_W);
      X_WB.translation() << 0.01, -0.11, 0.1;
      checker.ReplaceObstacle(
          box, std::make_shared<fcl::Boxd>(0.03, 0.02, 0.02), X_WB);
    }
    const double pick = unit(rng);
    Configuration C = current;
    if (pick < 0.7) {
      // One section moves (the later ones move with it).
      const int k = static_cast<int>(unit(rng) * n) % n;
      const SectionLimits& lim = scene.arm.sections[k];
      C[k].curvature = std::clamp(C[k].curvature + 4.0 * (unit(rng) - 0.5), 0.0,
                                  0.5 * lim.curvature_max);
      C[k].length = std::clamp(C[k].length + 0.01 * (unit(rng) - 0.5),
                               lim.length_min, lim.length_max);
      if (unit(rng) < 0.3) C[k].phi += 0.2 * (unit(rng) - 0.5);
    } else if (pick < 0.9) {
      C = history[static_cast<size_t>(unit(rng) * history.size()) %
                  history.size()];
    } else {
      C = RandomNearInitial(scene, &rng);
    }
    history.push_back(C);
    const FeasibilityRequest& request = requests[q % requests.size()];
    FeasibilityWorkspace fresh;
    const FeasibilityResult a = checker.Check(C, request, &kept);
    const FeasibilityResult b = checker.Check(C, request, &fresh);
    SCOPED_TRACE("step " + std::to_string(q));
    ExpectSameResult(a, b);
    FeasibilityWorkspace fresh_verdict;
    const bool whole = checker.IsFeasible(C, &fresh_verdict);
    EXPECT_EQ(checker.IsFeasible(C, &kept), whole);
    (whole ? feasible : infeasible) += 1;
    if (whole) current = C;
    contacts += static_cast<int>(b.contacts.size());
  }
  EXPECT_GT(feasible, 200);
  EXPECT_GT(infeasible, 200);
  EXPECT_GT(contacts, 200);
}

TEST(FeasibilityCheckerTest, LastSectionGivesTheWholeCheckVerdictUpToIt) {
  // With last_section = s a check looks at sections 0..s only (and their
  // pairs with every section): on random configurations near teapot_u's C0,
  // verdict only and stopping at the first infeasible section (the knot
  // generator's question "does C fail at or before s?"), it fails exactly
  // when the whole check fails at a section <= s, at that section; with
  // full details, sections 0..s, their contacts and gaps are the whole
  // check's, bit for bit, and later sections are unchecked.
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/teapot_u.yaml");
  const FeasibilityChecker checker(scene);
  const int n = scene.arm.num_sections();
  FeasibilityRequest verdict;
  verdict.verdict_only = true;
  verdict.stop_at_first_infeasible_section = true;
  FeasibilityRequest full;
  full.compute_contacts = true;
  full.gap_range = 0.03;
  std::mt19937_64 rng(53);
  int early = 0, late = 0, feasible = 0;
  for (int q = 0; q < 200; ++q) {
    const Configuration C = RandomNearInitial(scene, &rng);
    const FeasibilityResult whole = checker.Check(C, verdict);
    const FeasibilityResult whole_full = checker.Check(C, full);
    for (int s = 0; s < n; ++s) {
      SCOPED_TRACE("configuration " + std::to_string(q) + ", last section " +
                   std::to_string(s));
      FeasibilityRequest upto = verdict;
      upto.last_section = s;
      const FeasibilityResult r = checker.Check(C, upto);
      const bool fails_by_s =
          !whole.feasible && whole.first_infeasible_section <= s;
      EXPECT_EQ(!r.feasible, fails_by_s);
      if (fails_by_s) {
        EXPECT_EQ(r.first_infeasible_section, whole.first_infeasible_section);
        ++early;
      } else {
        (whole.feasible ? feasible : late) += 1;
      }
      FeasibilityRequest upto_full = full;
      upto_full.last_section = s;
      const FeasibilityResult f = checker.Check(C, upto_full);
      for (int k = 0; k < n; ++k) {
        EXPECT_EQ(f.sections[k].checked, k <= s) << k;
        if (k > s) continue;
        EXPECT_EQ(f.sections[k].obstacles, whole_full.sections[k].obstacles);
        EXPECT_EQ(f.sections[k].self_collisions,
                  whole_full.sections[k].self_collisions);
        EXPECT_EQ(f.sections[k].penetration.arc_length,
                  whole_full.sections[k].penetration.arc_length);
        EXPECT_EQ(f.target_gaps[k], whole_full.target_gaps[k]);
      }
      std::vector<Contact> expected;
      for (const Contact& c : whole_full.contacts) {
        if (c.section <= s) expected.push_back(c);
      }
      ASSERT_EQ(f.contacts.size(), expected.size());
      for (size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(f.contacts[i].point_W, expected[i].point_W);
        EXPECT_EQ(f.contacts[i].gap, expected[i].gap);
      }
    }
  }
  // Failures before, at and after the last section, and feasible ones.
  EXPECT_GT(early, 50);
  EXPECT_GT(late, 50);
  EXPECT_GT(feasible, 20);
}

TEST(FeasibilityCheckerTest, MotionSpeedBoundHolds) {
  const Scene scene = BaseScene({0.02, 0.017, 0.014, 0.011});
  const FeasibilityChecker checker(scene);
  std::mt19937_64 rng(8);
  auto random_config = [&]() {
    Configuration C;
    for (const SectionLimits& lim : scene.arm.sections) {
      C.push_back(
          {std::uniform_real_distribution<double>(0.05, 0.25)(rng),
           std::uniform_real_distribution<double>(0, lim.curvature_max)(rng),
           std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)});
    }
    return C;
  };
  for (int trial = 0; trial < 50; ++trial) {
    const Configuration A = random_config();
    const Configuration B = random_config();
    const double bound = checker.MotionSpeedBound(A, B);
    // Fastest sampled backbone point (by section and fraction of length).
    constexpr int kSteps = 400;
    double fastest = 0.0;
    ArmFrames prev_frames = ComputeFrames(scene.arm, A);
    Configuration prev = A;
    for (int i = 1; i <= kSteps; ++i) {
      const Configuration Q = Interpolate(A, B, double(i) / kSteps);
      const ArmFrames frames = ComputeFrames(scene.arm, Q);
      for (int k = 0; k < 4; ++k) {
        for (double f = 0.0; f <= 1.0; f += 0.125) {
          const Eigen::Vector3d a =
              BackbonePoint(prev_frames, prev, k, f * prev[k].length);
          const Eigen::Vector3d b =
              BackbonePoint(frames, Q, k, f * Q[k].length);
          fastest = std::max(fastest, (b - a).norm() * kSteps);
        }
      }
      prev = Q;
      prev_frames = frames;
    }
    EXPECT_LE(fastest, bound * (1 + 1e-9));
    EXPECT_GT(fastest, bound / 40);  // And not absurdly loose.
  }
}

TEST(FeasibilityCheckerTest, MotionStepLengthBoundsTheTravel) {
  // Over [u, u + Δ] no sampled backbone point's path (summed over fine
  // sub-steps) exceeds δ, for random lines and planner-sized steps.
  const Scene scene = BaseScene({0.02, 0.017, 0.014, 0.011});
  const FeasibilityChecker checker(scene);
  std::mt19937_64 rng(9);
  constexpr double kDelta = 1e-3;
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    Configuration A, B;
    const bool small = trial % 2 == 0;
    for (const SectionLimits& lim : scene.arm.sections) {
      A.push_back(
          {std::uniform_real_distribution<double>(0.05, 0.25)(rng),
           std::uniform_real_distribution<double>(0, lim.curvature_max)(rng),
           std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)});
      SectionConfig b = A.back();
      if (small) {
        b.length += 0.005;
        b.curvature += 0.25;
        b.phi += 0.05;
      } else {
        b = {std::uniform_real_distribution<double>(0.05, 0.25)(rng),
             std::uniform_real_distribution<double>(0, lim.curvature_max)(rng),
             std::uniform_real_distribution<double>(-M_PI, M_PI)(rng)};
      }
      B.push_back(b);
    }
    const double u = std::uniform_real_distribution<double>(0.0, 0.9)(rng);
    const double step = checker.MotionStepLength(A, B, u, kDelta);
    // Never worse than the global bound.
    EXPECT_GE(step, kDelta / checker.MotionSpeedBound(A, B) * (1 - 1e-12));
    const double end = std::min(1.0, u + step);
    constexpr int kSub = 200;
    std::vector<double> travel(4 * 9, 0.0);
    Configuration prev = Interpolate(A, B, u);
    ArmFrames prev_frames = ComputeFrames(scene.arm, prev);
    for (int i = 1; i <= kSub; ++i) {
      const Configuration Q = Interpolate(A, B, u + (end - u) * i / kSub);
      const ArmFrames frames = ComputeFrames(scene.arm, Q);
      for (int k = 0; k < 4; ++k) {
        for (int f = 0; f <= 8; ++f) {
          travel[k * 9 + f] +=
              (BackbonePoint(frames, Q, k, f / 8.0 * Q[k].length) -
               BackbonePoint(prev_frames, prev, k, f / 8.0 * prev[k].length))
                  .norm();
        }
      }
      prev = Q;
      prev_frames = frames;
    }
    for (double t : travel) {
      EXPECT_LE(t, kDelta * (1 + 1e-9));
      worst = std::max(worst, t);
    }
  }
  EXPECT_GT(worst, 0.1 * kDelta);  // Not absurdly short steps.
}

TEST(FeasibilityCheckerTest, MotionThroughAThinPlateIsCaught) {
  // A bent section turning about its base tangent sweeps through a 2 mm
  // plate that neither end configuration touches.
  Scene scene = BaseScene({0.01});
  scene.obstacles.push_back(Box("plate", {0.15, 0.0, 0.15}, {0.1, 2e-3, 0.1}));
  const FeasibilityChecker checker(scene);
  const Configuration A = {{0.2, 8.0, -1.0}};
  const Configuration B = {{0.2, 8.0, 1.0}};
  ASSERT_TRUE(checker.IsFeasible(A));
  ASSERT_TRUE(checker.IsFeasible(B));
  ASSERT_FALSE(checker.IsFeasible({{0.2, 8.0, 0.0}}));
  const MotionResult m = checker.CheckMotion(A, B);
  EXPECT_FALSE(m.feasible);
  EXPECT_GT(m.first_infeasible_u, 0.0);
  EXPECT_LT(m.first_infeasible_u, 0.5);
  EXPECT_LT(m.last_feasible_u, m.first_infeasible_u);
  EXPECT_EQ(m.num_samples, m.num_intervals);
  // Away from the plate the same sweep is clear.
  const MotionResult clear =
      checker.CheckMotion({{0.2, 8.0, 2.0}}, {{0.2, 8.0, 3.0}});
  EXPECT_TRUE(clear.feasible);
  EXPECT_EQ(clear.num_samples, clear.num_intervals);
  EXPECT_DOUBLE_EQ(clear.last_feasible_u, 1.0);
  // Identical ends: one sample.
  EXPECT_EQ(checker.CheckMotion(A, A).num_samples, 1);
}

}  // namespace
}  // namespace tendril::planner
