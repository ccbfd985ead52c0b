#include "tendril/executor/setpoint_streamer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/executor/knot_validator.h"
#include "tendril/model/configuration.h"

namespace tendril::executor {
namespace {

planner::ArmModel Arm() {
  planner::ArmModel arm;
  arm.sections = {{0.02, 0.1, 0.25, 17.5, -M_PI, M_PI},
                  {0.015, 0.08, 0.2, 25.0, -1.0, 1.0}};
  return arm;
}

std::vector<SectionRateLimit> Limits() {
  return {{0.05, 5.0, 1.0}, {0.04, 8.0, 0.5}};
}

TEST(SetpointStreamerTest, MovesAlongTheLineAtTheRateLimits) {
  SetpointStreamer s(Arm(), Limits());
  const planner::Configuration A = {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}};
  const planner::Configuration B = {{0.12, 2.0, 0.0}, {0.1, 4.0, 0.2}};
  // Slowest variables: section 2's length, 0.02 / 0.04 = 0.5 s, and
  // curvature, 4 / 8 = 0.5 s (its φ: 0.2 / 0.5 = 0.4 s; section 1: length
  // 0.02 / 0.05 = 0.4 s, curvature 2 / 5 = 0.4 s).
  EXPECT_NEAR(s.MoveDuration(A, B), 0.5, 1e-12);
  s.Reset(A);
  s.Push(B);
  const double dt = 0.002;  // 500 Hz.
  planner::Configuration last = A;
  int steps = 0;
  while (!s.holding() && steps < 10000) {
    const planner::Configuration& q = s.Step(dt);
    ++steps;
    for (size_t k = 0; k < q.size(); ++k) {
      EXPECT_LE(std::abs(q[k].length - last[k].length),
                Limits()[k].length * dt + 1e-12);
      EXPECT_LE(std::abs(q[k].curvature - last[k].curvature),
                Limits()[k].curvature * dt + 1e-12);
      EXPECT_LE(std::abs(q[k].phi - last[k].phi), Limits()[k].phi * dt + 1e-12);
    }
    // On the straight line: the fraction is the same in every variable.
    const double u = (q[1].curvature - A[1].curvature) / 4.0;
    EXPECT_NEAR(q[0].curvature, 2.0 * u, 1e-9);
    EXPECT_NEAR(q[1].length, 0.08 + 0.02 * u, 1e-12);
    last = q;
  }
  EXPECT_EQ(steps, 250);  // 0.5 s at 500 Hz.
  EXPECT_EQ(s.setpoint(), B);
  EXPECT_EQ(s.reached(), 1);
  // Holding: more steps keep the last knot.
  EXPECT_EQ(s.Step(dt), B);
  EXPECT_EQ(s.Step(1.0), B);
}

TEST(SetpointStreamerTest, CarriesTimeOverKnotsAndReachesEachExactly) {
  SetpointStreamer s(Arm(), Limits());
  const planner::Configuration A = {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}};
  planner::Configuration B = A, C = A;
  B[0].length = 0.101;  // 0.02 s.
  C[0].length = 0.103;  // 0.04 s more.
  s.Reset(A);
  s.Push(B);
  s.Push(C);
  s.Step(0.03);  // Past B, a quarter of the way to C.
  EXPECT_EQ(s.reached(), 1);
  EXPECT_NEAR(s.setpoint()[0].length, 0.1015, 1e-12);
  s.Step(0.03);
  EXPECT_EQ(s.reached(), 2);
  EXPECT_EQ(s.setpoint(), C);
  EXPECT_TRUE(s.holding());
}

TEST(SetpointStreamerTest, BadLimitsAreRejected) {
  EXPECT_THROW(SetpointStreamer(Arm(), {{0.05, 5.0, 1.0}}),
               std::invalid_argument);
  EXPECT_THROW(SetpointStreamer(Arm(), {{0.05, 5.0, 1.0}, {0.0, 1.0, 1.0}}),
               std::invalid_argument);
}

TEST(KnotValidatorTest, RejectsBadKnotsWithAReason) {
  const KnotValidator v(Arm());
  const planner::Configuration good = {{0.12, 2.0, 0.1}, {0.1, 4.0, 0.2}};
  EXPECT_TRUE(v.Check(good, nullptr).ok);
  planner::Configuration bad = good;
  bad[1].curvature = NAN;
  KnotVerdict r = v.Check(bad, nullptr);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("section 2"), std::string::npos) << r.reason;
  bad = good;
  bad[1].phi = 1.5;  // Outside [−1, 1].
  EXPECT_FALSE(v.Check(bad, nullptr).ok);
  EXPECT_FALSE(v.Check({good[0]}, nullptr).ok);
  // Continuity with the previous knot.
  planner::Configuration far = good;
  far[0].length = 0.2;
  r = v.Check(far, &good);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("length jumps"), std::string::npos) << r.reason;
  planner::Configuration near = good;
  near[0].length = 0.125;
  near[1].phi = 0.25;
  EXPECT_TRUE(v.Check(near, &good).ok);
}

TEST(StateWatchdogTest, StaleAfterTheTimeout) {
  StateWatchdog w(0.05);
  EXPECT_TRUE(w.Stale(0.0));  // Nothing yet.
  w.Feed(1.0);
  EXPECT_FALSE(w.Stale(1.04));
  EXPECT_TRUE(w.Stale(1.051));
  w.Feed(1.06);
  EXPECT_FALSE(w.Stale(1.07));
}

}  // namespace
}  // namespace tendril::executor
