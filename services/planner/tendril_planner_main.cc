// tendril-planner: on each grasp request, runs the planner library
// progressively. Every knot is published the moment it is generated; before
// planning the next one it waits until the executor has reached the knot
// (minus a look-ahead), and takes the newest partial mesh, so sections that
// paused for lack of visible vertices resume when the camera reveals more.
// Publishes status and, at the end, the same RESULT.json / WORLD.obj as
// tendril-plan.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "tendril/model/configuration.h"
#include "tendril/model/io/world_export.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/MeshBlocksPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/perception/fused_mesh_ply.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/planner_service/plan_session.h"
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/log.h"
#include "tendril/services/mesh_blocks.h"
#include "tendril/services/node.h"
#include "tendril/services/supervision.h"
#include "tendril/viz/plan_image.h"

namespace {

using namespace tendril;

constexpr const char* kUsage = R"(usage: tendril-planner [options]

Waits for grasp requests on rt/tendril/planner/request and plans them,
publishing rt/tendril/planner/knots and rt/tendril/planner/status. A task
scene (the target unknown but for its region) is planned from the fused
mesh on rt/tendril/perception/mesh_blocks and the obstacle map on
rt/tendril/perception/octomap (tendril-perception --plugin fusion); a
contact then counts only on an observed surface.

options:
  --out RESULT.json     write each finished plan (plan-result.md)
  --world WORLD.obj     write the scene geometry of each plan
  --png FILE            draw each finished plan from two viewpoints
  --mesh-out PARTIAL.ply  for a task scene: write the fused mesh as the
                        planner last received it (before its margins), with
                        each vertex's observation count (PLY)
  --lookahead N         plan up to N knots ahead of the executor (1)
  --visibility MODE     mesh: a vertex is visible once the partial mesh
                        topic says so (the default; needs tendril-perception);
                        all: every vertex visible from the start
  --perception-timeout S  with mesh visibility: pause planning when no
                        partial mesh has come for S seconds, until it is back
                        (5)
  --once                exit after the first plan
  --local               keep DDS traffic on this machine
  --domain N            DDS domain id
  --profile NAME        participant profile (default TENDRIL_PARTICIPANT)
  --security DIR        DDS Security files of deploy/pki.sh (TENDRIL_SECURITY)
  --identity NAME       whose files in DIR (default: this service's)
  -h, --help
)";

using services::Log;
namespace topics = services::topics;

struct Wiring {
  services::Writer<msg::KnotConfiguration> knots;
  services::Writer<msg::PlannerStatus> status;
  services::Reader<msg::ExecutorStatus> executor;
  services::Reader<msg::PartialMesh> mesh;
  services::Reader<msg::MeshBlocks> blocks;
  services::Reader<octomap_msgs::msg::Octomap> octomap;
};

void PublishPlannerStatus(const Wiring& w, std::uint64_t plan_id,
                          msg::PlannerState state, const std::string& message,
                          const planner::PlanMetrics& metrics,
                          const planner_service::KnotView& view = {}) {
  msg::PlannerStatus s;
  s.view().updated(view.updated);
  s.view().frame_stamp(services::ToTimeMsg(view.frame_stamp_ns));
  s.view().frames(view.frames);
  s.view().map_updated(view.map_updated);
  s.view().map_stamp(services::ToTimeMsg(view.map_stamp_ns));
  s.header().stamp(services::ToTimeMsg(services::NowNanoseconds()));
  s.plan_id(plan_id);
  s.state(state);
  s.message(message);
  msg::PlanMetrics m;
  m.knots(metrics.knots);
  m.planning_time_per_knot_ms(metrics.planning_time_per_knot_ms);
  m.total_planning_time_s(metrics.total_planning_time_s);
  m.avg_collision_checks_per_knot(metrics.avg_collision_checks_per_knot);
  m.path_length_m(metrics.path_length_m);
  m.epsilon(metrics.epsilon);
  s.metrics(m);
  w.status.Write(s);
}

msg::PlannerState ToMsg(planner_service::SessionState s) {
  return s == planner_service::SessionState::kPaused ? msg::PLANNER_PAUSED
                                                     : msg::PLANNER_PROBING;
}

// The plan session's outside world over DDS.
class DdsLink : public planner_service::SessionLink {
 public:
  // `fused`: the target is unknown; meshes come per block into `blocks`
  // (kept across plans, as the topic's history is).
  DdsLink(const Wiring& wiring, std::uint64_t plan_id,
          services::MeshBlockAssembler* fused)
      : w_(wiring), plan_id_(plan_id), fused_(fused) {}

  void PublishKnot(const planner::PlannedKnot& knot,
                   const planner::PlanMetrics& so_far,
                   const planner_service::KnotView& view) override {
    msg::KnotConfiguration m = services::ToMsg(knot, plan_id_, so_far);
    m.view().updated(view.updated);
    m.view().frame_stamp(services::ToTimeMsg(view.frame_stamp_ns));
    m.view().frames(view.frames);
    m.view().map_updated(view.map_updated);
    m.view().map_stamp(services::ToTimeMsg(view.map_stamp_ns));
    w_.knots.Write(m);
  }
  void PublishStatus(planner_service::SessionState state,
                     const std::string& message,
                     const planner::PlanMetrics& so_far) override {
    PublishPlannerStatus(w_, plan_id_, ToMsg(state), message, so_far);
  }
  std::optional<planner_service::ExecutorProgress> TakeExecutorStatus(
      double timeout_s) override {
    msg::ExecutorStatus st;
    if (!w_.executor.Take(&st, timeout_s)) return std::nullopt;
    return planner_service::ExecutorProgress{st.knot_index(),
                                             st.rejected_knots(), st.message()};
  }
  std::optional<planner_service::MeshSample> TakeMesh(
      double timeout_s) override {
    if (fused_ != nullptr) return TakeBlocks(timeout_s);
    msg::PartialMesh m;
    if (!(timeout_s > 0.0 ? w_.mesh.Take(&m, timeout_s) : w_.mesh.Take(&m))) {
      return std::nullopt;
    }
    planner_service::MeshSample sample;
    if (m.is_delta() && !received_.valid) {
      // A late joiner's first sample is often a delta: the next snapshot
      // (every couple of seconds) starts the mesh.
      if (!waiting_logged_) Log("waiting for a snapshot of the partial mesh");
      waiting_logged_ = true;
      return sample;
    }
    try {
      services::ApplyMeshMsg(m, &received_);
      sample.applied = true;
    } catch (const services::CodecError& e) {
      Log(std::string("dropped a partial mesh: ") + e.what());
      return sample;
    }
    sample.frames = m.frames();
    try {
      sample.frame_stamp_ns = services::FromTimeMsg(m.header().stamp());
    } catch (const services::CodecError& e) {
      Log(std::string("partial mesh with a bad stamp: ") + e.what());
    }
    return sample;
  }
  const planner::TriangleMesh* mesh() const override {
    if (fused_ != nullptr) {
      // Never a mesh with a hole left by a lost message (consistent()).
      return fused_->consistent() ? &fused_->mesh() : nullptr;
    }
    return received_.valid ? &received_.mesh_W : nullptr;
  }
  std::uint64_t NumObserved() const override {
    return fused_ != nullptr ? fused_->num_observed()
                             : SessionLink::NumObserved();
  }
  std::optional<planner_service::ObstacleMap> TakeObstacles() override {
    octomap_msgs::msg::Octomap m;
    bool any = false;
    while (w_.octomap.Take(&m)) any = true;
    if (!any || fused_ == nullptr) return std::nullopt;
#if TENDRIL_HAVE_FUSION
    try {
      planner_service::ObstacleMap map;
      map.stamp_ns = services::FromTimeMsg(m.header().stamp());
      map.geometry = planner_service::ObstacleGeometryFromBinary(
          services::FromOctomapMsg(m), m.resolution());
      return map;
    } catch (const std::exception& e) {  // CodecError, runtime_error.
      Log(std::string("dropped an octomap: ") + e.what());
    }
#else
    if (!octomap_logged_) Log("this build has no OctoMap: maps are ignored");
    octomap_logged_ = true;
#endif
    return std::nullopt;
  }
  double MonotonicSeconds() override { return services::MonotonicSeconds(); }
  std::int64_t NowNanoseconds() override { return services::NowNanoseconds(); }
  bool StopRequested() override {
    services::NotifyAlive();  // polled while planning
    return services::StopRequested();
  }
  void Log(const std::string& line) override { services::Log(line); }

 private:
  std::optional<planner_service::MeshSample> TakeBlocks(double timeout_s) {
    msg::MeshBlocks m;
    if (!(timeout_s > 0.0 ? w_.blocks.Take(&m, timeout_s)
                          : w_.blocks.Take(&m))) {
      return std::nullopt;
    }
    planner_service::MeshSample sample;
    const std::uint64_t version = fused_->version();
    try {
      sample.applied = fused_->Apply(m);
    } catch (const services::CodecError& e) {
      Log(std::string("dropped mesh blocks: ") + e.what());
      return sample;
    }
    if (!sample.applied) return sample;
    if (fused_->complete() && fused_->consistent() != consistent_) {
      consistent_ = fused_->consistent();
      Log(consistent_
              ? "the fused mesh is whole again: a snapshot repaired "
                "the lost mesh blocks"
              : "mesh-block messages lost (" + std::to_string(fused_->lost()) +
                    " so far): the planner keeps its last mesh "
                    "until the next whole snapshot");
    }
    if (!fused_->complete() && !waiting_logged_) {
      Log("waiting for a whole snapshot of the fused mesh");
      waiting_logged_ = true;
    }
    sample.changed = fused_->version() != version;
    sample.frames = m.frames();
    try {
      sample.frame_stamp_ns = services::FromTimeMsg(m.header().stamp());
    } catch (const services::CodecError& e) {
      Log(std::string("mesh blocks with a bad stamp: ") + e.what());
    }
    return sample;
  }

  const Wiring& w_;
  std::uint64_t plan_id_;
  services::MeshBlockAssembler* fused_;
  services::ReceivedMesh received_;
  bool waiting_logged_ = false;
  bool octomap_logged_ = false;
  bool consistent_ = true;
};

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-planner");
  std::string out_path, world_path, png_path, mesh_out_path,
      visibility = "mesh";
  long lookahead = 1;
  bool once = false;
  double perception_timeout_s = 5.0;
  services::NodeArgs node_args;
  services::ArgParser args("tendril-planner", kUsage);
  args.Text("--out", &out_path);
  args.Text("--world", &world_path);
  args.Text("--png", &png_path);
  args.Text("--mesh-out", &mesh_out_path);
  args.Integer("--lookahead", &lookahead, 0, 1000000);
  args.Choice("--visibility", &visibility, {"mesh", "all"});
  args.Number("--perception-timeout", &perception_timeout_s, 0.01, 3600.0);
  args.Flag("--once", &once);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  const bool mesh_visibility = visibility == "mesh";
  const services::NodeOptions node_options = node_args.options();

  services::InstallStopSignals();
  try {
    services::Node node("tendril-planner", node_options);
    Wiring w{
        node.MakeWriter<msg::KnotConfigurationPubSubType>(topics::kKnots),
        node.MakeWriter<msg::PlannerStatusPubSubType>(topics::kPlannerStatus),
        node.MakeReader<msg::ExecutorStatusPubSubType>(topics::kExecutorStatus),
        node.MakeReader<msg::PartialMeshPubSubType>(topics::kPartialMesh),
        node.MakeReader<msg::MeshBlocksPubSubType>(topics::kMeshBlocks),
        node.MakeReader<octomap_msgs::msg::OctomapPubSubType>(
            topics::kOctomap)};
    services::MeshBlockAssembler fused_mesh;
    auto requests =
        node.MakeReader<msg::GraspRequestPubSubType>(topics::kGraspRequest);
    PublishPlannerStatus(w, 0, msg::PLANNER_IDLE, "waiting for a grasp request",
                         {});
    Log("waiting for grasp requests");
    services::NotifyReady("waiting for grasp requests");
    while (!services::StopRequested()) {
      services::NotifyAlive();
      msg::GraspRequest req;
      if (!requests.Take(&req, 0.2)) continue;
      Log("request " + std::to_string(req.plan_id()) + ": scene " +
          req.scene());
      planner_service::PreparedPlan prepared;
      try {
        prepared = planner_service::PreparePlan(req.scene(), req.strategy(),
                                                req.seed(), mesh_visibility);
      } catch (const std::exception& e) {
        Log(std::string("request rejected: ") + e.what());
        PublishPlannerStatus(w, req.plan_id(), msg::PLANNER_FAILED, e.what(),
                             {});
        continue;
      }
      planner::Scene& scene = prepared.scene;
      const planner::PlannerOptions& options = prepared.options;
      const bool fused = scene.target.unknown.has_value();
      if (fused && !mesh_visibility) {
        const std::string why =
            "a task scene (target unknown) needs --visibility mesh";
        Log("request rejected: " + why);
        PublishPlannerStatus(w, req.plan_id(), msg::PLANNER_FAILED, why, {});
        continue;
      }
      planner_service::SessionOptions session_options;
      session_options.lookahead = static_cast<int>(lookahead);
      session_options.mesh_visibility = mesh_visibility;
      session_options.perception_timeout_s = perception_timeout_s;
      session_options.fused_target = fused;
      DdsLink link(w, req.plan_id(), fused ? &fused_mesh : nullptr);
      planner_service::PlanSession observer(scene, session_options, &link);
      const std::optional<planner::PlanResult> planned =
          observer.Plan(&scene, options, std::max(30.0, perception_timeout_s));
      if (!planned) {
        const std::string why =
            "no fused mesh came (is tendril-perception --plugin fusion "
            "running on the task scene?)";
        Log("request failed: " + why);
        PublishPlannerStatus(w, req.plan_id(), msg::PLANNER_FAILED, why, {});
        if (once) break;
        continue;
      }
      const planner::PlanResult& r = *planned;
      const msg::PlannerState state =
          r.status == planner::PlanResult::Status::kForceClosure
              ? msg::PLANNER_FORCE_CLOSURE
          : r.status == planner::PlanResult::Status::kNoForceClosure
              ? msg::PLANNER_NO_FORCE_CLOSURE
              : msg::PLANNER_FAILED;
      const std::string message =
          observer.failure().empty() ? r.message : observer.failure();
      // Files before the final status: whoever waits for the status finds
      // them written.
      try {
        if (!out_path.empty()) {
          planner::WritePlanResultJson(
              scene, r,
              {planner::VertexStrategyName(options.strategy), options.seed},
              out_path);
        }
        if (!world_path.empty()) planner::WriteWorldObj(scene, world_path);
        if (!png_path.empty()) viz::WritePlanImage(scene, r, png_path);
        if (!mesh_out_path.empty() && fused) {
          if (fused_mesh.consistent()) {
            perception::WriteFusedMeshPly(
                fused_mesh.mesh(), fused_mesh.observations(), mesh_out_path);
          } else {
            Log("--mesh-out: the fused mesh has a lost block; " +
                mesh_out_path + " not written");
          }
        }
      } catch (const std::exception& e) {
        Log(e.what());
      }
      PublishPlannerStatus(w, req.plan_id(), state, message, r.metrics,
                           observer.next_view());
      Log(std::string("plan ") + std::to_string(req.plan_id()) + ": " +
          planner::PlanStatusName(r.status) + ", " +
          std::to_string(r.metrics.knots) + " knots, planning " +
          std::to_string(r.metrics.planning_time_per_knot_ms) + " ms/knot");
      Log(observer.TimingSummary());
      if (fused) {
        Log("fused target: " + std::to_string(observer.num_mesh_updates()) +
            " meshes and " + std::to_string(observer.num_map_updates()) +
            " obstacle maps handed over; " + std::to_string(fused_mesh.lost()) +
            " mesh-block messages lost");
      }
      if (once) break;
    }
    Log("stopping");
  } catch (const std::exception& e) {
    Log(e.what());
    return 1;
  }
  return 0;
}
