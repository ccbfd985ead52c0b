// The force-closure test's cost: EvaluateForceClosure on a few contacts
// round a cylinder (the bottle of resolution_bench wrapped by the arm), as
// the planner's Tighten phase calls it for every move it weighs.
//
//   force_closure_bench --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "tendril/planner/force_closure.h"

namespace tendril::planner {
namespace {

// `count` contacts at random heights and angles on a cylinder of radius
// 0.05 m about z (normals radial), from `seed`.
std::vector<GraspContact> CylinderContacts(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> height(-0.05, 0.05);
  std::vector<GraspContact> contacts;
  for (int k = 0; k < count; ++k) {
    const double a = angle(rng);
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    contacts.push_back({0.05 * n + Eigen::Vector3d(0, 0, height(rng)), n});
  }
  return contacts;
}

ForceClosureRequest Request() {
  ForceClosureRequest request;
  request.friction = 0.5;
  request.radius = 0.11;
  return request;
}

// Distinct contact sets every iteration (no two calls alike).
void BM_ForceClosureDistinct(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  std::vector<std::vector<GraspContact>> sets;
  for (unsigned s = 0; s < 256; ++s) sets.push_back(CylinderContacts(count, s));
  const ForceClosureRequest request = Request();
  size_t i = 0;
  int closed = 0;
  for (auto _ : state) {
    const ForceClosureResult r =
        EvaluateForceClosure(sets[i++ % sets.size()], request);
    closed += r.force_closure ? 1 : 0;
    benchmark::DoNotOptimize(r.margin);
  }
  state.counters["closed"] = closed;
}

// The same contact set every iteration (a knot weighed again).
void BM_ForceClosureRepeated(benchmark::State& state) {
  const std::vector<GraspContact> contacts =
      CylinderContacts(static_cast<int>(state.range(0)), 3);
  const ForceClosureRequest request = Request();
  for (auto _ : state) {
    const ForceClosureResult r = EvaluateForceClosure(contacts, request);
    benchmark::DoNotOptimize(r.margin);
  }
}

BENCHMARK(BM_ForceClosureDistinct)
    ->Arg(3)
    ->Arg(4)
    ->Arg(6)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForceClosureRepeated)->Arg(4)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tendril::planner

BENCHMARK_MAIN();
