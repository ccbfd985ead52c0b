#include "tendril/perception/fusion/incremental_mesher.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "fusion_test_util.h"

namespace tendril::perception::fusion {
namespace {

using testing::EnclosedVolume;
using testing::IsWatertight;

PinholeCamera Camera(const Eigen::Isometry3d& X_WC) {
  PinholeCamera c;
  // The tip camera's 160x120 at fov_y 1.0 rad (2.4 mm pixels at 0.27 m).
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 109.4;
  c.cx = 80;
  c.cy = 60;
  c.X_WC = X_WC;
  return c;
}

// Depth along the optical axis of a sphere (centre p_W, radius r) seen by
// `cam`, NaN where the ray misses it: written here, by ray-sphere algebra.
std::vector<float> SphereDepth(const PinholeCamera& cam,
                               const Eigen::Vector3d& p_W, double r) {
  const Eigen::Vector3d c = cam.X_WC.inverse() * p_W;
  std::vector<float> depth(size_t(cam.width) * cam.height, NAN);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d((u + 0.5 - cam.cx) / cam.fx,
                              (v + 0.5 - cam.cy) / cam.fy, 1.0);
      const double a = d.dot(d), b = d.dot(c), q = c.dot(c) - r * r;
      const double disc = b * b - a * q;
      if (disc >= 0)
        depth[size_t(v) * cam.width + u] = (b - std::sqrt(disc)) / a;
    }
  }
  return depth;
}

std::vector<PixelLabel> Labels(const std::vector<float>& depth) {
  std::vector<PixelLabel> l(depth.size(), PixelLabel::kInvalid);
  for (size_t i = 0; i < depth.size(); ++i) {
    if (!std::isnan(depth[i])) l[i] = PixelLabel::kTarget;
  }
  return l;
}

TEST(IncrementalMesherTest, AnUnseenRegionMeshesAsItsClosedBox) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0),
                                Eigen::Vector3d(0.04, 0.06, 0.032));
  TsdfVolume tsdf(box);
  IncrementalMesher mesher(tsdf);
  const planner::TriangleMesh& m = mesher.mesh();
  ASSERT_GT(m.num_triangles(), 0);
  EXPECT_TRUE(IsWatertight(m));
  // The region voxels' box is the region box itself here (sizes are whole
  // voxels), and crossings sit halfway between border and region voxels, so
  // the mesh is the box but where its triangles cut the box's edges: at most
  // a right prism of legs vs/2 along each of them.
  const double vs = tsdf.voxel_size();
  const double volume = 0.04 * 0.06 * 0.032;
  const double edges = 4 * (0.04 + 0.06 + 0.032);
  EXPECT_LE(EnclosedVolume(m), volume + 1e-12);
  EXPECT_GE(EnclosedVolume(m), volume - edges * 0.125 * vs * vs);
  for (const auto& p : m.vertices) {
    const double on_face = std::min({std::abs(p.x()), std::abs(p.x() - 0.04),
                                     std::abs(p.y()), std::abs(p.y() - 0.06),
                                     std::abs(p.z()), std::abs(p.z() - 0.032)});
    EXPECT_LT(on_face, 1e-9) << p.transpose();
    EXPECT_TRUE(box.contains(p));
  }
  for (auto o : mesher.observations()) EXPECT_EQ(o, 0u);
  for (auto v : m.visible) EXPECT_EQ(v, 0);
}

TEST(IncrementalMesherTest, ASeenSphereIsMeasuredInFrontAndClosedBehind) {
  const Eigen::Vector3d centre(0, 0, 0.3);
  const double r = 0.03;
  const Eigen::AlignedBox3d box(centre - Eigen::Vector3d::Constant(0.04),
                                centre + Eigen::Vector3d::Constant(0.04));
  TsdfVolume tsdf(box);
  IncrementalMesher mesher(tsdf);
  const PinholeCamera cam = Camera(Eigen::Isometry3d::Identity());
  const auto depth = SphereDepth(cam, centre, r);
  mesher.Update(tsdf.Integrate(cam, depth, Labels(depth)));
  const planner::TriangleMesh& m = mesher.mesh();
  planner::TriangleMesh used = m;  // Unreferenced vertices do not matter.
  EXPECT_TRUE(IsWatertight(used));
  int measured = 0, close = 0;
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    if (!m.visible[v]) continue;
    ++measured;
    EXPECT_GE(mesher.observations()[v], 1u);
    // A measured vertex lies on the sphere's front (facing the camera): all
    // within a voxel, nearly all within 1 mm (projective distances bend the
    // crossings near the silhouette).
    const double error = std::abs((m.vertices[v] - centre).norm() - r);
    EXPECT_LT(error, tsdf.voxel_size());
    close += error < 0.001;
    EXPECT_LT(m.vertices[v].z(), centre.z() + 0.003);
  }
  EXPECT_GT(measured, 100);
  EXPECT_GT(close, 0.95 * measured) << close << " of " << measured;
  RecordProperty("within_1mm", std::to_string(double(close) / measured));
  // ...and every vertex behind the sphere's middle is on the unseen frontier.
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    if (m.vertices[v].z() > centre.z() + 0.01) {
      EXPECT_EQ(mesher.observations()[v], 0u);
    }
  }
}

// A frontier vertex (on an edge from a seen voxel to an unseen one, inside
// the region) sits within a tenth of its edge of the seen voxel's centre:
// what lies beyond that centre was not seen. With the plain TSDF crossing
// (frontier_unseen_value -1) the same vertices sat half-way. Measured
// vertices do not move.
TEST(IncrementalMesherTest, AFrontierVertexSitsNextToItsSeenVoxel) {
  const Eigen::Vector3d centre(0, 0, 0.3);
  const Eigen::AlignedBox3d box(centre - Eigen::Vector3d::Constant(0.04),
                                centre + Eigen::Vector3d::Constant(0.04));
  TsdfVolume tsdf(box);
  const PinholeCamera cam = Camera(Eigen::Isometry3d::Identity());
  const auto depth = SphereDepth(cam, centre, 0.03);
  tsdf.Integrate(cam, depth, Labels(depth));
  const IncrementalMesher near(tsdf);
  MesherOptions plain_options;
  plain_options.frontier_unseen_value = -1.0f;
  const IncrementalMesher plain(tsdf, plain_options);
  const double vs = tsdf.voxel_size();
  const Eigen::Vector3i dims = tsdf.dims();
  // Distance from p to the nearest seen voxel centre, by scanning the grid.
  auto to_seen = [&](const Eigen::Vector3d& p) {
    double best = 1e300;
    for (int k = 0; k < dims.z(); ++k) {
      for (int j = 0; j < dims.y(); ++j) {
        for (int i = 0; i < dims.x(); ++i) {
          const VoxelState s = tsdf.voxel(i, j, k).state;
          if (s != VoxelState::kEmpty && s != VoxelState::kNearSurface) {
            continue;
          }
          best = std::min(best, (tsdf.Center(i, j, k) - p).norm());
        }
      }
    }
    return best;
  };
  // Inside the region by more than a voxel: not a border crossing.
  Eigen::AlignedBox3d inner = box;
  inner.min().array() += 1.5 * vs;
  inner.max().array() -= 1.5 * vs;
  for (const IncrementalMesher* m : {&near, &plain}) {
    const bool is_near = m == &near;
    SCOPED_TRACE(is_near ? "frontier -9" : "frontier -1");
    const planner::TriangleMesh& mesh = m->mesh();
    EXPECT_TRUE(IsWatertight(mesh));
    int frontier = 0;
    double farthest = 0.0;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (mesh.visible[v] || !inner.contains(mesh.vertices[v])) continue;
      const double d = to_seen(mesh.vertices[v]);
      if (d > 0.9 * vs) continue;  // Between two unseen... not a frontier.
      ++frontier;
      farthest = std::max(farthest, d);
    }
    EXPECT_GT(frontier, 50);
    if (is_near) {
      EXPECT_LE(farthest, 0.1 * std::sqrt(3.0) * vs + 1e-12);
    } else {
      EXPECT_GE(farthest, 0.45 * vs);  // Half-way along some edge.
    }
  }
  ASSERT_EQ(near.mesh().vertices.size(), plain.mesh().vertices.size());
  int measured = 0;
  for (size_t v = 0; v < near.mesh().vertices.size(); ++v) {
    if (!near.mesh().visible[v]) continue;
    ++measured;
    EXPECT_EQ(near.mesh().vertices[v], plain.mesh().vertices[v]);
  }
  EXPECT_GT(measured, 100);
  MesherOptions bad;
  bad.frontier_unseen_value = -0.5f;
  EXPECT_THROW(IncrementalMesher(tsdf, bad), std::invalid_argument);
  bad.frontier_unseen_value = -INFINITY;
  EXPECT_THROW(IncrementalMesher(tsdf, bad), std::invalid_argument);
}

TEST(IncrementalMesherTest, IncrementalUpdatesEqualMeshingFromScratch) {
  const Eigen::Vector3d centre(0, 0, 0.3);
  const Eigen::AlignedBox3d box(centre - Eigen::Vector3d::Constant(0.05),
                                centre + Eigen::Vector3d::Constant(0.05));
  TsdfVolume tsdf(box);
  IncrementalMesher mesher(tsdf);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  for (int frame = 0; frame < 6; ++frame) {
    // Views of the sphere from around it, at 0.3 m.
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() = R;
    X_WC.translation() = centre - 0.3 * R.col(2);
    const PinholeCamera cam = Camera(X_WC);
    const auto depth = SphereDepth(cam, centre, 0.035);
    const auto changed = tsdf.Integrate(cam, depth, Labels(depth));
    const auto remeshed = mesher.Update(changed);
    EXPECT_LT(remeshed.size(), size_t(tsdf.num_blocks()) + 1);
    const IncrementalMesher scratch(tsdf);
    for (int id = 0; id < tsdf.num_blocks(); ++id) {
      ASSERT_EQ(mesher.block(id).vertex_ids, scratch.block(id).vertex_ids)
          << "frame " << frame << " block " << id;
      ASSERT_EQ(mesher.block(id).triangles, scratch.block(id).triangles);
      ASSERT_EQ(mesher.block(id).observations, scratch.block(id).observations);
    }
    EXPECT_EQ(mesher.mesh().num_triangles(), scratch.mesh().num_triangles());
    EXPECT_TRUE(IsWatertight(mesher.mesh()));
  }
}

TEST(IncrementalMesherTest, BlockIdsAreUniqueAndStableAcrossRemeshing) {
  const Eigen::Vector3d centre(0, 0, 0.3);
  const Eigen::AlignedBox3d box(centre - Eigen::Vector3d::Constant(0.04),
                                centre + Eigen::Vector3d::Constant(0.04));
  TsdfVolume tsdf(box);
  IncrementalMesher mesher(tsdf);
  const PinholeCamera cam = Camera(Eigen::Isometry3d::Identity());
  auto depth = SphereDepth(cam, centre, 0.03);
  mesher.Update(tsdf.Integrate(cam, depth, Labels(depth)));
  const planner::TriangleMesh first = mesher.mesh();
  const std::vector<std::uint32_t> first_counts = mesher.observations();
  // The same view again: the same edges carry the surface, so every vertex
  // keeps its index and position, and counts grow on measured ones.
  mesher.Update(tsdf.Integrate(cam, depth, Labels(depth)));
  const planner::TriangleMesh& second = mesher.mesh();
  ASSERT_EQ(second.num_vertices(), first.num_vertices());
  for (size_t v = 0; v < first.vertices.size(); ++v) {
    EXPECT_NEAR((second.vertices[v] - first.vertices[v]).norm(), 0, 1e-6);
    EXPECT_GE(mesher.observations()[v], first_counts[v]);
    if (first.visible[v]) {
      EXPECT_EQ(mesher.observations()[v], 2u);
    }
  }
  for (int id = 0; id < mesher.num_blocks(); ++id) {
    const auto& ids = mesher.block(id).vertex_ids;
    EXPECT_EQ(std::set<std::uint32_t>(ids.begin(), ids.end()).size(),
              ids.size());
  }
  // Per-block meshes add up to the merged mesh.
  int triangles = 0;
  for (int id = 0; id < mesher.num_blocks(); ++id) {
    triangles += int(mesher.block(id).triangles.size());
  }
  EXPECT_EQ(triangles, second.num_triangles());
}

// A vertex is measured only once both voxels of its edge carry
// min_measured_weight (0.25): a sphere seen in frames that each weigh 0.2
// (the incidence weight's floor) has no measured vertex after one of them
// and a measured front after two (0.4); with the threshold at 0 one frame
// measures it.
TEST(IncrementalMesherTest, AVertexIsMeasuredOnceItsVoxelsCarryEnoughWeight) {
  const Eigen::Vector3d centre(0, 0, 0.3);
  const double r = 0.03;
  const Eigen::AlignedBox3d box(centre - Eigen::Vector3d::Constant(0.04),
                                centre + Eigen::Vector3d::Constant(0.04));
  const PinholeCamera cam = Camera(Eigen::Isometry3d::Identity());
  const auto depth = SphereDepth(cam, centre, r);
  const auto labels = Labels(depth);
  const std::vector<float> grazing(depth.size(), 0.2f);
  auto measured = [](const IncrementalMesher& m) {
    int n = 0;
    for (auto o : m.observations()) n += o > 0;
    return n;
  };
  TsdfVolume tsdf(box);
  IncrementalMesher mesher(tsdf);
  mesher.Update(tsdf.Integrate(cam, depth, labels, &grazing));
  EXPECT_EQ(measured(mesher), 0);
  mesher.Update(tsdf.Integrate(cam, depth, labels, &grazing));
  const int after_two = measured(mesher);
  EXPECT_GT(after_two, 100);
  for (size_t v = 0; v < mesher.mesh().vertices.size(); ++v) {
    if (mesher.observations()[v] > 0) {
      EXPECT_EQ(mesher.observations()[v], 2u);
      EXPECT_EQ(mesher.mesh().visible[v], 1);
    }
  }

  TsdfVolume once(box);
  MesherOptions any;
  any.min_measured_weight = 0.0f;
  IncrementalMesher eager(once, any);
  eager.Update(once.Integrate(cam, depth, labels, &grazing));
  EXPECT_EQ(measured(eager), after_two);

  MesherOptions bad;
  bad.min_measured_weight = -1.0f;
  EXPECT_THROW(IncrementalMesher(once, bad), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::perception::fusion
