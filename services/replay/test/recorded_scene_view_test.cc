#include "tendril/replay/recorded_scene_view.h"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fastdds/rtps/common/SerializedPayload.h"
#include "tendril/mcap/mcap_reader.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/MeshBlocksPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/replay/recorded_run.h"
#include "tendril/services/mesh_blocks.h"

namespace tendril::replay {
namespace {

using nlohmann::json;

const std::string kSource = TENDRIL_SOURCE_DIR;
const std::string kRecording = kSource + "/tests/data/teapot_u_grasp.mcap";
const std::string kScene = kSource + "/tests/data/teapot_u_camera80.yaml";

const json* Entity(const json& update, const std::string& id) {
  for (const json& e : update["entities"]) {
    if (e["id"] == id) return &e;
  }
  return nullptr;
}

struct Drawn {
  std::uint64_t log_time;
  json update;
};

// Feeds every message of the committed recording, in log-time order, to a
// view; returns what it drew.
std::vector<Drawn> DrawCommitted(RecordedSceneView* view) {
  const mcap::McapReader reader = mcap::McapReader::Open(kRecording);
  std::vector<Drawn> drawn;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    const std::string& topic = reader.channels().at(m.channel_id).topic;
    if (auto u = view->Take(topic, m.data, m.log_time)) {
      drawn.push_back({m.log_time, json::parse(*u)});
    }
  });
  return drawn;
}

TEST(RecordedSceneViewTest, DrawsEveryKnotOfTheRequestedPlanAtItsLogTime) {
  const RecordedRun run = LoadRecordedRun(kRecording);
  RecordedSceneView view(kScene);
  const std::vector<Drawn> drawn = DrawCommitted(&view);
  EXPECT_TRUE(view.notes().empty()) << view.notes().front();
  ASSERT_EQ(drawn.size(), run.knots.size());
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    EXPECT_EQ(drawn[k].log_time, run.knots[k].log_time) << "knot " << k;
    const json* arm = Entity(drawn[k].update, "arm");
    ASSERT_NE(arm, nullptr) << "knot " << k;
    ASSERT_EQ((*arm)["lines"].size(),
              run.knots[k].msg.configuration().sections().size());
    // Contacts as the knot message lists them.
    const json* contacts = Entity(drawn[k].update, "contacts");
    ASSERT_NE(contacts, nullptr);
    ASSERT_EQ((*contacts)["spheres"].size(),
              run.knots[k].msg.contacts().size());
    for (std::size_t c = 0; c < run.knots[k].msg.contacts().size(); ++c) {
      const msg::Vector3& p = run.knots[k].msg.contacts()[c].point();
      const json& q = (*contacts)["spheres"][c]["pose"]["position"];
      EXPECT_DOUBLE_EQ(q["x"].get<double>(), p.x());
      EXPECT_DOUBLE_EQ(q["y"].get<double>(), p.y());
      EXPECT_DOUBLE_EQ(q["z"].get<double>(), p.z());
    }
    // The obstacles once, with the plan's first knot.
    EXPECT_EQ(Entity(drawn[k].update, "obstacles") != nullptr, k == 0);
  }
}

TEST(RecordedSceneViewTest, DrawsThePartialMeshAsRecordedWhenItChanged) {
  // Independently: the size of the newest recorded mesh (snapshot or delta
  // applied) at each knot's log time, from the messages in log order.
  const mcap::McapReader reader = mcap::McapReader::Open(kRecording);
  std::map<std::uint64_t, std::size_t> mesh_vertices_at;  // by log time
  services::ReceivedMesh mesh;
  std::size_t meshes = 0;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    const std::string& topic = reader.channels().at(m.channel_id).topic;
    if (topic == "/tendril/perception/mesh") {
      msg::PartialMesh pm;
      ASSERT_TRUE(DecodePartialMesh(m.data, &pm));
      services::ApplyMeshMsg(pm, &mesh);
      ++meshes;
    } else if (topic == "/tendril/planner/knots") {
      mesh_vertices_at[m.log_time] = mesh.mesh_W.vertices.size();
    }
  });
  ASSERT_GT(meshes, 1u);
  RecordedSceneView view(kScene);
  const std::vector<Drawn> drawn = DrawCommitted(&view);
  int with_mesh = 0;
  for (const Drawn& d : drawn) {
    const json* m = Entity(d.update, "partial_mesh");
    if (m == nullptr) continue;
    ++with_mesh;
    const json& t = (*m)["triangles"].at(0);
    EXPECT_EQ(t["points"].size(), mesh_vertices_at.at(d.log_time));
    EXPECT_EQ(t["colors"].size(), t["points"].size());
  }
  // Drawn when it changed: at least once, at most once per mesh message
  // (and the first knot's, if a mesh came before it).
  EXPECT_GE(with_mesh, 1);
  EXPECT_LE(with_mesh, static_cast<int>(meshes) + 1);
}

TEST(RecordedSceneViewTest, WithoutItsSceneNothingIsDrawnAndANoteSaysWhy) {
  RecordedSceneView view(kSource + "/no/such/scene.yaml");
  EXPECT_TRUE(DrawCommitted(&view).empty());
  ASSERT_EQ(view.notes().size(), 1u);
  EXPECT_NE(view.notes()[0].find("no/such/scene.yaml"), std::string::npos)
      << view.notes()[0];
}

// A message as its CDR payload (encapsulation included).
template <class PubSub, class T>
std::vector<std::uint8_t> Encode(T m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

// One block of one triangle near x, with `observed` observations per vertex.
services::MeshBlockData Block(std::uint32_t id, double x,
                              std::uint32_t observed) {
  services::MeshBlockData b;
  b.block_id = id;
  b.edge_ids = {10 * id + 1, 10 * id + 2, 10 * id + 3};
  b.vertices_W = {{x, 0, 0}, {x + 0.01, 0, 0}, {x, 0.01, 0}};
  b.observations = {observed, observed, observed};
  b.triangles = {{0, 1, 2}};
  return b;
}

TEST(RecordedSceneViewTest, DrawsTheFusedMeshAtTheKnotsItWasHandedOver) {
  // A task scene's run: mesh blocks instead of partial meshes. Frame 1
  // adds an observed block, frame 2 an unseen one, both recorded before
  // knot 0, whose view names frame 1: knot 0 draws one triangle (green),
  // not the later frame's; knot 1 (no new view) draws none; knot 2 (view
  // of frame 2) both, the new one grey.
  const std::string task = kSource + "/deploy/scenes/pairs/teapot_u.task.yaml";
  const planner::Scene scene = planner::LoadScene(task);
  RecordedSceneView view;
  msg::GraspRequest request;
  request.plan_id(5);
  request.scene(task);
  EXPECT_FALSE(view.Take("/tendril/planner/request",
                         Encode<msg::GraspRequestPubSubType>(request), 1));
  std::vector<msg::MeshBlocks> blocks =
      services::ToMeshBlocksSnapshot({}, 4, 1, 1, 2000);
  blocks.push_back(services::ToMeshBlocksDelta({Block(0, 0.0, 2)}, 4, 2));
  blocks.back().frames(1);
  blocks.push_back(services::ToMeshBlocksDelta({Block(1, 0.1, 0)}, 4, 3));
  blocks.back().frames(2);
  for (const msg::MeshBlocks& b : blocks) {
    EXPECT_FALSE(view.Take("/tendril/perception/mesh_blocks",
                           Encode<msg::MeshBlocksPubSubType>(b), 2));
  }
  std::vector<json> drawn;
  for (std::uint32_t k = 0; k < 3; ++k) {
    planner::PlannedKnot knot;
    knot.index = static_cast<int>(k);
    knot.C = scene.initial;
    knot.moved_section = k == 0 ? -1 : 0;
    msg::KnotConfiguration m = services::ToMsg(knot, 5, {});
    m.view().updated(k != 1);
    m.view().frames(k == 0 ? 1 : 2);
    const auto u =
        view.Take("/tendril/planner/knots",
                  Encode<msg::KnotConfigurationPubSubType>(m), 10 + k);
    ASSERT_TRUE(u.has_value()) << "knot " << k;
    drawn.push_back(json::parse(*u));
  }
  EXPECT_TRUE(view.notes().empty()) << view.notes().front();
  const json* first = Entity(drawn[0], "partial_mesh");
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->at("triangles").at(0)["indices"].size(), 3u);
  EXPECT_EQ(first->at("triangles").at(0)["points"].size(), 3u);
  EXPECT_EQ(Entity(drawn[1], "partial_mesh"), nullptr);
  const json* third = Entity(drawn[2], "partial_mesh");
  ASSERT_NE(third, nullptr);
  const json& t = third->at("triangles").at(0);
  ASSERT_EQ(t["indices"].size(), 6u);
  ASSERT_EQ(t["colors"].size(), 6u);
  // Vertices by edge id: block 0's (observed) first, then block 1's.
  EXPECT_NE(t["colors"][0], t["colors"][5]);
  EXPECT_EQ(t["colors"][0], first->at("triangles").at(0)["colors"][0]);
  EXPECT_DOUBLE_EQ(t["points"][5]["y"].get<double>(), 0.01f);
}

TEST(RecordedSceneViewTest, KnotsBeforeAnyRequestAndGarbageAreNotDrawn) {
  RecordedSceneView view(kScene);
  const std::vector<std::uint8_t> garbage = {0, 1, 0, 0, 9, 9};
  EXPECT_FALSE(view.Take("/tendril/planner/knots", garbage, 1));
  EXPECT_FALSE(view.Take("/tendril/arm/state", garbage, 2));
  ASSERT_EQ(view.notes().size(), 1u);
  EXPECT_NE(view.notes()[0].find("knot did not decode"), std::string::npos);
}

}  // namespace
}  // namespace tendril::replay
