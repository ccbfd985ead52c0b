#include "tendril/perception/frame_assembler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tendril/model/kinematics.h"

namespace tendril::perception {
namespace {

planner::ArmModel Arm() {
  planner::ArmModel arm;
  arm.sections = {{0.02, 0.1, 0.25, 17.5, -M_PI, M_PI},
                  {0.015, 0.08, 0.2, 25.0, -1.0, 1.0}};
  return arm;
}

CameraModel Camera() { return {4, 3, 2.0, 2.0, 2.0, 1.5}; }

TEST(FrameAssemblerTest, TakesTheArmStateNearestTheStampAndItsTipPose) {
  FrameAssembler a(Arm());
  const planner::Configuration C1 = {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}};
  const planner::Configuration C2 = {{0.12, 5.0, 0.3}, {0.09, 2.0, 0.1}};
  a.OnArmState(1'000'000'000, C1, 0.0);
  a.OnArmState(1'010'000'000, C2, 0.02);
  a.OnCameraModel(Camera());
  ASSERT_TRUE(a.ready());
  const SensorFrame f =
      a.Assemble(1'008'000'000, 4, 3, std::vector<float>(12, 0.5f));
  EXPECT_EQ(f.arm[0].length, C2[0].length);
  // The camera sits at the tip of the arm slid back by the insertion left.
  const Eigen::Isometry3d X_WTip =
      planner::ComputeFrames(planner::InsertedArm(Arm(), 0.02), C2).X_WF.back();
  EXPECT_TRUE(f.X_WC.isApprox(X_WTip, 1e-12));
  EXPECT_EQ(f.fx, 2.0);
  EXPECT_EQ(f.stamp_ns, 1'008'000'000);
}

TEST(FrameAssemblerTest, RefusesFramesWithoutAPoseOrCameraOrOfTheWrongSize) {
  FrameAssembler a(Arm());
  const planner::Configuration C = {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}};
  const std::vector<float> good(12, 0.5f);
  EXPECT_THROW(a.Assemble(0, 4, 3, good), std::invalid_argument);  // No state.
  a.OnArmState(0, C, 0.0);
  EXPECT_THROW(a.Assemble(0, 4, 3, good), std::invalid_argument);  // No info.
  a.OnCameraModel(Camera());
  EXPECT_NO_THROW(a.Assemble(0, 4, 3, good));
  EXPECT_THROW(a.Assemble(0, 0, 0, {}), std::invalid_argument);
  EXPECT_THROW(a.Assemble(0, 8, 6, std::vector<float>(48, 0.5f)),
               std::invalid_argument);  // Unlike the camera info.
  EXPECT_THROW(a.Assemble(0, 4, 3, std::vector<float>(11, 0.5f)),
               std::invalid_argument);
  // 0.2 s from the only state: beyond the 0.1 s gap.
  EXPECT_THROW(a.Assemble(200'000'000, 4, 3, good), std::invalid_argument);
}

TEST(FrameAssemblerTest, KeepsNaNAsNoReturnButRefusesInfAndNonPositive) {
  FrameAssembler a(Arm());
  a.OnArmState(0, {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}}, 0.0);
  a.OnCameraModel(Camera());
  std::vector<float> d(12, 0.5f);
  d[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NO_THROW(a.Assemble(0, 4, 3, d));
  d[3] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(a.Assemble(0, 4, 3, d), std::invalid_argument);
  d[3] = -0.1f;
  EXPECT_THROW(a.Assemble(0, 4, 3, d), std::invalid_argument);
  d[3] = 0.0f;
  EXPECT_THROW(a.Assemble(0, 4, 3, d), std::invalid_argument);
}

TEST(FrameAssemblerTest, RefusesBadStatesAndCameraInfoKeepingWhatItHad) {
  FrameAssembler a(Arm());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(a.OnArmState(0, {{0.1, 0.0, 0.0}}, 0.0), std::invalid_argument);
  EXPECT_THROW(a.OnArmState(0, {{0.1, nan, 0.0}, {0.08, 0.0, 0.0}}, 0.0),
               std::invalid_argument);
  EXPECT_THROW(a.OnArmState(0, {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}}, -1.0),
               std::invalid_argument);
  a.OnCameraModel(Camera());
  EXPECT_FALSE(a.ready());  // No state was kept.
  CameraModel bad = Camera();
  bad.fx = 0.0;
  EXPECT_THROW(a.OnCameraModel(bad), std::invalid_argument);
  bad = Camera();
  bad.width = 0;
  EXPECT_THROW(a.OnCameraModel(bad), std::invalid_argument);
  bad = Camera();
  bad.cx = 40.0;
  EXPECT_THROW(a.OnCameraModel(bad), std::invalid_argument);
  a.OnArmState(0, {{0.1, 0.0, 0.0}, {0.08, 0.0, 0.0}}, 0.0);
  EXPECT_NO_THROW(a.Assemble(0, 4, 3, std::vector<float>(12, 0.5f)));
}

TEST(FrameAssemblerTest, KeepsABoundedHistory) {
  FrameAssemblerOptions o;
  o.history = 3;
  FrameAssembler a(Arm(), o);
  a.OnCameraModel(Camera());
  for (int k = 0; k < 10; ++k) {
    a.OnArmState(k * 10'000'000LL,
                 {{0.1 + 0.001 * k, 0.0, 0.0}, {0.08, 0.0, 0.0}}, 0.0);
  }
  // The oldest states are gone: t = 0 is now 70 ms from the nearest kept.
  const SensorFrame f = a.Assemble(0, 4, 3, std::vector<float>(12, 0.5f));
  EXPECT_NEAR(f.arm[0].length, 0.107, 1e-12);
}

}  // namespace
}  // namespace tendril::perception
