#include "tendril/planner/configuration_repair.h"

#include <algorithm>
#include <cmath>

#include "tendril/model/configuration.h"

namespace tendril::planner {
namespace {

int FirstInfeasible(const FeasibilityResult& check, int num_sections) {
  for (int k = 0; k < num_sections; ++k) {
    if (!check.sections[k].feasible()) return k;
  }
  return -1;
}

}  // namespace

RepairResult RepairConfiguration(const FeasibilityChecker& checker,
                                 const Configuration& C,
                                 const FeasibilityResult& initial,
                                 const RepairRequest& request) {
  const ArmModel& arm = checker.arm();
  const int n = arm.num_sections();
  const int considered =
      request.num_sections < 0 ? n : std::min(request.num_sections, n);
  RepairResult result;
  result.C = C;
  result.check = initial;
  const int budget = n * (request.max_tries + 1) * 2;
  FeasibilityRequest detail;  // Full details of every section.

  result.examined.push_back(C);
  int i = FirstInfeasible(result.check, considered);
  int tries_on_i = 0;
  int last_i = -1;
  while (i >= 0) {
    result.deepest_section = std::max(result.deepest_section, i);
    for (int j : result.check.sections[i].self_collisions) {
      result.deepest_section = std::max(result.deepest_section, j);
    }
    if (i != last_i) {
      tries_on_i = 0;
      last_i = i;
    }
    if (tries_on_i >= request.max_tries) {
      result.message = "section " + std::to_string(i + 1) +
                       " is still infeasible after " +
                       std::to_string(request.max_tries) + " repairs";
      return result;
    }
    if (static_cast<int>(result.actions.size()) >= budget) {
      result.message = "repair budget exhausted";
      return result;
    }
    const SectionFeasibility& s = result.check.sections[i];
    Configuration& q = result.C;
    const double dk = request.step.curvature;
    // Each change is a small step toward a limit that stops at the limit; a
    // case none of whose variables can move any more fails ("out of the
    // physical limits"). Stopping at the limit instead of stepping past it
    // gives a section bent by less than one step a last flattening, and a
    // section less than one step short of s_max a last extension.
    bool changed = false;
    auto curl = [&](int k) {
      const double limit = arm.sections[k].curvature_max;
      changed |= q[k].curvature < limit;
      q[k].curvature = std::min(limit, q[k].curvature + dk);
    };
    auto flatten = [&](int k) {
      changed |= q[k].curvature > 0.0;
      q[k].curvature = std::max(0.0, q[k].curvature - dk);
    };
    auto extend = [&](int k) {
      const double limit = arm.sections[k].length_max;
      changed |= q[k].length < limit;
      q[k].length = std::min(limit, q[k].length + request.step.length);
    };
    if (s.obstacle.found()) {
      if (s.obstacle.at_tip || i == 0) {
        curl(i);  // Case 1 (and case 2 without a sec_{i−1}).
        result.actions.push_back({RepairAction::Kind::kCurlTip, i});
      } else {
        curl(i - 1);  // Case 2.
        curl(i);
        result.actions.push_back({RepairAction::Kind::kCurlBody, i});
      }
    } else if (s.penetration.found()) {
      if (s.penetration.at_tip) {
        flatten(i);  // Case 3.
        result.actions.push_back({RepairAction::Kind::kFlattenTip, i});
      } else {
        const int j = i > 0 ? i - 1 : i;  // Case 4.
        flatten(j);
        extend(j);
        result.actions.push_back({RepairAction::Kind::kFlattenBody, i});
      }
    }
    if (!s.self_collisions.empty()) {
      // The loop is broken where it closes: twist the most distal section
      // of the colliding pair (the paper's Fig. 10f twists sec_4 off sec_1);
      // turning the proximal one would carry the loop round rigidly.
      const int j = std::max(i, *std::max_element(s.self_collisions.begin(),
                                                  s.self_collisions.end()));
      const double sign = q[j].phi < 0.0 ? -1.0 : 1.0;
      q[j].phi = q[j].phi + sign * request.step.phi;
      changed = true;
      result.actions.push_back({RepairAction::Kind::kTwist, j});
    }
    ++tries_on_i;
    std::string why;
    if (!changed) {
      result.message = "repair left the arm's limits: section " +
                       std::to_string(i + 1) +
                       "'s repair has reached its limits";
      return result;
    }
    if (!WithinLimits(arm, q, &why)) {
      result.message = "repair left the arm's limits: " + why;
      return result;
    }
    result.check = checker.Check(q, detail);
    ++result.num_checks;
    result.examined.push_back(q);
    i = FirstInfeasible(result.check, considered);
  }
  result.repaired = true;
  return result;
}

}  // namespace tendril::planner
