#include "tendril/perception/tip_camera_renderer.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "embree_world.h"
#include "tendril/model/kinematics.h"

namespace tendril::perception {

struct TipCameraRenderer::Impl {
  planner::ArmModel arm;
  planner::CameraParams camera;
  std::unique_ptr<internal::EmbreeWorld> embree;
  // Render colour per static geometry id: the target (0), obstacle k (k+1).
  std::vector<Eigen::Vector3d> colors;
};

TipCameraRenderer::TipCameraRenderer(const planner::Scene& scene)
    : impl_(std::make_unique<Impl>()) {
  const planner::CameraParams& cam = scene.camera;
  if (!cam.present || cam.width <= 0 || cam.height <= 0 || !(cam.fov_y > 0) ||
      !(cam.fov_y < M_PI) || !(cam.range_max > cam.range_min)) {
    throw std::invalid_argument("scene '" + scene.name +
                                "' has no usable camera block");
  }
  impl_->arm = scene.arm;
  impl_->camera = cam;
  impl_->colors.push_back(scene.target.color);
  for (const planner::Obstacle& o : scene.obstacles) {
    impl_->colors.push_back(o.color);
  }
  impl_->embree = std::make_unique<internal::EmbreeWorld>(scene);
  intrinsics_.fy = 0.5 * cam.height / std::tan(0.5 * cam.fov_y);
  intrinsics_.fx = intrinsics_.fy;
  intrinsics_.cx = 0.5 * cam.width;
  intrinsics_.cy = 0.5 * cam.height;
}

TipCameraRenderer::~TipCameraRenderer() = default;

CameraFrame TipCameraRenderer::Render(const planner::Configuration& C,
                                      double insertion) const {
  const Impl& m = *impl_;
  const planner::ArmModel arm = planner::InsertedArm(m.arm, insertion);
  const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
  CameraFrame frame;
  frame.width = m.camera.width;
  frame.height = m.camera.height;
  frame.X_WC = frames.X_WF.back();
  const size_t n = size_t(frame.width) * frame.height;
  frame.rgb.assign(3 * n, 0);
  frame.depth.assign(n, std::numeric_limits<float>::quiet_NaN());
  frame.is_target.assign(n, 0);

  RTCScene arm_scene = m.embree->NewArmScene(arm, C, 5.0);
  const Eigen::Matrix3d R = frame.X_WC.linear();
  const Eigen::Vector3d o = frame.X_WC.translation();
  // The lens sits on the round tip end, `tnear` from the backbone's end:
  // arm rays start there (they would hit the tip itself), world rays at
  // the backbone's end, so that a surface the tip touches or presses into
  // (the planner allows the penetration tolerance) is met inside the tip's
  // ball and covers the pixel, instead of the ray starting past it, inside
  // the solid, and seeing its inner faces far behind (docs/perception.md,
  // "The tip pressed into the target").
  const float tnear = float(1.001 * m.arm.sections.back().radius);
  std::vector<RTCRayHit> row(frame.width);
  std::vector<RTCRayHit> arm_row(frame.width);
  std::vector<double> dir_z(frame.width);
  RTCIntersectContext context;
  for (int v = 0; v < frame.height; ++v) {
    for (int u = 0; u < frame.width; ++u) {
      const Eigen::Vector3d d_C((u + 0.5 - intrinsics_.cx) / intrinsics_.fx,
                                (v + 0.5 - intrinsics_.cy) / intrinsics_.fy,
                                1.0);
      const Eigen::Vector3d d_W = R * d_C.normalized();
      dir_z[u] = 1.0 / d_C.norm();  // Depth per unit of ray length.
      RTCRayHit& rh = row[u];
      rh.ray.org_x = float(o.x());
      rh.ray.org_y = float(o.y());
      rh.ray.org_z = float(o.z());
      rh.ray.dir_x = float(d_W.x());
      rh.ray.dir_y = float(d_W.y());
      rh.ray.dir_z = float(d_W.z());
      rh.ray.tnear = tnear;
      rh.ray.tfar = float(m.camera.range_max / dir_z[u]);
      rh.ray.time = 0.0f;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = u;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      arm_row[u] = rh;
      rh.ray.tnear = 0.0f;
    }
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(m.embree->world(), &context, row.data(), frame.width,
                   sizeof(RTCRayHit));
    rtcInitIntersectContext(&context);
    rtcIntersect1M(arm_scene, &context, arm_row.data(), frame.width,
                   sizeof(RTCRayHit));
    for (int u = 0; u < frame.width; ++u) {
      const bool world_hit = row[u].hit.geomID != RTC_INVALID_GEOMETRY_ID;
      const bool arm_hit =
          arm_row[u].hit.geomID != RTC_INVALID_GEOMETRY_ID &&
          (!world_hit || arm_row[u].ray.tfar < row[u].ray.tfar);
      if (!world_hit && !arm_hit) continue;
      // A surface within the tip's ball covers the lens: no return.
      if (world_hit && row[u].ray.tfar < tnear) continue;
      const RTCRayHit& h = arm_hit ? arm_row[u] : row[u];
      const double depth = h.ray.tfar * dir_z[u];
      if (depth < m.camera.range_min) continue;
      const size_t i = size_t(v) * frame.width + u;
      frame.depth[i] = float(depth);
      Eigen::Vector3d ng(h.hit.Ng_x, h.hit.Ng_y, h.hit.Ng_z);
      const Eigen::Vector3d ray(h.ray.dir_x, h.ray.dir_y, h.ray.dir_z);
      const double shade =
          ng.norm() > 0 ? 0.35 + 0.65 * std::abs(ng.normalized().dot(ray))
                        : 1.0;
      // The scene's colours (scene-format.md, "Colours"); the arm green.
      double r = 0.2, g = 0.7, b = 0.25;
      if (!arm_hit) {
        const unsigned id = h.hit.geomID;
        const Eigen::Vector3d c = id < m.colors.size()
                                      ? m.colors[id]
                                      : Eigen::Vector3d(0.6, 0.6, 0.6);
        r = c.x(), g = c.y(), b = c.z();
        if (id == internal::kTargetGeometry) frame.is_target[i] = 1;
      }
      frame.rgb[3 * i + 0] = std::uint8_t(255.0 * r * shade);
      frame.rgb[3 * i + 1] = std::uint8_t(255.0 * g * shade);
      frame.rgb[3 * i + 2] = std::uint8_t(255.0 * b * shade);
    }
  }
  rtcReleaseScene(arm_scene);
  return frame;
}

}  // namespace tendril::perception
