#include "tendril/services/codec.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/PlanPubSubTypes.h"

namespace tendril::services {
namespace {

planner::ArmModel Arm() {
  planner::ArmModel arm;
  arm.sections = {{0.02, 0.1, 0.25, 17.5, -M_PI, M_PI},
                  {0.015, 0.08, 0.2, 25.0, -1.0, 1.0}};
  return arm;
}

planner::TriangleMesh Tetra() {
  planner::TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  m.visible = {1, 0, 1, 0};
  return m;
}

TEST(CodecTest, TimeRoundTrip) {
  for (std::int64_t ns :
       {0LL, 1LL, 999999999LL, 1700000000123456789LL, -1LL, -1500000000LL}) {
    EXPECT_EQ(FromTimeMsg(ToTimeMsg(ns)), ns);
  }
  builtin_interfaces::msg::Time bad;
  bad.nanosec(1000000000u);
  EXPECT_THROW(FromTimeMsg(bad), CodecError);
}

TEST(CodecTest, KnotRoundTripThroughCdr) {
  const planner::ArmModel arm = Arm();
  planner::PlannedKnot knot;
  knot.index = 7;
  knot.moved_section = 1;
  knot.C = {{0.12, 3.5, 0.25}, {0.1, 12.0, -0.5}};
  knot.contacts.push_back(
      {1, 0.05, {0.1, 0.2, 0.3}, {0, 0, 1}, {0.1, 0.2, 0.31}, 0.002});
  planner::PlanMetrics metrics;
  metrics.knots = 7;
  metrics.path_length_m = 0.5;
  const msg::KnotConfiguration m = ToMsg(knot, 42, metrics);
  EXPECT_EQ(m.moved_section(), 2u);
  EXPECT_EQ(m.contacts()[0].section(), 2u);

  // Through the wire format the DDS type support uses.
  msg::KnotConfigurationPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(
          const_cast<msg::KnotConfiguration*>(&m))());
  ASSERT_TRUE(
      type.serialize(const_cast<msg::KnotConfiguration*>(&m), &payload));
  msg::KnotConfiguration back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.plan_id(), 42u);

  const planner::PlannedKnot k = FromMsg(back, arm);
  EXPECT_EQ(k.index, 7);
  EXPECT_EQ(k.moved_section, 1);
  EXPECT_EQ(k.C, knot.C);
  ASSERT_EQ(k.contacts.size(), 1u);
  EXPECT_EQ(k.contacts[0].section, 1);
  EXPECT_EQ(k.contacts[0].point_W, knot.contacts[0].point_W);
  EXPECT_EQ(k.contacts[0].gap, 0.002);
  EXPECT_EQ(back.metrics().path_length_m(), 0.5);
}

TEST(CodecTest, BadKnotsAreRejectedWithTheField) {
  const planner::ArmModel arm = Arm();
  planner::PlannedKnot knot;
  knot.index = 3;
  knot.moved_section = 0;
  knot.C = {{0.12, 3.5, 0.25}, {0.1, 12.0, -0.5}};
  auto expect_error = [&](msg::KnotConfiguration m, const std::string& part) {
    try {
      FromMsg(m, arm);
      ADD_FAILURE() << "accepted a bad knot (" << part << ")";
    } catch (const CodecError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << e.what();
    }
  };
  msg::KnotConfiguration m = ToMsg(knot, 1, {});
  m.configuration().sections()[1].curvature(
      std::numeric_limits<double>::quiet_NaN());
  expect_error(m, "section 2");
  m = ToMsg(knot, 1, {});
  m.configuration().sections()[1].phi(2.0);  // Outside [−1, 1].
  expect_error(m, "phi");
  m = ToMsg(knot, 1, {});
  m.configuration().sections().pop_back();
  expect_error(m, "1 sections");
  m = ToMsg(knot, 1, {});
  m.moved_section(9);
  expect_error(m, "moved_section");
  m = ToMsg(knot, 1, {});
  msg::Contact c;
  c.section(1);
  c.normal().z(2.0);
  m.contacts().push_back(c);
  expect_error(m, "contacts[0].normal");
}

TEST(CodecTest, MeshSnapshotThenDeltas) {
  planner::TriangleMesh before = Tetra();
  ReceivedMesh received;
  ApplyMeshMsg(ToSnapshotMsg(before, {3, 0, 1, 0}, 5), &received);
  ASSERT_TRUE(received.valid);
  EXPECT_EQ(received.version, 5u);
  EXPECT_EQ(received.mesh_W.vertices, before.vertices);
  EXPECT_EQ(received.mesh_W.visible, before.visible);
  EXPECT_EQ(received.observations[0], 3u);

  // The mesh grows by a vertex and a triangle, and vertex 1 becomes seen.
  planner::TriangleMesh after = before;
  after.vertices.push_back({1, 1, 1});
  after.visible.push_back(1);
  after.triangles.emplace_back(1, 2, 4);
  after.visible[1] = 1;
  const msg::PartialMesh delta =
      ToDeltaMsg(before, after, {3, 1, 1, 0, 1}, 5, 6);
  EXPECT_EQ(delta.vertices().size(), 1u);
  EXPECT_EQ(delta.updates().size(), 1u);
  ApplyMeshMsg(delta, &received);
  EXPECT_EQ(received.version, 6u);
  EXPECT_EQ(received.mesh_W.vertices, after.vertices);
  EXPECT_EQ(received.mesh_W.triangles, after.triangles);
  EXPECT_EQ(received.mesh_W.visible, after.visible);

  // A delta for another version, or with a bad index, changes nothing.
  const ReceivedMesh kept = received;
  EXPECT_THROW(ApplyMeshMsg(delta, &received), CodecError);  // Base 5 ≠ 6.
  msg::PartialMesh bad = ToDeltaMsg(after, after, {}, 6, 7);
  msg::MeshTriangle t;
  t.a(0);
  t.b(1);
  t.c(99);
  bad.triangles().push_back(t);
  EXPECT_THROW(ApplyMeshMsg(bad, &received), CodecError);
  msg::PartialMesh nan = ToSnapshotMsg(after, {}, 8);
  nan.vertices()[2].position().y(std::numeric_limits<double>::infinity());
  EXPECT_THROW(ApplyMeshMsg(nan, &received), CodecError);
  EXPECT_EQ(received.version, kept.version);
  EXPECT_EQ(received.mesh_W.triangles, kept.mesh_W.triangles);
  ReceivedMesh empty;
  EXPECT_THROW(ApplyMeshMsg(delta, &empty), CodecError);  // No snapshot yet.
}

TEST(CodecTest, CumulativeDeltasSurviveALostOne) {
  // Deltas against the last snapshot: a reader that keeps only the newest
  // sample may miss some, and must still end with the whole mesh.
  planner::TriangleMesh snapshot = Tetra();
  planner::TriangleMesh one = snapshot;
  one.visible[1] = 1;
  planner::TriangleMesh two = one;
  two.vertices.push_back({1, 1, 1});
  two.visible.push_back(1);
  two.triangles.emplace_back(1, 2, 4);
  two.visible[2] = 1;
  const msg::PartialMesh d6 = ToDeltaMsg(snapshot, one, {}, 5, 6);
  const msg::PartialMesh d7 = ToDeltaMsg(snapshot, two, {}, 5, 7);

  ReceivedMesh all, lossy;
  ApplyMeshMsg(ToSnapshotMsg(snapshot, {}, 5), &all);
  ApplyMeshMsg(ToSnapshotMsg(snapshot, {}, 5), &lossy);
  ApplyMeshMsg(d6, &all);
  ApplyMeshMsg(d7, &all);
  ApplyMeshMsg(d7, &lossy);  // d6 lost.
  for (const ReceivedMesh* r : {&all, &lossy}) {
    EXPECT_EQ(r->version, 7u);
    EXPECT_EQ(r->mesh_W.vertices, two.vertices);
    EXPECT_EQ(r->mesh_W.triangles, two.triangles);
    EXPECT_EQ(r->mesh_W.visible, two.visible);
  }
  // The older delta arriving late is refused and changes nothing.
  EXPECT_THROW(ApplyMeshMsg(d6, &lossy), CodecError);
  EXPECT_EQ(lossy.mesh_W.visible, two.visible);
}

TEST(CodecTest, ContactsReportNamesWhatCollides) {
  const planner::Scene scene = planner::LoadScene(
      std::string(TENDRIL_SOURCE_DIR) + "/deploy/scenes/teapot_u.yaml");
  const planner::FeasibilityChecker checker(scene);
  planner::FeasibilityRequest request;
  request.compute_contacts = true;

  // C0 is free: no collision, and the contacts are the checker's.
  const planner::FeasibilityResult free = checker.Check(scene.initial, request);
  ASSERT_TRUE(free.feasible);
  const msg::ArmContacts ok = ToContactsMsg(scene, free);
  EXPECT_TRUE(ok.arm_in());
  EXPECT_TRUE(ok.collisions().empty());
  ASSERT_EQ(ok.contacts().size(), free.contacts.size());
  for (size_t k = 0; k < free.contacts.size(); ++k) {
    EXPECT_EQ(ok.contacts()[k].section(),
              std::uint32_t(free.contacts[k].section + 1));
    EXPECT_EQ(ok.contacts()[k].point().x(), free.contacts[k].point_W.x());
  }

  // Section 1 bent away from the teapot: it hits the right wall (6.5 mm off
  // at C0; a 0.1 m arc of curvature 10 swings 46 mm sideways).
  planner::Configuration C = scene.initial;
  C[0].curvature = 10.0;
  C[0].phi = M_PI;  // Bend toward the base's −x: world +x, the wall.
  const msg::ArmContacts hit = ToContactsMsg(scene, checker.Check(C, request));
  bool wall = false;
  for (const msg::Collision& c : hit.collisions()) {
    wall = wall || (c.section() == 1 && c.other() == "wall_right");
  }
  EXPECT_TRUE(wall);
}

}  // namespace
}  // namespace tendril::services
