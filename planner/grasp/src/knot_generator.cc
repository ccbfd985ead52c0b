#include "tendril/planner/knot_generator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "tendril/model/configuration.h"
#include "tendril/model/kinematics.h"
#include "tendril/model/section_ik.h"

namespace tendril::planner {

const char* KnotOutcomeName(KnotOutcome outcome) {
  switch (outcome) {
    case KnotOutcome::kMoved:
      return "moved";
    case KnotOutcome::kNoCrossSection:
      return "no_cross_section";
    case KnotOutcome::kNoVisibleVertex:
      return "no_visible_vertex";
    case KnotOutcome::kNoReachableVertex:
      return "no_reachable_vertex";
    case KnotOutcome::kRepairFailed:
      return "repair_failed";
    case KnotOutcome::kMotionInfeasible:
      return "motion_infeasible";
  }
  return "unknown";
}

CrossSectionPolyline ResamplePolyline(const CrossSectionPolyline& polyline,
                                      double spacing) {
  if (!(spacing > 0.0)) {
    throw std::invalid_argument("ResamplePolyline: spacing must be > 0");
  }
  const int n = polyline.num_vertices();
  if (n < 3) return polyline;
  const auto& in = polyline.vertices;
  // Keep cut vertices at least `spacing` apart along the contour, and every
  // corner (a turn of more than 30 degrees), so a fine mesh offers what a
  // coarser one would.
  auto corner = [&](int k) {
    if (!polyline.closed && (k == 0 || k == n - 1)) return true;
    const Eigen::Vector3d a = in[k].p_W - in[(k - 1 + n) % n].p_W;
    const Eigen::Vector3d b = in[(k + 1) % n].p_W - in[k].p_W;
    const double la = a.norm(), lb = b.norm();
    return la > 0.0 && lb > 0.0 && a.dot(b) < std::cos(M_PI / 6) * la * lb;
  };
  std::vector<int> kept = {0};
  double since = 0.0;
  for (int k = 1; k < n; ++k) {
    since += (in[k].p_W - in[k - 1].p_W).norm();
    const bool last_before_start =
        polyline.closed && k == n - 1 &&
        since + (in[0].p_W - in[k].p_W).norm() < spacing && !corner(k);
    if ((since >= spacing || corner(k)) && !last_before_start) {
      kept.push_back(k);
      since = 0.0;
    }
  }
  // Long straight stretches get targets too (a box's side would otherwise
  // offer none between its corners): at most 4 x spacing apart.
  const double longest = 4.0 * spacing;
  CrossSectionPolyline out;
  out.closed = polyline.closed;
  const int m = static_cast<int>(kept.size());
  const int segments = polyline.closed ? m : m - 1;
  for (int j = 0; j < m; ++j) {
    const CrossSectionVertex& a = in[kept[j]];
    out.vertices.push_back(a);
    if (j >= segments) continue;
    const CrossSectionVertex& b = in[kept[(j + 1) % m]];
    const int pieces =
        static_cast<int>(std::ceil((b.p_W - a.p_W).norm() / longest - 1e-9));
    for (int q = 1; q < pieces; ++q) {
      const double u = static_cast<double>(q) / pieces;
      CrossSectionVertex v = u < 0.5 ? a : b;  // Its mesh edge, for normals.
      v.p_W = (1.0 - u) * a.p_W + u * b.p_W;
      v.x = (1.0 - u) * a.x + u * b.x;
      v.z = (1.0 - u) * a.z + u * b.z;
      v.visible = a.visible && b.visible;
      out.vertices.push_back(v);
    }
  }
  return out;
}

Eigen::Vector3d AimPoint(const CrossSectionPolyline& polyline, int index,
                         const Eigen::Vector3d& normal_W, double offset,
                         const SurfaceNormals* normals) {
  const int n = polyline.num_vertices();
  const Eigen::Vector3d& p = polyline.vertices[index].p_W;
  const Eigen::Vector3d unit_normal = normal_W.normalized();
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();
  auto add_segment = [&](int a, int b) {
    const Eigen::Vector3d d =
        polyline.vertices[b].p_W - polyline.vertices[a].p_W;
    const double len = d.norm();
    if (len > 0.0) outward += (d / len).cross(unit_normal);
  };
  if (polyline.closed || index > 0) add_segment((index - 1 + n) % n, index);
  if (polyline.closed || index + 1 < n) add_segment(index, (index + 1) % n);
  const double len = outward.norm();
  if (len < 1e-12) return p;
  const Eigen::Vector3d u = outward / len;
  double cosine = 1.0;
  if (normals != nullptr) {
    const CrossSectionVertex& v = polyline.vertices[index];
    cosine = std::max(0.25, u.dot(normals->Normal(v.vertex_a, v.vertex_b, u)));
  }
  return p + (offset / cosine) * u;
}

namespace {

// What Algorithm 2 aims at: the contour the section wraps, where its tip is
// on it, and V (visible, unreached vertices ahead) with their aim points.
struct Candidates {
  ArmFrames frames;
  SectionPlane plane;
  Eigen::Vector3d p_tip = Eigen::Vector3d::Zero();
  CrossSectionPolyline poly;
  PolylinePoint closest;
  std::vector<int> V;
  std::vector<Eigen::Vector3d> aims;
  int num_unseen = 0;  // Unseen vertices ahead.
};

// Cuts the target by the section's plane and lists V. False when the plane
// misses the target.
bool CollectCandidates(const ArmModel& arm, const CrossSectionMesh& target,
                       const SurfaceNormals& normals,
                       const Configuration& C_current, int section,
                       const KnotRequest& request, Candidates* c) {
  const SectionLimits& limits = arm.sections[section];
  c->frames = ComputeFrames(arm, C_current);
  c->plane = ComputeSectionPlane(c->frames, section);
  c->p_tip = c->frames.tip(section);
  const CrossSection cut = target.Compute(c->plane);
  const PolylineSelection selection = SelectWrappedPolyline(cut, c->p_tip);
  if (selection.index < 0) return false;
  c->closest = selection.closest;
  c->poly = cut.polylines[selection.index];
  if (request.candidate_spacing > 0.0) {
    c->poly = ResamplePolyline(c->poly, request.candidate_spacing);
    c->closest = ClosestPointOnPolyline(c->poly, c->p_tip);
  }
  const CrossSectionPolyline& poly = c->poly;
  const int num_vertices = poly.num_vertices();
  const double offset = limits.radius + request.aim_gap;
  // On a closed loop "ahead" stops half way round: the far half lies behind
  // the tip, and aiming there would only pull the section back. Nor does it
  // reach farther along the contour than the section is long: its tip cannot
  // follow the contour farther than that, and a far vertex reachable only by
  // swinging across would undo the wrap.
  double perimeter = 0.0;
  for (int k = 0; k < poly.num_segments(); ++k) {
    perimeter +=
        (poly.vertices[(k + 1) % num_vertices].p_W - poly.vertices[k].p_W)
            .norm();
  }
  std::vector<int> ahead = VerticesAhead(poly, c->closest);
  Eigen::Vector3d previous = c->closest.p_W;
  // The tip runs w_i + aim_gap off the contour, so the contour point nearest
  // to it can lie past a vertex whose aim point the tip has not reached (a
  // tip that floated out while other sections moved). That vertex is still
  // unreached when its aim point lies ahead of the tip along the contour: it
  // is where the section settles back onto the object.
  const int behind = c->closest.segment;
  if (behind >= 0 && behind < num_vertices &&
      (poly.closed || behind + 1 < num_vertices)) {
    const Eigen::Vector3d direction =
        poly.vertices[(behind + 1) % num_vertices].p_W -
        poly.vertices[behind].p_W;
    const Eigen::Vector3d aim =
        AimPoint(poly, behind, c->plane.normal_W, offset, &normals);
    if ((aim - c->p_tip).dot(direction) > 0.0) {
      ahead.insert(ahead.begin(), behind);
      previous = poly.vertices[behind].p_W;
    }
  }
  double along = 0.0;
  for (int v : ahead) {
    along += (poly.vertices[v].p_W - previous).norm();
    previous = poly.vertices[v].p_W;
    if (poly.closed && along > 0.5 * perimeter) break;
    if (along > limits.length_max) break;
    if (!poly.vertices[v].visible) {
      ++c->num_unseen;
      continue;
    }
    const Eigen::Vector3d aim =
        AimPoint(poly, v, c->plane.normal_W, offset, &normals);
    if ((aim - c->p_tip).norm() < request.reached_tolerance) continue;
    c->V.push_back(v);
    c->aims.push_back(aim);
  }
  return true;
}

// One small straight-line step of a section from C_current toward C_r,
// repaired by Algorithm 3 when infeasible. Take() fills the attempt when
// the section moves; otherwise failure() says why the last try did not.
class Stepper {
 public:
  Stepper(const FeasibilityChecker& checker, const Configuration& C_current,
          int section, const KnotRequest& request)
      : checker_(checker),
        C_current_(C_current),
        section_(section),
        request_(request) {
    full_.compute_contacts = true;
    // The step's own check: its contacts matter only when it is feasible.
    first_ = full_;
    first_.details_only_when_feasible = true;
    repair_.max_tries = request.repair_tries;
    repair_.step = request.step;
    motion_.max_displacement = request.motion_resolution;
  }

  // The step's knot before any repair: C_current → C_r cut to one step.
  Configuration StepToward(const Configuration& C_r) const {
    const SectionConfig& from = C_current_[section_];
    const SectionConfig& to = C_r[section_];
    double u = 1.0;
    auto limit_step = [&u](double delta, double step) {
      if (std::abs(delta) > step) u = std::min(u, step / std::abs(delta));
    };
    limit_step(to.length - from.length, request_.step.length);
    limit_step(to.curvature - from.curvature, request_.step.curvature);
    limit_step(WrapAngle(to.phi - from.phi), request_.step.phi);
    return Interpolate(C_current_, C_r, u);
  }

  // `probing`: a probe's step (KnotRequest::probe_small_steps).
  bool Take(const Configuration& C_r, KnotAttempt* attempt,
            bool probing = false) {
    const ArmModel& arm = checker_.arm();
    Configuration C_new = StepToward(C_r);
    failed_repair_ = false;

    FeasibilityResult check = checker_.Check(C_new, first_);
    std::vector<RepairAction> repairs;
    if (!check.feasible) {
      RepairResult repaired =
          RepairConfiguration(checker_, C_new, check, repair_);
      repairs = std::move(repaired.actions);
      if (!repaired.repaired) {
        failed_repair_ = true;
        last_repair_ = std::move(repaired);
        return Fail(KnotOutcome::kRepairFailed,
                    "repair fails: " + last_repair_.message);
      }
      C_new = std::move(repaired.C);
      check = checker_.Check(C_new, full_);
    }
    // A knot outside the limits (a repair or a long curled section can
    // close a ring, κ·s >= 2π) is no knot, however clear it is.
    if (std::string why; !WithinLimits(arm, C_new, &why)) {
      return Fail(KnotOutcome::kRepairFailed,
                  "the step leaves the limits: " + why);
    }
    // A repair that takes the step back leaves no move: the knot would
    // repeat C_current and the section would spend its budget standing.
    const bool exempt =
        probing && request_.probe_small_steps && repairs.empty();
    if (!exempt && ConfigurationDistance(arm, C_current_, C_new) <
                       request_.reached_tolerance) {
      return Fail(KnotOutcome::kRepairFailed, "the repair undoes the step");
    }
    if (!checker_.CheckMotion(C_current_, C_new, motion_).feasible) {
      return Fail(KnotOutcome::kMotionInfeasible,
                  "the straight-line motion to the new knot collides");
    }
    attempt->outcome = KnotOutcome::kMoved;
    attempt->repairs = std::move(repairs);
    attempt->C_new = std::move(C_new);
    attempt->contacts = std::move(check.contacts);
    return true;
  }

  KnotOutcome failure() const { return failure_; }
  const std::string& failure_detail() const { return failure_detail_; }

  // Remembers in `record` the last Take()'s failure when it failed in its
  // repair (ReachabilityMemo::RememberFailedStep says when it may).
  void RememberFailure(ReachabilityMemo::AimRecord* record) const {
    if (!failed_repair_) return;
    ReachabilityMemo::RememberFailedStep(checker_, section_, last_repair_,
                                         static_cast<int>(failure_),
                                         failure_detail_, record);
  }

  // True, with the failure set as Take() would, when `record` holds a
  // failed step toward C_r that fails again now.
  bool KnownToFail(const Configuration& C_r,
                   const ReachabilityMemo::AimRecord& record) {
    if (!record.step_failed ||
        !ReachabilityMemo::FailsAgain(checker_, record, StepToward(C_r))) {
      return false;
    }
    failed_repair_ = false;
    Fail(static_cast<KnotOutcome>(record.step_outcome), record.step_detail);
    return true;
  }

 private:
  bool Fail(KnotOutcome outcome, std::string detail) {
    failure_ = outcome;
    failure_detail_ = std::move(detail);
    return false;
  }

  const FeasibilityChecker& checker_;
  const Configuration& C_current_;
  int section_;
  const KnotRequest& request_;
  FeasibilityRequest full_;
  FeasibilityRequest first_;
  RepairRequest repair_;
  MotionRequest motion_;
  KnotOutcome failure_ = KnotOutcome::kNoReachableVertex;
  std::string failure_detail_;
  bool failed_repair_ = false;  // The last Take() failed in its repair.
  RepairResult last_repair_;
};

// Nothing seen ahead: probe when the contour goes on unseen. Curl (and, at
// the curl limit, extend) one step toward the side the contour lies on, so
// the tip and its camera turn along it; else the section pauses.
KnotAttempt Probe(const ArmModel& arm, const Candidates& c,
                  const Configuration& C_current, int section,
                  const KnotRequest& request, Stepper* stepper) {
  KnotAttempt attempt;
  attempt.outcome = KnotOutcome::kNoVisibleVertex;
  if (!request.explore_unseen || c.num_unseen == 0) {
    attempt.detail = "no visible, unreached vertex ahead";
    return attempt;
  }
  const SectionLimits& limits = arm.sections[section];
  Configuration C_r = C_current;
  SectionConfig& to = C_r[section];
  if (to.curvature < limits.curvature_max) {
    to.curvature =
        std::min(limits.curvature_max, to.curvature + request.step.curvature);
  } else {
    to.length = std::min(limits.length_max, to.length + request.step.length);
  }
  const ArmFrames turned = ComputeFrames(arm, C_r);
  const Eigen::Vector3d turn = turned.X_WF[section + 1].linear().col(2) -
                               c.frames.X_WF[section + 1].linear().col(2);
  const bool toward_contour = turn.dot(c.closest.p_W - c.p_tip) > 0.0 ||
                              to.curvature == C_current[section].curvature;
  if (toward_contour && stepper->Take(C_r, &attempt, /*probing=*/true)) {
    attempt.explored = true;
    attempt.aim_W = TipPoints(arm, attempt.C_new)[section];
    attempt.detail = "probing: " + std::to_string(c.num_unseen) +
                     " unseen vertices ahead, none seen and reachable";
    return attempt;
  }
  attempt.detail =
      "no visible vertex ahead, and probing toward the " +
      std::to_string(c.num_unseen) + " unseen ones fails" +
      (stepper->failure_detail().empty() ? std::string()
                                         : ": " + stepper->failure_detail());
  return attempt;
}

// The candidates in the strategy's order: the first that is reachable and
// whose knot can be made feasible gives C_new.
KnotAttempt TryCandidates(const FeasibilityChecker& checker,
                          const Candidates& c, const Configuration& C_current,
                          int section, const KnotRequest& request,
                          Stepper* stepper, std::mt19937_64* rng,
                          ReachabilityMemo* memo) {
  const SectionLimits& limits = checker.arm().sections[section];
  KnotAttempt attempt;
  attempt.num_candidates = static_cast<int>(c.V.size());
  SectionIkRequest ik;
  ik.current_phi = C_current[section].phi;
  ik.in_plane_tolerance = 1e-9;
  FeasibilityRequest prefix;
  prefix.verdict_only = true;
  prefix.stop_at_first_infeasible_section = true;
  // Only whether C_r fails at or before the section matters.
  prefix.last_section = section;
  int num_reachable = 0, num_tried = 0;
  // A candidate whose aim lies within try_spacing of the aim of one that
  // failed is the same place of the contour (on a fine mesh the cut
  // vertices a millimetre beside a failed one fail alike): it is skipped
  // without a check, so the tries spread along the contour.
  const double spacing = request.try_spacing;
  auto beside_a_failure = [&](const Eigen::Vector3d& aim) {
    for (const Eigen::Vector3d& failed : attempt.tried_aims_W) {
      if ((aim - failed).squaredNorm() < spacing * spacing) return true;
    }
    return false;
  };
  // Whether the section's tip can be put at an aim from C_current's prefix:
  // its IK, its bending plane and sections 0..i of C_r (not the sections
  // beyond, so the memo may keep it while they move).
  struct Reach {
    bool reachable = false;
    bool keep = true;  // The answer depends on C_current[0..section] only.
    SectionConfig config;
  };
  auto reach_of = [&](const Eigen::Vector3d& aim_W) {
    Reach reach;
    SectionIkResult sol =
        SolveSectionIk(c.frames.X_WF[section], aim_W, limits, ik);
    if (!sol.reachable && request.aim_along_section) {
      // Too near the base for the tip: the arc through it, at least as long
      // as the section's shortest, carries the tip past it.
      const SectionConfig& u = sol.unconstrained;
      if (u.length > 0.0 && u.length < limits.length_min &&
          u.curvature <= limits.curvature_max &&
          u.curvature * limits.length_min < 2.0 * M_PI &&
          u.phi >= limits.phi_min && u.phi <= limits.phi_max) {
        sol.config = u;
        sol.config.length = limits.length_min;
        sol.reachable = true;
      }
    }
    if (!sol.reachable) return reach;
    // Algorithm 2 curls and extends the section in its plane P_i, where
    // poly_i lies; a vertex it could reach only by bending the other way
    // (φ turned by π) is not reachable by it.
    if (std::abs(WrapAngle(sol.config.phi - C_current[section].phi)) > 1e-6) {
      return reach;
    }
    Configuration C_r = C_current;
    C_r[section] = sol.config;
    const FeasibilityResult verdict = checker.Check(C_r, prefix);
    if (!verdict.feasible && verdict.first_infeasible_section <= section) {
      // Kept unless the section met a later one (whose shape may change).
      const SectionFeasibility& why =
          verdict.sections[verdict.first_infeasible_section];
      for (int j : why.self_collisions) {
        if (j > section) reach.keep = false;
      }
      return reach;
    }
    // A reachable aim is checked again each time: its check covers the
    // section's pairs with the later sections too.
    reach.keep = false;
    reach.reachable = true;
    reach.config = sol.config;
    return reach;
  };
  if (memo != nullptr) {
    memo->Select(checker, C_current, section,
                 request.aim_along_section ? 1u : 0u);
  }
  for (int k : CandidateOrder(request.strategy, attempt.num_candidates, rng)) {
    if (num_tried >= request.max_candidates_tried ||
        num_reachable >= request.max_steps_tried) {
      break;  // Bounded work per knot: the strategy's first ones only.
    }
    if (spacing > 0.0 && beside_a_failure(c.aims[k])) continue;
    ++num_tried;
    attempt.tried_aims_W.push_back(c.aims[k]);
    using AimReach = ReachabilityMemo::AimRecord::Reach;
    ReachabilityMemo::AimRecord* record =
        memo != nullptr ? &memo->Record(c.aims[k]) : nullptr;
    if (record != nullptr && record->reach == AimReach::kUnreachable) {
      memo->CountHit(ReachabilityMemo::Hit::kUnreachable);
      continue;
    }
    Configuration C_r = C_current;
    Reach reach;
    bool known = false;
    if (record != nullptr && record->reach == AimReach::kReachable) {
      // Reachable again when the sections beyond are clear of C_r's
      // sections 0..i, whose own checks depend on the prefix alone.
      C_r[section] = record->config;
      if (ReachabilityMemo::ClearBeyond(record->reach_bounds_W,
                                        checker.SolidBounds(C_r), section)) {
        reach.reachable = true;
        reach.config = record->config;
        known = true;
        memo->CountHit(ReachabilityMemo::Hit::kReachable);
      }
    }
    if (!known) {
      reach = reach_of(c.aims[k]);
      if (record != nullptr && !reach.reachable && reach.keep) {
        record->reach = AimReach::kUnreachable;
      }
      if (record != nullptr && reach.reachable &&
          record->reach == AimReach::kUnknown) {
        C_r[section] = reach.config;
        record->reach = AimReach::kReachable;
        record->config = reach.config;
        record->reach_bounds_W = checker.SolidBounds(C_r);
        record->reach_bounds_W.resize(section + 1);
      }
    }
    if (!reach.reachable) continue;
    C_r[section] = reach.config;
    ++num_reachable;
    if (record != nullptr && stepper->KnownToFail(C_r, *record)) {
      memo->CountHit(ReachabilityMemo::Hit::kFailedStep);
      continue;
    }
    if (!stepper->Take(C_r, &attempt)) {
      if (record != nullptr) stepper->RememberFailure(record);
      continue;
    }
    attempt.chosen = k;
    attempt.aim_W = c.aims[k];
    return attempt;
  }
  if (num_reachable == 0) {
    attempt.outcome = KnotOutcome::kNoReachableVertex;
    attempt.detail = "none of " + std::to_string(attempt.num_candidates) +
                     " candidate vertices is reachable";
  } else {
    attempt.outcome = stepper->failure();
    attempt.detail = stepper->failure_detail() + " (the last of " +
                     std::to_string(num_reachable) + " reachable candidates)";
  }
  return attempt;
}

}  // namespace

KnotAttempt GenerateKnot(const FeasibilityChecker& checker,
                         const CrossSectionMesh& target,
                         const SurfaceNormals& normals,
                         const Configuration& C_current, int section,
                         const KnotRequest& request, std::mt19937_64* rng,
                         ReachabilityMemo* memo) {
  if (!(request.try_spacing >= 0.0) || !std::isfinite(request.try_spacing)) {
    throw std::invalid_argument(
        "GenerateKnot: KnotRequest::try_spacing must be finite and >= 0, not " +
        std::to_string(request.try_spacing));
  }
  Candidates c;
  if (!CollectCandidates(checker.arm(), target, normals, C_current, section,
                         request, &c)) {
    KnotAttempt attempt;
    attempt.outcome = KnotOutcome::kNoCrossSection;
    attempt.detail = "the section's plane does not cut the target";
    return attempt;
  }
  Stepper stepper(checker, C_current, section, request);
  if (c.V.empty()) {
    return Probe(checker.arm(), c, C_current, section, request, &stepper);
  }
  KnotAttempt attempt = TryCandidates(checker, c, C_current, section, request,
                                      &stepper, rng, memo);
  if (!attempt.moved() && request.probe_when_unreachable &&
      attempt.outcome == KnotOutcome::kNoReachableVertex) {
    // What it has seen is out of its reach; the contour may go on unseen.
    KnotAttempt probe =
        Probe(checker.arm(), c, C_current, section, request, &stepper);
    if (probe.moved()) return probe;
  }
  return attempt;
}

}  // namespace tendril::planner
