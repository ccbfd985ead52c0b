#include "tendril/planner/reachability_memo.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tendril::planner {

void ReachabilityMemo::Select(const FeasibilityChecker& checker,
                              const Configuration& C, int section,
                              std::uint32_t variant) {
  if (section < 0 || section >= static_cast<int>(C.size())) {
    throw std::out_of_range("ReachabilityMemo::Select: section " +
                            std::to_string(section) + " of a " +
                            std::to_string(C.size()) + "-section arm");
  }
  if (static_cast<int>(sections_.size()) <= section) {
    sections_.resize(section + 1);
  }
  SectionAims& s = sections_[section];
  const bool same = !s.prefix.empty() &&
                    s.checker_state == checker.state_id() &&
                    s.variant == variant &&
                    std::equal(s.prefix.begin(), s.prefix.end(), C.begin());
  if (!same) {
    s.checker_state = checker.state_id();
    s.variant = variant;
    s.prefix.assign(C.begin(), C.begin() + section + 1);
    s.unreachable_W.clear();
  }
  selected_ = section;
}

bool ReachabilityMemo::KnownUnreachable(const Eigen::Vector3d& aim_W) {
  if (selected_ < 0) return false;
  const std::vector<Eigen::Vector3d>& aims = sections_[selected_].unreachable_W;
  if (std::find(aims.begin(), aims.end(), aim_W) == aims.end()) return false;
  ++num_hits_;
  return true;
}

void ReachabilityMemo::StoreUnreachable(const Eigen::Vector3d& aim_W) {
  if (selected_ < 0) {
    throw std::logic_error("ReachabilityMemo::StoreUnreachable before Select");
  }
  sections_[selected_].unreachable_W.push_back(aim_W);
}

}  // namespace tendril::planner
