#include "tendril/planner/grasp_planner.h"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "tendril/geometry/cross_section.h"
#include "tendril/model/configuration.h"
#include "tendril/model/configuration_nearest_tree.h"
#include "tendril/model/kinematics.h"
#include "tendril/planner/configuration_path.h"
#include "tendril/planner/configuration_repair.h"
#include "tendril/planner/contour_fit.h"
#include "tendril/planner/explore_sampling.h"
#include "tendril/planner/felt_surface.h"

namespace tendril::planner {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// This thread's CPU time, seconds (what the machine's load does not
// inflate, unlike the wall clock).
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Runs `phase`, adding this thread's CPU time in it to `*seconds`, less
// what `*excluded_s` (a running total of time that is not the phase's own,
// e.g. an observer's) grew by meanwhile.
template <typename Phase>
auto Timed(double* seconds, const double* excluded_s, Phase&& phase) {
  struct Add {
    double* seconds;
    const double* excluded_s;
    double cpu0, excluded0;
    ~Add() {
      *seconds += ThreadCpuSeconds() - cpu0 - (*excluded_s - excluded0);
    }
  } add{seconds, excluded_s, ThreadCpuSeconds(), *excluded_s};
  return phase();
}

std::vector<GraspContact> ToGraspContacts(const std::vector<Contact>& in) {
  std::vector<GraspContact> out;
  out.reserve(in.size());
  for (const Contact& c : in) out.push_back({c.point_W, c.normal_W});
  return out;
}

// WithinLimits, then values within its tolerance outside a bound snapped
// onto it: a sum of steps can leave κ = −1e-17, which the checker refuses.
bool SnapWithinLimits(const ArmModel& arm, Configuration* C) {
  if (!WithinLimits(arm, *C)) return false;
  for (size_t k = 0; k < C->size(); ++k) {
    const SectionLimits& lim = arm.sections[k];
    SectionConfig& q = (*C)[k];
    q.curvature = std::clamp(q.curvature, 0.0, lim.curvature_max);
    q.length = std::clamp(q.length, lim.length_min, lim.length_max);
  }
  return true;
}

}  // namespace

PlannerOptions PlannerOptions::FromScene(const Scene& scene) {
  PlannerOptions options;
  options.strategy = scene.planner.strategy;
  options.seed = scene.planner.seed;
  options.step = scene.planner.step;
  options.repair_tries = scene.planner.repair_tries;
  // A task scene's target is the fused mesh, whose cut vertices already lie
  // about a voxel apart: it keeps every one (resampling it cost two of the
  // fused-plan tests their closure and was not measured further).
  if (scene.target.unknown.has_value()) options.candidate_spacing_steps = 0.0;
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

std::optional<double> FacingPhi(const ArmModel& arm, const Configuration& C,
                                const TriangleMesh& target_W, double min_turn) {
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
  // The centroid's direction across the stick, in section 1's base frame.
  const Eigen::Vector3d d = centroid_W - plane.origin_W;
  double reach = 0.0;
  for (const SectionLimits& lim : arm.sections) reach += lim.length_max;
  if (d.norm() - radius > reach) return std::nullopt;  // Out of reach.
  const double x = d.dot(plane.x_W), y = d.dot(plane.normal_W);
  if (std::hypot(x, y) < 1e-9) return std::nullopt;  // On the stick's axis.
  const double misalignment = std::atan2(y, x);
  if (std::abs(misalignment) < min_turn) return std::nullopt;
  // Which sign of φ turns x toward the plane's normal is the kinematics'
  // convention: try both and keep the one that faces the centroid.
  const SectionLimits& lim = arm.sections[0];
  std::optional<double> best;
  double best_alignment = x;  // Turning must face the centroid better.
  for (double turn : {misalignment, -misalignment}) {
    for (double wrap : {0.0, 2.0 * M_PI, -2.0 * M_PI}) {
      const double phi = C[0].phi + turn + wrap;
      if (phi < lim.phi_min || phi > lim.phi_max) continue;
      Configuration turned = C;
      turned[0].phi = phi;
      const double alignment =
          d.dot(ComputeSectionPlane(ComputeFrames(arm, turned), 0).x_W);
      const bool better = alignment > best_alignment + 1e-9;
      const bool as_good_but_shorter =
          best && alignment > best_alignment - 1e-9 &&
          std::abs(phi - C[0].phi) < std::abs(*best - C[0].phi);
      if (better || as_good_but_shorter) {
        best = phi;
        best_alignment = std::max(best_alignment, alignment);
      }
    }
  }
  return best;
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
        prepared_(problem.prepared),
        paused_(n_, false),
        sweep_strategy_(options.strategy) {
    result_.outcome_counts.assign(6, 0);
    full_.compute_contacts = true;
    motion_.max_displacement = options.motion_resolution;
    approach_rng_.seed(options.seed ^ 0x5eed0f17a1ULL);
  }

  PlanResult Run() {
    const ForceClosureStats fc0 = ForceClosureThreadStats();
    PlanCost& cost = result_.cost;
    const bool prepared = Timed(&cost.prepare_s, &result_.cost.observer_s,
                                [&] { return Prepare(); });
    if (!prepared) {
      CountForceClosure(fc0);
      return result_;
    }
    Timed(&cost.turn_s, &result_.cost.observer_s, [&] { TurnToTargetSide(); });
    // The straight stick facing the target: where a regrasp starts again.
    const int start = static_cast<int>(result_.knots.size()) - 1;
    const double phi_start = C_[0].phi;
    Grasp();
    // Where each open attempt began (the turned stick) and ended, and how
    // near to closure it ended: an open plan returns to the best of them.
    std::vector<AttemptRecord> ended;
    RecordAttempt(start, phi_start, &ended);
    // The planes of the regrasps: first the one whose fit of what has been
    // seen promises most (RankedRegraspPhi), then the fixed offsets. Then,
    // with a regrasp_strategy other than the plan's, a second round: the
    // first plane and the regrasp planes again, swept with that strategy.
    const int ranked = options_.regrasp_ranked_plane ? 1 : 0;
    const int planes =
        ranked + static_cast<int>(options_.regrasp_phi_offsets.size());
    const bool second_round = planes > 0 && options_.regrasp_strategy &&
                              *options_.regrasp_strategy != options_.strategy;
    const int attempts = planes + (second_round ? planes + 1 : 0);
    std::vector<double> tried = {phi_start};
    // The knot where the arm was last at the facing stick: a regrasp
    // retraces only what came after it, not every earlier attempt again.
    int at_stick = start;
    for (int a = 0; a < attempts; ++a) {
      // Only an arm on (or, with close_when_near, near) a target it has
      // seen tries again: otherwise it found nothing to grasp in this plane.
      RelyOnTouch();
      if (stopped_ || TooManyKnots() || !NearSeenTarget() || Closed()) {
        break;
      }
      const bool round_two = a >= planes;
      // Which plane of its round: −1 the first attempt's, then the ranked
      // plane, then the offsets.
      const int b = round_two ? a - planes - 1 : a;
      if (a == planes) tried.clear();
      const double cpu0 = ThreadCpuSeconds();
      const double observer0 = cost.observer_s;
      double phi = phi_start;
      if (b >= 0 && b < ranked) {
        const std::optional<double> best =
            RankedRegraspPhi(result_.knots[start].C, tried);
        if (!best) {
          cost.regrasp_s += ThreadCpuSeconds() - cpu0;  // No knot: no observer.
          continue;
        }
        phi = *best;
      } else if (b >= ranked) {
        phi = phi_start + options_.regrasp_phi_offsets[b - ranked];
        // The ranked plane may already have been this one.
        if (NearAny(phi, tried, kSamePlane)) continue;
      }
      tried.push_back(phi);
      const bool retraced = Retrace(at_stick);
      if (retraced) at_stick = static_cast<int>(result_.knots.size()) - 1;
      const bool turned = retraced && TwistTo(phi);
      cost.regrasp_s +=
          ThreadCpuSeconds() - cpu0 - (cost.observer_s - observer0);
      if (!retraced) break;
      if (!turned) continue;
      const int begin = static_cast<int>(result_.knots.size()) - 1;
      if (options_.approach_fit) {
        Timed(&cost.approach_fit_s, &result_.cost.observer_s,
              [&] { ApproachFit(); });
      }
      sweep_strategy_ =
          round_two ? *options_.regrasp_strategy : options_.strategy;
      Grasp();
      RecordAttempt(begin, phi, &ended);
    }
    if (options_.return_to_best_attempt) {
      const double cpu0 = ThreadCpuSeconds();
      const double observer0 = cost.observer_s;
      const bool at_best = ReturnToBestAttempt(ended);
      cost.regrasp_s +=
          ThreadCpuSeconds() - cpu0 - (cost.observer_s - observer0);
      // One more tree from the best partial grasp, with fresh samples.
      if (at_best && options_.final_explore) ExploreIfOpen();
    }
    result_.total_collision_checks += checker_->num_checks();
    result_.contacts = contacts_;
    Timed(&cost.final_s, &result_.cost.observer_s, [&] {
      EvaluateFinalGrasp();
      ComputeMetrics();
    });
    CountForceClosure(fc0);
    return result_;
  }

 private:
  bool Fail(const std::string& why) {
    result_.status = PlanResult::Status::kFailed;
    result_.message = why;
    return false;
  }

  // False, with the plan failed, when a handed-in structure cannot be the
  // one built from this scene with these options.
  bool CheckPrepared() {
    const TriangleMesh& mesh = scene_.target.mesh_W;
    const std::string bad = "GraspProblem::prepared does not match the scene: ";
    if (const auto& c = prepared_.checker) {
      if (c->arm().num_sections() != n_) {
        return Fail(bad + "its checker's arm has " +
                    std::to_string(c->arm().num_sections()) +
                    " sections, the scene's " + std::to_string(n_));
      }
      if (c->num_target_triangles() != mesh.num_triangles()) {
        return Fail(bad + "its checker's target has " +
                    std::to_string(c->num_target_triangles()) +
                    " triangles, the scene's " +
                    std::to_string(mesh.num_triangles()));
      }
      if (c->num_obstacles() != static_cast<int>(scene_.obstacles.size())) {
        return Fail(
            bad + "its checker has " + std::to_string(c->num_obstacles()) +
            " obstacles, the scene " + std::to_string(scene_.obstacles.size()));
      }
      if (!SameFeasibilityOptions(c->options(), options_.feasibility)) {
        return Fail(bad +
                    "its checker was built with other FeasibilityOptions "
                    "than PlannerOptions::feasibility");
      }
    }
    if (const auto& x = prepared_.cross_sections) {
      if (x->num_vertices() != static_cast<int>(mesh.vertices.size())) {
        return Fail(bad + "its cross-section mesh has " +
                    std::to_string(x->num_vertices()) +
                    " vertices, the scene's target " +
                    std::to_string(mesh.vertices.size()));
      }
    }
    return true;
  }

  // Checks C0 and builds the checker, the cutter and the normals, or takes
  // those the problem hands in (GraspProblem::prepared).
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
    if (!CheckPrepared()) return false;
    try {
      if (prepared_.checker != nullptr) {
        // A copy shares the hierarchies; its count starts at 0 for this plan.
        checker_ = std::make_unique<FeasibilityChecker>(*prepared_.checker);
        checker_->ResetCheckCount();
      } else {
        checker_ =
            std::make_unique<FeasibilityChecker>(scene_, options_.feasibility);
      }
      xmesh_ =
          prepared_.cross_sections != nullptr
              ? prepared_.cross_sections
              : std::make_shared<const CrossSectionMesh>(scene_.target.mesh_W);
      xmesh_own_ = nullptr;
      TargetCentroidAndRadius(scene_.target.mesh_W, &centroid_W_, &radius_);
      normals_ =
          prepared_.normals != nullptr
              ? prepared_.normals
              : std::make_shared<const SurfaceNormals>(scene_.target.mesh_W);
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
    // The planner's own work on the last target update counts in this knot.
    time_s += update_s_;
    update_s_ = 0.0;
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
    {
      // Planner work after the knot's time was taken: in the next knot's.
      const Clock::time_point t0 = Clock::now();
      FeelContacts(result_.knots.back().contacts);
      const double felt_s = Seconds(t0, Clock::now());
      planning_s_ += felt_s;
      update_s_ += felt_s;
    }
    if (observer_ == nullptr) return true;
    TargetUpdate update;
    const double cpu0 = ThreadCpuSeconds();
    observer_->OnKnot(result_.knots.back(), &update);
    result_.cost.observer_s += ThreadCpuSeconds() - cpu0;
    ApplyTargetUpdate(&update);
    return !observer_->StopRequested();
  }

  // Touch as perception (PlannerOptions::touch_radius): the target's
  // vertices near the knot's contacts count as seen from now on.
  void FeelContacts(const std::vector<Contact>& contacts) {
    if (options_.touch_radius <= 0.0 || contacts.empty() ||
        options_.feasibility.contacts_on_visible_only) {
      return;
    }
    if (felt_ == nullptr) {
      felt_ = std::make_unique<FeltSurface>(scene_.target.mesh_W.vertices,
                                            options_.touch_radius);
      felt_flags_.assign(scene_.target.mesh_W.vertices.size(), 0);
    }
    // Felt vertices become seen only once the arm relies on touch (see
    // RelyOnTouch): before, they are remembered but not used.
    std::vector<std::uint8_t>& visible = scene_.target.mesh_W.visible;
    if (!relying_on_touch_) {
      felt_->Feel(contacts, &felt_flags_);
    } else if (felt_->Feel(contacts, &visible) > 0) {
      UpdateCutterVisibility();
    }
    result_.felt_vertices = felt_->num_felt();
  }

  // When the arm touches the target but has seen nothing near it, what it
  // has felt becomes seen, now and at every later knot, so the closing
  // phases have a target to close on. A plan that sees what it touches is
  // planned from its camera alone.
  void RelyOnTouch() {
    if (relying_on_touch_ || felt_ == nullptr || felt_->num_felt() == 0 ||
        NearSeenTarget()) {
      return;
    }
    relying_on_touch_ = true;
    result_.relied_on_touch = true;
    felt_->Apply(&scene_.target.mesh_W.visible);
    UpdateCutterVisibility();
  }

  // Hands the target's flags to the cutter; a shared cross-section mesh is
  // copied before its flags change.
  void UpdateCutterVisibility() {
    if (xmesh_own_ == nullptr) {
      xmesh_own_ = std::make_shared<CrossSectionMesh>(*xmesh_);
      xmesh_ = xmesh_own_;
    }
    xmesh_own_->UpdateVisibility(scene_.target.mesh_W.visible);
  }

  // Applies the observer's update. Its time is planning time (in
  // planning_s_ and, through update_s_, in the next knot's time); the
  // observer's own time (e.g. a camera simulation and fusion) is not.
  void ApplyTargetUpdate(TargetUpdate* update) {
    const Clock::time_point start = Clock::now();
    try {
      if (update->has_mesh) {
        // New geometry: the checker's target (only where it changed, see
        // PlannerOptions::target_update_cell_size), the cutter and the
        // normals are rebuilt (planning time: the planner cannot go on
        // without them).
        const Clock::time_point t0 = Clock::now();
        const double cpu0 = ThreadCpuSeconds();
        scene_.target.mesh_W = std::move(update->mesh_W);
        felt_.reset();  // Felt ids name vertices of the old mesh.
        relying_on_touch_ = false;
        if (scene_.target.mesh_W.visible.size() !=
            scene_.target.mesh_W.vertices.size()) {
          scene_.target.mesh_W.SetAllVisible();
        }
        if (options_.target_update_cell_size > 0.0) {
          // Only the target's hierarchy, and only where the mesh changed.
          checker_->ReplaceTarget(scene_.target.mesh_W,
                                  options_.target_update_cell_size);
          result_.target_cells_kept += checker_->num_target_cells_kept();
          result_.target_cells += checker_->num_target_cells();
        } else {
          const std::int64_t checks = checker_->num_checks();
          checker_ = std::make_unique<FeasibilityChecker>(scene_,
                                                          options_.feasibility);
          // Keep counting across the rebuilt checker.
          result_.total_collision_checks += checks;
          checks_at_last_knot_ -= checks;
          perceived_index_ = -1;  // The new checker has only the scene's.
        }
        xmesh_own_ = std::make_shared<CrossSectionMesh>(scene_.target.mesh_W);
        xmesh_ = xmesh_own_;
        TargetCentroidAndRadius(scene_.target.mesh_W, &centroid_W_, &radius_);
        // The cutter's welding, not a second one.
        normals_ = std::make_shared<const SurfaceNormals>(
            scene_.target.mesh_W, xmesh_own_->representatives());
        const double rebuild_s = Seconds(t0, Clock::now());
        ++result_.target_rebuilds;
        result_.target_rebuild_time_s += rebuild_s;
        result_.target_rebuild_cpu_s += ThreadCpuSeconds() - cpu0;
      }
      // Perceived obstacles: the newest geometry, in the current checker.
      const bool new_obstacles = update->obstacles != nullptr;
      if (new_obstacles) {
        perceived_ = std::move(update->obstacles);
        X_WPerceived_ = update->X_WObstacles;
      }
      if (perceived_ != nullptr && perceived_index_ < 0) {
        perceived_index_ =
            checker_->AddObstacle("perceived", perceived_, X_WPerceived_);
      } else if (new_obstacles) {
        checker_->ReplaceObstacle(perceived_index_, perceived_, X_WPerceived_);
      }
      if (update->has_visibility) {
        scene_.target.mesh_W.visible = update->visible;
        // What the arm has felt stays known whatever the camera says.
        if (relying_on_touch_) felt_->Apply(&scene_.target.mesh_W.visible);
        UpdateCutterVisibility();
      }
    } catch (const std::exception& e) {
      result_.message = std::string("target update rejected: ") + e.what();
    }
    const double update_s = Seconds(start, Clock::now());
    planning_s_ += update_s;
    update_s_ += update_s;
  }

  // Emits C_new as the next knot, timed since `*last`, and makes it the
  // current configuration. False when the observer asks to stop.
  bool Advance(Configuration C_new, int moved,
               std::vector<Contact> new_contacts, Clock::time_point* last) {
    C_ = C_new;
    contacts_ = new_contacts;
    const double dt = Seconds(*last, Clock::now());
    planning_s_ += dt;
    stopped_ =
        !Emit(std::move(C_new), moved, std::move(new_contacts), dt, false);
    // The observer's time is not planning (the update's is counted apart).
    *last = Clock::now();
    return !stopped_;
  }

  // One attempt from the straight stick: the sweeps (Algorithms 2 and 3)
  // and the phases that close the grasp after them.
  void Grasp() {
    PlanCost& cost = result_.cost;
    ++result_.attempts;
    result_.last_sweep_strategy = sweep_strategy_;
    std::fill(paused_.begin(), paused_.end(), false);
    Timed(&cost.sweep_s, &result_.cost.observer_s, [&] {
      Sweep();
      RelyOnTouch();
    });
    Timed(&cost.squeeze_s, &result_.cost.observer_s, [&] { Squeeze(); });
    TightenAndCloseGap();
    // Past the knot limit only the cheap phases above still run.
    if (options_.approach_fit && !stopped_ && !TooManyKnots() &&
        NearSeenTarget() && !Closed()) {
      Timed(&cost.approach_fit_s, &result_.cost.observer_s,
            [&] { ApproachFit(); });
      TightenAndCloseGap();
    }
    // Conform only when the phases above leave the grasp open: the arm it
    // lays along the contour is then tightened and closed again.
    if (!stopped_ && !TooManyKnots() && options_.conform_steps > 0 &&
        NearSeenTarget() && !Closed()) {
      Timed(&cost.conform_s, &result_.cost.observer_s, [&] { Conform(); });
      TightenAndCloseGap();
    }
    ExploreIfOpen();
  }

  // The exploring tree (ExploreForClosure), then Tighten and CloseGap, when
  // the arm is on a target it has seen and the grasp is still open.
  void ExploreIfOpen() {
    if (stopped_ || TooManyKnots() || options_.explore_samples <= 0 ||
        !NearSeenTarget() || Closed()) {
      return;
    }
    Timed(&result_.cost.explore_s, &result_.cost.observer_s,
          [&] { ExploreForClosure(); });
    TightenAndCloseGap();
  }

  void TightenAndCloseGap() {
    Timed(&result_.cost.tighten_s, &result_.cost.observer_s,
          [&] { Tighten(); });
    Timed(&result_.cost.close_gap_s, &result_.cost.observer_s,
          [&] { CloseGap(); });
  }

  // The force-closure tests since `before` (this thread's counters).
  void CountForceClosure(const ForceClosureStats& before) {
    const ForceClosureStats& now = ForceClosureThreadStats();
    result_.cost.force_closure_tests = now.tests - before.tests;
    result_.cost.force_closure_cached = now.cached - before.cached;
    result_.cost.hulls = now.hulls - before.hulls;
    result_.cost.hull_cpu_s = now.hull_cpu_s - before.hull_cpu_s;
  }

  // True when no variable moves more than one step from A to B (φ by at
  // most max_twist_per_knot): a jump the executor takes as one knot.
  bool WithinOneStep(const Configuration& A, const Configuration& B) const {
    for (int i = 0; i < n_; ++i) {
      if (std::abs(B[i].length - A[i].length) > options_.step.length ||
          std::abs(B[i].curvature - A[i].curvature) > options_.step.curvature ||
          std::abs(WrapAngle(B[i].phi - A[i].phi)) >
              options_.max_twist_per_knot) {
        return false;
      }
    }
    return true;
  }

  // The section whose variables move most from A to B in step units (φ
  // counted in max_twist_per_knot when `with_phi`), for the knot's record.
  int MostMovedSection(const Configuration& A, const Configuration& B,
                       bool with_phi) const {
    int section = 0;
    double most = -1.0;
    for (int i = 0; i < n_; ++i) {
      double d =
          std::abs(B[i].length - A[i].length) / options_.step.length +
          std::abs(B[i].curvature - A[i].curvature) / options_.step.curvature;
      if (with_phi) {
        d += std::abs(WrapAngle(B[i].phi - A[i].phi)) /
             options_.max_twist_per_knot;
      }
      if (d > most) most = d, section = i;
    }
    return section;
  }

  // The arm goes back along its own path to knot `start` (Follow on the
  // knots since then, latest first). The target or the perceived obstacles
  // may have changed, so every knot of the way is checked again. False,
  // with the arm where it stopped, when a step back is not feasible.
  bool Retrace(int start) {
    std::vector<Configuration> path;
    for (int k = static_cast<int>(result_.knots.size()) - 1; k >= start; --k) {
      path.push_back(result_.knots[k].C);
    }
    return Follow(path);
  }

  // The arm goes along `path` (path[0] where it is, or within a checked
  // motion of it) to its end: every knot is one of the path's, the farthest
  // on that stays within one step of the last (so runs of small moves
  // merge), each checked again with its motion. False, with the arm where
  // it stopped, when a step is not feasible.
  bool Follow(const std::vector<Configuration>& path) {
    Clock::time_point last = Clock::now();
    const int n = static_cast<int>(path.size());
    int k = 0;
    bool ok = true;
    while (k < n - 1 && !stopped_) {
      int j = k + 1;
      while (j < n - 1 && WithinOneStep(C_, path[j + 1])) ++j;
      bool moved = false;
      // The jump, then (when it is one) the single knot on.
      const std::vector<int> tries =
          j > k + 1 ? std::vector<int>{j, k + 1} : std::vector<int>{k + 1};
      for (int to : tries) {
        FeasibilityResult f = checker_->Check(path[to], full_);
        if (!f.feasible ||
            !checker_->CheckMotion(C_, path[to], motion_).feasible) {
          continue;
        }
        Advance(path[to], MostMovedSection(C_, path[to], true),
                std::move(f.contacts), &last);
        k = to;
        moved = true;
        break;
      }
      // Only once the target mesh has changed: on a fixed mesh a knot of
      // the way is as feasible as when the arm was there.
      if (!moved && options_.retrace_through_target_updates &&
          result_.target_rebuilds > 0) {
        moved = BackOutAlong(path, &k, &last);
      }
      if (!moved) {
        ok = false;
        break;
      }
    }
    planning_s_ += Seconds(last, Clock::now());
    return ok && !stopped_;
  }

  // True when f is infeasible by penetration of the target alone: every
  // section checked, none meeting an obstacle or another section.
  static bool PenetratesTargetOnly(const FeasibilityResult& f) {
    if (f.feasible) return false;
    for (const SectionFeasibility& s : f.sections) {
      if (!s.checked || s.obstacle.found() || !s.self_collisions.empty()) {
        return false;
      }
    }
    return true;
  }

  // BackOutAlong (PlannerOptions::retrace_through_target_updates): a
  // newer target mesh (a fused one: observed surface and unseen frontier,
  // grown by their margins) may reach into knots the arm has already been
  // at, so that Follow cannot check its way along them. But `path` is the
  // arm's own way (Retrace, ReturnToBestAttempt): the target was not where
  // the arm then was (up to the penetration tolerance those knots were
  // checked with), whatever the newer mesh says. So the arm goes on knot by
  // knot, each knot and every sample of each motion (as fine as
  // CheckMotion's) clear of obstacles and of itself, penetration of the
  // target allowed, until a knot is feasible against the newest mesh. True
  // with the arm there or at the path's end (*k its index); false, the arm
  // where it stopped, when an obstacle or the arm itself is in the way.
  bool BackOutAlong(const std::vector<Configuration>& path, int* k,
                    Clock::time_point* last) {
    FeasibilityRequest whole = full_;
    whole.verdict_only = false;
    whole.stop_at_first_infeasible_section = false;
    whole.last_section = -1;
    // The motion's samples need the verdict per section, not contacts.
    FeasibilityRequest between = whole;
    between.compute_contacts = false;
    between.gap_range = 0.0;
    const int n = static_cast<int>(path.size());
    // Only from a knot of the way: each motion is then one the arm made.
    if (ConfigurationDistance(arm_, C_, path[*k]) != 0.0) return false;
    for (int to = *k + 1; to < n && !stopped_; ++to) {
      FeasibilityResult f = checker_->Check(path[to], whole);
      if (!f.feasible && !PenetratesTargetOnly(f)) return false;
      const double d = ConfigurationDistance(arm_, C_, path[to]);
      const int samples = std::max(
          16, static_cast<int>(std::ceil(d / motion_.max_displacement)));
      for (int i = 1; i < samples; ++i) {
        const FeasibilityResult g = checker_->Check(
            Interpolate(C_, path[to], double(i) / samples), between);
        if (!g.feasible && !PenetratesTargetOnly(g)) return false;
      }
      const bool clear = f.feasible;
      Advance(path[to], MostMovedSection(C_, path[to], true),
              std::move(f.contacts), last);
      ++result_.back_out_knots;
      *k = to;
      if (clear) return !stopped_;
    }
    return *k == n - 1 && !stopped_;
  }

  // An attempt of the plan: the knots from its turned stick to its end,
  // section 1's plane, and Tighten's cost at its end (GraspCost).
  struct AttemptRecord {
    int attempt = 0;  // 1-based, as PlanResult::attempts counts.
    int begin = 0;
    int end = 0;
    double phi = 0.0;
    double cost = 0.0;
  };

  // Records the attempt that began at knot `begin` in plane `phi` and has
  // just ended; a closed one needs no record (the plan ends there).
  void RecordAttempt(int begin, double phi, std::vector<AttemptRecord>* out) {
    if (!options_.return_to_best_attempt || stopped_ || Closed()) return;
    FeasibilityRequest gaps = full_;
    gaps.gap_range = options_.tighten_range;
    bool closure = false;
    const FeasibilityResult f = checker_->Check(C_, gaps);
    if (!f.feasible) return;  // Cannot happen: every knot is checked.
    AttemptRecord r;
    r.attempt = result_.attempts;
    r.begin = begin;
    r.end = static_cast<int>(result_.knots.size()) - 1;
    r.phi = phi;
    r.cost = GraspCost(f, ForceClosureOptions(), &closure);
    out->push_back(r);
  }

  // ReturnToBestAttempt: when the plan ends open after its regrasps and an
  // earlier attempt ended nearer to closure than the last, the arm
  // retraces the last attempt to its turned stick, turns to that attempt's
  // plane and follows its knots again. True when the arm is then at the end
  // of the attempt that came nearest (also when that was the last one);
  // false when there is none, or a step was not feasible (the target may
  // have changed) and the arm stopped on the way.
  bool ReturnToBestAttempt(const std::vector<AttemptRecord>& ended) {
    if (ended.size() < 2 || stopped_ || TooManyKnots() || Closed()) {
      return false;
    }
    const AttemptRecord& last = ended.back();
    if (last.end != static_cast<int>(result_.knots.size()) - 1) return false;
    int best = static_cast<int>(ended.size()) - 1;
    for (int a = 0; a + 1 < static_cast<int>(ended.size()); ++a) {
      if (ended[a].cost < ended[best].cost - 1e-12) best = a;
    }
    if (best == static_cast<int>(ended.size()) - 1) return true;
    const AttemptRecord& to = ended[best];
    std::vector<Configuration> path;
    for (int k = to.begin; k <= to.end; ++k) {
      path.push_back(result_.knots[k].C);
    }
    if (!Retrace(last.begin) || !TwistTo(to.phi) || !Follow(path)) {
      return false;
    }
    result_.returned_to_attempt = to.attempt;
    return true;
  }

  // A section curls toward its frame's x (φ = 0). Before wrapping, the
  // straight stick C0 turns about its own axis (section 1's φ; the stick
  // does not move, only every section's bending plane turns) so that its
  // planes bend toward the target: by π when the target lies on the other
  // side, and on to face the target's centroid (FacingPhi) when that plane
  // cuts a contour at least (1 + min_facing_gain) times longer. A small
  // misalignment keeps the plane the clutter was entered in.
  std::optional<double> TargetSidePhi() const {
    const std::optional<double> facing =
        FacingPhi(arm_, C_, scene_.target.mesh_W, options_.min_facing_turn);
    if (!facing) return std::nullopt;
    const SectionPlane plane = ComputeSectionPlane(ComputeFrames(arm_, C_), 0);
    std::optional<double> side;  // The φ bending toward the target's side.
    if ((centroid_W_ - plane.origin_W).dot(plane.x_W) >= 0.0) {
      side = C_[0].phi;
    } else {
      const SectionLimits& lim = arm_.sections[0];
      for (double phi : {C_[0].phi + M_PI, C_[0].phi - M_PI}) {
        if (phi >= lim.phi_min && phi <= lim.phi_max) {
          side = phi;
          break;
        }
      }
    }
    if (side && CutPerimeter(*facing) <
                    (1.0 + options_.min_facing_gain) * CutPerimeter(*side)) {
      if (*side == C_[0].phi) return std::nullopt;
      return side;
    }
    return facing;
  }

  // The length of the longest contour section 1's plane cuts from the
  // target when section 1's φ is `phi`.
  double CutPerimeter(double phi) const {
    Configuration C = C_;
    C[0].phi = phi;
    const CrossSection cut = CutInFirstPlane(C);
    double longest = 0.0;
    for (const CrossSectionPolyline& poly : cut.polylines) {
      double length = 0.0;
      const int n = poly.num_vertices();
      for (int k = 0; k < poly.num_segments(); ++k) {
        length +=
            (poly.vertices[(k + 1) % n].p_W - poly.vertices[k].p_W).norm();
      }
      longest = std::max(longest, length);
    }
    return longest;
  }

  void TurnToTargetSide() {
    if (!options_.bend_toward_target) return;
    const std::optional<double> phi = TargetSidePhi();
    if (phi) TwistTo(*phi);
  }

  // Turns section 1's φ to `phi` in knots of at most max_twist_per_knot (a
  // straight stick does not move, only its bending planes turn). False when
  // `phi` is outside section 1's limits or a knot of the turn is not
  // feasible (it stops at the last feasible one).
  bool TwistTo(double phi) {
    const SectionLimits& lim = arm_.sections[0];
    if (phi < lim.phi_min || phi > lim.phi_max) return false;
    Clock::time_point last = Clock::now();
    const double from = C_[0].phi;
    const int steps = static_cast<int>(
        std::ceil(std::abs(phi - from) / options_.max_twist_per_knot));
    for (int k = 1; k <= steps; ++k) {
      Configuration C_new = C_;
      C_new[0].phi = from + (phi - from) * k / steps;
      const FeasibilityResult f = checker_->Check(C_new, full_);
      if (!f.feasible || !checker_->CheckMotion(C_, C_new, motion_).feasible) {
        return false;
      }
      if (!Advance(std::move(C_new), 0, f.contacts, &last)) return false;
    }
    return true;
  }

  // Algorithm 1: sweeps of Algorithm 2 (repaired by Algorithm 3) over the
  // sections until a whole sweep has every section paused.
  void Sweep() {
    std::vector<int> moves_left(n_);
    for (int i = 0; i < n_; ++i) {
      moves_left[i] = StepBudget(arm_.sections[i], options_.step);
    }
    KnotRequest request;
    // A regrasp's sweeps may order the vertices otherwise than the first's.
    request.strategy = sweep_strategy_;
    request.step = options_.step;
    request.repair_tries = options_.repair_tries;
    request.aim_gap = options_.aim_gap;
    request.motion_resolution = options_.motion_resolution;
    request.candidate_spacing =
        options_.candidate_spacing_steps * options_.step.length;
    request.probe_small_steps = options_.probe_small_steps;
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
        KnotAttempt attempt = GenerateKnot(*checker_, *xmesh_, *normals_, C_, i,
                                           request, &rng, &reach_memo_);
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
      if (all_paused && !stopped_ && !TooManyKnots() &&
          ProbeBesideTarget(request, &moves_left, &rng, &time_since_knot)) {
        all_paused = false;
      }
      if (all_paused || TooManyKnots()) break;
    }
  }

  // When no section moved in a whole sweep, a section behind the tip probes
  // (KnotRequest::explore_unseen): the one whose tip lies nearest the
  // target's centroid first. A long arm's tip often reaches past the
  // target, which then lies unseen beside the sections behind it; curling
  // the section beside it swings the tip and its camera round it. True when
  // a section moved.
  bool ProbeBesideTarget(KnotRequest request, std::vector<int>* moves_left,
                         std::mt19937_64* rng, double* time_since_knot) {
    if (!options_.probe_with_tip || !options_.probe_with_any_section) {
      return false;
    }
    const Clock::time_point t0 = Clock::now();
    const std::vector<Eigen::Vector3d> tips_W = TipPoints(arm_, C_);
    std::vector<int> order;
    for (int i = 0; i + 1 < n_; ++i) {
      if ((*moves_left)[i] > 0) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return (tips_W[a] - centroid_W_).squaredNorm() <
             (tips_W[b] - centroid_W_).squaredNorm();
    });
    request.explore_unseen = true;
    request.probe_when_unreachable = options_.probe_when_unreachable;
    for (int i : order) {
      KnotAttempt attempt = GenerateKnot(*checker_, *xmesh_, *normals_, C_, i,
                                         request, rng, &reach_memo_);
      ++result_.outcome_counts[static_cast<int>(attempt.outcome)];
      if (!attempt.moved()) continue;
      const double dt = Seconds(t0, Clock::now());
      planning_s_ += dt;
      *time_since_knot += dt;
      --(*moves_left)[i];
      paused_[i] = false;
      C_ = attempt.C_new;
      contacts_ = attempt.contacts;
      stopped_ = !Emit(attempt.C_new, i, std::move(attempt.contacts),
                       *time_since_knot, attempt.explored);
      *time_since_knot = 0.0;
      return true;
    }
    const double dt = Seconds(t0, Clock::now());
    planning_s_ += dt;
    *time_since_knot += dt;
    return false;
  }

  bool TooManyKnots() const {
    return static_cast<int>(result_.knots.size()) > options_.max_knots;
  }

  // True when the arm touches the target and some of the target was seen.
  bool TouchesSeenTarget() const {
    const std::vector<std::uint8_t>& seen = scene_.target.mesh_W.visible;
    return !contacts_.empty() &&
           std::find(seen.begin(), seen.end(), 1) != seen.end();
  }

  // True when the arm touches a target it has seen, or (with
  // options_.close_when_near) lies within tighten_range of it: a loop
  // that passed round the target a few centimetres off has something to
  // close on even before it touches.
  bool NearSeenTarget() const {
    if (TouchesSeenTarget()) return true;
    const std::vector<std::uint8_t>& seen = scene_.target.mesh_W.visible;
    if (!options_.close_when_near ||
        std::find(seen.begin(), seen.end(), 1) == seen.end()) {
      return false;
    }
    FeasibilityRequest gaps = full_;
    gaps.gap_range = options_.tighten_range;
    const FeasibilityResult f = checker_->Check(C_, gaps);
    for (double g : f.target_gaps) {
      if (g < options_.tighten_range) return true;
    }
    return false;
  }

  // True when the current knot's contacts are in force closure.
  bool Closed() const {
    return !contacts_.empty() &&
           EvaluateForceClosure(ToGraspContacts(contacts_),
                                ForceClosureOptions())
               .force_closure;
  }

  ForceClosureRequest ForceClosureOptions() const {
    ForceClosureRequest fc;
    fc.friction = scene_.contact.friction;
    fc.cone_edges = options_.cone_edges;
    fc.centroid_W = centroid_W_;
    fc.radius = radius_;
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
    if (stopped_ || options_.squeeze_rounds <= 0 || !NearSeenTarget()) {
      return;
    }
    auto on_section = [](const std::vector<Contact>& cs, int i) {
      return std::count_if(cs.begin(), cs.end(),
                           [i](const Contact& c) { return c.section == i; });
    };
    Clock::time_point last = Clock::now();
    for (int round = 0; round < options_.squeeze_rounds && !stopped_; ++round) {
      if (Closed()) break;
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
          if (!SnapWithinLimits(arm_, &C_new)) break;  // E.g. κ·s reaching 2π.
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

  // CloseGap (not in the paper; docs/planner.md): when the contacts still
  // fall short of force closure and all push the target one way, the
  // target could slip out on the other side. The section nearest that side
  // moves, in small feasible steps of its own length and curvature or of
  // the section before it, to come closest to the target's extreme point
  // there, until it touches (a contact on it within the aim's reach) or no
  // step brings it closer.
  void CloseGap() {
    if (stopped_ || options_.close_gap_rounds <= 0 || contacts_.empty()) {
      return;
    }
    const TriangleMesh& target = scene_.target.mesh_W;
    const ForceClosureRequest fc = ForceClosureOptions();
    Clock::time_point last = Clock::now();
    for (int round = 0; round < options_.close_gap_rounds && !stopped_;
         ++round) {
      if (Closed()) break;
      Eigen::Vector3d push = Eigen::Vector3d::Zero();
      for (const Contact& c : contacts_) push -= c.normal_W;
      // Balanced contacts (e.g. a ring in one plane): no side to close.
      if (push.norm() < 0.25 * contacts_.size()) break;
      const Eigen::Vector3d side = push.normalized();
      // The target's extreme seen point on that side.
      int extreme = -1;
      double best = -1e300;
      for (int v = 0; v < target.num_vertices(); ++v) {
        if (!target.visible.empty() && !target.visible[v]) continue;
        const double h = (target.vertices[v] - fc.centroid_W).dot(side);
        if (h > best) best = h, extreme = v;
      }
      if (extreme < 0) break;
      const Eigen::Vector3d aim_W = target.vertices[extreme];
      auto distance = [&](const Configuration& C, int k) {
        const ArmFrames frames = ComputeFrames(arm_, C);
        double d = 1e300;
        constexpr int kSamples = 16;
        for (int q = 0; q <= kSamples; ++q) {
          const double t = C[k].length * q / kSamples;
          d = std::min(d, (BackbonePoint(frames, C, k, t) - aim_W).norm() -
                              arm_.sections[k].radius);
        }
        return d;
      };
      int nearest = 0;
      double nearest_d = distance(C_, 0);
      for (int k = 1; k < n_; ++k) {
        const double d = distance(C_, k);
        if (d < nearest_d) nearest = k, nearest_d = d;
      }
      const double reach = scene_.contact.distance;  // d_contact.
      bool moved = false;
      for (int step = 0; step < options_.close_gap_steps && !stopped_; ++step) {
        const double now = distance(C_, nearest);
        if (now < reach) break;
        std::optional<Configuration> best_C;
        FeasibilityResult best_f;
        double best_d = now - 1e-4;
        for (int k : {nearest, nearest - 1}) {
          if (k < 0) continue;
          const double dk = 0.25 * options_.step.curvature;
          const double ds = 0.5 * options_.step.length;
          for (auto [dkappa, dlength] :
               {std::pair{dk, 0.0}, {-dk, 0.0}, {0.0, ds}, {0.0, -ds}}) {
            Configuration C_new = C_;
            C_new[k].curvature += dkappa;
            C_new[k].length += dlength;
            if (!SnapWithinLimits(arm_, &C_new)) continue;
            const double d = distance(C_new, nearest);
            if (d >= best_d) continue;
            FeasibilityResult f = checker_->Check(C_new, full_);
            if (!f.feasible ||
                !checker_->CheckMotion(C_, C_new, motion_).feasible) {
              continue;
            }
            best_d = d;
            best_C = std::move(C_new);
            best_f = std::move(f);
          }
        }
        if (!best_C) break;
        moved = true;
        if (!Advance(std::move(*best_C), nearest, best_f.contacts, &last)) {
          break;
        }
      }
      if (!moved) break;
    }
    planning_s_ += Seconds(last, Clock::now());
  }

  // Conform (not in the paper; docs/planner.md): Algorithm 2 moves one
  // section toward one vertex, so a section behind the tip that lies along
  // the target cannot curl onto it without swinging the wrapped sections
  // after it into the target, and the sweeps stop short. Conform lays the
  // whole arm along the seen contour in section 1's plane (FitArmToContour)
  // and steps every section toward that fit at once, within the step sizes,
  // refitting after each knot as the view grows. It stops at force closure,
  // when the fit is reached, or when no step toward it (full, half or
  // quarter) is feasible.
  void Conform() {
    if (stopped_ || options_.conform_steps <= 0) return;
    ContourFitRequest fit_request;
    // In the plane; the 3-D gap is never larger, and can be smaller where
    // the surface leans over the plane.
    fit_request.gap = 0.75 * scene_.contact.distance;
    fit_request.clearance = 0.5 * scene_.contact.distance;
    RepairRequest repair;
    repair.max_tries = options_.repair_tries;
    repair.step = options_.step;
    const int patience = options_.conform_patience;
    FeasibilityRequest gaps = full_;
    gaps.gap_range = options_.tighten_range;
    double best_gap_sum = INFINITY;
    int best_k = 0;
    bool stalled = false;
    Clock::time_point last = Clock::now();
    for (int k = 0; k < options_.conform_steps && !stopped_ && !stalled; ++k) {
      if (Closed()) break;
      const CrossSection cut = CutInFirstPlane(C_);
      const int best = WrappedPolyline(cut, C_);
      if (best < 0) break;
      const ContourFitResult fit =
          FitArmToContour(arm_, C_, cut.polylines[best], fit_request);
      if (fit.sections_on_contour == 0) break;
      // The largest step toward the fit within the step sizes.
      double u = 1.0;
      for (int i = 0; i < n_; ++i) {
        const SectionConfig& a = C_[i];
        const SectionConfig& b = fit.C[i];
        auto limit = [&u](double delta, double step) {
          if (std::abs(delta) > step) u = std::min(u, step / std::abs(delta));
        };
        limit(b.length - a.length, options_.step.length);
        limit(b.curvature - a.curvature, options_.step.curvature);
        limit(WrapAngle(b.phi - a.phi), options_.step.phi);
      }
      if (ConfigurationDistance(arm_, C_, fit.C) < 1e-4) break;  // Reached.
      bool moved = false;
      for (double f : {1.0, 0.5, 0.25}) {
        Configuration C_new = Interpolate(C_, fit.C, u * f);
        if (!SnapWithinLimits(arm_, &C_new)) continue;
        FeasibilityResult check = checker_->Check(C_new, gaps);
        if (!check.feasible) {
          // Algorithm 3 on the sections the step pushed into something.
          RepairResult repaired =
              RepairConfiguration(*checker_, C_new, check, repair);
          if (repaired.repaired && SnapWithinLimits(arm_, &repaired.C)) {
            C_new = std::move(repaired.C);
            check = checker_->Check(C_new, gaps);
          }
        }
        if (ConfigurationDistance(arm_, C_, C_new) < 1e-5) continue;
        if (!check.feasible ||
            !checker_->CheckMotion(C_, C_new, motion_).feasible) {
          continue;
        }
        moved = true;
        const int section = MostMovedSection(C_, C_new, false);
        // The refitted target moves as the arm and its view do, so the
        // distance to it always shrinks; what must shrink is the arm's gap
        // to the target. Stop once conform_patience knots close no
        // millimetre of it.
        double gap_sum = 0.0;
        for (double g : check.target_gaps) {
          gap_sum += std::clamp(g, 0.0, options_.tighten_range);
        }
        Advance(std::move(C_new), section, std::move(check.contacts), &last);
        if (gap_sum < best_gap_sum - 1e-3) {
          best_gap_sum = gap_sum, best_k = k;
        } else if (k - best_k >= patience) {
          stalled = true;
        }
        break;
      }
      if (!moved) break;
    }
    planning_s_ += Seconds(last, Clock::now());
  }

  // Planes of section 1 closer than this (radians) count as the same one.
  static constexpr double kSamePlane = 0.15;

  // True when the plane of section 1 at `phi` is within `tolerance`
  // radians of one of `planes`.
  static bool NearAny(double phi, const std::vector<double>& planes,
                      double tolerance) {
    return std::any_of(planes.begin(), planes.end(), [&](double t) {
      return std::abs(WrapAngle(phi - t)) < tolerance;
    });
  }

  // The target's cut by section k's plane at C (0-based; 0: section 1's).
  CrossSection CutInPlane(const Configuration& C, int k) const {
    return xmesh_->Compute(ComputeSectionPlane(ComputeFrames(arm_, C), k));
  }
  CrossSection CutInFirstPlane(const Configuration& C) const {
    return CutInPlane(C, 0);
  }

  // The polyline of `cut` nearest a section tip at C (the one the arm
  // wraps), or −1 when there is none with two vertices.
  int WrappedPolyline(const CrossSection& cut, const Configuration& C) const {
    int best = -1;
    double best_d = INFINITY;
    for (const Eigen::Vector3d& tip : TipPoints(arm_, C)) {
      const PolylineSelection sel = SelectWrappedPolyline(cut, tip);
      if (sel.index >= 0 && sel.closest.distance < best_d) {
        best = sel.index, best_d = sel.closest.distance;
      }
    }
    if (best < 0 || cut.polylines[best].num_vertices() < 2) return -1;
    return best;
  }

  // FitArmToContour's fit of the seen contour in section 1's plane at C,
  // with its sections `gap_factor` × d_contact off the contour, within the
  // limits; nullopt when nothing seen is fitted.
  std::optional<ContourFitResult> FitSeenContour(const Configuration& C,
                                                 double gap_factor) const {
    return FitSeenCut(C, 0, CutInFirstPlane(C), gap_factor);
  }

  // The fit of the seen contour by the sections from `first` on, the
  // earlier ones as at C, with `cut` the cross-section in section `first`'s
  // plane at C, `gap_factor` × d_contact off the contour, within the
  // limits; nullopt when nothing seen is fitted.
  std::optional<ContourFitResult> FitSeenCut(const Configuration& C, int first,
                                             const CrossSection& cut,
                                             double gap_factor) const {
    const int best = WrappedPolyline(cut, C);
    if (best < 0) return std::nullopt;
    ContourFitRequest request;
    request.gap = gap_factor * scene_.contact.distance;
    request.clearance = (gap_factor - 0.25) * scene_.contact.distance;
    request.first_section = first;
    ContourFitResult fit =
        FitArmToContour(arm_, C, cut.polylines[best], request);
    if (fit.sections_on_contour == 0 || !SnapWithinLimits(arm_, &fit.C)) {
      return std::nullopt;
    }
    return fit;
  }

  // Appends to `fits` the fits of the sections from k on (k ≥ 2) at C, in
  // section k's plane as it is and turned to face the target's centroid,
  // at each of approach_gap_factors (explore_suffix_fits).
  void AddSuffixFits(const Configuration& C,
                     std::vector<Configuration>* fits) const {
    for (int k = 1; options_.explore_suffix_fits && k < n_; ++k) {
      std::vector<double> phis = {C[k].phi};
      const std::optional<double> facing = SuffixFacingPhi(C, k);
      if (facing && std::abs(*facing - C[k].phi) > 1e-6) {
        phis.push_back(*facing);
      }
      for (double phi : phis) {
        Configuration turned = C;
        turned[k].phi = phi;
        // One cut of the plane for every gap factor.
        const CrossSection cut = CutInPlane(turned, k);
        for (double factor : options_.approach_gap_factors) {
          std::optional<ContourFitResult> fit =
              FitSeenCut(turned, k, cut, factor);
          if (fit) fits->push_back(std::move(fit->C));
        }
      }
    }
  }

  // Appends to `fits` the bend-in fits (explore_bend_in_fits): section
  // k−1 bent over a grid of curvatures, φ and lengths, so that section k
  // starts across the stick's axis, and the sections from k on fitted in
  // section k's plane turned to face the target's centroid. An arm whose
  // base points along a tall target (bottle_bin) wraps only this way.
  void AddBendInFits(const Configuration& C,
                     std::vector<Configuration>* fits) const {
    const int kCurvatures = 4, kPhis = 8;
    for (int k = 1; k < n_; ++k) {
      const SectionLimits& lim = arm_.sections[k - 1];
      for (double length : {C[k - 1].length, lim.length_max}) {
        for (int a = 1; a <= kCurvatures; ++a) {
          for (int b = 0; b < kPhis; ++b) {
            Configuration bent = C;
            bent[k - 1].length = length;
            bent[k - 1].curvature = lim.curvature_max * a / kCurvatures;
            bent[k - 1].phi = C[k - 1].phi + 2.0 * M_PI * b / kPhis;
            if (!SnapWithinLimits(arm_, &bent)) continue;
            const std::optional<double> facing = SuffixFacingPhi(bent, k);
            if (!facing) continue;
            bent[k].phi = *facing;
            std::optional<ContourFitResult> fit =
                FitSeenCut(bent, k, CutInPlane(bent, k),
                           options_.approach_gap_factors.front());
            if (fit) fits->push_back(std::move(fit->C));
          }
        }
      }
    }
  }

  // The φ of section k that turns its plane, about its base tangent, to
  // contain the target's centroid on its bending side; nullopt when the
  // centroid lies on that tangent or no such φ is within the limits.
  std::optional<double> SuffixFacingPhi(const Configuration& C, int k) const {
    const SectionPlane plane = ComputeSectionPlane(ComputeFrames(arm_, C), k);
    const Eigen::Vector3d d = centroid_W_ - plane.origin_W;
    const double x = d.dot(plane.x_W), y = d.dot(plane.normal_W);
    if (std::hypot(x, y) < 1e-9) return std::nullopt;
    const double misalignment = std::atan2(y, x);
    const SectionLimits& lim = arm_.sections[k];
    std::optional<double> best;
    double best_alignment = -INFINITY;
    // Which sign of φ turns x toward the normal is the kinematics'.
    for (double turn : {misalignment, -misalignment}) {
      for (double wrap : {0.0, 2.0 * M_PI, -2.0 * M_PI}) {
        const double phi = C[k].phi + turn + wrap;
        if (phi < lim.phi_min || phi > lim.phi_max) continue;
        Configuration turned = C;
        turned[k].phi = phi;
        const double alignment =
            d.dot(ComputeSectionPlane(ComputeFrames(arm_, turned), k).x_W);
        if (alignment > best_alignment + 1e-12) {
          best_alignment = alignment, best = phi;
        }
      }
    }
    return best;
  }

  // ApproachFit (not in the paper; docs/planner.md): the fit of the seen
  // contour in section 1's plane, at the smallest of approach_gap_factors
  // whose fit is feasible in 3-D (the planar fit often presses into a
  // surface that leans over the plane), is reached along a path planned in
  // configuration space (PlanConfigurationPath): Conform's straight steps
  // toward a fit are blocked when the tip must first swing round the
  // target or away from the clutter beyond it.
  void ApproachFit() {
    if (stopped_) return;
    Clock::time_point last = Clock::now();
    std::optional<Configuration> goal;
    for (double factor : options_.approach_gap_factors) {
      std::optional<ContourFitResult> fit = FitSeenContour(C_, factor);
      if (fit && checker_->IsFeasible(fit->C)) {
        goal = std::move(fit->C);
        break;
      }
    }
    if (!goal) {
      planning_s_ += Seconds(last, Clock::now());
      return;
    }
    ConfigurationPathRequest request;
    request.step = options_.step;
    request.max_samples = options_.approach_samples;
    request.motion_resolution = options_.motion_resolution;
    const ConfigurationPathResult path =
        PlanConfigurationPath(*checker_, C_, *goal, request, &approach_rng_);
    for (size_t k = 1; path.found && k < path.path.size() && !stopped_; ++k) {
      FeasibilityResult f = checker_->Check(path.path[k], full_);
      if (!f.feasible) break;  // Cannot happen: the path's knots are checked.
      const int section = MostMovedSection(C_, path.path[k], true);
      if (!Advance(path.path[k], section, std::move(f.contacts), &last)) break;
    }
    planning_s_ += Seconds(last, Clock::now());
  }

  // ExploreForClosure (not in the paper; docs/planner.md): where the
  // approach to a fit found no path and the local phases stall, a tree of
  // feasible configurations grows from the arm, every edge a feasible
  // motion of at most kExploreEdgeSteps steps, so every node is reachable.
  // Its samples lie around a fit of the seen contour (an attractor,
  // feasible or not) or around the best node so far; each node is weighed
  // by GraspCost. An edge is checked as a motion only when its node would
  // become the best (explore_lazy_edges): almost every edge passes, and
  // the checks of all of them were most of a plan's time. It stops at a
  // closed grasp with ε ≥ tighten_epsilon or
  // after explore_samples samples (a tree with no closed node then grows
  // as many more around the bend-in fits); the arm then goes to the best
  // node along the tree, at most one step per knot.
  static constexpr double kExploreEdgeSteps = 2.0;
  void ExploreForClosure() {
    const Clock::time_point t0 = Clock::now();
    const ForceClosureRequest fc = ForceClosureOptions();
    FeasibilityRequest gaps = full_;
    gaps.gap_range = options_.tighten_range;
    FeasibilityRequest gaps_again = gaps;
    gaps_again.counts_as_check = false;
    bool closure = false;
    std::vector<Configuration> attractors;
    for (double factor : options_.approach_gap_factors) {
      std::optional<ContourFitResult> fit = FitSeenContour(C_, factor);
      if (fit) attractors.push_back(std::move(fit->C));
    }
    // The distal sections' own wraps (explore_suffix_fits).
    AddSuffixFits(C_, &attractors);
    std::vector<Configuration> nodes = {C_};
    std::vector<int> parents = {-1};
    // Lazy edges: whether the motion from a node's parent was checked, and
    // whether the node is known unreachable (a failed edge on its way).
    std::vector<char> edge_checked = {1};
    std::vector<char> dead = {0};
    // The nearest node of every sample; a scan of every node was most of
    // the phase's time at tens of thousands of samples.
    ConfigurationNearestTree index(options_.step);
    index.Add(C_);
    // True when every edge from the root to node j is a feasible motion,
    // checking those not checked yet, root side first; a failed edge kills
    // its node and every node grown from it (they come after it).
    auto reachable = [&](int j) {
      std::vector<int> way;
      for (int k = j; k > 0 && !edge_checked[k]; k = parents[k]) {
        way.push_back(k);
      }
      for (auto it = way.rbegin(); it != way.rend(); ++it) {
        const int k = *it;
        if (checker_->CheckMotion(nodes[parents[k]], nodes[k], motion_)
                .feasible) {
          edge_checked[k] = 1;
          continue;
        }
        dead[k] = 1;
        index.Disable(k);
        for (size_t m = k + 1; m < nodes.size(); ++m) {
          if (dead[parents[m]] && !dead[m]) {
            dead[m] = 1;
            index.Disable(static_cast<int>(m));
          }
        }
        return false;
      }
      return true;
    };
    int best = 0;
    // The best node's hull: its facets bound a new node's cost without a
    // hull (GraspCostLowerBound), and only a node the bound leaves able to
    // beat the best gets one, so the tree and its best node are those of
    // weighing every node exactly.
    ForceClosureResult best_hull;
    double best_J =
        GraspCost(checker_->Check(C_, gaps), fc, &closure, &best_hull);
    // The hulls the nodes weighed, and for each node the one its cost is
    // bounded with besides the best's: its own, else its parent's (a node's
    // contacts are near its parent's, so its parent's facets bound it
    // tightly where the best's may not). -1: none.
    std::vector<ForceClosureResult> hulls;
    std::vector<int> hull_of_node = {-1};
    if (!best_hull.near_facet_normals.empty()) {
      hulls.push_back(best_hull);
      hull_of_node[0] = 0;
    }
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, options_.explore_spread_steps);
    ExploreYields yields;
    bool best_closed = closure;
    // Grows the tree by up to explore_samples samples, those of the fits
    // around `fits`, until a closed node with ε ≥ tighten_epsilon.
    auto grow = [&](const std::vector<Configuration>& fits) {
      for (int k = 0; k < options_.explore_samples; ++k) {
        const double fit_share =
            options_.explore_adaptive_fit_share
                ? ExploreFitShare(yields, options_.explore_min_fit_share)
                : 0.5;
        const bool to_fit = !fits.empty() && unit(approach_rng_) < fit_share;
        const Configuration& centre =
            to_fit
                ? fits[static_cast<size_t>(unit(approach_rng_) * fits.size()) %
                       fits.size()]
                : nodes[best];
        // Around the best node, some samples move two neighbouring sections
        // only: a pressed arm has few directions that free every section.
        const bool sparse = !to_fit && options_.explore_sparse_share > 0.0 &&
                            unit(approach_rng_) < options_.explore_sparse_share;
        const int first =
            sparse ? static_cast<int>(unit(approach_rng_) * n_) % n_ : 0;
        const int last = sparse ? std::min(first + 1, n_ - 1) : n_ - 1;
        const Configuration q =
            Clamp(arm_, PerturbSections(centre, first, last, options_.step,
                                        &gauss, &approach_rng_));
        ++(to_fit ? yields.fit_drawn : yields.best_drawn);
        const ConfigurationNearestTree::Neighbour nearest = index.Nearest(q);
        if (nearest.index < 0) break;  // The root is never dead.
        const int near = nearest.index;
        const double near_d = nearest.distance;
        if (near_d < 1e-9) continue;
        Configuration next =
            near_d <= kExploreEdgeSteps
                ? q
                : Interpolate(nodes[near], q, kExploreEdgeSteps / near_d);
        if (!SnapWithinLimits(arm_, &next)) continue;
        // Most samples are infeasible: the boolean check says so soonest.
        if (!checker_->IsFeasible(next)) continue;
        // With the bounds, contacts first (full_ measures no gaps): a node
        // whose contacts alone bound its cost above the best's never has its
        // gaps measured (bisections, most of a detailed check's time).
        const bool bounds = options_.tighten_bound_hulls;
        FeasibilityResult f = checker_->Check(next, bounds ? full_ : gaps);
        if (!f.feasible) continue;
        ++(to_fit ? yields.fit_feasible : yields.best_feasible);
        const bool lazy = options_.explore_lazy_edges;
        if (!lazy &&
            !checker_->CheckMotion(nodes[near], next, motion_).feasible) {
          continue;
        }
        nodes.push_back(next);
        parents.push_back(near);
        edge_checked.push_back(lazy ? 0 : 1);
        dead.push_back(0);
        index.Add(next);
        hull_of_node.push_back(hull_of_node[near]);
        if (bounds) {
          const ForceClosureResult* parent_hull =
              hull_of_node[near] >= 0 ? &hulls[hull_of_node[near]] : nullptr;
          // Every gap only adds to the cost: the contacts bound it first.
          const double part =
              ContactsCostLowerBound(f, fc, best_hull, parent_hull);
          if (part >= best_J) continue;
          // The same configuration again (not a check of its own): the
          // checker's memo has all but the gaps.
          f = checker_->Check(next, gaps_again);
          if (GapSum(f) + part >= best_J) continue;
        }
        ForceClosureResult hull;
        const double J = GraspCost(f, fc, &closure, &hull);
        if (bounds && !hull.near_facet_normals.empty()) {
          hull_of_node.back() = static_cast<int>(hulls.size());
          hulls.push_back(hull);
        }
        if (J < best_J && reachable(static_cast<int>(nodes.size()) - 1)) {
          best_J = J;
          best_hull = std::move(hull);
          best = static_cast<int>(nodes.size()) - 1;
          best_closed = closure;
          if (closure && best_hull.epsilon >= options_.tighten_epsilon) break;
        }
      }
    };
    // The samples of one growth into the plan's counts, and a fresh share.
    auto count_yields = [&] {
      result_.explore_fit_samples += yields.fit_drawn;
      result_.explore_fit_feasible += yields.fit_feasible;
      result_.explore_best_samples += yields.best_drawn;
      result_.explore_best_feasible += yields.best_feasible;
      yields = ExploreYields();
    };
    grow(attractors);
    // A tree left open grows on around the bend-in fits: the wraps that
    // turn the distal sections across the stick (explore_bend_in_fits).
    // Plans the first growth closes are unchanged.
    if (!best_closed && options_.explore_bend_in_fits) {
      std::vector<Configuration> bend_ins;
      AddBendInFits(C_, &bend_ins);
      if (!bend_ins.empty()) {
        count_yields();
        grow(bend_ins);
      }
    }
    count_yields();
    if (best == 0) {
      planning_s_ += Seconds(t0, Clock::now());
      return;
    }
    std::vector<Configuration> path;
    for (int j = best; j > 0; j = parents[j]) path.push_back(nodes[j]);
    std::reverse(path.begin(), path.end());
    // The search's time goes to the first knot, as the approach's does.
    Clock::time_point last = t0;
    Configuration from = C_;
    for (const Configuration& to : path) {
      const double d = StepDistance(from, to, options_.step);
      const int pieces = std::max(1, static_cast<int>(std::ceil(d - 1e-9)));
      for (int p = 1; p <= pieces && !stopped_; ++p) {
        Configuration C = Interpolate(from, to, double(p) / pieces);
        if (!SnapWithinLimits(arm_, &C)) return;
        FeasibilityResult f = checker_->Check(C, full_);
        if (!f.feasible) return;
        const int section = MostMovedSection(C_, C, true);
        if (!Advance(C, section, std::move(f.contacts), &last)) return;
      }
      from = to;
    }
  }

  // How much the fit from the stick C_stick turned to `phi` promises: 2
  // when its contacts are in force closure, 1 when it is feasible, and
  // 0.1 per metre of contour it follows; −1 when nothing seen is fitted.
  double FitPromise(const Configuration& C_stick, double phi) const {
    Configuration C = C_stick;
    C[0].phi = phi;
    const double factor = options_.approach_gap_factors.empty()
                              ? 0.75
                              : options_.approach_gap_factors.front();
    const std::optional<ContourFitResult> fit = FitSeenContour(C, factor);
    if (!fit) return -1.0;
    const FeasibilityResult f = checker_->Check(fit->C, full_);
    const bool closes =
        !f.contacts.empty() &&
        EvaluateForceClosure(ToGraspContacts(f.contacts), ForceClosureOptions())
            .force_closure;
    return 0.1 * fit->contour_followed + (closes ? 2.0 : 0.0) +
           (f.feasible ? 1.0 : 0.0);
  }

  // The plane of section 1, among regrasp_planes around its axis within
  // its limits and at least regrasp_plane_separation from those `tried`,
  // whose fit of the seen contour promises most (FitPromise); nullopt when
  // none is feasible or closed (a promise below 1).
  std::optional<double> RankedRegraspPhi(const Configuration& C_stick,
                                         const std::vector<double>& tried) {
    const Clock::time_point t0 = Clock::now();
    const SectionLimits& lim = arm_.sections[0];
    std::optional<double> best;
    double best_promise = 1.0 - 1e-9;
    const int planes = std::max(1, options_.regrasp_planes);
    for (int k = 0; k < planes; ++k) {
      const double phi =
          C_stick[0].phi + 2.0 * M_PI * (k - planes / 2) / planes;
      if (phi < lim.phi_min || phi > lim.phi_max) continue;
      if (NearAny(phi, tried, options_.regrasp_plane_separation)) continue;
      const double promise = FitPromise(C_stick, phi);
      if (promise > best_promise) best_promise = promise, best = phi;
    }
    planning_s_ += Seconds(t0, Clock::now());
    return best;
  }

  // The cost Tighten minimises: the sections' gaps to the
  // target (each up to tighten_range), less twice how near the contacts
  // are to closure (the hull margin capped at ±5 cm, or below it a rank
  // short of 6); a closed grasp gets a bonus that no gap outweighs.
  // `*closure` says whether the contacts are in force closure.
  double GraspCost(const FeasibilityResult& f, const ForceClosureRequest& fc,
                   bool* closure, ForceClosureResult* hull = nullptr) const {
    double sum = 0.0;
    for (double g : f.target_gaps) {
      sum += std::clamp(g, 0.0, options_.tighten_range);
    }
    double m = kNoContactsMargin;
    *closure = false;
    if (hull != nullptr) *hull = ForceClosureResult();
    if (!f.contacts.empty()) {
      const ForceClosureResult r =
          EvaluateForceClosure(ToGraspContacts(f.contacts), fc);
      if (hull != nullptr) *hull = r;
      *closure = r.force_closure;
      // Full rank but no hull (Qhull failed both ways): as far from closure
      // as the clamp goes, not at its edge (margin 0), so that a facet of
      // a nearby hull bounds every full-rank margin (GraspCostLowerBound).
      const bool no_hull = r.wrench_rank == 6 && r.near_facet_normals.empty();
      m = r.wrench_rank < 6 ? RankShortMargin(r.wrench_rank)
          : no_hull         ? -0.05
                            : std::clamp(r.margin, -0.05, 0.05);
    }
    return sum - 2.0 * m - (*closure ? 1.0 : 0.0);
  }

  // GraspCost's margin term without contacts, and with a wrench rank short
  // of 6 (below the clamp, so that no full-rank grasp is costlier).
  static constexpr double kNoContactsMargin = -0.12;
  static double RankShortMargin(int rank) { return -0.05 - 0.01 * (6 - rank); }

  // A lower bound of GraspCost but for its gaps (each only adds to it) from
  // f's contacts: exact without contacts or with a wrench rank short of 6
  // (neither needs a hull), else MarginPartLowerBound's, and −0.1 (the
  // margin clamp, no bonus) for a grasp proved unable to close a closed
  // one's.
  double ContactsCostLowerBound(const FeasibilityResult& f,
                                const ForceClosureRequest& fc,
                                const ForceClosureResult& current,
                                const ForceClosureResult* other) const {
    if (f.contacts.empty()) return -2.0 * kNoContactsMargin;
    const std::vector<GraspContact> contacts = ToGraspContacts(f.contacts);
    const int rank = WrenchRank(contacts, fc);
    if (rank < 6) return -2.0 * RankShortMargin(rank);
    const double part = MarginPartLowerBound(contacts, fc, current, other);
    return part == kImpossible ? -0.1 : part;
  }

  // A lower bound of GraspCost(f) that needs no force-closure hull, from the
  // facets of `current`'s hull (MarginUpperBound); kImpossible when the
  // current grasp is closed and f's contacts are proved not to be (such a
  // move is no Tighten move). Exact (no hull needed) for no contacts.
  // `other`, when given, is one more hull whose facets bound f's margin
  // (any hull's do; a nearby one's tightly): the tighter bound is taken.
  static constexpr double kImpossible = INFINITY;
  double GraspCostLowerBound(const FeasibilityResult& f,
                             const ForceClosureRequest& fc,
                             const ForceClosureResult& current,
                             const ForceClosureResult* other = nullptr) const {
    if (f.contacts.empty()) {
      return current.force_closure ? kImpossible
                                   : GapSum(f) - 2.0 * kNoContactsMargin;
    }
    const double part =
        MarginPartLowerBound(ToGraspContacts(f.contacts), fc, current, other);
    return part == kImpossible ? kImpossible : GapSum(f) + part;
  }

  // GraspCost's gap term: the sections' gaps, each clamped to tighten_range.
  double GapSum(const FeasibilityResult& f) const {
    double sum = 0.0;
    for (double g : f.target_gaps) {
      sum += std::clamp(g, 0.0, options_.tighten_range);
    }
    return sum;
  }

  // A lower bound of GraspCost's margin and closure terms (−2 m − bonus) of
  // non-empty `contacts`, from the facets of `current`'s hull and `other`'s
  // (may be null); kImpossible when `current` is closed and the contacts
  // are proved not to be.
  double MarginPartLowerBound(const std::vector<GraspContact>& contacts,
                              const ForceClosureRequest& fc,
                              const ForceClosureResult& current,
                              const ForceClosureResult* other) const {
    MarginBound b = NearbyMarginUpperBound(contacts, fc, current);
    if (other != nullptr && !other->near_facet_normals.empty()) {
      const MarginBound o = NearbyMarginUpperBound(contacts, fc, *other);
      b.margin_upper = std::min(b.margin_upper, o.margin_upper);
      b.may_close = b.may_close && o.may_close;
    }
    if (current.force_closure && !b.may_close) return kImpossible;
    // The margin term is clamped to ±5 cm, and a rank short of 6 (or a
    // failed hull) gives −5 cm or less: either way at most the clamped
    // bound, which is below 0 when a carried facet of the moved hull
    // proves it open.
    const double m = std::clamp(b.margin_upper, -0.05, 0.05);
    return -2.0 * m - (b.may_close ? 1.0 : 0.0);
  }

  // Tighten (not in the paper; docs/planner.md): a wrapped arm often hangs
  // a few millimetres off the target along most of its length, with its
  // contacts bunched on one or two sections. A pattern search on the sum of
  // the sections' gaps to the target presses the whole arm onto it: each
  // knot takes the best feasible move (one section's curvature, length or
  // φ, or two neighbours' curvatures in opposite senses, which rolls the
  // wrap along the contour) that shrinks the sum; the move size halves
  // when none does. It stops at force closure with ε ≥ tighten_epsilon
  // (a closed grasp with a smaller ε goes on by moves that keep it
  // closed), when no move helps at the smallest size, or after
  // tighten_steps knots. Only an arm that touches
  // a target it has seen tightens on it.
  void Tighten() {
    if (stopped_ || options_.tighten_steps <= 0 || !NearSeenTarget()) {
      return;
    }
    const ForceClosureRequest fc = ForceClosureOptions();
    FeasibilityRequest gaps = full_;
    gaps.gap_range = options_.tighten_range;
    // A move's contacts and gaps matter only when it is feasible.
    FeasibilityRequest move_gaps = gaps;
    move_gaps.details_only_when_feasible = true;
    auto cost = [&](const FeasibilityResult& f, bool* closure,
                    ForceClosureResult* hull = nullptr) {
      return GraspCost(f, fc, closure, hull);
    };
    bool closure = false;
    Clock::time_point last = Clock::now();
    double J = cost(checker_->Check(C_, gaps), &closure);
    double scale = options_.tighten_scale_max;
    const double dk = 0.25 * options_.step.curvature;
    const double ds = 0.5 * options_.step.length;
    const double dphi = 0.5 * options_.step.phi;
    struct Move {
      int a, b;         // Sections moved (b < 0: one).
      double kappa, s;  // Section a's changes; b gets −kappa.
      double phi;
    };
    std::vector<Move> moves;
    for (int i = 0; i < n_; ++i) {
      for (double sign : {1.0, -1.0}) {
        moves.push_back({i, -1, sign * dk, 0.0, 0.0});
        moves.push_back({i, -1, 0.0, sign * ds, 0.0});
        if (i > 0) moves.push_back({i, -1, 0.0, 0.0, sign * dphi});
        if (i + 1 < n_) moves.push_back({i, i + 1, sign * dk, 0.0, 0.0});
      }
    }
    // Each move's last weighed hull: the same move one knot on has nearly
    // its contacts, so its facets bound the move's margin tightly where the
    // current grasp's do not (the move shifted the nearest facet).
    std::vector<ForceClosureResult> move_hulls(moves.size());
    int knots = 0;
    while (knots < options_.tighten_steps && !stopped_) {
      // A closed grasp goes on while its ε is small, by closed knots only.
      const ForceClosureResult now =
          EvaluateForceClosure(ToGraspContacts(contacts_), fc);
      if (now.force_closure && now.epsilon >= options_.tighten_epsilon) break;
      // Each feasible move's cost J_new, taken best first (lowest J_new,
      // then the lowest move index), among those that lower J (and keep a
      // closed grasp closed); the first whose motion is feasible is the
      // knot. A move's force-closure hull (most of Tighten's time) is
      // computed only when a bound without it (MarginUpperBound, from the
      // current grasp's hull facets) leaves the move able to come before
      // the best one known: the same knot as weighing every move.
      struct Candidate {
        double key;  // J_new when `exact`, else a lower bound of it.
        bool exact;
        int index;
        int section;
        Configuration C;
        FeasibilityResult f;
      };
      std::vector<Candidate> open;
      for (size_t k = 0; k < moves.size(); ++k) {
        const Move& m = moves[k];
        Configuration C_new = C_;
        C_new[m.a].curvature += scale * m.kappa;
        C_new[m.a].length += scale * m.s;
        C_new[m.a].phi += scale * m.phi;
        if (m.b >= 0) C_new[m.b].curvature -= scale * m.kappa;
        if (!SnapWithinLimits(arm_, &C_new)) continue;
        FeasibilityResult f = checker_->Check(C_new, move_gaps);
        if (!f.feasible) continue;
        const double lower =
            options_.tighten_bound_hulls
                ? GraspCostLowerBound(f, fc, now, &move_hulls[k])
                : -INFINITY;
        if (lower == kImpossible) continue;  // Cannot stay closed.
        if (!(lower < J - 1e-5)) continue;   // Cannot lower J.
        open.push_back({lower, false, static_cast<int>(k), m.a,
                        std::move(C_new), std::move(f)});
      }
      bool moved = false;
      while (!open.empty() && !moved) {
        auto first =
            std::min_element(open.begin(), open.end(),
                             [](const Candidate& x, const Candidate& y) {
                               if (x.key != y.key) return x.key < y.key;
                               if (x.exact != y.exact)
                                 return !x.exact;  // Bounds first.
                               return x.index < y.index;
                             });
        Candidate& c = *first;
        if (!c.exact) {
          bool closes = false;
          const double J_new = cost(c.f, &closes, &move_hulls[c.index]);
          if ((now.force_closure && !closes) || !(J_new < J - 1e-5)) {
            open.erase(first);
          } else {
            c.key = J_new;
            c.exact = true;
          }
          continue;
        }
        if (checker_->CheckMotion(C_, c.C, motion_).feasible) {
          J = c.key;
          ++knots;
          moved = true;
          Advance(std::move(c.C), c.section, std::move(c.f.contacts), &last);
        } else {
          open.erase(first);
        }
      }
      if (!moved) {
        if (scale <= 0.5 + 1e-9) break;
        scale *= 0.5;
      }
    }
    planning_s_ += Seconds(last, Clock::now());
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
  std::unique_ptr<FeltSurface> felt_;     // Null until the first contact.
  std::vector<std::uint8_t> felt_flags_;  // Felt before relying on touch.
  bool relying_on_touch_ = false;
  // ApproachFit's path search: seeded by the plan's seed, so a plan is a
  // function of its inputs.
  std::mt19937_64 approach_rng_;
  // Perceived obstacles from the observer (TargetUpdate::obstacles) and
  // their index in checker_ (-1: not in it yet).
  std::shared_ptr<fcl::CollisionGeometryd> perceived_;
  Eigen::Isometry3d X_WPerceived_ = Eigen::Isometry3d::Identity();
  int perceived_index_ = -1;
  // What the problem handed in (GraspProblem::prepared).
  PreparedScene prepared_;
  // The cutter in use; xmesh_own_ is the same one when this plan owns it
  // (built here, or copied to change its visibility flags), else null.
  std::shared_ptr<const CrossSectionMesh> xmesh_;
  std::shared_ptr<CrossSectionMesh> xmesh_own_;
  std::shared_ptr<const SurfaceNormals> normals_;
  // The target's centroid and radius, kept with the models built from it.
  Eigen::Vector3d centroid_W_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  FeasibilityRequest full_;
  MotionRequest motion_;
  Configuration C_;
  std::vector<Contact> contacts_;
  std::vector<bool> paused_;
  // Sections' unreachable aims per prefix, across the sweeps' calls.
  ReachabilityMemo reach_memo_;
  bool stopped_ = false;
  // The vertex strategy of this attempt's sweeps (regrasp_strategy).
  VertexStrategy sweep_strategy_;
  double planning_s_ = 0.0;
  // The last target update's time, not yet in a knot's planning time.
  double update_s_ = 0.0;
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
