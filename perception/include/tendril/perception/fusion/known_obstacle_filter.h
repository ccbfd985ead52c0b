#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <unordered_set>
#include <vector>

#include "tendril/model/scene.h"

namespace tendril::perception::fusion {

/// Tells which depth points the task scene's known obstacles already
/// explain: those within `margin` of a known box, cylinder or mesh. They are
/// kept out of the obstacle map, which then holds only what the task scene
/// does not model (the planner has the known fixtures exactly; a 1.5 cm
/// octree cell of a wall the arm runs beside would stand up to a cell in
/// front of it).
///
/// Boxes and cylinders are exact (distance to the solid ≤ margin). A mesh
/// obstacle is approximated by the cells (of size margin) that a triangle's
/// bounding box grown by margin overlaps, so a point up to 2√3·margin from
/// a triangle's bounding box may count as explained.
class KnownObstacleFilter {
 public:
  /// Throws std::invalid_argument when margin is negative or not finite.
  KnownObstacleFilter(const std::vector<planner::Obstacle>& obstacles,
                      double margin);

  /// True when p_W lies within the margin of a known obstacle.
  bool Explains(const Eigen::Vector3d& p_W) const;

  double margin() const { return margin_; }
  bool empty() const { return primitives_.empty() && mesh_cells_.empty(); }

 private:
  struct Primitive {
    bool box = true;
    Eigen::Isometry3d X_OW;  // World to the obstacle's frame.
    Eigen::Vector3d half;    // Box half extents.
    double radius = 0.0;     // Cylinder (axis along local z).
    double half_length = 0.0;
    Eigen::AlignedBox3d bounds_W;  // Grown by the margin.
  };
  std::uint64_t CellKey(const Eigen::Vector3d& p_W) const;

  double margin_;
  std::vector<Primitive> primitives_;
  double cell_ = 0.0;
  std::unordered_set<std::uint64_t> mesh_cells_;
};

}  // namespace tendril::perception::fusion
