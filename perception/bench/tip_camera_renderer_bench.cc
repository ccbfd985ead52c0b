// One colour + depth render of teapot_u's tip camera at C0 (the view into
// the cubby), at the scene camera's 160x120 and at 640x480, one thread.

#include <benchmark/benchmark.h>

#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/perception/tip_camera_renderer.h"

namespace tendril::perception {
namespace {

void BM_Render(benchmark::State& state) {
  planner::Scene scene = planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                            "/deploy/scenes/teapot_u.yaml");
  scene.camera.width = static_cast<int>(state.range(0));
  scene.camera.height = static_cast<int>(state.range(1));
  TipCameraRenderer renderer(scene);
  for (auto _ : state) {
    CameraFrame f = renderer.Render(scene.initial);
    benchmark::DoNotOptimize(f.depth.data());
  }
}
BENCHMARK(BM_Render)
    ->Args({160, 120})
    ->Args({640, 480})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tendril::perception

BENCHMARK_MAIN();
