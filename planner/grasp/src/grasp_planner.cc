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

namespace {

// One run of Algorithm 1 and what Tendril adds around it, a phase a method:
// Prepare (models and C0), TurnToTargetSide, Sweep (Algorithms 2 and 3),
// Squeeze, EvaluateFinalGrasp, ComputeMetrics. Emit streams each knot to
// the observer and applies the target update it hands back.
class GraspRun {
 public:
  GraspRun(const GraspProblem& problem, const PlannerOptions& options,
           KnotObserver* observer)
      : scene_(problem.scene),  // The target may change between knots.
        arm_(scene_.arm),
        n_(arm_.num_sections()),
        options_(options),
        observer_(observer),
        paused_(n_, false) {
    result_.outcome_counts.assign(6, 0);
    full_.compute_contacts = true;
    motion_.max_displacement = options.motion_resolution;
  }

  PlanResult Run() {
    if (!Prepare()) return result_;
    TurnToTargetSide();
    Sweep();
    Squeeze();
    result_.total_collision_checks += checker_->num_checks();
    result_.contacts = contacts_;
    EvaluateFinalGrasp();
    ComputeMetrics();
    return result_;
  }

 private:
  bool Fail(const std::string& why) {
    result_.status = PlanResult::Status::kFailed;
    result_.message = why;
    return false;
  }

  // Checks C0 and builds the checker, the cutter and the normals.
  bool Prepare() {
    if (n_ == 0) return Fail("the arm has no sections");
    std::string why;
    if (!WithinLimits(arm_, scene_.initial, &why)) {
      return Fail("C0 is outside the arm's limits: " + why);
    }
    if (scene_.target.mesh_W.visible.size() !=
        scene_.target.mesh_W.vertices.size()) {
      scene_.target.mesh_W.SetAllVisible();
    }
    const Clock::time_point start = Clock::now();
    try {
      checker_ =
          std::make_unique<FeasibilityChecker>(scene_, options_.feasibility);
      xmesh_ = std::make_unique<CrossSectionMesh>(scene_.target.mesh_W);
      normals_ = std::make_unique<SurfaceNormals>(scene_.target.mesh_W);
    } catch (const std::exception& e) {
      return Fail(std::string("cannot prepare the scene: ") + e.what());
    }
    const FeasibilityResult c0 = checker_->Check(scene_.initial, full_);
    if (!c0.feasible) {
      const int k = c0.first_infeasible_section;
      const SectionFeasibility& s = c0.sections[k];
      std::string what = s.obstacle.found() ? "collides with an obstacle"
                         : s.penetration.found()
                             ? "penetrates the target"
                             : "collides with another section";
      result_.total_collision_checks = checker_->num_checks();
      return Fail("C0 is infeasible: section " + std::to_string(k + 1) + " " +
                  what);
    }
    planning_s_ = Seconds(start, Clock::now());
    C_ = scene_.initial;
    contacts_ = c0.contacts;
    Emit(C_, -1, c0.contacts, 0.0, false);
    return true;
  }

  // Records a knot, streams it, and takes the observer's target update.
  // False when the observer asks to stop.
  bool Emit(Configuration C, int moved, std::vector<Contact> contacts,
            double time_s, bool probing) {
    PlannedKnot knot;
    knot.probing = probing;
    knot.sections_paused =
        static_cast<int>(std::count(paused_.begin(), paused_.end(), true));
    knot.index = static_cast<int>(result_.knots.size());
    knot.tips_W = TipPoints(arm_, C);
    knot.C = std::move(C);
    knot.moved_section = moved;
    knot.contacts = std::move(contacts);
    knot.collision_checks = checker_->num_checks() - checks_at_last_knot_;
    checks_at_last_knot_ = checker_->num_checks();
    knot.planning_time_s = time_s;
    if (!result_.knots.empty()) {
      PlanMetrics& m = running_;
      m.knots = knot.index;
      m.total_planning_time_s += time_s;
      running_checks_ += knot.collision_checks;
      m.planning_time_per_knot_ms = 1e3 * m.total_planning_time_s / m.knots;
      m.avg_collision_checks_per_knot = double(running_checks_) / m.knots;
      m.path_length_m +=
          ConfigurationDistance(arm_, result_.knots.back().C, knot.C);
    }
    knot.so_far = running_;
    result_.knots.push_back(std::move(knot));
    if (observer_ == nullptr) return true;
    TargetUpdate update;
    observer_->OnKnot(result_.knots.back(), &update);
    ApplyTargetUpdate(&update);
    return !observer_->StopRequested();
  }

  void ApplyTargetUpdate(TargetUpdate* update) {
    try {
      if (update->has_mesh) {
        // New geometry: the checker's and the cutter's models are rebuilt
        // (planning time, since the planner cannot go on without them).
        const Clock::time_point t0 = Clock::now();
        scene_.target.mesh_W = std::move(update->mesh_W);
        if (scene_.target.mesh_W.visible.size() !=
            scene_.target.mesh_W.vertices.size()) {
          scene_.target.mesh_W.SetAllVisible();
        }
        const std::int64_t checks = checker_->num_checks();
        checker_ =
            std::make_unique<FeasibilityChecker>(scene_, options_.feasibility);
        // Keep counting across the rebuilt checker.
        result_.total_collision_checks += checks;
        checks_at_last_knot_ -= checks;
        xmesh_ = std::make_unique<CrossSectionMesh>(scene_.target.mesh_W);
        normals_ = std::make_unique<SurfaceNormals>(scene_.target.mesh_W);
        planning_s_ += Seconds(t0, Clock::now());
      }
      if (update->has_visibility) {
        scene_.target.mesh_W.visible = update->visible;
        xmesh_->UpdateVisibility(update->visible);
      }
    } catch (const std::exception& e) {
      result_.message = std::string("target update rejected: ") + e.what();
    }
  }

  // Emits C_new as the next knot, timed since `*last`, and makes it the
  // current configuration. False when the observer asks to stop.
  bool Advance(Configuration C_new, int moved,
               std::vector<Contact> new_contacts, Clock::time_point* last) {
    C_ = C_new;
    contacts_ = new_contacts;
    const Clock::time_point now = Clock::now();
    const double dt = Seconds(*last, now);
    *last = now;
    planning_s_ += dt;
    stopped_ =
        !Emit(std::move(C_new), moved, std::move(new_contacts), dt, false);
    return !stopped_;
  }

  // A section curls toward its frame's x (φ = 0). When the straight stick
  // C0 has the target on its other side, section 1's φ turns by π first:
  // the stick does not move, only every section's bending plane turns.
  void TurnToTargetSide() {
    if (!options_.bend_toward_target) return;
    const std::optional<double> phi =
        BendSidePhi(arm_, C_, scene_.target.mesh_W);
    if (!phi) return;
    Clock::time_point last = Clock::now();
    const double from = C_[0].phi;
    const int steps = static_cast<int>(
        std::ceil(std::abs(*phi - from) / options_.max_twist_per_knot));
    for (int k = 1; k <= steps; ++k) {
      Configuration C_new = C_;
      C_new[0].phi = from + (*phi - from) * k / steps;
      const FeasibilityResult f = checker_->Check(C_new, full_);
      if (!f.feasible || !checker_->CheckMotion(C_, C_new, motion_).feasible) {
        return;  // Cannot happen for a straight stick; keep what is safe.
      }
      if (!Advance(std::move(C_new), 0, f.contacts, &last)) return;
    }
  }

  // Algorithm 1: sweeps of Algorithm 2 (repaired by Algorithm 3) over the
  // sections until a whole sweep has every section paused.
  void Sweep() {
    std::vector<int> moves_left(n_);
    for (int i = 0; i < n_; ++i) {
      moves_left[i] = StepBudget(arm_.sections[i], options_.step);
    }
    KnotRequest request;
    request.strategy = options_.strategy;
    request.step = options_.step;
    request.repair_tries = options_.repair_tries;
    request.aim_gap = options_.aim_gap;
    request.motion_resolution = options_.motion_resolution;
    request.candidate_spacing =
        options_.candidate_spacing_steps * options_.step.length;
    std::mt19937_64 rng(options_.seed);
    double time_since_knot = 0.0;
    while (!stopped_) {
      bool all_paused = true;
      for (int step = 0; step < n_ && !stopped_; ++step) {
        const int i = options_.tip_first ? n_ - 1 - step : step;
        if (moves_left[i] <= 0) continue;
        if (TooManyKnots()) break;
        const Clock::time_point t0 = Clock::now();
        request.explore_unseen = options_.probe_with_tip && i == n_ - 1;
        KnotAttempt attempt =
            GenerateKnot(*checker_, *xmesh_, *normals_, C_, i, request, &rng);
        const double dt = Seconds(t0, Clock::now());
        planning_s_ += dt;
        time_since_knot += dt;
        ++result_.outcome_counts[static_cast<int>(attempt.outcome)];
        paused_[i] = !attempt.moved() || moves_left[i] <= 1;
        if (!attempt.moved()) continue;
        all_paused = false;
        --moves_left[i];
        C_ = attempt.C_new;
        contacts_ = attempt.contacts;
        stopped_ = !Emit(attempt.C_new, i, std::move(attempt.contacts),
                         time_since_knot, attempt.explored);
        time_since_knot = 0.0;
        // While the tip probes, the sections behind it hold: their steps
        // carry the tip, and with it the camera, away from the contour it
        // is turning to look at.
        if (attempt.explored) break;
      }
      if (all_paused || TooManyKnots()) break;
    }
  }

  bool TooManyKnots() const {
    return static_cast<int>(result_.knots.size()) > options_.max_knots;
  }

  ForceClosureRequest ForceClosureOptions() const {
    ForceClosureRequest fc;
    fc.friction = scene_.contact.friction;
    fc.cone_edges = options_.cone_edges;
    TargetCentroidAndRadius(scene_.target.mesh_W, &fc.centroid_W, &fc.radius);
    return fc;
  }

  // Squeeze (not in the paper; docs/planner.md): when the wrapped arm's
  // contacts fall short of force closure, close the arm like a hand. Each
  // section in turn, tip first, curls (at its curl limit, extends) in small
  // feasible steps until it gains a contact or cannot move on; force
  // closure is tested after each round. Only an arm that touches a target
  // it has seen closes on it: with no contact it has not wrapped anything,
  // and curling blind is no grasp.
  void Squeeze() {
    const std::vector<std::uint8_t>& seen = scene_.target.mesh_W.visible;
    if (stopped_ || options_.squeeze_rounds <= 0 || contacts_.empty() ||
        std::find(seen.begin(), seen.end(), 1) == seen.end()) {
      return;
    }
    const ForceClosureRequest fc = ForceClosureOptions();
    auto on_section = [](const std::vector<Contact>& cs, int i) {
      return std::count_if(cs.begin(), cs.end(),
                           [i](const Contact& c) { return c.section == i; });
    };
    Clock::time_point last = Clock::now();
    for (int round = 0; round < options_.squeeze_rounds && !stopped_; ++round) {
      if (EvaluateForceClosure(ToGraspContacts(contacts_), fc).force_closure) {
        break;
      }
      bool moved_any = false;
      for (int k = 0; k < n_ && !stopped_; ++k) {
        const int i = n_ - 1 - k;
        const SectionLimits& lim = arm_.sections[i];
        const auto had = on_section(contacts_, i);
        for (int t = 0; t < options_.squeeze_steps && !stopped_; ++t) {
          Configuration C_new = C_;
          SectionConfig& sec = C_new[i];
          const double dk = 0.25 * options_.step.curvature;
          const double ds = 0.5 * options_.step.length;
          if (sec.curvature + dk <= lim.curvature_max) {
            sec.curvature += dk;
          } else if (sec.length + ds <= lim.length_max) {
            sec.length += ds;
          } else {
            break;
          }
          if (!WithinLimits(arm_, C_new)) break;  // E.g. κ·s would reach 2π.
          const FeasibilityResult f = checker_->Check(C_new, full_);
          if (!f.feasible ||
              !checker_->CheckMotion(C_, C_new, motion_).feasible) {
            break;
          }
          moved_any = true;
          if (!Advance(std::move(C_new), i, f.contacts, &last)) break;
          if (on_section(contacts_, i) > had) break;
        }
      }
      if (!moved_any) break;
    }
    planning_s_ += Seconds(last, Clock::now());  // The last tests' time.
  }

  // Force closure on the contacts of the final knot.
  void EvaluateFinalGrasp() {
    if (stopped_) {
      result_.status = PlanResult::Status::kFailed;
      result_.message = "planning was stopped";
      return;
    }
    const Clock::time_point t0 = Clock::now();
    result_.force_closure =
        EvaluateForceClosure(ToGraspContacts(contacts_), ForceClosureOptions());
    result_.force_closure_time_s = Seconds(t0, Clock::now());
    planning_s_ += result_.force_closure_time_s;
    result_.status = result_.force_closure.force_closure
                         ? PlanResult::Status::kForceClosure
                         : PlanResult::Status::kNoForceClosure;
    if (!result_.force_closure.force_closure && result_.message.empty()) {
      result_.message = "no force closure: " + result_.force_closure.message;
    }
  }

  void ComputeMetrics() {
    const int generated = static_cast<int>(result_.knots.size()) - 1;
    std::vector<Configuration> path;
    path.reserve(result_.knots.size());
    for (const PlannedKnot& k : result_.knots) path.push_back(k.C);
    PlanMetrics& m = result_.metrics;
    m.knots = generated;
    m.total_planning_time_s = planning_s_;
    m.planning_time_per_knot_ms =
        generated > 0 ? 1e3 * planning_s_ / generated : 0.0;
    m.avg_collision_checks_per_knot =
        generated > 0 ? double(result_.total_collision_checks) / generated
                      : 0.0;
    m.path_length_m = PathLength(arm_, path);
    m.epsilon = result_.force_closure.epsilon;
  }

  Scene scene_;
  const ArmModel& arm_;
  const int n_;
  const PlannerOptions& options_;
  KnotObserver* observer_;
  PlanResult result_;
  std::unique_ptr<FeasibilityChecker> checker_;
  std::unique_ptr<CrossSectionMesh> xmesh_;
  std::unique_ptr<SurfaceNormals> normals_;
  FeasibilityRequest full_;
  MotionRequest motion_;
  Configuration C_;
  std::vector<Contact> contacts_;
  std::vector<bool> paused_;
  bool stopped_ = false;
  double planning_s_ = 0.0;
  std::int64_t checks_at_last_knot_ = 0;
  PlanMetrics running_;  // Metrics so far, carried on each knot.
  std::int64_t running_checks_ = 0;
};

}  // namespace

PlanResult PlanGrasp(const GraspProblem& problem, const PlannerOptions& options,
                     KnotObserver* observer) {
  return GraspRun(problem, options, observer).Run();
}

}  // namespace tendril::planner
