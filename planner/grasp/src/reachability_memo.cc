#include "tendril/planner/reachability_memo.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "tendril/model/configuration.h"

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
  SectionRecords& s = sections_[section];
  const bool same = !s.prefix.empty() &&
                    s.checker_state == checker.state_id() &&
                    s.variant == variant &&
                    std::equal(s.prefix.begin(), s.prefix.end(), C.begin());
  if (!same) {
    s.checker_state = checker.state_id();
    s.variant = variant;
    s.prefix.assign(C.begin(), C.begin() + section + 1);
    s.aims.clear();
  }
  selected_ = section;
}

ReachabilityMemo::AimRecord& ReachabilityMemo::Record(
    const Eigen::Vector3d& aim_W) {
  if (selected_ < 0) {
    throw std::logic_error("ReachabilityMemo::Record before Select");
  }
  std::vector<AimRecord>& aims = sections_[selected_].aims;
  for (AimRecord& r : aims) {
    if (r.aim_W == aim_W) return r;
  }
  AimRecord& r = aims.emplace_back();
  r.aim_W = aim_W;
  return r;
}

bool ReachabilityMemo::ClearBeyond(
    const std::vector<Eigen::AlignedBox3d>& near_W,
    const std::vector<Eigen::AlignedBox3d>& now_W, int last) {
  const int n = static_cast<int>(now_W.size());
  if (static_cast<int>(near_W.size()) < last + 1) return false;  // Unknown.
  for (int a = 0; a <= last; ++a) {
    for (int b = std::max(last + 1, a + 2); b < n; ++b) {
      if (near_W[a].intersects(now_W[b])) return false;
    }
  }
  return true;
}

void ReachabilityMemo::RememberFailedStep(
    const FeasibilityChecker& checker, int section, const RepairResult& repair,
    int outcome, const std::string& detail, AimRecord* record) {
  if (repair.repaired || repair.examined.empty()) return;
  const int n = checker.arm().num_sections();
  const int m = std::max(section, repair.deepest_section);
  if (m >= n - 1) return;  // Nothing beyond to change.
  // The repair's limit test reads every section: beyond m they must be
  // within their limits for it to decide on 0..m alone.
  if (!WithinLimits(checker.arm(), repair.examined.front(), nullptr)) return;
  record->step_failed = true;
  record->examined_prefixes.clear();
  record->examined_bounds_W.clear();
  for (const Configuration& C : repair.examined) {
    record->examined_prefixes.emplace_back(C.begin(), C.begin() + m + 1);
    std::vector<Eigen::AlignedBox3d> bounds = checker.SolidBounds(C);
    bounds.resize(m + 1);
    record->examined_bounds_W.push_back(std::move(bounds));
  }
  record->step_outcome = outcome;
  record->step_detail = detail;
}

bool ReachabilityMemo::FailsAgain(const FeasibilityChecker& checker,
                                  const AimRecord& record,
                                  const Configuration& C_new) {
  if (!record.step_failed || record.examined_prefixes.empty()) return false;
  // The step's own knot is the first configuration the repair examined.
  const Configuration& knot = record.examined_prefixes.front();
  if (knot.size() > C_new.size()) return false;
  const int m = static_cast<int>(knot.size()) - 1;
  if (!std::equal(knot.begin(), knot.end(), C_new.begin())) {
    return false;
  }
  if (!WithinLimits(checker.arm(), C_new, nullptr)) return false;
  for (std::size_t e = 0; e < record.examined_prefixes.size(); ++e) {
    Configuration C = C_new;
    std::copy(record.examined_prefixes[e].begin(),
              record.examined_prefixes[e].end(), C.begin());
    if (!ClearBeyond(record.examined_bounds_W[e], checker.SolidBounds(C), m)) {
      return false;
    }
  }
  return true;
}

}  // namespace tendril::planner
