#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"

namespace tendril::perception {

/// One rendered frame of the tip camera.
struct CameraFrame {
  int width = 0;
  int height = 0;
  /// rgb8, row-major, 3 bytes a pixel: the target and each obstacle in its
  /// scene colour (scene-format.md, "Colours"), the arm green, shaded by the
  /// surface's slope to the ray; black where nothing is hit within range.
  std::vector<std::uint8_t> rgb;
  /// 32FC1 depth in metres along the optical axis; NaN where nothing is hit
  /// within range.
  std::vector<float> depth;
  /// Per pixel: 1 when the target is what the ray hit.
  std::vector<std::uint8_t> is_target;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  ///< The camera.
};

/// The tip camera's pinhole intrinsics (square pixels, centred).
struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
};

/// Renders the tip camera's colour and depth images by CPU ray casting
/// (Embree) against the target, the obstacles and the arm itself.
///
/// The camera frame is the tip frame F_n: it looks along +z; image columns
/// grow along its +x and rows along its +y (the ROS optical-frame
/// convention with F_n as the optical frame). The camera looks out of the
/// arm's round tip end: the arm is seen from just beyond it, and a pixel
/// whose ray meets the world inside the tip's ball (a surface the tip
/// touches or presses into) has no return, as a covered lens, rather than
/// the solid's far inner faces.
class TipCameraRenderer {
 public:
  /// Throws std::invalid_argument when the scene has no usable camera block,
  /// std::runtime_error when Embree fails.
  explicit TipCameraRenderer(const planner::Scene& scene);
  ~TipCameraRenderer();
  TipCameraRenderer(const TipCameraRenderer&) = delete;
  TipCameraRenderer& operator=(const TipCameraRenderer&) = delete;

  /// Renders the view with the arm at C, its base moved back along the
  /// base's z axis by `insertion` metres (the arm sliding in; 0 at the
  /// scene's base pose). Throws std::invalid_argument when C does not fit
  /// the arm.
  CameraFrame Render(const planner::Configuration& C,
                     double insertion = 0.0) const;

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraIntrinsics intrinsics_;
};

}  // namespace tendril::perception
