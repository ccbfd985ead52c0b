#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "tendril/perception/fusion/arm_self_filter.h"
#include "tendril/perception/fusion/depth_view.h"
#include "tendril/perception/fusion/incremental_mesher.h"
#include "tendril/perception/fusion/known_obstacle_filter.h"
#include "tendril/perception/fusion/obstacle_map.h"
#include "tendril/perception/fusion/target_segmenter.h"
#include "tendril/perception/fusion/tsdf_volume.h"
#include "tendril/perception/perception_plugin.h"

namespace tendril::perception {

/// The pinhole camera of a sensor frame: its size, intrinsics and pose.
fusion::PinholeCamera CameraOf(const SensorFrame& frame);

/// Options of the `fusion` plugin; every field has a default.
struct FusionPerceptionOptions {
  fusion::SelfFilterOptions self_filter;
  fusion::TsdfOptions tsdf;
  fusion::MesherOptions mesher;
  fusion::ObstacleMapOptions obstacles;
  /// Weight target pixels by the cosine of the angle between the ray and the
  /// surface normal (PCL integral-image normals), floored at this value;
  /// <= 0 turns normals off (every target pixel weighs 1).
  double min_incidence_weight = 0.2;
  /// For a scene whose target has a mesh (a world scene), the region is the
  /// mesh's bounding box grown by this margin on every side.
  double known_target_margin = 0.01;
  /// Clutter points within this distance of one of the scene's obstacles
  /// (the task scene's known fixtures) are explained by it and stay out of
  /// the obstacle map, which then holds only unmodelled clutter
  /// (KnownObstacleFilter); with 0 only points on or inside them stay out.
  /// 1 cm is about 4 sigma of the depth noise at 0.5 m (1 mm + 0.3 %).
  double known_obstacle_margin = 0.01;
  /// A pixel with no return (NaN depth) of a scene whose camera block gives
  /// the sensor's range saw nothing in [range_min, range_max]: it clears
  /// the region's voxels along its ray as a clutter pixel at range_max
  /// would. NaN also means "nearer than range_min", which would clear
  /// what hides behind the near surface, so a frame's no-return pixels
  /// clear only when its whole near frustum (depth up to range_min + a
  /// voxel) is proven free — every sample in the region in a voxel seen
  /// empty, every one outside it neither near a known obstacle nor in an
  /// occupied cell of the obstacle map — and a pixel whose ray meets the
  /// padded arm never does. Only for a sensor whose sole dropouts are out
  /// of range (the simulated tip camera; tendril-plan --simulate turns it
  /// on); off (the default): NaN is no measurement and clears nothing.
  bool no_return_clears = false;
};

/// The `fusion` plugin: the target is unknown but for its region (and maybe
/// colour). Each frame is self-filtered (the arm's pixels removed),
/// segmented, fused into a TSDF over the region and meshed incrementally;
/// the remaining clutter, but for what the scene's known obstacles explain,
/// goes into an OctoMap. mesh() is the merged partial
/// mesh: unseen space counts as inside, so it is closed, and its vertices
/// on the unseen frontier have 0 observations and are not visible.
///
/// Depth follows the SensorFrame convention: NaN is "no measurement" and is
/// skipped; ±inf, zero or negative depth makes the frame malformed.
class FusionPerception : public PerceptionPlugin {
 public:
  explicit FusionPerception(const FusionPerceptionOptions& options = {});
  ~FusionPerception() override;

  std::string name() const override { return "fusion"; }
  /// Takes the region (and colour) from the scene's unknown target, or from
  /// the bounds of its mesh (a world scene; the colour range is then centred
  /// on the target's render colour). Throws std::invalid_argument when the
  /// region has zero or negative size or the scene has no target at all,
  /// leaving the plugin as it was.
  void Reset(const planner::Scene& scene) override;
  /// Throws std::invalid_argument (state unchanged) when the frame is
  /// malformed: sizes, intrinsics that do not fit the image (focal lengths,
  /// principal point outside it), a pose or arm state that is not finite or
  /// does not fit the arm, infinite or non-positive depth, no colour image
  /// while the segmenter decides by colour (uses_color); std::logic_error
  /// before Reset.
  bool OnFrame(const SensorFrame& frame) override;
  const planner::TriangleMesh& mesh() const override;
  const std::vector<std::uint32_t>& observations() const override;
  /// True when the segmenter decides by colour (a task scene's colour
  /// range, or a world scene's target colour).
  bool uses_color() const override;

  /// Replaces the segmenter (the default is RegionColorSegmenter); kept
  /// across Reset only until the next Reset.
  void SetSegmenter(std::unique_ptr<fusion::TargetSegmenter> segmenter);

  /// The pieces, for publishing and tests (valid after Reset).
  const fusion::TsdfVolume& tsdf() const { return *tsdf_; }
  const fusion::IncrementalMesher& mesher() const { return *mesher_; }
  const fusion::ObstacleMap& obstacle_map() const { return *obstacles_; }
  /// Mesh blocks changed by the last frame (for per-block deltas).
  const std::vector<int>& last_changed_blocks() const {
    return last_changed_blocks_;
  }
  /// Per-pixel labels of the last accepted frame.
  const std::vector<fusion::PixelLabel>& last_labels() const {
    return last_labels_;
  }
  const FusionPerceptionOptions& options() const { return options_; }
  /// Frames since Reset whose no-return pixels cleared free space
  /// (FusionPerceptionOptions::no_return_clears).
  int no_return_frames() const { return no_return_frames_; }

 private:
  FusionPerceptionOptions options_;
  std::optional<planner::ArmModel> arm_;
  std::unique_ptr<fusion::ArmSelfFilter> self_filter_;
  std::unique_ptr<fusion::TargetSegmenter> segmenter_;
  std::unique_ptr<fusion::TsdfVolume> tsdf_;
  std::unique_ptr<fusion::IncrementalMesher> mesher_;
  std::unique_ptr<fusion::ObstacleMap> obstacles_;
  std::unique_ptr<fusion::KnownObstacleFilter> known_obstacles_;
  std::vector<int> last_changed_blocks_;
  std::vector<fusion::PixelLabel> last_labels_;
  // The sensor's range from the scene's camera block (no_return_clears);
  // range_max_ <= 0 when the scene has none.
  double range_min_ = 0.0, range_max_ = 0.0;
  // Frames whose no-return pixels cleared (no_return_clears).
  int no_return_frames_ = 0;
  // True when every sample of the camera's near frustum (depth up to
  // range_min_ + a voxel) is proven free (FusionPerceptionOptions::
  // no_return_clears).
  bool NearFrustumFree(const fusion::PinholeCamera& cam) const;
  planner::TriangleMesh empty_mesh_;
  std::vector<std::uint32_t> empty_observations_;
  // Per-frame buffers kept across frames (no allocation, zeroing or page
  // faults per frame): the images, PCL's cloud and normal estimator.
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace tendril::perception
