#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/model/triangle_mesh.h"

namespace tendril::perception {

/// Writes a fused partial mesh as ASCII PLY: per vertex x, y, z (float,
/// metres in W) and `observations` (uint, frames that observed it; 0 on the
/// unseen frontier), then the triangles as `vertex_indices` lists.
///
/// Throws std::invalid_argument when observations does not have one count
/// per vertex, std::runtime_error naming the file when it cannot be written.
void WriteFusedMeshPly(const planner::TriangleMesh& mesh_W,
                       const std::vector<std::uint32_t>& observations,
                       const std::string& path);

/// A fused partial mesh read back: the mesh (visible = observed, a count of
/// at least 1) and each vertex's observation count.
struct FusedMeshFile {
  planner::TriangleMesh mesh_W;
  std::vector<std::uint32_t> observations;
};

/// Reads the PLY that WriteFusedMeshPly writes (ASCII, the vertex element
/// with x, y, z and observations, the face element with triangles only).
///
/// Throws std::runtime_error naming the file and the line for a missing or
/// unreadable file, another header, a value that is not a finite number or
/// a count, a face that is not a triangle or names a vertex out of range,
/// fewer lines than the header announces, or anything after them.
FusedMeshFile ReadFusedMeshPly(const std::string& path);

}  // namespace tendril::perception
