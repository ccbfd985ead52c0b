#include "tendril/perception/tip_camera_renderer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tendril::perception {
namespace {

// A square plate of the target 0.4 m ahead of a camera at (0, 0, 0.1)
// looking along +z, and a post (an obstacle) to one side.
planner::Scene PlateScene() {
  planner::Scene scene;
  scene.name = "plate";
  scene.arm.sections = {{0.01, 0.1, 0.3, 10.0, -M_PI, M_PI}};
  scene.initial = {{0.1, 0.0, 0.0}};
  scene.camera.present = true;
  scene.camera.width = 64;
  scene.camera.height = 48;
  scene.camera.fov_y = 1.0;
  scene.camera.range_min = 0.02;
  scene.camera.range_max = 1.5;
  planner::TriangleMesh plate;
  plate.vertices = {{-0.05, -0.05, 0.5},
                    {0.05, -0.05, 0.5},
                    {0.05, 0.05, 0.5},
                    {-0.05, 0.05, 0.5}};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  plate.SetAllVisible();
  scene.target.mesh_W = plate;
  planner::Obstacle post;
  post.name = "post";
  post.box_size = Eigen::Vector3d(0.02, 0.02, 0.5);
  post.X_WO.translation() = Eigen::Vector3d(0.15, 0.0, 0.4);
  scene.obstacles.push_back(post);
  return scene;
}

TEST(TipCameraRendererTest, ObjectsAreDrawnInTheirSceneColours) {
  // scene-format.md: renderers draw each object in its `color`. The plate
  // seen head-on (shade 1 at the centre) in blue, the post in yellow.
  planner::Scene scene = PlateScene();
  scene.target.color = Eigen::Vector3d(0.1, 0.2, 0.9);
  scene.obstacles[0].color = Eigen::Vector3d(0.9, 0.8, 0.1);
  scene.obstacles[0].X_WO.translation() = Eigen::Vector3d(0.0, 0.0, 0.7);
  scene.obstacles[0].box_size = Eigen::Vector3d(3.0, 3.0, 0.02);  // Behind.
  TipCameraRenderer renderer(scene);
  const CameraFrame f = renderer.Render(scene.initial);
  const size_t centre = size_t(24) * 64 + 32;
  ASSERT_EQ(f.is_target[centre], 1);
  EXPECT_NEAR(f.rgb[3 * centre + 0], 255 * 0.1, 1.5);
  EXPECT_NEAR(f.rgb[3 * centre + 1], 255 * 0.2, 1.5);
  EXPECT_NEAR(f.rgb[3 * centre + 2], 255 * 0.9, 1.5);
  // A corner pixel misses the plate and sees the board behind it, yellow
  // (shaded: red and green well above blue).
  const size_t corner = 0;
  ASSERT_EQ(f.is_target[corner], 0);
  ASSERT_FALSE(std::isnan(f.depth[corner]));
  EXPECT_GT(f.rgb[3 * corner + 0], 3 * f.rgb[3 * corner + 2]);
  EXPECT_GT(f.rgb[3 * corner + 1], 3 * f.rgb[3 * corner + 2]);
}

TEST(TipCameraRendererTest, DepthAndColourOfAKnownView) {
  const planner::Scene scene = PlateScene();
  TipCameraRenderer renderer(scene);
  const CameraFrame f = renderer.Render(scene.initial);
  ASSERT_EQ(f.width, 64);
  ASSERT_EQ(f.depth.size(), 64u * 48u);
  const CameraIntrinsics& k = renderer.intrinsics();
  EXPECT_NEAR(k.fy, 24.0 / std::tan(0.5), 1e-9);
  // The centre pixel sees the plate 0.4 m away along the axis.
  const size_t centre = size_t(24) * 64 + 32;
  EXPECT_NEAR(f.depth[centre], 0.4, 1e-4);
  EXPECT_EQ(f.is_target[centre], 1);
  EXPECT_GT(f.rgb[3 * centre], f.rgb[3 * centre + 1]);  // Red.
  // The plate spans ±0.05 m at 0.4 m: ±k.fx·0.125 pixels round the centre.
  int target_pixels = 0, other_hits = 0, inside_pixels = 0;
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 64; ++u) {
      const size_t i = size_t(v) * 64 + u;
      const double x = (u + 0.5 - k.cx) / k.fx, y = (v + 0.5 - k.cy) / k.fy;
      const bool inside = std::abs(x) < 0.125 && std::abs(y) < 0.125;
      inside_pixels += inside;
      if (f.is_target[i]) {
        ++target_pixels;
        EXPECT_TRUE(inside || std::abs(std::abs(x) - 0.125) < 0.03 ||
                    std::abs(std::abs(y) - 0.125) < 0.03)
            << u << "," << v;
        EXPECT_NEAR(f.depth[i], 0.4, 1e-4);  // A plane facing the camera.
      } else if (!std::isnan(f.depth[i])) {
        ++other_hits;
      }
    }
  }
  // Exactly the pixels whose centre ray meets the plate (10 x 10 here).
  EXPECT_EQ(target_pixels, inside_pixels);
  EXPECT_GT(target_pixels, 50);
  EXPECT_GT(other_hits, 0);  // The post, off to the side.
}

TEST(TipCameraRendererTest, NothingInRangeIsNaN) {
  planner::Scene scene = PlateScene();
  scene.camera.range_max = 0.3;  // The plate lies beyond.
  scene.obstacles.clear();
  TipCameraRenderer renderer(scene);
  const CameraFrame f = renderer.Render(scene.initial);
  for (float d : f.depth) EXPECT_TRUE(std::isnan(d));
  for (std::uint8_t c : f.rgb) EXPECT_EQ(c, 0);
}

// A closed box of the target whose near face (z = near_z) lies across the
// camera's axis and whose far face is 0.1 m behind it. Off-centre in x, so
// that no pixel's ray meets its faces' diagonals (Embree's default
// intersection is not watertight on edges).
planner::TriangleMesh SlabAhead(double near_z) {
  planner::TriangleMesh box;
  for (int c = 0; c < 8; ++c) {
    box.vertices.emplace_back((c & 1) ? 0.0537 : -0.05, (c & 2) ? 0.05 : -0.05,
                              (c & 4) ? near_z + 0.1 : near_z);
  }
  box.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                   {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                   {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  box.SetAllVisible();
  return box;
}

TEST(TipCameraRendererTest, ASurfacePressedIntoTheTipCoversTheLens) {
  // The camera sits at the backbone's end (0, 0, 0.1), inside the round tip
  // of radius 0.01; the lens looks out of the tip. A surface the tip
  // presses into (here 0.5 mm, within a scene's penetration tolerance)
  // covers the pixels whose ray meets it inside the tip's ball: they have
  // no return. The rest see it where it is. No pixel may see the box's far
  // inner face (depth 0.1095 + 0.1): that view, from inside the solid,
  // once laid measured surface inside held-out s0004's cylinder.
  planner::Scene scene = PlateScene();
  scene.obstacles.clear();
  scene.camera.range_min = 0.005;  // Below the tip's radius.
  const double tnear = 1.001 * 0.01;
  for (const double press : {0.0005, -0.0005}) {
    SCOPED_TRACE(press > 0 ? "pressed in" : "clear of the tip");
    const double near_z = 0.1 + 0.01 - press;
    scene.target.mesh_W = SlabAhead(near_z);
    TipCameraRenderer renderer(scene);
    const CameraFrame f = renderer.Render(scene.initial);
    const CameraIntrinsics& k = renderer.intrinsics();
    int covered = 0, seen = 0;
    for (int v = 0; v < 48; ++v) {
      for (int u = 0; u < 64; ++u) {
        const size_t i = size_t(v) * 64 + u;
        const Eigen::Vector3d d((u + 0.5 - k.cx) / k.fx,
                                (v + 0.5 - k.cy) / k.fy, 1.0);
        // Where the ray from the backbone's end crosses the near face.
        const double t = (near_z - 0.1) * d.norm();
        if (t < tnear) {
          EXPECT_TRUE(std::isnan(f.depth[i])) << u << "," << v;
          EXPECT_EQ(f.rgb[3 * i], 0);
          ++covered;
        } else {
          EXPECT_NEAR(f.depth[i], near_z - 0.1, 1e-5) << u << "," << v;
          EXPECT_EQ(f.is_target[i], 1);
          ++seen;
        }
      }
    }
    if (press > 0) {
      EXPECT_GT(covered, 100);  // The cone of about 18 degrees round +z.
      EXPECT_GT(seen, 100);
    } else {
      EXPECT_EQ(covered, 0);
    }
  }
}

TEST(TipCameraRendererTest, NeedsACamera) {
  planner::Scene scene = PlateScene();
  scene.camera.present = false;
  EXPECT_THROW(TipCameraRenderer{scene}, std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception
