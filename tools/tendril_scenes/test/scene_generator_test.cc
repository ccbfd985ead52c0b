// Tests of tendril-scenes' generator, judged by the planner's independent
// brute-force geometry (tests/support brute_force_geometry.h) and by
// geometry recomputed here, not by the generator's own measurements.

#include "tendril_scenes/scene_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tendril/model/io/mesh_loader.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/test_support/brute_force_geometry.h"
#include "tendril_scenes/mesh_shapes.h"

namespace tendril::tools::scenes {
namespace {

namespace fs = std::filesystem;
namespace brute = planner::brute;
using planner::Scene;
using planner::TriangleMesh;

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::path(::testing::TempDir()) / ("tendril_scenes_" + name);
  fs::remove_all(p);
  return p;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    out[e.path().filename().string()] = ReadAll(e.path());
  }
  return out;
}

// Signed volume by the divergence theorem: positive for an outward mesh.
double SignedVolume(const TriangleMesh& m) {
  double v = 0.0;
  for (const Eigen::Vector3i& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  }
  return v;
}

// Backbone samples of each section of C0 (straight sticks).
std::vector<brute::PointGroups> C0Samples(const Scene& scene) {
  const planner::ArmFrames frames =
      planner::ComputeFrames(scene.arm, scene.initial);
  std::vector<brute::PointGroups> out;
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    out.emplace_back(brute::SampleArc(frames, scene.initial, k, 0.0,
                                      scene.initial[k].length, 2e-4));
  }
  return out;
}

// The gap of the C0 solid to an obstacle, by brute force.
double ArmGap(const Scene& scene, const std::vector<brute::PointGroups>& s,
              const brute::BruteObstacle& o) {
  double best = brute::kInf;
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    best =
        std::min(best, o.MinDistance(s[k], 1.0) - scene.arm.sections[k].radius);
  }
  return best;
}

// The girth in the arm's plane P_1 (through p_0, normal the base's y axis),
// computed independently: the slice's points by edge interpolation, then a
// gift-wrapping hull (the generator uses a monotone chain in its own frame).
double GirthInArmPlane(const Scene& scene) {
  const Eigen::Isometry3d& X = scene.arm.X_WBase;
  const Eigen::Vector3d p0 = X.translation(), n = X.linear().col(1),
                        u = X.linear().col(0), v = X.linear().col(2);
  const TriangleMesh& m = scene.target.mesh_W;
  std::vector<Eigen::Vector2d> pts;
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d a = m.vertices[t[j]] - p0;
      const Eigen::Vector3d b = m.vertices[t[(j + 1) % 3]] - p0;
      const double da = a.dot(n), db = b.dot(n);
      if ((da < 0) != (db < 0)) {
        const Eigen::Vector3d x = a + (da / (da - db)) * (b - a);
        pts.emplace_back(x.dot(u), x.dot(v));
      }
    }
  }
  if (pts.size() < 3) return 0.0;
  size_t start = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    if (pts[i].x() < pts[start].x()) start = i;
  }
  double perimeter = 0.0;
  size_t cur = start;
  for (size_t guard = 0; guard <= pts.size(); ++guard) {
    size_t best = (cur + 1) % pts.size();
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d a = pts[best] - pts[cur], b = pts[i] - pts[cur];
      const double cr = a.x() * b.y() - a.y() * b.x();
      if (cr < 0 || (cr == 0 && b.norm() > a.norm())) best = i;
    }
    perimeter += (pts[best] - pts[cur]).norm();
    cur = best;
    if (cur == start) break;
  }
  return perimeter;
}

TEST(MeshShapesTest, ClosedOutwardWithAnalyticVolumes) {
  const TriangleMesh box = MakeBox({0.3, 0.2, 0.1});
  EXPECT_EQ(box.num_vertices(), 8);
  EXPECT_EQ(box.num_triangles(), 12);
  EXPECT_EQ(CountBoundaryEdges(box), 0);
  EXPECT_NEAR(SignedVolume(box), 0.3 * 0.2 * 0.1, 1e-15);

  // A 12-sided prism: V = (n/2) r² sin(2π/n) L.
  const TriangleMesh cyl = MakeCylinder(0.05, 0.2, 12, 1);
  EXPECT_EQ(cyl.num_vertices(), 26);
  EXPECT_EQ(CountBoundaryEdges(cyl), 0);
  EXPECT_NEAR(SignedVolume(cyl), 6.0 * 0.0025 * std::sin(M_PI / 6) * 0.2,
              1e-14);
  const TriangleMesh cyl_fine = MakeCylinder(0.05, 0.2, 180, 28);
  EXPECT_GE(cyl_fine.num_triangles(), 10000);
  EXPECT_NEAR(SignedVolume(cyl_fine), M_PI * 0.0025 * 0.2, 2e-4 * 0.0016);

  const TriangleMesh ell = MakeEllipsoid({0.1, 0.08, 0.05}, 120, 60);
  EXPECT_EQ(CountBoundaryEdges(ell), 0);
  EXPECT_GE(ell.num_triangles(), 10000);
  EXPECT_NEAR(SignedVolume(ell), 4.0 / 3.0 * M_PI * 0.1 * 0.08 * 0.05,
              2e-3 * 0.0017);

  const TriangleMesh bottle = MakeBottle(0.04, 0.2, 128, 48);
  EXPECT_EQ(CountBoundaryEdges(bottle), 0);
  EXPECT_GT(SignedVolume(bottle), 0.0);
  // Between the neck's cylinder and the body's.
  EXPECT_GT(SignedVolume(bottle), M_PI * 0.0016 * 0.2 * 0.55);
  EXPECT_LT(SignedVolume(bottle), M_PI * 0.0016 * 0.2);
}

TEST(MeshShapesTest, ConvexPolyhedronIsClosedConvexAndOutward) {
  std::mt19937_64 rng(3);
  const TriangleMesh p = MakeConvexPolyhedron({0.1, 0.07, 0.05}, 20, &rng);
  EXPECT_EQ(CountBoundaryEdges(p), 0);
  EXPECT_GT(SignedVolume(p), 0.0);
  for (const Eigen::Vector3i& t : p.triangles) {
    const Eigen::Vector3d& a = p.vertices[t[0]];
    const Eigen::Vector3d n =
        (p.vertices[t[1]] - a).cross(p.vertices[t[2]] - a).normalized();
    for (const Eigen::Vector3d& v : p.vertices) {
      EXPECT_LE((v - a).dot(n), 1e-12);  // Every vertex behind every face.
    }
  }
}

TEST(MeshShapesTest, SubdivisionKeepsTheSurface) {
  const TriangleMesh box = MakeBox({0.3, 0.2, 0.1});
  const TriangleMesh fine = SubdivideToAtLeast(box, 10000);
  EXPECT_GE(fine.num_triangles(), 10000);
  EXPECT_EQ(CountBoundaryEdges(fine), 0);
  EXPECT_NEAR(SignedVolume(fine), SignedVolume(box), 1e-14);
  const brute::BruteMesh coarse(box);
  for (int i = 0; i < fine.num_vertices(); i += 97) {
    EXPECT_LT(coarse.Distance(fine.vertices[i]), 1e-12);
  }
}

TEST(MeshShapesTest, AssetSolidsLoadAndAreClosedOrNearlySo) {
  // The Debian assimp-testmodels solids the generator uses.
  struct Asset {
    const char* path;
    int index;
    double max_open_fraction;
  };
  // Sphere and duck are closed; Wuson has 412 open edges of 5598 (seams of
  // its parts), the Utah teapot 128 of 2976 (scene-format.md says so).
  for (const Asset& a :
       {Asset{"Collada/sphere.dae", 0, 0.0}, Asset{"STL/Wuson.stl", 0, 0.08},
        Asset{"Collada/duck.dae", 0, 0.0},
        Asset{"Collada/teapot_instancenodes.DAE", 1, 0.05}}) {
    planner::MeshRequest req;
    req.path = a.path;
    if (a.index > 0) req.mesh_index = a.index;
    const TriangleMesh m = planner::LoadMesh(req);
    const double open =
        static_cast<double>(CountBoundaryEdges(m)) / (1.5 * m.num_triangles());
    EXPECT_LE(open, a.max_open_fraction) << a.path;
    EXPECT_GT(m.num_triangles(), 500) << a.path;
  }
}

TEST(SceneGeneratorTest, SameSeedGivesByteIdenticalFiles) {
  SceneGenRequest req;
  req.count = 7;
  req.seed = 42;
  const std::string dir_a = TempDir("det_a").string();
  req.out_dir = dir_a;
  GenerateScenes(req);
  req.out_dir = TempDir("det_b").string();
  GenerateScenes(req);
  const auto a = Files(dir_a);
  const auto b = Files(req.out_dir);
  ASSERT_EQ(a.size(), 14u);  // 7 YAML + 7 OBJ.
  EXPECT_EQ(a, b);
  req.seed = 43;
  req.out_dir = TempDir("det_c").string();
  GenerateScenes(req);
  EXPECT_NE(Files(req.out_dir), a);
}

TEST(SceneGeneratorTest, RejectsBadRequests) {
  SceneGenRequest req;
  req.out_dir = TempDir("bad").string();
  req.count = 0;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.count = 1;
  req.arm_sections = 6;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.arm_sections.reset();
  req.first = -1;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.first = 0;
  req.world_task = true;
  req.region_margin = 0.0;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.region_margin = 0.01;
  req.target_hsv.hue_max = 180;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.target_hsv.hue_max = 15;
  req.target_hsv.value_min = 200;
  req.target_hsv.value_max = 100;
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
  req.target_hsv.value_min = 30;
  req.target_hsv.value_max = 255;
  req.out_dir.clear();
  EXPECT_THROW(GenerateScenes(req), std::invalid_argument);
}

// --world-task --first 2 writes the same scene 2 as a plain run of three,
// as a world scene (coloured) and a task scene (target unknown, region =
// the world target's bounds + margin, the colour range), both read back by
// the library's loader; everything else of the pair agrees.
TEST(SceneGeneratorTest, WorldTaskPairsMatchThePlainScene) {
  SceneGenRequest plain;
  plain.count = 3;
  plain.seed = 77;
  plain.out_dir = TempDir("wt_plain").string();
  const auto scenes = GenerateScenes(plain);
  ASSERT_EQ(scenes.size(), 3u);
  SceneGenRequest req = plain;
  req.count = 1;
  req.first = 2;
  req.world_task = true;
  req.region_margin = 0.012;
  req.out_dir = TempDir("wt_pair").string();
  const auto pairs = GenerateScenes(req);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].name, scenes[2].name);
  EXPECT_FALSE(fs::exists(fs::path(req.out_dir) / (scenes[2].name + ".yaml")));
  EXPECT_EQ(
      pairs[0].yaml_path,
      (fs::path(req.out_dir) / (scenes[2].name + ".world.yaml")).string());
  EXPECT_EQ(pairs[0].task_yaml_path,
            (fs::path(req.out_dir) / (scenes[2].name + ".task.yaml")).string());

  const Scene ref = planner::LoadScene(scenes[2].yaml_path);
  const Scene world = planner::LoadScene(pairs[0].yaml_path);
  const Scene task = planner::LoadScene(pairs[0].task_yaml_path);
  // The world is the plain scene, coloured.
  ASSERT_FALSE(world.target.unknown);
  ASSERT_EQ(world.target.mesh_W.vertices.size(),
            ref.target.mesh_W.vertices.size());
  for (size_t i = 0; i < ref.target.mesh_W.vertices.size(); ++i) {
    ASSERT_EQ(world.target.mesh_W.vertices[i], ref.target.mesh_W.vertices[i]);
  }
  EXPECT_EQ(world.target.color, Eigen::Vector3d(0.8, 0.25, 0.1));
  for (const auto& o : world.obstacles) {
    EXPECT_EQ(o.color, Eigen::Vector3d(0.6, 0.6, 0.6)) << o.name;
  }
  // The task: the target unknown; its region holds every world vertex and
  // each face lies the margin beyond the extreme vertex on that side.
  ASSERT_TRUE(task.target.unknown);
  EXPECT_TRUE(task.target.mesh_W.triangles.empty());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& v : world.target.mesh_W.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::AlignedBox3d& region = task.target.unknown->region_W;
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(region.min()[a], lo[a] - 0.012, 1e-12) << a;
    EXPECT_NEAR(region.max()[a], hi[a] + 0.012, 1e-12) << a;
  }
  ASSERT_TRUE(task.target.unknown->color);
  const planner::HsvRange& h = *task.target.unknown->color;
  EXPECT_EQ(h.hue_min, 170);
  EXPECT_EQ(h.hue_max, 15);
  EXPECT_EQ(h.saturation_min, 100);
  EXPECT_EQ(h.saturation_max, 255);
  EXPECT_EQ(h.value_min, 30);
  EXPECT_EQ(h.value_max, 255);
  // Arm, C0, obstacles, contact, planner and camera blocks agree.
  for (const Scene* s : {&world, &task}) {
    EXPECT_EQ(s->arm.X_WBase.matrix(), ref.arm.X_WBase.matrix());
    ASSERT_EQ(s->arm.sections.size(), ref.arm.sections.size());
    for (size_t k = 0; k < ref.arm.sections.size(); ++k) {
      EXPECT_EQ(s->arm.sections[k].radius, ref.arm.sections[k].radius);
      EXPECT_EQ(s->arm.sections[k].length_max, ref.arm.sections[k].length_max);
      EXPECT_EQ(s->initial[k].length, ref.initial[k].length);
    }
    ASSERT_EQ(s->obstacles.size(), ref.obstacles.size());
    for (size_t i = 0; i < ref.obstacles.size(); ++i) {
      EXPECT_EQ(s->obstacles[i].name, ref.obstacles[i].name);
      EXPECT_EQ(s->obstacles[i].box_size, ref.obstacles[i].box_size);
      EXPECT_EQ(s->obstacles[i].X_WO.matrix(), ref.obstacles[i].X_WO.matrix());
    }
    EXPECT_EQ(s->contact.penetration_tolerance,
              ref.contact.penetration_tolerance);
    EXPECT_TRUE(s->camera.present);
    EXPECT_EQ(s->camera.width, ref.camera.width);
  }
}

// Every family twice, every arm: each scene loads, its C0 is feasible by
// brute force with the designed gaps, and the girth is 0.2–0.8 of reach.
TEST(SceneGeneratorTest, ScenesHoldTheDesignRulesByBruteForce) {
  SceneGenRequest req;
  req.count = 21;
  req.seed = 7;
  req.out_dir = TempDir("rules").string();
  const std::vector<GeneratedScene> gen = GenerateScenes(req);
  ASSERT_EQ(gen.size(), 21u);
  std::map<std::string, int> families, arms;
  for (const GeneratedScene& g : gen) {
    SCOPED_TRACE(g.name);
    ++families[ClutterFamilyName(g.family)];
    ++arms[std::to_string(g.arm_sections)];
    const Scene scene = planner::LoadScene(g.yaml_path);
    EXPECT_EQ(scene.arm.num_sections(), g.arm_sections);
    EXPECT_TRUE(scene.camera.present);
    double reach = 0.0;
    for (const auto& s : scene.arm.sections) reach += s.length_max;
    EXPECT_NEAR(reach, g.reach, 1e-9);

    // C0: contracted and straight.
    for (int k = 0; k < scene.arm.num_sections(); ++k) {
      EXPECT_EQ(scene.initial[k].length, scene.arm.sections[k].length_min);
      EXPECT_EQ(scene.initial[k].curvature, 0.0);
    }
    const auto samples = C0Samples(scene);
    const brute::BruteMesh target(scene.target.mesh_W);
    double target_gap = brute::kInf;
    for (int k = 0; k < scene.arm.num_sections(); ++k) {
      target_gap = std::min(target_gap, target.MinDistance(samples[k], 1.0) -
                                            scene.arm.sections[k].radius);
    }
    EXPECT_NEAR(target_gap, g.target_gap, 3e-4);
    EXPECT_GE(target_gap, 0.004 - 3e-4);
    EXPECT_LE(target_gap, 0.020 + 3e-4);

    std::map<std::string, double> designed;
    for (const ObstacleGap& o : g.arm_gaps) designed[o.name] = o.arm_gap;
    ASSERT_EQ(designed.size(), scene.obstacles.size());
    bool slot_seen = false;
    for (const planner::Obstacle& o : scene.obstacles) {
      const brute::BruteObstacle b(o);
      const double gap = ArmGap(scene, samples, b);
      EXPECT_GE(gap, 0.003 - 1e-4) << o.name;  // C0 feasible, with room.
      if (gap < 0.05) {
        EXPECT_NEAR(gap, designed.at(o.name), 3e-4) << o.name;
      }
      if (o.name == g.slot_obstacle) {
        slot_seen = true;
        EXPECT_GE(gap, 0.003 - 1e-4);
        EXPECT_LE(gap, 0.040 + 1e-4);
      }
      if (std::count(g.passage_obstacles.begin(), g.passage_obstacles.end(),
                     o.name)) {
        // Room for the base section to pass between obstacle and target.
        double d = brute::kInf;
        for (const auto& v : scene.target.mesh_W.vertices) {
          d = std::min(d, b.Distance(v));
        }
        EXPECT_GE(d, 2 * scene.arm.sections[0].radius + 0.003 - 1e-6) << o.name;
      }
    }
    EXPECT_TRUE(slot_seen);

    const double girth = GirthInArmPlane(scene);
    EXPECT_GE(girth, 0.2 * reach);
    EXPECT_LE(girth, 0.8 * reach);
    EXPECT_NEAR(girth, g.girth, 0.05 * g.girth);
  }
  EXPECT_EQ(families.size(), AllClutterFamilies().size());
  EXPECT_EQ(arms.size(), 3u);
}

TEST(SceneGeneratorTest, ResolutionPairsAreTheSameObject) {
  SceneGenRequest req;
  req.count = 6;
  req.seed = 11;
  req.pairs = true;
  req.out_dir = TempDir("pairs").string();
  const std::vector<GeneratedScene> gen = GenerateScenes(req);
  ASSERT_EQ(gen.size(), 12u);
  for (size_t i = 0; i < gen.size(); i += 2) {
    const GeneratedScene& c = gen[i];
    const GeneratedScene& f = gen[i + 1];
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.pair_key, f.pair_key);
    EXPECT_EQ(c.resolution, "coarse");
    EXPECT_EQ(f.resolution, "fine");
    const Scene sc = planner::LoadScene(c.yaml_path);
    const Scene sf = planner::LoadScene(f.yaml_path);
    EXPECT_GE(sf.target.mesh_W.num_triangles(), 10000);
    EXPECT_LT(sc.target.mesh_W.num_triangles(),
              sf.target.mesh_W.num_triangles());
    // Same arm, C0 and obstacles.
    EXPECT_TRUE(sc.arm.X_WBase.matrix() == sf.arm.X_WBase.matrix());
    EXPECT_EQ(sc.initial, sf.initial);
    ASSERT_EQ(sc.obstacles.size(), sf.obstacles.size());
    for (size_t k = 0; k < sc.obstacles.size(); ++k) {
      EXPECT_TRUE(sc.obstacles[k].X_WO.matrix() ==
                  sf.obstacles[k].X_WO.matrix());
    }
    // Same surface: each mesh's vertices lie within 5% of the size of the
    // other's surface (a 12-gon against a 180-gon: 3.4% of the radius).
    Eigen::AlignedBox3d box;
    box.setEmpty();
    for (const auto& v : sc.target.mesh_W.vertices) box.extend(v);
    const double size = box.sizes().maxCoeff();
    const brute::BruteMesh bc(sc.target.mesh_W), bf(sf.target.mesh_W);
    for (int k = 0; k < sf.target.mesh_W.num_vertices(); k += 37) {
      EXPECT_LT(bc.Distance(sf.target.mesh_W.vertices[k]), 0.05 * size);
    }
    for (int k = 0; k < sc.target.mesh_W.num_vertices(); ++k) {
      EXPECT_LT(bf.Distance(sc.target.mesh_W.vertices[k]), 0.05 * size);
    }
  }
}

}  // namespace
}  // namespace tendril::tools::scenes
