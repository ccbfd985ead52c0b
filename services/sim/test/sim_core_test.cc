#include "tendril/sim/sim_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tendril/model/io/scene_loader.h"

namespace tendril::sim {
namespace {

planner::Scene TeapotU() {
  return planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                            "/deploy/scenes/teapot_u.yaml");
}

TEST(SimCoreTest, SlidesInAtItsSpeedIgnoringCommandsUntilIn) {
  const planner::Scene scene = TeapotU();
  SimCoreOptions o;  // 0.3 m at 0.2 m/s, 200 Hz: 1.5 s, 300 steps.
  SimCore sim(scene, o);
  EXPECT_FALSE(sim.in());
  planner::Configuration target = scene.initial;
  target[0].length += 0.01;
  int steps = 0;
  while (!sim.in() && steps < 1000) {
    EXPECT_FALSE(sim.OnCommand(target, steps + 1));
    sim.Step();
    ++steps;
  }
  EXPECT_NEAR(steps, 300, 1);
  for (size_t k = 0; k < scene.initial.size(); ++k) {
    EXPECT_EQ(sim.measured()[k].length, scene.initial[k].length);
  }
  bool said_in = false;
  for (const std::string& line : sim.TakeLog()) {
    said_in = said_in || line.find("at C0") != std::string::npos;
  }
  EXPECT_TRUE(said_in);
}

TEST(SimCoreTest, FollowsTheNewestCommandAtTheScaledRateLimit) {
  const planner::Scene scene = TeapotU();
  SimCoreOptions o;
  o.insertion_m = 0.0;
  SimCore sim(scene, o);
  ASSERT_TRUE(sim.in());
  planner::Configuration target = scene.initial;
  target[0].length += 0.015;  // At 0.05 × 1.5 m/s: 0.2 s, 40 steps.
  EXPECT_TRUE(sim.OnCommand(target, 5));
  EXPECT_FALSE(sim.OnCommand(scene.initial, 5));  // Not newer: ignored.
  EXPECT_FALSE(sim.OnCommand(scene.initial, 4));
  int steps = 0;
  double last = sim.measured()[0].length;
  while (std::abs(sim.measured()[0].length - target[0].length) > 1e-12 &&
         steps < 1000) {
    sim.Step();
    ++steps;
    EXPECT_LE(sim.measured()[0].length - last, 0.075 / 200.0 + 1e-12);
    last = sim.measured()[0].length;
  }
  EXPECT_NEAR(steps, 40, 1);
}

TEST(SimCoreTest, ObservesTheClearC0AsFeasibleWithoutContacts) {
  const planner::Scene scene = TeapotU();
  SimCoreOptions o;
  o.insertion_m = 0.0;
  SimCore sim(scene, o);
  // teapot_u's C0 clears the teapot by 11.3 mm and the wall by 6.5 mm
  // (docs/scenes.md), more than d_contact.
  const planner::FeasibilityResult seen = sim.Observe();
  EXPECT_TRUE(seen.feasible);
  EXPECT_TRUE(seen.contacts.empty());
}

TEST(SimCoreTest, RefusesBadOptions) {
  const planner::Scene scene = TeapotU();
  SimCoreOptions o;
  o.rate_hz = 0.0;
  EXPECT_THROW(SimCore(scene, o), std::invalid_argument);
  o = SimCoreOptions();
  o.insertion_m = -1.0;
  EXPECT_THROW(SimCore(scene, o), std::invalid_argument);
  o = SimCoreOptions();
  o.insertion_speed_mps = std::nan("");
  EXPECT_THROW(SimCore(scene, o), std::invalid_argument);
}

TEST(ArmStateNoiseTest, NoSigmasReportTheArmAsItIs) {
  const planner::Scene scene = TeapotU();
  ArmStateNoise noise(scene.arm, {});
  const planner::Configuration C = noise.Apply(scene.initial);
  for (size_t k = 0; k < C.size(); ++k) EXPECT_EQ(C[k], scene.initial[k]);
}

TEST(ArmStateNoiseTest, NoisyLengthsAndBendsStayInLimitsWithTheirSigma) {
  const planner::Scene scene = TeapotU();
  // A configuration away from the limits, so clamping is rare.
  planner::Configuration C0 = scene.initial;
  for (size_t k = 0; k < C0.size(); ++k) {
    const planner::SectionLimits& lim = scene.arm.sections[k];
    C0[k].length = 0.5 * (lim.length_min + lim.length_max);
    C0[k].curvature = 0.5 * lim.curvature_max;
  }
  ArmStateNoiseOptions o;
  o.length_sigma = 0.001;
  o.bend_sigma = 0.01;
  ArmStateNoise noise(scene.arm, o), same(scene.arm, o);
  const int n = 4000;
  double sum_dl2 = 0.0, sum_db2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const planner::Configuration C = noise.Apply(C0);
    const planner::Configuration D = same.Apply(C0);
    const planner::SectionLimits& lim = scene.arm.sections[0];
    ASSERT_GE(C[0].length, lim.length_min);
    ASSERT_LE(C[0].length, lim.length_max);
    ASSERT_GE(C[0].curvature, 0.0);
    ASSERT_LE(C[0].curvature, lim.curvature_max);
    ASSERT_EQ(C[0].phi, C0[0].phi);
    ASSERT_EQ(C[0], D[0]);  // Seeded: the same draws.
    sum_dl2 += std::pow(C[0].length - C0[0].length, 2);
    sum_db2 += std::pow(
        C[0].curvature * C[0].length - C0[0].curvature * C0[0].length, 2);
  }
  // Sample standard deviations within 5 % of the sigmas (n = 4000: the
  // standard error of a sample sigma is about 1.1 %).
  EXPECT_NEAR(std::sqrt(sum_dl2 / n), o.length_sigma, 0.05 * o.length_sigma);
  EXPECT_NEAR(std::sqrt(sum_db2 / n), o.bend_sigma, 0.05 * o.bend_sigma);
}

TEST(ArmStateNoiseTest, RefusesNegativeSigmas) {
  ArmStateNoiseOptions o;
  o.length_sigma = -1e-3;
  EXPECT_THROW(ArmStateNoise(TeapotU().arm, o), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::sim
