#include "tendril/planner/contour_fit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/test_meshes.h"

namespace tendril::planner {
namespace {

constexpr double kW = 0.01;     // Every section's radius.
constexpr double kGap = 0.002;  // ContourFitRequest's default.
constexpr double kR = 0.08;     // The target's radius.

// Three sections along +z from the origin, bending toward +x, straight and
// short, beside a sphere whose equator (in the arm's plane y = 0) is a
// circle the base point touches at the fit's offset w + gap.
Scene SphereBesideArm() {
  Scene scene;
  scene.name = "contour_fit";
  for (int k = 0; k < 3; ++k) {
    scene.arm.sections.push_back({kW, 0.05, 0.15, 30.0, -M_PI, M_PI});
    scene.initial.push_back({0.05, 0.0, 0.0});
  }
  scene.target.name = "sphere";
  scene.target.mesh_W = test::IcoSphere({kR + kW + kGap, 0.0, 0.0}, kR, 4);
  scene.target.mesh_W.SetAllVisible();
  scene.contact.distance = 0.004;
  return scene;
}

CrossSectionPolyline EquatorCut(const Scene& scene, const Configuration& C) {
  const CrossSectionMesh mesh(scene.target.mesh_W);
  const CrossSection cut =
      mesh.Compute(ComputeSectionPlane(ComputeFrames(scene.arm, C), 0));
  EXPECT_EQ(cut.polylines.size(), 1u);
  return cut.polylines.at(0);
}

TEST(ContourFitTest, ArmLaidAlongACircleHasTheOffsetCircleCurvature) {
  const Scene scene = SphereBesideArm();
  const CrossSectionPolyline cut = EquatorCut(scene, scene.initial);
  const ContourFitResult fit = FitArmToContour(scene.arm, scene.initial, cut);
  ASSERT_EQ(fit.sections_on_contour, 3) << fit.message;
  // The backbone circle about the sphere's centre, radius R + w + gap (the
  // cut polygon lies slightly inside the sphere, so a little tighter).
  const double kappa = 1.0 / (kR + kW + kGap);
  double followed = 0.0;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(fit.C[i].curvature, kappa, 0.05 * kappa) << i;
    // Each reaches as far along as its longest length allows.
    EXPECT_LE(fit.C[i].length, 0.15 + 1e-12) << i;
    EXPECT_GT(fit.C[i].length, 0.15 - 0.01) << i;
    EXPECT_EQ(fit.C[i].phi, 0.0);
    followed += fit.C[i].length;
  }
  EXPECT_NEAR(fit.contour_followed, followed * kR / (kR + kW + kGap),
              0.05 * followed);
  // Checked in 3-D by the checker: feasible, and every section touches.
  const FeasibilityChecker checker(scene);
  FeasibilityRequest request;
  request.compute_contacts = true;
  const FeasibilityResult r = checker.Check(fit.C, request);
  EXPECT_TRUE(r.feasible);
  std::vector<int> on_section(3, 0);
  for (const Contact& c : r.contacts) ++on_section[c.section];
  for (int i = 0; i < 3; ++i) EXPECT_GT(on_section[i], 0) << i;
  // Every backbone point keeps about w + gap from the sphere's centre.
  const ArmFrames frames = ComputeFrames(scene.arm, fit.C);
  const Eigen::Vector3d center(kR + kW + kGap, 0.0, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int q = 0; q <= 10; ++q) {
      const double d =
          (BackbonePoint(frames, fit.C, i, fit.C[i].length * q / 10) - center)
              .norm();
      EXPECT_GT(d, kR + kW) << i << " " << q;
      EXPECT_LT(d, kR + kW + 2.5 * kGap) << i << " " << q;
    }
  }
}

TEST(ContourFitTest, NothingSeenLeavesTheArmAsItIs) {
  const Scene scene = SphereBesideArm();
  CrossSectionPolyline cut = EquatorCut(scene, scene.initial);
  for (CrossSectionVertex& v : cut.vertices) v.visible = false;
  const ContourFitResult fit = FitArmToContour(scene.arm, scene.initial, cut);
  EXPECT_EQ(fit.sections_on_contour, 0);
  EXPECT_EQ(fit.contour_followed, 0.0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(fit.C[i].length, scene.initial[i].length);
    EXPECT_EQ(fit.C[i].curvature, scene.initial[i].curvature);
  }
  // Unless unseen parts may be aimed at.
  ContourFitRequest any;
  any.seen_only = false;
  EXPECT_EQ(
      FitArmToContour(scene.arm, scene.initial, cut, any).sections_on_contour,
      3);
}

TEST(ContourFitTest, CurvatureLimitsHold) {
  Scene scene = SphereBesideArm();
  // Too stiff to follow the circle (κ_max below 1/(R + w + gap)): whatever
  // the fit does, it stays within the limits.
  for (SectionLimits& lim : scene.arm.sections) lim.curvature_max = 5.0;
  const CrossSectionPolyline cut = EquatorCut(scene, scene.initial);
  const ContourFitResult fit = FitArmToContour(scene.arm, scene.initial, cut);
  EXPECT_TRUE(WithinLimits(scene.arm, fit.C));
}

// A fit from a later section: the sphere lies beside section 2's base in
// section 2's plane turned by φ = π/2, out of section 1's plane (which does
// not cut it). Section 1 and section 2's φ stay; sections 2 and 3 follow
// the offset circle, as the 3-D backbone shows.
TEST(ContourFitTest, ALaterSectionWrapsInItsOwnPlane) {
  Scene scene = SphereBesideArm();
  Configuration C = scene.initial;
  C[0] = {0.07, 3.0, 0.3};  // A bent first section that the fit must keep.
  C[1].phi = M_PI / 2;
  const SectionPlane plane =
      ComputeSectionPlane(ComputeFrames(scene.arm, C), 1);
  const Eigen::Vector3d center = plane.origin_W + (kR + kW + kGap) * plane.x_W;
  scene.target.mesh_W = test::IcoSphere(center, kR, 4);
  scene.target.mesh_W.SetAllVisible();
  const CrossSectionMesh mesh(scene.target.mesh_W);
  EXPECT_TRUE(mesh.Compute(ComputeSectionPlane(ComputeFrames(scene.arm, C), 0))
                  .polylines.empty())
      << "section 1's plane cuts the sphere";
  const CrossSection cut = mesh.Compute(plane);
  ASSERT_EQ(cut.polylines.size(), 1u);
  ContourFitRequest request;
  request.first_section = 1;
  const ContourFitResult fit =
      FitArmToContour(scene.arm, C, cut.polylines[0], request);
  ASSERT_EQ(fit.sections_on_contour, 2) << fit.message;
  EXPECT_EQ(fit.C[0].length, C[0].length);
  EXPECT_EQ(fit.C[0].curvature, C[0].curvature);
  EXPECT_EQ(fit.C[0].phi, C[0].phi);
  EXPECT_EQ(fit.C[1].phi, C[1].phi);
  EXPECT_EQ(fit.C[2].phi, 0.0);
  const double kappa = 1.0 / (kR + kW + kGap);
  const ArmFrames frames = ComputeFrames(scene.arm, fit.C);
  for (int i = 1; i < 3; ++i) {
    EXPECT_NEAR(fit.C[i].curvature, kappa, 0.05 * kappa) << i;
    for (int q = 0; q <= 10; ++q) {
      const double d =
          (BackbonePoint(frames, fit.C, i, fit.C[i].length * q / 10) - center)
              .norm();
      EXPECT_GT(d, kR + kW) << i << " " << q;
      EXPECT_LT(d, kR + kW + 2.5 * kGap) << i << " " << q;
    }
  }
  // In 3-D: feasible, and sections 2 and 3 touch (section 1's tip, at the
  // offset too, may).
  const FeasibilityChecker checker(scene);
  FeasibilityRequest contacts;
  contacts.compute_contacts = true;
  const FeasibilityResult r = checker.Check(fit.C, contacts);
  EXPECT_TRUE(r.feasible);
  std::vector<int> on_section(3, 0);
  for (const Contact& c : r.contacts) ++on_section[c.section];
  EXPECT_GT(on_section[1], 0);
  EXPECT_GT(on_section[2], 0);
}

TEST(ContourFitTest, BadInputIsRejected) {
  const Scene scene = SphereBesideArm();
  const CrossSectionPolyline cut = EquatorCut(scene, scene.initial);
  Configuration short_C = scene.initial;
  short_C.pop_back();
  EXPECT_THROW(FitArmToContour(scene.arm, short_C, cut), std::invalid_argument);
  CrossSectionPolyline one;
  one.vertices.push_back(cut.vertices[0]);
  EXPECT_THROW(FitArmToContour(scene.arm, scene.initial, one),
               std::invalid_argument);
  for (int first : {-1, 3}) {
    ContourFitRequest request;
    request.first_section = first;
    EXPECT_THROW(FitArmToContour(scene.arm, scene.initial, cut, request),
                 std::invalid_argument)
        << first;
  }
}

}  // namespace
}  // namespace tendril::planner
