// The scenes shipped in deploy/scenes: every one loads, its C0 is a clear
// straight stick, and teapot_u meets the paper's Table I set-up. Distances are
// measured by brute force with code of this file only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"

namespace tendril::planner {
namespace {

using Eigen::Vector3d;

const std::string kScenes = std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes";
// Backbone sample spacing: a sampled minimum distance exceeds the true one
// by at most half of it.
constexpr double kSpacing = 1e-4;

std::vector<std::string> SceneFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Backbone points of each section, from arm-kinematics.md written out here:
// S_i = F_{i-1} Rz(phi), c(t) = S_i r(kappa, t),
// F_i = S_i Trans(r(kappa, s)) Ry(kappa s).
std::vector<std::vector<Vector3d>> Backbone(const Scene& scene) {
  std::vector<std::vector<Vector3d>> out;
  Eigen::Isometry3d F = scene.arm.X_WBase;
  for (const SectionConfig& q : scene.initial) {
    Eigen::Isometry3d S = F;
    S.rotate(Eigen::AngleAxisd(q.phi, Vector3d::UnitZ()));
    auto r = [&](double t) {
      if (q.curvature == 0.0) return Vector3d(0, 0, t);
      const double k = q.curvature;
      return Vector3d((1 - std::cos(k * t)) / k, 0, std::sin(k * t) / k);
    };
    const int n = std::max(2, static_cast<int>(std::ceil(q.length / kSpacing)));
    std::vector<Vector3d> points;
    for (int j = 0; j <= n; ++j) points.push_back(S * r(q.length * j / n));
    out.push_back(points);
    F = S;
    F.translate(r(q.length));
    F.rotate(Eigen::AngleAxisd(q.curvature * q.length, Vector3d::UnitY()));
  }
  return out;
}

// Exact point-triangle distance by regions (vertex, edge, face).
double PointTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                     const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (p - (b + (c - b) * w)).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double PointMesh(const TriangleMesh& m, const Vector3d& p) {
  double best = INFINITY;
  for (const auto& t : m.triangles) {
    best = std::min(best, PointTriangle(p, m.vertices[t[0]], m.vertices[t[1]],
                                        m.vertices[t[2]]));
  }
  return best;
}

// Signed distance to a solid box or cylinder (negative inside); the surface
// distance for a mesh.
double PointObstacle(const Obstacle& o, const Vector3d& p_W) {
  const Vector3d p = o.X_WO.inverse() * p_W;
  switch (o.shape) {
    case Obstacle::Shape::kBox: {
      const Vector3d d = p.cwiseAbs() - 0.5 * o.box_size;
      const double outside = d.cwiseMax(0.0).norm();
      return outside > 0.0 ? outside : d.maxCoeff();
    }
    case Obstacle::Shape::kCylinder: {
      const double dr = std::hypot(p.x(), p.y()) - o.cylinder_radius;
      const double dz = std::abs(p.z()) - 0.5 * o.cylinder_length;
      if (dr <= 0 && dz <= 0) return std::max(dr, dz);
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    }
    case Obstacle::Shape::kMesh:
      return PointMesh(o.mesh_W, p_W);
  }
  return INFINITY;
}

// min over the arm's sections of (backbone distance - radius).
template <typename Distance>
double ArmGap(const Scene& scene, Distance distance) {
  const auto backbone = Backbone(scene);
  double gap = INFINITY;
  for (std::size_t i = 0; i < backbone.size(); ++i) {
    for (const auto& p : backbone[i]) {
      gap = std::min(gap, distance(p) - scene.arm.sections[i].radius);
    }
  }
  return gap;
}

const Obstacle& Named(const Scene& scene, const std::string& name) {
  for (const auto& o : scene.obstacles) {
    if (o.name == name) return o;
  }
  ADD_FAILURE() << "no obstacle " << name;
  return scene.obstacles.front();
}

TEST(SceneFilesTest, EveryDeployedSceneLoads) {
  const auto files = SceneFiles();
  EXPECT_GE(files.size(), 3u);
  for (const auto& file : files) {
    SCOPED_TRACE(file);
    Scene scene;
    ASSERT_NO_THROW(scene = LoadScene(file));
    EXPECT_EQ(scene.name, std::filesystem::path(file).stem().string());
    EXPECT_GT(scene.target.mesh_W.num_triangles(), 0);
  }
}

TEST(SceneFilesTest, EveryC0IsAClearStraightStickWithinLimits) {
  for (const auto& file : SceneFiles()) {
    SCOPED_TRACE(file);
    const Scene scene = LoadScene(file);
    ASSERT_EQ(scene.initial.size(), scene.arm.sections.size());
    for (std::size_t i = 0; i < scene.initial.size(); ++i) {
      const SectionLimits& lim = scene.arm.sections[i];
      const SectionConfig& q = scene.initial[i];
      EXPECT_LT(lim.curvature_max * lim.radius, 1.0) << "section " << i + 1;
      EXPECT_EQ(q.curvature, 0.0) << "section " << i + 1;
      EXPECT_GE(q.length, lim.length_min);
      EXPECT_LE(q.length, lim.length_max);
      EXPECT_GE(q.phi, lim.phi_min);
      EXPECT_LE(q.phi, lim.phi_max);
    }
    // Clear: a positive gap to the target and to every obstacle, larger than
    // the sampling can miss.
    const double target_gap = ArmGap(scene, [&](const Vector3d& p) {
      return PointMesh(scene.target.mesh_W, p);
    });
    EXPECT_GT(target_gap, kSpacing) << "target";
    RecordProperty(scene.name + ":target_gap_mm",
                   std::to_string(target_gap * 1e3));
    for (const auto& o : scene.obstacles) {
      const double gap =
          ArmGap(scene, [&](const Vector3d& p) { return PointObstacle(o, p); });
      EXPECT_GT(gap, kSpacing) << o.name;
      RecordProperty(scene.name + ":" + o.name + "_gap_mm",
                     std::to_string(gap * 1e3));
    }
  }
}

TEST(SceneFilesTest, TeapotUIsThePapersTableIScene) {
  const Scene scene = LoadScene(kScenes + "/teapot_u.yaml");
  ASSERT_EQ(scene.arm.num_sections(), 4);
  for (int i = 0; i < 4; ++i) {
    const SectionLimits& lim = scene.arm.sections[i];
    if (i > 0) {
      EXPECT_LT(lim.radius, scene.arm.sections[i - 1].radius);
    }
    const double ratio = lim.length_max / lim.length_min;
    EXPECT_GE(ratio, 2.0);
    EXPECT_LE(ratio, 3.0);
    const double kw = lim.curvature_max * lim.radius;
    EXPECT_GE(kw, 0.3);
    EXPECT_LE(kw, 0.4);
    // C0: contracted and straight.
    EXPECT_EQ(scene.initial[i].length, lim.length_min);
    EXPECT_EQ(scene.initial[i].curvature, 0.0);
    EXPECT_EQ(scene.initial[i].phi, 0.0);
  }

  // The base: z along world +y (into the U), x toward the teapot (-x).
  Eigen::Matrix3d R;
  R << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  EXPECT_TRUE(scene.arm.X_WBase.linear().isApprox(R, 1e-4))
      << scene.arm.X_WBase.linear();

  // The teapot stands upright on z = 0, spout to handle along y, 0.30-0.40 m.
  EXPECT_EQ(scene.target.name, "teapot");
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.target.mesh_W.vertices) box.extend(v);
  const Vector3d extent = box.sizes();
  EXPECT_GE(extent.y(), 0.30);
  EXPECT_LE(extent.y(), 0.40);
  EXPECT_LT(extent.x(), extent.y());
  EXPECT_LT(extent.z(), extent.y());
  EXPECT_NEAR(box.min().z(), 0.0, 1e-3);

  // C0 clearance, the hard requirement: in (0, 0.6 w_1] to the teapot and to
  // the wall on its +x side.
  const double limit = 0.6 * scene.arm.sections[0].radius;
  const double teapot_gap = ArmGap(scene, [&](const Vector3d& p) {
    return PointMesh(scene.target.mesh_W, p);
  });
  const Obstacle& wall = Named(scene, "wall_right");
  const double wall_gap =
      ArmGap(scene, [&](const Vector3d& p) { return PointObstacle(wall, p); });
  EXPECT_GT(teapot_gap, kSpacing);
  EXPECT_LE(teapot_gap, limit);
  EXPECT_GT(wall_gap, kSpacing);
  EXPECT_LE(wall_gap, limit);
  RecordProperty("teapot_gap_mm", std::to_string(teapot_gap * 1e3));
  RecordProperty("wall_gap_mm", std::to_string(wall_gap * 1e3));

  // The arm lies in the slot between the teapot and that wall, its tip past
  // the widest part of the body (y = 0) and short of the back wall.
  const auto backbone = Backbone(scene);
  const Vector3d tip = backbone.back().back();
  const Vector3d p0 = backbone.front().front();
  EXPECT_GT(p0.x(), box.max().x());
  EXPECT_LT(p0.x(), (wall.X_WO.translation().x() - 0.5 * wall.box_size.x()));
  EXPECT_LT(p0.y(), box.min().y() + 0.05);  // Enters from the open front.
  EXPECT_GT(tip.y(), 0.05);
  EXPECT_NEAR(tip.z(), p0.z(), 1e-4);  // Horizontal.

  // Every other wall and the shelf leave room (several cm) to wrap around.
  const auto room = [&](const std::string& name) {
    const Obstacle& o = Named(scene, name);
    double best = INFINITY;
    for (const auto& v : scene.target.mesh_W.vertices) {
      best = std::min(best, PointObstacle(o, v));
    }
    return best;
  };
  EXPECT_GT(room("wall_left"), 0.05);
  EXPECT_GT(room("back_wall"), 0.05);
  EXPECT_GT(room("shelf"), 0.015);
  EXPECT_LT(room("shelf"), 0.05);
  EXPECT_LT(room("wall_right"), 0.06);
  EXPECT_NEAR(room("table"), 0.0, 1e-3);

  EXPECT_EQ(scene.planner.strategy, VertexStrategy::kNearest);
  EXPECT_EQ(scene.planner.seed, 1u);
  EXPECT_EQ(scene.planner.step.length, 0.005);
  EXPECT_EQ(scene.planner.step.curvature, 0.25);
  EXPECT_EQ(scene.planner.step.phi, 0.05);
  EXPECT_EQ(scene.planner.repair_tries, 8);
  EXPECT_EQ(scene.contact.distance, 0.004);
  EXPECT_EQ(scene.contact.friction, 0.5);
  EXPECT_EQ(scene.contact.penetration_tolerance, 0.001);
  EXPECT_TRUE(scene.camera.present);
  EXPECT_EQ(scene.camera.width, 160);
  EXPECT_EQ(scene.camera.height, 120);
  EXPECT_EQ(scene.camera.fov_y, 1.0);
  EXPECT_EQ(scene.camera.range_min, 0.02);
  EXPECT_EQ(scene.camera.range_max, 1.5);
}

}  // namespace
}  // namespace tendril::planner
