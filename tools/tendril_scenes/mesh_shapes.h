#pragma once

#include <Eigen/Geometry>
#include <random>
#include <string>

#include "tendril/model/triangle_mesh.h"

namespace tendril::tools::scenes {

/// A closed box of 8 vertices and 12 outward triangles, centred on the
/// origin, full extents `size`.
planner::TriangleMesh MakeBox(const Eigen::Vector3d& size);

/// A closed cylinder about the z axis, centred on the origin: `sides`
/// vertices round, `rings` bands along the height, fan-capped ends. Every
/// vertex lies on the true surface. Throws std::invalid_argument when
/// sides < 3 or rings < 1.
planner::TriangleMesh MakeCylinder(double radius, double length, int sides,
                                   int rings);

/// A closed ellipsoid with semi-axes `radii`, `sides` vertices round and
/// `stacks` bands pole to pole (vertices on the true surface). Throws
/// std::invalid_argument when sides < 3 or stacks < 2.
planner::TriangleMesh MakeEllipsoid(const Eigen::Vector3d& radii, int sides,
                                    int stacks);

/// A closed bottle-like surface of revolution about z, base at z = 0: body
/// radius `radius`, total height `height`, a smooth shoulder into a neck of
/// 0.38 · radius. `rings` profile bands, `sides` vertices round. Throws
/// std::invalid_argument when sides < 3 or rings < 4.
planner::TriangleMesh MakeBottle(double radius, double height, int sides,
                                 int rings);

/// The convex hull (Qhull) of `points` random points on an ellipsoid with
/// semi-axes `radii`, drawn from `rng`; outward triangles. Throws
/// std::runtime_error when Qhull fails (e.g. fewer than 4 points).
planner::TriangleMesh MakeConvexPolyhedron(const Eigen::Vector3d& radii,
                                           int points, std::mt19937_64* rng);

/// Splits every triangle into four at its edge midpoints (shared edges keep
/// one midpoint) until the mesh has at least `min_triangles`; the surface is
/// unchanged.
planner::TriangleMesh SubdivideToAtLeast(const planner::TriangleMesh& mesh,
                                         int min_triangles);

/// The number of edges used by exactly one triangle (0 for a closed mesh).
int CountBoundaryEdges(const planner::TriangleMesh& mesh);

/// Wavefront OBJ text of the mesh (`v` and triangle `f` lines), every number
/// in the shortest form that reads back to the same double.
std::string MeshObjText(const planner::TriangleMesh& mesh,
                        const std::string& object_name);

/// The shortest decimal text that reads back to exactly `v`.
std::string ShortestDouble(double v);

/// A double in [0, 1) from the top 53 bits of one draw: portable, unlike
/// std::uniform_real_distribution, so files are identical everywhere.
double Uniform01(std::mt19937_64* rng);

/// A double in [lo, hi).
double UniformIn(std::mt19937_64* rng, double lo, double hi);

/// An integer in [0, n), n ≥ 1.
int UniformIndex(std::mt19937_64* rng, int n);

}  // namespace tendril::tools::scenes
