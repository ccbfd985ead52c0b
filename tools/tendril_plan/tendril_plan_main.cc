// tendril-plan: plans a progressive contour-following grasp offline and
// writes RESULT.json / WORLD.obj / a PNG (plan-result.md).
//
// Exit status: 0 force closure, 1 no force closure, 2 bad input or a failed
// plan (the message says why).

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/io/world_export.h"
#include "tendril/perception/fused_mesh_ply.h"
#include "tendril/perception/mesh_offset.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/scene_view/foxglove_scene.h"
#include "tendril/viz/plan_image.h"
#include "tendril_plan/plan_runner.h"

namespace {

constexpr const char* kUsage = R"(usage: tendril-plan SCENE [options]
       tendril-plan TASK.yaml --simulate WORLD.yaml [options]

Plans a whole-arm force-closure grasp of the scene's target (Li and Xiao's
Algorithms 1-3) and reports the paper's metrics. With --simulate the target
is unknown (TASK is a task scene): the tip camera is simulated from the
WORLD scene with depth noise, fused into a partial mesh and an obstacle map
(the fusion perception plugin), and the planner plans from those alone.

options:
  --strategy farthest|nearest|random   target vertex strategy (scene default)
  --seed N                             seed of the random strategy
  --visibility all|tip-camera          where vertex visibility comes from
                                       (default: tip-camera when the scene
                                       has a camera block)
  --simulate WORLD.yaml                simulate the camera from this world
                                       scene and plan from the fused mesh
  --depth-noise A,B                    with --simulate: depth sigma A metres
                                       + B times the depth (0.001,0.003)
  --noise-seed N                       with --simulate: seed of the noise
  --slide-in D,STEP                    with --simulate: the camera sees the
                                       arm slide in over at least D metres
                                       (longer while the tip starts within
                                       6 cm of the region), one frame every
                                       STEP metres (0.3,0.01; 0,0: none)
  --margins S,F                        with --simulate: the planner's mesh
                                       is the fused one grown by S metres
                                       on observed vertices and F on the
                                       unseen frontier (0.002,0.004)
  --frontier-radius R                  with --simulate: only frontier
                                       vertices within R metres of an
                                       observed one get F (0.006; inf:
                                       every frontier vertex)
  --observed-border R                  with --simulate: observed vertices
                                       within R metres of a frontier vertex
                                       that gets F get F too (0.006; 0:
                                       none)
  --no-return-clears on|off            with --simulate: pixels with no
                                       return clear free space along their
                                       rays (on; docs/perception.md)
  --tsdf-behind V                      with --simulate: a target pixel
                                       updates voxels up to V voxels behind
                                       its surface (1.5; up to 3, the
                                       truncation; docs/perception.md)
  --full-rebuilds                      with --simulate: rebuild the whole
                                       checker on each new mesh (default:
                                       only the hierarchy cells that changed)
  --mesh-out PARTIAL.ply               with --simulate: write the fused mesh
                                       (vertex property `observations`)
  --out RESULT.json                    write the plan (plan-result.md)
  --world WORLD.obj                    write the scene geometry in W
  --png FILE                           draw the grasp from two viewpoints
                                       (--simulate: the fused mesh, observed
                                       and unseen, beside the true world)
  --mcap VIEW.mcap                     write the 3D view for Foxglove: one
                                       foxglove.SceneUpdate (JSON) per knot
                                       on /tendril/scene, knot k at k x 0.1
                                       s; the first also draws the
                                       obstacles and the target's mesh as
                                       the plan ended (seen and unseen;
                                       --simulate: the fused mesh)
  --explore-samples N                  samples of the exploring phase, the
                                       last resort of an open grasp (40000;
                                       0: off)
  --regrasp-strategy S                 the second round of regrasps'
                                       strategy, when every plane swept
                                       with --strategy's leaves the grasp
                                       open: farthest (default), nearest,
                                       random, or none (no second round)
  --no-bend-in-fits                    an exploring tree left open does not
                                       grow on around the bend-in fits
  --quiet                              no progress on stderr
  -h, --help                           this text

exit status: 0 force closure, 1 no force closure, 2 bad input or failure
)";

int BadInput(const std::string& what) {
  std::fprintf(stderr, "tendril-plan: %s\n", what.c_str());
  return 2;
}

bool ParseSeed(const char* text, std::uint64_t* seed) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *seed = v;
  return true;
}

// "A,B": two non-negative finite numbers.
bool ParseNoise(const char* text, double* a, double* b) {
  if (text == nullptr) return false;
  char* end = nullptr;
  errno = 0;
  *a = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != ',') return false;
  const char* second = end + 1;
  *b = std::strtod(second, &end);
  if (errno != 0 || end == second || *end != '\0') return false;
  return std::isfinite(*a) && std::isfinite(*b) && *a >= 0 && *b >= 0;
}

}  // namespace

int main(int argc, char** argv) {
  using tendril::tools::VisibilityMode;
  std::string scene_path, out_path, world_path, png_path, simulate_path,
      mesh_out_path, mcap_path;
  bool have_noise = false, have_noise_seed = false, have_margins = false;
  tendril::perception::MeshMargins margins;
  double noise_a = 0.001, noise_b = 0.003;
  std::uint64_t noise_seed = 1;
  tendril::tools::PlanRunRequest request;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) return nullptr;
      (void)name;
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--strategy") {
      const char* v = value("--strategy");
      if (v == nullptr) return BadInput("--strategy needs a value");
      request.strategy = v;
    } else if (arg == "--seed") {
      std::uint64_t seed = 0;
      if (!ParseSeed(value("--seed"), &seed)) {
        return BadInput("--seed needs a non-negative integer");
      }
      request.seed = seed;
    } else if (arg == "--visibility") {
      const char* v = value("--visibility");
      if (v != nullptr && std::strcmp(v, "all") == 0) {
        request.visibility = VisibilityMode::kAll;
      } else if (v != nullptr && std::strcmp(v, "tip-camera") == 0) {
        request.visibility = VisibilityMode::kTipCamera;
      } else {
        return BadInput("--visibility takes all or tip-camera");
      }
    } else if (arg == "--out" || arg == "--world" || arg == "--png" ||
               arg == "--simulate" || arg == "--mesh-out" || arg == "--mcap") {
      const char* v = value(arg.c_str());
      if (v == nullptr || *v == '\0') return BadInput(arg + " needs a path");
      (arg == "--out"        ? out_path
       : arg == "--world"    ? world_path
       : arg == "--png"      ? png_path
       : arg == "--simulate" ? simulate_path
       : arg == "--mcap"     ? mcap_path
                             : mesh_out_path) = v;
    } else if (arg == "--depth-noise") {
      if (!ParseNoise(value("--depth-noise"), &noise_a, &noise_b)) {
        return BadInput(
            "--depth-noise needs A,B: two non-negative numbers (metres, "
            "fraction of the depth)");
      }
      have_noise = true;
    } else if (arg == "--slide-in") {
      double d = -1.0, step = -1.0;
      if (!ParseNoise(value("--slide-in"), &d, &step) || d > 2.0 ||
          (d > 0.0) != (step > 0.0) || step > 0.5) {
        return BadInput(
            "--slide-in needs D,STEP: a distance in [0, 2] and a step in "
            "(0, 0.5] metres, or 0,0 for none");
      }
      request.insertion_distance = d;
      request.insertion_step = step;
      have_margins = true;
    } else if (arg == "--margins") {
      if (!ParseNoise(value("--margins"), &margins.surface,
                      &margins.frontier) ||
          margins.surface > 0.05 || margins.frontier > 0.05) {
        return BadInput(
            "--margins needs S,F: two numbers in [0, 0.05] (metres: observed "
            "surface, unseen frontier)");
      }
      have_margins = true;
    } else if (arg == "--frontier-radius") {
      const char* v = value(arg.c_str());
      char* end = nullptr;
      margins.frontier_radius = v ? std::strtod(v, &end) : -1.0;
      if (v == nullptr || end == v || *end != '\0' ||
          std::isnan(margins.frontier_radius) ||
          margins.frontier_radius < 0.0) {
        return BadInput("--frontier-radius needs metres >= 0 (or inf)");
      }
      have_margins = true;
    } else if (arg == "--observed-border") {
      const char* v = value(arg.c_str());
      char* end = nullptr;
      margins.observed_border = v ? std::strtod(v, &end) : -1.0;
      if (v == nullptr || end == v || *end != '\0' ||
          !std::isfinite(margins.observed_border) ||
          margins.observed_border < 0.0) {
        return BadInput("--observed-border needs finite metres >= 0");
      }
      have_margins = true;
    } else if (arg == "--noise-seed") {
      if (!ParseSeed(value("--noise-seed"), &noise_seed)) {
        return BadInput("--noise-seed needs a non-negative integer");
      }
      have_noise_seed = true;
    } else if (arg == "--explore-samples") {
      std::uint64_t n = 0;
      if (!ParseSeed(value("--explore-samples"), &n) || n > 10000000) {
        return BadInput(
            "--explore-samples needs an integer in 0..10000000 (0: off)");
      }
      request.explore_samples = static_cast<int>(n);
    } else if (arg == "--regrasp-strategy") {
      const char* v = value("--regrasp-strategy");
      if (v == nullptr) return BadInput("--regrasp-strategy needs a value");
      request.regrasp_strategy = v;  // RunPlan refuses an unknown name.
    } else if (arg == "--no-bend-in-fits") {
      request.explore_bend_in_fits = false;
    } else if (arg == "--quiet") {
      quiet = true;
    } else if (arg == "--full-rebuilds") {
      request.full_rebuilds = true;
    } else if (arg == "--no-return-clears") {
      const char* v = value(arg.c_str());
      const std::string on = v ? v : "";
      if (on != "on" && on != "off") {
        return BadInput("--no-return-clears needs on or off");
      }
      request.fusion.fusion.no_return_clears = on == "on";
      have_margins = true;
    } else if (arg == "--tsdf-behind") {
      const char* v = value(arg.c_str());
      char* end = nullptr;
      const double behind = v ? std::strtod(v, &end) : -1.0;
      auto& tsdf = request.fusion.fusion.tsdf;
      if (v == nullptr || end == v || *end != '\0' || !(behind > 0.0) ||
          !(behind <= tsdf.truncation_voxels)) {
        return BadInput("--tsdf-behind needs voxels in (0, 3]");
      }
      tsdf.behind_voxels = behind;
      have_margins = true;
    } else if (!arg.empty() && arg[0] == '-') {
      return BadInput("unknown option " + arg + " (see --help)");
    } else if (scene_path.empty()) {
      scene_path = arg;
    } else {
      return BadInput("more than one scene given: " + scene_path + ", " + arg);
    }
  }
  if (scene_path.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  request.progress = !quiet;

  const bool simulate = !simulate_path.empty();
  if (!simulate && (!mesh_out_path.empty() || have_noise || have_noise_seed ||
                    have_margins || request.full_rebuilds)) {
    return BadInput(
        "--mesh-out, --depth-noise, --noise-seed, --slide-in, --margins, "
        "--frontier-radius, --observed-border, --no-return-clears, "
        "--tsdf-behind and --full-rebuilds need "
        "--simulate WORLD");
  }
  if (simulate && request.visibility) {
    return BadInput(
        "--visibility does not apply with --simulate (visibility is what "
        "fusion observed)");
  }

  tendril::planner::Scene scene, world;
  try {
    scene = tendril::planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  if (simulate) {
    try {
      world = tendril::planner::LoadScene(simulate_path);
    } catch (const std::exception& e) {
      return BadInput(std::string("--simulate: ") + e.what());
    }
    if (!scene.target.unknown) {
      return BadInput(scene_path +
                      ": --simulate needs a task scene as TASK (its target "
                      "unknown), but this one's target has a mesh (a world "
                      "scene?)");
    }
    if (world.target.unknown) {
      return BadInput(simulate_path +
                      ": --simulate needs a world scene (its target with a "
                      "mesh), but this one's target is unknown (a task "
                      "scene?)");
    }
    request.world = &world;
    request.fusion.noise.depth_sigma = noise_a;
    request.fusion.noise.depth_sigma_per_metre = noise_b;
    request.fusion.noise.seed = noise_seed;
    request.fusion.margins = margins;
  } else if (scene.target.unknown) {
    return BadInput(scene_path +
                    ": the target is unknown (a task scene); it cannot be "
                    "planned with a model of the target (give the world to "
                    "simulate: --simulate WORLD.yaml)");
  }

  tendril::tools::PlanRun run;
  try {
    run = tendril::tools::RunPlan(scene, request);
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  const tendril::planner::PlanResult& r = run.result;

  // Files first, so that nothing planned is lost if one of them fails.
  int status = 0;
  try {
    if (!out_path.empty()) {
      // A plan from a simulated run is judged against the true world.
      tendril::planner::WritePlanResultJson(simulate ? world : scene, r,
                                            {run.strategy, run.seed}, out_path);
    }
    if (!world_path.empty()) {
      tendril::planner::WriteWorldObj(simulate ? world : scene, world_path);
    }
    if (!png_path.empty()) {
      if (simulate) {
        tendril::viz::WriteFusedPlanImage(world, run.fused_mesh, r, png_path);
      } else {
        tendril::viz::WritePlanImage(scene, r, png_path);
      }
    }
    if (!mcap_path.empty()) {
      // The mesh as the plan ended: the fused one, or the target's with
      // what the camera saw.
      tendril::planner::TriangleMesh mesh =
          simulate ? run.fused_mesh : scene.target.mesh_W;
      if (!simulate && run.visible.size() == mesh.vertices.size()) {
        mesh.visible = run.visible;
      }
      tendril::scene_view::SceneMcapWriter view(mcap_path, scene,
                                                "tendril-plan");
      for (std::size_t k = 0; k < r.knots.size(); ++k) {
        view.Write(r.knots[k], k == 0 ? &mesh : nullptr,
                   static_cast<std::uint64_t>(k) * 100'000'000u);
      }
      view.Close();
    }
    if (!mesh_out_path.empty()) {
      tendril::perception::WriteFusedMeshPly(
          run.fused_mesh, run.fused_observations, mesh_out_path);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tendril-plan: %s\n", e.what());
    status = 2;
  }

  const auto& m = r.metrics;
  int probing = 0;
  for (const auto& knot : r.knots) probing += knot.probing ? 1 : 0;
  std::fprintf(
      stderr,
      "%s: %s  strategy %s seed %llu  visibility %s (%d/%d vertices "
      "seen, %d felt%s)\n"
      "  knots %d  planning %.3f ms/knot  total %.4f s  checks/knot "
      "%.1f  path %.3f m  epsilon %.4g  contacts %zu  probing knots %d\n"
      "  final force-closure test %.2f ms (in total)  camera simulation "
      "%.2f ms over %d views (not in total)\n"
      "  attempts %d (the last swept %s)%s%s\n",
      scene.name.c_str(), tendril::planner::PlanStatusName(r.status),
      run.strategy.c_str(), static_cast<unsigned long long>(run.seed),
      tendril::tools::VisibilityModeName(run.visibility), run.visible_vertices,
      run.target_vertices, r.felt_vertices,
      r.relied_on_touch ? ", relied on" : "", m.knots,
      m.planning_time_per_knot_ms, m.total_planning_time_s,
      m.avg_collision_checks_per_knot, m.path_length_m, m.epsilon,
      r.contacts.size(), probing, 1e3 * r.force_closure_time_s,
      1e3 * run.camera_time_s, run.camera_observations, r.attempts,
      tendril::planner::VertexStrategyName(r.last_sweep_strategy),
      r.returned_to_attempt > 0
          ? (", then back to attempt " + std::to_string(r.returned_to_attempt))
                .c_str()
          : "",
      r.back_out_knots > 0 ? ("; " + std::to_string(r.back_out_knots) +
                              " knots retraced through a grown target")
                                 .c_str()
                           : "");
  {
    // Where the planner's CPU time went (PlanCost).
    const auto& c = r.cost;
    std::fprintf(
        stderr,
        "  planner CPU ms: prepare %.1f turn %.1f sweep %.1f squeeze "
        "%.1f tighten %.1f close-gap %.1f approach-fit %.1f conform "
        "%.1f explore %.1f regrasp %.1f final %.1f; force closure "
        "%lld tests (%lld stored), %lld hulls %.1f ms; camera/observer "
        "%.1f\n",
        1e3 * c.prepare_s, 1e3 * c.turn_s, 1e3 * c.sweep_s, 1e3 * c.squeeze_s,
        1e3 * c.tighten_s, 1e3 * c.close_gap_s, 1e3 * c.approach_fit_s,
        1e3 * c.conform_s, 1e3 * c.explore_s, 1e3 * c.regrasp_s,
        1e3 * c.final_s, static_cast<long long>(c.force_closure_tests),
        static_cast<long long>(c.force_closure_cached),
        static_cast<long long>(c.hulls), 1e3 * c.hull_cpu_s,
        1e3 * c.observer_s);
  }
  if (simulate) {
    const int frames = std::max(1, run.camera_observations);
    std::fprintf(stderr,
                 "  fusion: %d frames, render %.2f ms/frame, fusion %.2f "
                 "ms/frame (not in planning); %d mesh and %d map updates to "
                 "the planner; %zu occupied map cells\n",
                 run.camera_observations, 1e3 * run.render_time_s / frames,
                 1e3 * run.fusion_time_s / frames, run.mesh_updates,
                 run.map_updates, run.occupied_cells_W.size());
    // Issue 9's accuracy: observed vertices within 3 mm of the true target.
    const auto& a = run.fused_accuracy;
    const auto& l = run.fused_accuracy_live;
    std::fprintf(stderr,
                 "  fused accuracy: %d observed vertices, %.2f %% within 3 mm "
                 "of the true target (median %.2f mm, p95 %.2f mm); live "
                 "%d, %.2f %%\n",
                 a.observed, 100.0 * a.fraction(), 1e3 * a.median_m,
                 1e3 * a.p95_m, l.observed, 100.0 * l.fraction());
    // The planner's rebuilds on those meshes, and the knots between them.
    const double rest_s = m.total_planning_time_s - r.target_rebuild_time_s;
    std::fprintf(stderr,
                 "  target rebuilds: %d, %.3f s (%.3f s CPU) of the planning "
                 "total; without them %.3f ms/knot; hierarchy cells kept "
                 "%lld of %lld\n",
                 r.target_rebuilds, r.target_rebuild_time_s,
                 r.target_rebuild_cpu_s,
                 m.knots > 0 ? 1e3 * rest_s / m.knots : 0.0,
                 static_cast<long long>(r.target_cells_kept),
                 static_cast<long long>(r.target_cells));
  }
  if (m.knots > 0) {
    // The knots' own times (the planner's work, target updates included;
    // not the observer's camera simulation and fusion): a few long searches
    // can hold most of the total, so the median beside the mean.
    std::vector<double> ms;
    int slowest = 0;
    for (size_t k = 1; k < r.knots.size(); ++k) {
      ms.push_back(1e3 * r.knots[k].planning_time_s);
      if (r.knots[k].planning_time_s > r.knots[slowest].planning_time_s) {
        slowest = static_cast<int>(k);
      }
    }
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double p90 =
        sorted[std::min(sorted.size() - 1, size_t(0.9 * (sorted.size() - 1)))];
    double over_s = 0.0;
    int over = 0;
    for (double v : ms) {
      if (v > 100.0) over_s += 1e-3 * v, ++over;
    }
    std::fprintf(stderr,
                 "  per knot (planner only, wall): median %.3f ms, p90 %.3f "
                 "ms, slowest %.1f ms (knot %d, %lld checks); %d knots over "
                 "100 ms hold %.3f s",
                 median, p90, 1e3 * r.knots[slowest].planning_time_s, slowest,
                 static_cast<long long>(r.knots[slowest].collision_checks),
                 over, over_s);
    if (simulate) {
      std::fprintf(stderr, "; camera simulation + fusion %.3f ms/knot",
                   1e3 * run.camera_time_s / m.knots);
    }
    std::fprintf(stderr, "\n");
  }
  // Why sections moved or paused: the attempts of Algorithm 2 by outcome.
  std::string outcomes;
  for (size_t o = 0; o < r.outcome_counts.size(); ++o) {
    if (r.outcome_counts[o] == 0) continue;
    outcomes += "  " +
                std::string(tendril::planner::KnotOutcomeName(
                    static_cast<tendril::planner::KnotOutcome>(o))) +
                " " + std::to_string(r.outcome_counts[o]);
  }
  if (!outcomes.empty())
    std::fprintf(stderr, "  attempts:%s\n", outcomes.c_str());
  if (!r.message.empty()) std::fprintf(stderr, "  %s\n", r.message.c_str());
  if (status != 0) return status;
  switch (r.status) {
    case tendril::planner::PlanResult::Status::kForceClosure:
      return 0;
    case tendril::planner::PlanResult::Status::kNoForceClosure:
      return 1;
    case tendril::planner::PlanResult::Status::kFailed:
      return 2;
  }
  return 2;
}
