#include "tendril/geometry/segment_distance.h"

#include <gtest/gtest.h>

#include <random>

#include "tendril/test_support/brute_force_geometry.h"

namespace tendril::planner {
namespace {

using Eigen::Vector3d;

Vector3d RandomPoint(std::mt19937_64& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vector3d(u(rng), u(rng), u(rng));
}

// min over dense samples of the first segment of an exact point distance:
// an upper bound on the true distance, at most half a sample step above it.
template <typename PointDistance>
double SampledMin(const Vector3d& p0, const Vector3d& p1,
                  const PointDistance& f, int samples = 4000) {
  double best = brute::kInf;
  for (int i = 0; i <= samples; ++i) {
    best = std::min(best, f(p0 + (p1 - p0) * (double(i) / samples)));
  }
  return best;
}

// The answer is a real pair of points at the stated distance, no farther
// apart than the sampled minimum, and not below it by more than the step.
template <typename PointDistance>
void ExpectMatchesSampling(const ClosestPoints& cp, const Vector3d& p0,
                           const Vector3d& p1, const PointDistance& f,
                           double tol = 1e-12) {
  const double sampled = SampledMin(p0, p1, f);
  const double step = (p1 - p0).norm() / 4000;
  EXPECT_NEAR(cp.distance, (cp.p - cp.q).norm(), 1e-12);
  EXPECT_LE(cp.distance, sampled + tol);
  EXPECT_GE(cp.distance, sampled - 0.5 * step - tol);
  // p on the segment.
  EXPECT_LT(brute::PointSegmentDistance(cp.p, p0, p1), 1e-12);
  // q on the other set: its own distance is 0.
  EXPECT_LT(f(cp.q), 1e-9);
}

TEST(SegmentDistanceTest, SegmentSegmentMatchesSampling) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 300; ++i) {
    const Vector3d p0 = RandomPoint(rng), p1 = RandomPoint(rng);
    const Vector3d q0 = RandomPoint(rng), q1 = RandomPoint(rng);
    ExpectMatchesSampling(SegmentSegmentClosest(p0, p1, q0, q1), p0, p1,
                          [&](const Vector3d& x) {
                            return brute::PointSegmentDistance(x, q0, q1);
                          });
  }
}

TEST(SegmentDistanceTest, SegmentSegmentSpecialCases) {
  const Vector3d o = Vector3d::Zero(), z = Vector3d::UnitZ();
  // Parallel, overlapping: the offset.
  EXPECT_NEAR(
      SegmentSegmentClosest(o, z, Vector3d(0.3, 0, 0.5), Vector3d(0.3, 0, 2))
          .distance,
      0.3, 1e-15);
  // Parallel, disjoint along the axis.
  EXPECT_NEAR(
      SegmentSegmentClosest(o, z, Vector3d(0.3, 0, 1.4), Vector3d(0.3, 0, 2))
          .distance,
      0.5, 1e-15);
  // Crossing.
  EXPECT_NEAR(SegmentSegmentClosest(Vector3d(-1, 0, 0), Vector3d(1, 0, 0),
                                    Vector3d(0, -1, 0.2), Vector3d(0, 1, 0.2))
                  .distance,
              0.2, 1e-15);
  // Points.
  EXPECT_NEAR(SegmentSegmentClosest(o, o, z, z).distance, 1.0, 1e-15);
  EXPECT_NEAR(
      SegmentSegmentClosest(o, o, Vector3d(1, -1, 0.5), Vector3d(1, 1, 0.5))
          .distance,
      std::hypot(1.0, 0.5), 1e-15);
}

TEST(SegmentDistanceTest, PointTriangleMatchesTheReference) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 2000; ++i) {
    const Vector3d a = RandomPoint(rng), b = RandomPoint(rng);
    // Every tenth triangle is a sliver with a repeated or collinear vertex.
    const Vector3d c = i % 10 == 0 ? a + 0.5 * (b - a) : RandomPoint(rng);
    const Vector3d p = RandomPoint(rng, 2.0);
    const Vector3d q = PointTriangleClosest(p, a, b, c);
    EXPECT_NEAR((p - q).norm(), brute::PointTriangleDistance(p, a, b, c),
                1e-12);
    EXPECT_LT(brute::PointTriangleDistance(q, a, b, c), 1e-12);
  }
}

TEST(SegmentDistanceTest, SegmentTriangleMatchesSampling) {
  std::mt19937_64 rng(3);
  int piercing = 0;
  for (int i = 0; i < 300; ++i) {
    const Vector3d a = RandomPoint(rng), b = RandomPoint(rng),
                   c = RandomPoint(rng);
    const Vector3d p0 = RandomPoint(rng), p1 = RandomPoint(rng);
    const ClosestPoints cp = SegmentTriangleClosest(p0, p1, a, b, c);
    piercing += cp.distance == 0.0;
    ExpectMatchesSampling(cp, p0, p1, [&](const Vector3d& x) {
      return brute::PointTriangleDistance(x, a, b, c);
    });
  }
  EXPECT_GT(piercing, 10);
}

TEST(SegmentDistanceTest, SegmentBoxMatchesSampling) {
  std::mt19937_64 rng(4);
  for (int i = 0; i < 500; ++i) {
    const Vector3d half =
        RandomPoint(rng).cwiseAbs() + Vector3d::Constant(0.01);
    const Vector3d p0 = RandomPoint(rng, 2.0);
    // Some segments are axis-parallel (zero direction components).
    Vector3d p1 = RandomPoint(rng, 2.0);
    if (i % 5 == 0) p1.y() = p0.y();
    if (i % 7 == 0) p1.z() = p0.z();
    ExpectMatchesSampling(
        SegmentBoxClosest(p0, p1, half), p0, p1,
        [&](const Vector3d& x) { return brute::PointBoxDistance(x, half); });
  }
  // Along a face, 0.25 off it.
  EXPECT_NEAR(SegmentBoxClosest(Vector3d(-3, 1.25, 0), Vector3d(3, 1.25, 0.5),
                                Vector3d(1, 1, 1))
                  .distance,
              0.25, 1e-15);
}

TEST(SegmentDistanceTest, SegmentCylinderMatchesSampling) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 500; ++i) {
    const double r = std::uniform_real_distribution<double>(0.05, 0.8)(rng);
    const double hl = std::uniform_real_distribution<double>(0.05, 0.8)(rng);
    const Vector3d p0 = RandomPoint(rng, 2.0), p1 = RandomPoint(rng, 2.0);
    ExpectMatchesSampling(
        SegmentCylinderClosest(p0, p1, r, hl), p0, p1,
        [&](const Vector3d& x) {
          return brute::PointCylinderDistance(x, r, hl);
        },
        1e-9);
  }
  // Parallel to the axis, beside the mantle.
  EXPECT_NEAR(SegmentCylinderClosest(Vector3d(0.7, 0, -2), Vector3d(0.7, 0, 2),
                                     0.5, 1.0)
                  .distance,
              0.2, 1e-12);
  // Early stop: some point at most stop_below away is returned.
  const ClosestPoints early = SegmentCylinderClosest(
      Vector3d(-2, 0, 0), Vector3d(2, 0, 0), 0.5, 1.0, 0.1);
  EXPECT_LE(early.distance, 0.1);
}

}  // namespace
}  // namespace tendril::planner
