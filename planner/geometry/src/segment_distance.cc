#include "tendril/geometry/segment_distance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace tendril::planner {
namespace {

using Eigen::Vector3d;

// The point of segment [a, b] nearest to p.
Vector3d PointSegmentClosest(const Vector3d& p, const Vector3d& a,
                             const Vector3d& b) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

}  // namespace

ClosestPoints SegmentSegmentClosest(const Vector3d& p0, const Vector3d& p1,
                                    const Vector3d& q0, const Vector3d& q1) {
  const Vector3d d1 = p1 - p0;
  const Vector3d d2 = q1 - q0;
  const Vector3d r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a <= 0.0 && e <= 0.0) {
    // Both are points.
  } else if (a <= 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      // Near-parallel: any s works for the lines; the clamps below then find
      // the right end.
      if (denom > 1e-14 * a * e) {
        s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
      }
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  ClosestPoints out;
  out.p = p0 + s * d1;
  out.q = q0 + t * d2;
  out.distance = (out.p - out.q).norm();
  return out;
}

Vector3d PointTriangleClosest(const Vector3d& p, const Vector3d& a,
                              const Vector3d& b, const Vector3d& c) {
  // Voronoi regions of the vertices, then edges, then the face.
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return a + (d1 / (d1 - d3)) * ab;
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;  // = |ab × ac|², zero for a sliver.
  if (!(sum > 0.0)) {
    const Vector3d e0 = PointSegmentClosest(p, a, b);
    const Vector3d e1 = PointSegmentClosest(p, b, c);
    const Vector3d e2 = PointSegmentClosest(p, c, a);
    const double n0 = (p - e0).squaredNorm();
    const double n1 = (p - e1).squaredNorm();
    const double n2 = (p - e2).squaredNorm();
    if (n0 <= n1 && n0 <= n2) return e0;
    return n1 <= n2 ? e1 : e2;
  }
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

ClosestPoints SegmentTriangleClosest(const Vector3d& p0, const Vector3d& p1,
                                     const Vector3d& a, const Vector3d& b,
                                     const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0.0) {
    const double da = n.dot(p0 - a);
    const double db = n.dot(p1 - a);
    if (((da <= 0.0 && db >= 0.0) || (da >= 0.0 && db <= 0.0)) && da != db) {
      const Vector3d x = p0 + (da / (da - db)) * (p1 - p0);
      if (n.dot((b - a).cross(x - a)) >= 0.0 &&
          n.dot((c - b).cross(x - b)) >= 0.0 &&
          n.dot((a - c).cross(x - c)) >= 0.0) {
        ClosestPoints hit;
        hit.p = x;
        hit.q = x;
        hit.distance = 0.0;
        return hit;
      }
    }
  }
  ClosestPoints best;
  best.p = p0;
  best.q = PointTriangleClosest(p0, a, b, c);
  double best2 = (best.p - best.q).squaredNorm();
  const Vector3d q1 = PointTriangleClosest(p1, a, b, c);
  const double d1 = (p1 - q1).squaredNorm();
  if (d1 < best2) {
    best2 = d1;
    best.p = p1;
    best.q = q1;
  }
  const Vector3d* const verts[3] = {&a, &b, &c};
  for (int k = 0; k < 3; ++k) {
    const ClosestPoints e =
        SegmentSegmentClosest(p0, p1, *verts[k], *verts[(k + 1) % 3]);
    const double d2 = e.distance * e.distance;
    if (d2 < best2) {
      best2 = d2;
      best.p = e.p;
      best.q = e.q;
    }
  }
  best.distance = std::sqrt(best2);
  return best;
}

Vector3d PointBoxClosest(const Vector3d& p_B, const Vector3d& half_extents) {
  return p_B.cwiseMax(-half_extents).cwiseMin(half_extents);
}

ClosestPoints SegmentBoxClosest(const Vector3d& p0_B, const Vector3d& p1_B,
                                const Vector3d& half_extents) {
  const Vector3d d = p1_B - p0_B;
  // Breakpoints where a coordinate crosses a face plane; between two of them
  // the set of violated slabs is fixed and the squared distance a quadratic.
  double ts[8];
  int n = 0;
  ts[n++] = 0.0;
  ts[n++] = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) continue;
    for (const double face : {-half_extents[k], half_extents[k]}) {
      const double t = (face - p0_B[k]) / d[k];
      if (t > 0.0 && t < 1.0) ts[n++] = t;
    }
  }
  for (int i = 1; i < n; ++i) {  // Insertion sort of ≤ 8 values.
    const double v = ts[i];
    int j = i;
    for (; j > 0 && ts[j - 1] > v; --j) ts[j] = ts[j - 1];
    ts[j] = v;
  }
  double best_f = std::numeric_limits<double>::infinity();
  double best_t = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    const double ta = ts[i];
    const double tb = ts[i + 1];
    if (i > 0 && tb <= ta) continue;
    const double tm = 0.5 * (ta + tb);
    double A = 0.0, B = 0.0, C = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double x = p0_B[k] + tm * d[k];
      double off;
      if (x > half_extents[k]) {
        off = p0_B[k] - half_extents[k];
      } else if (x < -half_extents[k]) {
        off = p0_B[k] + half_extents[k];
      } else {
        continue;
      }
      A += d[k] * d[k];
      B += 2.0 * off * d[k];
      C += off * off;
    }
    const double t = A > 0.0 ? std::clamp(-B / (2.0 * A), ta, tb) : ta;
    const double f = (A * t + B) * t + C;
    if (f < best_f) {
      best_f = f;
      best_t = t;
    }
  }
  ClosestPoints out;
  out.p = p0_B + best_t * d;
  out.q = PointBoxClosest(out.p, half_extents);
  out.distance = (out.p - out.q).norm();
  return out;
}

Vector3d PointCylinderClosest(const Vector3d& p_C, double radius,
                              double half_length) {
  Vector3d q = p_C;
  const double rho = std::hypot(p_C.x(), p_C.y());
  if (rho > radius) {
    q.x() *= radius / rho;
    q.y() *= radius / rho;
  }
  q.z() = std::clamp(p_C.z(), -half_length, half_length);
  return q;
}

ClosestPoints SegmentCylinderClosest(const Vector3d& p0_C, const Vector3d& p1_C,
                                     double radius, double half_length,
                                     double stop_below) {
  const Vector3d d = p1_C - p0_C;
  auto dist = [&](double t) {
    const Vector3d p = p0_C + t * d;
    return (p - PointCylinderClosest(p, radius, half_length)).norm();
  };
  double best_t = 0.0;
  double best = dist(0.0);
  const double f_end = dist(1.0);
  if (f_end < best) {
    best = f_end;
    best_t = 1.0;
  }
  if (best > stop_below && d.squaredNorm() > 0.0) {
    constexpr double kInvPhi = 0.6180339887498949;
    double lo = 0.0, hi = 1.0;
    double x1 = hi - kInvPhi * (hi - lo);
    double x2 = lo + kInvPhi * (hi - lo);
    double f1 = dist(x1);
    double f2 = dist(x2);
    while (hi - lo > 1e-10) {
      if (f1 < best) {
        best = f1;
        best_t = x1;
      }
      if (f2 < best) {
        best = f2;
        best_t = x2;
      }
      if (best <= stop_below) break;
      if (f1 <= f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - kInvPhi * (hi - lo);
        f1 = dist(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + kInvPhi * (hi - lo);
        f2 = dist(x2);
      }
    }
  }
  ClosestPoints out;
  out.p = p0_C + best_t * d;
  out.q = PointCylinderClosest(out.p, radius, half_length);
  out.distance = (out.p - out.q).norm();
  return out;
}

}  // namespace tendril::planner
