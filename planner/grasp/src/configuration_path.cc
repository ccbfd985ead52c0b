#include "tendril/planner/configuration_path.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tendril::planner {
namespace {

// One tree of the search: configurations and their parents (−1: the root).
struct Tree {
  std::vector<Configuration> nodes;
  std::vector<int> parents;

  int Nearest(const Configuration& q, const StepSizes& step) const {
    int best = 0;
    double best_d = INFINITY;
    for (size_t k = 0; k < nodes.size(); ++k) {
      const double d = StepDistanceBelow(nodes[k], q, step, best_d);
      if (d < best_d) best_d = d, best = static_cast<int>(k);
    }
    return best;
  }
  // Root ... node k.
  std::vector<Configuration> PathTo(int k) const {
    std::vector<Configuration> out;
    for (; k >= 0; k = parents[k]) out.push_back(nodes[k]);
    std::reverse(out.begin(), out.end());
    return out;
  }
};

class Search {
 public:
  Search(const FeasibilityChecker& checker,
         const ConfigurationPathRequest& request, std::mt19937_64* rng)
      : checker_(checker), arm_(checker.arm()), request_(request), rng_(rng) {
    motion_.max_displacement = request.motion_resolution;
  }

  bool Valid(const Configuration& C) const {
    return WithinLimits(arm_, C) && checker_.IsFeasible(C);
  }
  bool ValidEdge(const Configuration& A, const Configuration& B) const {
    // A straight line between two configurations within the limits stays
    // within them except where φ wraps the shorter way round a restricted
    // range: test its middle too.
    return WithinLimits(arm_, Interpolate(A, B, 0.5)) &&
           checker_.CheckMotion(A, B, motion_).feasible;
  }

  // From `from` toward `to`, at most extend_steps; the new configuration.
  Configuration Steer(const Configuration& from,
                      const Configuration& to) const {
    const double d = StepDistance(from, to, request_.step);
    if (d <= request_.extend_steps) return to;
    return Interpolate(from, to, request_.extend_steps / d);
  }

  Configuration Sample(const Configuration& start, const Configuration& goal) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Configuration q = start;
    if (unit(*rng_) < request_.line_fraction) {
      q = Interpolate(start, goal, unit(*rng_));
      std::normal_distribution<double> g(0.0, request_.line_spread_steps);
      for (auto& s : q) {
        s.length += g(*rng_) * request_.step.length;
        s.curvature += g(*rng_) * request_.step.curvature;
        s.phi += g(*rng_) * request_.step.phi;
      }
      return Clamp(arm_, q);
    }
    for (size_t i = 0; i < q.size(); ++i) {
      const SectionLimits& lim = arm_.sections[i];
      q[i].length =
          lim.length_min + unit(*rng_) * (lim.length_max - lim.length_min);
      q[i].curvature = unit(*rng_) * lim.curvature_max;
      q[i].phi = lim.phi_min + unit(*rng_) * (lim.phi_max - lim.phi_min);
    }
    return Clamp(arm_, q);
  }

  // Grows `tree` one extension toward q; the index of the new node or −1.
  int Extend(Tree* tree, const Configuration& q) const {
    const int near = tree->Nearest(q, request_.step);
    const Configuration next = Steer(tree->nodes[near], q);
    if (StepDistance(tree->nodes[near], next, request_.step) < 1e-9) return -1;
    if (!Valid(next) || !ValidEdge(tree->nodes[near], next)) return -1;
    tree->nodes.push_back(next);
    tree->parents.push_back(near);
    return static_cast<int>(tree->nodes.size()) - 1;
  }

  // Grows `tree` toward q until it reaches it (its index) or is blocked (−1).
  int Connect(Tree* tree, const Configuration& q) const {
    for (int guard = 0; guard < 10000; ++guard) {
      const int k = Extend(tree, q);
      if (k < 0) return -1;
      if (StepDistance(tree->nodes[k], q, request_.step) < 1e-9) return k;
    }
    return -1;
  }

  // Random shortcuts: two points on the path joined directly when feasible.
  void Shortcut(std::vector<Configuration>* path) {
    for (int round = 0; round < request_.shortcut_rounds && path->size() > 2;
         ++round) {
      std::uniform_int_distribution<int> pick(
          0, static_cast<int>(path->size()) - 1);
      int a = pick(*rng_), b = pick(*rng_);
      if (a > b) std::swap(a, b);
      if (b - a < 2) continue;
      if (!ValidEdge((*path)[a], (*path)[b])) continue;
      path->erase(path->begin() + a + 1, path->begin() + b);
    }
  }

  // Every edge cut into pieces at most one step long.
  std::vector<Configuration> Densify(
      const std::vector<Configuration>& path) const {
    std::vector<Configuration> out = {path.front()};
    for (size_t k = 1; k < path.size(); ++k) {
      const double d = StepDistance(path[k - 1], path[k], request_.step);
      const int pieces = std::max(1, static_cast<int>(std::ceil(d - 1e-9)));
      for (int q = 1; q <= pieces; ++q) {
        out.push_back(Interpolate(path[k - 1], path[k], double(q) / pieces));
      }
    }
    return out;
  }

 private:
  const FeasibilityChecker& checker_;
  const ArmModel& arm_;
  const ConfigurationPathRequest& request_;
  std::mt19937_64* rng_;
  MotionRequest motion_;
};

}  // namespace

ConfigurationPathResult PlanConfigurationPath(
    const FeasibilityChecker& checker, const Configuration& start,
    const Configuration& goal, const ConfigurationPathRequest& request,
    std::mt19937_64* rng) {
  const int n = checker.arm().num_sections();
  if (static_cast<int>(start.size()) != n ||
      static_cast<int>(goal.size()) != n) {
    throw std::invalid_argument(
        "PlanConfigurationPath: a configuration does not match the arm");
  }
  ConfigurationPathResult result;
  Search search(checker, request, rng);
  if (!search.Valid(start)) {
    result.message = "the start is infeasible or outside the limits";
    return result;
  }
  if (!search.Valid(goal)) {
    result.message = "the goal is infeasible or outside the limits";
    return result;
  }
  Tree a, b;
  a.nodes = {start};
  a.parents = {-1};
  b.nodes = {goal};
  b.parents = {-1};
  bool a_is_start = true;
  // The direct line first: often free once the arm is in the open.
  if (search.Connect(&a, goal) >= 0) {
    result.found = true;
    result.path =
        search.Densify(a.PathTo(static_cast<int>(a.nodes.size()) - 1));
    return result;
  }
  for (; result.samples < request.max_samples; ++result.samples) {
    const Configuration q = search.Sample(start, goal);
    const int k = search.Extend(&a, q);
    if (k >= 0) {
      const int j = search.Connect(&b, a.nodes[k]);
      if (j >= 0) {
        std::vector<Configuration> from_a = a.PathTo(k);
        std::vector<Configuration> from_b = b.PathTo(j);
        std::reverse(from_b.begin(), from_b.end());
        from_a.insert(from_a.end(), from_b.begin() + 1, from_b.end());
        if (!a_is_start) std::reverse(from_a.begin(), from_a.end());
        search.Shortcut(&from_a);
        result.found = true;
        result.path = search.Densify(from_a);
        return result;
      }
    }
    std::swap(a, b);
    a_is_start = !a_is_start;
  }
  result.message =
      "no path within " + std::to_string(request.max_samples) + " samples";
  return result;
}

}  // namespace tendril::planner
