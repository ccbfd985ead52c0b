#pragma once

#include <string>

#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::viz {

/// Draws a plan as a PNG a person can judge the grasp from.
///
/// Two orthographic views side by side (from above, and obliquely from the
/// open front), z-buffered and shaded by surface slope and depth so they
/// read as 3-D: the target filled, obstacles as edges, the arm at C0 (grey),
/// a few knots along the way (faint) and the final grasp (a colour per
/// section), with the contacts marked. A task scene's target (the mesh
/// perception fused, as the planner had it) is drawn observed in the
/// target's colour and unseen in light blue. Throws std::runtime_error
/// naming the file when it cannot be written.
void WritePlanImage(const planner::Scene& scene,
                    const planner::PlanResult& result, const std::string& path);

/// Draws a plan made from a perceived target: on the left the fused mesh the
/// planner had at the end, observed triangles (all three vertices observed)
/// in the target's colour and unseen ones in light blue, on the right the
/// true world's target; both from the open front with the final grasp, the
/// world's obstacles as edges and the contacts. Throws std::runtime_error
/// naming the file when it cannot be written.
void WriteFusedPlanImage(const planner::Scene& world,
                         const planner::TriangleMesh& fused_W,
                         const planner::PlanResult& result,
                         const std::string& path);

}  // namespace tendril::viz
