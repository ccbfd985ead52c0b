#pragma once

#include <ostream>
#include <string>

#include "tendril/model/scene.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {

/// Options of the world export.
struct WorldExportOptions {
  /// Largest distance from any point of a true curved surface to its
  /// triangles, metres (plan-result.md asks for 1 mm).
  double max_deviation = 1e-3;
};

/// The triangles of an obstacle in W: a box exactly (8 vertices, 12
/// triangles, outward winding); a cylinder as a prism of N sides with capped
/// ends, every vertex on the true surface and N the least (at least 8) with
/// R(1 - cos(pi/N)) <= max_deviation; a mesh obstacle its own triangles.
TriangleMesh ObstacleMesh(const Obstacle& obstacle,
                          const WorldExportOptions& options = {});

/// The number of sides ObstacleMesh gives a cylinder of this radius (see
/// ObstacleMesh).
int CylinderSegments(double radius, double max_deviation);

/// Writes the scene's geometry in W as Wavefront OBJ (plan-result.md): object
/// `o target`, then `o obstacle:NAME` per obstacle in scene order, `v` lines
/// and triangle `f` lines with global 1-based vertex indices. Coordinates are
/// written so that they read back to the same doubles.
void WriteWorldObj(const Scene& scene, std::ostream& out,
                   const WorldExportOptions& options = {});

/// The same OBJ text as a string.
std::string WorldObjString(const Scene& scene,
                           const WorldExportOptions& options = {});

/// Writes the OBJ to a file; throws std::runtime_error naming the file when it
/// cannot be written.
void WriteWorldObj(const Scene& scene, const std::string& path,
                   const WorldExportOptions& options = {});

}  // namespace tendril::planner
