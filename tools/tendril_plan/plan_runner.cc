#include "tendril_plan/plan_runner.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "tendril/model/kinematics.h"
#include "tendril_plan/tip_camera_observer.h"

namespace tendril::tools {
namespace {

// Prints progress on stderr at most every 0.2 s, and forwards knots to the
// camera observer when there is one.
class ProgressObserver : public planner::KnotObserver {
 public:
  ProgressObserver(planner::KnotObserver* inner, bool print)
      : inner_(inner), print_(print) {}

  void OnKnot(const planner::PlannedKnot& knot,
              planner::TargetUpdate* update) override {
    if (inner_ != nullptr) inner_->OnKnot(knot, update);
    checks_ += knot.collision_checks;
    if (!print_) return;
    const auto now = std::chrono::steady_clock::now();
    if (knot.index > 0 && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr,
                 "\rknots %5d  moved section %d  sections paused %d  contacts "
                 "%2zu  checks %7lld",
                 knot.index, knot.moved_section + 1, knot.sections_paused,
                 knot.contacts.size(), static_cast<long long>(checks_));
    std::fflush(stderr);
  }

 private:
  planner::KnotObserver* inner_;
  bool print_;
  long long checks_ = 0;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

const char* VisibilityModeName(VisibilityMode mode) {
  switch (mode) {
    case VisibilityMode::kAll:
      return "all";
    case VisibilityMode::kTipCamera:
      return "tip-camera";
    case VisibilityMode::kFusion:
      return "fusion";
  }
  return "unknown";
}

double SlideInDistance(const planner::Scene& task, double distance,
                       double step) {
  if (!task.target.unknown) {
    throw std::invalid_argument("SlideInDistance needs a task scene");
  }
  if (!(step > 0.0)) {
    throw std::invalid_argument("SlideInDistance needs a positive step");
  }
  // Unseen space is inside the fused mesh, and the camera, which looks
  // ahead of the tip, must have seen the space the arm occupies at C0 for
  // C0 to be free of it.
  constexpr double kClear = 0.06;
  const Eigen::Vector3d p_tip =
      planner::TipPoints(task.arm, task.initial).back();
  const Eigen::Vector3d axis_W = task.arm.X_WBase.linear().col(2);
  Eigen::AlignedBox3d grown = task.target.unknown->region_W;
  grown.min().array() -= kClear;
  grown.max().array() += kClear;
  while (grown.contains(p_tip - distance * axis_W) && distance < 2.0) {
    distance += step;
  }
  return distance;
}

namespace {

// The fusion run: the planner gets the task scene with the fused mesh as its
// target (after the slide-in frames) and the fused map as an obstacle.
PlanRun RunFused(const planner::Scene& task, const PlanRunRequest& request,
                 planner::PlannerOptions options, PlanRun run) {
#if !TENDRIL_HAVE_FUSION
  (void)task;
  (void)options;
  (void)run;
  throw std::invalid_argument(
      "this build has no fusion perception (needs PCL, OctoMap, OpenCV)");
#else
  if (request.world == nullptr) {
    throw std::invalid_argument("fusion needs a world scene to simulate");
  }
  FusionObserver observer(task, *request.world, request.fusion);
  if (request.insertion_distance > 0.0 && request.insertion_step > 0.0) {
    observer.ObserveInsertion(task.initial,
                              SlideInDistance(task, request.insertion_distance,
                                              request.insertion_step),
                              request.insertion_step);
  }
  planner::GraspProblem problem{task};
  problem.scene.target.mesh_W = observer.TakeMesh();
  if (problem.scene.target.mesh_W.triangles.empty()) {
    throw std::invalid_argument("fusion saw nothing of '" + task.name +
                                "' before planning");
  }
  // A contact counts only on an observed surface.
  options.feasibility.contacts_on_visible_only = true;
  if (request.full_rebuilds) options.target_update_cell_size = 0.0;
  // Unseen space is solid: a short tip section must be able to curl to look.
  options.probe_small_steps = true;
  ProgressObserver progress(&observer, request.progress);
  run.result = planner::PlanGrasp(problem, options, &progress);
  if (request.progress) std::fprintf(stderr, "\n");
  run.fused_mesh = observer.FusedMesh();
  run.planner_mesh = observer.delivered_mesh();
  run.fused_observations = observer.PlannerObservations();
  run.occupied_cells_W = observer.fusion().obstacle_map().OccupiedCenters();
  run.render_time_s = observer.render_time_s();
  run.fusion_time_s = observer.fusion_time_s();
  run.camera_time_s = run.render_time_s + run.fusion_time_s;
  run.camera_observations = observer.num_frames();
  run.mesh_updates = observer.num_mesh_updates();
  run.map_updates = observer.num_map_updates();
  run.target_vertices = run.fused_mesh.num_vertices();
  run.visible = run.fused_mesh.visible;
  run.visible_vertices = 0;
  for (std::uint8_t v : run.visible) run.visible_vertices += v != 0;
  // Judged against the world's target, which the planner never saw; both
  // the plugin's whole merged mesh (dead vertices included) and the live
  // mesh the planner had.
  run.fused_accuracy = perception::MeasureFusedMeshAccuracy(
      observer.fusion().mesh(), request.world->target.mesh_W);
  run.fused_accuracy_live = perception::MeasureFusedMeshAccuracy(
      run.fused_mesh, request.world->target.mesh_W);
  return run;
#endif
}

}  // namespace

bool ParseRegraspStrategy(const std::string& name,
                          std::optional<planner::VertexStrategy>* strategy) {
  if (name == "none") {
    strategy->reset();
    return true;
  }
  const auto s = planner::ParseVertexStrategy(name);
  if (s) *strategy = *s;
  return s.has_value();
}

PlanRun RunPlan(const planner::Scene& scene, const PlanRunRequest& request) {
  planner::GraspProblem problem{scene};
  planner::PlannerOptions options = planner::PlannerOptions::FromScene(scene);
  PlanRun run;
  if (request.strategy) {
    const auto s = planner::ParseVertexStrategy(*request.strategy);
    if (!s) {
      throw std::invalid_argument("unknown strategy '" + *request.strategy +
                                  "' (farthest, nearest or random)");
    }
    options.strategy = *s;
  }
  if (request.seed) options.seed = *request.seed;
  if (request.explore_samples)
    options.explore_samples = *request.explore_samples;
  if (request.explore_bend_in_fits)
    options.explore_bend_in_fits = *request.explore_bend_in_fits;
  if (request.return_to_best_attempt)
    options.return_to_best_attempt = *request.return_to_best_attempt;
  if (request.regrasp_strategy &&
      !ParseRegraspStrategy(*request.regrasp_strategy,
                            &options.regrasp_strategy)) {
    throw std::invalid_argument("unknown regrasp strategy '" +
                                *request.regrasp_strategy +
                                "' (farthest, nearest, random or none)");
  }
  if (request.touch_radius) options.touch_radius = *request.touch_radius;
  run.strategy = planner::VertexStrategyName(options.strategy);
  run.seed = options.seed;
  run.visibility = request.visibility.value_or(
      request.world != nullptr ? VisibilityMode::kFusion
      : scene.camera.present   ? VisibilityMode::kTipCamera
                               : VisibilityMode::kAll);
  if (run.visibility == VisibilityMode::kFusion) {
    return RunFused(scene, request, options, std::move(run));
  }
  if (scene.target.unknown) {
    throw std::invalid_argument(
        "scene '" + scene.name +
        "' is a task scene (its target is unknown): plan it with a world to "
        "simulate (--simulate WORLD.yaml)");
  }
  run.target_vertices = scene.target.mesh_W.num_vertices();

  std::unique_ptr<TipCameraObserver> camera;
  if (run.visibility == VisibilityMode::kTipCamera) {
    if (!scene.camera.present) {
      throw std::invalid_argument("scene '" + scene.name +
                                  "' has no camera block for tip-camera "
                                  "visibility");
    }
    // Nothing is known before the camera has looked.
    problem.scene.target.mesh_W.visible.assign(run.target_vertices, 0);
    camera = std::make_unique<TipCameraObserver>(
        problem.scene, problem.scene.target.mesh_W.visible);
    // The stick slid in along its axis to reach C0; its camera saw the way.
    if (request.insertion_distance > 0.0) {
      camera->ObserveInsertion(scene.initial, request.insertion_distance,
                               request.insertion_step);
      problem.scene.target.mesh_W.visible = camera->visible();
    }
  } else {
    problem.scene.target.mesh_W.SetAllVisible();
  }
  ProgressObserver progress(camera.get(), request.progress);
  run.result = planner::PlanGrasp(problem, options, &progress);
  if (request.progress) std::fprintf(stderr, "\n");
  if (camera) {
    run.camera_time_s = camera->camera_time_s();
    run.camera_observations = camera->num_observations();
    run.visible_vertices = camera->num_visible();
    run.visible = camera->visible();
  } else {
    run.visible_vertices = run.target_vertices;
    run.visible.assign(run.target_vertices, 1);
  }
  return run;
}

}  // namespace tendril::tools
