#include "tendril/viz/plan_image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tendril/model/io/scene_loader.h"

namespace tendril::viz {
namespace {

const std::string kScene =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/teapot_u.yaml";

struct Hues {
  int bluish = 0;   // Light blue: the unseen colour (blue over twice red).
  int reddish = 0;  // The target's colour (red over twice blue).
};

// Counts the image's pixels of the two hues; shading scales a colour's
// channels together, so their ratio tells them apart (the obstacles'
// edges, blue 1.7 x red, count as neither).
Hues CountHues(const std::string& png) {
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty()) << png;
  Hues h;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);  // BGR
      if (p[0] > 60 && p[0] > 2 * p[2]) ++h.bluish;
      if (p[2] > 60 && p[2] > 2 * p[0]) ++h.reddish;
    }
  }
  return h;
}

class PlanImageTest : public ::testing::Test {
 protected:
  std::string Png(const std::string& name) const {
    return (std::filesystem::temp_directory_path() /
            ("tendril_plan_image_test_" + name + ".png"))
        .string();
  }
};

// The planner service draws a task scene's plan on the mesh perception
// fused: what was observed in the target's colour, what is still unseen
// (solid for the planner) in light blue, so a user sees which is which.
TEST_F(PlanImageTest, APerceivedTargetShowsObservedAndUnseenApart) {
  planner::Scene scene = planner::LoadScene(kScene);
  planner::TriangleMesh& mesh = scene.target.mesh_W;
  mesh.visible.assign(mesh.vertices.size(), 0);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    mesh.visible[v] = mesh.vertices[v].x() > 0.0;  // The +x half observed.
  }
  const planner::PlanResult none;  // No knots: the target and obstacles.
  const std::string known = Png("known");
  WritePlanImage(scene, none, known);
  const Hues k = CountHues(known);
  EXPECT_GT(k.reddish, 2000);
  EXPECT_EQ(k.bluish, 0);  // A known target is drawn whole in its colour.

  scene.target.unknown = planner::UnknownTarget{};
  const std::string perceived = Png("perceived");
  WritePlanImage(scene, none, perceived);
  const Hues p = CountHues(perceived);
  EXPECT_GT(p.bluish, 1000);
  EXPECT_GT(p.reddish, 1000);
  // Half the teapot each way, in both views.
  EXPECT_LT(p.reddish, k.reddish);
  EXPECT_GT(p.reddish + p.bluish, k.reddish / 2);

  mesh.visible.assign(mesh.vertices.size(), 1);  // Everything observed.
  WritePlanImage(scene, none, perceived);
  EXPECT_EQ(CountHues(perceived).bluish, 0);
  std::filesystem::remove(known);
  std::filesystem::remove(perceived);
}

TEST_F(PlanImageTest, AnUnwritablePathIsAnErrorNamingIt) {
  const planner::Scene scene = planner::LoadScene(kScene);
  try {
    WritePlanImage(scene, {}, "/nonexistent_dir/plan.png");
    FAIL() << "wrote to a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/plan.png"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tendril::viz
