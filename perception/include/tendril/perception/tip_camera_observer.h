#pragma once

#include <cstdint>
#include <vector>

#include "tendril/perception/tip_camera_visibility.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::perception {

/// A KnotObserver that simulates the tip camera: after every knot it marks
/// the target vertices the camera sees and hands the flags to the planner.
///
/// Visibility only grows: a vertex seen at any knot so far stays visible.
/// Time spent here is perception, kept apart from planning time.
class TipCameraObserver : public planner::KnotObserver {
 public:
  /// Starts from `initial_visible` (usually all zero) for the scene's target.
  ///
  /// Throws as TipCameraVisibility's constructor does, and
  /// std::invalid_argument when initial_visible does not match the target.
  TipCameraObserver(const planner::Scene& scene,
                    std::vector<std::uint8_t> initial_visible);

  void OnKnot(const planner::PlannedKnot& knot,
              planner::TargetUpdate* update) override;

  /// Current flags, one per target vertex.
  const std::vector<std::uint8_t>& visible() const { return visible_; }
  int num_visible() const;
  /// Seconds spent simulating the camera.
  double camera_time_s() const { return camera_time_s_; }
  int num_observations() const { return num_observations_; }

 private:
  TipCameraVisibility camera_;
  std::vector<std::uint8_t> visible_;
  double camera_time_s_ = 0.0;
  int num_observations_ = 0;
};

}  // namespace tendril::perception
