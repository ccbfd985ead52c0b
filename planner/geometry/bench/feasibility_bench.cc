// Whole-configuration feasibility checks of the 4-section arm in teapot_u.
//
// The configurations come from seeded uniform sampling of the arm's limits,
// classified by the engine itself: "free" (feasible, no contact), "contact"
// (feasible, at least one contact with the teapot) and "infeasible". Each
// benchmark cycles through its set; a time is the mean over the set per
// check. For a stable figure on a shared machine run
//   feasibility_bench --benchmark_repetitions=10
//                     --benchmark_report_aggregates_only=true
// and read the medians. BM_FclCollideCapsuleVsTeapot times one fcl::collide
// of a section-sized capsule against the teapot's BVHModel, for a ratio.

#include <benchmark/benchmark.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "mesh_bvh.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

constexpr int kSetSize = 64;

struct Fixture {
  Scene scene;
  std::unique_ptr<FeasibilityChecker> checker;
  // The target's hierarchy, built as the checker builds its own.
  std::unique_ptr<MeshBvh> target;
  std::vector<Configuration> free, contact, infeasible;
  // Chord capsules (centre pose, length) of the sections of the sets.
  std::vector<std::pair<fcl::Transform3d, double>> capsules;

  Fixture() {
    scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                      "/deploy/scenes/teapot_u.yaml");
    checker = std::make_unique<FeasibilityChecker>(scene);
    target = std::make_unique<MeshBvh>(scene.target.mesh_W);
    std::mt19937_64 rng(20240611);
    FeasibilityRequest request;
    request.compute_contacts = true;
    while (free.size() < kSetSize || contact.size() < kSetSize) {
      Configuration C;
      for (const SectionLimits& lim : scene.arm.sections) {
        SectionConfig q;
        q.length = std::uniform_real_distribution<double>(lim.length_min,
                                                          lim.length_max)(rng);
        q.curvature = std::uniform_real_distribution<double>(
            0.0, std::min(lim.curvature_max, 6.2 / q.length))(rng);
        q.phi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
        C.push_back(q);
      }
      const FeasibilityResult r = checker->Check(C, request);
      if (!r.feasible) {
        if (infeasible.size() < kSetSize) infeasible.push_back(C);
      } else if (r.contacts.empty()) {
        if (free.size() < kSetSize) free.push_back(C);
      } else if (contact.size() < kSetSize) {
        contact.push_back(C);
      }
    }
    for (const auto* set : {&free, &contact}) {
      for (const Configuration& C : *set) {
        const ArmFrames frames = ComputeFrames(scene.arm, C);
        for (int k = 0; k < scene.arm.num_sections(); ++k) {
          const Eigen::Vector3d a = frames.base(k), b = frames.tip(k);
          fcl::Transform3d X = fcl::Transform3d::Identity();
          X.linear() = Eigen::Quaterniond::FromTwoVectors(
                           Eigen::Vector3d::UnitZ(), b - a)
                           .toRotationMatrix();
          X.translation() = 0.5 * (a + b);
          capsules.emplace_back(X, (b - a).norm());
        }
      }
    }
    checker->ResetCheckCount();
  }
};

Fixture& Get() {
  static Fixture fixture;
  return fixture;
}

void RunVerdict(benchmark::State& state,
                const std::vector<Configuration>& set) {
  const FeasibilityChecker& checker = *Get().checker;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(checker.IsFeasible(set[i]));
    i = (i + 1) % set.size();
  }
}

void RunWithContacts(benchmark::State& state,
                     const std::vector<Configuration>& set) {
  const FeasibilityChecker& checker = *Get().checker;
  FeasibilityRequest request;
  request.compute_contacts = true;
  size_t i = 0;
  for (auto _ : state) {
    FeasibilityResult r = checker.Check(set[i], request);
    benchmark::DoNotOptimize(r);
    i = (i + 1) % set.size();
  }
}

void BM_VerdictFree(benchmark::State& state) { RunVerdict(state, Get().free); }
void BM_VerdictContact(benchmark::State& state) {
  RunVerdict(state, Get().contact);
}
void BM_VerdictInfeasible(benchmark::State& state) {
  RunVerdict(state, Get().infeasible);
}
void BM_WithContactsFree(benchmark::State& state) {
  RunWithContacts(state, Get().free);
}
void BM_WithContactsContact(benchmark::State& state) {
  RunWithContacts(state, Get().contact);
}

// Full per-section details (every obstacle and zone) of infeasible ones.
void BM_FullDetailsInfeasible(benchmark::State& state) {
  const FeasibilityChecker& checker = *Get().checker;
  const auto& set = Get().infeasible;
  size_t i = 0;
  for (auto _ : state) {
    FeasibilityResult r = checker.Check(set[i]);
    benchmark::DoNotOptimize(r);
    i = (i + 1) % set.size();
  }
}

// One planner-sized step (the scene's step sizes on every variable) from a
// free configuration, checked as a motion with 1 mm resolution.
void BM_MotionStepFree(benchmark::State& state) {
  const Fixture& f = Get();
  std::vector<std::pair<Configuration, Configuration>> steps;
  for (const Configuration& A : f.free) {
    Configuration B = A;
    for (SectionConfig& q : B) {
      q.length += f.scene.planner.step.length;
      q.curvature += f.scene.planner.step.curvature;
      q.phi += f.scene.planner.step.phi;
    }
    steps.emplace_back(A, B);
  }
  size_t i = 0;
  int64_t samples = 0;
  for (auto _ : state) {
    const MotionResult m =
        f.checker->CheckMotion(steps[i].first, steps[i].second);
    samples += m.num_samples;
    benchmark::DoNotOptimize(m);
    i = (i + 1) % steps.size();
  }
  state.counters["samples/step"] = benchmark::Counter(
      static_cast<double>(samples), benchmark::Counter::kAvgIterations);
}

// fcl::collide of one capsule (radius 0.02, a section's chord) against the
// teapot's BVHModel<OBBRSS>.
void BM_FclCollideCapsuleVsTeapot(benchmark::State& state) {
  const Fixture& f = Get();
  const auto& model = f.target->model();
  const fcl::Transform3d X_WT = fcl::Transform3d::Identity();
  const fcl::CollisionRequestd request;
  size_t i = 0;
  for (auto _ : state) {
    const auto& [X, len] = f.capsules[i];
    const fcl::Capsuled capsule(0.02, len);
    fcl::CollisionResultd result;
    benchmark::DoNotOptimize(
        fcl::collide(&capsule, X, model.get(), X_WT, request, result));
    i = (i + 1) % f.capsules.size();
  }
}

// fcl::distance of the same capsules against the teapot.
void BM_FclDistanceCapsuleVsTeapot(benchmark::State& state) {
  const Fixture& f = Get();
  const auto& model = f.target->model();
  const fcl::Transform3d X_WT = fcl::Transform3d::Identity();
  const fcl::DistanceRequestd request;
  size_t i = 0;
  for (auto _ : state) {
    const auto& [X, len] = f.capsules[i];
    const fcl::Capsuled capsule(0.02, len);
    fcl::DistanceResultd result;
    benchmark::DoNotOptimize(
        fcl::distance(&capsule, X, model.get(), X_WT, request, result));
    i = (i + 1) % f.capsules.size();
  }
}

BENCHMARK(BM_VerdictFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VerdictContact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WithContactsFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WithContactsContact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VerdictInfeasible)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullDetailsInfeasible)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MotionStepFree)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FclCollideCapsuleVsTeapot)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FclDistanceCapsuleVsTeapot)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tendril::planner

BENCHMARK_MAIN();
