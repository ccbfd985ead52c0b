#include "tendril/perception_service/frame_feed.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/services/codec.h"

namespace tendril::perception_service {
namespace {

planner::Scene Teapot() {
  planner::Scene scene = planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                            "/deploy/scenes/teapot_u.yaml");
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.num_vertices(), 0);
  return scene;
}

msg::ArmState State(std::int64_t stamp_ns, const planner::Configuration& C) {
  msg::ArmState m;
  m.header().stamp(services::ToTimeMsg(stamp_ns));
  m.measured(services::ToMsg(C));
  m.insertion(0.0);
  return m;
}

sensor_msgs::msg::CameraInfo Info(const perception::CameraIntrinsics& k,
                                  int width, int height) {
  sensor_msgs::msg::CameraInfo ci;
  ci.width(width);
  ci.height(height);
  ci.k({k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1});
  return ci;
}

sensor_msgs::msg::Image Depth(std::int64_t stamp_ns,
                              const perception::CameraFrame& f) {
  sensor_msgs::msg::Image d;
  d.header().stamp(services::ToTimeMsg(stamp_ns));
  d.width(f.width);
  d.height(f.height);
  d.encoding("32FC1");
  d.step(4 * f.width);
  std::vector<std::uint8_t> bytes(4 * f.depth.size());
  std::memcpy(bytes.data(), f.depth.data(), bytes.size());
  d.data(bytes);
  return d;
}

// The feed folds a rendered frame as the plugin does when handed the same
// frame directly (FrameAssembler + OnFrame), and refuses bad input whole.
TEST(FrameFeedTest, FoldsFramesAsThePluginDoesDirectly) {
  const planner::Scene scene = Teapot();
  perception::TipCameraRenderer renderer(scene);
  // A pose from which the camera sees the teapot: the tip section bent
  // step by step until target pixels show.
  planner::Configuration C0 = scene.initial;
  perception::CameraFrame f = renderer.Render(C0, 0.0);
  auto sees_target = [](const perception::CameraFrame& frame) {
    std::size_t n = 0;
    for (std::uint8_t t : frame.is_target) n += t;
    return n > frame.is_target.size() / 10;  // A tenth of the image.
  };
  const planner::SectionLimits& tip = scene.arm.sections.back();
  for (int i = 1; i <= 20 && !sees_target(f); ++i) {
    for (double phi : {0.0, 1.5707963267948966, 3.141592653589793}) {
      planner::Configuration C = scene.initial;
      C.back().curvature = tip.curvature_max * i / 20.0;
      C.back().phi = phi;
      f = renderer.Render(C, 0.0);
      C0 = C;
      if (sees_target(f)) break;
    }
  }
  ASSERT_TRUE(sees_target(f));
  auto plugin = perception::PerceptionPluginRegistry::Create("model");
  auto direct = perception::PerceptionPluginRegistry::Create("model");
  ASSERT_TRUE(plugin && direct);
  plugin->Reset(scene);
  direct->Reset(scene);
  FrameFeed feed(scene, plugin.get());
  EXPECT_FALSE(feed.ready());
  EXPECT_THROW(feed.OnDepth(Depth(1000, f)), std::invalid_argument);
  feed.OnArmState(State(1000, C0));
  feed.OnCameraInfo(Info(renderer.intrinsics(), f.width, f.height));
  ASSERT_TRUE(feed.ready());
  sensor_msgs::msg::Image rgb = Depth(1000, f);
  rgb.encoding("rgb8");
  EXPECT_THROW(feed.OnDepth(rgb), std::invalid_argument);
  EXPECT_EQ(feed.frames(), 0u);
  // No arm state within 0.1 s of a frame 1 s later: refused.
  EXPECT_THROW(feed.OnDepth(Depth(1'000'001'000, f)), std::invalid_argument);
  EXPECT_EQ(feed.frames(), 0u);
  feed.OnDepth(Depth(1000, f));
  EXPECT_EQ(feed.frames(), 1u);
  EXPECT_EQ(feed.newest_frame_ns(), 1000);

  perception::FrameAssembler frames(scene.arm);
  frames.OnArmState(1000, C0, 0.0);
  const perception::CameraIntrinsics& k = renderer.intrinsics();
  frames.OnCameraModel({f.width, f.height, k.fx, k.fy, k.cx, k.cy});
  direct->OnFrame(frames.Assemble(1000, f.width, f.height, f.depth));
  EXPECT_EQ(plugin->mesh().visible, direct->mesh().visible);
  EXPECT_EQ(plugin->observations(), direct->observations());
  int seen = 0;
  for (std::uint8_t v : plugin->mesh().visible) seen += v;
  EXPECT_GT(seen, 0);  // The camera at C0 sees part of the teapot.

  // A state that does not fit the arm is refused, keeping nothing.
  msg::ArmState bad = State(2000, C0);
  bad.measured().sections().pop_back();
  EXPECT_ANY_THROW(feed.OnArmState(bad));
}

}  // namespace
}  // namespace tendril::perception_service
