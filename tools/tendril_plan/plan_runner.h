#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::tools {

/// Where target visibility comes from while planning.
enum class VisibilityMode {
  kAll,        ///< Every vertex visible from the start.
  kTipCamera,  ///< Seen by the simulated tip camera at some knot so far.
};

/// One offline planning run of a loaded scene.
struct PlanRunRequest {
  std::optional<std::string> strategy;  ///< Overrides the scene's.
  std::optional<std::uint64_t> seed;    ///< Overrides the scene's.
  /// Default: tip camera when the scene has a camera block, else all.
  std::optional<VisibilityMode> visibility;
  bool progress = false;  ///< Progress lines on stderr.
  /// Tip camera only: C0 was reached by sliding the contracted arm in along
  /// its base axis over this distance (metres), the camera looking ahead
  /// every insertion_step on the way; 0 starts blind at C0.
  double insertion_distance = 0.3;
  double insertion_step = 0.01;
};

/// The plan and what the run measured around it.
struct PlanRun {
  planner::PlanResult result;
  std::string strategy;
  std::uint64_t seed = 1;
  VisibilityMode visibility = VisibilityMode::kAll;
  double camera_time_s = 0.0;  ///< Perception time (not planning time).
  int camera_observations = 0;
  int visible_vertices = 0;           ///< At the end.
  std::vector<std::uint8_t> visible;  ///< Per target vertex, at the end.
  int target_vertices = 0;
};

/// Plans `scene` as `request` says. Throws std::invalid_argument on an
/// unknown strategy or a tip-camera request for a scene without a camera.
PlanRun RunPlan(const planner::Scene& scene, const PlanRunRequest& request);

/// "all" or "tip-camera".
const char* VisibilityModeName(VisibilityMode mode);

}  // namespace tendril::tools
