#pragma once

#include <cstdint>

#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "tendril/model/scene.h"
#include "tendril/msg/Arm.h"
#include "tendril/perception/frame_assembler.h"
#include "tendril/perception/perception_plugin.h"

namespace tendril::perception_service {

/// The perception service's handling of its inputs with no middleware: arm
/// states, camera info and depth images as messages, put together by a
/// FrameAssembler and folded into a perception plugin. tendril-perception
/// feeds it from DDS; lockstep replay (`tendril-cli replay`) feeds it from
/// a recording, so both fold frames the same way.
class FrameFeed {
 public:
  /// `scene` (its arm) and `plugin` must outlive the feed; the plugin is
  /// expected to be Reset on the scene already.
  FrameFeed(const planner::Scene& scene, perception::PerceptionPlugin* plugin,
            const perception::FrameAssemblerOptions& options = {});

  /// Keeps an arm state for pairing with frames. Throws std::exception
  /// (services::CodecError or std::invalid_argument) naming what is wrong,
  /// keeping nothing.
  void OnArmState(const msg::ArmState& m);
  /// Takes the camera model of a CameraInfo. Throws std::invalid_argument
  /// naming what is wrong, keeping the previous model.
  void OnCameraInfo(const sensor_msgs::msg::CameraInfo& m);
  /// True once a depth image can be placed (camera info and an arm state).
  bool ready() const { return frames_.ready(); }
  /// Folds one depth image into the plugin. Throws std::exception naming
  /// the problem (not ready, not packed 32FC1, no arm state near its
  /// stamp, a bad stamp), the plugin unchanged.
  void OnDepth(const sensor_msgs::msg::Image& m);

  /// Depth frames folded in so far.
  std::uint32_t frames() const { return folded_; }
  /// The newest stamp of a folded frame, ns (0 before the first).
  std::int64_t newest_frame_ns() const { return newest_frame_ns_; }
  /// The newest stamp of a kept arm state, ns (−1 before the first).
  std::int64_t newest_state_ns() const { return newest_state_ns_; }
  /// The plugin frames are folded into.
  const perception::PerceptionPlugin& plugin() const { return *plugin_; }

 private:
  const planner::Scene& scene_;
  perception::PerceptionPlugin* plugin_;
  perception::FrameAssembler frames_;
  std::uint32_t folded_ = 0;
  std::int64_t newest_frame_ns_ = 0;
  std::int64_t newest_state_ns_ = -1;
};

}  // namespace tendril::perception_service
