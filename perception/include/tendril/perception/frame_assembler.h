#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "tendril/perception/perception_plugin.h"
#include "tendril/model/arm_model.h"

namespace tendril::perception {

/// Options of FrameAssembler; every field has a default.
struct FrameAssemblerOptions {
  /// Arm states kept for matching (at 200 Hz, 2 s).
  int history = 400;
  /// A frame whose stamp is farther than this from every kept arm state has
  /// no pose: it is refused.
  double max_stamp_gap_s = 0.1;
};

/// Pinhole intrinsics with the image size they belong to (CameraInfo).
struct CameraModel {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// Puts together what a perception plugin needs from separate streams: a
/// depth image, the newest camera model, and the arm state nearest the
/// frame's stamp (the camera pose follows from it by the kinematics, with
/// the insertion stage's remaining slide applied).
class FrameAssembler {
 public:
  /// Throws std::invalid_argument on a non-positive history or gap.
  FrameAssembler(const planner::ArmModel& arm,
                 const FrameAssemblerOptions& options = {});

  /// An arm state. Throws std::invalid_argument, keeping nothing, when it
  /// does not fit the arm, is not finite, or the insertion is not >= 0.
  void OnArmState(std::int64_t stamp_ns, const planner::Configuration& C,
                  double insertion);
  /// A camera model. Throws std::invalid_argument, keeping the previous
  /// one, on a zero size or a non-positive or non-finite focal length or a
  /// principal point outside the image.
  void OnCameraModel(const CameraModel& camera);
  /// True when a frame could be assembled now (a camera model and at least
  /// one arm state).
  bool ready() const { return camera_.has_value() && !history_.empty(); }

  /// The frame of a 32FC1 depth image (row-major, width × height floats).
  /// NaN marks a pixel with no return and is kept. Throws
  /// std::invalid_argument naming the problem: not ready; a zero size or
  /// one unlike the camera model's; an infinite or non-positive depth; no
  /// arm state within max_stamp_gap_s of the stamp.
  SensorFrame Assemble(std::int64_t stamp_ns, int width, int height,
                       std::vector<float> depth) const;

 private:
  struct PastState {
    std::int64_t stamp_ns;
    planner::Configuration C;
    double insertion;
  };
  planner::ArmModel arm_;
  FrameAssemblerOptions options_;
  std::deque<PastState> history_;
  std::optional<CameraModel> camera_;
};

}  // namespace tendril::perception
