#include "arc_cover.h"

#include <gtest/gtest.h>

#include <random>

#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"

namespace tendril::planner {
namespace {

using Eigen::Vector3d;

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().matrix();
  X.translation() = Vector3d(u(rng), u(rng), u(rng));
  return X;
}

// Splits pieces at random to depth `depth` and returns every piece visited.
std::vector<int> RandomPieces(ArcCover* cover, std::mt19937_64& rng,
                              int depth) {
  std::vector<int> out = cover->all_tops();
  std::vector<int> frontier = out;
  for (int d = 0; d < depth; ++d) {
    std::vector<int> next;
    for (int i : frontier) {
      if (rng() % 2 == 0) continue;
      const int c = cover->Split(i);
      next.push_back(c);
      next.push_back(c + 1);
    }
    out.insert(out.end(), next.begin(), next.end());
    frontier = next;
  }
  return out;
}

TEST(ArcCoverTest, ChordsAndArcsAreWithinTheSagitta) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d X_WS = RandomPose(rng);
    const double s = std::uniform_real_distribution<double>(0.01, 0.4)(rng);
    const double kappa =
        trial % 10 == 0
            ? 0.0
            : std::uniform_real_distribution<double>(0.0, 6.2 / s)(rng);
    ArcCover cover;
    cover.Reset(X_WS, kappa, s, 0.3 * s);
    for (int i : RandomPieces(&cover, rng, 5)) {
      const ArcCover::Piece p = cover.piece(i);
      // Bends by at most π/2.
      EXPECT_LE(kappa * p.length(), 0.5 * M_PI + 1e-12);
      EXPECT_TRUE(p.p0_W.isApprox(X_WS * ArcPoint(kappa, p.t0), 1e-12));
      EXPECT_TRUE(p.p1_W.isApprox(X_WS * ArcPoint(kappa, p.t1), 1e-12));
      // Every arc point within h of the chord, and the bound is tight-ish:
      // the arc's middle is h from it.
      double worst = 0.0;
      std::vector<Vector3d> arc;
      for (int k = 0; k <= 200; ++k) {
        const Vector3d c = X_WS * ArcPoint(kappa, p.t0 + p.length() * k / 200);
        arc.push_back(c);
        worst = std::max(worst, brute::PointSegmentDistance(c, p.p0_W, p.p1_W));
        EXPECT_LE((c - 0.5 * (p.p0_W + p.p1_W)).norm(),
                  p.bounding_radius + 1e-12);
      }
      EXPECT_LE(worst, p.sagitta + 1e-12);
      EXPECT_NEAR(worst, p.sagitta, 1e-9);
      // Every chord point within h of the arc (sampled arc: + half a step).
      const double step = p.length() / 200;
      for (int k = 0; k <= 50; ++k) {
        const Vector3d q = p.p0_W + (p.p1_W - p.p0_W) * (k / 50.0);
        double nearest = brute::kInf;
        for (const Vector3d& c : arc)
          nearest = std::min(nearest, (c - q).norm());
        EXPECT_LE(nearest, p.sagitta + 0.5 * step + 1e-12);
      }
    }
  }
}

TEST(ArcCoverTest, ZonesTileTheSection) {
  ArcCover cover;
  const double s = 0.25, kappa = 20.0;  // Bends 5 rad.
  cover.Reset(Eigen::Isometry3d::Identity(), kappa, s, 0.04);
  EXPECT_DOUBLE_EQ(cover.tip_start(), 0.21);
  double t = 0.0;
  for (int i : cover.body_tops()) {
    EXPECT_DOUBLE_EQ(cover.piece(i).t0, t);
    t = cover.piece(i).t1;
  }
  EXPECT_DOUBLE_EQ(t, 0.21);
  for (int i : cover.tip_tops()) {
    EXPECT_DOUBLE_EQ(cover.piece(i).t0, t);
    t = cover.piece(i).t1;
  }
  EXPECT_DOUBLE_EQ(t, s);
  EXPECT_EQ(cover.body_tops().size(), 3u);  // ceil(4.2 / (π/2)).
  // A tip zone longer than the section leaves no body.
  cover.Reset(Eigen::Isometry3d::Identity(), 0.0, 0.03, 0.04);
  EXPECT_TRUE(cover.body_tops().empty());
  ASSERT_EQ(cover.tip_tops().size(), 1u);
  EXPECT_DOUBLE_EQ(cover.piece(cover.tip_tops()[0]).t1, 0.03);
  // Splitting twice gives the same children.
  const int top = cover.tip_tops()[0];
  const int c = cover.Split(top);
  EXPECT_EQ(cover.Split(top), c);
  EXPECT_DOUBLE_EQ(cover.piece(c).t1, cover.piece(c + 1).t0);
}

TEST(ArcCoverTest, ClosestArcLengthMatchesSampling) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Isometry3d X_WS = RandomPose(rng);
    const double s = std::uniform_real_distribution<double>(0.05, 0.3)(rng);
    const double kappa =
        trial % 10 == 0
            ? 0.0
            : std::uniform_real_distribution<double>(0.0, 6.2 / s)(rng);
    ArcCover cover;
    cover.Reset(X_WS, kappa, s, 0.0);
    const Vector3d q =
        X_WS * Vector3d(std::uniform_real_distribution<double>(-0.3, 0.3)(rng),
                        std::uniform_real_distribution<double>(-0.1, 0.1)(rng),
                        std::uniform_real_distribution<double>(-0.3, 0.3)(rng));
    // Over the whole section and over a random sub-range.
    double lo = 0.0, hi = s;
    if (trial % 2 == 1) {
      lo = std::uniform_real_distribution<double>(0.0, 0.5 * s)(rng);
      hi = std::uniform_real_distribution<double>(lo, s)(rng);
    }
    const double t = cover.ClosestArcLength(q, lo, hi);
    EXPECT_GE(t, lo);
    EXPECT_LE(t, hi);
    const double d = (cover.PointAt(t) - q).norm();
    double sampled = brute::kInf;
    for (int k = 0; k <= 20000; ++k) {
      sampled = std::min(
          sampled, (cover.PointAt(lo + (hi - lo) * k / 20000.0) - q).norm());
    }
    EXPECT_LE(d, sampled + 1e-12);
    EXPECT_GE(d, sampled - 0.5 * (hi - lo) / 20000.0 - 1e-12);
  }
}

}  // namespace
}  // namespace tendril::planner
