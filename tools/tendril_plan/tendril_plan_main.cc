// tendril-plan: plans a progressive contour-following grasp offline and
// writes RESULT.json / WORLD.obj / a PNG (plan-result.md).
//
// Exit status: 0 force closure, 1 no force closure, 2 bad input or a failed
// plan (the message says why).

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/io/world_export.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/viz/plan_image.h"
#include "tendril_plan/plan_runner.h"

namespace {

constexpr const char* kUsage = R"(usage: tendril-plan SCENE [options]

Plans a whole-arm force-closure grasp of the scene's target (Li and Xiao's
Algorithms 1-3) and reports the paper's metrics.

options:
  --strategy farthest|nearest|random   target vertex strategy (scene default)
  --seed N                             seed of the random strategy
  --visibility all|tip-camera          where vertex visibility comes from
                                       (default: tip-camera when the scene
                                       has a camera block)
  --out RESULT.json                    write the plan (plan-result.md)
  --world WORLD.obj                    write the scene geometry in W
  --png FILE                           draw the grasp from two viewpoints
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

}  // namespace

int main(int argc, char** argv) {
  using tendril::tools::VisibilityMode;
  std::string scene_path, out_path, world_path, png_path;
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
    } else if (arg == "--out" || arg == "--world" || arg == "--png") {
      const char* v = value(arg.c_str());
      if (v == nullptr || *v == '\0') return BadInput(arg + " needs a path");
      (arg == "--out"     ? out_path
       : arg == "--world" ? world_path
                          : png_path) = v;
    } else if (arg == "--quiet") {
      quiet = true;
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

  tendril::planner::Scene scene;
  try {
    scene = tendril::planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  if (scene.target.unknown) {
    return BadInput(scene_path +
                    ": the target is unknown (a task scene); it cannot be "
                    "planned with a model of the target");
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
      tendril::planner::WritePlanResultJson(scene, r, {run.strategy, run.seed},
                                            out_path);
    }
    if (!world_path.empty()) tendril::planner::WriteWorldObj(scene, world_path);
    if (!png_path.empty()) tendril::viz::WritePlanImage(scene, r, png_path);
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
      "seen)\n"
      "  knots %d  planning %.3f ms/knot  total %.4f s  checks/knot "
      "%.1f  path %.3f m  epsilon %.4g  contacts %zu  probing knots %d\n"
      "  force-closure test %.2f ms (in total)  camera simulation "
      "%.2f ms over %d views (not in total)\n",
      scene.name.c_str(), tendril::planner::PlanStatusName(r.status),
      run.strategy.c_str(), static_cast<unsigned long long>(run.seed),
      tendril::tools::VisibilityModeName(run.visibility), run.visible_vertices,
      run.target_vertices, m.knots, m.planning_time_per_knot_ms,
      m.total_planning_time_s, m.avg_collision_checks_per_knot, m.path_length_m,
      m.epsilon, r.contacts.size(), probing, 1e3 * r.force_closure_time_s,
      1e3 * run.camera_time_s, run.camera_observations);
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
