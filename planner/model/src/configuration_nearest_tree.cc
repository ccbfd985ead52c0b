#include "tendril/model/configuration_nearest_tree.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "tendril/model/configuration.h"

namespace tendril::planner {

ConfigurationNearestTree::ConfigurationNearestTree(const StepSizes& step)
    : step_(step) {}

// Depth d splits on variable d mod 2n: the lengths and curvatures of the
// sections in turn, as value offsets (3 i for length, 3 i + 1 curvature).
int ConfigurationNearestTree::SplitVariable(int depth) const {
  const int v = depth % (2 * sections_);
  return 3 * (v / 2) + (v % 2);
}

int ConfigurationNearestTree::Add(const Configuration& C) {
  if (C.empty()) {
    throw std::invalid_argument(
        "ConfigurationNearestTree::Add: empty configuration");
  }
  if (sections_ == 0) sections_ = static_cast<int>(C.size());
  if (static_cast<int>(C.size()) != sections_) {
    throw std::invalid_argument(
        "ConfigurationNearestTree::Add: configuration of " +
        std::to_string(C.size()) + " sections, the tree holds " +
        std::to_string(sections_));
  }
  const int j = size();
  for (const SectionConfig& s : C) {
    values_.push_back(s.length);
    values_.push_back(s.curvature);
    values_.push_back(s.phi);
  }
  left_.push_back(-1);
  right_.push_back(-1);
  enabled_.push_back(1);
  if (j == 0) return j;
  const double* v = &values_[3 * sections_ * j];
  int node = 0;
  for (int depth = 0;; ++depth) {
    const int var = SplitVariable(depth);
    std::vector<int32_t>& side =
        v[var] < values_[3 * sections_ * node + var] ? left_ : right_;
    if (side[node] < 0) {
      side[node] = j;
      return j;
    }
    node = side[node];
  }
}

void ConfigurationNearestTree::Disable(int j) {
  if (j < 0 || j >= size()) {
    throw std::out_of_range("ConfigurationNearestTree::Disable: no node " +
                            std::to_string(j));
  }
  enabled_[j] = 0;
}

double ConfigurationNearestTree::Distance(int j, const double* q,
                                          double bound) const {
  const double* a = &values_[3 * sections_ * j];
  double d = 0.0;
  for (int i = 0; i < sections_; ++i, a += 3, q += 3) {
    d = std::max(d, std::abs(q[0] - a[0]) / step_.length);
    d = std::max(d, std::abs(q[1] - a[1]) / step_.curvature);
    d = std::max(d, std::abs(WrapAngle(q[2] - a[2])) / step_.phi);
    if (d >= bound) return d;
  }
  return d;
}

// `lower` bounds from below the distance from q to every node of this
// subtree (the largest of the split planes' distances on the way down).
void ConfigurationNearestTree::Search(int node, int depth, double lower,
                                      const double* q, Neighbour* best) const {
  while (node >= 0) {
    // A subtree whose bound equals the best may hold a smaller index at the
    // same distance, so only a bound above the best prunes.
    if (lower > best->distance) return;
    if (enabled_[node]) {
      double d = Distance(node, q, best->distance);
      // Stopped at the bound: the whole distance decides a tie on index.
      if (d == best->distance && node < best->index) {
        d = Distance(node, q, INFINITY);
      }
      if (d < best->distance || (d == best->distance && node < best->index)) {
        best->distance = d;
        best->index = node;
      }
    }
    const int var = SplitVariable(depth);
    const double split = values_[3 * sections_ * node + var];
    const double unit = var % 3 == 0 ? step_.length : step_.curvature;
    // Left holds values below the split, right the rest; the far side is
    // at least |q − split| away in this variable (rounding is monotone).
    const bool q_left = q[var] < split;
    const int near = q_left ? left_[node] : right_[node];
    const int far = q_left ? right_[node] : left_[node];
    const double far_lower = std::max(lower, std::abs(q[var] - split) / unit);
    Search(near, depth + 1, lower, q, best);
    node = far;
    lower = far_lower;
    ++depth;
  }
}

ConfigurationNearestTree::Neighbour ConfigurationNearestTree::Nearest(
    const Configuration& q) const {
  Neighbour best;
  if (size() == 0) return best;
  // A small fixed buffer: the arms have a handful of sections.
  double flat[3 * 16];
  std::vector<double> heap;
  double* v = flat;
  if (sections_ > 16) {
    heap.resize(3 * sections_);
    v = heap.data();
  }
  for (int i = 0; i < sections_; ++i) {
    v[3 * i] = q[i].length;
    v[3 * i + 1] = q[i].curvature;
    v[3 * i + 2] = q[i].phi;
  }
  Search(0, 0, 0.0, v, &best);
  return best;
}

}  // namespace tendril::planner
