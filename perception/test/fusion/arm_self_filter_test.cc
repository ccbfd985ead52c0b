#include "tendril/perception/fusion/arm_self_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/model/kinematics.h"
#include "tendril/model/io/scene_loader.h"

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

// Brute force: how far pixel (u, v)'s ray passes from the arm's surface, by
// backbone samples 0.5 mm apart (the gap to a sample minus its radius).
class RayArmGap {
 public:
  RayArmGap(const planner::ArmModel& arm, const planner::Configuration& C) {
    const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
    const Eigen::Isometry3d X_CW = frames.X_WF.back().inverse();
    for (size_t k = 0; k < C.size(); ++k) {
      const int n = int(std::ceil(C[k].length / 5e-4));
      for (int j = 0; j <= n; ++j) {
        points_.push_back(X_CW * planner::BackbonePoint(frames, C, int(k),
                                                        C[k].length * j / n));
        radii_.push_back(arm.sections[k].radius);
      }
    }
  }
  double operator()(const PinholeCamera& cam, int u, int v) const {
    const Eigen::Vector3d d = cam.BackProject(u, v, 1.0).normalized();
    double best = 1e300;
    for (size_t i = 0; i < points_.size(); ++i) {
      const double t = std::max(0.0, points_[i].dot(d));
      best = std::min(best, (points_[i] - t * d).norm() - radii_[i]);
    }
    return best;
  }

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> radii_;
};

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
  // The padded render is wider than the true arm by the padding only: every
  // extra pixel's ray passes within the padding of the arm's surface.
  const RayArmGap gap(alone.arm, C);
  const double pad = filter.options().padding;
  int padded = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const size_t i = size_t(v) * cam.width + u;
      if (!std::isfinite(arm_depth[i])) continue;
      ++padded;
      if (std::isnan(f.depth[i])) {
        EXPECT_LE(gap(cam, u, v), pad + 5e-4) << u << " " << v;
      }
    }
  }
  EXPECT_GE(padded, arm_pixels);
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
  const ArmSelfFilter filter(scene.arm);
  const std::vector<std::uint8_t> mask = filter.Mask(cam, f.depth, C);
  const RayArmGap gap(scene.arm, C);
  int world_pixels = 0, wrongly_masked = 0, arm_pixels = 0, arm_kept = 0;
  for (size_t i = 0; i < f.depth.size(); ++i) {
    if (std::isnan(f.depth[i])) continue;
    const int u = int(i % cam.width), v = int(i / cam.width);
    // The arm is what the world render shows where it agrees with the
    // arm-alone render.
    const bool is_arm =
        !std::isnan(a.depth[i]) && std::abs(a.depth[i] - f.depth[i]) < 1e-5;
    if (is_arm) {
      ++arm_pixels;
      arm_kept += !mask[i];
    } else {
      ++world_pixels;
      if (mask[i]) {
        ++wrongly_masked;
        // Only world pixels whose ray grazes the arm within the padding may
        // be masked (the price of the padding).
        EXPECT_LE(gap(cam, u, v), filter.options().padding + 5e-4)
            << u << " " << v;
      }
    }
  }
  ASSERT_GT(arm_pixels, 500);
  ASSERT_GT(world_pixels, 500);
  EXPECT_EQ(arm_kept, 0);
  RecordProperty("world_pixels_in_padding", wrongly_masked);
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
