#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/step_sizes.h"

namespace tendril::planner {

/// A nearest-neighbour index of configurations under StepDistance, for
/// searches that grow a tree of configurations and ask for the node nearest
/// each sample (a scan of every node was most of such a search's time).
///
/// Guarantees: Nearest() returns what a scan of the enabled nodes in the
/// order they were added would return with StepDistanceBelow, bit for bit:
/// the smallest index among the nearest and its StepDistance. It is a k-d
/// tree over the sections' lengths and curvatures, grown as nodes are added
/// (no rebalancing; the searches add nodes in a random order). φ is
/// periodic and is not split on, but counts in every distance.
class ConfigurationNearestTree {
 public:
  /// The nearest node and its StepDistance; index −1 when no node answers.
  struct Neighbour {
    int index = -1;
    double distance = INFINITY;
  };

  /// An empty index measuring in units of `step` (all fields > 0).
  explicit ConfigurationNearestTree(const StepSizes& step);

  /// Adds C and returns its index (0, 1, 2, … in order). Throws
  /// std::invalid_argument when C is empty or differs in size from the
  /// first node added.
  int Add(const Configuration& C);

  /// Node j no longer answers Nearest (it stays in the tree's structure).
  /// Throws std::out_of_range for an index never returned by Add.
  void Disable(int j);

  /// The enabled node nearest to q. q must have as many sections as the
  /// nodes (unchecked: it is the inner loop of the searches).
  Neighbour Nearest(const Configuration& q) const;

  /// The number of nodes added, enabled or not.
  int size() const { return static_cast<int>(left_.size()); }

 private:
  // StepDistanceBelow(node j, q) on the flat copies, the same expressions.
  double Distance(int j, const double* q, double bound) const;
  void Search(int node, int depth, double lower, const double* q,
              Neighbour* best) const;
  int SplitVariable(int depth) const;

  StepSizes step_;
  int sections_ = 0;
  // Node j's (length, curvature, φ) of each section, 3 × sections_ values.
  std::vector<double> values_;
  std::vector<int32_t> left_, right_;
  std::vector<char> enabled_;
};

}  // namespace tendril::planner
