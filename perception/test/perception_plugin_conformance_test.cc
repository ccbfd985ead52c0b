// The conformance suite every perception plugin must pass: it runs against
// each name in PerceptionPluginRegistry, on frames the tip camera renderer
// makes of teapot_u as the arm curls.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/perception/model_perception.h"
#include "tendril/perception/perception_plugin.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/perception/tip_camera_visibility.h"

namespace tendril::perception {
namespace {

planner::Scene TeapotU() {
  planner::Scene scene = planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                            "/deploy/scenes/teapot_u.yaml");
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.num_vertices(), 0);
  return scene;
}

SensorFrame ToFrame(const CameraFrame& c, const CameraIntrinsics& k,
                    const planner::Configuration& C) {
  SensorFrame f;
  f.width = c.width;
  f.height = c.height;
  f.depth = c.depth;
  f.rgb = c.rgb;
  f.fx = k.fx;
  f.fy = k.fy;
  f.cx = k.cx;
  f.cy = k.cy;
  f.X_WC = c.X_WC;
  f.arm = C;
  return f;
}

// Poses of the arm curling round the teapot, and one looking back at it.
std::vector<planner::Configuration> Poses(const planner::Scene& scene) {
  std::vector<planner::Configuration> poses;
  for (double k : {0.0, 2.0, 4.0, 6.0, 8.0}) {
    planner::Configuration C = scene.initial;
    C[3].curvature = k;
    C[2].curvature = 0.5 * k;
    poses.push_back(C);
  }
  return poses;
}

class PluginConformanceTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PluginConformanceTest, CreatedByNameWithThatName) {
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  ASSERT_NE(plugin, nullptr);
  EXPECT_EQ(plugin->name(), GetParam());
}

TEST_P(PluginConformanceTest, VisibilityOnlyGrowsAndMatchesTheMesh) {
  const planner::Scene scene = TeapotU();
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  plugin->Reset(scene);
  TipCameraRenderer renderer(scene);
  std::vector<std::uint8_t> before = plugin->mesh().visible;
  int seen_total = 0;
  for (const planner::Configuration& C : Poses(scene)) {
    const bool changed =
        plugin->OnFrame(ToFrame(renderer.Render(C), renderer.intrinsics(), C));
    const planner::TriangleMesh& mesh = plugin->mesh();
    ASSERT_EQ(mesh.visible.size(), mesh.vertices.size());
    ASSERT_EQ(plugin->observations().size(), mesh.vertices.size());
    ASSERT_GE(mesh.vertices.size(), before.size());
    bool grew = false;
    for (size_t v = 0; v < before.size(); ++v) {
      ASSERT_GE(mesh.visible[v], before[v]) << "vertex " << v << " unseen";
      grew |= mesh.visible[v] > before[v];
    }
    EXPECT_EQ(changed, grew || mesh.vertices.size() > before.size());
    for (const auto& t : mesh.triangles) {
      for (int c = 0; c < 3; ++c) {
        ASSERT_GE(t[c], 0);
        ASSERT_LT(t[c], mesh.num_vertices());
      }
    }
    before = mesh.visible;
    seen_total = 0;
    for (auto s : before) seen_total += s != 0;
  }
  EXPECT_GT(seen_total, 0) << "the curling arm saw nothing";
}

TEST_P(PluginConformanceTest, AnEmptyFrameRevealsNothing) {
  const planner::Scene scene = TeapotU();
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  plugin->Reset(scene);
  TipCameraRenderer renderer(scene);
  SensorFrame f = ToFrame(renderer.Render(scene.initial), renderer.intrinsics(),
                          scene.initial);
  std::fill(f.depth.begin(), f.depth.end(),
            std::numeric_limits<float>::quiet_NaN());
  EXPECT_FALSE(plugin->OnFrame(f));
  for (auto v : plugin->mesh().visible) EXPECT_EQ(v, 0);
}

TEST_P(PluginConformanceTest, MalformedFramesAreRejectedAndChangeNothing) {
  const planner::Scene scene = TeapotU();
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  plugin->Reset(scene);
  TipCameraRenderer renderer(scene);
  // A good frame first, so "nothing changes" is checked from a state with
  // some vertices seen (not only from the all-unseen start).
  const planner::Configuration first = Poses(scene)[4];
  plugin->OnFrame(
      ToFrame(renderer.Render(first), renderer.intrinsics(), first));
  const planner::TriangleMesh before = plugin->mesh();
  ASSERT_GT(std::count_if(before.visible.begin(), before.visible.end(),
                          [](auto v) { return v != 0; }),
            0);
  const SensorFrame good = ToFrame(renderer.Render(Poses(scene)[3]),
                                   renderer.intrinsics(), Poses(scene)[3]);
  SensorFrame bad = good;
  bad.depth.pop_back();
  EXPECT_THROW(plugin->OnFrame(bad), std::invalid_argument);
  bad = good;
  bad.fx = 0;
  EXPECT_THROW(plugin->OnFrame(bad), std::invalid_argument);
  bad = good;
  bad.X_WC.translation().x() = NAN;
  EXPECT_THROW(plugin->OnFrame(bad), std::invalid_argument);
  EXPECT_EQ(plugin->mesh().visible, before.visible);
  EXPECT_EQ(plugin->mesh().vertices, before.vertices);
  EXPECT_EQ(plugin->mesh().triangles, before.triangles);
}

TEST_P(PluginConformanceTest, ZeroSizeFramesAreRejected) {
  const planner::Scene scene = TeapotU();
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  plugin->Reset(scene);
  SensorFrame empty;
  empty.fx = empty.fy = 100;
  empty.arm = scene.initial;
  EXPECT_THROW(plugin->OnFrame(empty), std::invalid_argument);
  for (auto v : plugin->mesh().visible) EXPECT_EQ(v, 0);
}

TEST_P(PluginConformanceTest, ResetStartsOverAndFusionIsDeterministic) {
  const planner::Scene scene = TeapotU();
  auto plugin = PerceptionPluginRegistry::Create(GetParam());
  TipCameraRenderer renderer(scene);
  std::vector<SensorFrame> frames;
  for (const planner::Configuration& C : Poses(scene)) {
    frames.push_back(ToFrame(renderer.Render(C), renderer.intrinsics(), C));
  }
  plugin->Reset(scene);
  for (const SensorFrame& f : frames) plugin->OnFrame(f);
  const planner::TriangleMesh first = plugin->mesh();
  const std::vector<std::uint32_t> first_counts = plugin->observations();
  plugin->Reset(scene);
  for (auto v : plugin->mesh().visible) ASSERT_EQ(v, 0);
  for (auto o : plugin->observations()) ASSERT_EQ(o, 0u);
  for (const SensorFrame& f : frames) plugin->OnFrame(f);
  EXPECT_EQ(plugin->mesh().vertices, first.vertices);
  EXPECT_EQ(plugin->mesh().triangles, first.triangles);
  EXPECT_EQ(plugin->mesh().visible, first.visible);
  EXPECT_EQ(plugin->observations(), first_counts);
}

INSTANTIATE_TEST_SUITE_P(EveryPlugin, PluginConformanceTest,
                         ::testing::ValuesIn(PerceptionPluginRegistry::Names()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           return p.param;
                         });

TEST(PerceptionPluginRegistryTest, NamesAreUniqueAndUnknownIsNull) {
  EXPECT_EQ(PerceptionPluginRegistry::Create("no_such_plugin"), nullptr);
  EXPECT_FALSE(PerceptionPluginRegistry::Register(
      "model", [] { return std::make_unique<ModelPerception>(); }));
  const auto names = PerceptionPluginRegistry::Names();
  EXPECT_NE(std::find(names.begin(), names.end(), "model"), names.end());
}

TEST(ModelPerceptionTest, AgreesWithTheOcclusionRayModel) {
  // Two independent ways to see: the depth image (this plugin) and one
  // occlusion ray per vertex (TipCameraVisibility). They differ on
  // silhouettes, at grazing angles and where the teapot's separate patches
  // (spout, handle, lid) meet the body, where a pixel's depth and the exact
  // ray to the vertex disagree; measured on these views they agree on 0.67
  // of the vertices either sees. A wrong camera convention would give ~0.
  int both = 0, either = 0, only_image = 0;
  for (double angle : {-1.0, -0.3, 0.4}) {
    // A straight contracted arm 0.3 m from the teapot, looking at it.
    planner::Scene scene = TeapotU();
    scene.obstacles.clear();
    // Fine pixels, so that a pixel rarely straddles two surfaces.
    scene.camera.width = 640;
    scene.camera.height = 480;
    const Eigen::Vector3d p(0.3 * std::cos(angle), 0.3 * std::sin(angle), 0.09);
    const Eigen::Vector3d z = (Eigen::Vector3d(0, 0, 0.08) - p).normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    scene.arm.X_WBase.linear() << x, z.cross(x), z;
    scene.arm.X_WBase.translation() = p - 0.34 * z;
    const planner::Configuration C = scene.initial;
    TipCameraRenderer renderer(scene);
    TipCameraVisibility rays(scene);
    ModelPerception plugin;
    plugin.Reset(scene);
    plugin.OnFrame(ToFrame(renderer.Render(C), renderer.intrinsics(), C));
    std::vector<std::uint8_t> by_ray(scene.target.mesh_W.num_vertices(), 0);
    rays.Observe(C, &by_ray);
    for (size_t v = 0; v < by_ray.size(); ++v) {
      both += plugin.mesh().visible[v] && by_ray[v];
      either += plugin.mesh().visible[v] || by_ray[v];
      only_image += plugin.mesh().visible[v] && !by_ray[v];
    }
  }
  ASSERT_GT(either, 20);
  EXPECT_GT(double(both) / either, 0.6)
      << both << " of " << either << ", " << only_image << " by image only";
}

}  // namespace
}  // namespace tendril::perception
