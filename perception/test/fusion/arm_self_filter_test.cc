#include "tendril/perception/fusion/arm_self_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/planner/scene_loader.h"

namespace tendril::perception::fusion {
namespace {

planner::Scene TeapotU() {
  return planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                            "/deploy/scenes/teapot_u.yaml");
}

// The arm curled back on itself so the tip camera looks at sections 1-2.
planner::Configuration LookingBack(const planner::Scene& scene) {
  planner::Configuration C = scene.initial;
  C[1].curvature = 12.0;
  C[2].curvature = 20.0;
  C[3].curvature = 30.0;
  return C;
}

PinholeCamera CameraOf(const CameraFrame& f, const CameraIntrinsics& k) {
  PinholeCamera c;
  c.width = f.width;
  c.height = f.height;
  c.fx = k.fx;
  c.fy = k.fy;
  c.cx = k.cx;
  c.cy = k.cy;
  c.X_WC = f.X_WC;
  return c;
}

TEST(ArmSelfFilterTest, MasksWhatARenderOfTheArmAloneShows) {
  planner::Scene alone = TeapotU();
  alone.obstacles.clear();
  // Move the target far out of every view: only the arm is left to see.
  for (auto& v : alone.target.mesh_W.vertices) v.z() += 100.0;
  const planner::Configuration C = LookingBack(alone);
  const TipCameraRenderer arm_only(alone);
  const CameraFrame f = arm_only.Render(C);
  const PinholeCamera cam = CameraOf(f, arm_only.intrinsics());
  ArmSelfFilter filter(alone.arm);
  const std::vector<std::uint8_t> mask = filter.Mask(cam, f.depth, C);
  const std::vector<float> arm_depth = filter.RenderArmDepth(cam, C);
  int arm_pixels = 0, masked = 0;
  for (size_t i = 0; i < f.depth.size(); ++i) {
    if (std::isnan(f.depth[i])) continue;  // The render shows only the arm.
    ++arm_pixels;
    masked += mask[i];
    // The padded solid starts in front of the arm's true surface.
    EXPECT_LE(arm_depth[i], f.depth[i] + 1e-4);
  }
  ASSERT_GT(arm_pixels, 500) << "the pose does not look at the arm";
  EXPECT_EQ(masked, arm_pixels);
  // The padded render is wider than the true arm by about the padding only:
  // it covers at most 30% more pixels than the arm.
  int padded = 0;
  for (float d : arm_depth) padded += std::isfinite(d);
  EXPECT_GE(padded, arm_pixels);
  EXPECT_LT(padded, 1.3 * arm_pixels);
  RecordProperty("arm_pixels", arm_pixels);
  RecordProperty("padded_pixels", padded);
}

TEST(ArmSelfFilterTest, KeepsTheWorldAroundTheArm) {
  const planner::Scene scene = TeapotU();
  planner::Scene alone = scene;
  alone.obstacles.clear();
  for (auto& v : alone.target.mesh_W.vertices) v.z() += 100.0;
  const planner::Configuration C = LookingBack(scene);
  const TipCameraRenderer world(scene), arm_only(alone);
  const CameraFrame f = world.Render(C);
  const CameraFrame a = arm_only.Render(C);
  const PinholeCamera cam = CameraOf(f, world.intrinsics());
  const std::vector<std::uint8_t> mask =
      ArmSelfFilter(scene.arm).Mask(cam, f.depth, C);
  int world_pixels = 0, wrongly_masked = 0, arm_pixels = 0, arm_kept = 0;
  for (size_t i = 0; i < f.depth.size(); ++i) {
    if (std::isnan(f.depth[i])) continue;
    // The arm is what the world render shows where it agrees with the
    // arm-alone render.
    const bool is_arm =
        !std::isnan(a.depth[i]) && std::abs(a.depth[i] - f.depth[i]) < 1e-5;
    if (is_arm) {
      ++arm_pixels;
      arm_kept += !mask[i];
    } else {
      ++world_pixels;
      wrongly_masked += mask[i];
    }
  }
  ASSERT_GT(arm_pixels, 500);
  ASSERT_GT(world_pixels, 500);
  EXPECT_EQ(arm_kept, 0);
  // Only world pixels just beside the arm's silhouette, within the padding,
  // may be masked.
  EXPECT_LT(wrongly_masked, 0.05 * world_pixels)
      << wrongly_masked << " of " << world_pixels;
}

TEST(ArmSelfFilterTest, AStraightArmSeesNothingOfItself) {
  const planner::Scene scene = TeapotU();
  const TipCameraRenderer renderer(scene);
  const CameraFrame f = renderer.Render(scene.initial);
  const std::vector<float> d = ArmSelfFilter(scene.arm).RenderArmDepth(
      CameraOf(f, renderer.intrinsics()), scene.initial);
  for (float x : d) ASSERT_TRUE(std::isinf(x));
}

TEST(ArmSelfFilterTest, RefusesNegativePadding) {
  SelfFilterOptions bad;
  bad.padding = -0.001;
  EXPECT_THROW(ArmSelfFilter(TeapotU().arm, bad), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception::fusion
