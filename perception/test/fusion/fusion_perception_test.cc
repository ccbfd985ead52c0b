#include "tendril/perception/fusion_perception.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fusion_test_util.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/perception/mesh_offset.h"
#include "tendril/perception/tip_camera_renderer.h"

namespace tendril::perception {
namespace {

using fusion::testing::IsWatertight;
using fusion::testing::PointMeshDistance;

const std::string kPairs =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/pairs/";

SensorFrame ToFrame(const CameraFrame& c, const CameraIntrinsics& k,
                    const planner::Configuration& C) {
  SensorFrame f;
  f.width = c.width;
  f.height = c.height;
  f.depth = c.depth;
  f.rgb = c.rgb;
  f.fx = k.fx;
  f.fy = k.fy;
  f.cx = k.cx;
  f.cy = k.cy;
  f.X_WC = c.X_WC;
  f.arm = C;
  return f;
}

// The default depth noise of the simulated camera: sigma = 1 mm + 0.3 % of
// the depth, Gaussian, from a seeded generator.
void AddDepthNoise(std::mt19937* rng, std::vector<float>* depth) {
  std::normal_distribution<double> unit(0.0, 1.0);
  for (float& d : *depth) {
    if (std::isnan(d)) continue;
    d = float(d + (0.001 + 0.003 * d) * unit(*rng));
  }
}

// A probing path: the arm curls round the teapot in its cubby, its tip
// camera sweeping over the body.
std::vector<planner::Configuration> ProbingPath(const planner::Scene& s) {
  std::vector<planner::Configuration> path;
  for (int j = 0; j <= 10; ++j) {
    planner::Configuration C = s.initial;
    C[3].curvature = 3.0 * j;
    C[2].curvature = 1.5 * j;
    C[1].curvature = 0.5 * j;
    path.push_back(C);
  }
  return path;
}

struct Pair {
  planner::Scene world, task;
};

Pair TeapotPair() {
  return {planner::LoadScene(kPairs + "teapot_u.world.yaml"),
          planner::LoadScene(kPairs + "teapot_u.task.yaml")};
}

// With and without no-return pixels clearing (tendril-plan --simulate
// sets it): the acceptance figure holds for both.
TEST(FusionPerceptionTest, ObservedVerticesLieOnTheTrueSurface) {
  for (const bool no_return_clears : {false, true}) {
    SCOPED_TRACE(no_return_clears ? "no-return pixels clear" : "default");
    const Pair p = TeapotPair();
    FusionPerceptionOptions options;
    options.no_return_clears = no_return_clears;
    FusionPerception fusion(options);
    fusion.Reset(p.task);
    const TipCameraRenderer renderer(p.world);
    std::mt19937 rng(20261215);
    for (const planner::Configuration& C : ProbingPath(p.world)) {
      CameraFrame c = renderer.Render(C);
      AddDepthNoise(&rng, &c.depth);
      fusion.OnFrame(ToFrame(c, renderer.intrinsics(), C));
    }
    const planner::TriangleMesh& mesh = fusion.mesh();
    int observed = 0, within = 0;
    std::vector<double> errors;
    for (size_t v = 0; v < mesh.vertices.size(); ++v) {
      if (!mesh.visible[v]) continue;
      ASSERT_GE(fusion.observations()[v], 1u);
      ++observed;
      const double e =
          PointMeshDistance(p.world.target.mesh_W, mesh.vertices[v]);
      within += e <= 0.003;
      errors.push_back(e);
    }
    ASSERT_GT(observed, 300) << "the probing path saw too little";
    const double fraction = double(within) / observed;
    std::sort(errors.begin(), errors.end());
    const std::string tag = no_return_clears ? "_no_return_clears" : "";
    RecordProperty("observed_vertices" + tag, observed);
    RecordProperty("fraction_within_3mm" + tag, std::to_string(fraction));
    RecordProperty("median_error_mm" + tag,
                   std::to_string(1e3 * errors[observed / 2]));
    std::printf(
        "accuracy (no-return pixels %s): %d observed vertices, %.4f within 3 "
        "mm, median %.2f "
        "mm, 95th percentile %.2f mm\n",
        no_return_clears ? "clear" : "clear nothing", observed, fraction,
        1e3 * errors[observed / 2],
        1e3 * errors[size_t(0.95 * (observed - 1))]);
    EXPECT_GE(fraction, 0.95);
  }
}

TEST(FusionPerceptionTest, OneViewGivesAClosedMeshWhoseBackIsUnseen) {
  const Pair p = TeapotPair();
  FusionPerception fusion;
  fusion.Reset(p.task);
  const TipCameraRenderer renderer(p.world);
  const planner::Configuration C = ProbingPath(p.world)[6];
  const CameraFrame c = renderer.Render(C);
  ASSERT_TRUE(fusion.OnFrame(ToFrame(c, renderer.intrinsics(), C)));
  planner::TriangleMesh used = fusion.mesh();
  int bad_edges = 0;
  EXPECT_TRUE(IsWatertight(used, &bad_edges)) << bad_edges << " bad edges";
  // A vertex hidden from the camera — behind what the pixel it projects to
  // saw, by more than the truncation band — or outside the view, was not
  // observed.
  const Eigen::Isometry3d X_CW = c.X_WC.inverse();
  const CameraIntrinsics& k = renderer.intrinsics();
  const double band = fusion.tsdf().truncation() + 0.004;
  int hidden = 0, seen = 0;
  for (size_t v = 0; v < used.vertices.size(); ++v) {
    const Eigen::Vector3d q = X_CW * used.vertices[v];
    bool hidden_v = q.z() <= 0;
    if (!hidden_v) {
      const double u = k.fx * q.x() / q.z() + k.cx;
      const double w = k.fy * q.y() / q.z() + k.cy;
      if (u < 0 || w < 0 || u >= c.width || w >= c.height) {
        hidden_v = true;
      } else {
        const float d = c.depth[size_t(w) * c.width + size_t(u)];
        hidden_v = !std::isnan(d) && q.z() > d + band;
      }
    }
    if (hidden_v) {
      ++hidden;
      EXPECT_EQ(fusion.observations()[v], 0u) << v;
      EXPECT_EQ(used.visible[v], 0);
    }
    seen += used.visible[v] != 0;
  }
  EXPECT_GT(hidden, 100);
  EXPECT_GT(seen, 30);
}

// A good frame and a copy of the plugin's state to compare with.
struct State {
  planner::TriangleMesh mesh;
  std::vector<std::uint32_t> observations;
  size_t leaves = 0;
  bool operator==(const State& o) const {
    return mesh.vertices == o.mesh.vertices &&
           mesh.triangles == o.mesh.triangles &&
           mesh.visible == o.mesh.visible && observations == o.observations &&
           leaves == o.leaves;
  }
};

State StateOf(const FusionPerception& f) {
  return {f.mesh(), f.observations(), f.obstacle_map().BinaryData().size()};
}

class FusionBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    pair_ = TeapotPair();
    fusion_.Reset(pair_.task);
    TipCameraRenderer renderer(pair_.world);
    const planner::Configuration C = ProbingPath(pair_.world)[5];
    good_ = ToFrame(renderer.Render(C), renderer.intrinsics(), C);
    fusion_.OnFrame(good_);
    before_ = StateOf(fusion_);
  }
  void ExpectRefused(const SensorFrame& bad, const std::string& fragment) {
    try {
      fusion_.OnFrame(bad);
      ADD_FAILURE() << "accepted; expected an error with '" << fragment << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
          << e.what();
    }
    EXPECT_TRUE(StateOf(fusion_) == before_) << "state changed";
  }
  Pair pair_;
  FusionPerception fusion_;
  SensorFrame good_;
  State before_;
};

TEST_F(FusionBadInputTest, InfiniteOrNonPositiveDepth) {
  SensorFrame bad = good_;
  bad.depth[100] = std::numeric_limits<float>::infinity();
  ExpectRefused(bad, "depth at pixel (100, 0)");
  bad = good_;
  bad.depth[bad.width + 3] = -std::numeric_limits<float>::infinity();
  ExpectRefused(bad, "depth at pixel (3, 1)");
  bad = good_;
  bad.depth[7] = -0.2f;
  ExpectRefused(bad, "expected a positive finite depth or NaN");
}

TEST_F(FusionBadInputTest, NanDepthIsNoMeasurement) {
  SensorFrame all_nan = good_;
  std::fill(all_nan.depth.begin(), all_nan.depth.end(), NAN);
  EXPECT_FALSE(fusion_.OnFrame(all_nan));
  EXPECT_TRUE(StateOf(fusion_) == before_);
}

TEST_F(FusionBadInputTest, ZeroSizeImages) {
  SensorFrame bad = good_;
  bad.width = 0;
  bad.depth.clear();
  bad.rgb.clear();
  ExpectRefused(bad, "frame size must be positive");
  bad = good_;
  bad.depth.clear();
  ExpectRefused(bad, "depth has 0 pixels");
}

TEST_F(FusionBadInputTest, IntrinsicsThatDoNotMatchTheImage) {
  SensorFrame bad = good_;
  bad.cx = 2.0 * bad.width;  // A CameraInfo of a larger image.
  ExpectRefused(bad, "do not match the image");
  bad = good_;
  bad.cy = -1;
  ExpectRefused(bad, "do not match the image");
  bad = good_;
  bad.fy = 0;
  ExpectRefused(bad, "intrinsics are not usable");
  bad = good_;
  bad.rgb.resize(bad.rgb.size() / 2);
  ExpectRefused(bad, "colour image does not match");
}

TEST_F(FusionBadInputTest, ArmStateThatDoesNotFit) {
  SensorFrame bad = good_;
  bad.arm.pop_back();
  ExpectRefused(bad, "arm state has 3 sections");
  bad = good_;
  bad.arm[1].curvature = NAN;
  ExpectRefused(bad, "arm state of section 2");
}

TEST_F(FusionBadInputTest, RegionOfZeroSizeIsRefusedAtReset) {
  planner::Scene flat = pair_.task;
  flat.target.unknown->region_W.max().z() =
      flat.target.unknown->region_W.min().z();
  EXPECT_THROW(fusion_.Reset(flat), std::invalid_argument);
  planner::Scene inverted = pair_.task;
  std::swap(inverted.target.unknown->region_W.min().x(),
            inverted.target.unknown->region_W.max().x());
  EXPECT_THROW(fusion_.Reset(inverted), std::invalid_argument);
  EXPECT_TRUE(StateOf(fusion_) == before_) << "a refused Reset changed state";
  EXPECT_NO_THROW(fusion_.OnFrame(good_));  // Still usable.
}

TEST(FusionPerceptionTest, ClutterGoesToTheMapNotTheMesh) {
  // The clutter pair: its world has a can its task scene lacks.
  const planner::Scene world =
      planner::LoadScene(kPairs + "teapot_clutter.world.yaml");
  const planner::Scene task =
      planner::LoadScene(kPairs + "teapot_clutter.task.yaml");
  FusionPerception fusion;
  fusion.Reset(task);
  const TipCameraRenderer renderer(world);
  for (const planner::Configuration& C : ProbingPath(world)) {
    fusion.OnFrame(ToFrame(renderer.Render(C), renderer.intrinsics(), C));
  }
  const auto occupied = fusion.obstacle_map().OccupiedCenters();
  ASSERT_FALSE(occupied.empty());
  // Every occupied cell is near some world obstacle's surface or the can,
  // never inside the target's region far from everything.
  const double res = fusion.obstacle_map().options().resolution;
  int near_can = 0;
  for (const auto& c : occupied) {
    const Eigen::Vector2d d(c.x() + 0.15, c.y() - 0.20);
    near_can += d.norm() < 0.02 + 1.5 * res && c.z() < 0.12 + res;
  }
  RecordProperty("occupied_cells", int(occupied.size()));
  RecordProperty("cells_on_the_can", near_can);
  std::printf("obstacle map: %zu occupied cells, %d on the unmodelled can\n",
              occupied.size(), near_can);
  EXPECT_GT(near_can, 0) << "the unmodelled can is not in the map";
  // The task scene's known fixtures (walls, table, shelf) explain their own
  // points, so no occupied cell lies on one of them but for the can's.
  const fusion::KnownObstacleFilter known(task.obstacles, 0.0);
  int on_known = 0;
  for (const auto& c : occupied) on_known += known.Explains(c);
  EXPECT_EQ(on_known, 0) << "cells of known obstacles are in the map";
}

// The smallest clearance between the arm's solid at C (balls of radius w_i
// on the backbone; `insertion` moves the base back along its z axis) and
// the true target: brute force over its triangles. Negative: the arm is in
// the target, and so may be the tip camera, which then sees the target from
// inside.
double TargetClearance(const planner::Scene& world,
                       const planner::Configuration& C, double insertion) {
  const Eigen::Vector3d back = -insertion * world.arm.X_WBase.linear().col(2);
  double clearance = 1e300;
  for (const FreeBall& b : ArmSolidBalls(world.arm, C)) {
    clearance = std::min(
        clearance,
        PointMeshDistance(world.target.mesh_W, b.center + back) - b.radius);
  }
  return clearance;
}

// Views a real arm could take (every one clearing the true target by more
// than 2 mm): the contracted arm sliding in along its base axis to C0 from
// 0.3 m back, every 2 cm, as tendril-plan --simulate does; then, for
// duck_posts-like scenes where `extend` is set, section 1 extending in 2 cm
// steps to its longest; then the last two sections curling in four
// directions (phi = 0, pi/2, pi, 3 pi/2), each sweep stopping before the
// first view that does not clear the target.
struct View {
  planner::Configuration C;
  double insertion = 0.0;
};
std::vector<View> ReachableViews(const planner::Scene& world, bool extend) {
  const double kClearance = 0.002;
  std::vector<View> views;
  for (int k = 30; k >= 0; k -= 2) views.push_back({world.initial, 0.01 * k});
  planner::Configuration E = world.initial;
  if (extend) {
    const double s_max = world.arm.sections[0].length_max;
    while (E[0].length + 1e-9 < s_max) {
      planner::Configuration C = E;
      C[0].length = std::min(s_max, E[0].length + 0.02);
      if (TargetClearance(world, C, 0.0) <= kClearance) break;
      E = C;
      views.push_back({E, 0.0});
    }
  }
  const size_t n = E.size();
  for (int q = 0; q < 4; ++q) {
    for (int j = 1; j <= 12; ++j) {
      planner::Configuration C = E;
      C[n - 1].curvature =
          std::min(3.0 * j, world.arm.sections[n - 1].curvature_max);
      C[n - 2].curvature =
          std::min(1.5 * j, world.arm.sections[n - 2].curvature_max);
      C[n - 1].phi = C[n - 2].phi = q * M_PI / 2;
      if (TargetClearance(world, C, 0.0) <= kClearance) break;
      views.push_back({C, 0.0});
    }
  }
  return views;
}

struct Accuracy {
  int observed = 0, within = 0, live = 0, live_within = 0;
  double fraction() const { return double(within) / observed; }
};

// Fuses the views of `world` (noise seeded by `seed`) into a plugin reset on
// `task`, and counts the observed vertices within 3 mm of the true target
// (brute force): all of the plugin's merged mesh, and the live ones (some
// triangle uses them; what the planner gets).
Accuracy FuseAndMeasure(const planner::Scene& world, const planner::Scene& task,
                        const std::vector<View>& views, bool no_return_clears,
                        std::uint32_t seed) {
  const TipCameraRenderer renderer(world);
  FusionPerceptionOptions options;
  options.no_return_clears = no_return_clears;
  FusionPerception fusion(options);
  fusion.Reset(task);
  std::mt19937 rng(seed);
  for (const View& v : views) {
    CameraFrame c = renderer.Render(v.C, v.insertion);
    AddDepthNoise(&rng, &c.depth);
    fusion.OnFrame(ToFrame(c, renderer.intrinsics(), v.C));
  }
  const planner::TriangleMesh& mesh = fusion.mesh();
  std::vector<std::uint8_t> live(mesh.vertices.size(), 0);
  for (const auto& t : mesh.triangles) live[t[0]] = live[t[1]] = live[t[2]] = 1;
  Accuracy a;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.visible[v]) continue;
    const bool ok =
        PointMeshDistance(world.target.mesh_W, mesh.vertices[v]) <= 0.003;
    ++a.observed;
    a.within += ok;
    a.live += live[v];
    a.live_within += live[v] && ok;
  }
  return a;
}

// The accuracy on duck_posts, whose camera looks into an empty sky (many
// no-return pixels), with no-return pixels clearing (they do clear there)
// and without, default noise, on views the arm can take: the slide-in to
// C0, section 1 extending along the flank past the beak, the tip curling
// round. (Until 2026-12-24 this test curled the tip in place at C0, 15 mm
// from the flank: 7 of its 8 curled views put the arm, and the tip camera,
// inside the duck, which then saw the duck from inside; those views alone
// made 90.5 % within 3 mm. The slide-in alone gave 99.99 %, each curled
// view that cleared the duck 99.9 %; docs/perception.md, "Accuracy".)
TEST(FusionPerceptionTest, DuckPostsObservedVerticesLieOnTheTrueSurface) {
  const planner::Scene world =
      planner::LoadScene(kPairs + "duck_posts.world.yaml");
  const planner::Scene task =
      planner::LoadScene(kPairs + "duck_posts.task.yaml");
  const std::vector<View> views = ReachableViews(world, true);
  // 16 of the slide-in, 6 extending, and curled views in some direction.
  ASSERT_GE(views.size(), 16u + 6u + 8u) << "the path is too short";
  for (const View& v : views) {
    ASSERT_GT(TargetClearance(world, v.C, v.insertion), 0.0);
  }
  for (const bool no_return_clears : {false, true}) {
    SCOPED_TRACE(no_return_clears ? "no-return pixels clear" : "default");
    const Accuracy a =
        FuseAndMeasure(world, task, views, no_return_clears, 20261224);
    ASSERT_GT(a.observed, 3000) << "saw too little";
    std::printf(
        "duck_posts accuracy (no-return pixels %s, %zu views): %d observed, "
        "%.4f within 3 mm; live %d, %.4f\n",
        no_return_clears ? "clear" : "clear nothing", views.size(), a.observed,
        a.fraction(), a.live, double(a.live_within) / a.live);
    RecordProperty(std::string("fraction_within_3mm") +
                       (no_return_clears ? "_no_return_clears" : ""),
                   std::to_string(a.fraction()));
    EXPECT_GE(a.fraction(), 0.95);
  }
}

// The acceptance on the other committed pairs, on the same kind of views
// (slide-in, then the last two sections curling in four directions while
// they clear the true target), default noise, no-return pixels clearing
// (as tendril-plan --simulate) and not.
TEST(FusionPerceptionTest, OtherPairsObservedVerticesLieOnTheTrueSurface) {
  for (const char* name : {"teapot_clutter", "bottle_bin"}) {
    const planner::Scene world =
        planner::LoadScene(kPairs + name + ".world.yaml");
    const planner::Scene task =
        planner::LoadScene(kPairs + name + ".task.yaml");
    const std::vector<View> views = ReachableViews(world, false);
    ASSERT_GE(views.size(), 16u + 8u) << name << ": the path is too short";
    for (const bool no_return_clears : {false, true}) {
      SCOPED_TRACE(std::string(name) +
                   (no_return_clears ? ", no-return pixels clear" : ""));
      const Accuracy a =
          FuseAndMeasure(world, task, views, no_return_clears, 20261224);
      ASSERT_GT(a.observed, 300) << "saw too little";
      std::printf(
          "%s accuracy (no-return pixels %s, %zu views): %d observed, %.4f "
          "within 3 mm; live %d, %.4f\n",
          name, no_return_clears ? "clear" : "clear nothing", views.size(),
          a.observed, a.fraction(), a.live, double(a.live_within) / a.live);
      EXPECT_GE(a.fraction(), 0.95);
    }
  }
}

// Held-out s0004_shelf_niche (`tendril-scenes --count 8 --seed 77
// --world-task`, copied to test/fusion/data): a tilted 12-sided cylinder in
// a shelf niche. Its plan (nearest, noise seed 1, main at 34ca649) curled
// section 5 against the cylinder's upper flank, and at knots 288-296 the
// tip's ball pressed 0.01-0.64 mm into the TRUE cylinder (the tolerance is
// 1 mm; the planner sees only the fused one). The renderer's rays then
// started past the true surface, inside the solid, saw the cylinder's far
// inner faces ~18 cm away and labelled them target: voxels inside the
// cylinder were integrated as free space in front of a surface, and the
// measured surface moved 3-6 mm inside the true one. 92.7 % of that plan's
// 630 bad observed vertices came from those 5 frames; the plan gave 95.09
// % (live 94.60 %) within 3 mm (docs/perception.md, "The tip pressed into
// the target"). Here: the slide-in to C0 every 1 cm from 0.3 m back, then
// knots 286-298 of that plan, default noise, no-return pixels clearing as
// in tendril-plan --simulate and not.
TEST(FusionPerceptionTest, HeldOutS0004TipPressedIntoTheTargetKeepsItsSurface) {
  const std::string data =
      std::string(TENDRIL_SOURCE_DIR) + "/perception/test/fusion/data/";
  const planner::Scene world =
      planner::LoadScene(data + "s0004_shelf_niche.world.yaml");
  const planner::Scene task =
      planner::LoadScene(data + "s0004_shelf_niche.task.yaml");
  std::vector<View> views;
  for (int k = 30; k >= 0; --k) views.push_back({world.initial, 0.01 * k});
  // Sections 1-3 as the plan left them; sections 4 and 5 (length,
  // curvature) at knots 286-298; every phi 0.
  const double s4[13][2] = {
      {0.07881973799987432, 5.75}, {0.07881973799987432, 5.75},
      {0.0789043404151883, 6.0},   {0.0789043404151883, 6.0},
      {0.07898894283050228, 6.25}, {0.07898894283050228, 6.25},
      {0.07907357310347389, 6.5},  {0.07907357310347389, 6.5},
      {0.0791582033764455, 6.75},  {0.0791582033764455, 6.75},
      {0.0792428336494171, 7.0},   {0.0792428336494171, 7.0},
      {0.07932746392238871, 7.25}};
  const double s5[13][2] = {
      {0.07846107684440441, 27.0},  {0.07872070178457963, 26.75},
      {0.07872070178457963, 26.75}, {0.07857108324196745, 26.5},
      {0.07857108324196745, 26.25}, {0.07753264405179663, 26.0},
      {0.07753264405179663, 25.75}, {0.07757407839680672, 25.5},
      {0.07757407839680672, 24.75}, {0.07730382959479588, 24.5},
      {0.07730382959479588, 24.0},  {0.07626722805332396, 23.75},
      {0.07626722805332396, 23.5}};
  int pressed = 0;
  for (int k = 0; k < 13; ++k) {
    planner::Configuration C = {{0.14240081322632397, 0.9122812958432222, 0},
                                {0.08, 0.5283638391994817, 0},
                                {0.1465578421196339, 9.5, 0},
                                {s4[k][0], s4[k][1], 0},
                                {s5[k][0], s5[k][1], 0}};
    views.push_back({C, 0.0});
    // The tip's ball: the camera's origin closer to the true cylinder than
    // the tip's radius.
    const Eigen::Vector3d tip = planner::TipPoints(world.arm, C).back();
    pressed += PointMeshDistance(world.target.mesh_W, tip) <
               world.arm.sections.back().radius;
  }
  // The case this test is about: the tip presses in at some of the views.
  ASSERT_GE(pressed, 4);
  for (const bool no_return_clears : {false, true}) {
    SCOPED_TRACE(no_return_clears ? "no-return pixels clear" : "default");
    const Accuracy a =
        FuseAndMeasure(world, task, views, no_return_clears, 20261224);
    ASSERT_GT(a.observed, 1000) << "saw too little";
    std::printf(
        "s0004_shelf_niche accuracy (no-return pixels %s, %zu views, %d "
        "with the tip pressed in): %d observed, %.4f within 3 mm; live %d, "
        "%.4f\n",
        no_return_clears ? "clear" : "clear nothing", views.size(), pressed,
        a.observed, a.fraction(), a.live, double(a.live_within) / a.live);
    RecordProperty(std::string("s0004_fraction_within_3mm") +
                       (no_return_clears ? "_no_return_clears" : ""),
                   std::to_string(a.fraction()));
    EXPECT_GE(a.fraction(), 0.95);
    EXPECT_GE(double(a.live_within) / a.live, 0.95);
  }
}

// No-return pixels (FusionPerceptionOptions::no_return_clears): an all-NaN
// frame from a camera 10 cm outside teapot_u's region, looking along +x
// into it. Off, it clears nothing; on, the voxels on its rays are seen
// empty, those outside its view stay unseen; and it clears nothing when
// the near frustum is not proven free: the camera inside the unseen
// region, or a known box 1 cm in front of the lens (what a surface nearer
// than range_min, which also gives NaN, would hide).
class NoReturnTest : public ::testing::Test {
 protected:
  void SetUp() override {
    task_ = TeapotPair().task;
    task_.obstacles.clear();
    region_ = task_.target.unknown->region_W;
    frame_.width = 160;
    frame_.height = 120;
    frame_.fx = frame_.fy = 100.0;
    frame_.cx = 80.0;
    frame_.cy = 60.0;
    frame_.depth.assign(160 * 120, NAN);
    frame_.rgb.assign(3 * 160 * 120, 0);  // The task segments by colour.
    frame_.arm = task_.initial;
    Eigen::Matrix3d R;  // Columns: the camera's x, y, z axes in W.
    R.col(0) = Eigen::Vector3d::UnitY();
    R.col(1) = Eigen::Vector3d::UnitZ();
    R.col(2) = Eigen::Vector3d::UnitX();
    frame_.X_WC.linear() = R;
    frame_.X_WC.translation() = Eigen::Vector3d(
        region_.min().x() - 0.1, region_.center().y(), region_.center().z());
  }
  static fusion::VoxelState StateAt(const FusionPerception& f,
                                    const Eigen::Vector3d& p_W) {
    const fusion::TsdfVolume& t = f.tsdf();
    const Eigen::Vector3d g = (p_W - t.Center(0, 0, 0)) / t.voxel_size() +
                              Eigen::Vector3d::Constant(0.5);
    return t
        .voxel(int(std::floor(g.x())), int(std::floor(g.y())),
               int(std::floor(g.z())))
        .state;
  }
  static FusionPerceptionOptions On() {
    FusionPerceptionOptions o;
    o.no_return_clears = true;
    return o;
  }
  planner::Scene task_;
  Eigen::AlignedBox3d region_;
  SensorFrame frame_;
};

TEST_F(NoReturnTest, OffItClearsNothing) {
  FusionPerception fusion;
  fusion.Reset(task_);
  EXPECT_FALSE(fusion.OnFrame(frame_));
  EXPECT_EQ(StateAt(fusion, region_.center()), fusion::VoxelState::kUnseen);
  EXPECT_EQ(fusion.no_return_frames(), 0);
}

TEST_F(NoReturnTest, OnItClearsItsRaysWhenTheNearFrustumIsFree) {
  FusionPerception fusion(On());
  fusion.Reset(task_);
  EXPECT_TRUE(fusion.OnFrame(frame_));
  EXPECT_EQ(fusion.no_return_frames(), 1);
  // On the central ray, 10 cm to the region's far side: seen empty.
  for (double x = region_.min().x() + 0.002; x < region_.max().x(); x += 0.01) {
    const Eigen::Vector3d p(x, region_.center().y(), region_.center().z());
    EXPECT_EQ(StateAt(fusion, p), fusion::VoxelState::kEmpty) << x;
  }
  // The near corner at min y is 62 degrees off the axis (the view's half
  // width is 38.7): unseen.
  const Eigen::Vector3d corner(region_.min().x() + 0.002,
                               region_.min().y() + 0.002, region_.center().z());
  EXPECT_EQ(StateAt(fusion, corner), fusion::VoxelState::kUnseen);
  // The mesh has no observed vertex: nothing was measured.
  for (std::uint8_t v : fusion.mesh().visible) EXPECT_EQ(v, 0);
}

TEST_F(NoReturnTest, ItClearsNothingFromInsideTheUnseenRegion) {
  FusionPerception fusion(On());
  fusion.Reset(task_);
  frame_.X_WC.translation() = region_.center();
  EXPECT_FALSE(fusion.OnFrame(frame_));
  EXPECT_EQ(fusion.no_return_frames(), 0);
  EXPECT_EQ(StateAt(fusion, region_.center() + Eigen::Vector3d(0.05, 0, 0)),
            fusion::VoxelState::kUnseen);
}

TEST_F(NoReturnTest, ItClearsNothingWithAKnownObstacleBeforeTheLens) {
  planner::Obstacle box;
  box.name = "near_box";
  box.box_size = Eigen::Vector3d::Constant(0.01);
  box.X_WO.translation() =
      frame_.X_WC.translation() + Eigen::Vector3d(0.015, 0, 0);
  task_.obstacles.push_back(box);
  FusionPerception fusion(On());
  fusion.Reset(task_);
  EXPECT_FALSE(fusion.OnFrame(frame_));
  EXPECT_EQ(fusion.no_return_frames(), 0);
  EXPECT_EQ(StateAt(fusion, region_.center()), fusion::VoxelState::kUnseen);
}

}  // namespace
}  // namespace tendril::perception
