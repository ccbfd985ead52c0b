// Cost of poly_i: one cross-section of the Utah teapot (mesh 0, 630
// vertices, 1024 triangles), as Algorithm 2 needs per knot per section; and
// the preparation of a fused-mesh-sized target (120k vertices, 240k
// triangles: a fine sphere, or the PLY/OBJ file named by
// TENDRIL_BENCH_MESH, e.g. tendril-plan --mesh-out's), as the planner
// redoes on every new fused mesh.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "tendril/geometry/cross_section.h"
#include "tendril/geometry/surface_normals.h"

namespace tendril::planner {
namespace {

// An Assimp mesh's triangles, every vertex scaled by `scale`, all visible.
TriangleMesh MeshOf(const aiMesh* m, double scale) {
  TriangleMesh mesh;
  for (unsigned i = 0; i < m->mNumVertices; ++i) {
    mesh.vertices.emplace_back(scale * m->mVertices[i].x,
                               scale * m->mVertices[i].y,
                               scale * m->mVertices[i].z);
  }
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    if (m->mFaces[f].mNumIndices != 3) continue;
    const unsigned* ix = m->mFaces[f].mIndices;
    mesh.triangles.emplace_back(ix[0], ix[1], ix[2]);
  }
  mesh.SetAllVisible();
  return mesh;
}

// Mesh 0 in its own (already z-up) coordinates, scaled by 0.1.
TriangleMesh LoadTeapot() {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      "/usr/share/assimp/models/Collada/teapot_instancenodes.DAE",
      aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    throw std::runtime_error("cannot read the teapot");
  }
  return MeshOf(scene->mMeshes[0], 0.1);
}

// A UV sphere of radius 0.1 m: 2 + (rings − 1)·segments vertices.
TriangleMesh FineSphere(int rings, int segments) {
  TriangleMesh mesh;
  mesh.vertices.emplace_back(0, 0, 0.1);
  for (int r = 1; r < rings; ++r) {
    const double th = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double ph = 2 * M_PI * s / segments;
      mesh.vertices.emplace_back(0.1 * std::sin(th) * std::cos(ph),
                                 0.1 * std::sin(th) * std::sin(ph),
                                 0.1 * std::cos(th));
    }
  }
  const int south = static_cast<int>(mesh.vertices.size());
  mesh.vertices.emplace_back(0, 0, -0.1);
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + s % segments; };
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.emplace_back(0, at(1, s), at(1, s + 1));
    mesh.triangles.emplace_back(south, at(rings - 1, s + 1), at(rings - 1, s));
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.emplace_back(at(r, s), at(r + 1, s), at(r + 1, s + 1));
      mesh.triangles.emplace_back(at(r, s), at(r + 1, s + 1), at(r, s + 1));
    }
  }
  mesh.SetAllVisible();
  return mesh;
}

TriangleMesh LoadFusedSized() {
  const char* path = std::getenv("TENDRIL_BENCH_MESH");
  if (path == nullptr || *path == 0) return FineSphere(300, 400);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    throw std::runtime_error(std::string("cannot read ") + path);
  }
  return MeshOf(scene->mMeshes[0], 1.0);
}

const TriangleMesh& FusedSized() {
  static const TriangleMesh mesh = LoadFusedSized();
  return mesh;
}

// The cutter of a new target: welding, edges, box tree.
void BM_PrepareFusedSizedCutter(benchmark::State& state) {
  const TriangleMesh& mesh = FusedSized();
  for (auto _ : state) {
    benchmark::DoNotOptimize(CrossSectionMesh(mesh));
  }
  state.counters["triangles"] = mesh.num_triangles();
}
BENCHMARK(BM_PrepareFusedSizedCutter)->Unit(benchmark::kMillisecond);

// Cuts of that target through its box's centre at 64 orientations (the
// box tree's pruning on a fine mesh).
void BM_FusedSizedCrossSection(benchmark::State& state) {
  const TriangleMesh& mesh = FusedSized();
  const CrossSectionMesh cutter(mesh);
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  std::vector<SectionPlane> planes;
  for (int k = 0; k < 64; ++k) {
    const double a = M_PI * k / 64, b = 0.7 * k;
    SectionPlane plane;
    plane.origin_W = box.center();
    plane.normal_W = Eigen::Vector3d(std::sin(a) * std::cos(b),
                                     std::sin(a) * std::sin(b), std::cos(a));
    plane.x_W = plane.normal_W.unitOrthogonal();
    plane.z_W = plane.normal_W.cross(plane.x_W);
    planes.push_back(plane);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cutter.Compute(planes[k++ % planes.size()]));
  }
}
BENCHMARK(BM_FusedSizedCrossSection)->Unit(benchmark::kMicrosecond);

// The normals of a new target, welding it themselves.
void BM_PrepareFusedSizedNormals(benchmark::State& state) {
  const TriangleMesh& mesh = FusedSized();
  for (auto _ : state) {
    benchmark::DoNotOptimize(SurfaceNormals(mesh));
  }
}
BENCHMARK(BM_PrepareFusedSizedNormals)->Unit(benchmark::kMillisecond);

// The same on the cutter's welding, as the planner's mesh update builds
// them.
void BM_PrepareFusedSizedNormalsOnTheCuttersWelding(benchmark::State& state) {
  const TriangleMesh& mesh = FusedSized();
  const CrossSectionMesh cutter(mesh);
  for (auto _ : state) {
    benchmark::DoNotOptimize(SurfaceNormals(mesh, cutter.representatives()));
  }
}
BENCHMARK(BM_PrepareFusedSizedNormalsOnTheCuttersWelding)
    ->Unit(benchmark::kMillisecond);

const TriangleMesh& Teapot() {
  static const TriangleMesh mesh = LoadTeapot();
  return mesh;
}

// Horizontal, through the middle of the teapot's height.
SectionPlane MidHeightPlane() {
  SectionPlane plane;
  plane.origin_W = Eigen::Vector3d(0, 0, 3.43);
  plane.x_W = Eigen::Vector3d::UnitY();
  plane.z_W = Eigen::Vector3d::UnitX();
  plane.normal_W = Eigen::Vector3d::UnitZ();
  return plane;
}

// Vertical planes through the teapot's axis at 64 angles (open chains).
std::vector<SectionPlane> VerticalPlanes() {
  std::vector<SectionPlane> planes;
  for (int k = 0; k < 64; ++k) {
    const double a = M_PI * k / 64;
    SectionPlane plane;
    plane.origin_W = Eigen::Vector3d(0, 0, 1.0);
    plane.x_W = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
    plane.z_W = Eigen::Vector3d::UnitZ();
    plane.normal_W = plane.z_W.cross(plane.x_W);
    planes.push_back(plane);
  }
  return planes;
}

void BM_TeapotCrossSection(benchmark::State& state) {
  const CrossSectionMesh mesh(Teapot());
  const SectionPlane plane = MidHeightPlane();
  for (auto _ : state) {
    benchmark::DoNotOptimize(mesh.Compute(plane));
  }
}
BENCHMARK(BM_TeapotCrossSection);

void BM_TeapotCrossSectionVertical(benchmark::State& state) {
  const CrossSectionMesh mesh(Teapot());
  const std::vector<SectionPlane> planes = VerticalPlanes();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mesh.Compute(planes[k++ % planes.size()]));
  }
}
BENCHMARK(BM_TeapotCrossSectionVertical);

// Building the adjacency as well, as the free function does.
void BM_TeapotCrossSectionFromScratch(benchmark::State& state) {
  const TriangleMesh& teapot = Teapot();
  const SectionPlane plane = MidHeightPlane();
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputeCrossSection(teapot, plane));
  }
}
BENCHMARK(BM_TeapotCrossSectionFromScratch);

void BM_TeapotSelectWrappedPolyline(benchmark::State& state) {
  const CrossSection cs = CrossSectionMesh(Teapot()).Compute(MidHeightPlane());
  const Eigen::Vector3d tip(0.0, -4.5, 3.43);
  for (auto _ : state) {
    benchmark::DoNotOptimize(SelectWrappedPolyline(cs, tip));
  }
}
BENCHMARK(BM_TeapotSelectWrappedPolyline);

}  // namespace
}  // namespace tendril::planner

BENCHMARK_MAIN();
