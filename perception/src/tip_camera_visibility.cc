#include "tendril/perception/tip_camera_visibility.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "tendril/planner/kinematics.h"
#include "tendril/planner/world_export.h"

namespace tendril::perception {

using planner::Configuration;

namespace {

void AddTriangles(RTCDevice device, RTCScene scene,
                  const planner::TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return;
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
      mesh.vertices.size()));
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    for (int a = 0; a < 3; ++a) vb[3 * v + a] = float(mesh.vertices[v][a]);
  }
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int a = 0; a < 3; ++a) ib[3 * t + a] = unsigned(mesh.triangles[t][a]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
}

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
  RTCDevice device = nullptr;
  RTCScene world = nullptr;  // Target and obstacles: static.

  ~Impl() {
    if (world != nullptr) rtcReleaseScene(world);
    if (device != nullptr) rtcReleaseDevice(device);
  }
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
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr) {
    throw std::runtime_error("Embree: could not create a device");
  }
  impl_->world = rtcNewScene(impl_->device);
  AddTriangles(impl_->device, impl_->world, scene.target.mesh_W);
  for (const planner::Obstacle& obstacle : scene.obstacles) {
    AddTriangles(impl_->device, impl_->world, planner::ObstacleMesh(obstacle));
  }
  rtcCommitScene(impl_->world);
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
  RTCScene arm_scene = rtcNewScene(m.device);
  {
    std::vector<Eigen::Vector4f> points;
    std::vector<unsigned> starts;
    for (size_t k = 0; k < C.size(); ++k) {
      const double bend = C[k].curvature * C[k].length;
      const int pieces =
          1 +
          static_cast<int>(std::ceil(bend * m.options.arm_pieces_per_radian));
      const unsigned first = static_cast<unsigned>(points.size());
      for (int j = 0; j <= pieces; ++j) {
        const Eigen::Vector3d p = planner::BackbonePoint(
            frames, C, static_cast<int>(k), C[k].length * j / pieces);
        points.emplace_back(float(p.x()), float(p.y()), float(p.z()),
                            float(m.arm.sections[k].radius));
      }
      for (int j = 0; j < pieces; ++j) starts.push_back(first + j);
    }
    RTCGeometry geom =
        rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float),
        points.size()));
    for (size_t v = 0; v < points.size(); ++v) {
      for (int a = 0; a < 4; ++a) vb[4 * v + a] = points[v][a];
    }
    auto* ib = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT,
                                sizeof(unsigned), starts.size()));
    for (size_t s = 0; s < starts.size(); ++s) ib[s] = starts[s];
    rtcCommitGeometry(geom);
    rtcAttachGeometry(arm_scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(arm_scene);
  }

  // The camera looks out of the arm's round tip end: rays start beyond it.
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
    if (Occluded(m.world, origin_W, dir, tnear, tfar)) continue;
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
