#pragma once

#include <Eigen/Geometry>
#include <optional>

#include "tendril/model/scene.h"
#include "tendril/perception/fusion/target_segmenter.h"

namespace tendril::perception::fusion {

/// The geometric segmenter: a pixel is the target when its back-projected
/// point lies in the task's region box and, when a colour range is given and
/// the frame has colour, its rgb8 value converted to HSV (OpenCV) lies in the
/// range (a hue range with min > max wraps through 0). Without colour in the
/// frame the region test alone decides (FusionPerception refuses such a
/// frame when a colour range is given: needs_color).
class RegionColorSegmenter : public TargetSegmenter {
 public:
  /// Throws std::invalid_argument when the region is empty or of zero size,
  /// or the colour range is outside OpenCV's HSV ranges.
  RegionColorSegmenter(const Eigen::AlignedBox3d& region_W,
                       const std::optional<planner::HsvRange>& color);

  void Segment(const SegmenterInput& input,
               std::vector<std::uint8_t>* is_target) const override;
  /// True when a colour range is given.
  bool needs_color() const override { return color_.has_value(); }

 private:
  Eigen::AlignedBox3d region_W_;
  std::optional<planner::HsvRange> color_;
};

}  // namespace tendril::perception::fusion
