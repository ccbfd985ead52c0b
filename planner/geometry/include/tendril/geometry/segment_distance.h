#pragma once

#include <Eigen/Core>

namespace tendril::planner {

/// The closest pair of points between two convex sets and their distance.
///
/// `p` lies on the first set, `q` on the second; distance = |p − q|. When the
/// sets intersect, distance is 0 and p = q is a common point.
struct ClosestPoints {
  double distance = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
};

/// The closest points of segments [p0, p1] and [q0, q1].
///
/// Exact up to rounding; degenerate (zero-length) segments are points. Never
/// throws.
ClosestPoints SegmentSegmentClosest(const Eigen::Vector3d& p0,
                                    const Eigen::Vector3d& p1,
                                    const Eigen::Vector3d& q0,
                                    const Eigen::Vector3d& q1);

/// The point of the solid triangle (a, b, c) nearest to p.
///
/// Degenerate triangles (zero area) are handled as their longest edge's hull.
Eigen::Vector3d PointTriangleClosest(const Eigen::Vector3d& p,
                                     const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b,
                                     const Eigen::Vector3d& c);

/// The closest points of segment [p0, p1] (p) and triangle (a, b, c) (q).
///
/// Exact: 0 when the segment pierces the triangle, otherwise the minimum over
/// the two endpoints against the triangle and the segment against the three
/// edges (one of these realises the minimum of two disjoint convex sets).
ClosestPoints SegmentTriangleClosest(const Eigen::Vector3d& p0,
                                     const Eigen::Vector3d& p1,
                                     const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b,
                                     const Eigen::Vector3d& c);

/// The closest points of segment [p0_B, p1_B] (p) and the solid box
/// [−half, half] (q), all in the box frame B.
///
/// Exact: the squared distance is a convex piecewise-quadratic function of the
/// segment parameter, minimised piece by piece.
ClosestPoints SegmentBoxClosest(const Eigen::Vector3d& p0_B,
                                const Eigen::Vector3d& p1_B,
                                const Eigen::Vector3d& half_extents);

/// The point of the solid box [−half, half] nearest to p_B (box frame).
Eigen::Vector3d PointBoxClosest(const Eigen::Vector3d& p_B,
                                const Eigen::Vector3d& half_extents);

/// The point of the solid cylinder (axis z, |z| ≤ half_length, radius) nearest
/// to p_C, in the cylinder frame C.
Eigen::Vector3d PointCylinderClosest(const Eigen::Vector3d& p_C, double radius,
                                     double half_length);

/// The closest points of segment [p0_C, p1_C] (p) and the solid cylinder (q),
/// in the cylinder frame C (axis z, centred, |z| ≤ half_length).
///
/// The distance to a convex set is convex along the segment, so a golden
/// section search finds it; the segment parameter is resolved to 1e-10 of the
/// segment, i.e. the distance is exact to ~1e-10 · |p1 − p0| + rounding.
/// Stops early (with some point at distance ≤ stop_below) when it finds one,
/// so callers that need only "is it closer than r" can pass r.
ClosestPoints SegmentCylinderClosest(const Eigen::Vector3d& p0_C,
                                     const Eigen::Vector3d& p1_C, double radius,
                                     double half_length,
                                     double stop_below = -1.0);

}  // namespace tendril::planner
