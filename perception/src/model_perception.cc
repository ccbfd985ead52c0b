#include "tendril/perception/model_perception.h"

#include <cmath>

namespace tendril::perception {

void ModelPerception::Reset(const planner::Scene& scene) {
  mesh_ = scene.target.mesh_W;
  if (mesh_.visible.size() != mesh_.vertices.size()) {
    mesh_.visible.assign(mesh_.vertices.size(), 0);
  }
  observations_.assign(mesh_.vertices.size(), 0);
  for (size_t v = 0; v < mesh_.visible.size(); ++v) {
    observations_[v] = mesh_.visible[v] ? 1 : 0;
  }
}

bool ModelPerception::OnFrame(const SensorFrame& f) {
  ValidateFrame(f);
  const Eigen::Isometry3d X_CW = f.X_WC.inverse();
  const int b = options_.border_pixels;
  bool changed = false;
  for (size_t v = 0; v < mesh_.vertices.size(); ++v) {
    const Eigen::Vector3d p_C = X_CW * mesh_.vertices[v];
    if (!(p_C.z() > 0.0)) continue;
    const double u = f.fx * p_C.x() / p_C.z() + f.cx;
    const double w = f.fy * p_C.y() / p_C.z() + f.cy;
    const int col = static_cast<int>(std::floor(u));
    const int row = static_cast<int>(std::floor(w));
    if (col < b || row < b || col >= f.width - b || row >= f.height - b) {
      continue;
    }
    const float d = f.depth[size_t(row) * f.width + col];
    if (!std::isfinite(d)) continue;
    const double tol =
        options_.depth_tolerance + options_.relative_tolerance * p_C.z();
    // Nothing in front of it (the image is not nearer than the vertex) and
    // the surface there is the model's own.
    if (std::abs(double(d) - p_C.z()) > tol) continue;
    ++observations_[v];
    if (!mesh_.visible[v]) {
      mesh_.visible[v] = 1;
      changed = true;
    }
  }
  return changed;
}

}  // namespace tendril::perception
