// tendril-table: reproduces the paper's Table I on a scene (default
// deploy/scenes/teapot_u.yaml): the three strategies, random as the mean over
// seeds, beside the paper's figures.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"
#include "tendril_plan/plan_runner.h"

int main(int argc, char** argv) {
  std::string scene_path = "deploy/scenes/teapot_u.yaml";
  int seeds = 10;
  std::optional<tendril::tools::VisibilityMode> visibility;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::puts(
          "usage: tendril-table [SCENE] [--seeds N] "
          "[--visibility all|tip-camera]\n"
          "Runs farthest, nearest and random (mean over N seeds, default 10)\n"
          "and prints Table I of the paper beside Tendril's figures.");
      return 0;
    } else if (arg == "--seeds" && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
      if (seeds < 1) {
        std::fprintf(stderr, "tendril-table: --seeds needs a positive count\n");
        return 2;
      }
    } else if (arg == "--visibility" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v == "all") {
        visibility = tendril::tools::VisibilityMode::kAll;
      } else if (v == "tip-camera") {
        visibility = tendril::tools::VisibilityMode::kTipCamera;
      } else {
        std::fprintf(stderr,
                     "tendril-table: --visibility takes all or "
                     "tip-camera\n");
        return 2;
      }
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "tendril-table: unknown option %s\n", arg.c_str());
      return 2;
    } else {
      scene_path = arg;
    }
  }
  tendril::planner::Scene scene;
  try {
    scene = tendril::planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tendril-table: %s\n", e.what());
    return 2;
  }

  struct Row {
    const char* name;
    const char* paper;
    double knots = 0, ms_per_knot = 0, total_s = 0, checks = 0, path = 0,
           epsilon = 0, camera_ms = 0;
    int closures = 0, runs = 0;
  };
  std::vector<Row> rows = {
      {"farthest", "50 knots, 26 ms/knot, 1.3 s, 14 checks, 3.1141 m"},
      {"nearest", "210 knots, 12.38 ms/knot, 2.6 s, 6 checks, 2.7962 m"},
      {"random", "160 knots, 13.75 ms/knot, 2.2 s, 7 checks, 2.9849 m"}};
  for (Row& row : rows) {
    const int runs = std::string(row.name) == "random" ? seeds : 1;
    for (int s = 0; s < runs; ++s) {
      tendril::tools::PlanRunRequest request;
      request.strategy = row.name;
      request.seed = static_cast<std::uint64_t>(s + 1);
      request.visibility = visibility;
      tendril::tools::PlanRun run;
      try {
        run = tendril::tools::RunPlan(scene, request);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "tendril-table: %s\n", e.what());
        return 2;
      }
      const auto& m = run.result.metrics;
      row.knots += m.knots;
      row.ms_per_knot += m.planning_time_per_knot_ms;
      row.total_s += m.total_planning_time_s;
      row.checks += m.avg_collision_checks_per_knot;
      row.path += m.path_length_m;
      row.epsilon += m.epsilon;
      row.camera_ms += 1e3 * run.camera_time_s;
      row.closures += run.result.status ==
                      tendril::planner::PlanResult::Status::kForceClosure;
      ++row.runs;
    }
  }
  std::printf("Table I on %s (random: mean of %d seeds; visibility %s)\n",
              scene.name.c_str(), seeds,
              visibility ? tendril::tools::VisibilityModeName(*visibility)
                         : "scene default");
  std::printf("%-9s %7s %9s %9s %8s %8s %8s %7s %9s\n", "strategy", "knots",
              "ms/knot", "total s", "checks", "path m", "epsilon", "closure",
              "camera ms");
  for (const Row& r : rows) {
    const double n = r.runs;
    std::printf("%-9s %7.1f %9.4f %9.4f %8.1f %8.3f %8.4f %4d/%-2d %9.2f\n",
                r.name, r.knots / n, r.ms_per_knot / n, r.total_s / n,
                r.checks / n, r.path / n, r.epsilon / n, r.closures, r.runs,
                r.camera_ms / n);
  }
  std::printf("paper (2.4 GHz Xeon):\n");
  for (const Row& r : rows) std::printf("  %-9s %s\n", r.name, r.paper);
  int failures = 0;
  for (const Row& r : rows) failures += r.runs - r.closures;
  return failures == 0 ? 0 : 1;
}
