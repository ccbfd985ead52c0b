#pragma once

#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/configuration.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::perception {

/// The mesh with every vertex moved by `margin` metres along its
/// area-weighted vertex normal (the sum of its triangles' cross products;
/// triangles face outward, so a positive margin grows the mesh). Vertices
/// no triangle uses stay where they are. A fused surface lies up to a
/// millimetre or two inside the true one, so a planner grows it by a margin.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin);

/// As above, but a vertex that is not visible (mesh.visible[v] == 0: on a
/// fused mesh, the unseen frontier) moves by `frontier_margin` instead:
/// beside a silhouette, free-space carving can put the frontier up to about
/// a voxel inside the true surface, while a measured surface lies within a
/// millimetre or two of it. A mesh without `visible` flags counts as all
/// visible.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin, double frontier_margin);

/// As above, but only the non-visible vertices within `frontier_radius` of
/// a visible one (the frontier where it meets a measured surface, i.e.
/// beside the silhouettes of what was seen) move by frontier_margin; the
/// rest of the frontier moves by `margin`. An infinite radius is the
/// overload above; a radius <= 0 grows every vertex by `margin`.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin, double frontier_margin,
    double frontier_radius);

/// A ball of space proven free (e.g. part of the arm's own solid where it
/// is now: nothing can be there).
struct FreeBall {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// The arm's solid at C as balls of radius w_i on each section's backbone,
/// at most w_i / 2 apart (inside the swept solid, so proven free where the
/// arm is). Empty when C does not fit the arm.
std::vector<FreeBall> ArmSolidBalls(const planner::ArmModel& arm,
                                    const planner::Configuration& C);

/// As above, then every unseen vertex (not visible) that lies inside a
/// proven-free ball is moved radially out to its surface: no unseen surface
/// can be where the arm is, and a frontier grown into the arm's own place
/// would make that place infeasible. Visible (measured) vertices stay.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, double margin, double frontier_margin,
    double frontier_radius, const std::vector<FreeBall>& proven_free);

}  // namespace tendril::perception
