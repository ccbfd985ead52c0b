#include "arc_cover.h"

#include <algorithm>
#include <cmath>

#include "tendril/model/kinematics.h"

namespace tendril::planner {
namespace {

// Sagitta of a sub-arc of length L: (1 − cos(κL/2))/κ = 2 sin²(κL/4)/κ,
// written so it keeps its precision as κL → 0.
double Sagitta(double curvature, double L) {
  if (curvature <= 0.0) return 0.0;
  const double s = std::sin(0.25 * curvature * L);
  return 2.0 * s * s / curvature;
}

}  // namespace

void ArcCover::Reset(const Eigen::Isometry3d& X_WS, double curvature,
                     double length, double tip_length) {
  X_WS_ = X_WS;
  curvature_ = curvature;
  length_ = length;
  tip_start_ = length - std::clamp(tip_length, 0.0, length);
  pieces_.clear();
  body_tops_.clear();
  tip_tops_.clear();
  all_tops_.clear();
  if (tip_start_ > 0.0) AddZone(0.0, tip_start_, &body_tops_);
  AddZone(tip_start_, length_, &tip_tops_);
  all_tops_ = body_tops_;
  all_tops_.insert(all_tops_.end(), tip_tops_.begin(), tip_tops_.end());
}

void ArcCover::AddZone(double t0, double t1, std::vector<int>* tops) {
  // Top pieces bend by at most π/2 so that the chord bound holds (it needs
  // ≤ π) with margin.
  const int count = std::max(
      1, static_cast<int>(std::ceil(curvature_ * (t1 - t0) / (0.5 * M_PI))));
  Eigen::Vector3d p_prev = PointAt(t0);
  double t_prev = t0;
  for (int k = 1; k <= count; ++k) {
    const double t = k == count ? t1 : t0 + (t1 - t0) * k / count;
    const Eigen::Vector3d p = PointAt(t);
    tops->push_back(AddPiece(t_prev, t, p_prev, p));
    t_prev = t;
    p_prev = p;
  }
}

int ArcCover::AddPiece(double t0, double t1, const Eigen::Vector3d& p0_W,
                       const Eigen::Vector3d& p1_W) {
  Piece piece;
  piece.t0 = t0;
  piece.t1 = t1;
  piece.p0_W = p0_W;
  piece.p1_W = p1_W;
  piece.sagitta = Sagitta(curvature_, t1 - t0);
  piece.bounding_radius = 0.5 * (p1_W - p0_W).norm() + piece.sagitta;
  pieces_.push_back(piece);
  return static_cast<int>(pieces_.size()) - 1;
}

int ArcCover::Split(int i) {
  if (pieces_[i].first_child >= 0) return pieces_[i].first_child;
  const double t0 = pieces_[i].t0;
  const double t1 = pieces_[i].t1;
  const Eigen::Vector3d p0 = pieces_[i].p0_W;
  const Eigen::Vector3d p1 = pieces_[i].p1_W;
  const double tm = 0.5 * (t0 + t1);
  const Eigen::Vector3d pm = PointAt(tm);
  const int first = AddPiece(t0, tm, p0, pm);
  AddPiece(tm, t1, pm, p1);
  pieces_[i].first_child = first;
  return first;
}

Eigen::Vector3d ArcCover::PointAt(double t) const {
  return X_WS_ * ArcPoint(curvature_, t);
}

double ArcCover::ArcLengthAt(const PieceHit& hit) const {
  const Piece& p = pieces_[hit.piece];
  return ClosestArcLength(p.p0_W + hit.fraction * (p.p1_W - p.p0_W), p.t0,
                          p.t1);
}

double ArcCover::ClosestArcLength(const Eigen::Vector3d& q_W, double t_lo,
                                  double t_hi) const {
  if (t_hi < 0.0) t_hi = length_;
  const Eigen::Vector3d q_S = X_WS_.inverse() * q_W;
  // Below this curvature the circle is indistinguishable from its tangent
  // over any arm length (sagitta < 1e-12 m for s < 1 m).
  if (curvature_ < 1e-11) return std::clamp(q_S.z(), t_lo, t_hi);
  const double r = 1.0 / curvature_;
  // Relative to the centre (r, 0, 0), the point at angle θ = κt is
  // r(−cos θ, 0, sin θ).
  const double vx = q_S.x() - r;
  const double vz = q_S.z();
  if (vx == 0.0 && vz == 0.0) return t_lo;
  double theta = std::atan2(vz, -vx);
  if (theta < 0.0) theta += 2.0 * M_PI;
  const double lo = curvature_ * t_lo;
  const double hi = curvature_ * t_hi;
  if (theta >= lo && theta <= hi) return theta / curvature_;
  // Outside the span: the distance to a circle point grows with its angular
  // distance from θ, so the end nearer in angle (mod 2π) is nearest.
  auto angular = [](double a, double b) {
    const double d = std::fmod(std::abs(a - b), 2.0 * M_PI);
    return std::min(d, 2.0 * M_PI - d);
  };
  return angular(theta, lo) <= angular(theta, hi) ? t_lo : t_hi;
}

}  // namespace tendril::planner
