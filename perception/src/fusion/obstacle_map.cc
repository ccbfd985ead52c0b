#include "tendril/perception/fusion/obstacle_map.h"

#include <octomap/OcTree.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tendril::perception::fusion {

ObstacleMap::ObstacleMap(const ObstacleMapOptions& options)
    : options_(options) {
  if (!(options.resolution > 0) || !std::isfinite(options.resolution)) {
    throw std::invalid_argument("obstacle map: resolution must be positive");
  }
  if (!(options.max_range > 0) || !(options.downsample >= 0) ||
      options.outlier_min_neighbors < 0 || !(options.outlier_radius > 0)) {
    throw std::invalid_argument("obstacle map: an option is out of range");
  }
  tree_ = std::make_unique<octomap::OcTree>(options.resolution);
}

ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

int ObstacleMap::Insert(const std::vector<Eigen::Vector3f>& points_W,
                        const Eigen::Vector3d& origin_W) {
  if (points_W.empty()) return 0;
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points_W.size());
  for (const auto& p : points_W) cloud->emplace_back(p.x(), p.y(), p.z());
  if (options_.downsample > 0) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setInputCloud(cloud);
    const float leaf = float(options_.downsample);
    grid.setLeafSize(leaf, leaf, leaf);
    auto thinned = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    grid.filter(*thinned);
    cloud = thinned;
  }
  if (options_.outlier_min_neighbors > 0 &&
      cloud->size() <= size_t(options_.outlier_min_neighbors)) {
    // Every point has fewer neighbours than required: all are speckle (PCL's
    // filter is not asked, it needs a search tree of two points or more).
    return 0;
  }
  if (options_.outlier_min_neighbors > 0) {
    pcl::RadiusOutlierRemoval<pcl::PointXYZ> outliers;
    outliers.setInputCloud(cloud);
    outliers.setRadiusSearch(options_.outlier_radius);
    outliers.setMinNeighborsInRadius(options_.outlier_min_neighbors);
    auto kept = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    outliers.filter(*kept);
    cloud = kept;
  }
  octomap::Pointcloud scan;
  scan.reserve(cloud->size());
  for (const auto& p : *cloud) scan.push_back(p.x, p.y, p.z);
  const octomap::point3d origin(float(origin_W.x()), float(origin_W.y()),
                                float(origin_W.z()));
  tree_->insertPointCloud(scan, origin, options_.max_range,
                          /*lazy_eval=*/false, /*discretize=*/true);
  return int(scan.size());
}

void ObstacleMap::Clear() { tree_->clear(); }

std::string ObstacleMap::BinaryData() const {
  std::ostringstream out(std::ios::binary);
  tree_->writeBinaryData(out);
  return out.str();
}

std::vector<Eigen::Vector3d> ObstacleMap::OccupiedCenters() const {
  std::vector<Eigen::Vector3d> out;
  for (auto it = tree_->begin_leafs(); it != tree_->end_leafs(); ++it) {
    if (tree_->isNodeOccupied(*it)) {
      out.emplace_back(it.getX(), it.getY(), it.getZ());
    }
  }
  return out;
}

bool ObstacleMap::IsOccupied(const Eigen::Vector3d& p_W) const {
  const octomap::OcTreeNode* node = tree_->search(p_W.x(), p_W.y(), p_W.z());
  return node != nullptr && tree_->isNodeOccupied(node);
}

bool ObstacleMap::IsFree(const Eigen::Vector3d& p_W) const {
  const octomap::OcTreeNode* node = tree_->search(p_W.x(), p_W.y(), p_W.z());
  return node != nullptr && !tree_->isNodeOccupied(node);
}

}  // namespace tendril::perception::fusion
