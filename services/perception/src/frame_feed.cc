#include "tendril/perception_service/frame_feed.h"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tendril/services/codec.h"

namespace tendril::perception_service {

FrameFeed::FrameFeed(const planner::Scene& scene,
                     perception::PerceptionPlugin* plugin,
                     const perception::FrameAssemblerOptions& options,
                     std::int64_t state_tolerance_ns)
    : scene_(scene),
      plugin_(plugin),
      frames_(scene.arm, options),
      state_tolerance_ns_(state_tolerance_ns),
      history_(static_cast<std::size_t>(std::max(1, options.history))) {
  if (state_tolerance_ns < 0) {
    throw std::invalid_argument("the arm state tolerance is negative");
  }
}

void FrameFeed::OnArmState(const msg::ArmState& m) {
  const std::int64_t stamp = services::FromTimeMsg(m.header().stamp());
  frames_.OnArmState(stamp, services::FromMsg(m.measured(), scene_.arm),
                     m.insertion());
  newest_state_ns_ = std::max(newest_state_ns_, stamp);
  state_stamps_.insert(stamp);
  while (state_stamps_.size() > history_) {
    state_stamps_.erase(state_stamps_.begin());
  }
}

FrameFeed::Decision FrameFeed::Decide(std::int64_t stamp_ns) const {
  const auto after = state_stamps_.lower_bound(stamp_ns);
  if (after == state_stamps_.end()) return Decision::kWait;
  std::int64_t nearest = *after - stamp_ns;
  if (after != state_stamps_.begin()) {
    nearest = std::min(nearest, stamp_ns - *std::prev(after));
  }
  if (nearest > state_tolerance_ns_) return Decision::kDrop;
  if (plugin_->uses_color() && colors_.count(stamp_ns) == 0) {
    return newest_color_ns_ > stamp_ns ? Decision::kDropNoColor
                                       : Decision::kWait;
  }
  return Decision::kFold;
}

void FrameFeed::OnColor(const sensor_msgs::msg::Image& image) {
  if (!plugin_->uses_color()) return;
  if (image.encoding() != "rgb8" || image.step() != 3 * image.width() ||
      image.data().size() != size_t(image.step()) * image.height()) {
    throw std::invalid_argument("colour is not a packed rgb8 image");
  }
  const std::int64_t stamp = services::FromTimeMsg(image.header().stamp());
  colors_[stamp] = image.data();
  newest_color_ns_ = std::max(newest_color_ns_, stamp);
  while (colors_.size() > kColorHistory) colors_.erase(colors_.begin());
}

void FrameFeed::OnCameraInfo(const sensor_msgs::msg::CameraInfo& m) {
  frames_.OnCameraModel({static_cast<int>(m.width()),
                         static_cast<int>(m.height()), m.k()[0], m.k()[4],
                         m.k()[2], m.k()[5]});
}

void FrameFeed::OnDepth(const sensor_msgs::msg::Image& image) {
  if (!frames_.ready()) {
    throw std::invalid_argument("no camera info and arm state yet");
  }
  if (image.encoding() != "32FC1" || image.step() != 4 * image.width() ||
      image.data().size() != size_t(image.step()) * image.height()) {
    throw std::invalid_argument("depth is not a packed 32FC1 image");
  }
  std::vector<float> d(size_t(image.width()) * image.height());
  if (!d.empty()) std::memcpy(d.data(), image.data().data(), 4 * d.size());
  const std::int64_t stamp = services::FromTimeMsg(image.header().stamp());
  const bool color = plugin_->uses_color();
  const auto own_color = colors_.find(stamp);
  if (color && own_color == colors_.end()) {
    throw std::invalid_argument("no colour image stamped " +
                                std::to_string(stamp) + " ns came");
  }
  if (color && own_color->second.size() != 3 * d.size()) {
    throw std::invalid_argument("its colour image is not of its size");
  }
  perception::SensorFrame f =
      frames_.Assemble(stamp, image.width(), image.height(), std::move(d));
  if (color) {
    // Its own colour image goes into the frame, and the older ones with it
    // (their frames have come or will not).
    f.rgb = std::move(own_color->second);
    colors_.erase(colors_.begin(), std::next(own_color));
  }
  plugin_->OnFrame(f);
  ++folded_;
  newest_frame_ns_ = std::max(newest_frame_ns_, stamp);
}

}  // namespace tendril::perception_service
