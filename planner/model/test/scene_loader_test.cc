#include "tendril/model/io/scene_loader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace tendril::planner {
namespace {

const std::string kData =
    std::string(TENDRIL_SOURCE_DIR) + "/planner/model/test/data";

// A valid scene. Line numbers are referred to by the tests below: keep them.
const char kScene[] = R"(format: tendril-scene/1
name: test_scene
arm:
  base:
    position: [0.0, -0.5, 0.1]
    rpy: [1.5708, 0.0, 0.0]
  sections:
    - radius: 0.02
      length: [0.10, 0.25]
      curvature_max: 15.0
    - radius: 0.015
      length: [0.08, 0.20]
      curvature_max: 20.0
      phi: [-1.0, 1.0]
  initial:
    - {length: 0.10, curvature: 0.0, phi: 0.0}
    - {length: 0.08, curvature: 0.0, phi: 0.0}
target:
  mesh: tetra.obj
  scale: 0.1
  pose: {position: [0, 0, 0], rpy: [0, 0, 0]}
obstacles:
  - name: wall
    box: [0.5, 0.02, 0.3]
    pose: {position: [0, 0.3, 0.15], rpy: [0, 0, 0]}
  - name: post
    cylinder: {radius: 0.03, length: 0.3}
    pose: {position: [0.3, 0.1, 0.15], rpy: [0, 0, 0]}
  - name: rock
    mesh: two_objects.obj
    mesh_index: 2
    scale: [0.1, 0.2, 0.3]
    pose: {position: [0.4, -0.2, 0.0], rpy: [0, 0, 0]}
)";

// The optional blocks, appended after line 33.
const char kBlocks[] = R"(contact:
  distance: 0.005
  friction: 0.7
  penetration_tolerance: 0.002
planner:
  strategy: random
  seed: 42
  step: {length: 0.004, curvature: 0.2, phi: 0.03}
  repair_tries: 3
camera:
  width: 64
  height: 48
  fov_y: 0.9
  range: [0.03, 2.0]
)";

std::string Replace(const std::string& text, const std::string& from,
                    const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the scene";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos)
      << "'" << from << "' is not unique";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

Scene Parse(const std::string& text) {
  return ParseScene(text, "test.yaml", kData);
}

// Parses `text`, which must fail at `line` on `key` with `fragment` in the
// message, and the message must read "test.yaml:LINE: KEY: ...".
void ExpectError(const std::string& text, int line, const std::string& key,
                 const std::string& fragment) {
  try {
    Parse(text);
    ADD_FAILURE() << "no SceneError; expected " << key << " at line " << line;
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), "test.yaml");
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.key(), key) << what;
    const std::string prefix =
        "test.yaml:" + std::to_string(line) + ": " + key + ": ";
    EXPECT_EQ(what.substr(0, prefix.size()), prefix) << what;
    EXPECT_NE(what.find(fragment), std::string::npos)
        << "'" << fragment << "' not in: " << what;
  }
}

Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return m;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return m;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d m;
  m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}

TEST(SceneLoaderTest, ParsesValidSceneWithDefaults) {
  const Scene scene = Parse(kScene);
  EXPECT_EQ(scene.name, "test_scene");
  EXPECT_EQ(scene.source_path, "test.yaml");
  ASSERT_EQ(scene.arm.num_sections(), 2);
  const SectionLimits& s1 = scene.arm.sections[0];
  EXPECT_EQ(s1.radius, 0.02);
  EXPECT_EQ(s1.length_min, 0.10);
  EXPECT_EQ(s1.length_max, 0.25);
  EXPECT_EQ(s1.curvature_max, 15.0);
  EXPECT_EQ(s1.phi_min, -M_PI);  // Default (-pi, pi].
  EXPECT_EQ(s1.phi_max, M_PI);
  EXPECT_EQ(scene.arm.sections[1].phi_min, -1.0);
  EXPECT_EQ(scene.arm.sections[1].phi_max, 1.0);
  ASSERT_EQ(scene.initial.size(), 2u);
  EXPECT_EQ(scene.initial[1].length, 0.08);
  EXPECT_EQ(scene.initial[1].curvature, 0.0);

  EXPECT_TRUE(scene.arm.X_WBase.translation().isApprox(
      Eigen::Vector3d(0.0, -0.5, 0.1)));
  EXPECT_TRUE(scene.arm.X_WBase.linear().isApprox(Rx(1.5708), 1e-14));

  // Target: tetra.obj found in the scene folder, scaled by 0.1.
  EXPECT_EQ(scene.target.name, "target");  // Default name.
  EXPECT_EQ(scene.target.mesh_path, kData + "/tetra.obj");
  EXPECT_EQ(scene.target.mesh_W.num_triangles(), 4);
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.target.mesh_W.vertices) box.extend(v);
  EXPECT_NEAR(box.max().x(), 0.1, 1e-15);
  EXPECT_NEAR(box.max().z(), 0.1, 1e-15);

  ASSERT_EQ(scene.obstacles.size(), 3u);
  EXPECT_EQ(scene.obstacles[0].name, "wall");
  EXPECT_EQ(scene.obstacles[0].shape, Obstacle::Shape::kBox);
  EXPECT_EQ(scene.obstacles[0].box_size, Eigen::Vector3d(0.5, 0.02, 0.3));
  EXPECT_EQ(scene.obstacles[0].X_WO.translation(),
            Eigen::Vector3d(0, 0.3, 0.15));
  EXPECT_EQ(scene.obstacles[1].shape, Obstacle::Shape::kCylinder);
  EXPECT_EQ(scene.obstacles[1].cylinder_radius, 0.03);
  EXPECT_EQ(scene.obstacles[1].cylinder_length, 0.3);
  // rock: the second mesh of two_objects.obj (a 2x2 quad at z = 1), scaled
  // per axis and moved.
  const Obstacle& rock = scene.obstacles[2];
  EXPECT_EQ(rock.shape, Obstacle::Shape::kMesh);
  EXPECT_EQ(rock.mesh_W.num_triangles(), 2);
  Eigen::AlignedBox3d rb;
  for (const auto& v : rock.mesh_W.vertices) rb.extend(v);
  EXPECT_TRUE(rb.min().isApprox(Eigen::Vector3d(0.4, -0.2, 0.3)));
  EXPECT_TRUE(rb.max().isApprox(Eigen::Vector3d(0.6, 0.2, 0.3)));

  // Blocks left out take the defaults of scene.h.
  const ContactParams contact;
  EXPECT_EQ(scene.contact.distance, contact.distance);
  EXPECT_EQ(scene.contact.friction, contact.friction);
  EXPECT_EQ(scene.contact.penetration_tolerance, contact.penetration_tolerance);
  const PlannerParams planner;
  EXPECT_EQ(scene.planner.strategy, planner.strategy);
  EXPECT_EQ(scene.planner.seed, planner.seed);
  EXPECT_EQ(scene.planner.step.length, planner.step.length);
  EXPECT_EQ(scene.planner.repair_tries, planner.repair_tries);
  EXPECT_FALSE(scene.camera.present);
}

TEST(SceneLoaderTest, ParsesOptionalBlocks) {
  const Scene scene = Parse(std::string(kScene) + kBlocks);
  EXPECT_EQ(scene.contact.distance, 0.005);
  EXPECT_EQ(scene.contact.friction, 0.7);
  EXPECT_EQ(scene.contact.penetration_tolerance, 0.002);
  EXPECT_EQ(scene.planner.strategy, VertexStrategy::kRandom);
  EXPECT_EQ(scene.planner.seed, 42u);
  EXPECT_EQ(scene.planner.step.length, 0.004);
  EXPECT_EQ(scene.planner.step.curvature, 0.2);
  EXPECT_EQ(scene.planner.step.phi, 0.03);
  EXPECT_EQ(scene.planner.repair_tries, 3);
  EXPECT_TRUE(scene.camera.present);
  EXPECT_EQ(scene.camera.width, 64);
  EXPECT_EQ(scene.camera.height, 48);
  EXPECT_EQ(scene.camera.fov_y, 0.9);
  EXPECT_EQ(scene.camera.range_min, 0.03);
  EXPECT_EQ(scene.camera.range_max, 2.0);
}

TEST(SceneLoaderTest, PartialBlocksKeepOtherDefaults) {
  const Scene scene =
      Parse(std::string(kScene) + "planner: {step: {phi: 0.1}}\ncamera: {}\n");
  EXPECT_EQ(scene.planner.step.phi, 0.1);
  EXPECT_EQ(scene.planner.step.length, PlannerParams().step.length);
  EXPECT_EQ(scene.planner.strategy, VertexStrategy::kNearest);
  EXPECT_TRUE(scene.camera.present);
  EXPECT_EQ(scene.camera.width, CameraParams().width);
}

TEST(SceneLoaderTest, RpyIsRzRyRx) {
  const double roll = 0.3, pitch = -0.7, yaw = 2.1;
  const Scene scene = Parse(
      Replace(kScene, "rpy: [1.5708, 0.0, 0.0]", "rpy: [0.3, -0.7, 2.1]"));
  EXPECT_TRUE(scene.arm.X_WBase.linear().isApprox(
      Rz(yaw) * Ry(pitch) * Rx(roll), 1e-14));
  // The teapot_u base: z along +y, x along -x.
  const Scene base = Parse(Replace(kScene, "rpy: [1.5708, 0.0, 0.0]",
                                   "rpy: [1.5707963267948966, 0, "
                                   "3.141592653589793]"));
  Eigen::Matrix3d expected;
  expected << -1, 0, 0, 0, 0, 1, 0, 1, 0;
  EXPECT_TRUE(base.arm.X_WBase.linear().isApprox(expected, 1e-12))
      << base.arm.X_WBase.linear();
}

TEST(SceneLoaderTest, ScalarAndVectorScales) {
  // Obstacle rock has [0.1, 0.2, 0.3]; the target a scalar 0.1 (above).
  const Scene scene =
      Parse(Replace(kScene, "  scale: 0.1\n", "  scale: [1, 2, 3]\n"));
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.target.mesh_W.vertices) box.extend(v);
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(SceneLoaderTest, TargetNameAndMeshOnly) {
  // Only mesh is required in target: no pose, no scale.
  const Scene scene = Parse(
      Replace(Replace(kScene,
                      "  scale: 0.1\n  pose: {position: [0, 0, 0], "
                      "rpy: [0, 0, 0]}\n",
                      ""),
              "  mesh: tetra.obj\n", "  name: pyramid\n  mesh: tetra.obj\n"));
  EXPECT_EQ(scene.target.name, "pyramid");
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.target.mesh_W.vertices) box.extend(v);
  EXPECT_EQ(box.max().x(), 1.0);
}

TEST(SceneLoaderTest, ObstaclesAreOptional) {
  const std::string text(kScene);
  const Scene scene = Parse(text.substr(0, text.find("obstacles:")));
  EXPECT_TRUE(scene.obstacles.empty());
  EXPECT_TRUE(Parse(text.substr(0, text.find("obstacles:")) + "obstacles: []\n")
                  .obstacles.empty());
}

// The example of scene-format.md, verbatim: it must load as documented.
const char kSpecExample[] =
    R"(format: tendril-scene/1          # required, exactly this
name: teapot_u                   # required

arm:
  base:
    position: [-0.16, -0.30, 0.09]
    rpy: [-1.5708, 0.0, 0.0]     # base z axis = direction section 1 leaves the base
  sections:                      # required, base (1) to tip (n), n >= 1
    - radius: 0.022              # w_i
      length: [0.12, 0.35]       # [s_min, s_max]
      curvature_max: 12.0        # κ in [0, curvature_max]
      phi: [-3.14159, 3.14159]   # optional; default (−π, π]
  initial:                       # required: C0, one entry per section
    - {length: 0.12, curvature: 0.0, phi: 0.0}

target:                          # required: the object to grasp
  name: teapot
  mesh: Collada/teapot_instancenodes.DAE
  mesh_index: 1                  # optional: this one mesh of the file, in its own coordinates
  scale: 0.1                     # optional: number or [sx, sy, sz]; default 1
  pose: {position: [0, 0, 0], rpy: [1.5708, 0, 0]}

obstacles:                       # optional list; each has a name, one shape, and a pose
  - name: back_wall
    box: [0.60, 0.02, 0.30]      # full extents, centred on the pose
    pose: {position: [0, 0.20, 0.15], rpy: [0, 0, 0]}
  - name: post
    cylinder: {radius: 0.03, length: 0.3}   # axis along local z, centred on the pose
    pose: {position: [0.3, 0.1, 0.15], rpy: [0, 0, 0]}
  - name: rock
    mesh: STL/Wuson.stl          # same mesh keys as the target (mesh_index, scale)
    scale: 0.05
    pose: {position: [0.4, -0.2, 0.0], rpy: [0, 0, 0]}

contact:
  distance: 0.004                # d_contact
  friction: 0.5                  # Coulomb coefficient μ
  penetration_tolerance: 0.001   # how far the compliant arm may press into the target

planner:                         # optional block; every key has a default
  strategy: nearest              # farthest | nearest | random
  seed: 1                        # for strategy random
  step: {length: 0.005, curvature: 0.25, phi: 0.05}   # one small step
  repair_tries: 8

camera:                          # optional: the tip camera, at the tip frame F_n, looking along +z
  width: 160
  height: 120
  fov_y: 1.0
  range: [0.02, 1.5]
)";

TEST(SceneLoaderTest, SpecExampleLoads) {
  const Scene scene = ParseScene(kSpecExample, "spec.yaml", kData);
  EXPECT_EQ(scene.name, "teapot_u");
  ASSERT_EQ(scene.arm.num_sections(), 1);
  EXPECT_EQ(scene.arm.sections[0].phi_min, -3.14159);
  EXPECT_EQ(scene.target.name, "teapot");
  // mesh_index 1 in file coordinates, scale 0.1, rpy [pi/2, 0, 0]: upright,
  // spout to handle along x.
  Eigen::AlignedBox3d box;
  for (const auto& v : scene.target.mesh_W.vertices) box.extend(v);
  EXPECT_NEAR(box.sizes().x(), 0.3554, 1e-3);
  EXPECT_NEAR(box.sizes().z(), 0.1742, 1e-3);
  EXPECT_NEAR(box.min().z(), 0.0, 1e-5);
  ASSERT_EQ(scene.obstacles.size(), 3u);
  EXPECT_EQ(scene.obstacles[2].name, "rock");
  EXPECT_GT(scene.obstacles[2].mesh_W.num_triangles(), 1000);
  EXPECT_EQ(scene.planner.strategy, VertexStrategy::kNearest);
  EXPECT_TRUE(scene.camera.present);
}

// ---- Errors: one test per kind, each naming the key and the right line. ----

TEST(SceneLoaderErrorTest, YamlSyntaxErrorNamesFileAndLine) {
  ExpectError(Replace(kScene, "position: [0.0, -0.5, 0.1]",
                      "position: [0.0, -0.5, 0.1"),
              6, "yaml", "syntax error");
  ExpectError(
      Replace(kScene, "      curvature_max: 15.0", "     curvature_max: 15.0"),
      10, "yaml", "syntax error");
}

TEST(SceneLoaderErrorTest, EmptyOrNonMappingDocument) {
  ExpectError("", 1, "(document)", "empty");
  ExpectError("# only a comment\n", 1, "(document)", "empty");
  ExpectError("- a\n- b\n", 1, "(document)", "expected a mapping");
  ExpectError(std::string(kScene) + "---\nformat: x\n", 35, "(document)",
              "exactly one YAML document");
}

TEST(SceneLoaderErrorTest, FormatMustBeExact) {
  ExpectError(
      Replace(kScene, "format: tendril-scene/1", "format: tendril-scene/2"), 1,
      "format", "must be exactly tendril-scene/1");
  ExpectError(Replace(kScene, "format: tendril-scene/1", "format: [1]"), 1,
              "format", "must be exactly");
}

TEST(SceneLoaderErrorTest, UnknownKeyTypo) {
  ExpectError(Replace(kScene, "name: test_scene", "nmae: test_scene"), 2,
              "nmae", "unknown key");
  ExpectError(Replace(kScene, "    - radius: 0.015", "    - raduis: 0.015"), 11,
              "arm.sections[1].raduis", "unknown key");
  ExpectError(Replace(kScene, "{length: 0.08, curvature: 0.0, phi: 0.0}",
                      "{length: 0.08, curvatur: 0.0, phi: 0.0}"),
              17, "arm.initial[1].curvatur", "unknown key");
  ExpectError(Replace(kScene, "    box: [0.5, 0.02, 0.3]",
                      "    box: [0.5, 0.02, 0.3]\n    colour: red"),
              25, "obstacles[0].colour", "unknown key");
  ExpectError(std::string(kScene) + "planner: {stratgy: nearest}\n", 34,
              "planner.stratgy", "unknown key");
  ExpectError(Replace(kScene, "rpy: [1.5708, 0.0, 0.0]",
                      "rpy: [1.5708, 0.0, 0.0]\n    orientation: 1"),
              7, "arm.base.orientation", "unknown key");
}

TEST(SceneLoaderErrorTest, DuplicateKey) {
  ExpectError(Replace(kScene, "    - radius: 0.015",
                      "    - radius: 0.015\n      radius: 0.016"),
              12, "arm.sections[1].radius", "duplicate key (first at line 11)");
}

TEST(SceneLoaderErrorTest, MissingRequiredKey) {
  ExpectError(Replace(kScene, "format: tendril-scene/1\n", ""), 1, "format",
              "missing required key");
  ExpectError(Replace(kScene, "name: test_scene\n", ""), 1, "name",
              "missing required key");
  ExpectError(Replace(kScene, "      curvature_max: 15.0\n", ""), 8,
              "arm.sections[0].curvature_max", "missing required key");
  ExpectError(Replace(kScene, "    rpy: [1.5708, 0.0, 0.0]\n", ""), 4,
              "arm.base.rpy", "missing required key");
  const std::string text(kScene);
  ExpectError(text.substr(0, text.find("  initial:")) +
                  text.substr(text.find("target:")),
              3, "arm.initial", "missing required key");
  ExpectError(text.substr(0, text.find("target:")), 1, "target",
              "missing required key");
  ExpectError(Replace(kScene, "  mesh: tetra.obj\n", ""), 18, "target.mesh",
              "missing required key");
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.10, phi: 0.0}"),
              16, "arm.initial[0].curvature", "missing required key");
  ExpectError(
      Replace(kScene, "    pose: {position: [0, 0.3, 0.15], rpy: [0, 0, 0]}\n",
              ""),
      23, "obstacles[0].pose", "missing required key");
  ExpectError(Replace(kScene, "  - name: post\n    cylinder:", "  - cylinder:"),
              26, "obstacles[1].name", "missing required key");
}

TEST(SceneLoaderErrorTest, WrongType) {
  ExpectError(Replace(kScene, "radius: 0.02", "radius: abc"), 8,
              "arm.sections[0].radius", "expected a number, got 'abc'");
  ExpectError(Replace(kScene, "radius: 0.02", "radius: [0.02]"), 8,
              "arm.sections[0].radius", "expected a number, got a list");
  ExpectError(Replace(kScene, "radius: 0.02", "radius: \"0.02\""), 8,
              "arm.sections[0].radius", "quoted string");
  ExpectError(Replace(kScene, "radius: 0.02", "radius:"), 8,
              "arm.sections[0].radius", "got nothing");
  ExpectError(Replace(kScene, "radius: 0.02", "radius: true"), 8,
              "arm.sections[0].radius", "expected a number");
  ExpectError(
      Replace(kScene, "position: [0.0, -0.5, 0.1]", "position: [0.0, -0.5]"), 5,
      "arm.base.position", "expected a list of 3 numbers");
  ExpectError(
      Replace(kScene, "position: [0.0, -0.5, 0.1]", "position: [0.0, x, 0.1]"),
      5, "arm.base.position[1]", "expected a number");
  ExpectError(Replace(kScene, "length: [0.10, 0.25]", "length: 0.10"), 9,
              "arm.sections[0].length", "expected a list of 2 numbers");
  ExpectError(Replace(kScene, "name: test_scene", "name: [a, b]"), 2, "name",
              "expected a non-empty string");
  ExpectError(Replace(kScene,
                      "  base:\n    position: [0.0, -0.5, 0.1]\n"
                      "    rpy: [1.5708, 0.0, 0.0]\n",
                      "  base: 3\n"),
              4, "arm.base", "expected a mapping");
  ExpectError(Replace(kScene, "    mesh_index: 2", "    mesh_index: 1.5"), 31,
              "obstacles[2].mesh_index", "expected an integer");
  ExpectError(std::string(kScene) + "camera: {width: 1.5}\n", 34,
              "camera.width", "expected an integer");
  ExpectError(std::string(kScene) + "planner: {seed: -3}\n", 34, "planner.seed",
              "must be in [0,");
  ExpectError(std::string(kScene) + "planner: {seed: 9999999999999999999}\n",
              34, "planner.seed", "must be in [0,");
  ExpectError(std::string(kScene) + "obstacles2: 1\n", 34, "obstacles2",
              "unknown key");
  ExpectError(Replace(kScene, "obstacles:\n  - name: wall",
                      "obstacles:\n  name: wall\n  x:\n  - name: wall"),
              22, "obstacles", "expected a list");
}

TEST(SceneLoaderErrorTest, NonFiniteNumbers) {
  ExpectError(Replace(kScene, "radius: 0.02", "radius: .nan"), 8,
              "arm.sections[0].radius", "finite");
  ExpectError(Replace(kScene, "length: [0.10, 0.25]", "length: [0.10, .inf]"),
              9, "arm.sections[0].length[1]", "finite");
  ExpectError(
      Replace(kScene, "rpy: [1.5708, 0.0, 0.0]", "rpy: [1.5708, -.Inf, 0.0]"),
      6, "arm.base.rpy[1]", "finite");
  ExpectError(Replace(kScene, "box: [0.5, 0.02, 0.3]", "box: [0.5, .NaN, 0.3]"),
              24, "obstacles[0].box[1]", "finite");
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.10, curvature: 0.0, phi: .nan}"),
              16, "arm.initial[0].phi", "finite");
}

TEST(SceneLoaderErrorTest, RadiusMustBePositive) {
  ExpectError(Replace(kScene, "radius: 0.015", "radius: -0.015"), 11,
              "arm.sections[1].radius", "must be positive, got -0.015");
  ExpectError(Replace(kScene, "radius: 0.015", "radius: 0"), 11,
              "arm.sections[1].radius", "must be positive");
  ExpectError(Replace(kScene, "{radius: 0.03, length: 0.3}",
                      "{radius: -0.03, length: 0.3}"),
              27, "obstacles[1].cylinder.radius", "must be positive");
}

TEST(SceneLoaderErrorTest, LengthLimits) {
  ExpectError(Replace(kScene, "length: [0.10, 0.25]", "length: [-0.10, 0.25]"),
              9, "arm.sections[0].length", "must not be negative");
  ExpectError(Replace(kScene, "length: [0.10, 0.25]", "length: [0.30, 0.25]"),
              9, "arm.sections[0].length", "s_min 0.3 is greater than s_max");
  ExpectError(Replace(kScene, "{radius: 0.03, length: 0.3}",
                      "{radius: 0.03, length: -0.3}"),
              27, "obstacles[1].cylinder.length", "must be positive");
  ExpectError(
      Replace(kScene, "box: [0.5, 0.02, 0.3]", "box: [0.5, -0.02, 0.3]"), 24,
      "obstacles[0].box", "must be positive");
}

TEST(SceneLoaderErrorTest, CurvatureTimesRadiusMustBeBelowOne) {
  // 0.02 * 50 = 1 exactly: the inner side just folds, still an error.
  ExpectError(Replace(kScene, "curvature_max: 15.0", "curvature_max: 50.0"), 10,
              "arm.sections[0].curvature_max", "must be < 1");
  ExpectError(Replace(kScene, "curvature_max: 20.0", "curvature_max: 80.0"), 13,
              "arm.sections[1].curvature_max", "section 2");
  ExpectError(Replace(kScene, "curvature_max: 20.0", "curvature_max: -1"), 13,
              "arm.sections[1].curvature_max", "must not be negative");
  EXPECT_NO_THROW(
      Parse(Replace(kScene, "curvature_max: 15.0", "curvature_max: 49.99")));
}

TEST(SceneLoaderErrorTest, PhiLimits) {
  ExpectError(Replace(kScene, "phi: [-1.0, 1.0]", "phi: [1.0, -1.0]"), 14,
              "arm.sections[1].phi", "greater than phi_max");
  ExpectError(Replace(kScene, "phi: [-1.0, 1.0]", "phi: [-4.0, 1.0]"), 14,
              "arm.sections[1].phi", "[-pi, pi]");
  // Written to a few digits, pi is still pi.
  const Scene scene =
      Parse(Replace(kScene, "phi: [-1.0, 1.0]", "phi: [-3.1416, 3.1416]"));
  EXPECT_EQ(scene.arm.sections[1].phi_max, M_PI);
}

TEST(SceneLoaderErrorTest, InitialCountMustMatchSections) {
  ExpectError(
      Replace(kScene, "    - {length: 0.08, curvature: 0.0, phi: 0.0}\n", ""),
      15, "arm.initial", "has 1 entries but the arm has 2 sections");
}

TEST(SceneLoaderErrorTest, InitialOutsideLimits) {
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.05, curvature: 0.0, phi: 0.0}"),
              16, "arm.initial[0].length", "outside the limits [0.1, 0.25]");
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.30, curvature: 0.0, phi: 0.0}"),
              16, "arm.initial[0].length", "outside the limits");
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.10, curvature: 15.5, phi: 0.0}"),
              16, "arm.initial[0].curvature", "outside the limits [0, 15]");
  ExpectError(Replace(kScene, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.10, curvature: -0.1, phi: 0.0}"),
              16, "arm.initial[0].curvature", "outside the limits");
  ExpectError(Replace(kScene, "{length: 0.08, curvature: 0.0, phi: 0.0}",
                      "{length: 0.08, curvature: 0.0, phi: 1.5}"),
              17, "arm.initial[1].phi", "outside the limits [-1, 1]");
  // kappa s >= 2 pi: section 1 allows kappa 40 (w kappa = 0.8) and s 0.25.
  const std::string loose =
      Replace(kScene, "curvature_max: 15.0", "curvature_max: 40.0");
  ExpectError(Replace(loose, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                      "{length: 0.2, curvature: 35.0, phi: 0.0}"),
              16, "arm.initial[0].curvature", "must be < 2*pi");
  EXPECT_NO_THROW(
      Parse(Replace(loose, "{length: 0.10, curvature: 0.0, phi: 0.0}",
                    "{length: 0.2, curvature: 31.0, phi: 0.0}")));
}

TEST(SceneLoaderErrorTest, BadStrategyName) {
  EXPECT_NO_THROW(Parse(std::string(kScene) + kBlocks));
  ExpectError(Replace(std::string(kScene) + kBlocks, "strategy: random",
                      "strategy: closest"),
              39, "planner.strategy", "unknown strategy \"closest\"");
}

TEST(SceneLoaderErrorTest, CameraLimits) {
  const std::string full = std::string(kScene) + kBlocks;
  ExpectError(Replace(full, "width: 64", "width: 0"), 44, "camera.width",
              "must be in [1,");
  ExpectError(Replace(full, "height: 48", "height: -48"), 45, "camera.height",
              "must be in [1,");
  ExpectError(Replace(full, "fov_y: 0.9", "fov_y: 0"), 46, "camera.fov_y",
              "(0, pi)");
  ExpectError(Replace(full, "range: [0.03, 2.0]", "range: [2.0, 0.03]"), 47,
              "camera.range", "0 < near < far");
}

TEST(SceneLoaderErrorTest, OtherParameterLimits) {
  const std::string full = std::string(kScene) + kBlocks;
  ExpectError(Replace(full, "distance: 0.005", "distance: -0.005"), 35,
              "contact.distance", "must be positive");
  ExpectError(Replace(full, "friction: 0.7", "friction: -1"), 36,
              "contact.friction", "must not be negative");
  ExpectError(Replace(full, "step: {length: 0.004,", "step: {length: 0,"), 41,
              "planner.step.length", "must be positive");
  ExpectError(Replace(full, "repair_tries: 3", "repair_tries: -1"), 42,
              "planner.repair_tries", "must be in [0,");
  ExpectError(Replace(kScene, "  scale: 0.1\n", "  scale: -0.1\n"), 20,
              "target.scale", "must be positive");
  ExpectError(Replace(kScene, "scale: [0.1, 0.2, 0.3]", "scale: [0.1, 0.2]"),
              32, "obstacles[2].scale", "list of 3 numbers");
}

TEST(SceneLoaderErrorTest, ObstacleShapes) {
  ExpectError(
      Replace(kScene, "    cylinder: {radius: 0.03, length: 0.3}\n", ""), 26,
      "obstacles[1]", "needs exactly one shape");
  ExpectError(Replace(kScene, "    cylinder: {radius: 0.03, length: 0.3}\n",
                      "    cylinder: {radius: 0.03, length: 0.3}\n"
                      "    box: [1, 1, 1]\n"),
              28, "obstacles[1].box", "exactly one shape");
  ExpectError(Replace(kScene, "    box: [0.5, 0.02, 0.3]\n",
                      "    box: [0.5, 0.02, 0.3]\n    scale: 2\n"),
              25, "obstacles[0].scale", "only a mesh obstacle");
  ExpectError(Replace(kScene, "{radius: 0.03, length: 0.3}", "{radius: 0.03}"),
              27, "obstacles[1].cylinder.length", "missing required key");
}

TEST(SceneLoaderErrorTest, DuplicateObstacleNames) {
  ExpectError(Replace(kScene, "  - name: post", "  - name: wall"), 26,
              "obstacles[1].name",
              "duplicate obstacle name \"wall\" (first at "
              "line 23)");
}

TEST(SceneLoaderErrorTest, NamesHoldNoWhiteSpace) {
  ExpectError(Replace(kScene, "  - name: post", "  - name: big post"), 26,
              "obstacles[1].name", "white space");
}

TEST(SceneLoaderErrorTest, MissingMeshFile) {
  ExpectError(Replace(kScene, "mesh: tetra.obj", "mesh: no_such_teapot.obj"),
              19, "target.mesh", "'no_such_teapot.obj' not found");
  ExpectError(Replace(kScene, "mesh: two_objects.obj", "mesh: gone.stl"), 30,
              "obstacles[2].mesh", "'gone.stl' not found");
}

TEST(SceneLoaderErrorTest, EmptyMeshFile) {
  ExpectError(Replace(kScene, "mesh: tetra.obj", "mesh: empty.obj"), 19,
              "target.mesh", "empty.obj");
  ExpectError(Replace(kScene, "mesh: tetra.obj", "mesh: empty.obj"), 19,
              "target.mesh", "is empty");
}

TEST(SceneLoaderErrorTest, MeshWithoutTriangles) {
  ExpectError(Replace(kScene, "mesh: tetra.obj", "mesh: lines_only.obj"), 19,
              "target.mesh", "holds no triangles");
  ExpectError(Replace(kScene, "mesh: tetra.obj",
                      "mesh: /usr/share/assimp/models/OBJ/testline.obj"),
              19, "target.mesh", "testline.obj");
  ExpectError(Replace(kScene, "mesh: two_objects.obj\n    mesh_index: 2",
                      "mesh: /usr/share/assimp/models/OBJ/testpoints.obj"),
              30, "obstacles[2].mesh", "holds no triangles");
}

TEST(SceneLoaderErrorTest, MeshIndexOutOfRange) {
  ExpectError(Replace(kScene, "    mesh_index: 2", "    mesh_index: 3"), 31,
              "obstacles[2].mesh_index", "out of range; the file has 2");
  ExpectError(Replace(kScene, "    mesh_index: 2", "    mesh_index: 0"), 31,
              "obstacles[2].mesh_index", "must be in [1,");
}

TEST(SceneLoaderErrorTest, UnreadableSceneFile) {
  try {
    LoadScene("/nonexistent/scene.yaml");
    ADD_FAILURE() << "no SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/scene.yaml: cannot open the scene file");
    EXPECT_EQ(e.line(), 0);
  }
  EXPECT_THROW(LoadScene(kData), SceneError);  // A folder.
}

TEST(SceneLoaderTest, LoadSceneResolvesMeshesBesideTheFile) {
  char pattern[] = "/tmp/tendril_scene_test_XXXXXX";
  ASSERT_NE(mkdtemp(pattern), nullptr);
  const std::string dir = pattern;
  std::filesystem::create_directory(dir + "/sub");
  std::filesystem::copy_file(kData + "/tetra.obj", dir + "/sub/tetra.obj");
  const std::string path = dir + "/scene.yaml";
  {
    std::ofstream out(path);
    // The rock mesh is not beside the file: strip that obstacle.
    const std::string text(kScene);
    out << Replace(text.substr(0, text.find("  - name: rock")),
                   "mesh: tetra.obj", "mesh: sub/tetra.obj");
  }
  const Scene scene = LoadScene(path);
  EXPECT_EQ(scene.source_path, path);
  EXPECT_EQ(scene.target.mesh_path, dir + "/sub/tetra.obj");
  // Errors name the file as given.
  {
    std::ofstream out(path);
    out << Replace(kScene, "radius: 0.02", "radius: -1");
  }
  try {
    LoadScene(path);
    ADD_FAILURE() << "no SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind(path + ":8: arm.sections[0].radius: ", 0),
        0u)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tendril::planner
