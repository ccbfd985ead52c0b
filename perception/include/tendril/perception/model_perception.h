#pragma once

#include "tendril/perception/perception_plugin.h"

namespace tendril::perception {

/// Options of the `model` plugin; every field has a default.
struct ModelPerceptionOptions {
  /// A vertex is seen when the depth image at its pixel agrees with its own
  /// depth within depth_tolerance + relative_tolerance · depth.
  double depth_tolerance = 0.004;
  double relative_tolerance = 0.01;
  /// Vertices this close to the image border are not judged (the pixel
  /// there may straddle the silhouette).
  int border_pixels = 1;
};

/// The `model` plugin: the target's mesh is known from the scene; a vertex
/// becomes visible once a depth frame shows it — it projects inside the
/// image, in front of the camera, and the depth there is its own (consistent
/// with the model, so nothing hides it). Visibility only grows.
class ModelPerception : public PerceptionPlugin {
 public:
  explicit ModelPerception(const ModelPerceptionOptions& options = {})
      : options_(options) {}

  std::string name() const override { return "model"; }
  void Reset(const planner::Scene& scene) override;
  bool OnFrame(const SensorFrame& frame) override;
  const planner::TriangleMesh& mesh() const override { return mesh_; }
  const std::vector<std::uint32_t>& observations() const override {
    return observations_;
  }

 private:
  ModelPerceptionOptions options_;
  planner::TriangleMesh mesh_;
  std::vector<std::uint32_t> observations_;
};

}  // namespace tendril::perception
