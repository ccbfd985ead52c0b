// Checks a fused partial mesh (the PLY of `tendril-planner --mesh-out` or
// `tendril-plan --mesh-out`) against the true target of a world scene: the
// issue-9 acceptance counts the observed vertices (observation count >= 1,
// used by a triangle) within 3 mm of the true surface, exact point-triangle
// distances (perception::MeasureFusedMeshAccuracy). Prints the figure and
// exits 0 only when at least MIN of them are within (default 0.95).
//
// usage: check_fused_accuracy WORLD.yaml PARTIAL.ply [MIN]

#include <cstdio>
#include <cstdlib>
#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/perception/fused_mesh_accuracy.h"
#include "tendril/perception/fused_mesh_ply.h"

int main(int argc, char** argv) {
  using namespace tendril;
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr,
                 "usage: check_fused_accuracy WORLD.yaml PARTIAL.ply [MIN]\n");
    return 2;
  }
  double min_fraction = 0.95;
  if (argc == 4) {
    char* end = nullptr;
    min_fraction = std::strtod(argv[3], &end);
    if (end == argv[3] || *end != '\0' || !(min_fraction >= 0.0) ||
        min_fraction > 1.0) {
      std::fprintf(stderr,
                   "check_fused_accuracy: MIN \"%s\" is not in [0, 1]\n",
                   argv[3]);
      return 2;
    }
  }
  try {
    const planner::Scene world = planner::LoadScene(argv[1]);
    if (world.target.unknown.has_value()) {
      std::fprintf(stderr,
                   "check_fused_accuracy: %s is a task scene; the true "
                   "target is in the world scene\n",
                   argv[1]);
      return 2;
    }
    const perception::FusedMeshFile fused =
        perception::ReadFusedMeshPly(argv[2]);
    const perception::FusedMeshAccuracy a =
        perception::MeasureFusedMeshAccuracy(fused.mesh_W, world.target.mesh_W,
                                             0.003, /*live_only=*/true);
    std::printf(
        "observed fused vertices within 3 mm of the true surface: %d of %d "
        "(%.2f %%), median %.2f mm, p95 %.2f mm\n",
        a.within, a.observed, 100.0 * a.fraction(), 1e3 * a.median_m,
        1e3 * a.p95_m);
    if (a.observed == 0) {
      std::fprintf(stderr, "check_fused_accuracy: no observed vertex\n");
      return 1;
    }
    return a.fraction() >= min_fraction ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "check_fused_accuracy: %s\n", e.what());
    return 2;
  }
}
