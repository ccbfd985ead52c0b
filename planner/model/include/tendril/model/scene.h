#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/step_sizes.h"
#include "tendril/model/triangle_mesh.h"
#include "tendril/model/vertex_strategy.h"

namespace tendril::planner {

/// An OpenCV HSV range (H 0-179, S and V 0-255, bounds inclusive); a hue
/// range whose min is larger than its max wraps through 0 (e.g. [170, 10]).
struct HsvRange {
  int hue_min = 0, hue_max = 179;
  int saturation_min = 0, saturation_max = 255;
  int value_min = 0, value_max = 255;
};

/// What a task scene tells of a target whose mesh is unknown
/// (scene-format.md, "Unknown targets").
struct UnknownTarget {
  /// An axis-aligned box in W that holds the whole target (positive size).
  Eigen::AlignedBox3d region_W;
  /// The target's colour in the tip camera's rgb8 image, when given.
  std::optional<HsvRange> color;
};

/// The object to grasp: its triangles in W, or (task scene) only the region
/// that holds it.
struct Target {
  std::string name;
  std::string mesh_path;  ///< The resolved file the mesh came from.
  TriangleMesh mesh_W;    ///< Scaled and posed into W; empty when unknown.
  /// Set in a task scene (`unknown` instead of `mesh`); mesh_W is then empty.
  std::optional<UnknownTarget> unknown;
  /// Render colour, rgb in [0, 1] (scene `color`; default 0.80, 0.25, 0.10).
  Eigen::Vector3d color = Eigen::Vector3d(0.80, 0.25, 0.10);
};

/// One obstacle: a box, a cylinder, or a mesh, posed in W.
struct Obstacle {
  enum class Shape { kBox, kCylinder, kMesh };
  std::string name;
  Shape shape = Shape::kBox;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  ///< Full extents.
  double cylinder_radius = 0.0;  ///< Axis along the local z axis.
  double cylinder_length = 0.0;
  TriangleMesh mesh_W;  ///< For kMesh: scaled and posed into W.
  /// Render colour, rgb in [0, 1] (scene `color`; default 0.60 grey).
  Eigen::Vector3d color = Eigen::Vector3d(0.60, 0.60, 0.60);
};

/// Contact parameters (scene `contact` block).
struct ContactParams {
  double distance = 0.004;               ///< d_contact.
  double friction = 0.5;                 ///< Coulomb μ.
  double penetration_tolerance = 0.001;  ///< Allowed press into the target.
};

/// Planner parameters (scene `planner` block); every field has a default.
struct PlannerParams {
  VertexStrategy strategy = VertexStrategy::kNearest;
  std::uint64_t seed = 1;
  StepSizes step;
  int repair_tries = 8;
};

/// The tip camera (scene `camera` block), at F_n looking along +z.
struct CameraParams {
  bool present = false;  ///< False when the scene has no camera block.
  int width = 160;
  int height = 120;
  double fov_y = 1.0;
  double range_min = 0.02;
  double range_max = 1.5;
};

/// A loaded, validated scene (scene-format.md, `tendril-scene/1`).
struct Scene {
  std::string name;
  std::string source_path;  ///< The YAML file it was loaded from.
  ArmModel arm;
  Configuration initial;  ///< C0.
  Target target;
  std::vector<Obstacle> obstacles;
  ContactParams contact;
  PlannerParams planner;
  CameraParams camera;
};

}  // namespace tendril::planner
