#include "tendril/geometry/cross_section.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>

#include "tendril/model/vertex_welder.h"

namespace tendril::planner {
namespace {

constexpr double kTol = 1e-12;

// The plane spanned by x_W and z_W through origin_W; normal = z × x (the y
// axis of a right-handed section frame).
SectionPlane MakePlane(const Eigen::Vector3d& origin_W,
                       const Eigen::Vector3d& x_W, const Eigen::Vector3d& z_W) {
  SectionPlane plane;
  plane.origin_W = origin_W;
  plane.x_W = x_W.normalized();
  plane.z_W = z_W.normalized();
  plane.normal_W = plane.z_W.cross(plane.x_W);
  return plane;
}

// A horizontal plane at height h whose normal is +z (up) or −z.
SectionPlane HorizontalPlane(double h, bool normal_up) {
  const Eigen::Vector3d o(0, 0, h);
  return normal_up
             ? MakePlane(o, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX())
             : MakePlane(o, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
}

// A tube around the W z axis: rings of `facets` columns at `heights`.
// full = false makes an open half tube (angles 0..π, facets + 1 columns).
// Each side quad is split along its (column i, bottom)–(column i+1, top)
// diagonal.
TriangleMesh MakeTube(double radius, int facets,
                      const std::vector<double>& heights, bool full,
                      bool caps) {
  TriangleMesh mesh;
  const int cols = full ? facets : facets + 1;
  const double span = full ? 2 * M_PI : M_PI;
  for (double h : heights) {
    for (int i = 0; i < cols; ++i) {
      const double a = span * i / facets;
      mesh.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
    }
  }
  auto id = [&](int ring, int col) { return ring * cols + col % cols; };
  for (int r = 0; r + 1 < static_cast<int>(heights.size()); ++r) {
    for (int i = 0; i < facets; ++i) {
      const int b0 = id(r, i), b1 = id(r, i + 1);
      const int t0 = id(r + 1, i), t1 = id(r + 1, i + 1);
      mesh.triangles.emplace_back(b0, b1, t1);
      mesh.triangles.emplace_back(b0, t1, t0);
    }
  }
  if (caps && full) {
    const int top = static_cast<int>(heights.size()) - 1;
    const int cb = mesh.num_vertices();
    mesh.vertices.emplace_back(0, 0, heights.front());
    mesh.vertices.emplace_back(0, 0, heights.back());
    for (int i = 0; i < facets; ++i) {
      mesh.triangles.emplace_back(cb, id(0, i + 1), id(0, i));
      mesh.triangles.emplace_back(cb + 1, id(top, i), id(top, i + 1));
    }
  }
  mesh.SetAllVisible();
  return mesh;
}

// An axis-aligned box: corner ix + 2 iy + 4 iz; each face split into two.
TriangleMesh MakeBox(const Eigen::Vector3d& center,
                     const Eigen::Vector3d& size) {
  TriangleMesh mesh;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d s((c & 1) ? 0.5 : -0.5, (c & 2) ? 0.5 : -0.5,
                            (c & 4) ? 0.5 : -0.5);
    mesh.vertices.push_back(center + s.cwiseProduct(size));
  }
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    mesh.triangles.emplace_back(f[0], f[1], f[2]);
    mesh.triangles.emplace_back(f[0], f[2], f[3]);
  }
  mesh.SetAllVisible();
  return mesh;
}

// The same surface with every triangle owning its own three vertices.
TriangleMesh Unweld(const TriangleMesh& mesh) {
  TriangleMesh out;
  for (const auto& tri : mesh.triangles) {
    const int base = out.num_vertices();
    for (int k = 0; k < 3; ++k) {
      out.vertices.push_back(mesh.vertices[tri[k]]);
      out.visible.push_back(mesh.visible[tri[k]]);
    }
    out.triangles.emplace_back(base, base + 1, base + 2);
  }
  return out;
}

TriangleMesh Append(TriangleMesh a, const TriangleMesh& b) {
  const int base = a.num_vertices();
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  a.visible.insert(a.visible.end(), b.visible.begin(), b.visible.end());
  for (const auto& t : b.triangles) {
    a.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  }
  return a;
}

// Σ over segments of ((p_j − c) × (p_{j+1} − c))·n̂ / 2 with c the centroid:
// the signed area of a loop, the turning sense of a chain.
double SignedArea(const CrossSectionPolyline& poly, const Eigen::Vector3d& n) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : poly.vertices) c += v.p_W;
  c /= poly.num_vertices();
  double area = 0.0;
  for (int j = 0; j < poly.num_segments(); ++j) {
    const auto& p = poly.vertices[j].p_W;
    const auto& q = poly.vertices[(j + 1) % poly.num_vertices()].p_W;
    area += 0.5 * (p - c).cross(q - c).dot(n.normalized());
  }
  return area;
}

double Length(const CrossSectionPolyline& poly) {
  double length = 0.0;
  for (int j = 0; j < poly.num_segments(); ++j) {
    length += (poly.vertices[(j + 1) % poly.num_vertices()].p_W -
               poly.vertices[j].p_W)
                  .norm();
  }
  return length;
}

int TotalSegments(const CrossSection& cs) {
  int total = 0;
  for (const auto& p : cs.polylines) total += p.num_segments();
  return total;
}

// Checks what every cross-section guarantees: each vertex is on the plane
// and on the mesh edge it names, its in-plane coordinates and visibility
// follow from that, consecutive vertices differ, and loops wind positively.
void ExpectWellFormed(const CrossSection& cs, const TriangleMesh& mesh,
                      const SectionPlane& plane, double tol = kTol) {
  const Eigen::Vector3d n = plane.normal_W.normalized();
  for (const auto& poly : cs.polylines) {
    ASSERT_GE(poly.num_vertices(), 2);
    if (poly.closed) {
      EXPECT_GE(poly.num_vertices(), 3);
    }
    for (int j = 0; j < poly.num_vertices(); ++j) {
      const CrossSectionVertex& v = poly.vertices[j];
      EXPECT_LT(std::abs(n.dot(v.p_W - plane.origin_W)), tol);
      ASSERT_GE(v.vertex_a, 0);
      ASSERT_LT(v.vertex_b, mesh.num_vertices());
      EXPECT_LE(v.vertex_a, v.vertex_b);
      EXPECT_GE(v.t, 0.0);
      EXPECT_LE(v.t, 1.0);
      const Eigen::Vector3d on_edge = (1 - v.t) * mesh.vertices[v.vertex_a] +
                                      v.t * mesh.vertices[v.vertex_b];
      EXPECT_LT((on_edge - v.p_W).norm(), tol);
      if (v.on_mesh_vertex()) {
        EXPECT_EQ(v.t, 0.0);
      }
      EXPECT_NEAR(v.x, (v.p_W - plane.origin_W).dot(plane.x_W), tol);
      EXPECT_NEAR(v.z, (v.p_W - plane.origin_W).dot(plane.z_W), tol);
      if (j + 1 < poly.num_vertices() || poly.closed) {
        const auto& w = poly.vertices[(j + 1) % poly.num_vertices()];
        EXPECT_FALSE(w.vertex_a == v.vertex_a && w.vertex_b == v.vertex_b)
            << "repeated cut at " << j;
      }
    }
    // Positive up to rounding (straight chains and slivers have area ~0;
    // the analytic tests check the exact values).
    EXPECT_GT(SignedArea(poly, plane.normal_W), -1e-12);
  }
}

// True when b is a cyclic shift of a (closed) or equal (open), by position.
bool SamePolyline(const CrossSectionPolyline& a, const CrossSectionPolyline& b,
                  double tol) {
  if (a.closed != b.closed || a.num_vertices() != b.num_vertices()) {
    return false;
  }
  const int n = a.num_vertices();
  for (int shift = 0; shift < (a.closed ? n : 1); ++shift) {
    bool same = true;
    for (int j = 0; j < n && same; ++j) {
      same = (a.vertices[j].p_W - b.vertices[(j + shift) % n].p_W).norm() < tol;
    }
    if (same) return true;
  }
  return false;
}

TEST(CrossSectionTest, CylinderCutAcrossTheAxisIsTheKnownPolygon) {
  const int N = 24;
  const double R = 0.05, z0 = -0.1, z1 = 0.1, h = 0.03;
  const TriangleMesh mesh = MakeTube(R, N, {z0, z1}, true, true);
  for (bool up : {true, false}) {
    SCOPED_TRACE(up ? "normal +z" : "normal -z");
    const SectionPlane plane = HorizontalPlane(h, up);
    const CrossSection cs = ComputeCrossSection(mesh, plane);
    ExpectWellFormed(cs, mesh, plane);
    ASSERT_EQ(cs.polylines.size(), 1u);
    const CrossSectionPolyline& loop = cs.polylines[0];
    EXPECT_TRUE(loop.closed);
    // Every facet quad gives a vertical-edge cut (radius R) and a diagonal
    // cut at fraction f up the diagonal, between two columns Δ apart.
    ASSERT_EQ(loop.num_vertices(), 2 * N);
    const double f = (h - z0) / (z1 - z0), delta = 2 * M_PI / N;
    const double r_diag = R * std::sqrt((1 - f) * (1 - f) + f * f +
                                        2 * f * (1 - f) * std::cos(delta));
    int on_r = 0, on_diag = 0;
    for (int j = 0; j < 2 * N; ++j) {
      const Eigen::Vector3d& p = loop.vertices[j].p_W;
      const Eigen::Vector3d& q = loop.vertices[(j + 1) % (2 * N)].p_W;
      EXPECT_NEAR(p.z(), h, kTol);
      const double r = p.head<2>().norm();
      on_r += std::abs(r - R) < kTol;
      on_diag += std::abs(r - r_diag) < kTol;
      // Each step turns positively about the normal, around the axis.
      EXPECT_GT(p.cross(q).dot(plane.normal_W), 0.0);
    }
    EXPECT_EQ(on_r, N);
    EXPECT_EQ(on_diag, N);
  }
}

TEST(CrossSectionTest, WrappingOrderTurnsZTowardX) {
  // Ry(a)·(0,0,1) = (sin a, 0, cos a): past the vertex farthest along +z the
  // loop moves toward +x, in whatever plane frame.
  const TriangleMesh mesh = MakeTube(0.05, 32, {-0.1, 0.1}, true, true);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    // Planes perpendicular to the axis with random in-plane axes.
    const double a = M_PI * u(rng);
    const Eigen::Vector3d x(std::cos(a), std::sin(a), 0);
    const Eigen::Vector3d z(-std::sin(a), std::cos(a), 0);
    const Eigen::Vector3d z_W = u(rng) > 0 ? z : -z;
    const SectionPlane plane = MakePlane(Eigen::Vector3d(0, 0, 0.01), x, z_W);
    const CrossSection cs = ComputeCrossSection(mesh, plane);
    ASSERT_EQ(cs.polylines.size(), 1u);
    const auto& vs = cs.polylines[0].vertices;
    const int top =
        static_cast<int>(std::max_element(vs.begin(), vs.end(),
                                          [](const auto& p, const auto& q) {
                                            return p.z < q.z;
                                          }) -
                         vs.begin());
    const auto& next = vs[(top + 1) % vs.size()];
    const auto& prev = vs[(top + vs.size() - 1) % vs.size()];
    EXPECT_GT(next.x, vs[top].x);
    EXPECT_LT(prev.x, vs[top].x);
  }
}

TEST(CrossSectionTest, LoopRunsTheWaySectionTipMovesAroundObject) {
  // A section in the x–z plane of S = W, bending toward +x with κ = 10: its
  // tip r(κ, s) = ((1 − cos κs)/κ, 0, sin κs/κ) circles (0.1, 0, 0). The
  // object, a cylinder along y, sits inside that circle.
  const double kappa = 10.0;
  TriangleMesh mesh = MakeTube(0.05, 48, {-0.05, 0.05}, true, true);
  for (auto& v : mesh.vertices) {
    v = Eigen::Vector3d(v.x() + 0.1, v.z(), v.y() + 0.02);  // Axis along y.
  }
  const SectionPlane plane =
      MakePlane(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(plane.normal_W.y(), 1.0, kTol);
  const CrossSection cs = ComputeCrossSection(mesh, plane);
  ASSERT_EQ(cs.polylines.size(), 1u);
  const CrossSectionPolyline& loop = cs.polylines[0];
  for (double theta = 0.3; theta < 2 * M_PI - 0.3; theta += 0.4) {
    const double s = theta / kappa;
    const Eigen::Vector3d tip((1 - std::cos(kappa * s)) / kappa, 0,
                              std::sin(kappa * s) / kappa);
    const Eigen::Vector3d tip_velocity(std::sin(kappa * s), 0,
                                       std::cos(kappa * s));
    const PolylinePoint c = ClosestPointOnPolyline(loop, tip);
    const Eigen::Vector3d tangent =
        loop.vertices[c.next_vertex].p_W - loop.vertices[c.segment].p_W;
    EXPECT_GT(tangent.dot(tip_velocity), 0.0) << "theta " << theta;
  }
}

TEST(CrossSectionTest, LoopFollowsTipOfArmSectionFromKinematics) {
  // The same with the arm's own frames: section 2 of a two-section arm on a
  // tilted base, an object (a tube along normal_W) inside its circle cir_2.
  ArmModel arm;
  arm.X_WBase = Eigen::Translation3d(0.1, -0.2, 0.3) *
                Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  arm.sections = {{0.01, 0.05, 0.5, 20.0, -M_PI, M_PI},
                  {0.01, 0.05, 0.9, 20.0, -M_PI, M_PI}};
  const double kappa = 8.0;
  Configuration C = {{0.1, 2.0, 0.3}, {0.2, kappa, -0.7}};
  const ArmFrames frames = ComputeFrames(arm, C);
  const SectionPlane plane = ComputeSectionPlane(frames, 1);
  const Eigen::Vector3d center_W =
      plane.origin_W + plane.x_W / kappa + 0.02 * plane.z_W;
  Eigen::Matrix3d R_WT;  // Tube axis (its z) along normal_W; proper rotation.
  R_WT << plane.z_W, plane.x_W, plane.normal_W;
  TriangleMesh mesh = MakeTube(0.5 / kappa, 40, {-0.05, 0.05}, true, true);
  for (auto& v : mesh.vertices) v = center_W + R_WT * v;
  const CrossSection cs = ComputeCrossSection(mesh, plane);
  ExpectWellFormed(cs, mesh, plane);
  ASSERT_EQ(cs.polylines.size(), 1u);
  const CrossSectionPolyline& loop = cs.polylines[0];
  for (double s = 0.05; s < 0.7; s += 0.05) {
    C[1].length = s;
    const Eigen::Vector3d tip = TipPoints(arm, C)[1];
    C[1].length = s + 1e-6;
    const Eigen::Vector3d tip_velocity = TipPoints(arm, C)[1] - tip;
    EXPECT_LT(std::abs(plane.normal_W.dot(tip - plane.origin_W)), 1e-12);
    const PolylinePoint c = ClosestPointOnPolyline(loop, tip);
    const Eigen::Vector3d tangent =
        loop.vertices[c.next_vertex].p_W - loop.vertices[c.segment].p_W;
    EXPECT_GT(tangent.normalized().dot(tip_velocity.normalized()), 0.5)
        << "s " << s;
  }
}

TEST(CrossSectionTest, BoxCutIsRectangleOfKnownSize) {
  const Eigen::Vector3d size(0.3, 0.2, 0.1), center(0.5, -0.2, 0.3);
  const TriangleMesh mesh = MakeBox(center, size);
  // Across z, and across x with an oblique in-plane frame.
  const SectionPlane across_z = HorizontalPlane(0.32, true);
  const SectionPlane across_x =
      MakePlane(Eigen::Vector3d(0.45, 0, 0), Eigen::Vector3d(0, 1, 1),
                Eigen::Vector3d(0, 1, -1));
  for (const auto& [plane, a, b] :
       {std::make_tuple(across_z, size.x(), size.y()),
        std::make_tuple(across_x, size.y(), size.z())}) {
    const CrossSection cs = ComputeCrossSection(mesh, plane);
    ExpectWellFormed(cs, mesh, plane);
    ASSERT_EQ(cs.polylines.size(), 1u);
    const auto& loop = cs.polylines[0];
    EXPECT_TRUE(loop.closed);
    EXPECT_EQ(loop.num_vertices(), 8);  // 4 vertical edges + 4 diagonals.
    EXPECT_NEAR(SignedArea(loop, plane.normal_W), a * b, kTol);
    EXPECT_NEAR(Length(loop), 2 * (a + b), kTol);
  }
}

TEST(CrossSectionTest, PlaneThroughBoxVerticesAndAlongEdges) {
  const double s = 0.1;  // Half size of a cube at the origin.
  const TriangleMesh mesh =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(2 * s));
  const Eigen::Vector3d d1(1, 1, 0), d2(1, -1, 0),
      up = Eigen::Vector3d::UnitZ();
  // Vertical planes through opposite vertical edges: d1 also contains the
  // top and bottom face diagonals, d2 crosses them. Both normal signs.
  for (const Eigen::Vector3d& x :
       {d1, Eigen::Vector3d(-d1), d2, Eigen::Vector3d(-d2)}) {
    SCOPED_TRACE(x.transpose());
    const SectionPlane plane = MakePlane(Eigen::Vector3d::Zero(), x, up);
    const CrossSection cs = ComputeCrossSection(mesh, plane);
    ExpectWellFormed(cs, mesh, plane);
    ASSERT_EQ(cs.polylines.size(), 1u);
    const auto& loop = cs.polylines[0];
    EXPECT_TRUE(loop.closed);
    const double w = std::sqrt(2.0) * s;
    EXPECT_NEAR(SignedArea(loop, plane.normal_W), 2 * w * 2 * s, kTol);
    EXPECT_NEAR(Length(loop), 2 * (2 * w + 2 * s), kTol);
    int corners = 0;
    for (const auto& v : loop.vertices) {
      // On the rectangle's border.
      const bool on_side = std::abs(std::abs(v.x) - w) < kTol;
      const bool on_cap = std::abs(std::abs(v.z) - s) < kTol;
      EXPECT_TRUE(on_side || on_cap) << v.x << " " << v.z;
      EXPECT_LE(std::abs(v.x), w + kTol);
      EXPECT_LE(std::abs(v.z), s + kTol);
      if (on_side && on_cap) {
        ++corners;
        EXPECT_TRUE(v.on_mesh_vertex());
      }
    }
    EXPECT_EQ(corners, 4);
  }
}

TEST(CrossSectionTest, PlaneAlongFaceCountsZeroDistanceAsPositive) {
  const double s = 0.1;
  const TriangleMesh mesh =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(2 * s));
  // Top face in the plane, body below it (negative side): the face outline.
  const SectionPlane up = HorizontalPlane(s, true);
  const CrossSection cs = ComputeCrossSection(mesh, up);
  ExpectWellFormed(cs, mesh, up);
  ASSERT_EQ(cs.polylines.size(), 1u);
  const auto& loop = cs.polylines[0];
  EXPECT_TRUE(loop.closed);
  ASSERT_EQ(loop.num_vertices(), 4);
  std::set<int> ids;
  for (const auto& v : loop.vertices) {
    EXPECT_TRUE(v.on_mesh_vertex());
    ids.insert(v.vertex_a);
  }
  EXPECT_EQ(ids, (std::set<int>{4, 5, 6, 7}));  // The top corners.
  EXPECT_NEAR(SignedArea(loop, up.normal_W), 4 * s * s, kTol);
  // Body on the positive side: everything is positive, nothing is cut.
  EXPECT_TRUE(
      ComputeCrossSection(mesh, HorizontalPlane(s, false)).polylines.empty());
  // A plane that misses the box.
  EXPECT_TRUE(ComputeCrossSection(mesh, HorizontalPlane(2 * s, true))
                  .polylines.empty());
}

TEST(CrossSectionTest, PlaneThroughRingOfVerticesGivesThoseVertices) {
  const int N = 20;
  const double R = 0.04;
  const TriangleMesh mesh = MakeTube(R, N, {-0.1, 0.0, 0.1}, true, true);
  for (bool up : {true, false}) {
    const SectionPlane plane = HorizontalPlane(0.0, up);
    const CrossSection cs = ComputeCrossSection(mesh, plane);
    ExpectWellFormed(cs, mesh, plane);
    ASSERT_EQ(cs.polylines.size(), 1u);
    const auto& loop = cs.polylines[0];
    EXPECT_TRUE(loop.closed);
    ASSERT_EQ(loop.num_vertices(), N);  // The middle ring, nothing else.
    for (const auto& v : loop.vertices) {
      EXPECT_TRUE(v.on_mesh_vertex());
      EXPECT_GE(v.vertex_a, N);
      EXPECT_LT(v.vertex_a, 2 * N);
      EXPECT_NEAR(v.p_W.head<2>().norm(), R, kTol);
    }
    // A regular N-gon.
    EXPECT_NEAR(SignedArea(loop, plane.normal_W),
                0.5 * N * R * R * std::sin(2 * M_PI / N), kTol);
  }
}

TEST(CrossSectionTest, OpenTubeGivesOpenChains) {
  const double R = 0.05;
  const int N = 16;
  // Cut along the axis, between columns: two straight chains, each going up
  // a side quad (bottom rim, diagonal, top rim).
  const TriangleMesh tube = MakeTube(R, N, {-0.1, 0.1}, true, false);
  const double a = M_PI / N * 0.5;
  const SectionPlane along = MakePlane(
      Eigen::Vector3d::Zero(), Eigen::Vector3d(-std::sin(a), std::cos(a), 0),
      Eigen::Vector3d::UnitZ());
  const CrossSection cs = ComputeCrossSection(tube, along);
  ExpectWellFormed(cs, tube, along);
  ASSERT_EQ(cs.polylines.size(), 2u);
  for (const auto& chain : cs.polylines) {
    EXPECT_FALSE(chain.closed);
    ASSERT_EQ(chain.num_vertices(), 3);
    std::vector<double> zs;
    for (const auto& v : chain.vertices) zs.push_back(v.p_W.z());
    std::sort(zs.begin(), zs.end());
    EXPECT_NEAR(zs.front(), -0.1, kTol);
    EXPECT_NEAR(zs.back(), 0.1, kTol);
    EXPECT_NEAR(Length(chain), 0.2, kTol);
  }
  // Across the axis the tube is still closed around.
  const CrossSection ring = ComputeCrossSection(tube, HorizontalPlane(0, true));
  ASSERT_EQ(ring.polylines.size(), 1u);
  EXPECT_TRUE(ring.polylines[0].closed);

  // A half tube (angles 0..π) across its axis: one arc, ordered so that it
  // turns positively about the normal, i.e. by angle when the normal is +z.
  const TriangleMesh half = MakeTube(R, N, {-0.1, 0.1}, false, false);
  for (bool up : {true, false}) {
    const SectionPlane plane = HorizontalPlane(0.02, up);
    const CrossSection arc = ComputeCrossSection(half, plane);
    ExpectWellFormed(arc, half, plane);
    ASSERT_EQ(arc.polylines.size(), 1u);
    const auto& chain = arc.polylines[0];
    EXPECT_FALSE(chain.closed);
    EXPECT_EQ(chain.num_vertices(), 2 * N + 1);
    const auto& first = chain.vertices.front().p_W;
    const auto& last = chain.vertices.back().p_W;
    // The ends are on the rim columns at angle 0 (+x) and π (−x).
    EXPECT_NEAR(std::abs(first.x()), R, kTol);
    EXPECT_NEAR(first.y(), 0.0, kTol);
    EXPECT_NEAR(last.x(), -first.x(), kTol);
    EXPECT_EQ(first.x() > 0, up);
    for (int j = 0; j + 1 < chain.num_vertices(); ++j) {
      EXPECT_GT(chain.vertices[j]
                    .p_W.cross(chain.vertices[j + 1].p_W)
                    .dot(plane.normal_W),
                0.0);
    }
  }
}

TEST(CrossSectionTest, DuplicateVerticesGiveTheWeldedResult) {
  TriangleMesh mesh = MakeTube(0.05, 12, {-0.1, 0.0, 0.1}, true, true);
  const TriangleMesh split = Unweld(mesh);
  // Jittered duplicates, well inside the weld tolerance.
  TriangleMesh jitter = split;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e-11, 1e-11);
  for (auto& v : jitter.vertices) v += Eigen::Vector3d(u(rng), u(rng), u(rng));
  const CrossSectionMesh welded(split);
  EXPECT_EQ(welded.num_welded_vertices(), mesh.num_vertices());
  EXPECT_EQ(welded.num_boundary_edges(), 0);
  std::mt19937_64 plane_rng(5);
  std::uniform_real_distribution<double> w(-1, 1);
  for (int trial = 0; trial < 30; ++trial) {
    SectionPlane plane;
    if (trial < 2) {
      plane = HorizontalPlane(trial == 0 ? 0.0 : 0.037, trial == 0);
    } else {
      const Eigen::Vector3d x(w(plane_rng), w(plane_rng), w(plane_rng));
      const Eigen::Vector3d z = x.unitOrthogonal();
      plane = MakePlane(Eigen::Vector3d(0.02 * w(plane_rng), 0, 0.05 * w(rng)),
                        x, z);
    }
    const CrossSection a = ComputeCrossSection(mesh, plane);
    const CrossSection b = welded.Compute(plane);
    const CrossSection c = ComputeCrossSection(jitter, plane);
    ASSERT_EQ(a.polylines.size(), b.polylines.size());
    if (trial != 0) {
      ASSERT_EQ(a.polylines.size(), c.polylines.size());
    }
    for (std::size_t i = 0; i < a.polylines.size(); ++i) {
      EXPECT_TRUE(SamePolyline(a.polylines[i], b.polylines[i], kTol));
      // Jitter moves vertices off a plane through them: only generic planes.
      if (trial != 0) {
        EXPECT_TRUE(SamePolyline(a.polylines[i], c.polylines[i], 1e-9));
      }
    }
  }
  // Without welding, jittered copies fall apart into one chain per triangle.
  CrossSectionRequest exact;
  exact.weld_tolerance = 0.0;
  const SectionPlane plane = HorizontalPlane(0.05, true);
  const CrossSection apart = ComputeCrossSection(jitter, plane, exact);
  EXPECT_EQ(apart.polylines.size(), 2u * 12u);
  // Bit-identical copies still weld at tolerance 0.
  const CrossSection same = ComputeCrossSection(split, plane, exact);
  ASSERT_EQ(same.polylines.size(), 1u);
  EXPECT_TRUE(SamePolyline(
      same.polylines[0], ComputeCrossSection(mesh, plane).polylines[0], kTol));
}

TEST(CrossSectionTest, DegenerateAndRepeatedTrianglesAreIgnored) {
  TriangleMesh box = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  TriangleMesh messy = box;
  messy.triangles.push_back(box.triangles[2]);  // Repeated.
  messy.triangles.emplace_back(box.triangles[5][2], box.triangles[5][1],
                               box.triangles[5][0]);  // Repeated, flipped.
  messy.triangles.emplace_back(0, 4, 4);              // Degenerate.
  const CrossSectionMesh m(messy);
  EXPECT_EQ(m.num_triangles(), 12);
  EXPECT_EQ(m.num_boundary_edges(), 0);
  const SectionPlane plane =
      MakePlane(Eigen::Vector3d(0.1, 0.2, 0.05), Eigen::Vector3d(1, 2, 0.3),
                Eigen::Vector3d(-2, 1, 0));
  const CrossSection a = ComputeCrossSection(box, plane);
  const CrossSection b = m.Compute(plane);
  ASSERT_EQ(a.polylines.size(), 1u);
  ASSERT_EQ(b.polylines.size(), 1u);
  EXPECT_TRUE(SamePolyline(a.polylines[0], b.polylines[0], kTol));
}

TEST(CrossSectionTest, NonManifoldEdgeChainsGreedily) {
  // Three pages sharing the spine (0,0,−1)–(0,0,1); cut above the middle.
  TriangleMesh book;
  book.vertices = {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, 1)};
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    book.vertices.emplace_back(std::cos(a), std::sin(a), 0);
    book.triangles.emplace_back(0, 1, 2 + k);
  }
  book.SetAllVisible();
  const SectionPlane plane = HorizontalPlane(0.5, true);
  const CrossSection cs = ComputeCrossSection(book, plane);
  ExpectWellFormed(cs, book, plane);
  EXPECT_EQ(TotalSegments(cs), 3);  // One per page, each used once.
  ASSERT_EQ(cs.polylines.size(), 2u);
  for (const auto& p : cs.polylines) {
    EXPECT_FALSE(p.closed);
    int spine = 0;
    for (const auto& v : p.vertices)
      spine += v.vertex_a == 0 && v.vertex_b == 1;
    EXPECT_EQ(spine, 1);
  }
}

TEST(CrossSectionTest, TriangleSoupNeverHangsAndStaysWellFormed) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> pick(0, 14);
  for (int trial = 0; trial < 50; ++trial) {
    TriangleMesh soup;
    for (int i = 0; i < 15; ++i) {
      // Coarse coordinates, so vertices often lie exactly on the plane.
      soup.vertices.emplace_back(std::round(4 * u(rng)) / 4,
                                 std::round(4 * u(rng)) / 4,
                                 std::round(4 * u(rng)) / 4);
    }
    for (int t = 0; t < 60; ++t) {
      soup.triangles.emplace_back(pick(rng), pick(rng), pick(rng));
    }
    soup.SetAllVisible();
    const CrossSectionMesh m(soup);
    for (int p = 0; p < 10; ++p) {
      const SectionPlane plane =
          p < 5 ? HorizontalPlane(std::round(4 * u(rng)) / 4, p % 2 == 0)
                : MakePlane(Eigen::Vector3d(u(rng), u(rng), u(rng)),
                            Eigen::Vector3d(u(rng), u(rng), u(rng)),
                            Eigen::Vector3d(u(rng), u(rng), u(rng)));
      if (!plane.normal_W.allFinite() ||
          std::abs(plane.x_W.dot(plane.z_W)) > 0.99) {
        continue;
      }
      const CrossSection cs = m.Compute(plane);
      ExpectWellFormed(cs, soup, plane, 1e-9);
      EXPECT_LE(TotalSegments(cs), m.num_triangles());
    }
  }
}

TEST(CrossSectionTest, VisibilityNeedsBothEdgeEnds) {
  const int N = 24;
  TriangleMesh mesh = MakeTube(0.05, N, {-0.1, 0.0, 0.1}, true, true);
  // Seen: columns on the +x side.
  auto seen = [&](int v) { return mesh.vertices[v].x() > 1e-9; };
  for (int v = 0; v < mesh.num_vertices(); ++v) mesh.visible[v] = seen(v);
  CrossSectionMesh m(mesh);
  // Generic cut: every cut edge joins two columns (vertical or diagonal).
  const CrossSection cs = m.Compute(HorizontalPlane(0.04, true));
  ASSERT_EQ(cs.polylines.size(), 1u);
  int visible = 0;
  for (const auto& v : cs.polylines[0].vertices) {
    EXPECT_EQ(v.visible, seen(v.vertex_a) && seen(v.vertex_b));
    visible += v.visible;
  }
  int expected = 0;  // Vertical edges in seen columns, diagonals between two.
  for (int i = 0; i < N; ++i) {
    const bool a = std::cos(2 * M_PI * i / N) > 1e-9;
    const bool b = std::cos(2 * M_PI * (i + 1) / N) > 1e-9;
    expected += a + (a && b);
  }
  EXPECT_EQ(visible, expected);
  // Through the middle ring: each vertex's own flag.
  const CrossSection ring = m.Compute(HorizontalPlane(0.0, true));
  ASSERT_EQ(ring.polylines.size(), 1u);
  for (const auto& v : ring.polylines[0].vertices) {
    ASSERT_TRUE(v.on_mesh_vertex());
    EXPECT_EQ(v.visible, seen(v.vertex_a));
  }
  // New flags without rebuilding.
  m.UpdateVisibility(std::vector<std::uint8_t>(mesh.num_vertices(), 1));
  const CrossSection all_seen = m.Compute(HorizontalPlane(0.04, true));
  ASSERT_EQ(all_seen.polylines.size(), 1u);
  for (const auto& v : all_seen.polylines[0].vertices) {
    EXPECT_TRUE(v.visible);
  }
  EXPECT_THROW(m.UpdateVisibility({1, 0}), std::invalid_argument);
  // Duplicates: a position counts as seen when any copy is.
  TriangleMesh split = Unweld(mesh);
  split.visible.assign(split.num_vertices(), 0);
  // Unweld puts copy k of triangle t at 3t + k; mark one copy of each.
  std::vector<bool> marked(mesh.num_vertices(), false);
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (seen(v) && !marked[v]) {
        marked[v] = true;
        split.visible[3 * t + k] = 1;
      }
    }
  }
  int split_visible = 0;
  const CrossSection split_cs =
      ComputeCrossSection(split, HorizontalPlane(0.04, true));
  ASSERT_EQ(split_cs.polylines.size(), 1u);
  for (const auto& v : split_cs.polylines[0].vertices) {
    split_visible += v.visible;
  }
  EXPECT_EQ(split_visible, expected);
}

TEST(CrossSectionTest, TwoBoxesGiveTwoLoopsAndSelectionPicksTheNearer) {
  const TriangleMesh a =
      MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.1));
  const TriangleMesh b =
      MakeBox(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d::Constant(0.2));
  const TriangleMesh both = Append(a, b);
  const SectionPlane plane = HorizontalPlane(0.01, true);
  const CrossSection cs = ComputeCrossSection(both, plane);
  ExpectWellFormed(cs, both, plane);
  ASSERT_EQ(cs.polylines.size(), 2u);
  // Which loop is box a: its vertices have ids below 8.
  const int ia = cs.polylines[0].vertices[0].vertex_a < 8 ? 0 : 1;
  for (const auto& p : cs.polylines) EXPECT_TRUE(p.closed);

  // Box a's face is at x = 0.05, box b's at x = 0.4.
  const PolylineSelection near_a =
      SelectWrappedPolyline(cs, Eigen::Vector3d(0.1, 0.0, 0.01));
  EXPECT_EQ(near_a.index, ia);
  EXPECT_NEAR(near_a.closest.distance, 0.05, kTol);
  const PolylineSelection near_b =
      SelectWrappedPolyline(cs, Eigen::Vector3d(0.35, 0.02, 0.01));
  EXPECT_EQ(near_b.index, 1 - ia);
  EXPECT_NEAR(near_b.closest.distance, 0.05, kTol);
  EXPECT_NEAR(near_b.closest.p_W.x(), 0.4, kTol);
  // Off the plane the ranking is that of the projection.
  EXPECT_EQ(SelectWrappedPolyline(cs, Eigen::Vector3d(0.1, 0.0, 0.3)).index,
            ia);
  // Equally far from both: the larger wins.
  const PolylineSelection tie =
      SelectWrappedPolyline(cs, Eigen::Vector3d(0.225, 0.0, 0.01));
  EXPECT_EQ(tie.index, 1 - ia);
  EXPECT_NEAR(tie.closest.distance, 0.175, kTol);
  EXPECT_EQ(
      SelectWrappedPolyline(CrossSection{}, Eigen::Vector3d::Zero()).index, -1);
}

CrossSectionPolyline Square(bool closed) {
  CrossSectionPolyline p;
  p.closed = closed;
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
        Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(0, 0, 1)}) {
    CrossSectionVertex v;
    v.p_W = q;
    p.vertices.push_back(v);
  }
  return p;
}

TEST(CrossSectionTest, ClosestPointOnPolylineAndVerticesAhead) {
  const CrossSectionPolyline loop = Square(true);
  PolylinePoint c = ClosestPointOnPolyline(loop, Eigen::Vector3d(0.25, 3, -1));
  EXPECT_EQ(c.segment, 0);
  EXPECT_NEAR(c.u, 0.25, kTol);
  EXPECT_NEAR(c.parameter, 0.25, kTol);
  EXPECT_NEAR(c.distance, std::sqrt(10.0), kTol);
  EXPECT_EQ(c.next_vertex, 1);
  EXPECT_EQ(VerticesAhead(loop, c), (std::vector<int>{1, 2, 3}));
  // The closing segment, from vertex 3 back to 0.
  c = ClosestPointOnPolyline(loop, Eigen::Vector3d(-1, 0, 0.4));
  EXPECT_EQ(c.segment, 3);
  EXPECT_NEAR(c.u, 0.6, kTol);
  EXPECT_EQ(c.next_vertex, 0);
  EXPECT_EQ(VerticesAhead(loop, c), (std::vector<int>{0, 1, 2}));
  // Exactly at a vertex: the start of the segment after it.
  c = ClosestPointOnPolyline(loop, Eigen::Vector3d(2, 0, 2));
  EXPECT_EQ(c.segment, 2);
  EXPECT_EQ(c.u, 0.0);
  EXPECT_EQ(c.next_vertex, 3);
  EXPECT_NEAR(c.distance, std::sqrt(2.0), kTol);

  const CrossSectionPolyline chain = Square(false);
  c = ClosestPointOnPolyline(chain, Eigen::Vector3d(-1, 0, 0.6));
  EXPECT_EQ(c.segment, 2);  // Open: no closing segment, the end is nearest.
  EXPECT_EQ(c.u, 1.0);
  EXPECT_EQ(c.next_vertex, -1);
  EXPECT_TRUE(VerticesAhead(chain, c).empty());
  c = ClosestPointOnPolyline(chain, Eigen::Vector3d(0.5, 0, -0.1));
  EXPECT_EQ(VerticesAhead(chain, c), (std::vector<int>{1, 2, 3}));
  c = ClosestPointOnPolyline(chain, Eigen::Vector3d(-1, 0, -1));
  EXPECT_EQ(c.segment, 0);
  EXPECT_EQ(c.u, 0.0);
  EXPECT_EQ(c.next_vertex, 1);

  EXPECT_THROW(
      ClosestPointOnPolyline(CrossSectionPolyline{}, Eigen::Vector3d::Zero()),
      std::invalid_argument);
  PolylinePoint bad;
  bad.segment = 4;
  EXPECT_THROW(VerticesAhead(loop, bad), std::invalid_argument);
}

TEST(CrossSectionTest, RejectsBadInput) {
  TriangleMesh mesh = MakeBox(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  TriangleMesh bad_index = mesh;
  bad_index.triangles.emplace_back(0, 1, 8);
  EXPECT_THROW(CrossSectionMesh{bad_index}, std::invalid_argument);
  TriangleMesh bad_flags = mesh;
  bad_flags.visible.pop_back();
  EXPECT_THROW(CrossSectionMesh{bad_flags}, std::invalid_argument);
  TriangleMesh bad_vertex = mesh;
  bad_vertex.vertices[3].x() = std::nan("");
  EXPECT_THROW(CrossSectionMesh{bad_vertex}, std::invalid_argument);
  CrossSectionRequest negative;
  negative.weld_tolerance = -1;
  EXPECT_THROW(CrossSectionMesh(mesh, negative), std::invalid_argument);
  SectionPlane plane = HorizontalPlane(0, true);
  plane.normal_W.setZero();
  EXPECT_THROW(ComputeCrossSection(mesh, plane), std::invalid_argument);
  plane = HorizontalPlane(0, true);
  plane.origin_W.x() = INFINITY;
  EXPECT_THROW(ComputeCrossSection(mesh, plane), std::invalid_argument);
}

// The teapot's mesh 0 in its own coordinates, scaled by 0.1. Those
// coordinates are already z up (the file says Z_UP; Assimp puts the Z_UP →
// Y_UP turn and the inch unit into the root node, which we skip).
TriangleMesh LoadTeapot(bool join_identical) {
  Assimp::Importer importer;
  const unsigned flags =
      aiProcess_Triangulate |
      (join_identical ? aiProcess_JoinIdenticalVertices : 0u);
  const aiScene* scene = importer.ReadFile(
      "/usr/share/assimp/models/Collada/teapot_instancenodes.DAE", flags);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    throw std::runtime_error("cannot read the teapot");
  }
  const aiMesh* m = scene->mMeshes[0];
  TriangleMesh mesh;
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    mesh.vertices.emplace_back(0.1 * m->mVertices[i].x, 0.1 * m->mVertices[i].y,
                               0.1 * m->mVertices[i].z);
  }
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    if (m->mFaces[f].mNumIndices != 3) continue;
    const unsigned* ix = m->mFaces[f].mIndices;
    mesh.triangles.emplace_back(ix[0], ix[1], ix[2]);
  }
  mesh.SetAllVisible();
  return mesh;
}

// Brute force, triangle by triangle, with the same rule (distance 0 is
// positive): the segments' total length, the ends of segments of nonzero
// length (deduplicated by position) and their extent.
struct BruteForceCut {
  double length = 0.0;
  std::vector<Eigen::Vector3d> points;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
};

BruteForceCut CutByBruteForce(const TriangleMesh& mesh,
                              const SectionPlane& plane) {
  BruteForceCut out;
  const Eigen::Vector3d n = plane.normal_W.normalized();
  for (const auto& tri : mesh.triangles) {
    std::vector<Eigen::Vector3d> ends;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = mesh.vertices[tri[k]];
      const Eigen::Vector3d& q = mesh.vertices[tri[(k + 1) % 3]];
      const double dp = n.dot(p - plane.origin_W);
      const double dq = n.dot(q - plane.origin_W);
      if ((dp >= 0) == (dq >= 0)) continue;
      Eigen::Vector3d x = dp == 0   ? p
                          : dq == 0 ? q
                                    : p + dp / (dp - dq) * (q - p);
      ends.push_back(x);
    }
    if (ends.empty()) continue;
    EXPECT_EQ(ends.size(), 2u);
    const double length = (ends[0] - ends[1]).norm();
    out.length += length;
    // A point where the plane only touches (every segment there has zero
    // length) is not part of any polyline.
    if (length == 0.0) continue;
    for (const auto& e : ends) {
      out.points.push_back(e);
      out.lo = out.lo.cwiseMin(e);
      out.hi = out.hi.cwiseMax(e);
    }
  }
  std::sort(out.points.begin(), out.points.end(),
            [](const auto& a, const auto& b) {
              return std::lexicographical_compare(a.data(), a.data() + 3,
                                                  b.data(), b.data() + 3);
            });
  std::vector<Eigen::Vector3d> unique;
  for (const auto& p : out.points) {
    bool dup = false;
    for (auto it = unique.rbegin(); it != unique.rend() && !dup; ++it) {
      if (p.x() - it->x() > 1e-9) break;
      dup = (p - *it).norm() < 1e-9;
    }
    if (!dup) unique.push_back(p);
  }
  out.points = unique;
  return out;
}

void ExpectMatchesBruteForce(const CrossSection& cs, const TriangleMesh& mesh,
                             const SectionPlane& plane, bool count_points) {
  const BruteForceCut brute = CutByBruteForce(mesh, plane);
  double length = 0.0;
  int vertices = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const auto& p : cs.polylines) {
    length += Length(p);
    vertices += p.num_vertices();
    for (const auto& v : p.vertices) {
      lo = lo.cwiseMin(v.p_W);
      hi = hi.cwiseMax(v.p_W);
    }
  }
  EXPECT_NEAR(length, brute.length, 1e-9);
  if (brute.points.empty()) {
    EXPECT_TRUE(cs.polylines.empty());
    return;
  }
  EXPECT_LT((lo - brute.lo).norm(), 1e-12);
  EXPECT_LT((hi - brute.hi).norm(), 1e-12);
  if (count_points) {
    EXPECT_EQ(vertices, static_cast<int>(brute.points.size()));
  }
}

TEST(CrossSectionTest, TeapotMidHeightCut) {
  const TriangleMesh teapot = LoadTeapot(true);
  ASSERT_EQ(teapot.num_vertices(), 630);
  ASSERT_EQ(teapot.num_triangles(), 1024);
  const CrossSectionMesh m(teapot);
  EXPECT_GT(m.num_boundary_edges(), 0);  // The teapot is open.
  EXPECT_LT(m.num_welded_vertices(), teapot.num_vertices());
  double z_lo = INFINITY, z_hi = -INFINITY;
  for (const auto& v : teapot.vertices) {
    z_lo = std::min(z_lo, v.z());
    z_hi = std::max(z_hi, v.z());
  }
  const double h = 0.5 * (z_lo + z_hi);
  const SectionPlane plane = HorizontalPlane(h, true);
  const CrossSection cs = m.Compute(plane);
  ExpectWellFormed(cs, teapot, plane);
  ExpectMatchesBruteForce(cs, teapot, plane, true);
  ASSERT_FALSE(cs.polylines.empty());
  // The body is the largest loop; it spans the body's extent at h: from a
  // point far out on the side away from spout and handle (±y) it is nearest.
  const BruteForceCut brute = CutByBruteForce(teapot, plane);
  const PolylineSelection sel =
      SelectWrappedPolyline(cs, Eigen::Vector3d(0, -10, h));
  ASSERT_GE(sel.index, 0);
  const auto& body = cs.polylines[sel.index];
  EXPECT_TRUE(body.closed);
  double y_lo = INFINITY, y_hi = -INFINITY;
  for (const auto& v : body.vertices) {
    y_lo = std::min(y_lo, v.p_W.y());
    y_hi = std::max(y_hi, v.p_W.y());
  }
  EXPECT_NEAR(y_lo, brute.lo.y(), 1e-12);
  EXPECT_NEAR(y_hi, brute.hi.y(), 1e-12);
  // Unindexed copies of the same triangles give the same polylines.
  const TriangleMesh raw = LoadTeapot(false);
  ASSERT_EQ(raw.num_vertices(), 3 * 1024);
  const CrossSection cs_raw = ComputeCrossSection(raw, plane);
  ASSERT_EQ(cs_raw.polylines.size(), cs.polylines.size());
  for (std::size_t i = 0; i < cs.polylines.size(); ++i) {
    EXPECT_TRUE(SamePolyline(cs.polylines[i], cs_raw.polylines[i], 1e-12));
  }
}

TEST(CrossSectionTest, TeapotRandomPlanesMatchBruteForce) {
  const TriangleMesh teapot = LoadTeapot(true);
  const CrossSectionMesh m(teapot);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> vertex(0, teapot.num_vertices() - 1);
  const Eigen::Vector3d center(0.5, 0, 3.4);
  int closed = 0, open = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const Eigen::Vector3d z = x.cross(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    // Half through random points, half exactly through a mesh vertex.
    const bool through_vertex = trial % 2 == 1;
    const Eigen::Vector3d origin =
        through_vertex
            ? teapot.vertices[vertex(rng)]
            : Eigen::Vector3d(center +
                              3 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const SectionPlane plane = MakePlane(origin, x, z);
    const CrossSection cs = m.Compute(plane);
    ExpectWellFormed(cs, teapot, plane);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ExpectMatchesBruteForce(cs, teapot, plane, !through_vertex);
    for (const auto& p : cs.polylines) (p.closed ? closed : open)++;
  }
  EXPECT_GT(closed, 0);
  EXPECT_GT(open, 0);  // Some planes cross the open rims.
}

// Exactly equal cross-sections: same polylines in the same order, same
// vertices (edge ids, t, coordinates, visibility), bit for bit.
void ExpectIdentical(const CrossSection& a, const CrossSection& b) {
  ASSERT_EQ(a.polylines.size(), b.polylines.size());
  for (std::size_t i = 0; i < a.polylines.size(); ++i) {
    const CrossSectionPolyline& pa = a.polylines[i];
    const CrossSectionPolyline& pb = b.polylines[i];
    EXPECT_EQ(pa.closed, pb.closed) << "polyline " << i;
    ASSERT_EQ(pa.num_vertices(), pb.num_vertices()) << "polyline " << i;
    for (int k = 0; k < pa.num_vertices(); ++k) {
      const CrossSectionVertex& va = pa.vertices[k];
      const CrossSectionVertex& vb = pb.vertices[k];
      EXPECT_EQ(va.vertex_a, vb.vertex_a);
      EXPECT_EQ(va.vertex_b, vb.vertex_b);
      EXPECT_EQ(va.t, vb.t);
      EXPECT_EQ(va.p_W, vb.p_W);
      EXPECT_EQ(va.x, vb.x);
      EXPECT_EQ(va.z, vb.z);
      EXPECT_EQ(va.visible, vb.visible);
    }
  }
}

// A closed surface of revolution with `sides` columns and `rings` rows (a
// bottle-like radius profile), fine enough that the tree has many levels.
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
  // Fans close both ends.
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

// The tree-guided Compute against the scan of every triangle, the old
// implementation, kept as ComputeByScan: random planes (half of them through
// a mesh vertex, some axis-aligned through rows of vertices) on a fine
// closed surface, an open tube, a welded-duplicates soup with part of it
// unseen, and a random soup with non-manifold edges.
TEST(CrossSectionTest, TreeGuidedCutEqualsTheScanOfEveryTriangle) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<TriangleMesh> meshes;
  meshes.push_back(MakeRevolved(96, 80));
  meshes.push_back(
      MakeTube(0.04, 40, {0.0, 0.01, 0.02, 0.05, 0.09}, false, false));
  {
    TriangleMesh soup = Unweld(MakeRevolved(24, 12));
    for (std::size_t i = 0; i < soup.visible.size(); i += 3) {
      soup.visible[i] = 0;
    }
    meshes.push_back(soup);
  }
  {
    TriangleMesh random;
    for (int i = 0; i < 60; ++i) {
      random.vertices.emplace_back(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    }
    std::uniform_int_distribution<int> pick(0, 59);
    for (int t = 0; t < 200; ++t) {
      random.triangles.emplace_back(pick(rng), pick(rng), pick(rng));
    }
    random.SetAllVisible();
    meshes.push_back(random);
  }
  int nonempty = 0, trials = 0;
  for (const TriangleMesh& mesh : meshes) {
    const CrossSectionMesh m(mesh);
    std::uniform_int_distribution<int> vertex(0, mesh.num_vertices() - 1);
    for (int trial = 0; trial < 200; ++trial, ++trials) {
      SCOPED_TRACE("mesh of " + std::to_string(mesh.num_triangles()) +
                   " triangles, trial " + std::to_string(trial));
      Eigen::Vector3d x(u(rng), u(rng), u(rng));
      Eigen::Vector3d z = x.cross(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      if (trial % 5 == 0) {  // Horizontal: through a whole ring of vertices.
        x = Eigen::Vector3d::UnitX();
        z = Eigen::Vector3d::UnitY();
      }
      const Eigen::Vector3d origin =
          trial % 2 == 1 || trial % 5 == 0
              ? mesh.vertices[vertex(rng)]
              : Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng),
                                0.1 + 0.15 * u(rng));
      const SectionPlane plane = MakePlane(origin, x, z);
      const CrossSection fast = m.Compute(plane);
      ExpectIdentical(fast, m.ComputeByScan(plane));
      if (!fast.polylines.empty()) ++nonempty;
    }
  }
  EXPECT_GT(nonempty, trials / 2);  // Most planes do cut something.
}

// Compute keeps a per-thread table from triangle ids to crossed positions,
// grown to the largest mesh cut on the thread and set at every call. Cuts
// of two meshes of different sizes, interleaved on one thread (the small
// one first, so the table grows) and run on two threads at once, must equal
// each cut done alone on a fresh thread: a table too small, or shared
// between threads, would chain the wrong triangles.
TEST(CrossSectionTest, InterleavedCutsOfTwoMeshesOnTwoThreadsAgree) {
  const TriangleMesh big_mesh = MakeRevolved(96, 80);
  // Fewer triangles, over the same heights: a plane crosses triangles of
  // both in the same range of ids.
  const TriangleMesh small_mesh = MakeRevolved(72, 60);
  const CrossSectionMesh big(big_mesh), small(small_mesh);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<SectionPlane> planes;
  for (int i = 0; i < 24; ++i) {
    const Eigen::Vector3d x(u(rng), u(rng), u(rng));
    const Eigen::Vector3d z = x.cross(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    planes.push_back(MakePlane(
        Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), 0.05 + 0.04 * u(rng)), x,
        z));
  }
  // Reference: each cut alone, on a thread of its own.
  std::vector<CrossSection> ref_big(planes.size()), ref_small(planes.size());
  for (std::size_t i = 0; i < planes.size(); ++i) {
    std::thread([&] { ref_big[i] = big.Compute(planes[i]); }).join();
    std::thread([&] { ref_small[i] = small.Compute(planes[i]); }).join();
  }
  int cut_big = 0, cut_small = 0;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (!ref_big[i].polylines.empty()) ++cut_big;
    if (!ref_small[i].polylines.empty()) ++cut_small;
  }
  EXPECT_GT(cut_big, 12);
  EXPECT_GT(cut_small, 12);
  // Interleaved on this thread, small and big, in both plane orders.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t j = 0; j < planes.size(); ++j) {
      const std::size_t i = pass == 0 ? j : planes.size() - 1 - j;
      SCOPED_TRACE("pass " + std::to_string(pass) + ", plane " +
                   std::to_string(i));
      ExpectIdentical(small.Compute(planes[i]), ref_small[i]);
      ExpectIdentical(big.Compute(planes[i]), ref_big[i]);
      ExpectIdentical(small.ComputeByScan(planes[i]), ref_small[i]);
    }
  }
  // Two threads at once, each interleaving the meshes.
  constexpr int kReps = 60;
  std::atomic<int> ready{0};
  std::vector<CrossSection> out[2][2];  // [thread][big, small], every rep.
  std::vector<std::thread> threads;
  for (int w = 0; w < 2; ++w) {
    threads.emplace_back([&, w] {
      ready.fetch_add(1);
      while (ready.load() < 2) {
      }  // Start together, so that the cuts overlap in time.
      for (int rep = 0; rep < kReps; ++rep) {
        for (const SectionPlane& plane : planes) {
          // Thread 0 cuts the big mesh first, thread 1 the small one.
          if (w == 0) {
            out[w][0].push_back(big.Compute(plane));
            out[w][1].push_back(small.Compute(plane));
          } else {
            out[w][1].push_back(small.Compute(plane));
            out[w][0].push_back(big.Compute(plane));
          }
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int w = 0; w < 2; ++w) {
    ASSERT_EQ(out[w][0].size(), kReps * planes.size());
    for (std::size_t j = 0; j < out[w][0].size(); ++j) {
      const std::size_t i = j % planes.size();
      SCOPED_TRACE("thread " + std::to_string(w) + ", cut " +
                   std::to_string(j));
      ExpectIdentical(out[w][0][j], ref_big[i]);
      ExpectIdentical(out[w][1][j], ref_small[i]);
    }
  }
}

// The cutter's kept triangles, edges and boundary edges against ordered
// sets built from the welded triangles: random soups with welded duplicate
// vertices, repeated (in any corner order), degenerate and non-manifold
// triangles, and a fine closed surface; and its representatives() are
// WeldVertices'.
TEST(CrossSectionTest, AdjacencyCountsMatchSetsOfWeldedTriangles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<TriangleMesh> meshes = {MakeRevolved(48, 30),
                                      Unweld(MakeRevolved(12, 6))};
  for (int k = 0; k < 4; ++k) {
    TriangleMesh soup;
    for (int i = 0; i < 40; ++i) {
      soup.vertices.emplace_back(u(rng), u(rng), u(rng));
    }
    // Duplicates of the first 10 positions.
    for (int i = 0; i < 10; ++i) soup.vertices.push_back(soup.vertices[i]);
    std::uniform_int_distribution<int> pick(0, soup.num_vertices() - 1);
    for (int t = 0; t < 150; ++t) {
      soup.triangles.emplace_back(pick(rng), pick(rng), pick(rng));
      if (t % 7 == 0) {  // Repeated, its corners rotated and flipped.
        const Eigen::Vector3i& last = soup.triangles.back();
        soup.triangles.emplace_back(last[2], last[1], last[0]);
      }
    }
    soup.SetAllVisible();
    meshes.push_back(soup);
  }
  int with_repeats = 0;
  for (const TriangleMesh& mesh : meshes) {
    const CrossSectionMesh m(mesh);
    const std::vector<int> rep = WeldVertices(mesh.vertices, 1e-9);
    EXPECT_EQ(m.representatives(), rep);
    std::set<std::array<int, 3>> kept;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      std::array<int, 3> r = {rep[t[0]], rep[t[1]], rep[t[2]]};
      std::sort(r.begin(), r.end());
      if (r[0] != r[1] && r[1] != r[2]) kept.insert(r);
    }
    std::map<std::pair<int, int>, int> uses;
    for (const std::array<int, 3>& r : kept) {
      ++uses[{r[0], r[1]}];
      ++uses[{r[1], r[2]}];
      ++uses[{r[0], r[2]}];
    }
    int boundary = 0;
    for (const auto& [edge, n] : uses) boundary += n == 1;
    EXPECT_EQ(m.num_triangles(), static_cast<int>(kept.size()));
    EXPECT_EQ(m.num_edges(), static_cast<int>(uses.size()));
    EXPECT_EQ(m.num_boundary_edges(), boundary);
    with_repeats += static_cast<int>(kept.size()) < mesh.num_triangles();
  }
  EXPECT_GE(with_repeats, 4);  // The soups do repeat and degenerate.
}

}  // namespace
}  // namespace tendril::planner
