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

/// How a fused mesh is grown into the planner's target (the one rule of
/// tendril-plan --simulate and tendril-planner; docs/perception.md).
struct MeshMargins {
  /// Every vertex moves out by this much along its normal: a fused
  /// surface lies up to a millimetre or two inside the true one (noise,
  /// grazing views); teapot_u pressed 2.1 mm into the true world without
  /// it.
  double surface = 0.002;
  /// A vertex that is not visible (mesh.visible[v] == 0: the unseen
  /// frontier) within frontier_radius of a visible one moves by this
  /// instead: beside a silhouette, free-space carving can put the frontier
  /// up to a voxel inside the true surface (held-out s0002: 4 mm).
  double frontier = 0.004;
  /// Infinite: every frontier vertex gets `frontier`; <= 0: none does.
  double frontier_radius = 0.006;
  /// An observed vertex within this distance of an unseen vertex that gets
  /// `frontier` gets `frontier` too (when it exceeds `surface`): the
  /// measured surface's border rises with the frontier beside it instead
  /// of lying in a 2 mm trough below it, where the frontier (on which no
  /// contact counts) is the nearest triangle to an arm lying on the
  /// observed patch. Only grows the mesh further (<= 0: none). teapot_u
  /// nearest closes with it and does not without it.
  double observed_border = 0.006;
};

/// OffsetAlongVertexNormals by `margins` (a mesh without `visible` flags
/// counts as all visible); then every unseen vertex that lies inside a
/// proven-free ball is moved radially out to its surface: no unseen
/// surface can be where the arm is, and a frontier grown into the arm's
/// own place would make that place infeasible. Visible vertices stay.
planner::TriangleMesh OffsetAlongVertexNormals(
    const planner::TriangleMesh& mesh, const MeshMargins& margins,
    const std::vector<FreeBall>& proven_free = {});

}  // namespace tendril::perception
