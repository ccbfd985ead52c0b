#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tendril/model/scene.h"
#include "tendril/model/triangle_mesh.h"

namespace tendril::tools::scenes {

/// The clutter around the target.
enum class ClutterFamily {
  kTable,        ///< An open table; the arm runs 3–40 mm above it.
  kCorner,       ///< A wall beside the arm and a wall behind the target.
  kUChannel,     ///< Walls on three sides (teapot_u's kind, without a roof).
  kPosts,        ///< Two or three vertical posts.
  kShelfNiche,   ///< Walls on three sides and a roof over the target.
  kBin,          ///< Four walls; the arm enters over the low front wall.
  kRandomBoxes,  ///< Three to six boxes round the target.
};

/// Every family, in the order scenes cycle through them.
const std::vector<ClutterFamily>& AllClutterFamilies();

/// "table", "corner", "u_channel", "posts", "shelf_niche", "bin",
/// "random_boxes".
const char* ClutterFamilyName(ClutterFamily family);

/// The family named `name`, or nullopt.
std::optional<ClutterFamily> ParseClutterFamily(const std::string& name);

/// What GenerateScenes writes.
struct SceneGenRequest {
  int count = 10;  ///< Scenes (pairs when `pairs`).
  /// Index of the first scene: scenes first .. first + count - 1 (scene k
  /// is the same whatever the first and count, so one scene of a larger
  /// set can be written alone).
  int first = 0;
  std::uint64_t seed = 1;               ///< Everything follows from it.
  std::string out_dir;                  ///< Created when missing.
  std::optional<ClutterFamily> family;  ///< Default: cycle through all.
  std::optional<int> arm_sections;      ///< 3, 4 or 5; default: drawn.
  /// Each scene twice, target at coarse and at fine mesh resolution, the
  /// same object, pose, clutter and arm (names end in _coarse / _fine).
  bool pairs = false;
  /// Each scene as a world/task pair (scene-format.md, "Unknown targets"):
  /// NAME.world.yaml (the scene, target and obstacles coloured) and
  /// NAME.task.yaml (the same arm, obstacles and blocks, the target
  /// `unknown`: its region = the world target's bounds + region_margin,
  /// and target_hue), instead of NAME.yaml.
  bool world_task = false;
  double region_margin = 0.01;  ///< Metres, on every side; > 0.
  /// The task's colour range, OpenCV HSV: the default one holds the
  /// target's rgb [0.8, 0.25, 0.1] as the tip camera renders it (teapot_u's).
  planner::HsvRange target_hsv{170, 15, 100, 255, 30, 255};
  /// Redraws allowed per scene before GenerateScenes gives up.
  int max_attempts = 200;
};

/// An obstacle's gap to the arm's solid at C0, as the generator computed it
/// (exact segment distances of the library, since C0 is straight).
struct ObstacleGap {
  std::string name;
  double arm_gap = 0.0;  ///< Metres.
};

/// One written scene and what the generator designed into it.
struct GeneratedScene {
  std::string name;
  std::string yaml_path;       ///< The scene (the world scene with world_task).
  std::string task_yaml_path;  ///< The task scene (world_task only).
  std::string mesh_path;       ///< The target's OBJ.
  ClutterFamily family = ClutterFamily::kTable;
  std::string object;      ///< "box", "cylinder", "wuson", …
  std::string resolution;  ///< "coarse" or "fine".
  int arm_sections = 4;
  int target_triangles = 0;
  double reach = 0.0;       ///< Σ s_max.
  double girth = 0.0;       ///< Perimeter of the target's convex slice in P_1.
  double arm_height = 0.0;  ///< Height of the arm's axis above the table.
  double target_gap = 0.0;  ///< Arm solid to target at C0, designed.
  /// The obstacle that makes the slot beside the arm (3–40 mm), and its gap.
  std::string slot_obstacle;
  double slot_gap = 0.0;
  /// Obstacles placed with room for the arm to pass round the target: their
  /// gap to the target is at least 2 w_1 + 3 mm.
  std::vector<std::string> passage_obstacles;
  double passage_min_gap = 0.0;       ///< That lower bound, metres.
  std::vector<ObstacleGap> arm_gaps;  ///< Every obstacle.
  int attempts = 1;                   ///< Candidates drawn until one passed.
  std::string pair_key;               ///< Same for both scenes of a pair.
};

/// Writes `request.count` scenes (or pairs) of tendril-scene/1 YAML and OBJ
/// meshes into request.out_dir, deterministically from request.seed: the same
/// request always writes byte-identical files, and scene k depends only on
/// (seed, k).
///
/// Each candidate is written, read back with the project's scene loader and
/// its C0 checked with FeasibilityChecker; a candidate that fails (or whose
/// geometry cannot hold the design rules) is redrawn. Throws
/// std::invalid_argument on a bad request (count < 1, arm_sections not 3–5,
/// empty out_dir, a world_task margin <= 0 or an HSV range outside OpenCV's)
/// and std::runtime_error when files cannot be written, an
/// asset mesh is missing, or a scene needs more than max_attempts draws.
std::vector<GeneratedScene> GenerateScenes(const SceneGenRequest& request);

/// The slice of a mesh by the plane z = const: its convex hull's perimeter
/// (the girth an arm curling in that plane must wrap) and bounds.
struct Slice {
  double girth = 0.0;  ///< 0 when the plane misses the mesh.
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
};

/// Cuts `mesh` (any frame; z is the slicing axis) at height z.
Slice SliceAt(const planner::TriangleMesh& mesh, double z);

}  // namespace tendril::tools::scenes
