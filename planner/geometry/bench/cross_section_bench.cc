// Cost of poly_i: one cross-section of the Utah teapot (mesh 0, 630
// vertices, 1024 triangles), as Algorithm 2 needs per knot per section.
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "tendril/geometry/cross_section.h"

namespace tendril::planner {
namespace {

// Mesh 0 in its own (already z-up) coordinates, scaled by 0.1.
TriangleMesh LoadTeapot() {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      "/usr/share/assimp/models/Collada/teapot_instancenodes.DAE",
      aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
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
