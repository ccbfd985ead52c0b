// Per-frame cost of the `fusion` plugin on the teapot_u pair: self-filter,
// segmentation, normals, TSDF integration, meshing of the changed blocks and
// the OctoMap insert of the clutter, single thread; and, for scale, a plain
// octomap::OcTree::insertPointCloud of every valid point of the same frame at
// 2 cm.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "tendril/model/io/scene_loader.h"
#include "tendril/perception/fusion_perception.h"
#include "tendril/perception/tip_camera_renderer.h"

namespace tendril::perception {
namespace {

const std::string kPairs =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/pairs/";

struct Setup {
  planner::Scene task;
  SensorFrame frame;                // The pose below.
  std::vector<SensorFrame> frames;  // A probing path of 8 poses.
};

// One noisy frame (1 mm + 0.3 % of depth) of the curled arm looking at the
// teapot, at the given size.
Setup MakeSetup(int width, int height) {
  Setup s;
  planner::Scene world = planner::LoadScene(kPairs + "teapot_u.world.yaml");
  s.task = planner::LoadScene(kPairs + "teapot_u.task.yaml");
  world.camera.width = s.task.camera.width = width;
  world.camera.height = s.task.camera.height = height;
  const TipCameraRenderer renderer(world);
  std::mt19937 rng(1);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int j = 0; j <= 8; ++j) {
    planner::Configuration C = world.initial;
    const double a = j < 8 ? 3.0 + 0.75 * j : 6.0;  // Last: the pose below.
    C[3].curvature = 3.0 * a;
    C[2].curvature = 1.5 * a;
    C[1].curvature = 0.5 * a;
    CameraFrame c = renderer.Render(C);
    for (float& d : c.depth) {
      if (!std::isnan(d)) d = float(d + (0.001 + 0.003 * d) * unit(rng));
    }
    const CameraIntrinsics& k = renderer.intrinsics();
    SensorFrame f;
    f.width = c.width;
    f.height = c.height;
    f.depth = c.depth;
    f.rgb = c.rgb;
    f.fx = k.fx;
    f.fy = k.fy;
    f.cx = k.cx;
    f.cy = k.cy;
    f.X_WC = c.X_WC;
    f.arm = C;
    (j < 8 ? s.frames.push_back(f) : void(s.frame = f));
  }
  return s;
}

// Frames of a probing path, over and over: each changes the blocks its view
// touches. With state.range(2) = 1 the merged TriangleMesh is also
// assembled (what a consumer of mesh() pays once per change).
void BM_FusionFrame(benchmark::State& state) {
  const Setup s = MakeSetup(int(state.range(0)), int(state.range(1)));
  const bool merged = state.range(2) != 0;
  FusionPerception fusion;
  fusion.Reset(s.task);
  for (const SensorFrame& f : s.frames) fusion.OnFrame(f);
  size_t j = 0, changed = 0, frames = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fusion.OnFrame(s.frames[j++ % s.frames.size()]));
    if (merged) benchmark::DoNotOptimize(fusion.mesh().triangles.data());
    changed += fusion.last_changed_blocks().size();
    ++frames;
  }
  state.counters["vertices"] = fusion.mesh().num_vertices();
  state.counters["triangles"] = fusion.mesh().num_triangles();
  state.counters["changed_blocks"] =
      double(changed) / std::max<size_t>(1, frames);
}
BENCHMARK(BM_FusionFrame)
    ->Args({160, 120, 0})
    ->Args({160, 120, 1})
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

void BM_FusionFirstFrame(benchmark::State& state) {
  const Setup s = MakeSetup(int(state.range(0)), int(state.range(1)));
  FusionPerception fusion;
  for (auto _ : state) {
    state.PauseTiming();
    fusion.Reset(s.task);
    state.ResumeTiming();
    benchmark::DoNotOptimize(fusion.OnFrame(s.frame));
  }
}
BENCHMARK(BM_FusionFirstFrame)
    ->Args({160, 120})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

// The fused result of a fixed sequence (the probing path twice, then the
// pose below), as FNV-1a hashes of the merged mesh's vertices, triangles
// and visibility, the observations, the last frame's changed blocks and the
// octree's bytes: a change meant to be a pure speed-up must print the same.
std::uint64_t Fnv(const void* data, size_t bytes, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}
void BM_FusionMeshDigest(benchmark::State& state) {
  const Setup s = MakeSetup(int(state.range(0)), int(state.range(1)));
  for (auto _ : state) {
    FusionPerception fusion;
    fusion.Reset(s.task);
    std::uint64_t blocks = 14695981039346656037ull;
    for (int round = 0; round < 2; ++round) {
      for (const SensorFrame& f : s.frames) {
        fusion.OnFrame(f);
        const auto& c = fusion.last_changed_blocks();
        blocks = Fnv(c.data(), c.size() * sizeof(int), blocks);
      }
    }
    fusion.OnFrame(s.frame);
    const planner::TriangleMesh& m = fusion.mesh();
    const std::uint64_t h0 = 14695981039346656037ull;
    const std::string map = fusion.obstacle_map().BinaryData();
    std::printf(
        "digest %dx%d: %zu vertices %016llx, %zu triangles %016llx, visible "
        "%016llx, observations %016llx, changed blocks %016llx, octree "
        "%016llx\n",
        int(state.range(0)), int(state.range(1)), m.vertices.size(),
        (unsigned long long)Fnv(m.vertices.data(),
                                m.vertices.size() * sizeof(m.vertices[0]), h0),
        m.triangles.size(),
        (unsigned long long)Fnv(m.triangles.data(),
                                m.triangles.size() * sizeof(m.triangles[0]),
                                h0),
        (unsigned long long)Fnv(m.visible.data(),
                                m.visible.size() * sizeof(m.visible[0]), h0),
        (unsigned long long)Fnv(
            fusion.observations().data(),
            fusion.observations().size() * sizeof(std::uint32_t), h0),
        (unsigned long long)blocks,
        (unsigned long long)Fnv(map.data(), map.size(), h0));
  }
}
BENCHMARK(BM_FusionMeshDigest)
    ->Args({160, 120})
    ->Args({640, 480})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// For scale: every valid point of the frame into a fresh 2 cm OcTree by
// insertPointCloud (ray casting, max range 1 m, no filtering).
void BM_OctomapInsertPointCloud2cm(benchmark::State& state) {
  const Setup s = MakeSetup(int(state.range(0)), int(state.range(1)));
  const SensorFrame& f = s.frame;
  octomap::Pointcloud cloud;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      const float d = f.depth[size_t(v) * f.width + u];
      if (std::isnan(d)) continue;
      const Eigen::Vector3d p =
          f.X_WC * Eigen::Vector3d(d * (u + 0.5 - f.cx) / f.fx,
                                   d * (v + 0.5 - f.cy) / f.fy, d);
      cloud.push_back(float(p.x()), float(p.y()), float(p.z()));
    }
  }
  const Eigen::Vector3d o = f.X_WC.translation();
  for (auto _ : state) {
    octomap::OcTree tree(0.02);
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), 1.0);
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = double(cloud.size());
}
BENCHMARK(BM_OctomapInsertPointCloud2cm)
    ->Args({160, 120})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace tendril::perception

BENCHMARK_MAIN();
