#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace tendril::perception::fusion {

/// A pinhole depth camera: image size, intrinsics and pose X_WC. Pixel (u, v)
/// covers [u, u+1) x [v, v+1); its ray passes through its centre, as the tip
/// camera renderer's does. Depth is along the optical axis (+z of C).
struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();

  /// p_C of pixel (u, v) at depth z (the pixel centre's ray).
  Eigen::Vector3d BackProject(int u, int v, double z) const {
    return Eigen::Vector3d(z * (u + 0.5 - cx) / fx, z * (v + 0.5 - cy) / fy, z);
  }
  /// The pixel index (row-major) that p_C projects into, or -1 when it is
  /// behind the camera or outside the image.
  int PixelOf(const Eigen::Vector3d& p_C) const {
    if (!(p_C.z() > 0)) return -1;
    const double u = fx * p_C.x() / p_C.z() + cx;
    const double v = fy * p_C.y() / p_C.z() + cy;
    if (!(u >= 0 && v >= 0 && u < width && v < height)) return -1;
    return int(v) * width + int(u);
  }
};

/// What a pixel of a fused frame is, after self-filtering and segmentation.
enum class PixelLabel : std::uint8_t {
  kInvalid = 0,  ///< No depth, or it sees the arm: carries no evidence.
  kTarget = 1,   ///< A measured point of the target's surface.
  kOther = 2,    ///< Clutter: free space in front of it, an obstacle at it.
};

}  // namespace tendril::perception::fusion
