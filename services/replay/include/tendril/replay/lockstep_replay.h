#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/replay/recorded_run.h"

namespace tendril::replay {

/// Options of ReplayLockstep; every field has a default.
struct ReplayOptions {
  /// The scene file; empty: the one the recorded request names.
  std::string scene_path;
  /// The perception plugin the live perception service ran; empty: fusion
  /// for a task scene (target unknown), model for a world scene.
  std::string plugin;
  /// Keep a line per knot (the view handed over, the frames folded).
  bool trace = false;
  /// A fused target's frames are folded on a thread of their own, ahead of
  /// the planner, as the live perception service folded them in its own
  /// process; the planner waits only for the frames a view names. The
  /// result is the same either way (the frames, their order and every
  /// hand-over are fixed by the recording); false folds them on the
  /// planner's thread when a view asks for them.
  bool fold_ahead = true;
  /// With trace and a fused target: the true target mesh (a world
  /// scene's), against which each traced fused mesh is measured (observed
  /// vertices within 3 mm, perception::MeasureFusedMeshAccuracy), so that
  /// a trace shows at which knot the fused surface went wrong. Not owned;
  /// nullptr: not measured.
  const planner::TriangleMesh* true_target_W = nullptr;
  /// Called with each replayed knot as it is planned: the scene as planned,
  /// the knot, the partial mesh it
  /// was planned on when that changed since the knot before (else nullptr;
  /// valid during the call) and the recorded knot's log time (ns; past the
  /// recorded knots, the last one's). Empty: not called.
  std::function<void(
      const planner::Scene& scene, const planner::PlannedKnot& knot,
      const planner::TriangleMesh* mesh, std::uint64_t log_time_ns)>
      on_knot;
};

/// How the replayed knots compare with the knots the live planner
/// published.
struct KnotComparison {
  int recorded = 0;  ///< Recorded knots of the plan (C0 included).
  int replayed = 0;  ///< Replayed knots (C0 included).
  /// Largest |difference| of any section value (length, curvature, φ) over
  /// the knots both have; 0 when there are none.
  double max_difference = 0.0;
  /// The first knot that differs by more than the tolerance, or −1.
  int first_different = -1;
  /// Same count and every configuration within the tolerance.
  bool equal = false;
};

/// The outcome of a lockstep replay.
struct ReplayResult {
  planner::Scene scene;  ///< As planned (the request's scene).
  std::string strategy;  ///< The strategy's name.
  std::uint64_t seed = 0;
  planner::PlanResult plan;
  KnotComparison comparison;
  std::uint32_t frames_folded = 0;  ///< Depth frames folded in.
  std::uint32_t frames_recorded = 0;
  /// Frames folded whose arm state the recording lacks (no state within
  /// FrameFeed's tolerance of their stamp, though the live service, which
  /// folds a frame only with one, had it): their pose came from the
  /// nearest recorded state, which may not be the live one.
  std::uint32_t frames_without_own_state = 0;
  /// Wall time spent folding the depth frames (the perception plugin, and
  /// for a fused target each frame's mesh-block delta), s.
  double fusion_s = 0.0;
  /// The frames were folded ahead, on a thread of their own
  /// (ReplayOptions::fold_ahead with a fused target).
  bool folded_ahead = false;
  /// With folded_ahead: the planner's wall time waiting for frames a view
  /// named that were not folded yet, s.
  double fusion_wait_s = 0.0;
  /// Log time from the request to the last recorded knot, s.
  double recorded_span_s = 0.0;
  /// Why the replay may not match the live run (frames the recording
  /// lacks, knots beyond the recording); empty when none.
  std::vector<std::string> problems;
  /// With ReplayOptions::trace: per knot, the view it was planned on.
  std::vector<std::string> trace;
};

/// Runs perception and the planner in one process, in lockstep, on a
/// recorded grasp: the plugin folds the recorded depth frames (with camera
/// info and the arm state of each frame's stamp, through the perception
/// service's FrameFeed), and before each knot the planner service's
/// PlanSession is handed exactly the view the live planner planned that
/// knot on (the recorded KnotView: the newest frame and the count of frames
/// behind it). The executor is taken to reach every knot at once. Frames
/// the live service folded are told apart from those it never took by the
/// recorded partial mesh messages (each names its newest frame and frame
/// count). A task scene (target unknown) is planned as the live planner
/// planned it, from the fused mesh: the fusion plugin's changed blocks go
/// through the same MeshBlockAssembler (those of all the frames up to a
/// view at once: each block as it was then), the first mesh is knot
/// 0's view, and before each knot the obstacle map its recorded view names
/// (the map as it was after the frame of its stamp) is handed over too.
/// Each knot's view is checked against the recorded one (a problem when
/// they differ). Deterministic: the same recording gives the same plan.
/// Throws ReplayError when the scene does not load, the plugin is unknown
/// or does not fit the scene, or a task scene's recording names no first
/// fused mesh.
ReplayResult ReplayLockstep(const RecordedRun& run,
                            const ReplayOptions& options = {});

/// Compares replayed knots with the recorded ones: same count, and every
/// section value within `tolerance`.
KnotComparison CompareKnots(
    const std::vector<Logged<msg::KnotConfiguration>>& recorded,
    const std::vector<planner::PlannedKnot>& replayed, double tolerance = 1e-9);

}  // namespace tendril::replay
