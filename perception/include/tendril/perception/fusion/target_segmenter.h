#pragma once

#include <cstdint>
#include <vector>

#include "tendril/perception/fusion/depth_view.h"

namespace tendril::perception::fusion {

/// One frame as a segmenter sees it: the camera, depth (metres, NaN where
/// unknown), rgb8 (or empty), and which pixels are usable (not the arm, with
/// a finite depth).
struct SegmenterInput {
  const PinholeCamera* camera = nullptr;
  const std::vector<float>* depth = nullptr;
  const std::vector<std::uint8_t>* rgb = nullptr;
  const std::vector<std::uint8_t>* usable = nullptr;
};

/// Decides which usable pixels are the target. Kept small so that a learned
/// segmenter can replace the geometric one.
class TargetSegmenter {
 public:
  virtual ~TargetSegmenter() = default;
  /// Sets (*is_target)[i] to 1 for target pixels, 0 otherwise; only usable
  /// pixels may be 1. Resizes *is_target to the image.
  virtual void Segment(const SegmenterInput& input,
                       std::vector<std::uint8_t>* is_target) const = 0;
  /// True when it decides by colour, so that a frame without its colour
  /// image cannot be segmented as asked (FusionPerception refuses it).
  virtual bool needs_color() const { return false; }
};

}  // namespace tendril::perception::fusion
