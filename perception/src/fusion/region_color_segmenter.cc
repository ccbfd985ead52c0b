#include "tendril/perception/fusion/region_color_segmenter.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace tendril::perception::fusion {

RegionColorSegmenter::RegionColorSegmenter(
    const Eigen::AlignedBox3d& region_W,
    const std::optional<planner::HsvRange>& color)
    : region_W_(region_W), color_(color) {
  if (region_W.isEmpty() || !region_W.min().allFinite() ||
      !region_W.max().allFinite() || (region_W.sizes().array() <= 0).any()) {
    throw std::invalid_argument(
        "segmenter: the region box must have a positive, finite size");
  }
  if (color) {
    const planner::HsvRange& c = *color;
    const auto in = [](int x, int top) { return x >= 0 && x <= top; };
    if (!in(c.hue_min, 179) || !in(c.hue_max, 179) ||
        !in(c.saturation_min, 255) || !in(c.saturation_max, 255) ||
        !in(c.value_min, 255) || !in(c.value_max, 255) ||
        c.saturation_min > c.saturation_max || c.value_min > c.value_max) {
      throw std::invalid_argument(
          "segmenter: the colour range is outside OpenCV's HSV ranges");
    }
  }
}

void RegionColorSegmenter::Segment(const SegmenterInput& in,
                                   std::vector<std::uint8_t>* is_target) const {
  const PinholeCamera& cam = *in.camera;
  const size_t n = size_t(cam.width) * cam.height;
  is_target->assign(n, 0);
  cv::Mat color_ok;
  if (color_ && in.rgb != nullptr && in.rgb->size() == 3 * n) {
    const cv::Mat rgb(cam.height, cam.width, CV_8UC3,
                      const_cast<std::uint8_t*>(in.rgb->data()));
    cv::Mat hsv;
    cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
    const planner::HsvRange& c = *color_;
    if (c.hue_min <= c.hue_max) {
      cv::inRange(hsv, cv::Scalar(c.hue_min, c.saturation_min, c.value_min),
                  cv::Scalar(c.hue_max, c.saturation_max, c.value_max),
                  color_ok);
    } else {  // Wraps through 0: [hue_min, 179] or [0, hue_max].
      cv::Mat high, low;
      cv::inRange(hsv, cv::Scalar(c.hue_min, c.saturation_min, c.value_min),
                  cv::Scalar(179, c.saturation_max, c.value_max), high);
      cv::inRange(hsv, cv::Scalar(0, c.saturation_min, c.value_min),
                  cv::Scalar(c.hue_max, c.saturation_max, c.value_max), low);
      cv::bitwise_or(high, low, color_ok);
    }
  }
  const Eigen::Matrix3d R = cam.X_WC.linear();
  const Eigen::Vector3d t = cam.X_WC.translation();
  for (int v = 0; v < cam.height; ++v) {
    const std::uint8_t* ok_row = color_ok.empty() ? nullptr : color_ok.ptr(v);
    for (int u = 0; u < cam.width; ++u) {
      const size_t i = size_t(v) * cam.width + u;
      if (!(*in.usable)[i]) continue;
      if (ok_row != nullptr && ok_row[u] == 0) continue;
      const double z = (*in.depth)[i];
      const Eigen::Vector3d p_W = R * cam.BackProject(u, v, z) + t;
      (*is_target)[i] = region_W_.contains(p_W);
    }
  }
}

}  // namespace tendril::perception::fusion
