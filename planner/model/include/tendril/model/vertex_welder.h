#pragma once

#include <Eigen/Core>
#include <vector>

namespace tendril::planner {

/// Welds near-duplicate vertices, the one welder of the project (mesh
/// loading, cross-sections and surface normals all use it, so they agree on
/// which vertices are one): rep[i] is the smallest index j whose position
/// lies within `tolerance` of p[i] among the representatives found before i
/// (first come, first served: not transitive, which is fine for the
/// near-duplicates of split normals and unindexed files). tolerance 0, or a
/// tolerance below the coordinates' double resolution, welds only
/// bit-identical positions (−0.0 and 0.0 are one). Expected O(n): a
/// repeated position costs one hash look-up, a new one at most 8 cells of a
/// grid hash of cell size 2·tolerance. tolerance must be finite and >= 0.
std::vector<int> WeldVertices(const std::vector<Eigen::Vector3d>& p,
                              double tolerance);

}  // namespace tendril::planner
