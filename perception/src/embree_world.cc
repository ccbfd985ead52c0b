#include "embree_world.h"

#include <cmath>
#include <stdexcept>

#include "tendril/model/io/world_export.h"
#include "tendril/model/kinematics.h"

namespace tendril::perception::internal {
namespace {

void AddTriangles(RTCDevice device, RTCScene scene,
                  const planner::TriangleMesh& mesh, unsigned id) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  const size_t nv = std::max<size_t>(mesh.vertices.size(), 3);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                              RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  for (size_t v = 0; v < nv; ++v) {
    for (int a = 0; a < 3; ++a) {
      vb[3 * v + a] =
          v < mesh.vertices.size() ? float(mesh.vertices[v][a]) : 0.0f;
    }
  }
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int a = 0; a < 3; ++a) ib[3 * t + a] = unsigned(mesh.triangles[t][a]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, id);
  rtcReleaseGeometry(geom);
}

}  // namespace

EmbreeWorld::EmbreeWorld(const planner::Scene& scene) {
  device_ = rtcNewDevice("threads=1");
  if (device_ == nullptr) {
    throw std::runtime_error("Embree: could not create a device");
  }
  world_ = rtcNewScene(device_);
  AddTriangles(device_, world_, scene.target.mesh_W, kTargetGeometry);
  for (size_t k = 0; k < scene.obstacles.size(); ++k) {
    AddTriangles(device_, world_, planner::ObstacleMesh(scene.obstacles[k]),
                 static_cast<unsigned>(k + 1));
  }
  rtcCommitScene(world_);
}

EmbreeWorld::~EmbreeWorld() {
  if (world_ != nullptr) rtcReleaseScene(world_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

RTCScene EmbreeWorld::NewArmScene(const planner::ArmModel& arm,
                                  const planner::Configuration& C,
                                  double pieces_per_radian) const {
  const planner::ArmFrames frames = planner::ComputeFrames(arm, C);
  std::vector<float> points;
  std::vector<unsigned> starts;
  for (size_t k = 0; k < C.size(); ++k) {
    const double bend = C[k].curvature * C[k].length;
    const int pieces =
        1 + static_cast<int>(std::ceil(bend * pieces_per_radian));
    const unsigned first = static_cast<unsigned>(points.size() / 4);
    for (int j = 0; j <= pieces; ++j) {
      const Eigen::Vector3d p = planner::BackbonePoint(
          frames, C, static_cast<int>(k), C[k].length * j / pieces);
      points.insert(points.end(), {float(p.x()), float(p.y()), float(p.z()),
                                   float(arm.sections[k].radius)});
    }
    for (int j = 0; j < pieces; ++j) starts.push_back(first + j);
  }
  RTCScene scene = rtcNewScene(device_);
  RTCGeometry geom =
      rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float),
      points.size() / 4));
  std::copy(points.begin(), points.end(), vb);
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT,
                              sizeof(unsigned), starts.size()));
  std::copy(starts.begin(), starts.end(), ib);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  return scene;
}

}  // namespace tendril::perception::internal
