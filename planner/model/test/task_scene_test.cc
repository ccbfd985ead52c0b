// Task scenes (unknown target with a region box and an optional colour),
// world scenes and object colours (scene-format.md), and the world/task
// pairs shipped in deploy/scenes/pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "tendril/model/io/scene_loader.h"

namespace tendril::planner {
namespace {

const std::string kData =
    std::string(TENDRIL_SOURCE_DIR) + "/planner/model/test/data";
const std::string kPairs =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/pairs";

// A task scene. Line numbers are referred to below: keep them.
const char kTask[] = R"(format: tendril-scene/1
name: task
arm:
  base: {position: [0.0, -0.5, 0.1], rpy: [1.5708, 0.0, 0.0]}
  sections:
    - {radius: 0.02, length: [0.10, 0.25], curvature_max: 15.0}
  initial:
    - {length: 0.10, curvature: 0.0, phi: 0.0}
target:
  name: mug
  unknown:
    region:
      center: [0.0, 0.0, 0.08]
      size: [0.24, 0.22, 0.20]
    color:
      hue: [170, 10]
      saturation: [120, 255]
      value: [40, 250]
obstacles:
  - name: wall
    box: [0.5, 0.02, 0.3]
    pose: {position: [0, 0.3, 0.15], rpy: [0, 0, 0]}
    color: [0.1, 0.2, 0.3]
)";

std::string Replace(const std::string& text, const std::string& from,
                    const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the scene";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

Scene Parse(const std::string& text) {
  return ParseScene(text, "task.yaml", kData);
}

void ExpectError(const std::string& text, int line, const std::string& key,
                 const std::string& fragment) {
  try {
    Parse(text);
    ADD_FAILURE() << "no SceneError; expected " << key << " at line " << line;
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.key(), key) << what;
    const std::string prefix =
        "task.yaml:" + std::to_string(line) + ": " + key + ": ";
    EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
    EXPECT_NE(what.find(fragment), std::string::npos)
        << "'" << fragment << "' not in: " << what;
  }
}

TEST(TaskSceneTest, UnknownTargetHasRegionAndColourButNoMesh) {
  const Scene scene = Parse(kTask);
  EXPECT_EQ(scene.target.name, "mug");
  ASSERT_TRUE(scene.target.unknown.has_value());
  EXPECT_EQ(scene.target.mesh_W.num_vertices(), 0);
  const Eigen::AlignedBox3d& box = scene.target.unknown->region_W;
  EXPECT_NEAR(box.min().x(), -0.12, 1e-12);
  EXPECT_NEAR(box.max().x(), 0.12, 1e-12);
  EXPECT_NEAR(box.min().y(), -0.11, 1e-12);
  EXPECT_NEAR(box.max().y(), 0.11, 1e-12);
  EXPECT_NEAR(box.min().z(), -0.02, 1e-12);
  EXPECT_NEAR(box.max().z(), 0.18, 1e-12);
  ASSERT_TRUE(scene.target.unknown->color.has_value());
  const HsvRange& c = *scene.target.unknown->color;
  EXPECT_EQ(c.hue_min, 170);  // Wraps through 0.
  EXPECT_EQ(c.hue_max, 10);
  EXPECT_EQ(c.saturation_min, 120);
  EXPECT_EQ(c.saturation_max, 255);
  EXPECT_EQ(c.value_min, 40);
  EXPECT_EQ(c.value_max, 250);
  ASSERT_EQ(scene.obstacles.size(), 1u);
  EXPECT_EQ(scene.obstacles[0].color, Eigen::Vector3d(0.1, 0.2, 0.3));
}

TEST(TaskSceneTest, ColourIsOptionalAndPartialRangesDefaultToFull) {
  Scene scene = Parse(Replace(kTask,
                              "    color:\n      hue: [170, 10]\n"
                              "      saturation: [120, 255]\n"
                              "      value: [40, 250]\n",
                              ""));
  ASSERT_TRUE(scene.target.unknown.has_value());
  EXPECT_FALSE(scene.target.unknown->color.has_value());
  scene = Parse(Replace(Replace(kTask, "      saturation: [120, 255]\n", ""),
                        "      value: [40, 250]\n", ""));
  ASSERT_TRUE(scene.target.unknown->color.has_value());
  EXPECT_EQ(scene.target.unknown->color->saturation_min, 0);
  EXPECT_EQ(scene.target.unknown->color->saturation_max, 255);
  EXPECT_EQ(scene.target.unknown->color->value_min, 0);
  EXPECT_EQ(scene.target.unknown->color->value_max, 255);
}

TEST(TaskSceneTest, DefaultColours) {
  const Scene scene = Parse(Replace(kTask, "    color: [0.1, 0.2, 0.3]\n", ""));
  EXPECT_EQ(scene.target.color, Eigen::Vector3d(0.80, 0.25, 0.10));
  EXPECT_EQ(scene.obstacles[0].color, Eigen::Vector3d(0.60, 0.60, 0.60));
}

TEST(TaskSceneTest, MeshTargetTakesAColour) {
  const std::string mesh_target =
      "target:\n  mesh: tetra.obj\n  color: [0.2, 0.9, 0.4]\nobstacles:\n";
  const std::string text(kTask);
  const Scene scene = Parse(text.substr(0, text.find("target:")) + mesh_target +
                            text.substr(text.find("  - name: wall")));
  EXPECT_FALSE(scene.target.unknown.has_value());
  EXPECT_EQ(scene.target.mesh_W.num_triangles(), 4);
  EXPECT_EQ(scene.target.color, Eigen::Vector3d(0.2, 0.9, 0.4));
}

TEST(TaskSceneErrorTest, MeshAndUnknownAreExclusive) {
  ExpectError(
      Replace(kTask, "  name: mug\n", "  name: mug\n  mesh: tetra.obj\n"), 12,
      "target.unknown", "exactly one of mesh and unknown");
  ExpectError(Replace(kTask, "  name: mug\n", "  name: mug\n  scale: 0.1\n"),
              11, "target.scale", "goes with mesh only");
  ExpectError(Replace(kTask, "  name: mug\n", "  name: mug\n  mesh_index: 1\n"),
              11, "target.mesh_index", "goes with mesh only");
  ExpectError(
      Replace(kTask, "  name: mug\n",
              "  name: mug\n  pose: {position: [0, 0, 0], rpy: [0, 0, 0]}\n"),
      11, "target.pose", "goes with mesh only");
  const std::string text(kTask);
  ExpectError(text.substr(0, text.find("  unknown:")) +
                  text.substr(text.find("obstacles:")),
              9, "target.mesh", "missing required key");
}

TEST(TaskSceneErrorTest, RegionIsRequiredAndStrict) {
  ExpectError(Replace(kTask,
                      "    region:\n      center: [0.0, 0.0, 0.08]\n"
                      "      size: [0.24, 0.22, 0.20]\n",
                      ""),
              11, "target.unknown.region", "missing required key");
  ExpectError(Replace(kTask, "      size: [0.24, 0.22, 0.20]\n", ""), 12,
              "target.unknown.region.size", "missing required key");
  ExpectError(Replace(kTask, "      center: [0.0, 0.0, 0.08]\n", ""), 12,
              "target.unknown.region.center", "missing required key");
  ExpectError(Replace(kTask, "size: [0.24, 0.22, 0.20]", "size: [0.24, 0.22]"),
              14, "target.unknown.region.size", "a list of 2");
  ExpectError(
      Replace(kTask, "center: [0.0, 0.0, 0.08]", "center: [0, .nan, 0]"), 13,
      "target.unknown.region.center[1]", "finite");
  ExpectError(Replace(kTask, "      size: [0.24, 0.22, 0.20]\n",
                      "      size: [0.24, 0.22, 0.20]\n      radius: 1\n"),
              15, "target.unknown.region.radius", "unknown key");
  ExpectError(Replace(kTask, "    region:\n", "    regoin:\n"), 12,
              "target.unknown.regoin", "unknown key");
}

TEST(TaskSceneErrorTest, RegionOfZeroOrNegativeSizeIsRefused) {
  ExpectError(
      Replace(kTask, "size: [0.24, 0.22, 0.20]", "size: [0.24, 0, 0.20]"), 14,
      "target.unknown.region.size", "must be positive");
  ExpectError(
      Replace(kTask, "size: [0.24, 0.22, 0.20]", "size: [-0.1, 0.22, 0.20]"),
      14, "target.unknown.region.size", "must be positive");
}

TEST(TaskSceneErrorTest, HsvRangesAreChecked) {
  ExpectError(Replace(kTask, "hue: [170, 10]", "hue: [170, 180]"), 16,
              "target.unknown.color.hue[1]", "must be in [0, 179]");
  ExpectError(Replace(kTask, "hue: [170, 10]", "hue: [1.5, 10]"), 16,
              "target.unknown.color.hue[0]", "expected an integer");
  ExpectError(
      Replace(kTask, "saturation: [120, 255]", "saturation: [120, 256]"), 17,
      "target.unknown.color.saturation[1]", "must be in [0, 255]");
  ExpectError(
      Replace(kTask, "saturation: [120, 255]", "saturation: [200, 100]"), 17,
      "target.unknown.color.saturation", "greater than max");
  ExpectError(Replace(kTask, "value: [40, 250]", "value: [40]"), 18,
              "target.unknown.color.value", "a list of 1");
  ExpectError(Replace(kTask, "      hue: [170, 10]\n", ""), 15,
              "target.unknown.color.hue", "missing required key");
  ExpectError(Replace(kTask, "value: [40, 250]", "valeu: [40, 250]"), 18,
              "target.unknown.color.valeu", "unknown key");
}

TEST(TaskSceneErrorTest, RgbColoursAreChecked) {
  ExpectError(
      Replace(kTask, "color: [0.1, 0.2, 0.3]", "color: [0.1, 1.2, 0.3]"), 23,
      "obstacles[0].color", "must lie in [0, 1]");
  ExpectError(Replace(kTask, "color: [0.1, 0.2, 0.3]", "color: red"), 23,
              "obstacles[0].color", "expected a list of 3 numbers");
  ExpectError(
      Replace(kTask, "  name: mug\n", "  name: mug\n  color: [0, 0, -1]\n"), 11,
      "target.color", "must lie in [0, 1]");
}

// The world/task pairs: each task loads with an unknown target, its world
// holds the target's mesh inside the task's region, and the arm, contact,
// planner and camera blocks agree.
struct Pair {
  Scene world, task;
};

Pair LoadPair(const std::string& name) {
  return {LoadScene(kPairs + "/" + name + ".world.yaml"),
          LoadScene(kPairs + "/" + name + ".task.yaml")};
}

class ScenePairTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenePairTest, TaskLacksTheMeshWorldHasItInsideTheRegion) {
  const Pair p = LoadPair(GetParam());
  ASSERT_TRUE(p.task.target.unknown.has_value());
  EXPECT_EQ(p.task.target.mesh_W.num_vertices(), 0);
  EXPECT_FALSE(p.world.target.unknown.has_value());
  ASSERT_GT(p.world.target.mesh_W.num_triangles(), 0);
  const Eigen::AlignedBox3d& region = p.task.target.unknown->region_W;
  for (const auto& v : p.world.target.mesh_W.vertices) {
    ASSERT_TRUE(region.contains(v)) << v.transpose();
  }
  // The region is a loose box, not the exact bound: no more than 5 cm slack.
  Eigen::AlignedBox3d bound;
  for (const auto& v : p.world.target.mesh_W.vertices) bound.extend(v);
  EXPECT_LT((region.sizes() - bound.sizes()).maxCoeff(), 0.10);
  EXPECT_EQ(p.task.target.name, p.world.target.name);
}

TEST_P(ScenePairTest, SameArmContactPlannerAndCamera) {
  const Pair p = LoadPair(GetParam());
  EXPECT_TRUE(p.world.arm.X_WBase.isApprox(p.task.arm.X_WBase));
  ASSERT_EQ(p.world.arm.sections.size(), p.task.arm.sections.size());
  for (size_t i = 0; i < p.world.arm.sections.size(); ++i) {
    EXPECT_EQ(p.world.arm.sections[i].radius, p.task.arm.sections[i].radius);
    EXPECT_EQ(p.world.arm.sections[i].length_max,
              p.task.arm.sections[i].length_max);
    EXPECT_EQ(p.world.initial[i].length, p.task.initial[i].length);
    EXPECT_EQ(p.world.initial[i].curvature, p.task.initial[i].curvature);
  }
  EXPECT_EQ(p.world.contact.distance, p.task.contact.distance);
  EXPECT_EQ(p.world.contact.friction, p.task.contact.friction);
  EXPECT_EQ(p.world.planner.strategy, p.task.planner.strategy);
  EXPECT_EQ(p.world.camera.present, p.task.camera.present);
  EXPECT_TRUE(p.task.camera.present) << "fusion needs the tip camera";
  EXPECT_EQ(p.world.camera.width, p.task.camera.width);
  EXPECT_EQ(p.world.camera.fov_y, p.task.camera.fov_y);
}

TEST_P(ScenePairTest, TaskObstaclesAreWorldObstacles) {
  const Pair p = LoadPair(GetParam());
  for (const Obstacle& t : p.task.obstacles) {
    const auto it =
        std::find_if(p.world.obstacles.begin(), p.world.obstacles.end(),
                     [&](const Obstacle& w) { return w.name == t.name; });
    ASSERT_NE(it, p.world.obstacles.end()) << t.name;
    EXPECT_TRUE(it->X_WO.isApprox(t.X_WO)) << t.name;
    EXPECT_EQ(it->box_size, t.box_size) << t.name;
    EXPECT_EQ(it->cylinder_radius, t.cylinder_radius) << t.name;
  }
  EXPECT_GE(p.world.obstacles.size(), p.task.obstacles.size());
}

INSTANTIATE_TEST_SUITE_P(Pairs, ScenePairTest,
                         ::testing::Values("teapot_u", "duck_posts",
                                           "bottle_bin", "teapot_clutter"));

TEST(ScenePairTest, ClutterWorldHasAnObstacleItsTaskLacks) {
  const Pair p = LoadPair("teapot_clutter");
  std::set<std::string> task_names;
  for (const Obstacle& o : p.task.obstacles) task_names.insert(o.name);
  int unmodelled = 0;
  for (const Obstacle& o : p.world.obstacles) {
    unmodelled += task_names.count(o.name) == 0;
  }
  EXPECT_GE(unmodelled, 1);
}

TEST(ScenePairTest, EveryShippedPairIsListed) {
  std::set<std::string> worlds, tasks;
  for (const auto& e : std::filesystem::directory_iterator(kPairs)) {
    const std::string f = e.path().filename();
    const auto cut = [&](const std::string& suffix) {
      return f.size() > suffix.size() &&
             f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (cut(".world.yaml")) worlds.insert(f.substr(0, f.size() - 11));
    if (cut(".task.yaml")) tasks.insert(f.substr(0, f.size() - 10));
  }
  EXPECT_EQ(worlds, tasks);
  EXPECT_EQ(worlds, (std::set<std::string>{"bottle_bin", "duck_posts",
                                           "teapot_clutter", "teapot_u"}));
}

}  // namespace
}  // namespace tendril::planner
