#include "tendril/model/section_ik.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

SectionLimits Limits() { return {0.02, 0.05, 0.5, 25.0, -M_PI, M_PI}; }

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return X;
}

TEST(SectionIkTest, StraightTarget) {
  const auto r =
      SolveSectionIk(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0, 0, 0.3),
                     Limits(), {.current_phi = 0.7});
  ASSERT_TRUE(r.reachable) << r.reason;
  EXPECT_DOUBLE_EQ(r.config.length, 0.3);
  EXPECT_EQ(r.config.curvature, 0.0);
  EXPECT_DOUBLE_EQ(r.config.phi, 0.7);  // Kept: the axis is in every plane.
}

TEST(SectionIkTest, QuarterAndHalfCircle) {
  const double R = 0.1;
  auto r = SolveSectionIk(Eigen::Isometry3d::Identity(),
                          Eigen::Vector3d(R, 0, R), Limits());
  ASSERT_TRUE(r.reachable) << r.reason;
  EXPECT_NEAR(r.config.curvature, 1 / R, 1e-12);
  EXPECT_NEAR(r.config.length, M_PI * R / 2, 1e-12);
  EXPECT_NEAR(r.config.phi, 0.0, 1e-15);
  r = SolveSectionIk(Eigen::Isometry3d::Identity(),
                     Eigen::Vector3d(0, 2 * R, 0), Limits());
  ASSERT_TRUE(r.reachable) << r.reason;
  EXPECT_NEAR(r.config.curvature, 1 / R, 1e-12);
  EXPECT_NEAR(r.config.length, M_PI * R, 1e-12);
  EXPECT_NEAR(r.config.phi, M_PI / 2, 1e-15);
}

TEST(SectionIkTest, TargetOnTheOtherSideTurnsPhiByPi) {
  const auto r = SolveSectionIk(Eigen::Isometry3d::Identity(),
                                Eigen::Vector3d(-0.1, 0, 0.1), Limits(),
                                {.current_phi = 0.0});
  ASSERT_TRUE(r.reachable) << r.reason;
  EXPECT_NEAR(r.config.phi, M_PI, 1e-15);  // (−π, π]: −π is reported as π.
}

TEST(SectionIkTest, NearlyStraightTargetIsNumericallySound) {
  for (double offset : {1e-15, 1e-12, 1e-9, 1e-6}) {
    const Eigen::Vector3d p(offset, 0, 0.25);
    const auto r = SolveSectionIk(Eigen::Isometry3d::Identity(), p, Limits());
    ASSERT_TRUE(r.reachable) << r.reason;
    EXPECT_NEAR(r.config.curvature, 2 * offset / (offset * offset + 0.0625),
                1e-12);
    EXPECT_LT((ArcPoint(r.config.curvature, r.config.length) - p).norm(),
              1e-15);
  }
}

TEST(SectionIkTest, UnreachableTargetsSayWhy) {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto r = SolveSectionIk(I, Eigen::Vector3d(0, 0, -0.1), Limits());
  EXPECT_FALSE(r.reachable);
  EXPECT_NE(r.reason.find("behind"), std::string::npos);
  r = SolveSectionIk(I, Eigen::Vector3d(0.01, 0, 0.0), Limits());  // κ = 200.
  EXPECT_FALSE(r.reachable);
  EXPECT_NE(r.reason.find("curvature"), std::string::npos);
  EXPECT_NEAR(r.unconstrained.curvature, 200.0, 1e-9);
  r = SolveSectionIk(I, Eigen::Vector3d(0, 0, 0.9), Limits());
  EXPECT_FALSE(r.reachable);
  EXPECT_NE(r.reason.find("length"), std::string::npos);
  SectionLimits narrow = Limits();
  narrow.phi_min = -0.5;
  narrow.phi_max = 0.5;
  r = SolveSectionIk(I, Eigen::Vector3d(0, 0.1, 0.1), narrow);
  EXPECT_FALSE(r.reachable);
  EXPECT_NE(r.reason.find("phi"), std::string::npos);
  r = SolveSectionIk(I, Eigen::Vector3d(NAN, 0, 0.1), Limits());
  EXPECT_FALSE(r.reachable);
}

TEST(SectionIkTest, RoundTripOfRandomForwardKinematics) {
  std::mt19937_64 rng(2024);
  const SectionLimits lim = Limits();
  int compared_phi = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Eigen::Isometry3d X_WBase = RandomPose(rng);
    SectionConfig q;
    q.length = std::uniform_real_distribution<double>(lim.length_min,
                                                      lim.length_max)(rng);
    const double kmax = std::min(lim.curvature_max, 6.2 / q.length);
    // A quarter of the samples are nearly straight.
    q.curvature = (trial % 4 == 0)
                      ? std::pow(10.0, std::uniform_real_distribution<double>(
                                           -12, -3)(rng))
                      : std::uniform_real_distribution<double>(0, kmax)(rng);
    q.phi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
    const Eigen::Vector3d p_W =
        X_WBase * SectionRotation(q.phi) * ArcPoint(q.curvature, q.length);
    const auto r = SolveSectionIk(X_WBase, p_W, lim, {.current_phi = 0.3});
    ASSERT_TRUE(r.reachable) << r.reason << " trial " << trial;
    const Eigen::Vector3d p_again =
        X_WBase * SectionRotation(r.config.phi) *
        ArcPoint(r.config.curvature, r.config.length);
    ASSERT_LT((p_again - p_W).norm(), 1e-9) << "trial " << trial;
    ASSERT_NEAR(r.config.length, q.length, 1e-9) << "trial " << trial;
    ASSERT_NEAR(r.config.curvature, q.curvature, 1e-9) << "trial " << trial;
    if (q.curvature * q.length > 1e-4) {
      ASSERT_NEAR(std::remainder(r.config.phi - q.phi, 2 * M_PI), 0.0, 1e-9)
          << "trial " << trial;
      ++compared_phi;
    }
  }
  EXPECT_GT(compared_phi, 10000);
}

}  // namespace
}  // namespace tendril::planner
