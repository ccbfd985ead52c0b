#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

namespace tendril::planner {

/// A piece of an ArcCover that decided a query, and where along its chord.
struct PieceHit {
  int piece = -1;         ///< −1: nothing found.
  double fraction = 0.0;  ///< Of the chord, from p0, of the nearest point.

  bool found() const { return piece >= 0; }
};

/// A lazily refined hierarchy of chord capsules that covers one section's
/// backbone arc.
///
/// A piece is the sub-arc c([t0, t1]) with its chord [p0, p1] (both ends on the
/// arc) and its sagitta h = (1 − cos(κL/2))/κ, L = t1 − t0. Every piece bends
/// by at most π/2, and for such an arc the chord and the arc are within
/// Hausdorff distance exactly h of each other. Hence for any set X, with d the
/// distance from the chord to X and D the distance from the sub-arc to X,
///     d − h ≤ D ≤ d + h,
/// so a capsule of radius r + h around the chord contains the tube of radius r
/// around the sub-arc, and a capsule of radius r − h lies inside it. Queries
/// use the outer capsule to prune and the inner one to confirm, and split a
/// piece (halving L quarters h) only while neither decides.
///
/// The arc is split at creation into a body zone [0, s − tip] and a tip zone
/// [s − tip, s]; each zone's top pieces are listed separately so a query can
/// tell where along the section something happens. Children are created on
/// demand by Split() and kept until the next Reset().
class ArcCover {
 public:
  /// One sub-arc and its chord.
  struct Piece {
    double t0 = 0.0;  ///< Arc length where the piece starts.
    double t1 = 0.0;  ///< Arc length where it ends.
    Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();  ///< c(t0).
    Eigen::Vector3d p1_W = Eigen::Vector3d::Zero();  ///< c(t1).
    double sagitta = 0.0;  ///< Hausdorff distance between arc and chord.
    /// Radius of a ball around the chord's midpoint holding the sub-arc:
    /// half the chord plus the sagitta.
    double bounding_radius = 0.0;
    int first_child = -1;  ///< Index of the first child; −1 until split.

    double length() const { return t1 - t0; }
    /// The fraction of the chord, from p0, at the chord point nearest p
    /// (|p − p0| / |p1 − p0|, capped at 1; 0 for a point chord).
    double ChordFraction(const Eigen::Vector3d& p) const {
      const double len = (p1_W - p0_W).norm();
      return len > 0.0 ? std::min(1.0, (p - p0_W).norm() / len) : 0.0;
    }
  };

  ArcCover() = default;

  /// Covers the backbone c(t) = X_WS · r(κ, t), t ∈ [0, length].
  ///
  /// `tip_length` is the length of the tip zone, clamped to [0, length]; when
  /// it covers the whole section there is no body zone. Requires κ ≥ 0,
  /// length ≥ 0 and κ·length < 2π (not checked).
  void Reset(const Eigen::Isometry3d& X_WS, double curvature, double length,
             double tip_length);

  /// Splits piece `i` at its middle (once; later calls return the same
  /// children) and returns the index of its first child; the second child is
  /// that index + 1. Invalidates references to pieces.
  int Split(int i);

  const Piece& piece(int i) const { return pieces_[i]; }
  int num_pieces() const { return static_cast<int>(pieces_.size()); }

  /// The top pieces of the body zone (empty when the tip zone covers all).
  const std::vector<int>& body_tops() const { return body_tops_; }
  /// The top pieces of the tip zone.
  const std::vector<int>& tip_tops() const { return tip_tops_; }
  /// Body then tip top pieces: the whole section.
  const std::vector<int>& all_tops() const { return all_tops_; }

  /// The arc length of the backbone point of the hit's piece nearest to the
  /// point `hit.fraction` along its chord (so within the piece's sagitta of
  /// that chord point).
  double ArcLengthAt(const PieceHit& hit) const;

  /// The backbone point c(t), in W.
  Eigen::Vector3d PointAt(double t) const;

  /// The arc length t* ∈ [t_lo, t_hi] of the backbone point of c([t_lo,
  /// t_hi]) nearest to q_W; by default over the whole section.
  ///
  /// Exact (in closed form); when every point is equally near (q on the
  /// circle's axis) returns t_lo.
  double ClosestArcLength(const Eigen::Vector3d& q_W, double t_lo = 0.0,
                          double t_hi = -1.0) const;

  double curvature() const { return curvature_; }
  double length() const { return length_; }
  /// Arc length where the tip zone starts.
  double tip_start() const { return tip_start_; }

 private:
  int AddPiece(double t0, double t1, const Eigen::Vector3d& p0_W,
               const Eigen::Vector3d& p1_W);
  void AddZone(double t0, double t1, std::vector<int>* tops);

  Eigen::Isometry3d X_WS_ = Eigen::Isometry3d::Identity();
  double curvature_ = 0.0;
  double length_ = 0.0;
  double tip_start_ = 0.0;
  std::vector<Piece> pieces_;
  std::vector<int> body_tops_;
  std::vector<int> tip_tops_;
  std::vector<int> all_tops_;
};

}  // namespace tendril::planner
