#include "tendril/executor/knot_validator.h"

#include <cmath>
#include <sstream>

#include "tendril/model/configuration.h"

namespace tendril::executor {

KnotValidator::KnotValidator(planner::ArmModel arm,
                             const KnotValidatorOptions& options)
    : arm_(std::move(arm)), options_(options) {}

KnotVerdict KnotValidator::Check(const planner::Configuration& knot,
                                 const planner::Configuration* previous) const {
  KnotVerdict verdict;
  if (!planner::WithinLimits(arm_, knot, &verdict.reason)) return verdict;
  if (previous != nullptr) {
    if (previous->size() != knot.size()) {
      verdict.reason = "the previous configuration has another section count";
      return verdict;
    }
    for (size_t k = 0; k < knot.size(); ++k) {
      const planner::SectionConfig& a = (*previous)[k];
      const planner::SectionConfig& b = knot[k];
      auto jump = [&](const char* what, double delta, double limit) {
        if (std::abs(delta) <= limit) return false;
        std::ostringstream out;
        out << "section " << k + 1 << ": " << what << " jumps by " << delta
            << " (at most " << limit << ")";
        verdict.reason = out.str();
        return true;
      };
      if (jump("length", b.length - a.length, options_.max_length_jump) ||
          jump("curvature", b.curvature - a.curvature,
               options_.max_curvature_jump) ||
          jump("phi", planner::WrapAngle(b.phi - a.phi),
               options_.max_phi_jump)) {
        return verdict;
      }
    }
  }
  verdict.ok = true;
  return verdict;
}

}  // namespace tendril::executor
