#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace tendril::perception::fusion {

/// Options of ObstacleMap; every field has a default.
struct ObstacleMapOptions {
  double resolution = 0.015;  ///< Octree leaf size, metres (1–2 cm).
  double max_range = 1.0;     ///< Rays are cut here (free space only beyond).
  /// Points are thinned to one per leaf-sized cell (PCL VoxelGrid) before
  /// ray casting; 0 turns it off.
  double downsample = 0.0075;
  /// PCL RadiusOutlierRemoval: a point with fewer neighbours than this
  /// within outlier_radius is dropped (speckle); 0 turns it off.
  int outlier_min_neighbors = 2;
  double outlier_radius = 0.02;
};

/// The clutter map: every depth point that is neither the arm nor the target
/// goes into an octomap::OcTree by OcTree::insertPointCloud, which casts a
/// ray from the camera to each point (clearing the cells it passes, marking
/// the end cell occupied) and cuts rays at max_range.
///
/// Unknown space (never on a ray) is absent from the tree. octomap and
/// fcl::OcTree report it as neither free nor occupied and FCL's collision
/// test treats it as free; see docs/perception.md for how the planner is to
/// use that.
class ObstacleMap {
 public:
  /// Throws std::invalid_argument when an option is out of range.
  explicit ObstacleMap(const ObstacleMapOptions& options = {});
  ~ObstacleMap();
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;

  /// Filters the points (p_W), then inserts them with rays from origin_W.
  /// Returns the number of points inserted after filtering.
  int Insert(const std::vector<Eigen::Vector3f>& points_W,
             const Eigen::Vector3d& origin_W);

  /// Removes everything.
  void Clear();

  const octomap::OcTree& tree() const { return *tree_; }
  /// The tree in octomap's compact binary form (OcTree::writeBinaryData,
  /// the `data` of an octomap_msgs/Octomap with binary = true).
  std::string BinaryData() const;
  /// Centres of the occupied leaves, in W.
  std::vector<Eigen::Vector3d> OccupiedCenters() const;
  /// True when the leaf holding p_W is known and occupied.
  bool IsOccupied(const Eigen::Vector3d& p_W) const;
  /// True when the leaf holding p_W is known and free.
  bool IsFree(const Eigen::Vector3d& p_W) const;

  const ObstacleMapOptions& options() const { return options_; }

 private:
  ObstacleMapOptions options_;
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace tendril::perception::fusion
