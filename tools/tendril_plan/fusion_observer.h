#pragma once

#include <fcl/geometry/octree/octree.h>

#include <cstdint>
#include <memory>

#include "tendril/perception/depth_noise_model.h"
#include "tendril/perception/fusion_perception.h"
#include "tendril/perception/mesh_offset.h"
#include "tendril/perception/tip_camera_renderer.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::tools {

/// Options of FusionObserver; every field has a default.
struct FusionObserverOptions {
  perception::DepthNoiseOptions noise;  ///< Default: 1 mm + 0.3 %, seed 1.
  /// The plugin's defaults, but no-return pixels clear free space: the
  /// simulated camera gives NaN only where nothing lies in its range.
  perception::FusionPerceptionOptions fusion = [] {
    perception::FusionPerceptionOptions o;
    o.no_return_clears = true;
    return o;
  }();
  /// A changed mesh is handed to the planner when its observed vertices
  /// grew by this fraction (and by at least 50) since the last one handed
  /// over, or when this
  /// many knots have passed since (the planner rebuilds its models of the
  /// whole mesh on each; see docs/perception.md).
  double min_observed_growth = 0.05;
  /// How the fused mesh is grown into the planner's target (observed
  /// surface, unseen frontier beside it); the same rule as tendril-planner.
  perception::MeshMargins margins;
  int max_knots_between_meshes = 20;
};

/// The sensor frame the fusion plugin gets from camera frame `c` (its
/// depth already noised) rendered with intrinsics `k`: its images, `k`, its
/// pose perturbed by `noise`, the arm state C and the stamp.
perception::SensorFrame ToSensorFrame(perception::CameraFrame&& c,
                                      const perception::CameraIntrinsics& k,
                                      perception::DepthNoiseModel* noise,
                                      const planner::Configuration& C,
                                      std::int64_t stamp_ns);

/// A KnotObserver that perceives an unknown target the way the arm would:
/// at each knot it renders the tip camera from the WORLD scene, adds depth
/// (and optional pose) noise, feeds the frame with the arm state to the
/// `fusion` plugin (reset on the TASK scene) and hands the planner the fused
/// partial mesh (visible = observed at least once) when it changed enough
/// (FusionObserverOptions::min_observed_growth), and the
/// fused OctoMap as an fcl::OcTree obstacle when its occupied cells changed.
///
/// The planner sees only the task scene and what fusion made of the frames:
/// nothing of the world's target mesh or its extra obstacles reaches it
/// except through rendered pixels. Time spent here is perception (render
/// and fusion timed apart), never planning time.
class FusionObserver : public planner::KnotObserver {
 public:
  /// Throws std::invalid_argument when `task` is not a task scene (its
  /// target must be unknown), `world` is not a world scene (its target must
  /// have a mesh), their arms differ, or the task has no camera block; and
  /// as TipCameraRenderer and FusionPerception::Reset throw.
  FusionObserver(const planner::Scene& task, const planner::Scene& world,
                 const FusionObserverOptions& options = {});

  void OnKnot(const planner::PlannedKnot& knot,
              planner::TargetUpdate* update) override;

  /// Looks along the way the contracted arm slid in to C0: the arm at C0
  /// with its base moved back along the base's z axis by distance, …, step,
  /// 0 (distance/step + 1 frames). Returns the frames fused.
  int ObserveInsertion(const planner::Configuration& C0, double distance,
                       double step);

  /// The fused mesh: only vertices some triangle uses, visible = observed
  /// (count >= 1). Empty before any frame.
  planner::TriangleMesh FusedMesh() const;
  /// FusedMesh() grown by options.margins: what the planner gets.
  planner::TriangleMesh PlannerMesh() const;
  /// PlannerMesh(), and the mesh counts as handed over (the next OnKnot
  /// sends one only when a later frame changes it).
  planner::TriangleMesh TakeMesh();
  /// The last mesh TakeMesh handed over (what the planner has).
  const planner::TriangleMesh& delivered_mesh() const { return delivered_; }
  /// Per vertex of FusedMesh() (and PlannerMesh()): the observation count.
  std::vector<std::uint32_t> PlannerObservations() const;
  /// The fused obstacle map as an FCL geometry (a copy of the tree, in W).
  std::shared_ptr<fcl::OcTreed> ObstacleGeometry() const;

  const perception::FusionPerception& fusion() const { return fusion_; }
  double render_time_s() const { return render_time_s_; }
  double fusion_time_s() const { return fusion_time_s_; }
  int num_frames() const { return num_frames_; }
  int num_mesh_updates() const { return num_mesh_updates_; }
  int num_map_updates() const { return num_map_updates_; }

 private:
  // Renders, adds noise, fuses one frame; true when the mesh changed.
  bool Observe(const planner::Configuration& C, double insertion);
  // An order-free signature of the occupied leaves of the obstacle map.
  std::uint64_t OccupiedSignature() const;
  // Vertices of the fused mesh with an observation (dead ones included).
  int NumObserved() const;

  // The arm's solid at C0, where the task put it: proven free in the true
  // world (PlannerMesh keeps the unseen frontier out of it). Not the later
  // knots' solids: the planner may press into what it has not seen by up
  // to the tolerance there, so they are not proven free.
  std::vector<perception::FreeBall> free_at_c0_;
  perception::TipCameraRenderer renderer_;
  perception::DepthNoiseModel noise_;
  perception::FusionPerception fusion_;
  FusionObserverOptions options_;
  int observed_at_last_mesh_ = 0;
  planner::TriangleMesh delivered_;
  int knots_since_mesh_ = 0;
  std::uint64_t map_signature_ = 0;
  bool mesh_dirty_ = false;
  std::int64_t stamp_ns_ = 0;
  double render_time_s_ = 0.0;
  double fusion_time_s_ = 0.0;
  int num_frames_ = 0;
  int num_mesh_updates_ = 0;
  int num_map_updates_ = 0;
};

}  // namespace tendril::tools
