#include "tendril/planner/contour_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace tendril::planner {
namespace {

using Vec2 = Eigen::Vector2d;  // (x, z) in the plane P_1.

// The contour resampled every `spacing` or finer, with outward normals and
// arc length, and a test for "closer than r to it, or inside it".
class Contour {
 public:
  Contour(const CrossSectionPolyline& poly, double spacing)
      : closed_(poly.closed) {
    const int n = poly.num_vertices();
    const int segments = closed_ ? n : n - 1;
    for (int k = 0; k < segments; ++k) {
      const CrossSectionVertex& a = poly.vertices[k];
      const CrossSectionVertex& b = poly.vertices[(k + 1) % n];
      const Vec2 pa(a.x, a.z), pb(b.x, b.z);
      const int pieces =
          std::max(1, static_cast<int>(std::ceil((pb - pa).norm() / spacing)));
      for (int q = 0; q < pieces; ++q) {
        const double u = static_cast<double>(q) / pieces;
        points_.push_back((1.0 - u) * pa + u * pb);
        // A point between two cut vertices is seen when both are.
        seen_.push_back(q == 0 ? a.visible : (a.visible && b.visible));
      }
    }
    if (!closed_) {
      const CrossSectionVertex& last = poly.vertices[n - 1];
      points_.emplace_back(last.x, last.z);
      seen_.push_back(last.visible);
    }
    const int m = size();
    arc_.assign(m, 0.0);
    for (int j = 1; j < m; ++j) {
      arc_[j] = arc_[j - 1] + (points_[j] - points_[j - 1]).norm();
    }
    perimeter_ = closed_ ? arc_[m - 1] + (points_[0] - points_[m - 1]).norm()
                         : arc_[m - 1];
    normals_.resize(m);
    for (int j = 0; j < m; ++j) {
      Vec2 sum = Vec2::Zero();
      auto add = [&](int a, int b) {
        const Vec2 d = points_[b] - points_[a];
        if (d.norm() > 0.0) sum += Vec2(-d.y(), d.x()).normalized();
      };
      if (closed_ || j > 0) add((j - 1 + m) % m, j);
      if (closed_ || j + 1 < m) add(j, (j + 1) % m);
      Vec2 normal = sum.norm() > 0.0 ? Vec2(sum.normalized()) : Vec2(1.0, 0.0);
      // Outward is where a small step leaves the (closed-up) polygon.
      if (Inside(points_[j] + 1e-5 * normal)) normal = -normal;
      normals_[j] = normal;
    }
  }

  int size() const { return static_cast<int>(points_.size()); }
  bool closed() const { return closed_; }
  double perimeter() const { return perimeter_; }
  const Vec2& point(int j) const { return points_[j]; }
  const Vec2& normal(int j) const { return normals_[j]; }
  bool seen(int j) const { return seen_[j]; }
  // Arc length from sample `from` forward to sample `to` (wrapping).
  double Along(int from, int to) const {
    const double d = arc_[to] - arc_[from];
    return d >= 0.0 ? d : d + perimeter_;
  }

  int Nearest(const Vec2& q) const {
    int best = 0;
    double best_d = INFINITY;
    for (int j = 0; j < size(); ++j) {
      const double d = (points_[j] - q).squaredNorm();
      if (d < best_d) best_d = d, best = j;
    }
    return best;
  }

  // True when q lies inside the polygon or closer than r to the contour.
  bool TooClose(const Vec2& q, double r) const {
    const int m = size();
    const int segments = closed_ ? m : m - 1;
    for (int k = 0; k < segments; ++k) {
      const Vec2& a = points_[k];
      const Vec2& b = points_[(k + 1) % m];
      // Cheap reject before the exact segment distance.
      if (q.x() < std::min(a.x(), b.x()) - r ||
          q.x() > std::max(a.x(), b.x()) + r ||
          q.y() < std::min(a.y(), b.y()) - r ||
          q.y() > std::max(a.y(), b.y()) + r) {
        continue;
      }
      const Vec2 d = b - a;
      const double len2 = d.squaredNorm();
      const double u =
          len2 > 0.0 ? std::clamp((q - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((a + u * d - q).squaredNorm() < r * r) return true;
    }
    return Inside(q);
  }

  // Crossing test; an open chain is closed up by the chord between its ends.
  bool Inside(const Vec2& q) const {
    const int m = size();
    bool inside = false;
    for (int k = 0; k < m; ++k) {
      const Vec2& a = points_[k];
      const Vec2& b = points_[(k + 1) % m];
      if ((a.y() > q.y()) != (b.y() > q.y()) &&
          q.x() < a.x() + (q.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x())) {
        inside = !inside;
      }
    }
    return inside;
  }

 private:
  bool closed_;
  std::vector<Vec2> points_, normals_;
  std::vector<char> seen_;
  std::vector<double> arc_;
  double perimeter_ = 0.0;
};

// Where a section of the planar chain starts: point, tangent t and the
// direction b it bends toward (t turned by −90° about the plane's normal).
struct Pose2 {
  Vec2 p = Vec2::Zero();
  double heading = 0.0;  // t = (sin, cos), b = (cos, −sin).
  Vec2 t() const { return {std::sin(heading), std::cos(heading)}; }
  Vec2 b() const { return {std::cos(heading), -std::sin(heading)}; }
  Vec2 At(double kappa, double sigma) const {
    if (kappa < 1e-12) return p + sigma * t();
    return p + (1.0 - std::cos(kappa * sigma)) / kappa * b() +
           std::sin(kappa * sigma) / kappa * t();
  }
  Pose2 After(double kappa, double s) const {
    return {At(kappa, s), heading + kappa * s};
  }
};

// Whether the arc (κ, s) from `start` keeps every sample farther than r
// from the contour (and outside it).
bool ArcClear(const Contour& contour, const Pose2& start, double kappa,
              double s, double r, double spacing) {
  const int samples = std::max(2, static_cast<int>(std::ceil(s / spacing)));
  for (int q = 1; q <= samples; ++q) {
    if (contour.TooClose(start.At(kappa, s * q / samples), r)) return false;
  }
  return true;
}

// The planar section IK: the arc from `start` through Q; false when Q lies
// on the other side or the arc leaves the limits.
bool ArcTo(const Pose2& start, const Vec2& Q, const SectionLimits& lim,
           double* kappa, double* s) {
  const Vec2 r = Q - start.p;
  const double rho = r.dot(start.b()), zeta = r.dot(start.t());
  if (rho < -1e-9) return false;
  if (rho <= 1e-9) {
    if (zeta <= 0.0) return false;
    *kappa = 0.0;
    *s = zeta;
  } else {
    *kappa = 2.0 * rho / (rho * rho + zeta * zeta);
    double theta = std::atan2(*kappa * zeta, 1.0 - *kappa * rho);
    if (theta < 0.0) theta += 2.0 * M_PI;
    *s = theta / *kappa;
  }
  return *kappa <= lim.curvature_max && *s >= lim.length_min &&
         *s <= lim.length_max && *kappa * *s < 2.0 * M_PI - 0.2;
}

}  // namespace

ContourFitResult FitArmToContour(const ArmModel& arm,
                                 const Configuration& C_current,
                                 const CrossSectionPolyline& polyline,
                                 const ContourFitRequest& request) {
  const int n = arm.num_sections();
  if (static_cast<int>(C_current.size()) != n) {
    throw std::invalid_argument("FitArmToContour: configuration has " +
                                std::to_string(C_current.size()) +
                                " sections, the arm has " + std::to_string(n));
  }
  if (polyline.num_vertices() < 2) {
    throw std::invalid_argument("FitArmToContour: the polyline has " +
                                std::to_string(polyline.num_vertices()) +
                                " vertices, at least 2 are needed");
  }
  const int first = request.first_section;
  if (first < 0 || first >= n) {
    throw std::invalid_argument("FitArmToContour: first_section " +
                                std::to_string(first) + " is not one of the " +
                                std::to_string(n) + " sections");
  }
  ContourFitResult result;
  result.C = C_current;
  for (int i = first + 1; i < n; ++i) result.C[i].phi = 0.0;
  const Contour contour(polyline, request.spacing);
  // The whole chain follows at most the perimeter less room for its first
  // section, so the tip does not run into it.
  const double max_followed =
      contour.closed() ? contour.perimeter() - 4.0 * arm.sections[first].radius
                       : contour.perimeter();
  Pose2 pose;  // The first section's base: the plane's origin, tangent z.
  int start_sample = -1;  // Where the previous section ended on the contour.
  for (int i = first; i < n; ++i) {
    const SectionLimits& lim = arm.sections[i];
    const double offset = lim.radius + request.gap;
    const double keep_off = lim.radius + request.clearance;
    const int from = start_sample >= 0 ? start_sample : contour.Nearest(pose.p);
    // Candidates ahead: seen samples in the wrapping direction, no farther
    // along than the section could follow (unseen ones are passed, not
    // aimed at).
    std::vector<int> ahead;
    const int m = contour.size();
    for (int step = 1; step < m; ++step) {
      const int j = from + step;
      if (!contour.closed() && j >= m) break;
      const int jj = j % m;
      const double along = contour.Along(from, jj);
      if (along > 1.5 * lim.length_max) break;
      if (result.contour_followed + along > max_followed) break;
      if (request.seen_only && !contour.seen(jj)) continue;
      ahead.push_back(jj);
    }
    auto try_sample = [&](int j, double* kappa, double* s) {
      const Vec2 Q = contour.point(j) + offset * contour.normal(j);
      return ArcTo(pose, Q, lim, kappa, s) &&
             ArcClear(contour, pose, *kappa, *s, keep_off, request.spacing);
    };
    // Farthest first, coarsely, then the few just beyond the first fit.
    int chosen = -1;
    double kappa = 0.0, s = 0.0;
    constexpr int kStride = 4;
    const int count = static_cast<int>(ahead.size());
    for (int k = count - 1; k >= 0 && chosen < 0; k -= kStride) {
      double kk, ss;
      if (!try_sample(ahead[k], &kk, &ss)) continue;
      chosen = k, kappa = kk, s = ss;
      for (int f = std::min(count - 1, k + kStride - 1); f > k; --f) {
        if (try_sample(ahead[f], &kk, &ss)) {
          chosen = f, kappa = kk, s = ss;
          break;
        }
      }
    }
    if (chosen >= 0) {
      result.C[i].curvature = kappa;
      result.C[i].length = s;
      ++result.sections_on_contour;
      result.contour_followed += contour.Along(from, ahead[chosen]);
      start_sample = ahead[chosen];
    } else {
      // Nothing to follow: keep the section's shape, or the nearest one to
      // it that stays clear in the plane.
      const SectionConfig& cur = C_current[i];
      double best = INFINITY;
      constexpr int kKappas = 12;
      for (int a = -1; a <= kKappas; ++a) {
        const double kk =
            a < 0 ? cur.curvature : lim.curvature_max * a / kKappas;
        for (double ss : {cur.length, lim.length_min, lim.length_max}) {
          if (kk * ss >= 2.0 * M_PI - 0.2) continue;
          const double cost =
              std::abs(kk - cur.curvature) / std::max(lim.curvature_max, 1e-9) +
              std::abs(ss - cur.length) /
                  std::max(lim.length_max - lim.length_min, 1e-9);
          if (cost >= best) continue;
          if (!ArcClear(contour, pose, kk, ss, keep_off, request.spacing)) {
            continue;
          }
          best = cost, kappa = kk, s = ss;
        }
      }
      if (!std::isfinite(best)) kappa = cur.curvature, s = cur.length;
      result.C[i].curvature = kappa;
      result.C[i].length = s;
      start_sample = -1;
    }
    pose = pose.After(result.C[i].curvature, result.C[i].length);
  }
  result.message = std::to_string(result.sections_on_contour) + " of " +
                   std::to_string(n - first) + " sections on the contour, " +
                   std::to_string(result.contour_followed) + " m followed";
  return result;
}

}  // namespace tendril::planner
