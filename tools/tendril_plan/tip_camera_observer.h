#pragma once

#include <cstdint>
#include <vector>

#include "tendril/perception/tip_camera_visibility.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::tools {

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

  /// Looks along the way the contracted arm slid in to C0: the arm at C0
  /// moved back along its base's z axis by 0, step, 2·step, … up to
  /// `distance`. Returns the vertices newly seen.
  int ObserveInsertion(const planner::Configuration& C0, double distance,
                       double step);

  /// Current flags, one per target vertex.
  const std::vector<std::uint8_t>& visible() const { return visible_; }
  int num_visible() const;
  /// Seconds spent simulating the camera.
  double camera_time_s() const { return camera_time_s_; }
  int num_observations() const { return num_observations_; }

 private:
  perception::TipCameraVisibility camera_;
  Eigen::Isometry3d X_WBase_;
  std::vector<std::uint8_t> visible_;
  double camera_time_s_ = 0.0;
  int num_observations_ = 0;
};

}  // namespace tendril::tools
