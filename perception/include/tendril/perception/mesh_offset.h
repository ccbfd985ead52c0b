#pragma once

#include "tendril/model/triangle_mesh.h"

namespace tendril::perception {

/// The mesh with every vertex moved by `margin` metres along its
/// area-weighted vertex normal (the sum of its triangles' cross products;
/// triangles face outward, so a positive margin grows the mesh). Vertices
/// no triangle uses stay where they are. A fused surface lies up to a
/// millimetre or two inside the true one, so a planner grows it by a margin.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin);

}  // namespace tendril::perception
