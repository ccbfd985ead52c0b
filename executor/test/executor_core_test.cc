#include "tendril/executor/executor_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace tendril::executor {
namespace {

planner::ArmModel Arm() {
  planner::ArmModel arm;
  arm.sections = {{0.02, 0.1, 0.25, 17.5, -M_PI, M_PI},
                  {0.015, 0.08, 0.2, 25.0, -1.0, 1.0}};
  return arm;
}

ExecutorCoreOptions Options() {
  ExecutorCoreOptions o;
  o.rate_hz = 500.0;
  o.stale_after_s = 0.05;
  o.rate_limit = {0.05, 5.0, 1.0};
  return o;
}

const planner::Configuration kStart = {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}};
// 0.01 m of length at 0.05 m/s: 0.2 s, 100 periods at 500 Hz.
const planner::Configuration kNext = {{0.11, 0.0, 0.0}, {0.08, 0.0, 0.0}};

bool LogHas(const std::vector<std::string>& log, const std::string& text) {
  for (const std::string& line : log) {
    if (line.find(text) != std::string::npos) return true;
  }
  return false;
}

TEST(ExecutorCoreTest, IdleAndSilentUntilTheFirstArmState) {
  ExecutorCore core(Arm(), Options());
  core.OnKnot({7, 1, kNext});
  const ExecutorTick tick = core.Tick(0.0);
  EXPECT_FALSE(tick.send_command);
  EXPECT_TRUE(tick.send_report);  // The first report goes out at once.
  EXPECT_EQ(core.report().state, ExecutorState::kIdle);
  EXPECT_EQ(core.report().rejected_knots, 0u);
}

TEST(ExecutorCoreTest, StreamsAQueuedKnotAtTheRateLimitAndReportsIt) {
  ExecutorCore core(Arm(), Options());
  core.OnKnot({7, 1, kNext});  // Before any state: kept, not dropped.
  core.OnArmState(kStart, 0.0, 0.0);
  EXPECT_TRUE(LogHas(core.TakeLog(), "streaming can start"));
  double t = 0.0;
  int periods = 0;
  ExecutorTick tick = core.Tick(t);
  ASSERT_TRUE(tick.send_command);
  EXPECT_EQ(core.report().state, ExecutorState::kMoving);
  EXPECT_EQ(core.report().plan_id, 7u);
  double last_length = kStart[0].length;
  while (core.report().state == ExecutorState::kMoving && periods < 1000) {
    EXPECT_LE(tick.setpoint[0].length - last_length, 0.05 * 0.002 + 1e-12);
    last_length = tick.setpoint[0].length;
    t += core.period_s();
    core.OnArmState(tick.setpoint, 0.0, t);  // The arm follows.
    tick = core.Tick(t);
    ++periods;
  }
  // 0.01 m at 0.05 m/s is 0.2 s: 100 periods of 2 ms, the first in the
  // Tick before the loop.
  EXPECT_EQ(periods, 99);
  EXPECT_EQ(core.report().state, ExecutorState::kHolding);
  EXPECT_EQ(core.report().knot_index, 1u);
  EXPECT_NEAR(tick.setpoint[0].length, kNext[0].length, 1e-12);
}

TEST(ExecutorCoreTest, WaitsWhileTheArmSlidesIn) {
  ExecutorCore core(Arm(), Options());
  core.OnKnot({1, 1, kNext});
  core.OnArmState(kStart, 0.1, 0.0);
  EXPECT_TRUE(LogHas(core.TakeLog(), "slide in"));
  EXPECT_FALSE(core.Tick(0.0).send_command);
  core.OnArmState(kStart, 0.0, 0.002);
  EXPECT_TRUE(core.Tick(0.002).send_command);
}

TEST(ExecutorCoreTest, StaleStateStopsStreamingUntilStateReturns) {
  ExecutorCore core(Arm(), Options());
  core.OnArmState(kStart, 0.0, 0.0);
  EXPECT_TRUE(core.Tick(0.01).send_command);
  const ExecutorTick stale = core.Tick(0.06);  // 60 ms > 50 ms.
  EXPECT_FALSE(stale.send_command);
  EXPECT_TRUE(stale.send_report);  // A change is reported at once.
  EXPECT_EQ(core.report().state, ExecutorState::kStaleState);
  EXPECT_TRUE(LogHas(core.TakeLog(), "stale"));
  core.OnArmState(kStart, 0.0, 0.07);
  EXPECT_TRUE(core.Tick(0.07).send_command);
  EXPECT_TRUE(LogHas(core.TakeLog(), "streaming again"));
}

TEST(ExecutorCoreTest, HoldKeepsTheSetpointResumeMovesAbortStops) {
  ExecutorCore core(Arm(), Options());
  core.OnArmState(kStart, 0.0, 0.0);
  core.OnKnot({1, 1, kNext});
  core.OnControl(ControlCommand::kHold);
  ExecutorTick tick = core.Tick(0.0);
  ASSERT_TRUE(tick.send_command);
  EXPECT_EQ(core.report().state, ExecutorState::kHolding);
  EXPECT_EQ(tick.setpoint[0].length, kStart[0].length);
  core.OnControl(ControlCommand::kResume);
  tick = core.Tick(0.002);
  EXPECT_GT(tick.setpoint[0].length, kStart[0].length);
  EXPECT_EQ(core.report().state, ExecutorState::kMoving);
  core.OnControl(ControlCommand::kAbort);
  EXPECT_FALSE(core.Tick(0.004).send_command);
  EXPECT_EQ(core.report().state, ExecutorState::kAborted);
}

TEST(ExecutorCoreTest, RejectsKnotsOutOfLimitsOrDiscontinuousAndSaysWhich) {
  ExecutorCore core(Arm(), Options());
  core.OnArmState(kStart, 0.0, 0.0);
  planner::Configuration too_long = kStart;
  too_long[0].length = 0.3;  // s_max is 0.25.
  core.OnKnot({1, 4, too_long});
  planner::Configuration jump = kStart;
  jump[1].curvature = 20.0;  // Within limits, a jump of 20 1/m.
  core.OnKnot({1, 5, jump});
  core.OnMalformedKnot("cut short");
  core.Tick(0.0);
  EXPECT_EQ(core.report().rejected_knots, 3u);
  const std::vector<std::string> log = core.TakeLog();
  EXPECT_TRUE(LogHas(log, "rejected knot 4"));
  EXPECT_TRUE(LogHas(log, "rejected knot 5"));
  EXPECT_TRUE(LogHas(log, "malformed knot: cut short"));
  // Nothing was queued: the setpoint holds at the start.
  EXPECT_EQ(core.report().state, ExecutorState::kHolding);
}

TEST(ExecutorCoreTest, BadArmStatesThrowAndChangeNothing) {
  ExecutorCore core(Arm(), Options());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  planner::Configuration bad = kStart;
  bad[1].phi = nan;
  EXPECT_THROW(core.OnArmState(bad, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(core.OnArmState(kStart, -0.1, 0.0), std::invalid_argument);
  EXPECT_THROW(core.OnArmState(kStart, nan, 0.0), std::invalid_argument);
  EXPECT_THROW(core.OnArmState({kStart[0]}, 0.0, 0.0), std::invalid_argument);
  EXPECT_FALSE(core.Tick(0.0).send_command);  // Still not started.
  EXPECT_EQ(core.report().state, ExecutorState::kIdle);
}

TEST(ExecutorCoreTest, ReportsAtEveryChangeAndEveryStatusPeriod) {
  ExecutorCore core(Arm(), Options());
  core.OnArmState(kStart, 0.0, 0.0);
  int reports = 0;
  for (int k = 0; k <= 10; ++k) {  // 0 … 20 ms, holding throughout.
    core.OnArmState(kStart, 0.0, k * 0.002);
    reports += core.Tick(k * 0.002).send_report;
  }
  EXPECT_EQ(reports, 1);  // The first; 20 ms < the 50 ms period.
  core.OnArmState(kStart, 0.0, 0.05);
  EXPECT_TRUE(core.Tick(0.05).send_report);
}

TEST(ExecutorCoreTest, RefusesNonPositiveRates) {
  ExecutorCoreOptions o = Options();
  o.rate_hz = 0.0;
  EXPECT_THROW(ExecutorCore(Arm(), o), std::invalid_argument);
  o = Options();
  o.stale_after_s = -1.0;
  EXPECT_THROW(ExecutorCore(Arm(), o), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::executor
