#include "tendril/scene_view/foxglove_scene.h"

#include <functional>
#include <nlohmann/json.hpp>

#include "tendril/mcap/mcap_writer.h"
#include "tendril/model/io/world_export.h"
#include "tendril/model/kinematics.h"

namespace tendril::scene_view {

namespace {

using nlohmann::json;

constexpr int kSegmentsPerSection = 16;

json Time(std::uint64_t ns) {
  return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}};
}
json Point(const Eigen::Vector3d& p) {
  return {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}};
}
json Color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}
json IdentityPose() {
  return {{"position", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}, {"w", 1.0}}}};
}

// An entity with every primitive list present (empty), as viewers expect.
json Entity(const std::string& id, std::uint64_t stamp_ns) {
  json e = {{"timestamp", Time(stamp_ns)},
            {"frame_id", "world"},
            {"id", id},
            {"lifetime", Time(0)},
            {"frame_locked", false},
            {"metadata", json::array()}};
  for (const char* k : {"arrows", "cubes", "spheres", "cylinders", "lines",
                        "triangles", "texts", "models"}) {
    e[k] = json::array();
  }
  return e;
}

// A triangle list primitive of a mesh, one colour per vertex.
json Triangles(const planner::TriangleMesh& m,
               const std::function<json(int)>& vertex_color) {
  json points = json::array(), colors = json::array(), indices = json::array();
  for (int v = 0; v < m.num_vertices(); ++v) {
    points.push_back(Point(m.vertices[v]));
    colors.push_back(vertex_color(v));
  }
  for (const Eigen::Vector3i& t : m.triangles) {
    for (int i = 0; i < 3; ++i) indices.push_back(t[i]);
  }
  return {{"pose", IdentityPose()},
          {"points", points},
          {"color", Color(1, 1, 1, 1)},
          {"colors", colors},
          {"indices", indices}};
}

}  // namespace

const std::string& SceneUpdateJsonSchema() {
  static const std::string schema = [] {
    const json number = {{"type", "number"}};
    const json integer = {{"type", "integer"}};
    const json time = {{"type", "object"},
                       {"properties", {{"sec", integer}, {"nsec", integer}}}};
    const json vec3 = {
        {"type", "object"},
        {"properties", {{"x", number}, {"y", number}, {"z", number}}}};
    const json quat = {
        {"type", "object"},
        {"properties",
         {{"x", number}, {"y", number}, {"z", number}, {"w", number}}}};
    const json color = {
        {"type", "object"},
        {"properties",
         {{"r", number}, {"g", number}, {"b", number}, {"a", number}}}};
    const json pose = {
        {"type", "object"},
        {"properties", {{"position", vec3}, {"orientation", quat}}}};
    auto list = [](const json& item) {
      return json{{"type", "array"}, {"items", item}};
    };
    const json sphere = {
        {"type", "object"},
        {"properties", {{"pose", pose}, {"size", vec3}, {"color", color}}}};
    const json line = {{"type", "object"},
                       {"properties",
                        {{"type", integer},
                         {"pose", pose},
                         {"thickness", number},
                         {"scale_invariant", {{"type", "boolean"}}},
                         {"points", list(vec3)},
                         {"color", color},
                         {"colors", list(color)},
                         {"indices", list(integer)}}}};
    const json triangles = {{"type", "object"},
                            {"properties",
                             {{"pose", pose},
                              {"points", list(vec3)},
                              {"color", color},
                              {"colors", list(color)},
                              {"indices", list(integer)}}}};
    const json any_list = {{"type", "array"}};
    const json entity = {{"type", "object"},
                         {"properties",
                          {{"timestamp", time},
                           {"frame_id", {{"type", "string"}}},
                           {"id", {{"type", "string"}}},
                           {"lifetime", time},
                           {"frame_locked", {{"type", "boolean"}}},
                           {"metadata", any_list},
                           {"arrows", any_list},
                           {"cubes", any_list},
                           {"spheres", list(sphere)},
                           {"cylinders", any_list},
                           {"lines", list(line)},
                           {"triangles", list(triangles)},
                           {"texts", any_list},
                           {"models", any_list}}}};
    const json deletion = {{"type", "object"},
                           {"properties",
                            {{"timestamp", time},
                             {"type", integer},
                             {"id", {{"type", "string"}}}}}};
    const json update = {
        {"title", kSceneSchemaName},
        {"type", "object"},
        {"properties",
         {{"deletions", list(deletion)}, {"entities", list(entity)}}}};
    return update.dump();
  }();
  return schema;
}

std::string SceneUpdateJson(const planner::Scene& scene,
                            const planner::PlannedKnot& knot,
                            const planner::TriangleMesh* mesh, bool obstacles,
                            std::uint64_t stamp_ns) {
  json entities = json::array();
  json arm = Entity("arm", stamp_ns);
  const planner::ArmFrames frames = planner::ComputeFrames(scene.arm, knot.C);
  for (int k = 0; k < scene.arm.num_sections(); ++k) {
    json points = json::array();
    for (int i = 0; i <= kSegmentsPerSection; ++i) {
      const double t = knot.C[k].length * i / kSegmentsPerSection;
      points.push_back(Point(planner::BackbonePoint(frames, knot.C, k, t)));
    }
    const bool odd = k % 2 == 1;
    arm["lines"].push_back(
        {{"type", 0},  // LINE_STRIP
         {"pose", IdentityPose()},
         {"thickness", 2.0 * scene.arm.sections[k].radius},
         {"scale_invariant", false},
         {"points", points},
         {"color", odd ? Color(0.2, 0.4, 0.9, 1) : Color(0.1, 0.2, 0.6, 1)},
         {"colors", json::array()},
         {"indices", json::array()}});
  }
  entities.push_back(arm);
  json contacts = Entity("contacts", stamp_ns);
  for (const planner::Contact& c : knot.contacts) {
    json pose = IdentityPose();
    pose["position"] = Point(c.point_W);
    contacts["spheres"].push_back(
        {{"pose", pose},
         {"size", {{"x", 0.01}, {"y", 0.01}, {"z", 0.01}}},
         {"color", Color(0.9, 0.1, 0.1, 1)}});
  }
  entities.push_back(contacts);
  if (mesh != nullptr) {
    json m = Entity("partial_mesh", stamp_ns);
    m["triangles"].push_back(Triangles(*mesh, [mesh](int v) {
      const bool seen =
          v < static_cast<int>(mesh->visible.size()) && mesh->visible[v] != 0;
      return seen ? Color(0.2, 0.8, 0.3, 1) : Color(0.55, 0.55, 0.55, 0.6);
    }));
    entities.push_back(m);
  }
  if (obstacles) {
    json o = Entity("obstacles", stamp_ns);
    for (const planner::Obstacle& obstacle : scene.obstacles) {
      const Eigen::Vector3d& c = obstacle.color;
      const json color = Color(c.x(), c.y(), c.z(), 0.5);
      o["triangles"].push_back(Triangles(planner::ObstacleMesh(obstacle),
                                         [&color](int) { return color; }));
    }
    entities.push_back(o);
  }
  return json{{"deletions", json::array()}, {"entities", entities}}.dump();
}

SceneMcapWriter::SceneMcapWriter(const std::string& path,
                                 const planner::Scene& scene,
                                 const std::string& library)
    : scene_(scene) {
  mcap::McapWriterOptions options;
  options.profile = "";
  options.library = library;
  writer_ = std::make_unique<mcap::McapWriter>(path, options);
  const std::uint16_t schema = writer_->AddSchema(
      kSceneSchemaName, "jsonschema", SceneUpdateJsonSchema());
  channel_ = writer_->AddChannel(schema, kSceneTopic, "json", {});
}

SceneMcapWriter::~SceneMcapWriter() = default;

void SceneMcapWriter::Write(const planner::PlannedKnot& knot,
                            const planner::TriangleMesh* mesh,
                            std::uint64_t log_time_ns) {
  const std::string text =
      SceneUpdateJson(scene_, knot, mesh, sequence_ == 0, log_time_ns);
  writer_->WriteMessage(
      channel_, ++sequence_, log_time_ns, log_time_ns,
      {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

void SceneMcapWriter::Close() { writer_->Close(); }

}  // namespace tendril::scene_view
