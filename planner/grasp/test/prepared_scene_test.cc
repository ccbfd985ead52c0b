#include "tendril/planner/prepared_scene.h"

#include <gtest/gtest.h>

#include <string>

#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::planner {
namespace {

Scene TeapotU() {
  return LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                   "/deploy/scenes/teapot_u.yaml");
}

// Two plans are the same plan: every knot's configuration, contacts and
// checks, and the outcome.
void ExpectSamePlan(const PlanResult& a, const PlanResult& b) {
  EXPECT_EQ(a.status, b.status) << a.message << " / " << b.message;
  EXPECT_EQ(a.message, b.message);
  ASSERT_EQ(a.knots.size(), b.knots.size());
  for (size_t k = 0; k < a.knots.size(); ++k) {
    EXPECT_EQ(a.knots[k].C, b.knots[k].C) << "knot " << k;
    EXPECT_EQ(a.knots[k].collision_checks, b.knots[k].collision_checks)
        << "knot " << k;
    ASSERT_EQ(a.knots[k].contacts.size(), b.knots[k].contacts.size());
    for (size_t c = 0; c < a.knots[k].contacts.size(); ++c) {
      EXPECT_EQ(a.knots[k].contacts[c].point_W, b.knots[k].contacts[c].point_W);
    }
  }
  EXPECT_EQ(a.total_collision_checks, b.total_collision_checks);
  EXPECT_EQ(a.force_closure.epsilon, b.force_closure.epsilon);
}

// Reveals the whole target after C0 (a visibility update that a shared
// cross-section mesh must not see).
class RevealAfterC0 : public KnotObserver {
 public:
  explicit RevealAfterC0(int vertices) : vertices_(vertices) {}
  void OnKnot(const PlannedKnot& knot, TargetUpdate* update) override {
    if (knot.index != 0) return;
    update->has_visibility = true;
    update->visible.assign(vertices_, 1);
  }

 private:
  int vertices_;
};

TEST(PreparedSceneTest, HandedInStructuresGiveTheSamePlan) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.strategy = VertexStrategy::kNearest;
  const PlanResult built = PlanGrasp({scene}, options);
  ASSERT_GT(built.metrics.knots, 10);
  GraspProblem problem{scene};
  problem.prepared = PrepareScene(scene, {options.feasibility});
  const PlanResult handed = PlanGrasp(problem, options);
  ExpectSamePlan(built, handed);
  // Twice from the same structures: the first plan left them as they were
  // (its check count, too, is its own).
  ExpectSamePlan(built, PlanGrasp(problem, options));
  EXPECT_EQ(problem.prepared.checker->num_checks(), 0);
  // The plan does use what it is handed: a checker of the scene with its
  // table grown 1 m upward (the same obstacles, so not rejected) finds C0
  // in collision.
  Scene grown = scene;
  ASSERT_EQ(grown.obstacles.front().name, "table");
  grown.obstacles.front().box_size.z() += 2.0;
  GraspProblem elsewhere{scene};
  elsewhere.prepared.checker =
      std::make_shared<const FeasibilityChecker>(grown, options.feasibility);
  const PlanResult other = PlanGrasp(elsewhere, options);
  EXPECT_EQ(other.status, PlanResult::Status::kFailed);
  EXPECT_NE(other.message.find("C0 is infeasible"), std::string::npos)
      << other.message;
  // Only some members handed in: the plan builds the rest.
  GraspProblem partial{scene};
  partial.prepared.normals = problem.prepared.normals;
  ExpectSamePlan(built, PlanGrasp(partial, options));
}

TEST(PreparedSceneTest, VisibilityUpdatesLeaveTheSharedCutterAlone) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.vertices.size(), 0);
  const PlannerOptions options = PlannerOptions::FromScene(scene);
  RevealAfterC0 reveal_a(scene.target.mesh_W.num_vertices());
  const PlanResult built = PlanGrasp({scene}, options, &reveal_a);
  ASSERT_GT(built.metrics.knots, 10);  // It planned on the revealed target.
  GraspProblem problem{scene};
  problem.prepared = PrepareScene(scene, {options.feasibility});
  RevealAfterC0 reveal_b(scene.target.mesh_W.num_vertices());
  ExpectSamePlan(built, PlanGrasp(problem, options, &reveal_b));
  // The shared cutter still has no visible vertex: the plan changed a copy.
  const SectionPlane plane =
      ComputeSectionPlane(ComputeFrames(scene.arm, built.knots.back().C), 0);
  const CrossSection cut = problem.prepared.cross_sections->Compute(plane);
  ASSERT_FALSE(cut.polylines.empty());
  for (const CrossSectionPolyline& p : cut.polylines) {
    for (const CrossSectionVertex& v : p.vertices) EXPECT_FALSE(v.visible);
  }
}

TEST(PreparedSceneTest, StructuresOfAnotherSceneFailWithAMessage) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  const PlannerOptions options = PlannerOptions::FromScene(scene);
  // The same scene with one triangle fewer.
  Scene other = scene;
  other.target.mesh_W.triangles.pop_back();
  GraspProblem problem{scene};
  problem.prepared = PrepareScene(other, {options.feasibility});
  PlanResult r = PlanGrasp(problem, options);
  EXPECT_EQ(r.status, PlanResult::Status::kFailed);
  EXPECT_NE(r.message.find("does not match the scene"), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("triangles"), std::string::npos) << r.message;
  EXPECT_EQ(r.knots.size(), 0u);
  // A checker built with other options.
  FeasibilityOptions coarse = options.feasibility;
  coarse.resolution = 2 * coarse.resolution;
  problem.prepared = PrepareScene(scene, {coarse});
  r = PlanGrasp(problem, options);
  EXPECT_EQ(r.status, PlanResult::Status::kFailed);
  EXPECT_NE(r.message.find("FeasibilityOptions"), std::string::npos)
      << r.message;
  // A cutter of a mesh with other vertices.
  Scene fewer = scene;
  fewer.target.mesh_W.vertices.push_back(Eigen::Vector3d::Zero());
  fewer.target.mesh_W.visible.push_back(1);
  problem.prepared = PreparedScene{};
  problem.prepared.cross_sections =
      std::make_shared<const CrossSectionMesh>(fewer.target.mesh_W);
  r = PlanGrasp(problem, options);
  EXPECT_EQ(r.status, PlanResult::Status::kFailed);
  EXPECT_NE(r.message.find("cross-section mesh"), std::string::npos)
      << r.message;
}

TEST(PreparedSceneTest, TargetWithoutFlagsIsTakenAsAllVisible) {
  Scene scene = TeapotU();
  scene.target.mesh_W.visible.clear();
  const PreparedScene p = PrepareScene(scene);
  ASSERT_NE(p.checker, nullptr);
  ASSERT_NE(p.normals, nullptr);
  const SectionPlane plane =
      ComputeSectionPlane(ComputeFrames(scene.arm, scene.initial), 0);
  Scene all = scene;
  all.target.mesh_W.SetAllVisible();
  const CrossSection a = p.cross_sections->Compute(plane);
  const CrossSection b = ComputeCrossSection(all.target.mesh_W, plane);
  ASSERT_EQ(a.polylines.size(), b.polylines.size());
  for (size_t k = 0; k < a.polylines.size(); ++k) {
    ASSERT_EQ(a.polylines[k].vertices.size(), b.polylines[k].vertices.size());
    for (size_t j = 0; j < a.polylines[k].vertices.size(); ++j) {
      EXPECT_TRUE(a.polylines[k].vertices[j].visible);
    }
  }
  // A malformed scene throws, built on two threads or on one.
  Scene empty = scene;
  empty.target.mesh_W.triangles.clear();
  EXPECT_THROW(PrepareScene(empty), std::invalid_argument);
  PrepareSceneRequest serial;
  serial.parallel = false;
  EXPECT_THROW(PrepareScene(empty, serial), std::invalid_argument);
}

TEST(PreparedSceneTest, ParallelAndSerialBuildsGiveTheSamePlan) {
  Scene scene = TeapotU();
  scene.target.mesh_W.SetAllVisible();
  PlannerOptions options = PlannerOptions::FromScene(scene);
  options.strategy = VertexStrategy::kNearest;
  PrepareSceneRequest request;
  request.feasibility = options.feasibility;
  request.parallel = false;
  GraspProblem serial{scene};
  serial.prepared = PrepareScene(scene, request);
  request.parallel = true;
  GraspProblem parallel{scene};
  parallel.prepared = PrepareScene(scene, request);
  ASSERT_NE(parallel.prepared.checker, nullptr);
  ASSERT_NE(parallel.prepared.cross_sections, nullptr);
  ASSERT_NE(parallel.prepared.normals, nullptr);
  const PlanResult a = PlanGrasp(serial, options);
  ASSERT_GT(a.metrics.knots, 10);
  ExpectSamePlan(a, PlanGrasp(parallel, options));
}

}  // namespace
}  // namespace tendril::planner
