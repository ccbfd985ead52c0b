// Checks recorded arm commands (JSON lines from `tendril-cli echo
// rt/tendril/arm/command`) against a scene, independently of the planner
// and its feasibility engine: dense backbone samples and exact
// point-to-triangle / box / cylinder distances (the test suite's brute
// force). Prints "N passed, M failed" and exits 0 only when every setpoint
// is within the arm's limits, collision-free, and presses into the target no
// deeper than the penetration tolerance (plus the sampling bound).
//
// usage: check_setpoints SCENE COMMANDS.jsonl

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"

int main(int argc, char** argv) {
  using namespace tendril::planner;
  using namespace tendril::planner::brute;
  if (argc != 3) {
    std::fprintf(stderr, "usage: check_setpoints SCENE COMMANDS.jsonl\n");
    return 2;
  }
  Scene scene;
  try {
    scene = LoadScene(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "check_setpoints: %s\n", e.what());
    return 2;
  }
  const BruteMesh target(scene.target.mesh_W);
  std::vector<BruteObstacle> obstacles;
  for (const Obstacle& o : scene.obstacles) obstacles.emplace_back(o);
  // Sampling every 0.5 mm, and the executor's straight-line motion between
  // planner-checked knots: allow the engine's 0.1 mm bound plus 0.5 mm.
  const double slack = 0.6e-3;
  const double tol = scene.contact.penetration_tolerance;

  std::ifstream in(argv[2]);
  std::string line;
  int passed = 0, failed = 0, lines = 0;
  while (std::getline(in, line)) {
    ++lines;
    Configuration C;
    try {
      const auto j = nlohmann::json::parse(line);
      for (const auto& s : j.at("setpoint")) {
        C.push_back({s.at("length"), s.at("curvature"), s.at("phi")});
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "line %d: not a command: %s\n", lines, e.what());
      ++failed;
      continue;
    }
    std::string why;
    bool ok = WithinLimits(scene.arm, C, &why);
    if (ok) {
      const ArmFrames frames = ComputeFrames(scene.arm, C);
      for (int k = 0; k < scene.arm.num_sections() && ok; ++k) {
        const PointGroups g(SampleArc(frames, C, k, 0.0, C[k].length, 5e-4));
        const double w = scene.arm.sections[k].radius;
        if (target.MinDistance(g, 1.0) - w < -tol - slack) {
          ok = false;
          why = "section " + std::to_string(k + 1) + " penetrates the target";
        }
        for (const BruteObstacle& o : obstacles) {
          if (ok && o.MinDistance(g, 1.0) - w < -slack) {
            ok = false;
            why = "section " + std::to_string(k + 1) + " hits an obstacle";
          }
        }
      }
    }
    if (ok) {
      ++passed;
    } else {
      ++failed;
      if (failed <= 5)
        std::fprintf(stderr, "line %d: %s\n", lines, why.c_str());
    }
  }
  std::printf("%d passed, %d failed\n", passed, failed);
  return failed == 0 && passed > 0 ? 0 : 1;
}
