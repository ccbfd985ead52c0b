#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::perception {

/// One depth (and optional colour) frame of the tip camera, with where the
/// camera was.
struct SensorFrame {
  int width = 0;
  int height = 0;
  std::vector<float> depth;               ///< 32FC1, metres; NaN where unknown.
  std::vector<std::uint8_t> rgb;          ///< rgb8, or empty.
  double fx = 0, fy = 0, cx = 0, cy = 0;  ///< Pinhole intrinsics.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< Camera in W.
  planner::Configuration arm;  ///< The arm when the frame was taken.
  std::int64_t stamp_ns = 0;
};

/// A perception method: sensor frames and arm state in, the partial mesh of
/// the target (with per-vertex visibility and observation counts) and any
/// obstacle geometry out. Implementations are found by name through
/// PerceptionPluginRegistry; every one passes the conformance suite in
/// perception/test/perception_plugin_conformance_test.cc.
class PerceptionPlugin {
 public:
  virtual ~PerceptionPlugin() = default;

  /// The name it is registered under.
  virtual std::string name() const = 0;

  /// Starts over on a scene (what is known before any frame).
  virtual void Reset(const planner::Scene& scene) = 0;

  /// Takes one frame; returns true when the mesh or its visibility changed.
  /// Throws std::invalid_argument on a malformed frame (sizes that do not
  /// match, non-positive focal lengths), leaving its state as it was.
  virtual bool OnFrame(const SensorFrame& frame) = 0;

  /// The partial mesh in W; visible flags say what has been seen.
  virtual const planner::TriangleMesh& mesh() const = 0;
  /// Frames that saw each vertex (same size as mesh().vertices).
  virtual const std::vector<std::uint32_t>& observations() const = 0;
  /// True when every frame must bring its colour image (rgb8): the plugin
  /// refuses a frame without one. A host then pairs each depth image with
  /// the colour image of its stamp before handing the frame over.
  virtual bool uses_color() const { return false; }
};

/// Finds perception plugins by name.
class PerceptionPluginRegistry {
 public:
  using Factory = std::function<std::unique_ptr<PerceptionPlugin>()>;
  /// Registers a factory; false when the name is taken.
  static bool Register(const std::string& name, Factory factory);
  /// A new plugin, or nullptr for an unknown name.
  static std::unique_ptr<PerceptionPlugin> Create(const std::string& name);
  /// Every registered name, sorted.
  static std::vector<std::string> Names();
};

/// Throws std::invalid_argument when the frame is malformed.
void ValidateFrame(const SensorFrame& frame);

}  // namespace tendril::perception
