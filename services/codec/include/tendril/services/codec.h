#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/model/arm_model.h"
#include "tendril/model/scene.h"
#include "tendril/model/triangle_mesh.h"
#include "tendril/msg/Arm.h"
#include "tendril/msg/PartialMesh.h"
#include "tendril/msg/Plan.h"
#include "tendril/msg/Sim.h"
#include "tendril/planner/grasp_planner.h"

namespace tendril::services {

/// A message that cannot become a core type; what() names the field.
class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Nanoseconds since the epoch as builtin_interfaces/Time.
builtin_interfaces::msg::Time ToTimeMsg(std::int64_t nanoseconds);
/// builtin_interfaces/Time as nanoseconds; throws CodecError when
/// nanosec ≥ 1e9.
std::int64_t FromTimeMsg(const builtin_interfaces::msg::Time& t);

/// A configuration as its message.
msg::ArmConfiguration ToMsg(const planner::Configuration& C);

/// A configuration from its message, checked against the arm: the section
/// count, finite values and the limits. Throws CodecError naming the
/// section (1-based) and field.
planner::Configuration FromMsg(const msg::ArmConfiguration& m,
                               const planner::ArmModel& arm);

/// A planned knot as its message (sections 1-based, 0 for C0).
msg::KnotConfiguration ToMsg(const planner::PlannedKnot& knot,
                             std::uint64_t plan_id,
                             const planner::PlanMetrics& metrics_so_far);

/// The knot's configuration, index and moved section (0-based, −1 for C0)
/// from its message, validated as FromMsg(ArmConfiguration) and the contacts
/// (finite, unit normal, section in range).
planner::PlannedKnot FromMsg(const msg::KnotConfiguration& m,
                             const planner::ArmModel& arm);

/// A whole mesh as a snapshot message (version, observation counts).
msg::PartialMesh ToSnapshotMsg(const planner::TriangleMesh& mesh_W,
                               const std::vector<std::uint32_t>& observations,
                               std::uint64_t version);

/// What changed from `before` (a prefix of `after`'s vertices and triangles)
/// to `after`, as a delta message applying to base_version.
msg::PartialMesh ToDeltaMsg(const planner::TriangleMesh& before,
                            const planner::TriangleMesh& after,
                            const std::vector<std::uint32_t>& observations,
                            std::uint64_t base_version, std::uint64_t version);

/// A contact as its message (section 1-based).
msg::Contact ToMsg(const planner::Contact& contact);

/// What the checker found for the arm in `scene` as rt/tendril/sim/contacts:
/// its contacts with the target and, per section, every collision (an
/// obstacle by name, "target" for penetration beyond the tolerance,
/// "section N" for another section). arm_in is set true.
msg::ArmContacts ToContactsMsg(const planner::Scene& scene,
                               const planner::FeasibilityResult& result);

/// The receiving side of the partial mesh topic.
struct ReceivedMesh {
  planner::TriangleMesh mesh_W;
  std::vector<std::uint32_t> observations;
  std::uint64_t version = 0;
  bool valid = false;  ///< A snapshot has been applied.
  /// The last snapshot as received: deltas may be cumulative against it.
  planner::TriangleMesh snapshot_mesh_W;
  std::vector<std::uint32_t> snapshot_observations;
  std::uint64_t snapshot_version = 0;
};

/// Applies a snapshot (replacing `mesh`) or a delta after validating every
/// index and number; on a CodecError `mesh` is left as it was. A delta
/// applies to mesh->version (chained) or to the last snapshot's version
/// (cumulative: what tendril-perception sends, so that a reader that keeps
/// only the newest sample loses nothing); any other base is an error.
void ApplyMeshMsg(const msg::PartialMesh& m, ReceivedMesh* mesh);

}  // namespace tendril::services
