#include "tendril/planner/plan_result_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril_plan/plan_runner.h"

namespace tendril::tools {
namespace {

using nlohmann::json;

planner::Scene TeapotU() {
  return planner::LoadScene(std::string(TENDRIL_SOURCE_DIR) +
                            "/deploy/scenes/teapot_u.yaml");
}

TEST(PlanResultJsonTest, FollowsPlanResultMdAndReadsBackTheSameNumbers) {
  const planner::Scene scene = TeapotU();
  PlanRunRequest request;
  request.visibility = VisibilityMode::kAll;
  request.strategy = "random";
  request.seed = 3;
  const PlanRun run = RunPlan(scene, request);
  const json doc = json::parse(
      planner::PlanResultJson(scene, run.result, {run.strategy, run.seed}));

  EXPECT_EQ(doc["format"], "tendril-plan/1");
  EXPECT_EQ(doc["scene"], "teapot_u");
  EXPECT_EQ(doc["strategy"], "random");
  EXPECT_EQ(doc["seed"], 3);
  EXPECT_EQ(doc["status"], planner::PlanStatusName(run.result.status));
  EXPECT_EQ(doc["friction"], scene.contact.friction);
  EXPECT_EQ(doc["d_contact"], scene.contact.distance);
  EXPECT_EQ(doc["penetration_tolerance"], scene.contact.penetration_tolerance);
  const auto& rot = doc["arm"]["base"]["rotation"];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(rot[r][c].get<double>(), scene.arm.X_WBase.linear()(r, c));
    }
  }
  ASSERT_EQ(doc["arm"]["sections"].size(), 4u);
  EXPECT_EQ(doc["arm"]["sections"][0]["length_limits"][1],
            scene.arm.sections[0].length_max);

  const json& knots = doc["knots"];
  ASSERT_EQ(knots.size(), run.result.knots.size());
  EXPECT_EQ(doc["metrics"]["knots"].get<int>(), int(knots.size()) - 1);
  EXPECT_EQ(knots[0]["moved_section"], 0);
  std::vector<planner::Configuration> path;
  for (size_t k = 0; k < knots.size(); ++k) {
    planner::Configuration C;
    for (const json& q : knots[k]["sections"]) {
      C.push_back({q["length"].get<double>(), q["curvature"].get<double>(),
                   q["phi"].get<double>()});
    }
    EXPECT_EQ(C, run.result.knots[k].C) << "knot " << k;  // Bit-exact.
    const auto tips = planner::TipPoints(scene.arm, C);
    for (int i = 0; i < 4; ++i) {
      for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(knots[k]["tips"][i][a].get<double>(), tips[i][a]);
      }
    }
    const int moved = knots[k]["moved_section"];
    EXPECT_GE(moved, k == 0 ? 0 : 1);
    EXPECT_LE(moved, 4);
    path.push_back(C);
  }
  EXPECT_NEAR(doc["metrics"]["path_length_m"].get<double>(),
              planner::PathLength(scene.arm, path), 1e-12);
  for (const json& c : doc["contacts"]) {
    EXPECT_GE(c["section"].get<int>(), 1);
    EXPECT_LE(c["section"].get<int>(), 4);
    const Eigen::Vector3d n(c["normal"][0], c["normal"][1], c["normal"][2]);
    EXPECT_NEAR(n.norm(), 1.0, 1e-9);
    EXPECT_LT(c["gap"].get<double>(), scene.contact.distance);
  }
  EXPECT_EQ(doc["contacts"].size(), run.result.contacts.size());
  EXPECT_EQ(doc["metrics"]["epsilon"].get<double>(),
            run.result.metrics.epsilon);
}

TEST(PlanResultJsonTest, FailedPlanSaysWhy) {
  planner::Scene scene = TeapotU();
  planner::Obstacle post;  // Through the stick: C0 collides.
  post.name = "post";
  post.box_size = Eigen::Vector3d(0.03, 0.02, 0.1);
  post.X_WO.translation() = Eigen::Vector3d(0.1345, -0.09, 0.05);
  scene.obstacles.push_back(post);
  PlanRunRequest request;
  request.visibility = VisibilityMode::kAll;
  const PlanRun run = RunPlan(scene, request);
  const json doc = json::parse(
      planner::PlanResultJson(scene, run.result, {run.strategy, run.seed}));
  EXPECT_EQ(doc["status"], "failed");
  EXPECT_FALSE(doc["message"].get<std::string>().empty());
  EXPECT_EQ(doc["metrics"]["knots"], 0);
}

TEST(PlanRunnerTest, TipCameraNeedsACameraAndStartsBlind) {
  planner::Scene scene = TeapotU();
  PlanRunRequest request;  // Default: the scene has a camera → tip camera.
  const PlanRun run = RunPlan(scene, request);
  EXPECT_EQ(run.visibility, VisibilityMode::kTipCamera);
  EXPECT_GE(run.camera_observations, 1);
  EXPECT_LE(run.visible_vertices, run.target_vertices);
  scene.camera.present = false;
  PlanRunRequest tip_camera;
  tip_camera.visibility = VisibilityMode::kTipCamera;
  EXPECT_THROW(RunPlan(scene, tip_camera), std::invalid_argument);
  PlanRunRequest bad_strategy;
  bad_strategy.strategy = "best";
  EXPECT_THROW(RunPlan(scene, bad_strategy), std::invalid_argument);
}

}  // namespace
}  // namespace tendril::tools
