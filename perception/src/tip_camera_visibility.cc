#include "tendril/perception/tip_camera_visibility.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "embree_world.h"
#include "tendril/model/kinematics.h"

namespace tendril::perception {

using planner::Configuration;

namespace {

bool Occluded(RTCScene scene, const Eigen::Vector3d& origin,
              const Eigen::Vector3d& dir, double tnear, double tfar) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = float(origin.x());
  ray.org_y = float(origin.y());
  ray.org_z = float(origin.z());
  ray.dir_x = float(dir.x());
  ray.dir_y = float(dir.y());
  ray.dir_z = float(dir.z());
  ray.tnear = float(tnear);
  ray.tfar = float(tfar);
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(scene, &context, &ray);
  return ray.tfar == -std::numeric_limits<float>::infinity();
}

}  // namespace

struct TipCameraVisibility::Impl {
  planner::ArmModel arm;
  planner::CameraParams camera;
  std::vector<Eigen::Vector3d> vertices_W;
  TipCameraVisibilityOptions options;
  double tan_half_y = 0.0;
  double tan_half_x = 0.0;
  std::unique_ptr<internal::EmbreeWorld> embree;
};

TipCameraVisibility::TipCameraVisibility(
    const planner::Scene& scene, const TipCameraVisibilityOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const planner::CameraParams& cam = scene.camera;
  if (!cam.present) {
    throw std::invalid_argument("scene '" + scene.name +
                                "' has no camera block");
  }
  if (cam.width <= 0 || cam.height <= 0 || !(cam.fov_y > 0.0) ||
      !(cam.fov_y < M_PI) || !(cam.range_min >= 0.0) ||
      !(cam.range_max > cam.range_min)) {
    throw std::invalid_argument("camera of scene '" + scene.name +
                                "' has unusable parameters");
  }
  impl_->arm = scene.arm;
  impl_->camera = cam;
  impl_->options = options;
  impl_->vertices_W = scene.target.mesh_W.vertices;
  impl_->tan_half_y = std::tan(0.5 * cam.fov_y);
  impl_->tan_half_x = impl_->tan_half_y * cam.width / cam.height;
  impl_->embree = std::make_unique<internal::EmbreeWorld>(scene);
}

TipCameraVisibility::~TipCameraVisibility() = default;

Eigen::Isometry3d TipCameraVisibility::CameraPose(
    const Configuration& C) const {
  return planner::ComputeFrames(impl_->arm, C).X_WF.back();
}

VisibilityObservation TipCameraVisibility::Observe(
    const Configuration& C, std::vector<std::uint8_t>* visible) const {
  return ObserveWithBase(impl_->arm.X_WBase, C, visible);
}

VisibilityObservation TipCameraVisibility::ObserveWithBase(
    const Eigen::Isometry3d& X_WBase, const Configuration& C,
    std::vector<std::uint8_t>* visible) const {
  const Impl& m = *impl_;
  if (visible == nullptr || visible->size() != m.vertices_W.size()) {
    throw std::invalid_argument(
        "TipCameraVisibility::Observe: visibility flags do not match the "
        "target's vertices");
  }
  planner::ArmModel arm = m.arm;
  arm.X_WBase = X_WBase;
  const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
  const Eigen::Isometry3d X_WC = frames.X_WF.back();
  const Eigen::Isometry3d X_CW = X_WC.inverse();

  // The arm as an occluder: round linear curves along the backbone.
  RTCScene arm_scene =
      m.embree->NewArmScene(arm, C, m.options.arm_pieces_per_radian);

  // The camera looks out of the arm's round tip end. Rays against the arm
  // start beyond it (they would hit the tip itself); rays against the world
  // start at the backbone's end, so that a surface the tip touches or
  // presses into (the planner allows the penetration tolerance) is met
  // inside the tip's ball and hides every vertex, as a covered lens,
  // instead of the ray starting inside the solid and seeing its far side
  // (the fusion renderer does the same; docs/perception.md, "The tip
  // pressed into the target").
  const double tip_radius =
      m.arm.sections.empty() ? 0.0 : m.arm.sections.back().radius;
  const Eigen::Vector3d origin_W = X_WC.translation();
  VisibilityObservation seen;
  for (size_t v = 0; v < m.vertices_W.size(); ++v) {
    const Eigen::Vector3d p_C = X_CW * m.vertices_W[v];
    const double depth = p_C.z();
    if (depth < m.camera.range_min || depth > m.camera.range_max) continue;
    if (std::abs(p_C.x()) > depth * m.tan_half_x ||
        std::abs(p_C.y()) > depth * m.tan_half_y) {
      continue;
    }
    ++seen.in_frustum;
    const Eigen::Vector3d ray_W = m.vertices_W[v] - origin_W;
    const double distance = ray_W.norm();
    const double tfar = distance - m.options.surface_margin;
    const double tnear = 1.001 * tip_radius;
    if (tfar <= tnear) continue;  // Inside the tip's own solid: not seen.
    const Eigen::Vector3d dir = ray_W / distance;
    if (Occluded(m.embree->world(), origin_W, dir, 0.0, tfar)) continue;
    if (Occluded(arm_scene, origin_W, dir, tnear, tfar)) continue;
    ++seen.seen;
    if ((*visible)[v] == 0) {
      (*visible)[v] = 1;
      ++seen.newly_visible;
    }
  }
  rtcReleaseScene(arm_scene);
  return seen;
}

}  // namespace tendril::perception
