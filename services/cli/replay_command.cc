// tendril-cli replay: deterministic lockstep replay of a recorded grasp.

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/io/world_export.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/replay/lockstep_replay.h"
#include "tendril/scene_view/foxglove_scene.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"

namespace tendril::cli {

namespace {

constexpr const char* kReplayUsage = R"(usage:
  tendril-cli replay FILE.mcap --out RESULT.json [--world WORLD.obj]
                     [--plugin fusion|model] [--scene SCENE] [--trace]
                     [--view VIEW.mcap] [--truth WORLD.yaml]
                     [--no-fold-ahead]
      run perception and the planner in one process, in lockstep, on the
      recorded camera frames, camera info and arm state of a grasp (no
      simulator, executor or DDS): each knot is planned on exactly the view
      the live planner recorded with it. Writes RESULT.json (plan-result.md)
      and compares the knots with the recorded ones.
      --plugin   the perception plugin the live service ran (default:
                 fusion for a task scene, whose target is unknown, and
                 model for a world scene)
      --scene    the scene file (default: the one the recorded request names)
      --trace    print, per knot, the view it was planned on
      --view     write the 3D view of the replayed plan, one
                 foxglove.SceneUpdate (JSON) per knot on /tendril/scene
                 at the recorded knot's log time: open it in Foxglove
                 Studio beside the recording
      --truth    with --trace and a task scene: measure each traced fused
                 mesh against the true target of this world scene (the
                 share of observed vertices within 3 mm), to find the
                 knot where the fused surface went wrong
      --no-fold-ahead
                 with a task scene, fold the frames on the planner's
                 thread when a view asks for them, not on a thread of
                 their own ahead of it (the same result, slower; to
                 compare the two)
      exit 0: replayed, knots equal to the recorded ones (within 1e-9) or
      none recorded; 1: they differ; 2: bad input
)";

double Seconds(std::chrono::steady_clock::time_point a,
               std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

int ReplayCommand(int argc, char** argv) {
  std::vector<std::string> positionals;
  std::string out_path, world_path, scene_path, view_path, plugin, truth_path;
  bool trace = false, no_fold_ahead = false;
  services::ArgParser args("tendril-cli replay", kReplayUsage);
  args.Text("--out", &out_path);
  args.Text("--world", &world_path);
  args.Text("--scene", &scene_path);
  args.Choice("--plugin", &plugin, {"model", "fusion"});
  args.Flag("--trace", &trace);
  args.Text("--view", &view_path);
  args.Text("--truth", &truth_path);
  args.Flag("--no-fold-ahead", &no_fold_ahead);
  args.Positionals(&positionals);
  if (auto code = args.ParseOrExitCode(argc, argv, 2)) return *code;
  if (positionals.size() != 1) {
    services::Log("replay needs one FILE.mcap (see --help)");
    return 2;
  }
  if (out_path.empty()) {
    services::Log("replay needs --out RESULT.json (see --help)");
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // Only a trace reads the mesh-block payloads (the live fused mesh).
    const replay::RecordedRun run =
        replay::LoadRecordedRun(positionals[0], {.mesh_block_payloads = trace});
    const auto t1 = std::chrono::steady_clock::now();
    replay::ReplayOptions options;
    options.scene_path = scene_path;
    options.plugin = plugin;
    options.trace = trace;
    options.fold_ahead = !no_fold_ahead;
    planner::Scene truth;
    if (!truth_path.empty()) {
      if (!trace) {
        services::Log(
            "replay: --truth measures the traced meshes; add --trace");
        return 2;
      }
      truth = planner::LoadScene(truth_path);
      if (truth.target.unknown.has_value()) {
        services::Log("replay: --truth " + truth_path +
                      " is a task scene; the true target is in the world "
                      "scene");
        return 2;
      }
      options.true_target_W = &truth.target.mesh_W;
    }
    // The view starts at the first knot, on the scene the replay plans.
    std::unique_ptr<scene_view::SceneMcapWriter> view;
    if (!view_path.empty()) {
      options.on_knot = [&view, &view_path](const planner::Scene& scene,
                                            const planner::PlannedKnot& knot,
                                            const planner::TriangleMesh* mesh,
                                            std::uint64_t log_time) {
        if (!view) {
          view = std::make_unique<scene_view::SceneMcapWriter>(
              view_path, scene, "tendril-cli replay");
        }
        view->Write(knot, mesh, log_time);
      };
    }
    const replay::ReplayResult r = replay::ReplayLockstep(run, options);
    if (view) view->Close();
    const auto t2 = std::chrono::steady_clock::now();
    planner::WritePlanResultJson(r.scene, r.plan, {r.strategy, r.seed},
                                 out_path);
    if (!world_path.empty()) planner::WriteWorldObj(r.scene, world_path);
    const replay::KnotComparison& c = r.comparison;
    std::printf("replay: plan %s, %d knots (%d recorded), strategy %s\n",
                planner::PlanStatusName(r.plan.status), c.replayed, c.recorded,
                r.strategy.c_str());
    if (c.recorded == 0) {
      std::printf("replay: the recording holds no knots to compare with\n");
    } else if (c.equal) {
      std::printf(
          "replay: knots equal to the recorded ones, largest "
          "difference %.3g\n",
          c.max_difference);
    } else {
      std::printf(
          "replay: knots DIFFER from the recorded ones from knot %d "
          "on (largest difference %.3g)\n",
          c.first_different, c.max_difference);
    }
    std::printf(
        "replay: %u of %u recorded depth frames folded in (%u "
        "without their arm state in the recording)\n",
        r.frames_folded, r.frames_recorded, r.frames_without_own_state);
    const double wall = Seconds(t0, t2);
    char split[160];
    if (r.folded_ahead) {
      std::snprintf(split, sizeof split,
                    "on a thread of its own, the planner's thread waiting "
                    "%.3f s of it for frames",
                    r.fusion_wait_s);
    } else {
      std::snprintf(split, sizeof split, "the rest %.3f s",
                    Seconds(t1, t2) - r.fusion_s);
    }
    std::printf(
        "replay: %.3f s wall (reading %.3f s, replay %.3f s: fusing the "
        "frames %.3f s%s%s) for %.3f s recorded: %.1fx real time\n",
        wall, Seconds(t0, t1), Seconds(t1, t2), r.fusion_s,
        r.folded_ahead ? " " : ", ", split, r.recorded_span_s,
        wall > 0.0 ? r.recorded_span_s / wall : 0.0);
    if (view) {
      std::printf("replay: wrote the 3D view of %u knots to %s\n",
                  view->messages(), view_path.c_str());
    }
    for (const std::string& t : r.trace) std::printf("%s\n", t.c_str());
    for (const std::string& u : run.undecodable) {
      std::printf("replay: note: %s\n", u.c_str());
    }
    for (const std::string& p : r.problems) {
      std::printf("replay: problem: %s\n", p.c_str());
    }
    return c.recorded == 0 || c.equal ? 0 : 1;
  } catch (const std::exception& e) {
    services::Log("replay: " + std::string(e.what()));
    return 2;
  }
}

}  // namespace tendril::cli
