#pragma once

#include <ostream>
#include <string>

#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::planner {

/// What RESULT.json records besides the plan itself.
struct PlanResultHeader {
  std::string strategy;  ///< "farthest", "nearest" or "random".
  std::uint64_t seed = 1;
};

/// The `tendril-plan/1` document of plan-result.md as JSON text.
///
/// Sections are numbered 1..n (moved_section 0 marks C0); every number is
/// what the planner computed, printed so that it reads back to the same
/// double. Non-finite numbers (which a valid plan never holds) are written as
/// null.
std::string PlanResultJson(const Scene& scene, const PlanResult& result,
                           const PlanResultHeader& header);

/// Writes PlanResultJson to `path`; throws std::runtime_error naming the
/// file when it cannot be written.
void WritePlanResultJson(const Scene& scene, const PlanResult& result,
                         const PlanResultHeader& header,
                         const std::string& path);

}  // namespace tendril::planner
