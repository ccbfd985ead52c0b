#include "tendril/scene_view/foxglove_scene.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "tendril/mcap/mcap_reader.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/io/world_export.h"
#include "tendril/model/kinematics.h"

namespace tendril::scene_view {
namespace {

using nlohmann::json;

const std::string kScene =
    std::string(TENDRIL_SOURCE_DIR) + "/tests/data/teapot_u_camera80.yaml";

Eigen::Vector3d P(const json& p) {
  return {p["x"].get<double>(), p["y"].get<double>(), p["z"].get<double>()};
}

const json& EntityNamed(const json& update, const std::string& id) {
  for (const json& e : update["entities"]) {
    if (e["id"] == id) return e;
  }
  static const json none;
  ADD_FAILURE() << "no entity " << id;
  return none;
}

planner::PlannedKnot StraightKnot(const planner::Scene& scene, double s) {
  planner::PlannedKnot knot;
  knot.C.assign(scene.arm.num_sections(), {s, 0.0, 0.0});
  return knot;
}

TEST(SceneUpdateJsonTest, TheArmIsALineStripPerSectionAlongItsBackbone) {
  const planner::Scene scene = planner::LoadScene(kScene);
  const double s = 0.05;
  const json u = json::parse(SceneUpdateJson(scene, StraightKnot(scene, s),
                                             nullptr, false, 3'000'000'123));
  const json& arm = EntityNamed(u, "arm");
  EXPECT_EQ(arm["frame_id"], "world");
  EXPECT_EQ(arm["timestamp"]["sec"], 3);
  EXPECT_EQ(arm["timestamp"]["nsec"], 123);
  ASSERT_EQ(arm["lines"].size(), std::size_t(scene.arm.num_sections()));
  // A straight arm runs along the base's z axis: section k from k·s to
  // (k+1)·s.
  const Eigen::Vector3d base = scene.arm.X_WBase.translation();
  const Eigen::Vector3d z = scene.arm.X_WBase.linear().col(2);
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    const json& line = arm["lines"][k];
    EXPECT_EQ(line["type"], 0);  // LINE_STRIP
    EXPECT_DOUBLE_EQ(line["thickness"].get<double>(),
                     2.0 * scene.arm.sections[k].radius);
    const json& points = line["points"];
    ASSERT_EQ(points.size(), 17u);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d want = base + z * s * (k + i / 16.0);
      EXPECT_LT((P(points[i]) - want).norm(), 1e-12) << k << " " << i;
    }
  }
  // No mesh, no obstacles asked for; the contacts entity is there, empty.
  for (const json& e : u["entities"]) {
    EXPECT_NE(e["id"], "partial_mesh");
    EXPECT_NE(e["id"], "obstacles");
  }
  EXPECT_TRUE(EntityNamed(u, "contacts")["spheres"].empty());
}

TEST(SceneUpdateJsonTest, ABentArmEndsAtItsTipsAndContactsAreSpheres) {
  const planner::Scene scene = planner::LoadScene(kScene);
  planner::PlannedKnot knot = StraightKnot(scene, 0.06);
  knot.C[0] = {0.06, 8.0, 0.7};
  knot.C.back() = {0.05, 12.0, -1.1};
  planner::Contact c;
  c.point_W = Eigen::Vector3d(0.1, -0.2, 0.3);
  knot.contacts = {c, c};
  const json u = json::parse(SceneUpdateJson(scene, knot, nullptr, false, 0));
  const std::vector<Eigen::Vector3d> tips =
      planner::TipPoints(scene.arm, knot.C);
  const json& lines = EntityNamed(u, "arm")["lines"];
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    EXPECT_LT((P(lines[k]["points"].back()) - tips[k]).norm(), 1e-12);
    if (k > 0) {
      EXPECT_LT((P(lines[k]["points"].front()) - tips[k - 1]).norm(), 1e-12);
    }
  }
  const json& spheres = EntityNamed(u, "contacts")["spheres"];
  ASSERT_EQ(spheres.size(), 2u);
  EXPECT_LT((P(spheres[0]["pose"]["position"]) - c.point_W).norm(), 1e-15);
}

TEST(SceneUpdateJsonTest, TheMeshIsColouredByVisibilityAndObstaclesAreWhole) {
  const planner::Scene scene = planner::LoadScene(kScene);
  planner::TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  mesh.visible = {1, 0, 0, 1};
  const json u = json::parse(
      SceneUpdateJson(scene, StraightKnot(scene, 0.05), &mesh, true, 0));
  const json& tri = EntityNamed(u, "partial_mesh")["triangles"].at(0);
  EXPECT_EQ(tri["indices"], json({0, 1, 2, 1, 3, 2}));
  ASSERT_EQ(tri["points"].size(), 4u);
  ASSERT_EQ(tri["colors"].size(), 4u);
  EXPECT_EQ(tri["colors"][0], tri["colors"][3]);  // Both observed.
  EXPECT_EQ(tri["colors"][1], tri["colors"][2]);  // Both unseen.
  EXPECT_NE(tri["colors"][0], tri["colors"][1]);
  const json& obstacles = EntityNamed(u, "obstacles")["triangles"];
  ASSERT_EQ(obstacles.size(), scene.obstacles.size());
  ASSERT_FALSE(scene.obstacles.empty());
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const planner::TriangleMesh m = planner::ObstacleMesh(scene.obstacles[i]);
    EXPECT_EQ(obstacles[i]["indices"].size(), 3u * m.triangles.size());
    EXPECT_EQ(obstacles[i]["points"].size(), m.vertices.size());
  }
}

TEST(SceneMcapWriterTest, WritesOneSceneUpdatePerKnotWithItsSchema) {
  const planner::Scene scene = planner::LoadScene(kScene);
  const std::string path = testing::TempDir() + "/scene_view.mcap";
  {
    SceneMcapWriter w(path, scene);
    for (int k = 0; k < 3; ++k) {
      w.Write(StraightKnot(scene, 0.02 + 0.01 * k), nullptr, 1000 + k);
    }
    EXPECT_EQ(w.messages(), 3u);
  }
  const auto reader = mcap::McapReader::Open(path);
  ASSERT_EQ(reader.channels().size(), 1u);
  const auto& channel = reader.channels().begin()->second;
  EXPECT_EQ(channel.topic, kSceneTopic);
  EXPECT_EQ(channel.message_encoding, "json");
  int n = 0;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    EXPECT_EQ(m.log_time, 1000u + n);
    const json u = json::parse(std::string(m.data.begin(), m.data.end()));
    // The obstacles go once, with the first knot.
    bool has_obstacles = false;
    for (const json& e : u["entities"]) has_obstacles |= e["id"] == "obstacles";
    EXPECT_EQ(has_obstacles, n == 0);
    ++n;
  });
  EXPECT_EQ(n, 3);
  EXPECT_EQ(json::parse(SceneUpdateJsonSchema())["title"], kSceneSchemaName);
}

}  // namespace
}  // namespace tendril::scene_view
