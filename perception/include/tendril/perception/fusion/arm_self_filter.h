#pragma once

#include <cstdint>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/perception/fusion/depth_view.h"

namespace tendril::perception::fusion {

/// Options of ArmSelfFilter; every field has a default.
struct SelfFilterOptions {
  /// Added to every section's radius w_i: pixels this close to the arm's
  /// surface count as the arm (covers pose noise and depth noise).
  double padding = 0.005;
};

/// Removes the pixels that see the arm itself. The arm's solid — the union of
/// spheres of radius w_i swept along each section's backbone (the same solid
/// the tip camera renderer draws) — grown by the padding, is rendered on the
/// CPU by exact ray–sphere intersection (no GL) into a depth mask. The arm is
/// placed from the configuration and the kinematics relative to the tip frame
/// F_n, which is the camera frame, so the camera's pose in W does not matter.
class ArmSelfFilter {
 public:
  /// Throws std::invalid_argument when the padding is negative or not finite.
  explicit ArmSelfFilter(const planner::ArmModel& arm,
                         const SelfFilterOptions& options = {});

  /// Per pixel, the depth at which the pixel's ray enters the padded arm
  /// solid, +inf where it misses. Spheres holding the camera's origin (the
  /// tip the camera looks out of) are left out. Throws std::invalid_argument
  /// when C does not fit the arm.
  std::vector<float> RenderArmDepth(const PinholeCamera& camera,
                                    const planner::Configuration& C) const;
  /// The same into `out` (resized; its buffer is reused).
  void RenderArmDepth(const PinholeCamera& camera,
                      const planner::Configuration& C,
                      std::vector<float>* out) const;

  /// 1 where the measured depth sees the arm: the ray enters the padded arm
  /// at depth d_arm and the measurement lies at or beyond d_arm (something
  /// measured in front of the padded arm is not the arm). `depth` has one
  /// value per pixel.
  std::vector<std::uint8_t> Mask(const PinholeCamera& camera,
                                 const std::vector<float>& depth,
                                 const planner::Configuration& C) const;
  /// The same into `mask` (resized; its buffer is reused).
  void Mask(const PinholeCamera& camera, const std::vector<float>& depth,
            const planner::Configuration& C,
            std::vector<std::uint8_t>* mask) const;

  const SelfFilterOptions& options() const { return options_; }

 private:
  planner::ArmModel arm_;
  SelfFilterOptions options_;
};

}  // namespace tendril::perception::fusion
