#include "tendril/services/codec.h"

#include <cmath>
#include <string>

#include "tendril/model/configuration.h"

namespace tendril::services {
namespace {

[[noreturn]] void Fail(const std::string& what) { throw CodecError(what); }

msg::Vector3 ToVec(const Eigen::Vector3d& v) {
  msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

Eigen::Vector3d FromVec(const msg::Vector3& m, const std::string& field) {
  const Eigen::Vector3d v(m.x(), m.y(), m.z());
  if (!v.allFinite()) Fail(field + " is not finite");
  return v;
}

msg::PlanMetrics ToMetrics(const planner::PlanMetrics& p) {
  msg::PlanMetrics m;
  m.knots(static_cast<std::uint32_t>(p.knots));
  m.planning_time_per_knot_ms(p.planning_time_per_knot_ms);
  m.total_planning_time_s(p.total_planning_time_s);
  m.avg_collision_checks_per_knot(p.avg_collision_checks_per_knot);
  m.path_length_m(p.path_length_m);
  m.epsilon(p.epsilon);
  return m;
}

msg::MeshVertex ToVertex(const planner::TriangleMesh& mesh, int v,
                         const std::vector<std::uint32_t>& observations) {
  msg::MeshVertex m;
  m.position(ToVec(mesh.vertices[v]));
  m.visible(v < static_cast<int>(mesh.visible.size()) && mesh.visible[v]);
  m.observations(v < static_cast<int>(observations.size()) ? observations[v]
                                                           : 0);
  return m;
}

}  // namespace

builtin_interfaces::msg::Time ToTimeMsg(std::int64_t nanoseconds) {
  builtin_interfaces::msg::Time t;
  std::int64_t sec = nanoseconds / 1000000000;
  std::int64_t ns = nanoseconds % 1000000000;
  if (ns < 0) {
    ns += 1000000000;
    --sec;
  }
  t.sec(static_cast<std::int32_t>(sec));
  t.nanosec(static_cast<std::uint32_t>(ns));
  return t;
}

std::int64_t FromTimeMsg(const builtin_interfaces::msg::Time& t) {
  if (t.nanosec() >= 1000000000u) Fail("stamp.nanosec is not below 1e9");
  return std::int64_t(t.sec()) * 1000000000 + t.nanosec();
}

msg::ArmConfiguration ToMsg(const planner::Configuration& C) {
  msg::ArmConfiguration m;
  for (const planner::SectionConfig& q : C) {
    msg::SectionConfig s;
    s.length(q.length);
    s.curvature(q.curvature);
    s.phi(q.phi);
    m.sections().push_back(s);
  }
  return m;
}

planner::Configuration FromMsg(const msg::ArmConfiguration& m,
                               const planner::ArmModel& arm) {
  if (static_cast<int>(m.sections().size()) != arm.num_sections()) {
    Fail("configuration has " + std::to_string(m.sections().size()) +
         " sections, the arm has " + std::to_string(arm.num_sections()));
  }
  planner::Configuration C;
  for (size_t k = 0; k < m.sections().size(); ++k) {
    const msg::SectionConfig& s = m.sections()[k];
    C.push_back({s.length(), s.curvature(), s.phi()});
  }
  std::string why;
  if (!planner::WithinLimits(arm, C, &why)) Fail("configuration: " + why);
  return C;
}

msg::KnotConfiguration ToMsg(const planner::PlannedKnot& knot,
                             std::uint64_t plan_id,
                             const planner::PlanMetrics& metrics_so_far) {
  msg::KnotConfiguration m;
  m.header().frame_id("world");
  m.plan_id(plan_id);
  m.index(static_cast<std::uint32_t>(knot.index));
  m.configuration(ToMsg(knot.C));
  m.moved_section(static_cast<std::uint32_t>(knot.moved_section + 1));
  for (const planner::Contact& c : knot.contacts)
    m.contacts().push_back(ToMsg(c));
  m.metrics(ToMetrics(metrics_so_far));
  return m;
}

msg::Contact ToMsg(const planner::Contact& contact) {
  msg::Contact mc;
  mc.section(static_cast<std::uint32_t>(contact.section + 1));
  mc.point(ToVec(contact.point_W));
  mc.normal(ToVec(contact.normal_W));
  mc.gap(contact.gap);
  return mc;
}

msg::ArmContacts ToContactsMsg(const planner::Scene& scene,
                               const planner::FeasibilityResult& result) {
  msg::ArmContacts m;
  m.header().frame_id("world");
  m.arm_in(true);
  for (const planner::Contact& c : result.contacts) {
    m.contacts().push_back(ToMsg(c));
  }
  auto add = [&m](int section, const std::string& other) {
    msg::Collision col;
    col.section(static_cast<std::uint32_t>(section + 1));
    col.other(other);
    m.collisions().push_back(col);
  };
  for (size_t k = 0; k < result.sections.size(); ++k) {
    const planner::SectionFeasibility& s = result.sections[k];
    const int section = static_cast<int>(k);
    for (int o : s.obstacles) {
      add(section, o >= 0 && o < static_cast<int>(scene.obstacles.size())
                       ? scene.obstacles[o].name
                       : "obstacle " + std::to_string(o));
    }
    if (s.obstacle.found() && s.obstacles.empty()) add(section, "obstacle");
    if (s.penetration.found()) add(section, "target");
    for (int j : s.self_collisions) {
      add(section, "section " + std::to_string(j + 1));
    }
  }
  return m;
}

planner::PlannedKnot FromMsg(const msg::KnotConfiguration& m,
                             const planner::ArmModel& arm) {
  planner::PlannedKnot knot;
  knot.C = FromMsg(m.configuration(), arm);
  knot.index = static_cast<int>(m.index());
  if (m.moved_section() > static_cast<std::uint32_t>(arm.num_sections())) {
    Fail("moved_section " + std::to_string(m.moved_section()) +
         " is not a section");
  }
  if ((m.index() == 0) != (m.moved_section() == 0)) {
    Fail("moved_section must be 0 exactly for knot 0 (C0)");
  }
  knot.moved_section = static_cast<int>(m.moved_section()) - 1;
  for (size_t k = 0; k < m.contacts().size(); ++k) {
    const msg::Contact& mc = m.contacts()[k];
    const std::string field = "contacts[" + std::to_string(k) + "]";
    if (mc.section() < 1 ||
        mc.section() > static_cast<std::uint32_t>(arm.num_sections())) {
      Fail(field + ".section is not a section");
    }
    planner::Contact c;
    c.section = static_cast<int>(mc.section()) - 1;
    c.point_W = FromVec(mc.point(), field + ".point");
    c.normal_W = FromVec(mc.normal(), field + ".normal");
    if (std::abs(c.normal_W.norm() - 1.0) > 1e-6) {
      Fail(field + ".normal is not a unit vector");
    }
    if (!std::isfinite(mc.gap())) Fail(field + ".gap is not finite");
    c.gap = mc.gap();
    knot.contacts.push_back(c);
  }
  knot.tips_W = planner::TipPoints(arm, knot.C);
  return knot;
}

msg::PartialMesh ToSnapshotMsg(const planner::TriangleMesh& mesh_W,
                               const std::vector<std::uint32_t>& observations,
                               std::uint64_t version) {
  msg::PartialMesh m;
  m.header().frame_id("world");
  m.version(version);
  m.is_delta(false);
  m.base_version(0);
  m.first_vertex(0);
  m.first_triangle(0);
  for (int v = 0; v < mesh_W.num_vertices(); ++v) {
    m.vertices().push_back(ToVertex(mesh_W, v, observations));
  }
  for (const Eigen::Vector3i& t : mesh_W.triangles) {
    msg::MeshTriangle mt;
    mt.a(t[0]);
    mt.b(t[1]);
    mt.c(t[2]);
    m.triangles().push_back(mt);
  }
  return m;
}

msg::PartialMesh ToDeltaMsg(const planner::TriangleMesh& before,
                            const planner::TriangleMesh& after,
                            const std::vector<std::uint32_t>& observations,
                            std::uint64_t base_version, std::uint64_t version) {
  if (before.num_vertices() > after.num_vertices() ||
      before.num_triangles() > after.num_triangles()) {
    throw std::invalid_argument("ToDeltaMsg: the mesh shrank");
  }
  msg::PartialMesh m;
  m.header().frame_id("world");
  m.version(version);
  m.is_delta(true);
  m.base_version(base_version);
  m.first_vertex(before.num_vertices());
  m.first_triangle(before.num_triangles());
  for (int v = before.num_vertices(); v < after.num_vertices(); ++v) {
    m.vertices().push_back(ToVertex(after, v, observations));
  }
  for (int t = before.num_triangles(); t < after.num_triangles(); ++t) {
    msg::MeshTriangle mt;
    mt.a(after.triangles[t][0]);
    mt.b(after.triangles[t][1]);
    mt.c(after.triangles[t][2]);
    m.triangles().push_back(mt);
  }
  for (int v = 0; v < before.num_vertices(); ++v) {
    const bool was =
        v < static_cast<int>(before.visible.size()) && before.visible[v];
    const bool is =
        v < static_cast<int>(after.visible.size()) && after.visible[v];
    if (was != is) {
      msg::VertexUpdate u;
      u.index(v);
      u.visible(is);
      u.observations(v < static_cast<int>(observations.size()) ? observations[v]
                                                               : 0);
      m.updates().push_back(u);
    }
  }
  return m;
}

void ApplyMeshMsg(const msg::PartialMesh& m, ReceivedMesh* mesh) {
  ReceivedMesh next = m.is_delta() ? *mesh : ReceivedMesh{};
  if (m.is_delta()) {
    if (!mesh->valid) Fail("delta before any snapshot");
    if (m.base_version() == mesh->version) {
      // Chained onto what was applied last.
    } else if (m.base_version() == mesh->snapshot_version) {
      next.mesh_W = mesh->snapshot_mesh_W;
      next.observations = mesh->snapshot_observations;
    } else {
      Fail("delta applies to version " + std::to_string(m.base_version()) +
           ", the mesh is at " + std::to_string(mesh->version) +
           " and its last snapshot at " +
           std::to_string(mesh->snapshot_version));
    }
    if (m.version() <= mesh->version) {
      Fail("delta version " + std::to_string(m.version()) +
           " is not newer than the mesh's " + std::to_string(mesh->version));
    }
  } else if (m.first_vertex() != 0 || m.first_triangle() != 0) {
    Fail("snapshot must start at vertex 0 and triangle 0");
  }
  if (m.first_vertex() !=
      static_cast<std::uint32_t>(next.mesh_W.num_vertices())) {
    Fail("first_vertex " + std::to_string(m.first_vertex()) +
         " does not follow the mesh's " +
         std::to_string(next.mesh_W.num_vertices()) + " vertices");
  }
  if (m.first_triangle() !=
      static_cast<std::uint32_t>(next.mesh_W.num_triangles())) {
    Fail("first_triangle does not follow the mesh's triangles");
  }
  for (size_t k = 0; k < m.vertices().size(); ++k) {
    const msg::MeshVertex& v = m.vertices()[k];
    next.mesh_W.vertices.push_back(
        FromVec(v.position(), "vertices[" + std::to_string(k) + "].position"));
    next.mesh_W.visible.push_back(v.visible() ? 1 : 0);
    next.observations.push_back(v.observations());
  }
  const std::uint32_t nv = next.mesh_W.num_vertices();
  for (size_t k = 0; k < m.triangles().size(); ++k) {
    const msg::MeshTriangle& t = m.triangles()[k];
    if (t.a() >= nv || t.b() >= nv || t.c() >= nv) {
      Fail("triangles[" + std::to_string(k) + "] indexes a missing vertex");
    }
    next.mesh_W.triangles.emplace_back(t.a(), t.b(), t.c());
  }
  for (size_t k = 0; k < m.updates().size(); ++k) {
    const msg::VertexUpdate& u = m.updates()[k];
    if (u.index() >= nv) {
      Fail("updates[" + std::to_string(k) + "] names a missing vertex");
    }
    next.mesh_W.visible[u.index()] = u.visible() ? 1 : 0;
    next.observations[u.index()] = u.observations();
  }
  next.version = m.version();
  next.valid = true;
  if (!m.is_delta()) {
    next.snapshot_mesh_W = next.mesh_W;
    next.snapshot_observations = next.observations;
    next.snapshot_version = next.version;
  }
  *mesh = std::move(next);
}

}  // namespace tendril::services
