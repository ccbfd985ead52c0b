#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::tools {

/// Writes a fused partial mesh as ASCII PLY: per vertex x, y, z (float,
/// metres in W) and `observations` (uint, frames that observed it; 0 on the
/// unseen frontier), then the triangles as `vertex_indices` lists.
///
/// Throws std::invalid_argument when observations does not have one count
/// per vertex, std::runtime_error naming the file when it cannot be written.
void WriteFusedMeshPly(const planner::TriangleMesh& mesh_W,
                       const std::vector<std::uint32_t>& observations,
                       const std::string& path);

}  // namespace tendril::tools
