// Planning speed on teapot_u (all vertices visible, as the paper's timing
// excludes perception): one PlanGrasp per iteration, per strategy. Reports
// the total planning time as the iteration time and, as counters, the
// planner's own per-knot time, knots, checks per knot and force closure.
//
//   grasp_planner_bench --benchmark_repetitions=10
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::planner {
namespace {

const Scene& TeapotU() {
  static const Scene scene = [] {
    Scene s = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                        "/deploy/scenes/teapot_u.yaml");
    s.target.mesh_W.SetAllVisible();
    return s;
  }();
  return scene;
}

void BM_PlanTeapotU(benchmark::State& state, VertexStrategy strategy) {
  const GraspProblem problem{TeapotU()};
  PlannerOptions options = PlannerOptions::FromScene(problem.scene);
  options.strategy = strategy;
  options.seed = 1;
  PlanResult r;
  for (auto _ : state) {
    r = PlanGrasp(problem, options);
    benchmark::DoNotOptimize(r.knots.data());
  }
  state.counters["knots"] = r.metrics.knots;
  state.counters["ms_per_knot"] = r.metrics.planning_time_per_knot_ms;
  state.counters["planner_total_ms"] = 1e3 * r.metrics.total_planning_time_s;
  state.counters["checks_per_knot"] = r.metrics.avg_collision_checks_per_knot;
  state.counters["force_closure"] =
      r.status == PlanResult::Status::kForceClosure ? 1 : 0;
}

BENCHMARK_CAPTURE(BM_PlanTeapotU, farthest, VertexStrategy::kFarthest)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanTeapotU, nearest, VertexStrategy::kNearest)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanTeapotU, random, VertexStrategy::kRandom)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tendril::planner

BENCHMARK_MAIN();
