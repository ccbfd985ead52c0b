#include "tendril/perception/frame_assembler.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "tendril/model/kinematics.h"

namespace tendril::perception {

FrameAssembler::FrameAssembler(const planner::ArmModel& arm,
                               const FrameAssemblerOptions& options)
    : arm_(arm), options_(options) {
  if (options.history <= 0 || !(options.max_stamp_gap_s > 0.0)) {
    throw std::invalid_argument(
        "frame assembler: history and stamp gap must be positive");
  }
}

void FrameAssembler::OnArmState(std::int64_t stamp_ns,
                                const planner::Configuration& C,
                                double insertion) {
  if (static_cast<int>(C.size()) != arm_.num_sections()) {
    throw std::invalid_argument("arm state with " + std::to_string(C.size()) +
                                " sections for an arm of " +
                                std::to_string(arm_.num_sections()));
  }
  for (const planner::SectionConfig& s : C) {
    if (!std::isfinite(s.length) || !std::isfinite(s.curvature) ||
        !std::isfinite(s.phi)) {
      throw std::invalid_argument("arm state is not finite");
    }
  }
  if (!std::isfinite(insertion) || insertion < 0.0) {
    throw std::invalid_argument("insertion " + std::to_string(insertion) +
                                " is not a finite distance >= 0");
  }
  history_.push_back({stamp_ns, C, insertion});
  while (static_cast<int>(history_.size()) > options_.history) {
    history_.pop_front();
  }
}

void FrameAssembler::OnCameraModel(const CameraModel& c) {
  if (c.width <= 0 || c.height <= 0) {
    throw std::invalid_argument("camera info of zero size");
  }
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.fx) ||
      !std::isfinite(c.fy)) {
    throw std::invalid_argument("camera info with no positive focal length");
  }
  if (!(c.cx >= 0.0 && c.cx <= c.width && c.cy >= 0.0 && c.cy <= c.height)) {
    throw std::invalid_argument(
        "camera info whose principal point lies "
        "outside its image");
  }
  camera_ = c;
}

SensorFrame FrameAssembler::Assemble(std::int64_t stamp_ns, int width,
                                     int height,
                                     std::vector<float> depth) const {
  if (!camera_) throw std::invalid_argument("no camera info yet");
  if (history_.empty()) throw std::invalid_argument("no arm state yet");
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("depth image of zero size");
  }
  if (width != camera_->width || height != camera_->height) {
    throw std::invalid_argument(
        "depth image of " + std::to_string(width) + "x" +
        std::to_string(height) + " but camera info for " +
        std::to_string(camera_->width) + "x" + std::to_string(camera_->height));
  }
  if (depth.size() != static_cast<size_t>(width) * height) {
    throw std::invalid_argument("depth image size does not match its data");
  }
  for (float d : depth) {
    if (std::isinf(d) || (!std::isnan(d) && d <= 0.0f)) {
      throw std::invalid_argument(
          "depth image holds an infinite or non-positive depth");
    }
  }
  const PastState* best = &history_.front();
  for (const PastState& s : history_) {
    if (std::llabs(s.stamp_ns - stamp_ns) <
        std::llabs(best->stamp_ns - stamp_ns)) {
      best = &s;
    }
  }
  const double gap_s = std::llabs(best->stamp_ns - stamp_ns) * 1e-9;
  if (gap_s > options_.max_stamp_gap_s) {
    throw std::invalid_argument(
        "no arm state within " + std::to_string(options_.max_stamp_gap_s) +
        " s of the frame (nearest " + std::to_string(gap_s) + " s away)");
  }
  SensorFrame f;
  f.width = width;
  f.height = height;
  f.depth = std::move(depth);
  f.fx = camera_->fx;
  f.fy = camera_->fy;
  f.cx = camera_->cx;
  f.cy = camera_->cy;
  f.arm = best->C;
  f.X_WC =
      planner::ComputeFrames(planner::InsertedArm(arm_, best->insertion), f.arm)
          .X_WF.back();
  f.stamp_ns = stamp_ns;
  return f;
}

}  // namespace tendril::perception
