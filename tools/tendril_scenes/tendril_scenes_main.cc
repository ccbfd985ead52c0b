// tendril-scenes: writes a deterministic set of procedural tendril-scene/1
// scenes (YAML + OBJ meshes) for the planner's generality suite.
//
// Exit status: 0 written, 2 bad usage, 1 generation failed.

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "tendril_scenes/scene_generator.h"

namespace {

constexpr const char* kUsage =
    R"(usage: tendril-scenes --count N --seed S --out DIR [options]

Writes N procedural scenes (tendril-scene/1 YAML and OBJ meshes) into DIR,
byte-identical for the same arguments. Each scene's C0 is checked with the
planner library before it is kept.

options:
  --first K             write scenes K .. K+N-1 (default 0; scene k is the
                        same whatever K and N)
  --family F            table|corner|u_channel|posts|shelf_niche|bin|random_boxes
                        (default: cycle through all)
  --arm-sections 3|4|5  (default: drawn per scene)
  --pairs               each scene at coarse and fine target resolution
  --world-task          each scene as a world/task pair: NAME.world.yaml (the
                        scene, coloured) and NAME.task.yaml (the target
                        unknown: region = its bounds + margin, its colour's
                        HSV range) for tendril-plan TASK --simulate WORLD
  --region-margin M     with --world-task: metres added to every side of the
                        target's bounds (default 0.01)
  --quiet               no list on stdout
  -h, --help            this text
)";

int Usage(const std::string& what) {
  std::fprintf(stderr, "tendril-scenes: %s\n", what.c_str());
  return 2;
}

bool ParseUnsigned(const char* text, unsigned long long* v) {
  if (text == nullptr || *text == '\0' || *text == '-') return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoull(text, &end, 10);
  return errno == 0 && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
  namespace sc = tendril::tools::scenes;
  sc::SceneGenRequest request;
  bool have_count = false, have_seed = false, quiet = false;
  bool have_margin = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const char* next = i + 1 < argc ? argv[i + 1] : nullptr;
    unsigned long long v = 0;
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--count") {
      if (!ParseUnsigned(next, &v) || v < 1 || v > 100000) {
        return Usage("--count needs an integer in 1..100000");
      }
      request.count = static_cast<int>(v);
      have_count = true;
      ++i;
    } else if (arg == "--seed") {
      if (!ParseUnsigned(next, &v)) {
        return Usage("--seed needs a non-negative integer");
      }
      request.seed = v;
      have_seed = true;
      ++i;
    } else if (arg == "--first") {
      if (!ParseUnsigned(next, &v) || v > 1000000) {
        return Usage("--first needs an integer in 0..1000000");
      }
      request.first = static_cast<int>(v);
      ++i;
    } else if (arg == "--out") {
      if (next == nullptr || *next == '\0')
        return Usage("--out needs a folder");
      request.out_dir = next;
      ++i;
    } else if (arg == "--family") {
      const auto f = next ? sc::ParseClutterFamily(next) : std::nullopt;
      if (!f) {
        return Usage(
            "--family takes table, corner, u_channel, posts, shelf_niche, "
            "bin or random_boxes");
      }
      request.family = f;
      ++i;
    } else if (arg == "--arm-sections") {
      if (!ParseUnsigned(next, &v) || v < 3 || v > 5) {
        return Usage("--arm-sections takes 3, 4 or 5");
      }
      request.arm_sections = static_cast<int>(v);
      ++i;
    } else if (arg == "--pairs") {
      request.pairs = true;
    } else if (arg == "--world-task") {
      request.world_task = true;
    } else if (arg == "--region-margin") {
      char* end = nullptr;
      const double m = next ? std::strtod(next, &end) : 0.0;
      if (next == nullptr || end == next || *end != '\0' || !std::isfinite(m) ||
          m <= 0.0 || m > 1.0) {
        return Usage("--region-margin needs metres in (0, 1]");
      }
      request.region_margin = m;
      have_margin = true;
      ++i;
    } else if (arg == "--quiet") {
      quiet = true;
    } else {
      return Usage("unknown argument " + arg + " (see --help)");
    }
  }
  if (!have_count || !have_seed || request.out_dir.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  if (have_margin && !request.world_task) {
    return Usage("--region-margin needs --world-task");
  }
  try {
    const auto scenes = sc::GenerateScenes(request);
    if (!quiet) {
      for (const auto& s : scenes) {
        std::printf(
            "%s  %s %s (%s, %d tri)  %d sections  girth %.3f/%.3f reach  "
            "gap %.1f mm  slot %s %.1f mm  draws %d\n",
            s.yaml_path.c_str(), sc::ClutterFamilyName(s.family),
            s.object.c_str(), s.resolution.c_str(), s.target_triangles,
            s.arm_sections, s.girth, s.reach, 1e3 * s.target_gap,
            s.slot_obstacle.c_str(), 1e3 * s.slot_gap, s.attempts);
        if (!s.task_yaml_path.empty()) {
          std::printf("%s  task scene of %s\n", s.task_yaml_path.c_str(),
                      s.name.c_str());
        }
      }
    }
  } catch (const std::invalid_argument& e) {
    return Usage(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
