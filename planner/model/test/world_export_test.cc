#include "tendril/model/io/world_export.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tendril/model/io/scene_loader.h"

namespace tendril::planner {
namespace {

using Eigen::Vector3d;

// One object of an OBJ file as read back: its vertices and its triangles as
// global 1-based indices.
struct ObjObject {
  std::string name;
  int first_vertex = 0;  // Global 1-based index of its first vertex.
  std::vector<Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;  // Global 1-based.
};

// A strict reader of the subset plan-result.md allows: o, v, f (3 indices).
std::vector<ObjObject> ReadObj(const std::string& text) {
  std::vector<ObjObject> objects;
  std::istringstream in(text);
  std::string line;
  int vertex_count = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "o") {
      ObjObject o;
      ls >> o.name;
      o.first_vertex = vertex_count + 1;
      objects.push_back(o);
    } else if (tag == "v") {
      std::string x, y, z;
      ls >> x >> y >> z;
      EXPECT_FALSE(objects.empty()) << "vertex before any object";
      if (objects.empty()) continue;
      objects.back().vertices.emplace_back(std::strtod(x.c_str(), nullptr),
                                           std::strtod(y.c_str(), nullptr),
                                           std::strtod(z.c_str(), nullptr));
      ++vertex_count;
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) {
        EXPECT_EQ(tok.find('/'), std::string::npos) << line;
        idx.push_back(std::stoi(tok));
      }
      EXPECT_EQ(idx.size(), 3u) << "not a triangle: " << line;
      if (idx.size() != 3 || objects.empty()) continue;
      objects.back().faces.emplace_back(idx[0], idx[1], idx[2]);
    } else {
      ADD_FAILURE() << "unexpected OBJ line: " << line;
    }
  }
  return objects;
}

const Vector3d& Vertex(const ObjObject& o, int global) {
  return o.vertices[global - o.first_vertex];
}

// Exact distance from p to triangle abc: the plane distance when p projects
// inside, else the nearest of the three edges.
double SegmentDistance(const Vector3d& p, const Vector3d& a,
                       const Vector3d& b) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::max(0.0, std::min(1.0, t));
  return (p - (a + t * ab)).norm();
}

double TriangleDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                        const Vector3d& c) {
  const Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0.0) {
    const Vector3d q = p - n * ((p - a).dot(n) / n.squaredNorm());
    // Inside when q is on the inner side of all three edges.
    const bool inside = (b - a).cross(q - a).dot(n) >= 0.0 &&
                        (c - b).cross(q - b).dot(n) >= 0.0 &&
                        (a - c).cross(q - c).dot(n) >= 0.0;
    if (inside) return (p - q).norm();
  }
  return std::min({SegmentDistance(p, a, b), SegmentDistance(p, b, c),
                   SegmentDistance(p, c, a)});
}

double ObjectDistance(const ObjObject& o, const Vector3d& p) {
  double best = INFINITY;
  for (const auto& f : o.faces) {
    best = std::min(best, TriangleDistance(p, Vertex(o, f[0]), Vertex(o, f[1]),
                                           Vertex(o, f[2])));
  }
  return best;
}

// Volume by the divergence theorem: positive for a closed mesh wound
// counter-clockwise seen from outside.
double SignedVolume(const ObjObject& o) {
  double v = 0.0;
  for (const auto& f : o.faces) {
    v += Vertex(o, f[0]).dot(Vertex(o, f[1]).cross(Vertex(o, f[2]))) / 6.0;
  }
  return v;
}

// Every undirected edge used by exactly two triangles, once in each direction.
void ExpectClosedAndConsistent(const ObjObject& o) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : o.faces) {
    for (int k = 0; k < 3; ++k) directed[{f[k], f[(k + 1) % 3]}]++;
  }
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << o.name << " edge " << edge.first << "-"
                        << edge.second;
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u)
        << o.name << " open edge " << edge.first << "-" << edge.second;
  }
}

Eigen::Isometry3d Pose(const Vector3d& p, double roll, double pitch,
                       double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = p;
  return X;
}

Obstacle Box(const std::string& name, const Vector3d& size,
             const Eigen::Isometry3d& X) {
  Obstacle o;
  o.name = name;
  o.shape = Obstacle::Shape::kBox;
  o.box_size = size;
  o.X_WO = X;
  return o;
}

Obstacle Cylinder(const std::string& name, double r, double len,
                  const Eigen::Isometry3d& X) {
  Obstacle o;
  o.name = name;
  o.shape = Obstacle::Shape::kCylinder;
  o.cylinder_radius = r;
  o.cylinder_length = len;
  o.X_WO = X;
  return o;
}

// A scene with a two-triangle target and one obstacle of each kind.
Scene MakeScene() {
  Scene scene;
  scene.name = "export_test";
  TriangleMesh& t = scene.target.mesh_W;
  t.vertices = {{0.1, 0.2, 0.3},
                {0.1 + 0.2, 1.0 / 3.0, -0.7},
                {1e-9, -2.5, 1e3},
                {0.0, 0.0, 0.0}};
  t.triangles = {{0, 1, 2}, {0, 2, 3}};
  t.SetAllVisible();
  scene.obstacles.push_back(Box("crate", Vector3d(0.5, 0.25, 2.0),
                                Pose(Vector3d(1.0, -2.0, 0.5), 0.0, 0.0, 0.0)));
  scene.obstacles.push_back(
      Cylinder("post", 0.03, 0.3, Pose(Vector3d(0.3, 0.1, 0.15), 0, 0, 0)));
  Obstacle rock;
  rock.name = "rock";
  rock.shape = Obstacle::Shape::kMesh;
  rock.mesh_W.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  rock.mesh_W.triangles = {{0, 1, 2}};
  rock.mesh_W.SetAllVisible();
  scene.obstacles.push_back(rock);
  return scene;
}

TEST(WorldExportTest, ObjectsInOrderWithGlobalOneBasedIndices) {
  const Scene scene = MakeScene();
  const auto objects = ReadObj(WorldObjString(scene));
  ASSERT_EQ(objects.size(), 4u);
  EXPECT_EQ(objects[0].name, "target");
  EXPECT_EQ(objects[1].name, "obstacle:crate");
  EXPECT_EQ(objects[2].name, "obstacle:post");
  EXPECT_EQ(objects[3].name, "obstacle:rock");
  EXPECT_EQ(objects[0].first_vertex, 1);
  // Every face of an object indexes that object's own vertices.
  for (const auto& o : objects) {
    ASSERT_FALSE(o.faces.empty()) << o.name;
    for (const auto& f : o.faces) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(f[k], o.first_vertex) << o.name;
        EXPECT_LT(f[k], o.first_vertex + static_cast<int>(o.vertices.size()))
            << o.name;
      }
    }
  }
  EXPECT_EQ(objects[3].faces[0], Eigen::Vector3i(objects[3].first_vertex,
                                                 objects[3].first_vertex + 1,
                                                 objects[3].first_vertex + 2));
}

TEST(WorldExportTest, TargetAndMeshObstaclesAreWrittenExactly) {
  const Scene scene = MakeScene();
  const auto objects = ReadObj(WorldObjString(scene));
  ASSERT_EQ(objects.size(), 4u);
  const TriangleMesh& t = scene.target.mesh_W;
  ASSERT_EQ(objects[0].vertices.size(), t.vertices.size());
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    EXPECT_EQ(objects[0].vertices[i], t.vertices[i]);  // Bit-exact text.
  }
  ASSERT_EQ(objects[0].faces.size(), 2u);
  EXPECT_EQ(objects[0].faces[1], Eigen::Vector3i(1, 3, 4));
  EXPECT_EQ(objects[3].vertices[1], Vector3d(1, 0, 0));
}

TEST(WorldExportTest, BoxIsExact) {
  Scene scene;
  scene.name = "boxes";
  scene.target.mesh_W = MakeScene().target.mesh_W;
  const Vector3d size(0.5, 0.25, 2.0);
  const Vector3d centre(1.0, -2.0, 0.5);
  scene.obstacles.push_back(Box("aligned", size, Pose(centre, 0, 0, 0)));
  const Eigen::Isometry3d X = Pose(Vector3d(0.1, 0.2, 0.3), 0.4, -0.9, 2.5);
  scene.obstacles.push_back(Box("turned", Vector3d(0.3, 0.2, 0.1), X));
  const auto objects = ReadObj(WorldObjString(scene));
  ASSERT_EQ(objects.size(), 3u);

  // Axis-aligned with dyadic numbers: the corners are exact.
  const ObjObject& a = objects[1];
  ASSERT_EQ(a.vertices.size(), 8u);
  ASSERT_EQ(a.faces.size(), 12u);
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      for (int sz : {-1, 1}) {
        const Vector3d corner =
            centre +
            0.5 * Vector3d(sx * size.x(), sy * size.y(), sz * size.z());
        int hits = 0;
        for (const auto& v : a.vertices) hits += (v == corner) ? 1 : 0;
        EXPECT_EQ(hits, 1) << corner.transpose();
      }
    }
  }
  ExpectClosedAndConsistent(a);
  EXPECT_NEAR(SignedVolume(a), size.prod(), 1e-12);

  // Turned: corners where the rotation puts them, to rounding.
  const ObjObject& b = objects[2];
  ASSERT_EQ(b.vertices.size(), 8u);
  ASSERT_EQ(b.faces.size(), 12u);
  for (int i = 0; i < 8; ++i) {
    const Vector3d local((i & 1) ? 0.15 : -0.15, (i & 2) ? 0.1 : -0.1,
                         (i & 4) ? 0.05 : -0.05);
    const Vector3d corner = X.linear() * local + X.translation();
    double best = INFINITY;
    for (const auto& v : b.vertices) best = std::min(best, (v - corner).norm());
    EXPECT_LT(best, 1e-15) << i;
  }
  ExpectClosedAndConsistent(b);
  EXPECT_NEAR(SignedVolume(b), 0.3 * 0.2 * 0.1, 1e-12);
}

// Checks the tessellation of one cylinder against the true surface.
void CheckCylinder(double radius, double length, const Eigen::Isometry3d& X) {
  SCOPED_TRACE("radius " + std::to_string(radius));
  Scene scene;
  scene.name = "cylinder";
  scene.target.mesh_W = MakeScene().target.mesh_W;
  scene.obstacles.push_back(Cylinder("c", radius, length, X));
  const auto objects = ReadObj(WorldObjString(scene));
  ASSERT_EQ(objects.size(), 2u);
  const ObjObject& c = objects[1];
  ASSERT_EQ(c.name, "obstacle:c");
  ExpectClosedAndConsistent(c);
  EXPECT_GT(SignedVolume(c), 0.0);
  EXPECT_LT(SignedVolume(c), M_PI * radius * radius * length);

  const Eigen::Isometry3d X_OW = X.inverse();
  const double h = 0.5 * length;
  // Every vertex is on the true surface: on a rim, or a cap's centre.
  int rim = 0;
  for (const auto& v_W : c.vertices) {
    const Vector3d v = X_OW * v_W;
    EXPECT_NEAR(std::abs(v.z()), h, 1e-12);
    const double r = std::hypot(v.x(), v.y());
    if (r > 1e-12) {
      EXPECT_NEAR(r, radius, 1e-12);
      ++rim;
    }
  }
  const int n = rim / 2;
  EXPECT_EQ(rim, 2 * n);
  EXPECT_GE(n, 8);
  // The sides' count is the least that meets 1 mm (where above the minimum).
  EXPECT_LE(radius * (1 - std::cos(M_PI / n)), 1e-3);
  if (n > 8) {
    EXPECT_GT(radius * (1 - std::cos(M_PI / (n - 1))), 1e-3);
  }

  // Sample the true surface; the worst points (between rim vertices, on the
  // caps' edges) are among them.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vector3d> samples;
  for (int k = 0; k < 400; ++k) {
    const double a = 2 * M_PI * unit(rng);
    samples.emplace_back(radius * std::cos(a), radius * std::sin(a),
                         (2 * unit(rng) - 1) * h);
    const double r = radius * std::sqrt(unit(rng));
    const double b = 2 * M_PI * unit(rng);
    samples.emplace_back(r * std::cos(b), r * std::sin(b),
                         unit(rng) < 0.5 ? -h : h);
  }
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / n;  // Mid-way between vertices.
    for (double z : {-h, 0.3 * h, h}) {
      samples.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
    }
  }
  double worst = 0.0;
  for (const auto& s : samples) {
    worst = std::max(worst, ObjectDistance(c, X * s));
  }
  EXPECT_LE(worst, 1e-3 + 1e-12);
  // And the bound is what the sides give: the chord's sagitta.
  EXPECT_NEAR(worst, radius * (1 - std::cos(M_PI / n)), 1e-9);
}

TEST(WorldExportTest, CylindersWithinOneMillimetre) {
  CheckCylinder(0.005, 0.1, Pose(Vector3d(0, 0, 0), 0, 0, 0));
  CheckCylinder(0.03, 0.3, Pose(Vector3d(0.3, 0.1, 0.15), 0, 0, 0));
  CheckCylinder(0.2, 0.05, Pose(Vector3d(-1, 2, 0.5), 0.3, 1.1, -0.4));
  CheckCylinder(1.5, 2.0, Pose(Vector3d(0, 0, 1), 1.5708, 0, 0));
}

TEST(WorldExportTest, CylinderSegmentsFollowTheBound) {
  EXPECT_EQ(CylinderSegments(0.0001, 1e-3), 8);
  EXPECT_EQ(CylinderSegments(0.01, 1e-3), 8);
  for (double r : {0.02, 0.05, 0.3, 1.0, 10.0}) {
    const int n = CylinderSegments(r, 1e-3);
    EXPECT_LE(r * (1 - std::cos(M_PI / n)), 1e-3) << r;
    EXPECT_GT(r * (1 - std::cos(M_PI / (n - 1))), 1e-3) << r;
  }
}

TEST(WorldExportTest, FileMatchesStringAndBadPathThrows) {
  const Scene scene = MakeScene();
  char pattern[] = "/tmp/tendril_world_test_XXXXXX";
  ASSERT_NE(mkdtemp(pattern), nullptr);
  const std::string path = std::string(pattern) + "/world.obj";
  WriteWorldObj(scene, path);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), WorldObjString(scene));
  std::remove(path.c_str());
  std::remove(pattern);
  EXPECT_THROW(WriteWorldObj(scene, "/nonexistent/dir/world.obj"),
               std::runtime_error);
}

TEST(WorldExportTest, ExportsADeployedScene) {
  const Scene scene = LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                                "/deploy/scenes/duck_posts.yaml");
  const auto objects = ReadObj(WorldObjString(scene));
  ASSERT_EQ(objects.size(), 1 + scene.obstacles.size());
  EXPECT_EQ(objects[0].faces.size(),
            static_cast<std::size_t>(scene.target.mesh_W.num_triangles()));
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    EXPECT_EQ(objects[i + 1].name, "obstacle:" + scene.obstacles[i].name);
    if (scene.obstacles[i].shape != Obstacle::Shape::kMesh) {
      ExpectClosedAndConsistent(objects[i + 1]);
    }
  }
}

}  // namespace
}  // namespace tendril::planner
