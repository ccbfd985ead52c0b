#include "tendril/model/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tendril::planner {
namespace {

constexpr double kTol = 1e-12;

ArmModel MakeArm(int n, const Eigen::Isometry3d& X_WBase) {
  ArmModel arm;
  arm.X_WBase = X_WBase;
  for (int k = 0; k < n; ++k) {
    arm.sections.push_back({0.02, 0.05, 0.4, 20.0, -M_PI, M_PI});
  }
  return arm;
}

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

Configuration RandomConfiguration(const ArmModel& arm, std::mt19937_64& rng) {
  Configuration C;
  for (const SectionLimits& lim : arm.sections) {
    std::uniform_real_distribution<double> s(lim.length_min, lim.length_max);
    SectionConfig q;
    q.length = s(rng);
    const double kmax = std::min(lim.curvature_max, 6.0 / q.length);
    q.curvature = std::uniform_real_distribution<double>(0.0, kmax)(rng);
    q.phi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
    C.push_back(q);
  }
  return C;
}

TEST(ArcPointTest, StraightSectionIsTheZAxis) {
  EXPECT_TRUE(ArcPoint(0.0, 0.3).isApprox(Eigen::Vector3d(0, 0, 0.3)));
  EXPECT_TRUE(ArcTangent(0.0, 0.3).isApprox(Eigen::Vector3d(0, 0, 1)));
}

TEST(ArcPointTest, QuarterAndHalfCircles) {
  const double R = 0.25;
  const Eigen::Vector3d quarter = ArcPoint(1.0 / R, M_PI * R / 2.0);
  EXPECT_NEAR(quarter.x(), R, kTol);
  EXPECT_NEAR(quarter.y(), 0.0, kTol);
  EXPECT_NEAR(quarter.z(), R, kTol);
  EXPECT_TRUE(ArcTangent(1.0 / R, M_PI * R / 2.0)
                  .isApprox(Eigen::Vector3d::UnitX(), kTol));
  const Eigen::Vector3d half = ArcPoint(1.0 / R, M_PI * R);
  EXPECT_NEAR(half.x(), 2.0 * R, kTol);
  EXPECT_NEAR(half.z(), 0.0, kTol);
  EXPECT_TRUE(
      ArcTangent(1.0 / R, M_PI * R).isApprox(-Eigen::Vector3d::UnitZ(), kTol));
}

TEST(ArcPointTest, TinyCurvatureApproachesTheStraightLine) {
  // The chord deviates by κt²/2 from the axis: exact to rounding.
  const double kappa = 1e-9, t = 0.3;
  const Eigen::Vector3d p = ArcPoint(kappa, t);
  EXPECT_NEAR(p.x(), kappa * t * t / 2.0, 1e-24);
  EXPECT_NEAR(p.z(), t, 1e-15);
}

TEST(ComputeFramesTest, TwoQuarterCirclesKnownPose) {
  ArmModel arm = MakeArm(2, Eigen::Isometry3d::Identity());
  const double R1 = 0.1, R2 = 0.05;
  Configuration C = {{M_PI * R1 / 2, 1 / R1, 0.0},
                     {M_PI * R2 / 2, 1 / R2, 0.0}};
  ArmFrames f = ComputeFrames(arm, C);
  EXPECT_TRUE(f.tip(0).isApprox(Eigen::Vector3d(R1, 0, R1), kTol));
  EXPECT_TRUE(f.tip(1).isApprox(Eigen::Vector3d(R1 + R2, 0, R1 - R2), kTol));
  EXPECT_TRUE(
      f.X_WF[2].linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), kTol));
  // φ2 = π turns section 2's plane over: it now bends toward +z.
  C[1].phi = M_PI;
  f = ComputeFrames(arm, C);
  EXPECT_TRUE(f.tip(1).isApprox(Eigen::Vector3d(R1 + R2, 0, R1 + R2), kTol));
  // φ1 = π/2 bends section 1 toward the base's +y axis.
  C = {{M_PI * R1 / 2, 1 / R1, M_PI / 2}};
  arm = MakeArm(1, Eigen::Isometry3d::Identity());
  f = ComputeFrames(arm, C);
  EXPECT_NEAR((f.tip(0) - Eigen::Vector3d(0, R1, R1)).norm(), 0.0, kTol);
}

TEST(ComputeFramesTest, BaseAndSectionPlaneAndCircle) {
  std::mt19937_64 rng(7);
  const Eigen::Isometry3d X_WBase = RandomPose(rng);
  ArmModel arm = MakeArm(1, X_WBase);
  const double R = 0.2;
  Configuration C = {{0.3, 1.0 / R, 0.4}};
  const ArmFrames f = ComputeFrames(arm, C);
  EXPECT_TRUE(f.base(0).isApprox(X_WBase.translation(), kTol));
  const SectionPlane plane = ComputeSectionPlane(f, 0);
  const auto circle = ComputeSectionCircle(f, C, 0);
  ASSERT_TRUE(circle.has_value());
  EXPECT_NEAR(circle->radius, R, kTol);
  for (double t = 0.0; t <= 0.3; t += 0.01) {
    const Eigen::Vector3d p = BackbonePoint(f, C, 0, t);
    EXPECT_NEAR((p - plane.origin_W).dot(plane.normal_W), 0.0, kTol);
    EXPECT_NEAR((p - circle->center_W).norm(), R, kTol);
  }
  EXPECT_FALSE(ComputeSectionCircle(f, {{0.3, 0.0, 0.0}}, 0).has_value());
  EXPECT_THROW(ComputeFrames(arm, {}), std::invalid_argument);
}

TEST(ComputeFramesTest, RandomFramesOrthonormalAndTangentsContinuous) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 2000; ++trial) {
    const ArmModel arm = MakeArm(4, RandomPose(rng));
    const Configuration C = RandomConfiguration(arm, rng);
    const ArmFrames f = ComputeFrames(arm, C);
    for (const Eigen::Isometry3d& X : f.X_WF) {
      const Eigen::Matrix3d R = X.linear();
      ASSERT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(),
                1e-12);
      ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
    }
    double arc = 0.0;
    for (int k = 0; k + 1 < 4; ++k) {
      arc += C[k].length;
      // Finite differences from both sides of the joint agree with the
      // shared tangent z of F_{k+1}.
      const double h = 1e-6;
      const Eigen::Vector3d before = (BackbonePointAlongArm(f, C, arc) -
                                      BackbonePointAlongArm(f, C, arc - h)) /
                                     h;
      const Eigen::Vector3d after = (BackbonePointAlongArm(f, C, arc + h) -
                                     BackbonePointAlongArm(f, C, arc)) /
                                    h;
      const Eigen::Vector3d z = f.X_WF[k + 1].linear().col(2);
      ASSERT_LT((before - z).norm(), 1e-4);
      ASSERT_LT((after - z).norm(), 1e-4);
      // The next section's frame is F_{k+1} turned about that tangent.
      ASSERT_LT((f.X_WS[k + 1].linear().col(2) - z).norm(), 1e-12);
    }
  }
}

TEST(ComputeFramesTest, TipPointsMatchFrames) {
  std::mt19937_64 rng(3);
  const ArmModel arm = MakeArm(3, RandomPose(rng));
  const Configuration C = RandomConfiguration(arm, rng);
  const ArmFrames f = ComputeFrames(arm, C);
  const auto tips = TipPoints(arm, C);
  ASSERT_EQ(tips.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(tips[k].isApprox(f.tip(k), kTol));
    EXPECT_TRUE(BackbonePoint(f, C, k, C[k].length).isApprox(f.tip(k), 1e-12));
  }
}

}  // namespace
}  // namespace tendril::planner
