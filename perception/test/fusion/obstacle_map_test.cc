#include "tendril/perception/fusion/obstacle_map.h"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>

namespace tendril::perception::fusion {
namespace {

// A wall x = 0.5, |y|, |z| <= 0.1, sampled every 2 mm.
std::vector<Eigen::Vector3f> Wall(float x = 0.5f) {
  std::vector<Eigen::Vector3f> pts;
  for (float y = -0.1f; y <= 0.1f; y += 0.002f) {
    for (float z = -0.1f; z <= 0.1f; z += 0.002f) pts.emplace_back(x, y, z);
  }
  return pts;
}

TEST(ObstacleMapTest, RaysClearFreeSpaceAndMarkTheWall) {
  ObstacleMap map;
  const int inserted = map.Insert(Wall(), Eigen::Vector3d::Zero());
  EXPECT_GT(inserted, 100);
  EXPECT_LT(inserted, int(Wall().size()));  // Thinned by the voxel grid.
  EXPECT_TRUE(map.IsOccupied({0.5, 0.0, 0.0}));
  EXPECT_TRUE(map.IsOccupied({0.5, 0.05, -0.05}));
  // Between the camera and the wall: free.
  EXPECT_TRUE(map.IsFree({0.25, 0.0, 0.0}));
  EXPECT_TRUE(map.IsFree({0.4, 0.04, 0.04}));
  // Behind the wall and beside the rays: unknown (neither).
  EXPECT_FALSE(map.IsOccupied({0.7, 0.0, 0.0}));
  EXPECT_FALSE(map.IsFree({0.7, 0.0, 0.0}));
  EXPECT_FALSE(map.IsFree({0.0, 0.5, 0.0}));
  for (const auto& c : map.OccupiedCenters()) {
    EXPECT_NEAR(c.x(), 0.5, map.options().resolution);
  }
}

TEST(ObstacleMapTest, MaxRangeCutsRaysAndMarksNothingBeyond) {
  ObstacleMapOptions options;
  options.max_range = 0.3;
  ObstacleMap map(options);
  map.Insert(Wall(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(map.OccupiedCenters().empty());
  EXPECT_TRUE(map.IsFree({0.2, 0.0, 0.0}));
  EXPECT_FALSE(map.IsFree({0.45, 0.0, 0.0}));
}

TEST(ObstacleMapTest, IsolatedSpeckleIsDropped) {
  ObstacleMap map;
  std::vector<Eigen::Vector3f> pts = Wall();
  pts.emplace_back(0.3f, 0.3f, 0.3f);  // A lone point far from the wall.
  map.Insert(pts, Eigen::Vector3d::Zero());
  EXPECT_FALSE(map.IsOccupied({0.3, 0.3, 0.3}));
  EXPECT_TRUE(map.IsOccupied({0.5, 0.0, 0.0}));
}

// A frame whose whole clutter is a speck or two (an arm pixel just beyond
// the self-filter's padding, say) marks nothing: the filter's rule holds for
// clouds too small for PCL's search tree as well.
TEST(ObstacleMapTest, AFrameOfLoneSpecksMarksNothing) {
  for (const std::vector<Eigen::Vector3f>& pts :
       {std::vector<Eigen::Vector3f>{{0.3f, 0.0f, 0.0f}},
        std::vector<Eigen::Vector3f>{{0.3f, 0.0f, 0.0f}, {0.3f, 0.1f, 0.0f}}}) {
    ObstacleMap map;
    EXPECT_EQ(map.Insert(pts, Eigen::Vector3d::Zero()), 0);
    EXPECT_TRUE(map.OccupiedCenters().empty());
  }
  // Three points within the radius of each other are a surface, not speckle.
  ObstacleMap map;
  EXPECT_EQ(map.Insert({{0.31f, 0.001f, 0.001f},
                        {0.31f, 0.011f, 0.001f},
                        {0.31f, 0.001f, 0.011f}},
                       Eigen::Vector3d::Zero()),
            3);
  EXPECT_TRUE(map.IsOccupied({0.31, 0.005, 0.005}));
}

TEST(ObstacleMapTest, BinaryDataRoundTrips) {
  ObstacleMap map;
  map.Insert(Wall(), Eigen::Vector3d::Zero());
  const std::string data = map.BinaryData();
  ASSERT_FALSE(data.empty());
  octomap::OcTree copy(map.options().resolution);
  std::istringstream in(data);
  ASSERT_TRUE(copy.readBinaryData(in));
  EXPECT_EQ(copy.getNumLeafNodes(), map.tree().getNumLeafNodes());
  const auto* node = copy.search(0.5, 0.0, 0.0);
  ASSERT_NE(node, nullptr);
  EXPECT_TRUE(copy.isNodeOccupied(node));
}

TEST(ObstacleMapTest, RefusesBadOptions) {
  ObstacleMapOptions bad;
  bad.resolution = 0;
  EXPECT_THROW(ObstacleMap{bad}, std::invalid_argument);
  bad = {};
  bad.max_range = -1;
  EXPECT_THROW(ObstacleMap{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception::fusion
