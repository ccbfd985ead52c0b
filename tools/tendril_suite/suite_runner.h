#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tendril_plan/plan_runner.h"
#include "tendril_scenes/scene_generator.h"

namespace tendril::tools::suite {

/// What RunSuite plans.
struct SuiteRequest {
  int scenes = 24;         ///< Generated scenes (pairs count twice).
  std::uint64_t seed = 1;  ///< Of the scene generator.
  /// Strategies run on every scene ("nearest", "farthest", "random").
  std::vector<std::string> strategies = {"nearest", "random", "farthest"};
  std::vector<VisibilityMode> visibilities = {VisibilityMode::kTipCamera};
  std::string out_dir = "tendril-suite-out";
  int jobs = 0;          ///< Worker threads; 0: the number of cores.
  bool progress = true;  ///< A progress bar on stderr.
  bool png = true;       ///< Draw each run's PNG.
  bool pairs = false;    ///< Coarse/fine target pairs (scenes/2 pairs).
  std::optional<scenes::ClutterFamily> family;
  std::optional<int> arm_sections;
  /// Overrides PlannerOptions::explore_samples in every plan (0: off).
  std::optional<int> explore_samples;
  /// Only the generated scenes of these names (empty: all), e.g. the
  /// failures of an earlier run; RunSuite throws on a name it did not make.
  std::vector<std::string> only_scenes;
  /// Overrides PlannerOptions::regrasp_strategy in every plan (the second
  /// round of regrasps' strategy, or none; PlanRunRequest's names).
  std::optional<std::string> regrasp_strategy;
  /// Overrides PlannerOptions::explore_bend_in_fits in every plan.
  std::optional<bool> explore_bend_in_fits;
};

/// One plan of one scene and what the suite measured about it.
struct SuiteRun {
  scenes::GeneratedScene scene;
  std::string strategy;
  VisibilityMode visibility = VisibilityMode::kTipCamera;
  std::string status;  ///< force_closure | no_force_closure | failed.
  bool force_closure = false;
  std::string message;  ///< The planner's.
  /// Why it ended without force closure, from the planner's status, message
  /// and Algorithm 2 outcome counts, e.g. "wrench rank short (5/6); no
  /// reachable vertex"; empty on force closure.
  std::string cause;
  int knots = 0;
  int contacts = 0;
  double ms_per_knot = 0.0;
  double plan_s = 0.0;
  double checks_per_knot = 0.0;
  double epsilon = 0.0;
  /// The brute-force check of every knot and every straight-line
  /// interpolation (planner/test/brute_force_path_check.h) passed.
  bool valid = false;
  std::string validity;    ///< What failed, when !valid.
  int judged = 0;          ///< Configurations the brute force judged.
  planner::PlanCost cost;  ///< The planner's CPU time by phase, its hulls.
  std::string result_path, png_path;
};

/// Everything RunSuite did.
struct SuiteReport {
  std::vector<SuiteRun> runs;  ///< In scene, strategy, visibility order.
  int threads = 1;
  double wall_s = 0.0;
};

/// Generates the scenes into out_dir/scenes, plans every (scene, strategy,
/// visibility) on a pool of `jobs` threads (one plan per thread at a time;
/// the planner builds its own FeasibilityChecker per plan and each run has
/// its own tip camera, so nothing is shared but the read-only scenes),
/// writes out_dir/runs/NAME.json and .png per run and out_dir/runs.csv.
///
/// Throws std::invalid_argument on a bad request and std::runtime_error when
/// scenes cannot be generated or files cannot be written.
SuiteReport RunSuite(const SuiteRequest& request);

/// The summary table: success rate per strategy, clutter family, object, arm
/// and resolution with median knots, ms/knot, checks/knot and ε; failures
/// grouped by cause; resolution-pair agreement when there are pairs; ending
/// with the line `suite: force closure X/N (P%), valid V/N`.
std::string FormatReport(const SuiteReport& report);

/// The runs as CSV text, one line per run with a header line.
std::string RunsCsv(const SuiteReport& report);

/// The brute-force check of a plan: every knot within the limits, and every
/// knot and every straight-line interpolation between successive knots (at
/// steps of 1 mm of the path metric) free of obstacle collision, of target
/// penetration beyond the tolerance and of self-collision, judged by
/// planner/test/brute_force_geometry.h with brute_force_path_check.h's
/// sample spacing and slack. Returns "" when the plan passes, else where and
/// what failed; `judged` receives the number of configurations judged.
std::string CheckPlanValidity(const planner::Scene& scene,
                              const planner::PlanResult& result, int* judged);

/// Why a plan ended without force closure: the planner's failure message,
/// or the force-closure shortfall ("no contacts", "wrench rank short (K/6)",
/// "origin outside the wrench hull") and what stopped the sweep ("budget
/// exhausted" when every section spent its move budget, else the most
/// frequent Algorithm 2 pause outcome, e.g. "no reachable vertex"). Empty on
/// force closure.
std::string FailureCause(const planner::Scene& scene,
                         const planner::PlanResult& result);

}  // namespace tendril::tools::suite
