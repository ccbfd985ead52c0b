#include "tendril_plan/tip_camera_observer.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace tendril::tools {

TipCameraObserver::TipCameraObserver(const planner::Scene& scene,
                                     std::vector<std::uint8_t> initial_visible)
    : camera_(scene),
      X_WBase_(scene.arm.X_WBase),
      visible_(std::move(initial_visible)) {
  if (visible_.size() != scene.target.mesh_W.vertices.size()) {
    throw std::invalid_argument(
        "TipCameraObserver: initial visibility does not match the target");
  }
}

void TipCameraObserver::OnKnot(const planner::PlannedKnot& knot,
                               planner::TargetUpdate* update) {
  const auto t0 = std::chrono::steady_clock::now();
  const perception::VisibilityObservation seen =
      camera_.Observe(knot.C, &visible_);
  camera_time_s_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  ++num_observations_;
  if (seen.newly_visible > 0 || knot.index == 0) {
    update->has_visibility = true;
    update->visible = visible_;
  }
}

int TipCameraObserver::ObserveInsertion(const planner::Configuration& C0,
                                        double distance, double step) {
  const auto t0 = std::chrono::steady_clock::now();
  int seen = 0;
  const int steps = step > 0.0 ? static_cast<int>(distance / step) : 0;
  planner::ArmModel arm;
  arm.X_WBase = X_WBase_;
  for (int k = steps; k >= 0; --k) {
    const Eigen::Isometry3d X_WBase =
        planner::InsertedArm(arm, k * step).X_WBase;
    seen += camera_.ObserveWithBase(X_WBase, C0, &visible_).newly_visible;
    ++num_observations_;
  }
  camera_time_s_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  return seen;
}

int TipCameraObserver::num_visible() const {
  return static_cast<int>(std::count_if(visible_.begin(), visible_.end(),
                                        [](std::uint8_t v) { return v != 0; }));
}

}  // namespace tendril::tools
