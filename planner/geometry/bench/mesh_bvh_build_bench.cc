// The target hierarchy's build alone (issue 12), against FCL's on the same
// triangles.
//
// The mesh is a closed bottle-like surface of revolution (the shape of
// tools/resolution_bench, generated here): `sides` × `rings` quads, two
// triangles each, plus the two caps. Sizes 9.5k, 75k and 297k triangles, the
// bench's three finest rows.
//  * BM_MeshBvhBuild: MeshBvh(mesh), the median OBB tree the feasibility
//    checker builds for its target (the whole constructor: triangle records,
//    tree, leaf order).
//  * BM_FclObbrssBuild: fcl::BVHModel<OBBRSSd> of the same vertices and
//    triangles (beginModel, addSubModel, endModel: FCL's default top-down
//    OBBRSS build), the natural peer.
//  * BM_FclObbBuild: MeshBvh(mesh, kFclObb), FCL's OBB tree read into
//    MeshBvh's nodes (the reference hierarchy of the tests).
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// and read the medians (the machine is shared).

#include <benchmark/benchmark.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>

#include <cmath>
#include <vector>

#include "mesh_bvh.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::planner {
namespace {

// The bottle's radius at height fraction t (a body, a shoulder, a neck).
double BottleRadius(double t) {
  constexpr double kRadius = 0.11;
  if (t <= 0.55) return kRadius;
  if (t >= 0.78) return 0.38 * kRadius;
  const double u = (t - 0.55) / 0.23;
  return kRadius * (0.38 + 0.62 * 0.5 * (1.0 + std::cos(M_PI * u)));
}

// A closed surface of revolution: 2 · sides · rings + 2 · sides triangles.
TriangleMesh Bottle(int sides, int rings) {
  constexpr double kHeight = 0.22;
  TriangleMesh mesh;
  for (int j = 0; j <= rings; ++j) {
    const double t = static_cast<double>(j) / rings;
    const double r = BottleRadius(t);
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * M_PI * i / sides;
      mesh.vertices.emplace_back(r * std::cos(a), r * std::sin(a), kHeight * t);
    }
  }
  const int bottom = static_cast<int>(mesh.vertices.size());
  mesh.vertices.emplace_back(0.0, 0.0, 0.0);
  mesh.vertices.emplace_back(0.0, 0.0, kHeight);
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < sides; ++i) {
      const int a = j * sides + i, b = j * sides + (i + 1) % sides;
      const int c = a + sides, d = b + sides;
      mesh.triangles.emplace_back(a, b, d);
      mesh.triangles.emplace_back(a, d, c);
    }
  }
  for (int i = 0; i < sides; ++i) {
    const int a = i, b = (i + 1) % sides;
    mesh.triangles.emplace_back(bottom, b, a);
    mesh.triangles.emplace_back(bottom + 1, rings * sides + a,
                                rings * sides + b);
  }
  mesh.visible.assign(mesh.vertices.size(), 1);
  return mesh;
}

// The mesh of benchmark argument `size` (0, 1, 2: 9.5k, 75k, 297k).
const TriangleMesh& MeshOfSize(int size) {
  static const TriangleMesh meshes[] = {Bottle(64, 73), Bottle(180, 207),
                                        Bottle(360, 411)};
  return meshes[size];
}

void BM_MeshBvhBuild(benchmark::State& state) {
  const TriangleMesh& mesh = MeshOfSize(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    MeshBvh bvh(mesh);
    benchmark::DoNotOptimize(bvh.num_triangles());
  }
  state.counters["triangles"] = mesh.num_triangles();
}
BENCHMARK(BM_MeshBvhBuild)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

void BM_FclObbrssBuild(benchmark::State& state) {
  const TriangleMesh& mesh = MeshOfSize(static_cast<int>(state.range(0)));
  const std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(),
                                            mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    triangles.emplace_back(t[0], t[1], t[2]);
  }
  for (auto _ : state) {
    fcl::BVHModel<fcl::OBBRSSd> model;
    model.beginModel(static_cast<int>(triangles.size()),
                     static_cast<int>(vertices.size()));
    model.addSubModel(vertices, triangles);
    model.endModel();
    benchmark::DoNotOptimize(model.getNumBVs());
  }
  state.counters["triangles"] = mesh.num_triangles();
}
BENCHMARK(BM_FclObbrssBuild)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

void BM_FclObbBuild(benchmark::State& state) {
  const TriangleMesh& mesh = MeshOfSize(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    MeshBvh bvh(mesh, MeshBvh::Hierarchy::kFclObb);
    benchmark::DoNotOptimize(bvh.num_triangles());
  }
  state.counters["triangles"] = mesh.num_triangles();
}
BENCHMARK(BM_FclObbBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tendril::planner

BENCHMARK_MAIN();
