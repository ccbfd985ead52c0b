#include "tendril/perception_service/frame_feed.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <utility>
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

// A packed image message of f's size.
sensor_msgs::msg::Image Image(std::int64_t stamp_ns,
                              const perception::CameraFrame& f,
                              const std::string& encoding, int pixel_bytes,
                              std::vector<std::uint8_t> bytes) {
  sensor_msgs::msg::Image m;
  m.header().stamp(services::ToTimeMsg(stamp_ns));
  m.width(f.width);
  m.height(f.height);
  m.encoding(encoding);
  m.step(pixel_bytes * f.width);
  m.data(std::move(bytes));
  return m;
}

sensor_msgs::msg::Image Depth(std::int64_t stamp_ns,
                              const perception::CameraFrame& f) {
  std::vector<std::uint8_t> bytes(4 * f.depth.size());
  std::memcpy(bytes.data(), f.depth.data(), bytes.size());
  return Image(stamp_ns, f, "32FC1", 4, std::move(bytes));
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

// The folding rule (FrameFeed::Decide): a frame waits until an arm state
// stamped at or after it has come, then folds when the nearest state is
// within the tolerance and is dropped when it is not (its own state never
// came). Times in ms from an origin; tolerance 3 ms.
TEST(FrameFeedTest, DecidesToFoldOnlyWithTheFramesOwnArmStateFinal) {
  using Decision = FrameFeed::Decision;
  constexpr std::int64_t kMs = 1'000'000;
  const std::int64_t t0 = 1'000'000'000'000;  // Any origin.
  const planner::Scene scene = Teapot();
  auto plugin = perception::PerceptionPluginRegistry::Create("model");
  plugin->Reset(scene);
  FrameFeed feed(scene, plugin.get());
  auto at = [&](double ms) { return t0 + static_cast<std::int64_t>(ms * kMs); };
  auto state = [&](double ms) {
    feed.OnArmState(State(at(ms), scene.initial));
  };

  EXPECT_EQ(feed.Decide(at(100)), Decision::kWait);  // No state at all.
  // The state reader matched late: the first states come 30 ms after the
  // first frame. That frame never gets its own state: dropped, not placed
  // with a later one.
  state(130);
  EXPECT_EQ(feed.Decide(at(100)), Decision::kDrop);
  // A frame with its own state (the simulator's stamps): folded.
  EXPECT_EQ(feed.Decide(at(130)), Decision::kFold);
  // A frame newer than every state waits, even with one 1 ms before it: a
  // nearer one may still come.
  state(134);
  EXPECT_EQ(feed.Decide(at(135)), Decision::kWait);
  state(135);
  EXPECT_EQ(feed.Decide(at(135)), Decision::kFold);
  // States around the frame, none its own: the nearest decides.
  state(140);  // 137.5: 2.5 ms to 135 and to 140, within 3 ms.
  EXPECT_EQ(feed.Decide(at(137.5)), Decision::kFold);
  state(150);  // 145: 5 ms from 140 and 150.
  EXPECT_EQ(feed.Decide(at(145)), Decision::kDrop);
  EXPECT_EQ(feed.Decide(at(147)), Decision::kFold);  // 3 ms to 150.
  EXPECT_EQ(feed.Decide(at(146.9)), Decision::kDrop);

  // A tolerance of 0 asks for the frame's own stamp exactly.
  FrameFeed exact(scene, plugin.get(), {}, 0);
  exact.OnArmState(State(at(10), scene.initial));
  exact.OnArmState(State(at(15), scene.initial));
  EXPECT_EQ(exact.Decide(at(10)), Decision::kFold);
  EXPECT_EQ(exact.Decide(at(10.001)), Decision::kDrop);
  EXPECT_THROW(FrameFeed(scene, plugin.get(), {}, -1), std::invalid_argument);
}

// Only the states the feed keeps count: a frame older than its history
// cannot find its own state.
TEST(FrameFeedTest, DecidesOnTheKeptStatesOnly) {
  using Decision = FrameFeed::Decision;
  const planner::Scene scene = Teapot();
  auto plugin = perception::PerceptionPluginRegistry::Create("model");
  plugin->Reset(scene);
  perception::FrameAssemblerOptions options;
  options.history = 2;
  FrameFeed feed(scene, plugin.get(), options);
  for (std::int64_t ms : {10, 20, 30}) {
    feed.OnArmState(State(ms * 1'000'000, scene.initial));
  }
  EXPECT_EQ(feed.Decide(10'000'000), Decision::kDrop);  // 10 ms: forgotten.
  EXPECT_EQ(feed.Decide(20'000'000), Decision::kFold);
  // A bad state is not kept for the rule either.
  msg::ArmState bad = State(40'000'000, scene.initial);
  bad.measured().sections().pop_back();
  EXPECT_ANY_THROW(feed.OnArmState(bad));
  EXPECT_EQ(feed.Decide(40'000'000), Decision::kWait);
}

#if TENDRIL_HAVE_FUSION
sensor_msgs::msg::Image Color(std::int64_t stamp_ns,
                              const perception::CameraFrame& f) {
  return Image(stamp_ns, f, "rgb8", 3, f.rgb);
}

// A task scene with a colour range (teapot_u's pair): the fusion plugin
// segments by colour, so each depth image waits for the colour image of its
// stamp and is folded with it, as the plugin folds the whole frame handed
// to it directly; without its colour image it is refused, and once a later
// colour image has come it is dropped (its own will not come).
TEST(FrameFeedTest, AFusedTaskSceneFoldsEachDepthImageWithItsOwnColour) {
  using Decision = FrameFeed::Decision;
  const std::string pairs =
      std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/pairs/";
  const planner::Scene task = planner::LoadScene(pairs + "teapot_u.task.yaml");
  const planner::Scene world =
      planner::LoadScene(pairs + "teapot_u.world.yaml");
  const perception::TipCameraRenderer renderer(world);
  const perception::CameraFrame f = renderer.Render(task.initial, 0.0);
  auto plugin = perception::PerceptionPluginRegistry::Create("fusion");
  auto direct = perception::PerceptionPluginRegistry::Create("fusion");
  ASSERT_TRUE(plugin && direct);
  plugin->Reset(task);
  direct->Reset(task);
  ASSERT_TRUE(plugin->uses_color());
  FrameFeed feed(task, plugin.get());
  const std::int64_t t = 5'000'000'000;
  feed.OnArmState(State(t, task.initial));
  feed.OnCameraInfo(Info(renderer.intrinsics(), f.width, f.height));
  ASSERT_TRUE(feed.ready());
  // Its arm state is there, its colour not yet: it waits, and is refused.
  EXPECT_EQ(feed.Decide(t), Decision::kWait);
  EXPECT_THROW(feed.OnDepth(Depth(t, f)), std::invalid_argument);
  EXPECT_EQ(feed.frames(), 0u);
  // A colour image that is not packed rgb8 is refused, keeping nothing.
  sensor_msgs::msg::Image bad = Color(t, f);
  bad.encoding("bgr8");
  EXPECT_THROW(feed.OnColor(bad), std::invalid_argument);
  bad = Color(t, f);
  bad.data().pop_back();
  EXPECT_THROW(feed.OnColor(bad), std::invalid_argument);
  EXPECT_EQ(feed.Decide(t), Decision::kWait);
  // Its own colour image: folded with it.
  feed.OnColor(Color(t, f));
  EXPECT_EQ(feed.Decide(t), Decision::kFold);
  feed.OnDepth(Depth(t, f));
  EXPECT_EQ(feed.frames(), 1u);

  perception::FrameAssembler frames(task.arm);
  frames.OnArmState(t, task.initial, 0.0);
  const perception::CameraIntrinsics& k = renderer.intrinsics();
  frames.OnCameraModel({f.width, f.height, k.fx, k.fy, k.cx, k.cy});
  perception::SensorFrame whole =
      frames.Assemble(t, f.width, f.height, f.depth);
  EXPECT_THROW(direct->OnFrame(whole), std::invalid_argument)
      << "a frame without colour, where the target is segmented by colour";
  whole.rgb = f.rgb;
  direct->OnFrame(whole);
  EXPECT_EQ(plugin->observations(), direct->observations());
  EXPECT_EQ(plugin->mesh().vertices, direct->mesh().vertices);

  // The next frame's colour never comes, a later one does: dropped.
  const std::int64_t t2 = t + 66'000'000, t3 = t + 133'000'000;
  feed.OnArmState(State(t2, task.initial));
  feed.OnArmState(State(t3, task.initial));
  EXPECT_EQ(feed.Decide(t2), Decision::kWait);
  feed.OnColor(Color(t3, f));
  EXPECT_EQ(feed.Decide(t2), Decision::kDropNoColor);
  EXPECT_EQ(feed.Decide(t3), Decision::kFold);
  // A colour image of another size than its depth image is refused.
  perception::CameraFrame small = f;
  small.rgb.resize(3 * 4);
  small.width = 2;
  small.height = 2;
  const std::int64_t t4 = t + 200'000'000;
  feed.OnArmState(State(t4, task.initial));
  feed.OnColor(Color(t4, small));
  EXPECT_THROW(feed.OnDepth(Depth(t4, f)), std::invalid_argument);
  EXPECT_EQ(feed.frames(), 1u);
}
#endif

}  // namespace
}  // namespace tendril::perception_service
