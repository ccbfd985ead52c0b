#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/perception/fused_mesh_accuracy.h"
#include "tendril/planner/grasp_planner.h"
#if TENDRIL_HAVE_FUSION
#include "tendril_plan/fusion_observer.h"
#endif

namespace tendril::tools {

/// Where target visibility comes from while planning.
enum class VisibilityMode {
  kAll,        ///< Every vertex visible from the start.
  kTipCamera,  ///< Seen by the simulated tip camera at some knot so far.
  /// The target is unknown (a task scene): the tip camera is simulated from
  /// a world scene and fused (FusionObserver); the planner plans from the
  /// fused mesh and map. Visible = observed.
  kFusion,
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
  /// Fusion only: the world the camera is simulated from (the scene given
  /// to RunPlan is then the task scene), and the observer's options.
  const planner::Scene* world = nullptr;
  /// Fusion only: rebuild the whole checker on each new mesh
  /// (PlannerOptions::target_update_cell_size = 0), for comparison.
  bool full_rebuilds = false;
  /// Overrides PlannerOptions::explore_samples (0 turns the phase off).
  std::optional<int> explore_samples;
  /// Overrides PlannerOptions::regrasp_strategy, the second round of
  /// regrasps' strategy: farthest, nearest, random, or none (no second
  /// round). RunPlan throws std::invalid_argument on any other name.
  std::optional<std::string> regrasp_strategy;
  /// Overrides PlannerOptions::explore_bend_in_fits (false: an open tree
  /// does not grow on around the bend-in fits).
  std::optional<bool> explore_bend_in_fits;
  /// Overrides PlannerOptions::return_to_best_attempt (false: an open plan
  /// ends where its last attempt left the arm).
  std::optional<bool> return_to_best_attempt;
  /// Overrides PlannerOptions::touch_radius (0 turns touch off).
  std::optional<double> touch_radius;
#if TENDRIL_HAVE_FUSION
  FusionObserverOptions fusion;
#endif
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
  /// Fusion only: the fused mesh at the end (as the planner had it, visible
  /// = observed), its per-vertex observation counts, the obstacle map's
  /// occupied leaves, and where the perception time went.
  planner::TriangleMesh fused_mesh;
  /// The last mesh the planner was given (grown by the margin).
  planner::TriangleMesh planner_mesh;
  std::vector<std::uint32_t> fused_observations;
  std::vector<Eigen::Vector3d> occupied_cells_W;
  double render_time_s = 0.0;
  double fusion_time_s = 0.0;
  int mesh_updates = 0;
  int map_updates = 0;
  /// Fusion only: the observed vertices of the fused mesh at the end
  /// against the world's true target (within 3 mm; issue 9's acceptance):
  /// the plugin's merged mesh, dead vertices included, and fused_mesh (the
  /// live vertices the planner had).
  perception::FusedMeshAccuracy fused_accuracy;
  perception::FusedMeshAccuracy fused_accuracy_live;
};

/// Sets *strategy from a regrasp strategy name: farthest, nearest or
/// random, or none (no second round of regrasps). False, leaving it as it
/// was, for any other name.
bool ParseRegraspStrategy(const std::string& name,
                          std::optional<planner::VertexStrategy>* strategy);

/// Plans `scene` as `request` says. Throws std::invalid_argument on an
/// unknown strategy, a tip-camera request for a scene without a camera, or
/// a fusion request without a world, with a scene that is not a task scene
/// or a world that is not a world scene.
PlanRun RunPlan(const planner::Scene& scene, const PlanRunRequest& request);

/// How far back along the base axis a fused run's slide-in starts: at least
/// `distance`, in `step`s further until the tip starts 6 cm outside the
/// task's region box. Throws std::invalid_argument without a task scene or
/// a positive step.
double SlideInDistance(const planner::Scene& task, double distance,
                       double step);

/// "all", "tip-camera" or "fusion".
const char* VisibilityModeName(VisibilityMode mode);

}  // namespace tendril::tools
