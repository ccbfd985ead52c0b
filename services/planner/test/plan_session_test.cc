#include "tendril/planner_service/plan_session.h"

#include <gtest/gtest.h>

#include <deque>
#include <stdexcept>
#include <string>
#include <vector>

#if TENDRIL_HAVE_FUSION
#include <fcl/geometry/shape/box.h>
#include <fcl/narrowphase/collision.h>
#include <octomap/OcTree.h>

#include <sstream>
#endif

namespace tendril::planner_service {
namespace {

// A scripted world on a fake clock: each Take* without data advances the
// clock by its timeout, so waits end without real time passing.
class FakeLink : public SessionLink {
 public:
  struct Timed {
    double at_s;
    ExecutorProgress progress;
  };
  struct TimedMesh {
    double at_s;
    MeshSample sample;
    planner::TriangleMesh mesh;
  };

  void PublishKnot(const planner::PlannedKnot& knot,
                   const planner::PlanMetrics& so_far,
                   const KnotView& view) override {
    knots.push_back(knot.index);
    views.push_back(view);
    metrics.push_back(so_far);
    knot_times.push_back(now_s);
  }
  void PublishStatus(SessionState state, const std::string& message,
                     const planner::PlanMetrics&) override {
    statuses.push_back({state, message});
  }
  std::optional<ExecutorProgress> TakeExecutorStatus(double timeout) override {
    if (!executor.empty() && executor.front().at_s <= now_s + timeout) {
      now_s = std::max(now_s, executor.front().at_s);
      ExecutorProgress p = executor.front().progress;
      executor.pop_front();
      return p;
    }
    now_s += timeout;
    return std::nullopt;
  }
  std::optional<MeshSample> TakeMesh(double timeout) override {
    ++mesh_takes;
    if (!meshes.empty() && meshes.front().at_s <= now_s + timeout) {
      now_s = std::max(now_s, meshes.front().at_s);
      TimedMesh m = meshes.front();
      meshes.pop_front();
      if (m.sample.applied) current = m.mesh;
      return m.sample;
    }
    now_s += timeout;
    return std::nullopt;
  }
  const planner::TriangleMesh* mesh() const override {
    return current.num_vertices() > 0 ? &current : nullptr;
  }
  std::optional<ObstacleMap> TakeObstacles() override {
    if (maps.empty() || maps.front().first > now_s) return std::nullopt;
    ObstacleMap m = maps.front().second;
    maps.pop_front();
    return m;
  }
  double MonotonicSeconds() override { return now_s; }
  std::int64_t NowNanoseconds() override {
    return static_cast<std::int64_t>(now_s * 1e9);
  }
  bool StopRequested() override { return now_s > 1000.0; }
  void Log(const std::string& line) override { log.push_back(line); }

  double now_s = 0.0;
  std::deque<Timed> executor;
  std::deque<TimedMesh> meshes;
  std::deque<std::pair<double, ObstacleMap>> maps;
  planner::TriangleMesh current;
  std::vector<int> knots;
  std::vector<planner::PlanMetrics> metrics;
  std::vector<KnotView> views;
  std::vector<double> knot_times;
  std::vector<std::pair<SessionState, std::string>> statuses;
  std::vector<std::string> log;
  int mesh_takes = 0;
};

planner::Scene OneSectionScene() {
  planner::Scene scene;
  scene.arm.sections = {{0.02, 0.1, 0.3, 10.0, -3.0, 3.0}};
  scene.target.mesh_W.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  scene.target.mesh_W.triangles = {{0, 1, 2}};
  scene.target.mesh_W.visible = {0, 0, 0};
  return scene;
}

planner::PlannedKnot Knot(int index, double length) {
  planner::PlannedKnot k;
  k.index = index;
  k.C = {{length, 0.0, 0.0}};
  k.planning_time_s = 0.001;
  k.collision_checks = 10;
  return k;
}

planner::TriangleMesh Seen(std::vector<std::uint8_t> visible) {
  planner::TriangleMesh m = OneSectionScene().target.mesh_W;
  m.visible = std::move(visible);
  return m;
}

TEST(PlanSessionTest, PublishesEachKnotWithTheMetricsItCarries) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.mesh_visibility = false;
  o.lookahead = 1;
  link.executor = {{0.0, {0, 0, ""}}, {0.0, {1, 0, ""}}, {0.0, {2, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  for (int k = 0; k <= 2; ++k) {
    planner::PlannedKnot knot = Knot(k, 0.1 + 0.01 * k);
    knot.so_far.knots = k;
    knot.so_far.path_length_m = 0.01 * k;
    session.OnKnot(knot, &update);
  }
  EXPECT_EQ(link.knots, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(link.metrics.size(), 3u);
  EXPECT_EQ(link.metrics[2].knots, 2);
  EXPECT_EQ(link.metrics[2].path_length_m, 0.02);
  EXPECT_EQ(session.metrics().knots, 2);
  EXPECT_FALSE(update.has_visibility);  // Everything visible: no updates.
}

TEST(PlanSessionTest, WaitsUntilTheExecutorIsWithinTheLookahead) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.mesh_visibility = false;
  o.lookahead = 1;
  // The arm reaches knot 1 only at t = 5 s, silent before: after 1 s the
  // status says the plan waits for it.
  link.executor = {{5.0, {1, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);  // C0: nothing to wait for.
  EXPECT_EQ(link.now_s, 0.0);
  session.OnKnot(Knot(1, 0.11), &update);  // Needs knot 0 reached.
  session.OnKnot(Knot(2, 0.12), &update);  // Needs knot 1 reached.
  EXPECT_GE(link.now_s, 5.0);
  bool paused = false;
  for (const auto& [state, message] : link.statuses) {
    paused = paused || (state == SessionState::kPaused &&
                        message.find("executor") != std::string::npos);
  }
  EXPECT_TRUE(paused);
}

TEST(PlanSessionTest, ARejectedKnotEndsThePlan) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.mesh_visibility = false;
  link.executor = {{0.0, {0, 2, ""}}, {0.1, {0, 3, "rejected knot 1: jump"}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);
  session.OnKnot(Knot(1, 0.11), &update);
  EXPECT_FALSE(session.StopRequested());  // 2 rejected before this plan.
  session.OnKnot(Knot(2, 0.12), &update);
  EXPECT_TRUE(session.StopRequested());
  EXPECT_NE(session.failure().find("rejected knot 1"), std::string::npos);
}

TEST(PlanSessionTest, VisibilityOnlyGrowsAndWaitsForAFreshView) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  // A snapshot seeing vertex 0, then (after the knot) a view from after
  // the knot seeing vertex 2 only, from a restarted perception service.
  FakeLink::TimedMesh first{0.0, {true, 0}, Seen({1, 0, 0})};
  FakeLink::TimedMesh later{0.2, {true, 150'000'000}, Seen({0, 0, 1})};
  link.meshes = {first, later};
  link.executor = {{0.0, {0, 0, ""}}, {0.1, {1, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);
  // Waited for a view stamped after the knot was reached (t = 0): the
  // first one (stamp 0) counts already; the fresh-view wait took it.
  ASSERT_TRUE(update.has_visibility);
  EXPECT_EQ(update.visible, (std::vector<std::uint8_t>{1, 0, 0}));
  link.now_s = 0.1;
  planner::TargetUpdate next;
  session.OnKnot(Knot(1, 0.11), &next);
  ASSERT_TRUE(next.has_visibility);
  EXPECT_EQ(next.visible, (std::vector<std::uint8_t>{1, 0, 1}));
}

TEST(PlanSessionTest, ANewGeometryIsHandedOverWhole) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  planner::TriangleMesh bigger = Seen({1, 1, 1});
  bigger.vertices.push_back({1, 1, 0});
  bigger.visible.push_back(1);
  bigger.triangles.push_back({1, 3, 2});
  link.meshes = {{0.0, {true, 0}, bigger}};
  link.executor = {{0.0, {0, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);
  EXPECT_TRUE(update.has_mesh);
  EXPECT_EQ(update.mesh_W.num_vertices(), 4);
}

TEST(PlanSessionTest, PausesWithoutPerceptionAndResumesWhenItIsBack) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  o.perception_timeout_s = 3.0;
  // One snapshot at t = 0, then silence until t = 20 s.
  link.meshes = {{0.0, {true, 0}, Seen({1, 0, 0})},
                 {20.0, {true, 20'000'000'000}, Seen({1, 1, 0})}};
  link.executor = {{0.0, {0, 0, ""}}, {4.0, {1, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);
  link.now_s = 4.0;  // Silent for more than 3 s.
  planner::TargetUpdate next;
  session.OnKnot(Knot(1, 0.11), &next);
  EXPECT_GE(link.now_s, 20.0);  // It waited for perception.
  bool paused = false, resumed = false;
  for (const auto& [state, message] : link.statuses) {
    if (state == SessionState::kPaused &&
        message.find("perception") != std::string::npos) {
      paused = true;
    } else if (paused && state == SessionState::kProbing) {
      resumed = true;
    }
  }
  EXPECT_TRUE(paused);
  EXPECT_TRUE(resumed);
  ASSERT_TRUE(next.has_visibility);
  EXPECT_EQ(next.visible, (std::vector<std::uint8_t>{1, 1, 0}));
}

TEST(PlanSessionTest, RefusedSamplesDoNotStopTheDrain) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  // A delta before any snapshot (refused), then a snapshot: both queued.
  link.meshes = {{0.0, {false, 0}, {}}, {0.0, {true, 0}, Seen({0, 1, 0})}};
  link.executor = {{0.0, {0, 0, ""}}};
  PlanSession session(scene, o, &link);
  planner::TargetUpdate update;
  session.OnKnot(Knot(0, 0.1), &update);
  ASSERT_TRUE(update.has_visibility);
  EXPECT_EQ(update.visible, (std::vector<std::uint8_t>{0, 1, 0}));
}

TEST(PlanSessionTest, EachKnotCarriesTheViewItWasPlannedOn) {
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  o.fresh_view_wait_s = 0.5;
  // A view (frame 7 at 0.1 s, 3 frames) before knot 1 is planned, none
  // before knot 2, two before knot 3 (the newer one, 5 frames, counts).
  link.meshes = {{0.0, {true, 100'000'000, 3}, Seen({1, 0, 0})},
                 {1.5, {true, 1'500'000'000, 4}, Seen({1, 1, 0})},
                 {1.5, {true, 1'550'000'000, 5}, Seen({1, 1, 1})}};
  link.executor = {{0.0, {0, 0, ""}},
                   {0.0, {1, 0, ""}},
                   {1.5, {2, 0, ""}},
                   {1.5, {3, 0, ""}}};
  PlanSession session(scene, o, &link);
  for (int k = 0; k <= 3; ++k) {
    planner::TargetUpdate update;
    session.OnKnot(Knot(k, 0.1 + 0.01 * k), &update);
  }
  ASSERT_EQ(link.views.size(), 4u);
  EXPECT_FALSE(link.views[0].updated);  // C0 is planned on nothing.
  EXPECT_TRUE(link.views[1].updated);
  EXPECT_EQ(link.views[1].frame_stamp_ns, 100'000'000);
  EXPECT_EQ(link.views[1].frames, 3u);
  EXPECT_FALSE(link.views[2].updated);  // The 0.5 s wait saw no mesh.
  EXPECT_TRUE(link.views[3].updated);
  EXPECT_EQ(link.views[3].frame_stamp_ns, 1'550'000'000);
  EXPECT_EQ(link.views[3].frames, 5u);
}

TEST(PlanSessionTest, AFusedKnotsViewNamesTheMeshAndTheMapHandedOver) {
  // A fused target: the first mesh is knot 0's view; before knot 1 an
  // obstacle map (stamped 150 ms) and a new mesh (frame 4 at 200 ms) are
  // both handed over, and knot 1's view names both; knot 2 gets neither.
  const planner::Scene scene = OneSectionScene();
  FakeLink link;
  SessionOptions o;
  o.lookahead = 0;
  o.fresh_view_wait_s = 0.5;
  o.fused_target = true;
  o.max_knots_between_meshes = 1;  // Hand over every changed mesh.
  link.meshes = {{0.0, {true, 100'000'000, 3}, Seen({1, 0, 0})},
                 {0.2, {true, 200'000'000, 4}, Seen({1, 1, 0})}};
  link.executor = {{0.0, {0, 0, ""}}, {0.3, {1, 0, ""}}, {0.4, {2, 0, ""}}};
  link.maps = {{0.1, {nullptr, 150'000'000}}};
  PlanSession session(scene, o, &link);
  ASSERT_TRUE(session.WaitForFirstFusedMesh(1.0).has_value());
  std::vector<planner::TargetUpdate> updates(3);
  for (int k = 0; k <= 2; ++k) {
    session.OnKnot(Knot(k, 0.1 + 0.01 * k), &updates[k]);
  }
  ASSERT_EQ(link.views.size(), 3u);
  EXPECT_TRUE(link.views[0].updated);
  EXPECT_EQ(link.views[0].frames, 3u);
  EXPECT_FALSE(link.views[0].map_updated);
  EXPECT_TRUE(updates[0].has_mesh);
  EXPECT_TRUE(link.views[1].updated);
  EXPECT_EQ(link.views[1].frame_stamp_ns, 200'000'000);
  EXPECT_EQ(link.views[1].frames, 4u);
  EXPECT_TRUE(link.views[1].map_updated);
  EXPECT_EQ(link.views[1].map_stamp_ns, 150'000'000);
  EXPECT_FALSE(updates[1].has_mesh);
  EXPECT_FALSE(link.views[2].updated);
  EXPECT_FALSE(link.views[2].map_updated);
  EXPECT_EQ(session.num_mesh_updates(), 2);
  EXPECT_EQ(session.num_map_updates(), 1);
}

#if TENDRIL_HAVE_FUSION
TEST(ObstacleGeometryTest, ReadsAnOctreesBytesIntoCollisionGeometry) {
  // One occupied 5 cm voxel around (0.5, 0.5, 0.5), written by OctoMap: a
  // 1 cm box there collides with the geometry, one 1 m away does not.
  octomap::OcTree tree(0.05);
  tree.updateNode(octomap::point3d(0.5f, 0.5f, 0.5f), true);
  std::ostringstream bytes;
  ASSERT_TRUE(tree.writeBinaryData(bytes));
  const auto geometry = ObstacleGeometryFromBinary(bytes.str(), 0.05);
  ASSERT_NE(geometry, nullptr);
  auto collides = [&geometry](const Eigen::Vector3d& at) {
    const fcl::CollisionObjectd map(geometry);
    auto box = std::make_shared<fcl::Boxd>(0.01, 0.01, 0.01);
    const fcl::CollisionObjectd probe(
        box, fcl::Transform3d(Eigen::Translation3d(at)));
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&map, &probe, request, result);
    return result.isCollision();
  };
  EXPECT_TRUE(collides({0.5, 0.5, 0.5}));
  EXPECT_FALSE(collides({1.5, 0.5, 0.5}));
  // No bytes: an empty map (writeBinaryData writes none for one).
  EXPECT_NE(ObstacleGeometryFromBinary("", 0.05), nullptr);
  EXPECT_THROW(ObstacleGeometryFromBinary("not an octree", 0.05),
               std::runtime_error);
}
#endif

TEST(PlanSessionTest, PreparePlanTakesTheRequestsStrategyAndSeed) {
  const std::string scene_path =
      std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/teapot_u.yaml";
  const PreparedPlan mesh = PreparePlan(scene_path, "farthest", 42, true);
  EXPECT_EQ(mesh.options.strategy, planner::VertexStrategy::kFarthest);
  EXPECT_EQ(mesh.options.seed, 42u);
  EXPECT_GT(mesh.scene.target.mesh_W.num_vertices(), 0);
  for (std::uint8_t v : mesh.scene.target.mesh_W.visible) EXPECT_EQ(v, 0);
  const PreparedPlan all = PreparePlan(scene_path, "", 0, false);
  const planner::PlannerOptions from_scene =
      planner::PlannerOptions::FromScene(all.scene);
  EXPECT_EQ(all.options.strategy, from_scene.strategy);
  EXPECT_EQ(all.options.seed, from_scene.seed);
  for (std::uint8_t v : all.scene.target.mesh_W.visible) EXPECT_EQ(v, 1);
  EXPECT_THROW(PreparePlan(scene_path, "widest", 0, true),
               std::invalid_argument);
  EXPECT_ANY_THROW(PreparePlan("/nonexistent/scene.yaml", "", 0, true));
}

}  // namespace
}  // namespace tendril::planner_service
