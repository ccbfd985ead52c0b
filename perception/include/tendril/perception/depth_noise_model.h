#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

namespace tendril::perception {

/// Options of DepthNoiseModel; every field has a default.
struct DepthNoiseOptions {
  /// Depth noise: Gaussian along the optical axis with standard deviation
  /// depth_sigma + depth_sigma_per_metre · depth (1 mm + 0.3 %, about a
  /// short-range structured-light or active-stereo sensor).
  double depth_sigma = 0.001;
  double depth_sigma_per_metre = 0.003;
  /// Pose noise on the reported camera pose: Gaussian translation with this
  /// standard deviation per axis (metres) and a rotation about a Gaussian
  /// rotation vector with this standard deviation per axis (radians). Zero
  /// (the default) leaves poses as they are.
  double position_sigma = 0.0;
  double angle_sigma = 0.0;
  std::uint64_t seed = 1;
};

/// A seeded noise model for simulated tip-camera frames: adds
/// range-dependent Gaussian noise to depth images and, optionally, noise to
/// the camera pose the frame is reported with.
///
/// Deterministic: the same options (seed) and the same calls give the same
/// noise on every platform (the Gaussian draws are our own Box–Muller from
/// std::mt19937_64, not std::normal_distribution, whose algorithm the
/// standard leaves open).
class DepthNoiseModel {
 public:
  /// Throws std::invalid_argument when a sigma is negative or not finite.
  explicit DepthNoiseModel(const DepthNoiseOptions& options = {});

  /// Adds noise to every finite, positive depth (metres); NaN ("no
  /// measurement") stays NaN. A noisy depth that would fall to or below
  /// min_depth (the sensor never reports non-positive depth) is clamped to
  /// min_depth.
  void Apply(std::vector<float>* depth, float min_depth = 1e-4f);

  /// The standard deviation of the depth noise at `depth` metres.
  double Sigma(double depth) const {
    return options_.depth_sigma + options_.depth_sigma_per_metre * depth;
  }

  /// X_WC with pose noise applied (X_WC itself when both pose sigmas are 0).
  Eigen::Isometry3d PerturbPose(const Eigen::Isometry3d& X_WC);

  /// One standard normal draw.
  double Gaussian();

  const DepthNoiseOptions& options() const { return options_; }

 private:
  DepthNoiseOptions options_;
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace tendril::perception
