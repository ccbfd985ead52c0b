#pragma once

// Private to tendril_perception: the Embree scenes of a Tendril scene (the
// static target and obstacles, and the arm at a configuration), shared by
// the per-vertex visibility model and the camera renderer.

#include <embree3/rtcore.h>

#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::perception::internal {

/// Geometry ids in the static scene: the target is 0, obstacle k is k + 1.
constexpr unsigned kTargetGeometry = 0;

/// An Embree device with the static scene of a Tendril scene.
class EmbreeWorld {
 public:
  /// Throws std::runtime_error when Embree fails.
  explicit EmbreeWorld(const planner::Scene& scene);
  ~EmbreeWorld();
  EmbreeWorld(const EmbreeWorld&) = delete;
  EmbreeWorld& operator=(const EmbreeWorld&) = delete;

  RTCDevice device() const { return device_; }
  RTCScene world() const { return world_; }

  /// A new scene holding the arm's solid at C (round linear curves along the
  /// backbone, pieces_per_radian of bending plus one per section); the
  /// caller releases it with rtcReleaseScene.
  RTCScene NewArmScene(const planner::ArmModel& arm,
                       const planner::Configuration& C,
                       double pieces_per_radian) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene world_ = nullptr;
};

}  // namespace tendril::perception::internal
