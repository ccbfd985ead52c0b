#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"

namespace tendril::perception {

/// Options of the per-vertex visibility model of the tip camera.
struct TipCameraVisibilityOptions {
  /// Rays stop this far (metres) short of the vertex, so the surface the
  /// vertex lies on does not hide it.
  double surface_margin = 1e-4;
  /// Backbone pieces per radian of bending in the arm's occluder (plus one
  /// per section).
  double arm_pieces_per_radian = 5.0;
};

/// What one observation saw.
struct VisibilityObservation {
  int in_frustum = 0;     ///< Target vertices inside the view frustum.
  int seen = 0;           ///< Of those, vertices with a clear line of sight.
  int newly_visible = 0;  ///< Seen now and not visible before.
};

/// The tip camera as a per-vertex visibility oracle (simulated perception).
///
/// The camera sits at the tip frame F_n and looks along its +z axis, with the
/// scene camera's vertical field of view, aspect width/height and depth range
/// (depth along +z). A target vertex is seen when it lies in that frustum and
/// the segment from the camera to it meets neither the target, the
/// obstacles, nor the arm's solid (the arm's own round tip end, which the
/// camera looks out of, is skipped). This is one frustum test and one
/// occlusion ray per vertex, far cheaper than rendering pixels.
class TipCameraVisibility {
 public:
  /// Builds the ray-casting scene of the target and obstacles.
  ///
  /// Throws std::invalid_argument when the scene has no camera block or the
  /// camera parameters are not usable, std::runtime_error when Embree fails.
  explicit TipCameraVisibility(const planner::Scene& scene,
                               const TipCameraVisibilityOptions& options = {});
  ~TipCameraVisibility();
  TipCameraVisibility(const TipCameraVisibility&) = delete;
  TipCameraVisibility& operator=(const TipCameraVisibility&) = delete;

  /// X_WC: the camera pose at configuration C (the tip frame F_n).
  Eigen::Isometry3d CameraPose(const planner::Configuration& C) const;

  /// Sets visible[v] = 1 for every target vertex the camera sees with the arm
  /// at C; flags already set stay set.
  ///
  /// Throws std::invalid_argument when visible has the wrong size or C does
  /// not fit the arm.
  VisibilityObservation Observe(const planner::Configuration& C,
                                std::vector<std::uint8_t>* visible) const;

  /// As Observe, with the arm's base moved to X_WBase (e.g. while the
  /// contracted arm slides into the scene toward C0).
  VisibilityObservation ObserveWithBase(
      const Eigen::Isometry3d& X_WBase, const planner::Configuration& C,
      std::vector<std::uint8_t>* visible) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tendril::perception
