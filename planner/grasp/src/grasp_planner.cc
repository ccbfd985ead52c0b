#include "tendril/planner/grasp_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "tendril/geometry/cross_section.h"
#include "tendril/model/configuration.h"
#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::vector<GraspContact> ToGraspContacts(const std::vector<Contact>& in) {
  std::vector<GraspContact> out;
  out.reserve(in.size());
  for (const Contact& c : in) out.push_back({c.point_W, c.normal_W});
  return out;
}

}  // namespace

PlannerOptions PlannerOptions::FromScene(const Scene& scene) {
  PlannerOptions options;
  options.strategy = scene.planner.strategy;
  options.seed = scene.planner.seed;
  options.step = scene.planner.step;
  options.repair_tries = scene.planner.repair_tries;
  return options;
}

int StepBudget(const SectionLimits& limits, const StepSizes& step) {
  return static_cast<int>(
      std::ceil((limits.length_max - limits.length_min) / step.length +
                limits.curvature_max / step.curvature));
}

const char* PlanStatusName(PlanResult::Status status) {
  switch (status) {
    case PlanResult::Status::kForceClosure:
      return "force_closure";
    case PlanResult::Status::kNoForceClosure:
      return "no_force_closure";
    case PlanResult::Status::kFailed:
      return "failed";
  }
  return "unknown";
}

std::optional<double> BendSidePhi(const ArmModel& arm, const Configuration& C,
                                  const TriangleMesh& target_W) {
  if (arm.num_sections() == 0 || target_W.num_vertices() == 0) {
    return std::nullopt;
  }
  for (const SectionConfig& s : C) {
    if (s.curvature != 0.0) return std::nullopt;  // Not a straight stick.
  }
  Eigen::Vector3d centroid_W;
  double radius = 0.0;
  TargetCentroidAndRadius(target_W, &centroid_W, &radius);
  const SectionPlane plane = ComputeSectionPlane(ComputeFrames(arm, C), 0);
  if ((centroid_W - plane.origin_W).dot(plane.x_W) >= 0.0) return std::nullopt;
  const SectionLimits& lim = arm.sections[0];
  for (double phi : {C[0].phi + M_PI, C[0].phi - M_PI}) {
    if (phi >= lim.phi_min && phi <= lim.phi_max) return phi;
  }
  return std::nullopt;
}

void TargetCentroidAndRadius(const TriangleMesh& mesh_W,
                             Eigen::Vector3d* centroid_W, double* radius) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh_W.triangles) {
    const Eigen::Vector3d& a = mesh_W.vertices[t[0]];
    const Eigen::Vector3d& b = mesh_W.vertices[t[1]];
    const Eigen::Vector3d& c = mesh_W.vertices[t[2]];
    const double A = 0.5 * (b - a).cross(c - a).norm();
    sum += A * (a + b + c) / 3.0;
    area += A;
  }
  if (area > 0.0) {
    *centroid_W = sum / area;
  } else {
    *centroid_W = Eigen::Vector3d::Zero();
    for (const auto& v : mesh_W.vertices) *centroid_W += v;
    if (!mesh_W.vertices.empty()) *centroid_W /= mesh_W.vertices.size();
  }
  *radius = 0.0;
  for (const auto& v : mesh_W.vertices) {
    *radius = std::max(*radius, (v - *centroid_W).norm());
  }
}

PlanResult PlanGrasp(const GraspProblem& problem, const PlannerOptions& options,
                     KnotObserver* observer) {
  PlanResult result;
  result.outcome_counts.assign(6, 0);
  Scene scene = problem.scene;  // The target may change between knots.
  const ArmModel& arm = scene.arm;
  const int n = arm.num_sections();
  auto fail = [&result](const std::string& why) {
    result.status = PlanResult::Status::kFailed;
    result.message = why;
    return result;
  };
  if (n == 0) return fail("the arm has no sections");
  std::string why;
  if (!WithinLimits(arm, scene.initial, &why)) {
    return fail("C0 is outside the arm's limits: " + why);
  }
  if (scene.target.mesh_W.visible.size() !=
      scene.target.mesh_W.vertices.size()) {
    scene.target.mesh_W.SetAllVisible();
  }

  const Clock::time_point start = Clock::now();
  std::unique_ptr<FeasibilityChecker> checker;
  std::unique_ptr<CrossSectionMesh> xmesh;
  std::unique_ptr<SurfaceNormals> normals;
  try {
    checker = std::make_unique<FeasibilityChecker>(scene, options.feasibility);
    xmesh = std::make_unique<CrossSectionMesh>(scene.target.mesh_W);
    normals = std::make_unique<SurfaceNormals>(scene.target.mesh_W);
  } catch (const std::exception& e) {
    return fail(std::string("cannot prepare the scene: ") + e.what());
  }

  FeasibilityRequest full;
  full.compute_contacts = true;
  const FeasibilityResult c0 = checker->Check(scene.initial, full);
  if (!c0.feasible) {
    const int k = c0.first_infeasible_section;
    const SectionFeasibility& s = c0.sections[k];
    std::string what = s.obstacle.found() ? "collides with an obstacle"
                       : s.penetration.found()
                           ? "penetrates the target"
                           : "collides with another section";
    result.total_collision_checks = checker->num_checks();
    return fail("C0 is infeasible: section " + std::to_string(k + 1) + " " +
                what);
  }

  std::vector<bool> paused(n, false);
  double planning_s = Seconds(start, Clock::now());
  std::int64_t checks_at_last_knot = 0;
  PlanMetrics running;  // Metrics so far, carried on each knot.
  std::int64_t running_checks = 0;
  auto emit = [&](Configuration C, int moved, std::vector<Contact> contacts,
                  double time_s, bool probing) {
    PlannedKnot knot;
    knot.probing = probing;
    knot.sections_paused =
        static_cast<int>(std::count(paused.begin(), paused.end(), true));
    knot.index = static_cast<int>(result.knots.size());
    knot.tips_W = TipPoints(arm, C);
    knot.C = std::move(C);
    knot.moved_section = moved;
    knot.contacts = std::move(contacts);
    knot.collision_checks = checker->num_checks() - checks_at_last_knot;
    checks_at_last_knot = checker->num_checks();
    knot.planning_time_s = time_s;
    if (!result.knots.empty()) {
      PlanMetrics& m = running;
      m.knots = knot.index;
      m.total_planning_time_s += time_s;
      running_checks += knot.collision_checks;
      m.planning_time_per_knot_ms = 1e3 * m.total_planning_time_s / m.knots;
      m.avg_collision_checks_per_knot = double(running_checks) / m.knots;
      m.path_length_m +=
          ConfigurationDistance(arm, result.knots.back().C, knot.C);
    }
    knot.so_far = running;
    result.knots.push_back(std::move(knot));
    if (observer == nullptr) return true;
    TargetUpdate update;
    observer->OnKnot(result.knots.back(), &update);
    try {
      if (update.has_mesh) {
        // New geometry: the checker's and the cutter's models are rebuilt
        // (planning time, since the planner cannot go on without them).
        const Clock::time_point t0 = Clock::now();
        scene.target.mesh_W = std::move(update.mesh_W);
        if (scene.target.mesh_W.visible.size() !=
            scene.target.mesh_W.vertices.size()) {
          scene.target.mesh_W.SetAllVisible();
        }
        const std::int64_t checks = checker->num_checks();
        checker =
            std::make_unique<FeasibilityChecker>(scene, options.feasibility);
        // Keep counting across the rebuilt checker.
        result.total_collision_checks += checks;
        checks_at_last_knot -= checks;
        xmesh = std::make_unique<CrossSectionMesh>(scene.target.mesh_W);
        normals = std::make_unique<SurfaceNormals>(scene.target.mesh_W);
        planning_s += Seconds(t0, Clock::now());
      }
      if (update.has_visibility) {
        scene.target.mesh_W.visible = update.visible;
        xmesh->UpdateVisibility(update.visible);
      }
    } catch (const std::exception& e) {
      result.message = std::string("target update rejected: ") + e.what();
    }
    return !observer->StopRequested();
  };
  emit(scene.initial, -1, c0.contacts, 0.0, false);

  Configuration C = scene.initial;
  std::vector<Contact> contacts = c0.contacts;
  bool stopped = false;
  if (options.bend_toward_target) {
    // A section curls toward its frame's x (φ = 0). When the straight stick
    // C0 has the target on its other side, section 1's φ turns by π first:
    // the stick does not move, only every section's bending plane turns.
    const std::optional<double> phi = BendSidePhi(arm, C, scene.target.mesh_W);
    if (phi) {
      Clock::time_point last = Clock::now();
      const double from = C[0].phi;
      const int steps = static_cast<int>(
          std::ceil(std::abs(*phi - from) / options.max_twist_per_knot));
      MotionRequest motion;
      motion.max_displacement = options.motion_resolution;
      for (int k = 1; k <= steps; ++k) {
        Configuration C_new = C;
        C_new[0].phi = from + (*phi - from) * k / steps;
        const FeasibilityResult f = checker->Check(C_new, full);
        if (!f.feasible || !checker->CheckMotion(C, C_new, motion).feasible) {
          break;  // Cannot happen for a straight stick; keep what is safe.
        }
        C = std::move(C_new);
        contacts = f.contacts;
        const Clock::time_point now = Clock::now();
        const double dt = Seconds(last, now);
        last = now;
        planning_s += dt;
        if (!emit(C, 0, f.contacts, dt, false)) {
          stopped = true;
          break;
        }
      }
    }
  }

  std::vector<int> moves_left(n);
  for (int i = 0; i < n; ++i) {
    moves_left[i] = StepBudget(arm.sections[i], options.step);
  }

  KnotRequest request;
  request.strategy = options.strategy;
  request.step = options.step;
  request.repair_tries = options.repair_tries;
  request.aim_gap = options.aim_gap;
  request.motion_resolution = options.motion_resolution;
  std::mt19937_64 rng(options.seed);

  double time_since_knot = 0.0;
  while (!stopped) {
    bool all_paused = true;
    for (int step = 0; step < n && !stopped; ++step) {
      const int i = options.tip_first ? n - 1 - step : step;
      if (moves_left[i] <= 0) continue;
      if (static_cast<int>(result.knots.size()) > options.max_knots) break;
      const Clock::time_point t0 = Clock::now();
      request.explore_unseen = options.probe_with_tip && i == n - 1;
      KnotAttempt attempt =
          GenerateKnot(*checker, *xmesh, *normals, C, i, request, &rng);
      const double dt = Seconds(t0, Clock::now());
      planning_s += dt;
      time_since_knot += dt;
      ++result.outcome_counts[static_cast<int>(attempt.outcome)];
      paused[i] = !attempt.moved() || moves_left[i] <= 1;
      if (!attempt.moved()) continue;
      all_paused = false;
      --moves_left[i];
      C = attempt.C_new;
      contacts = attempt.contacts;
      stopped = !emit(attempt.C_new, i, std::move(attempt.contacts),
                      time_since_knot, attempt.explored);
      time_since_knot = 0.0;
      // While the tip probes, the sections behind it hold: their steps
      // carry the tip, and with it the camera, away from the contour it is
      // turning to look at.
      if (attempt.explored) break;
    }
    if (all_paused ||
        static_cast<int>(result.knots.size()) > options.max_knots) {
      break;
    }
  }

  // Squeeze (not in the paper; docs/planner.md): when the wrapped arm's
  // contacts fall short of force closure, close the arm like a hand. Each
  // section in turn, tip first, curls (at its curl limit, extends) in small
  // feasible steps until it gains a contact or cannot move on; force closure
  // is tested after each round.
  // Only an arm that touches a target it has seen closes on it: with no
  // contact it has not wrapped anything, and curling blind is no grasp.
  const std::vector<std::uint8_t>& seen = scene.target.mesh_W.visible;
  if (!stopped && options.squeeze_rounds > 0 && !contacts.empty() &&
      std::find(seen.begin(), seen.end(), 1) != seen.end()) {
    ForceClosureRequest fc;
    fc.friction = scene.contact.friction;
    fc.cone_edges = options.cone_edges;
    TargetCentroidAndRadius(scene.target.mesh_W, &fc.centroid_W, &fc.radius);
    auto on_section = [](const std::vector<Contact>& cs, int i) {
      return std::count_if(cs.begin(), cs.end(),
                           [i](const Contact& c) { return c.section == i; });
    };
    MotionRequest motion;
    motion.max_displacement = options.motion_resolution;
    Clock::time_point last = Clock::now();
    for (int round = 0; round < options.squeeze_rounds && !stopped; ++round) {
      if (EvaluateForceClosure(ToGraspContacts(contacts), fc).force_closure) {
        break;
      }
      bool moved_any = false;
      for (int k = 0; k < n && !stopped; ++k) {
        const int i = n - 1 - k;
        const SectionLimits& lim = arm.sections[i];
        const auto had = on_section(contacts, i);
        for (int t = 0; t < options.squeeze_steps && !stopped; ++t) {
          Configuration C_new = C;
          SectionConfig& sec = C_new[i];
          const double dk = 0.25 * options.step.curvature;
          const double ds = 0.5 * options.step.length;
          if (sec.curvature + dk <= lim.curvature_max) {
            sec.curvature += dk;
          } else if (sec.length + ds <= lim.length_max) {
            sec.length += ds;
          } else {
            break;
          }
          if (!WithinLimits(arm, C_new)) break;  // E.g. κ·s would reach 2π.
          const FeasibilityResult f = checker->Check(C_new, full);
          if (!f.feasible || !checker->CheckMotion(C, C_new, motion).feasible) {
            break;
          }
          C = std::move(C_new);
          contacts = f.contacts;
          moved_any = true;
          const Clock::time_point now = Clock::now();
          const double dt = Seconds(last, now);
          last = now;
          planning_s += dt;
          stopped = !emit(C, i, f.contacts, dt, false);
          if (on_section(contacts, i) > had) break;
        }
      }
      if (!moved_any) break;
    }
    planning_s += Seconds(last, Clock::now());  // The last tests' time.
  }
  result.total_collision_checks += checker->num_checks();
  result.contacts = contacts;
  const int generated = static_cast<int>(result.knots.size()) - 1;

  std::vector<Configuration> path;
  path.reserve(result.knots.size());
  for (const PlannedKnot& k : result.knots) path.push_back(k.C);

  if (stopped) {
    result.status = PlanResult::Status::kFailed;
    result.message = "planning was stopped";
  } else {
    const Clock::time_point t0 = Clock::now();
    ForceClosureRequest fc;
    fc.friction = scene.contact.friction;
    fc.cone_edges = options.cone_edges;
    TargetCentroidAndRadius(scene.target.mesh_W, &fc.centroid_W, &fc.radius);
    result.force_closure = EvaluateForceClosure(ToGraspContacts(contacts), fc);
    result.force_closure_time_s = Seconds(t0, Clock::now());
    planning_s += result.force_closure_time_s;
    result.status = result.force_closure.force_closure
                        ? PlanResult::Status::kForceClosure
                        : PlanResult::Status::kNoForceClosure;
    if (!result.force_closure.force_closure && result.message.empty()) {
      result.message = "no force closure: " + result.force_closure.message;
    }
  }

  PlanMetrics& m = result.metrics;
  m.knots = generated;
  m.total_planning_time_s = planning_s;
  m.planning_time_per_knot_ms =
      generated > 0 ? 1e3 * planning_s / generated : 0.0;
  m.avg_collision_checks_per_knot =
      generated > 0 ? double(result.total_collision_checks) / generated : 0.0;
  m.path_length_m = PathLength(arm, path);
  m.epsilon = result.force_closure.epsilon;
  return result;
}

}  // namespace tendril::planner
