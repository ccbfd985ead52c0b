#include "tendril/model/configuration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

ArmModel TwoSectionArm() {
  ArmModel arm;
  arm.sections = {{0.02, 0.1, 0.3, 10.0, -M_PI, M_PI},
                  {0.015, 0.08, 0.2, 15.0, -1.0, 1.0}};
  return arm;
}

TEST(WrapAngleTest, IntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(-M_PI), M_PI);
  EXPECT_DOUBLE_EQ(WrapAngle(M_PI), M_PI);
  EXPECT_NEAR(WrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-15);
  EXPECT_NEAR(WrapAngle(-7.0), -7.0 + 2 * M_PI, 1e-15);
}

TEST(WrapAngleTest, EqualsTheRemainderEverywhere) {
  // The fast path for wrapped angles must give std::remainder's bits.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-20.0, 20.0);
  for (int k = 0; k < 100000; ++k) {
    const double a = k < 50000 ? angle(rng) / 6.0 : angle(rng);
    double expected = std::remainder(a, 2.0 * M_PI);
    if (expected <= -M_PI) expected += 2.0 * M_PI;
    ASSERT_EQ(WrapAngle(a), expected) << a;
  }
  EXPECT_TRUE(std::isnan(WrapAngle(NAN)));
  EXPECT_EQ(WrapAngle(INFINITY), INFINITY);
  EXPECT_EQ(WrapAngle(std::nextafter(-M_PI, 0.0)), std::nextafter(-M_PI, 0.0));
}

TEST(StepDistanceBelowTest, ExactBelowTheBoundAndAtLeastItAbove) {
  const ArmModel arm = TwoSectionArm();
  const StepSizes step{0.004, 0.4, 0.05};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto random_configuration = [&] {
    Configuration C(arm.sections.size());
    for (size_t i = 0; i < C.size(); ++i) {
      const SectionLimits& lim = arm.sections[i];
      C[i].length =
          lim.length_min + unit(rng) * (lim.length_max - lim.length_min);
      C[i].curvature = lim.curvature_max * unit(rng);
      C[i].phi = lim.phi_min + unit(rng) * (lim.phi_max - lim.phi_min);
    }
    return C;
  };
  int below = 0;
  for (int k = 0; k < 2000; ++k) {
    const Configuration A = random_configuration();
    const Configuration B = random_configuration();
    const double d = StepDistance(A, B, step);
    const double bound = d * (0.5 + unit(rng));
    const double got = StepDistanceBelow(A, B, step, bound);
    if (d < bound) {
      ++below;
      EXPECT_EQ(got, d);
    } else {
      EXPECT_GE(got, bound);
      EXPECT_LE(got, d);
    }
  }
  EXPECT_GT(below, 500);
  EXPECT_LT(below, 1500);
}

TEST(WithinLimitsTest, NamesTheOffendingSection) {
  const ArmModel arm = TwoSectionArm();
  std::string why;
  EXPECT_TRUE(WithinLimits(arm, {{0.1, 0, 0}, {0.08, 0, 0}}, &why));
  EXPECT_FALSE(WithinLimits(arm, {{0.1, 0, 0}, {0.08, 0, 1.5}}, &why));
  EXPECT_NE(why.find("section 2"), std::string::npos);
  EXPECT_NE(why.find("phi"), std::string::npos);
  EXPECT_FALSE(WithinLimits(arm, {{0.35, 0, 0}, {0.08, 0, 0}}, &why));
  EXPECT_NE(why.find("section 1: length"), std::string::npos);
  EXPECT_FALSE(WithinLimits(arm, {{0.1, -0.1, 0}, {0.08, 0, 0}}, &why));
  EXPECT_FALSE(WithinLimits(arm, {{0.1, NAN, 0}, {0.08, 0, 0}}, &why));
  EXPECT_NE(why.find("finite"), std::string::npos);
  EXPECT_FALSE(WithinLimits(arm, {{0.1, 0, 0}}, &why));
  EXPECT_NE(why.find("1 sections"), std::string::npos);
  // A full ring: κ·s = 35 · 0.2 > 2π is out even though each value is in
  // range.
  ArmModel ring = TwoSectionArm();
  ring.sections[1].curvature_max = 40.0;
  EXPECT_FALSE(WithinLimits(ring, {{0.1, 0, 0}, {0.2, 35.0, 0}}, &why));
  EXPECT_NE(why.find("2*pi"), std::string::npos);
}

TEST(ClampTest, ResultIsWithinLimitsAndIdempotent) {
  const ArmModel arm = TwoSectionArm();
  const Configuration wild = {{1.0, -3.0, 4.0}, {0.0, 99.0, -2.0}};
  const Configuration c = Clamp(arm, wild);
  EXPECT_TRUE(WithinLimits(arm, c));
  EXPECT_DOUBLE_EQ(c[0].length, 0.3);
  EXPECT_DOUBLE_EQ(c[0].curvature, 0.0);
  EXPECT_NEAR(c[0].phi, 4.0 - 2 * M_PI, 1e-15);
  EXPECT_DOUBLE_EQ(c[1].length, 0.08);
  EXPECT_DOUBLE_EQ(c[1].curvature, 15.0);
  EXPECT_DOUBLE_EQ(c[1].phi, -1.0);
  EXPECT_EQ(Clamp(arm, c), c);
}

TEST(InterpolateTest, EndpointsMidpointAndShortWayRound) {
  const Configuration A = {{0.1, 0.0, 3.0}, {0.1, 2.0, 0.0}};
  const Configuration B = {{0.2, 4.0, -3.0}, {0.1, 6.0, 0.5}};
  EXPECT_EQ(Interpolate(A, B, 0.0), A);
  EXPECT_EQ(Interpolate(A, B, 1.0), B);
  const Configuration mid = Interpolate(A, B, 0.5);
  EXPECT_DOUBLE_EQ(mid[0].length, 0.15);
  EXPECT_DOUBLE_EQ(mid[0].curvature, 2.0);
  EXPECT_NEAR(std::abs(mid[0].phi), M_PI, 1e-12);  // Through ±π, not 0.
  EXPECT_DOUBLE_EQ(mid[1].phi, 0.25);
  EXPECT_THROW(Interpolate(A, {{0.1, 0, 0}}, 0.5), std::invalid_argument);
}

TEST(PathLengthTest, SumsTipDisplacements) {
  ArmModel arm = TwoSectionArm();
  // Extending section 1 straight moves both tips by 0.1.
  const Configuration A = {{0.1, 0, 0}, {0.1, 0, 0}};
  const Configuration B = {{0.2, 0, 0}, {0.1, 0, 0}};
  EXPECT_NEAR(ConfigurationDistance(arm, A, B), 0.2, 1e-15);
  // Bending section 2 into a quarter circle of radius R moves its tip from
  // (0,0,0.1+s2) to (R,0,0.1+R) with s2 = πR/2.
  const double R = 0.1 / (M_PI / 2);
  const Configuration Cq = {{0.1, 0, 0}, {0.1, 1 / R, 0}};
  EXPECT_NEAR(ConfigurationDistance(arm, A, Cq), std::hypot(R, 0.1 - R), 1e-12);
  EXPECT_NEAR(PathLength(arm, {A, B, A}), 0.4, 1e-15);
  EXPECT_EQ(PathLength(arm, {A}), 0.0);
}

}  // namespace
}  // namespace tendril::planner
