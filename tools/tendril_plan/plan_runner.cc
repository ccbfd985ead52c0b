#include "tendril_plan/plan_runner.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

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
  return mode == VisibilityMode::kAll ? "all" : "tip-camera";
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
  run.strategy = planner::VertexStrategyName(options.strategy);
  run.seed = options.seed;
  run.visibility = request.visibility.value_or(
      scene.camera.present ? VisibilityMode::kTipCamera : VisibilityMode::kAll);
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
