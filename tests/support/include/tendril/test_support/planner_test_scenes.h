#pragma once

// Small hand-built scenes for the planner's unit tests.

#include <cmath>
#include <string>

#include "tendril/model/io/world_export.h"
#include "tendril/model/scene.h"

namespace tendril::planner::testing {

inline Obstacle BoxAt(const std::string& name, const Eigen::Vector3d& lo,
                      const Eigen::Vector3d& hi) {
  Obstacle box;
  box.name = name;
  box.shape = Obstacle::Shape::kBox;
  box.box_size = hi - lo;
  box.X_WO.translation() = 0.5 * (lo + hi);
  return box;
}

// An arm at the world origin pointing along +z, bending toward +x when φ = 0,
// with sections of radius w and generous limits; the target is a box mesh.
inline Scene ArmScene(int sections, double w, const Eigen::Vector3d& target_lo,
                      const Eigen::Vector3d& target_hi) {
  Scene scene;
  scene.name = "unit";
  for (int k = 0; k < sections; ++k) {
    scene.arm.sections.push_back({w, 0.05, 0.4, 30.0, -M_PI, M_PI});
    scene.initial.push_back({0.1, 0.0, 0.0});
  }
  scene.target.name = "box";
  scene.target.mesh_W = ObstacleMesh(BoxAt("target", target_lo, target_hi));
  scene.target.mesh_W.SetAllVisible();
  return scene;
}

}  // namespace tendril::planner::testing
