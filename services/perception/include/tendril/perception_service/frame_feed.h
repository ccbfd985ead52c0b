#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "tendril/model/scene.h"
#include "tendril/msg/Arm.h"
#include "tendril/perception/frame_assembler.h"
#include "tendril/perception/perception_plugin.h"

namespace tendril::perception_service {

/// The perception service's handling of its inputs with no middleware: arm
/// states, camera info, colour and depth images as messages, put together
/// by a FrameAssembler and folded into a perception plugin. A plugin that
/// uses colour (PerceptionPlugin::uses_color) gets each depth image with
/// the colour image of the same stamp (the simulator and a real RGB-D
/// camera stamp both with the exposure). tendril-perception
/// feeds it from DDS; lockstep replay (`tendril-cli replay`) feeds it from
/// a recording, so both fold frames the same way.
class FrameFeed {
 public:
  /// How far from a frame's stamp the arm state it is placed with may be:
  /// 3 ms, over half the period of the 200 Hz arm state (the simulator
  /// stamps a frame with the very state it rendered: 0).
  static constexpr std::int64_t kStateToleranceNs = 3'000'000;

  /// `scene` (its arm) and `plugin` must outlive the feed; the plugin is
  /// expected to be Reset on the scene already.
  FrameFeed(const planner::Scene& scene, perception::PerceptionPlugin* plugin,
            const perception::FrameAssemblerOptions& options = {},
            std::int64_t state_tolerance_ns = kStateToleranceNs);

  /// What to do now with a depth frame stamped `stamp_ns`.
  enum class Decision {
    kFold,  ///< Its arm state is final: fold it (OnDepth).
    kWait,  ///< No arm state stamped at or after it yet: a nearer one may
            ///< still come.
    kDrop,  ///< A state at or after it came, but none within the
            ///< tolerance: its own state never came, and never will.
    kDropNoColor,  ///< The plugin uses colour, and a colour image stamped
                   ///< after it came but not its own (lost, or never sent).
  };
  /// The rule that makes live perception and replay place every frame with
  /// the same arm state: a frame is folded only once a state stamped at or
  /// after it has arrived (states come in stamp order, so the nearest one
  /// of the whole stream is then among the kept ones) and the nearest kept
  /// state is within the tolerance of its stamp. Replay, which has every
  /// state, then picks the same one. A plugin that uses colour also waits
  /// for the colour image of the frame's stamp (colour images come in stamp
  /// order, so one stamped after it means its own will not come).
  Decision Decide(std::int64_t stamp_ns) const;

  /// Keeps an arm state for pairing with frames. Throws std::exception
  /// (services::CodecError or std::invalid_argument) naming what is wrong,
  /// keeping nothing.
  void OnArmState(const msg::ArmState& m);
  /// Takes the camera model of a CameraInfo. Throws std::invalid_argument
  /// naming what is wrong, keeping the previous model.
  void OnCameraInfo(const sensor_msgs::msg::CameraInfo& m);
  /// Keeps a colour image (rgb8, packed) for the depth image of its stamp,
  /// when the plugin uses colour (otherwise it is not needed and not kept).
  /// Throws std::invalid_argument (services::CodecError for a bad stamp)
  /// naming what is wrong, keeping nothing.
  void OnColor(const sensor_msgs::msg::Image& m);
  /// True once a depth image can be placed (camera info and an arm state).
  bool ready() const { return frames_.ready(); }
  /// Folds one depth image into the plugin, with the colour image of its
  /// stamp when the plugin uses colour (kept colour images up to its stamp
  /// are then let go). Throws std::exception naming the problem (not
  /// ready, not packed 32FC1, no arm state near its stamp, no colour image
  /// of its stamp or one of another size, a bad stamp), the plugin
  /// unchanged.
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
  std::int64_t state_tolerance_ns_;
  std::size_t history_;
  std::set<std::int64_t>
      state_stamps_;  // Of the kept states, at most history_.
  // Colour images by stamp (at most kColorHistory), and the newest stamp
  // of one that came (−1 before the first).
  static constexpr std::size_t kColorHistory = 32;
  std::map<std::int64_t, std::vector<std::uint8_t>> colors_;
  std::int64_t newest_color_ns_ = -1;
};

}  // namespace tendril::perception_service
