// How deep arm commands press into a scene's target: for every setpoint of
// COMMANDS.jsonl (check_setpoints' input, e.g. from plan_setpoints.py), the
// deepest press of each section into the target (its radius minus the
// backbone's exact distance to the target's triangles, 0.5 mm samples), and
// a summary: setpoints pressing deeper than the scene's penetration
// tolerance, the deepest press, and where. A measuring aid for
// docs/perception.md, not a test.
//
// usage: penetration_report SCENE COMMANDS.jsonl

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
    std::fprintf(stderr, "usage: penetration_report SCENE COMMANDS.jsonl\n");
    return 2;
  }
  Scene scene;
  try {
    scene = LoadScene(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penetration_report: %s\n", e.what());
    return 2;
  }
  if (scene.target.mesh_W.triangles.empty()) {
    std::fprintf(stderr, "penetration_report: %s has no target mesh\n",
                 argv[1]);
    return 2;
  }
  const BruteMesh target(scene.target.mesh_W);
  const double tol = scene.contact.penetration_tolerance;
  std::ifstream in(argv[2]);
  if (!in) {
    std::fprintf(stderr, "penetration_report: cannot open %s\n", argv[2]);
    return 2;
  }
  std::string line;
  int lines = 0, over = 0;
  double deepest = 0.0;
  Eigen::Vector3d deepest_at = Eigen::Vector3d::Zero();
  int deepest_line = 0, deepest_section = 0;
  while (std::getline(in, line)) {
    ++lines;
    Configuration C;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      for (const auto& s : j.at("setpoint")) {
        C.push_back({s.at("length"), s.at("curvature"), s.at("phi")});
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "line %d: not a command: %s\n", lines, e.what());
      return 2;
    }
    if (static_cast<int>(C.size()) != scene.arm.num_sections()) {
      std::fprintf(stderr, "line %d: %zu sections, the arm has %d\n", lines,
                   C.size(), scene.arm.num_sections());
      return 2;
    }
    const ArmFrames frames = ComputeFrames(scene.arm, C);
    double press_here = 0.0;
    for (int k = 0; k < scene.arm.num_sections(); ++k) {
      const double w = scene.arm.sections[k].radius;
      const PointGroups g(SampleArc(frames, C, k, 0.0, C[k].length, 5e-4));
      if (target.MinDistance(g, w) >= w) continue;  // Not touching.
      for (const Eigen::Vector3d& p : g.points) {
        const double press = w - target.Distance(p);
        press_here = std::max(press_here, press);
        if (press > deepest) {
          deepest = press;
          deepest_at = p;
          deepest_line = lines;
          deepest_section = k + 1;
        }
      }
    }
    over += press_here > tol;
  }
  std::printf(
      "%d setpoints, %d press deeper than the tolerance (%.2f mm); deepest "
      "%.2f mm (line %d, section %d, backbone at %.4f %.4f %.4f)\n",
      lines, over, 1e3 * tol, 1e3 * deepest, deepest_line, deepest_section,
      deepest_at.x(), deepest_at.y(), deepest_at.z());
  return 0;
}
