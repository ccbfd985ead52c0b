#include "tendril/planner/plan_result_json.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace tendril::planner {
namespace {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

}  // namespace

std::string PlanResultJson(const Scene& scene, const PlanResult& result,
                           const PlanResultHeader& header) {
  json doc;
  doc["format"] = "tendril-plan/1";
  doc["scene"] = scene.name;
  doc["strategy"] = header.strategy;
  doc["seed"] = header.seed;
  doc["status"] = PlanStatusName(result.status);
  doc["message"] = result.message;

  json arm;
  const Eigen::Matrix3d R = scene.arm.X_WBase.linear();
  json rotation = json::array();
  for (int r = 0; r < 3; ++r) {
    rotation.push_back(json::array({R(r, 0), R(r, 1), R(r, 2)}));
  }
  arm["base"] = {{"position", Vec(scene.arm.X_WBase.translation())},
                 {"rotation", rotation}};
  json sections = json::array();
  for (const SectionLimits& s : scene.arm.sections) {
    sections.push_back(
        {{"radius", s.radius},
         {"length_limits", json::array({s.length_min, s.length_max})},
         {"curvature_max", s.curvature_max},
         {"phi_limits", json::array({s.phi_min, s.phi_max})}});
  }
  arm["sections"] = sections;
  doc["arm"] = arm;
  doc["friction"] = scene.contact.friction;
  doc["d_contact"] = scene.contact.distance;
  doc["penetration_tolerance"] = scene.contact.penetration_tolerance;

  json knots = json::array();
  for (const PlannedKnot& k : result.knots) {
    json config = json::array();
    for (const SectionConfig& q : k.C) {
      config.push_back(
          {{"length", q.length}, {"curvature", q.curvature}, {"phi", q.phi}});
    }
    json tips = json::array();
    for (const Eigen::Vector3d& p : k.tips_W) tips.push_back(Vec(p));
    knots.push_back({{"sections", config},
                     {"tips", tips},
                     {"moved_section", k.moved_section + 1},
                     {"collision_checks", k.collision_checks},
                     {"planning_time_ms", 1e3 * k.planning_time_s}});
  }
  doc["knots"] = knots;

  json contacts = json::array();
  for (const Contact& c : result.contacts) {
    contacts.push_back({{"section", c.section + 1},
                        {"point", Vec(c.point_W)},
                        {"normal", Vec(c.normal_W)},
                        {"gap", c.gap}});
  }
  doc["contacts"] = contacts;

  const PlanMetrics& m = result.metrics;
  doc["metrics"] = {
      {"knots", m.knots},
      {"planning_time_per_knot_ms", m.planning_time_per_knot_ms},
      {"total_planning_time_s", m.total_planning_time_s},
      {"avg_collision_checks_per_knot", m.avg_collision_checks_per_knot},
      {"path_length_m", m.path_length_m},
      {"epsilon", m.epsilon}};
  // nlohmann writes non-finite doubles as null and finite ones round-trip.
  return doc.dump(1) + "\n";
}

void WritePlanResultJson(const Scene& scene, const PlanResult& result,
                         const PlanResultHeader& header,
                         const std::string& path) {
  const std::string text = PlanResultJson(scene, result, header);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << text;
  if (!out.flush()) throw std::runtime_error(path + ": write failed");
}

}  // namespace tendril::planner
