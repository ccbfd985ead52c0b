#include "tendril/perception/tip_camera_visibility.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tendril::perception {
namespace {

using planner::Obstacle;
using planner::Scene;

// A cube target of half-size h centred at c, as 8 vertices and 12 triangles.
planner::TriangleMesh Cube(const Eigen::Vector3d& c, double h) {
  planner::TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.push_back(c + h * Eigen::Vector3d(i & 1 ? 1 : -1,
                                                    i & 2 ? 1 : -1,
                                                    i & 4 ? 1 : -1));
  }
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    mesh.triangles.emplace_back(f[0], f[1], f[2]);
    mesh.triangles.emplace_back(f[0], f[2], f[3]);
  }
  mesh.visible.assign(8, 0);
  return mesh;
}

// One straight section from the origin along +z: the camera at (0, 0, s).
Scene CameraScene() {
  Scene scene;
  scene.name = "camera_test";
  scene.arm.sections = {{0.01, 0.1, 0.3, 10.0, -M_PI, M_PI}};
  scene.initial = {{0.1, 0.0, 0.0}};
  scene.camera.present = true;
  scene.camera.width = 160;
  scene.camera.height = 120;
  scene.camera.fov_y = 1.0;
  scene.camera.range_min = 0.02;
  scene.camera.range_max = 1.5;
  scene.target.name = "cube";
  scene.target.mesh_W = Cube(Eigen::Vector3d(0, 0, 0.5), 0.05);
  return scene;
}

TEST(TipCameraVisibilityTest, SeesTheNearFaceOfACubeAhead) {
  const Scene scene = CameraScene();
  TipCameraVisibility camera(scene);
  EXPECT_TRUE(camera.CameraPose(scene.initial)
                  .translation()
                  .isApprox(Eigen::Vector3d(0, 0, 0.1)));
  std::vector<std::uint8_t> visible(8, 0);
  const VisibilityObservation seen = camera.Observe(scene.initial, &visible);
  EXPECT_EQ(seen.in_frustum, 8);
  // The four corners of the face at z = 0.45 are seen; the far four at
  // z = 0.55 are hidden behind the cube itself.
  EXPECT_EQ(seen.seen, 4);
  EXPECT_EQ(seen.newly_visible, 4);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(visible[i], (i & 4) ? 0 : 1) << i;
  // Seen again: nothing new, flags stay.
  EXPECT_EQ(camera.Observe(scene.initial, &visible).newly_visible, 0);
}

TEST(TipCameraVisibilityTest, ATargetPressedIntoTheTipHidesItsFarSide) {
  // The camera sits at the backbone's end (0, 0, 0.1), inside the round tip
  // of radius 0.01. A narrow box 0.1 m deep lies straight ahead, its near
  // face 0.5 mm into the tip's ball (pressed in, within a scene's
  // penetration tolerance) or 0.5 mm clear of it. Its near corners lie
  // outside the ball and are seen either way. Its far corners lie behind
  // the box itself: a ray that started past the tip, inside the solid,
  // would see them.
  Scene scene = CameraScene();
  scene.camera.range_min = 0.005;
  for (const double press : {0.0005, -0.0005}) {
    SCOPED_TRACE(press > 0 ? "pressed in" : "clear of the tip");
    const double near_z = 0.1 + 0.01 - press;
    scene.target.mesh_W = Cube(Eigen::Vector3d(0, 0, near_z + 0.05), 0.05);
    for (Eigen::Vector3d& v : scene.target.mesh_W.vertices) {
      v.x() *= 0.06;  // Half-widths 3 mm: the far corners sit near the axis.
      v.y() *= 0.06;
    }
    TipCameraVisibility camera(scene);
    std::vector<std::uint8_t> visible(8, 0);
    const VisibilityObservation seen = camera.Observe(scene.initial, &visible);
    EXPECT_EQ(seen.in_frustum, 8);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(visible[i], (i & 4) ? 0 : 1) << i;
  }
}

TEST(TipCameraVisibilityTest, ObstacleInBetweenHidesTheTarget) {
  Scene scene = CameraScene();
  Obstacle wall;
  wall.name = "wall";
  wall.shape = Obstacle::Shape::kBox;
  wall.box_size = Eigen::Vector3d(0.5, 0.5, 0.01);
  wall.X_WO.translation() = Eigen::Vector3d(0, 0, 0.3);
  scene.obstacles.push_back(wall);
  TipCameraVisibility camera(scene);
  std::vector<std::uint8_t> visible(8, 0);
  const VisibilityObservation seen = camera.Observe(scene.initial, &visible);
  EXPECT_EQ(seen.in_frustum, 8);
  EXPECT_EQ(seen.seen, 0);
}

TEST(TipCameraVisibilityTest, OutsideTheFrustumOrRangeIsNotSeen) {
  Scene scene = CameraScene();
  // Half the vertical field of view is 0.5 rad; put the cube 0.8 rad above
  // the axis, then behind the camera, then beyond the range.
  for (const Eigen::Vector3d& c :
       {Eigen::Vector3d(0, 0.4 * std::tan(0.8), 0.5),
        Eigen::Vector3d(0, 0, -0.5), Eigen::Vector3d(0, 0, 2.0)}) {
    scene.target.mesh_W = Cube(c, 0.02);
    TipCameraVisibility camera(scene);
    std::vector<std::uint8_t> visible(8, 0);
    const VisibilityObservation seen = camera.Observe(scene.initial, &visible);
    EXPECT_EQ(seen.in_frustum, 0) << c.transpose();
    EXPECT_EQ(seen.seen, 0);
  }
  // Horizontally the view is wider (aspect 4:3): 0.55 rad off-axis is inside
  // horizontally but would be outside vertically.
  scene.target.mesh_W =
      Cube(Eigen::Vector3d(0.4 * std::tan(0.55), 0, 0.5), 0.001);
  TipCameraVisibility camera(scene);
  std::vector<std::uint8_t> visible(8, 0);
  EXPECT_EQ(camera.Observe(scene.initial, &visible).in_frustum, 8);
}

TEST(TipCameraVisibilityTest, TheArmHidesWhatIsBehindItself) {
  // A two-section arm whose second section curls back across the view of a
  // cube lying beside the first section: the arm, not the target, occludes.
  Scene scene = CameraScene();
  scene.arm.sections = {{0.01, 0.1, 0.3, 10.0, -M_PI, M_PI},
                        {0.03, 0.05, 0.6, 30.0, -M_PI, M_PI}};
  // Section 2 bends by π (a half circle of radius 0.05): the camera at the tip
  // looks back along −z, toward the arm's own base.
  scene.initial = {{0.3, 0.0, 0.0}, {M_PI * 0.05, 20.0, 0.0}};
  scene.target.mesh_W = Cube(Eigen::Vector3d(0.1, 0, 0.05), 0.005);
  TipCameraVisibility camera(scene);
  const Eigen::Isometry3d X_WC = camera.CameraPose(scene.initial);
  ASSERT_TRUE(X_WC.translation().isApprox(Eigen::Vector3d(0.1, 0, 0.3), 1e-9));
  ASSERT_TRUE(X_WC.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
  std::vector<std::uint8_t> visible(8, 0);
  VisibilityObservation seen = camera.Observe(scene.initial, &visible);
  EXPECT_EQ(seen.in_frustum, 8);
  EXPECT_GT(seen.seen, 0);  // Clear view down to the cube.
  // Now a thick first section stands in the line of sight.
  Scene blocked = scene;
  blocked.arm.sections = {{0.06, 0.1, 0.3, 10.0, -M_PI, M_PI},
                          {0.01, 0.05, 0.6, 30.0, -M_PI, M_PI}};
  blocked.initial = {{0.3, 0.0, 0.0}, {M_PI * 0.05, 20.0, 0.0}};
  blocked.target.mesh_W = Cube(Eigen::Vector3d(0.02, 0, 0.05), 0.002);
  // The camera at (0.1, 0, 0.3) looks toward (0.02, 0, 0.05); the first
  // section (radius 6 cm around the z axis up to z = 0.3) is in the way.
  TipCameraVisibility blocked_camera(blocked);
  std::vector<std::uint8_t> hidden(8, 0);
  seen = blocked_camera.Observe(blocked.initial, &hidden);
  EXPECT_EQ(seen.in_frustum, 8);
  EXPECT_EQ(seen.seen, 0);
}

TEST(TipCameraVisibilityTest, AMovedBaseMovesTheCamera) {
  // The cube lies beside the camera's path: seen only from far enough back.
  Scene scene = CameraScene();
  scene.target.mesh_W = Cube(Eigen::Vector3d(0.08, 0, 0.12), 0.01);
  TipCameraVisibility camera(scene);
  std::vector<std::uint8_t> visible(8, 0);
  EXPECT_EQ(camera.Observe(scene.initial, &visible).in_frustum, 0);
  Eigen::Isometry3d X_WBase = scene.arm.X_WBase;
  X_WBase.translation().z() -= 0.2;  // Camera at z = -0.1.
  const VisibilityObservation seen =
      camera.ObserveWithBase(X_WBase, scene.initial, &visible);
  EXPECT_EQ(seen.in_frustum, 8);
  // Two faces turn toward it, the near (z = 0.11) and the inner (x = 0.07)
  // one: 4 + 4 − 2 shared corners.
  EXPECT_EQ(seen.seen, 6);
}

TEST(TipCameraVisibilityTest, BadInputIsRejected) {
  Scene scene = CameraScene();
  scene.camera.present = false;
  EXPECT_THROW(TipCameraVisibility{scene}, std::invalid_argument);
  scene = CameraScene();
  TipCameraVisibility camera(scene);
  std::vector<std::uint8_t> wrong(3, 0);
  EXPECT_THROW(camera.Observe(scene.initial, &wrong), std::invalid_argument);
  EXPECT_THROW(camera.Observe(scene.initial, nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception
