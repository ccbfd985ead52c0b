#include "mesh_bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "arc_cover.h"

namespace tendril::planner {
namespace {

// A closed surface of revolution (bottle-like profile), `sides` × `rings`
// quads split in two, with fans at both ends.
TriangleMesh MakeRevolved(int sides, int rings) {
  TriangleMesh mesh;
  for (int r = 0; r <= rings; ++r) {
    const double v = static_cast<double>(r) / rings;
    const double radius = 0.05 + 0.03 * std::sin(3.0 * v) + 0.01 * v * v;
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * M_PI * i / sides;
      mesh.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a),
                                 0.2 * v);
    }
  }
  auto id = [&](int r, int i) { return r * sides + i % sides; };
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < sides; ++i) {
      mesh.triangles.emplace_back(id(r, i), id(r, i + 1), id(r + 1, i + 1));
      mesh.triangles.emplace_back(id(r, i), id(r + 1, i + 1), id(r + 1, i));
    }
  }
  const int bottom = mesh.num_vertices();
  mesh.vertices.emplace_back(0, 0, 0);
  const int top = mesh.num_vertices();
  mesh.vertices.emplace_back(0, 0, 0.2);
  for (int i = 0; i < sides; ++i) {
    mesh.triangles.emplace_back(bottom, id(0, i + 1), id(0, i));
    mesh.triangles.emplace_back(top, id(rings, i), id(rings, i + 1));
  }
  mesh.SetAllVisible();
  return mesh;
}

// An arc near the surfaces of MakeRevolved: a start point just outside
// their radius range, a tangent mostly around or along the axis, a curl of
// up to 25 /m, and a section radius.
struct RandomArc {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  double curvature = 0.0;
  double length = 0.0;
  double radius = 0.0;
};

RandomArc MakeRandomArc(std::mt19937_64* rng_ptr) {
  std::mt19937_64& rng = *rng_ptr;
  std::uniform_real_distribution<double> u(-1.0, 1.0);  // Test data only.
  RandomArc arc;
  const double angle = M_PI * u(rng);
  const double height = 0.1 + 0.12 * u(rng);
  const double out = 0.07 + 0.03 * u(rng);
  const Eigen::Vector3d p(out * std::cos(angle), out * std::sin(angle), height);
  Eigen::Vector3d z = Eigen::Vector3d(-std::sin(angle), std::cos(angle), 0.0) +
                      0.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  z.normalize();
  // x (the curl direction) points roughly toward the axis.
  Eigen::Vector3d x = -p;
  x.z() = 0.0;
  x = (x - x.dot(z) * z).normalized();
  arc.X_WS.linear().col(0) = x;
  arc.X_WS.linear().col(1) = z.cross(x);
  arc.X_WS.linear().col(2) = z;
  arc.X_WS.translation() = p;
  arc.curvature = 12.5 * (1.0 + u(rng));
  arc.length = 0.15 + 0.1 * u(rng);
  arc.radius = 0.01 + 0.008 * u(rng);
  return arc;
}

// Records keyed by their piece's arc-length interval (piece ids depend on
// the order pieces were split in).
std::vector<
    std::tuple<double, double, int, double, Eigen::Vector3d, Eigen::Vector3d>>
Keyed(const ArcCover& cover, const std::vector<MeshBvh::NearRecord>& records) {
  std::vector<
      std::tuple<double, double, int, double, Eigen::Vector3d, Eigen::Vector3d>>
      out;
  for (const MeshBvh::NearRecord& r : records) {
    const ArcCover::Piece& p = cover.piece(r.piece);
    out.emplace_back(p.t0, p.t1, r.triangle, r.distance, r.p_W, r.q_W);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::tie(std::get<0>(a), std::get<1>(a)) <
           std::tie(std::get<0>(b), std::get<1>(b));
  });
  return out;
}

// The bounded search (nearer child first, nodes beyond the nearest triangle
// so far or beyond reach skipped) lists the same leaf pieces with the same
// nearest triangle, distance and points as the visit of every node in
// reach: random arcs wrapped around and along a fine and a coarse surface,
// where many triangles are nearly as near as the nearest (and, on the
// flat end fans and along shared edges, exactly as near).
TEST(MeshBvhTest, BoundedContactSearchEqualsTheExhaustiveOne) {
  std::mt19937_64 rng(5);
  int records = 0, arcs_with_records = 0;
  for (const auto& [sides, rings] : {std::pair{160, 120}, std::pair{12, 8}}) {
    const MeshBvh bvh(MakeRevolved(sides, rings));
    MeshBvhScratch scratch;
    for (int trial = 0; trial < 150; ++trial) {
      SCOPED_TRACE("mesh " + std::to_string(sides) + "x" +
                   std::to_string(rings) + ", trial " + std::to_string(trial));
      const RandomArc arc = MakeRandomArc(&rng);
      const Eigen::Isometry3d& X_WS = arc.X_WS;
      const double curvature = arc.curvature;
      const double length = arc.length;
      const double radius = arc.radius;
      ArcCover bounded, exhaustive;
      bounded.Reset(X_WS, curvature, length, 0.3 * length);
      exhaustive.Reset(X_WS, curvature, length, 0.3 * length);
      std::vector<MeshBvh::NearRecord> a, b;
      bvh.CollectNear(&bounded, bounded.all_tops(), radius, 5e-5, 0.005,
                      &scratch, &a, true);
      bvh.CollectNear(&exhaustive, exhaustive.all_tops(), radius, 5e-5, 0.005,
                      &scratch, &b, false);
      const auto ka = Keyed(bounded, a);
      const auto kb = Keyed(exhaustive, b);
      ASSERT_EQ(ka.size(), kb.size());
      for (std::size_t i = 0; i < ka.size(); ++i) {
        EXPECT_EQ(std::get<0>(ka[i]), std::get<0>(kb[i]));
        EXPECT_EQ(std::get<1>(ka[i]), std::get<1>(kb[i]));
        EXPECT_EQ(std::get<2>(ka[i]), std::get<2>(kb[i])) << "record " << i;
        EXPECT_EQ(std::get<3>(ka[i]), std::get<3>(kb[i]));
        EXPECT_EQ(std::get<4>(ka[i]), std::get<4>(kb[i]));
        EXPECT_EQ(std::get<5>(ka[i]), std::get<5>(kb[i]));
      }
      records += static_cast<int>(ka.size());
      if (!ka.empty()) ++arcs_with_records;
    }
  }
  // The arcs do come near the surfaces, over many leaf pieces.
  EXPECT_GT(arcs_with_records, 100);
  EXPECT_GT(records, 2000);
}

// The median tree (the default) answers as FCL's OBB tree: the same
// verdict of FindWithin, and the same contact records, piece for piece and
// distance for distance (the triangle too, unless another one is exactly as
// near, since each tree breaks ties by its own order). Random arcs around a
// fine and a coarse surface of revolution, and around a soup of random
// triangles.
TEST(MeshBvhTest, MedianTreeAnswersAsFclTree) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);  // Test data only.
  TriangleMesh soup;
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector3d c(0.08 * u(rng), 0.08 * u(rng), 0.1 + 0.1 * u(rng));
    for (int k = 0; k < 3; ++k) {
      soup.vertices.push_back(c +
                              0.01 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    }
    soup.triangles.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
  }
  soup.SetAllVisible();
  int hits = 0, misses = 0, records = 0, ties = 0;
  for (const TriangleMesh& mesh :
       {MakeRevolved(160, 120), MakeRevolved(12, 8), soup}) {
    const MeshBvh median(mesh);
    const MeshBvh fcl(mesh, MeshBvh::Hierarchy::kFclObb);
    MeshBvhScratch scratch;
    for (int trial = 0; trial < 100; ++trial) {
      SCOPED_TRACE("mesh of " + std::to_string(mesh.num_triangles()) +
                   " triangles, trial " + std::to_string(trial));
      const RandomArc arc = MakeRandomArc(&rng);
      ArcCover a, b;
      a.Reset(arc.X_WS, arc.curvature, arc.length, 0.3 * arc.length);
      b.Reset(arc.X_WS, arc.curvature, arc.length, 0.3 * arc.length);
      for (const double r : {0.5 * arc.radius, arc.radius}) {
        const bool found_a =
            median.FindWithin(&a, a.all_tops(), r, 5e-5, &scratch).found();
        const bool found_b =
            fcl.FindWithin(&b, b.all_tops(), r, 5e-5, &scratch).found();
        EXPECT_EQ(found_a, found_b) << "radius " << r;
        (found_a ? hits : misses) += 1;
      }
      std::vector<MeshBvh::NearRecord> ra, rb;
      median.CollectNear(&a, a.all_tops(), arc.radius, 5e-5, 0.005, &scratch,
                         &ra);
      fcl.CollectNear(&b, b.all_tops(), arc.radius, 5e-5, 0.005, &scratch, &rb);
      const auto ka = Keyed(a, ra);
      const auto kb = Keyed(b, rb);
      ASSERT_EQ(ka.size(), kb.size());
      for (std::size_t i = 0; i < ka.size(); ++i) {
        EXPECT_EQ(std::get<0>(ka[i]), std::get<0>(kb[i]));
        EXPECT_EQ(std::get<1>(ka[i]), std::get<1>(kb[i]));
        EXPECT_EQ(std::get<3>(ka[i]), std::get<3>(kb[i])) << "record " << i;
        if (std::get<2>(ka[i]) != std::get<2>(kb[i])) {
          ++ties;
        } else {
          EXPECT_EQ(std::get<4>(ka[i]), std::get<4>(kb[i]));
          EXPECT_EQ(std::get<5>(ka[i]), std::get<5>(kb[i]));
        }
      }
      records += static_cast<int>(ka.size());
    }
  }
  // Both verdicts occur, over many records; ties are the exception.
  EXPECT_GT(hits, 50);
  EXPECT_GT(misses, 50);
  EXPECT_GT(records, 2000);
  EXPECT_LT(ties, records / 10);
}

// The incremental build (MeshBvh(mesh, previous, request)) answers as a
// fresh build of the same mesh: the same FindWithin verdicts and contact
// records (the triangle too unless another one is exactly as near; each
// record's triangle really holds its point), after a change to part of the
// surface, and after the triangles were renumbered (the list rotated), so
// that the kept cells' triangle ids must be renumbered. And it does keep
// the unchanged cells.
TEST(MeshBvhTest, IncrementalBuildAnswersAsAFreshOne) {
  std::mt19937_64 rng(23);
  const TriangleMesh a = MakeRevolved(160, 120);
  // The top quarter bulges out by 2 %.
  TriangleMesh b = a;
  for (Eigen::Vector3d& v : b.vertices) {
    if (v.z() > 0.15) {
      v.x() *= 1.02;
      v.y() *= 1.02;
    }
  }
  // b with its triangles rotated by 1000: every id changes.
  TriangleMesh c = b;
  std::rotate(c.triangles.begin(), c.triangles.begin() + 1000,
              c.triangles.end());
  MeshBvh::UpdateRequest request;
  const MeshBvh first(a, nullptr, request);
  EXPECT_EQ(first.num_reused_cells(), 0);
  EXPECT_GT(first.num_cells(), 20);
  const MeshBvh second(b, &first, request);
  const MeshBvh third(c, &second, request);
  // b changed only the top: most cells kept, not all.
  EXPECT_GT(second.num_reused_cells(), second.num_cells() / 2);
  EXPECT_LT(second.num_reused_cells(), second.num_cells());
  // The rotation changed no triangle, and moved few within a cell.
  EXPECT_GT(third.num_reused_cells(), third.num_cells() * 9 / 10);
  // A previous of another kind, or with other cells, gives nothing.
  const MeshBvh plain(a);
  EXPECT_EQ(MeshBvh(b, &plain, request).num_reused_cells(), 0);
  MeshBvh::UpdateRequest coarse;
  coarse.cell_size = 0.05;
  EXPECT_EQ(MeshBvh(b, &first, coarse).num_reused_cells(), 0);
  EXPECT_THROW(MeshBvh(b, &first, MeshBvh::UpdateRequest{0.0}),
               std::invalid_argument);
  TriangleMesh broken = b;
  broken.vertices[0].x() = NAN;
  EXPECT_THROW(MeshBvh(broken, &first, request), std::invalid_argument);
  int hits = 0, misses = 0, records = 0, ties = 0;
  for (const auto& [mesh, incremental] :
       {std::pair<const TriangleMesh*, const MeshBvh*>{&b, &second},
        std::pair<const TriangleMesh*, const MeshBvh*>{&c, &third}}) {
    const MeshBvh fresh(*mesh);
    ASSERT_EQ(incremental->num_triangles(), fresh.num_triangles());
    MeshBvhScratch scratch;
    for (int trial = 0; trial < 120; ++trial) {
      SCOPED_TRACE("trial " + std::to_string(trial));
      const RandomArc arc = MakeRandomArc(&rng);
      ArcCover x, y;
      x.Reset(arc.X_WS, arc.curvature, arc.length, 0.3 * arc.length);
      y.Reset(arc.X_WS, arc.curvature, arc.length, 0.3 * arc.length);
      for (const double r : {0.5 * arc.radius, arc.radius}) {
        const bool found_x =
            incremental->FindWithin(&x, x.all_tops(), r, 5e-5, &scratch)
                .found();
        const bool found_y =
            fresh.FindWithin(&y, y.all_tops(), r, 5e-5, &scratch).found();
        EXPECT_EQ(found_x, found_y) << "radius " << r;
        (found_x ? hits : misses) += 1;
      }
      std::vector<MeshBvh::NearRecord> rx, ry;
      incremental->CollectNear(&x, x.all_tops(), arc.radius, 5e-5, 0.005,
                               &scratch, &rx);
      fresh.CollectNear(&y, y.all_tops(), arc.radius, 5e-5, 0.005, &scratch,
                        &ry);
      const auto kx = Keyed(x, rx);
      const auto ky = Keyed(y, ry);
      ASSERT_EQ(kx.size(), ky.size());
      for (std::size_t i = 0; i < kx.size(); ++i) {
        EXPECT_EQ(std::get<0>(kx[i]), std::get<0>(ky[i]));
        EXPECT_EQ(std::get<1>(kx[i]), std::get<1>(ky[i]));
        EXPECT_EQ(std::get<3>(kx[i]), std::get<3>(ky[i])) << "record " << i;
        // The record's triangle holds its point (ids renumbered right).
        const int t = std::get<2>(kx[i]);
        const Eigen::Vector3d& q = std::get<5>(kx[i]);
        EXPECT_LT((incremental->ClosestPointOnTriangle(t, q) - q).norm(),
                  1e-12);
        EXPECT_LT((fresh.ClosestPointOnTriangle(t, q) - q).norm(), 1e-12);
        if (t != std::get<2>(ky[i])) {
          ++ties;
        } else {
          EXPECT_EQ(std::get<4>(kx[i]), std::get<4>(ky[i]));
          EXPECT_EQ(q, std::get<5>(ky[i]));
        }
      }
      records += static_cast<int>(kx.size());
    }
  }
  EXPECT_GT(hits, 50);
  EXPECT_GT(misses, 50);
  EXPECT_GT(records, 2000);
  EXPECT_LT(ties, records / 10);
}

}  // namespace
}  // namespace tendril::planner
