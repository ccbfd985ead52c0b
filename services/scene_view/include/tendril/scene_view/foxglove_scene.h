#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "tendril/model/scene.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::mcap {
class McapWriter;
}

namespace tendril::scene_view {

/// The topic and schema of the 3D view.
inline constexpr const char* kSceneTopic = "/tendril/scene";
inline constexpr const char* kSceneSchemaName = "foxglove.SceneUpdate";

/// The JSON schema (encoding "jsonschema") of foxglove.SceneUpdate as far as
/// the scene messages use it, written for this project from Foxglove's
/// published message definition.
const std::string& SceneUpdateJsonSchema();

/// One knot of the 3D view, in W (frame_id "world"): the arm as one line
/// strip per section (16 segments, as thick as the section, colours
/// alternating), the contacts as small red spheres, and, when `mesh` is
/// given, the partial mesh as triangles (observed vertices green, unseen
/// grey) and, when `obstacles` is true, every obstacle as translucent
/// triangles in its scene colour. Entities keep their id (arm, contacts,
/// partial_mesh, obstacles) and have no lifetime, so a viewer keeps the
/// mesh and the obstacles until a later message replaces them.
std::string SceneUpdateJson(const planner::Scene& scene,
                            const planner::PlannedKnot& knot,
                            const planner::TriangleMesh* mesh, bool obstacles,
                            std::uint64_t stamp_ns);

/// Writes the 3D view of a plan as an MCAP file with the one channel
/// /tendril/scene (foxglove.SceneUpdate, JSON). Throws mcap::McapError when
/// the file cannot be written.
class SceneMcapWriter {
 public:
  /// Creates (truncates) `path`, naming `library` as its writer; keeps a
  /// copy of `scene`.
  SceneMcapWriter(const std::string& path, const planner::Scene& scene,
                  const std::string& library = "tendril");
  ~SceneMcapWriter();
  SceneMcapWriter(const SceneMcapWriter&) = delete;
  SceneMcapWriter& operator=(const SceneMcapWriter&) = delete;

  /// Writes the view of a knot logged at `log_time_ns`; `mesh` (nullptr:
  /// unchanged since the last knot) is the partial mesh it was planned on.
  /// The first knot carries the obstacles too.
  void Write(const planner::PlannedKnot& knot,
             const planner::TriangleMesh* mesh, std::uint64_t log_time_ns);
  /// Finishes the file; also done by the destructor.
  void Close();
  /// Messages written.
  std::uint32_t messages() const { return sequence_; }

 private:
  planner::Scene scene_;  // A copy: the replay's goes before Close().
  std::unique_ptr<mcap::McapWriter> writer_;
  std::uint16_t channel_ = 0;
  std::uint32_t sequence_ = 0;
};

}  // namespace tendril::scene_view
