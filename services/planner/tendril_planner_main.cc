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
#include <string>
#include <vector>

#include "tendril/model/configuration.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/io/world_export.h"
#include "tendril/msg/ExecutorPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/msg/PlanPubSubTypes.h"
#include "tendril/planner/grasp_planner.h"
#include "tendril/planner/plan_result_json.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"
#include "tendril/services/topics.h"
#include "tendril/viz/plan_image.h"

namespace {

using namespace tendril;

constexpr const char* kUsage = R"(usage: tendril-planner [options]

Waits for grasp requests on rt/tendril/planner/request and plans them,
publishing rt/tendril/planner/knots and rt/tendril/planner/status.

options:
  --out RESULT.json     write each finished plan (plan-result.md)
  --world WORLD.obj     write the scene geometry of each plan
  --png FILE            draw each finished plan from two viewpoints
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
  -h, --help
)";

void Log(const std::string& text) {
  std::fprintf(stderr, "tendril-planner: %s\n", text.c_str());
}

struct Wiring {
  services::Writer<msg::KnotConfiguration> knots;
  services::Writer<msg::PlannerStatus> status;
  services::Reader<msg::ExecutorStatus> executor;
  services::Reader<msg::PartialMesh> mesh;
};

void PublishStatus(const Wiring& w, std::uint64_t plan_id,
                   msg::PlannerState state, const std::string& message,
                   const planner::PlanMetrics& metrics) {
  msg::PlannerStatus s;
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

// Streams knots over DDS and paces planning by the executor's progress.
class DdsObserver : public planner::KnotObserver {
 public:
  DdsObserver(const Wiring& wiring, const planner::Scene& scene,
              std::uint64_t plan_id, int lookahead, bool mesh_visibility,
              double perception_timeout_s)
      : w_(wiring),
        scene_(scene),
        plan_id_(plan_id),
        lookahead_(lookahead),
        mesh_visibility_(mesh_visibility),
        perception_timeout_s_(perception_timeout_s) {}

  void OnKnot(const planner::PlannedKnot& knot,
              planner::TargetUpdate* update) override {
    if (knot.index > 0) {
      metrics_.knots = knot.index;
      total_s_ += knot.planning_time_s;
      checks_ += knot.collision_checks;
      metrics_.path_length_m +=
          planner::ConfigurationDistance(scene_.arm, previous_, knot.C);
      metrics_.total_planning_time_s = total_s_;
      metrics_.planning_time_per_knot_ms = 1e3 * total_s_ / knot.index;
      metrics_.avg_collision_checks_per_knot = double(checks_) / knot.index;
    }
    previous_ = knot.C;
    const double t0 = services::MonotonicSeconds();
    w_.knots.Write(services::ToMsg(knot, plan_id_, metrics_));
    PublishStatus(w_, plan_id_, msg::PLANNER_PROBING, "", metrics_);
    const double t1 = services::MonotonicSeconds();
    WaitForExecutor(knot.index);
    const double t2 = services::MonotonicSeconds();
    if (mesh_visibility_) WaitForFreshView();
    const double t3 = services::MonotonicSeconds();
    TakeMesh(update);
    const double t4 = services::MonotonicSeconds();
    if (mesh_visibility_) WaitForPerception(update);
    // What the service adds per knot to the planner library's own time:
    // publishing and taking the mesh; not the arm's motion, not the wait
    // for a camera frame (reported apart), not a pause for perception.
    overhead_s_.push_back((t1 - t0) + (t4 - t3));
    camera_wait_s_.push_back(t3 - t2);
  }

  /// Median, p99 and max of the per-knot overhead and camera wait, in ms.
  std::string TimingSummary() const {
    auto stats = [](std::vector<double> v) {
      if (v.empty()) return std::string("n/a");
      std::sort(v.begin(), v.end());
      auto at = [&v](double q) {
        return 1e3 * v[std::min(v.size() - 1, size_t(q * (v.size() - 1)))];
      };
      char text[96];
      std::snprintf(text, sizeof text, "p50 %.3f ms, p99 %.3f ms, max %.3f ms",
                    at(0.5), at(0.99), 1e3 * v.back());
      return std::string(text);
    };
    return "service overhead per knot " + stats(overhead_s_) +
           "; camera wait per knot " + stats(camera_wait_s_) + " (" +
           std::to_string(overhead_s_.size()) + " knots)";
  }

  bool StopRequested() override {
    return services::StopRequested() || !failure_.empty();
  }
  const std::string& failure() const { return failure_; }

 private:
  void WaitForExecutor(int index) {
    const int wanted = index - lookahead_;
    if (wanted < 0) return;
    bool paused = false;
    while (!services::StopRequested()) {
      msg::ExecutorStatus st;
      if (w_.executor.Take(&st, 0.1)) {
        if (rejected_at_start_ < 0) rejected_at_start_ = st.rejected_knots();
        if (st.rejected_knots() > rejected_at_start_) {
          // The executor will never reach a knot it refused: end the plan.
          failure_ = "the executor rejected a knot: " + st.message();
          Log(failure_);
          return;
        }
        reached_ = std::max<long>(reached_, st.knot_index());
        last_heard_ = services::MonotonicSeconds();
      }
      if (reached_ >= wanted) break;
      if (!paused && services::MonotonicSeconds() - last_heard_ > 1.0) {
        PublishStatus(
            w_, plan_id_, msg::PLANNER_PAUSED,
            "waiting for the executor to reach knot " + std::to_string(wanted),
            metrics_);
        paused = true;
      }
    }
  }

  // Perception publishes at least a snapshot every couple of seconds; when
  // it has been silent longer than perception_timeout_s the planner stops
  // planning (status paused) until the partial mesh comes back, since every
  // further knot would be planned blind.
  void WaitForPerception(planner::TargetUpdate* update) {
    if (services::MonotonicSeconds() - last_mesh_s_ <= perception_timeout_s_) {
      return;
    }
    Log("no partial mesh for " + std::to_string(perception_timeout_s_) +
        " s: paused until the perception service is back");
    PublishStatus(w_, plan_id_, msg::PLANNER_PAUSED,
                  "waiting for the perception service (no partial mesh)",
                  metrics_);
    while (!services::StopRequested()) {
      msg::PartialMesh m;
      if (!w_.mesh.Take(&m, 0.2)) continue;
      if (Apply(m)) break;
    }
    if (services::StopRequested()) return;
    TakeMesh(update);  // Hands the mesh applied above to the planner.
    Log("the partial mesh is back: planning again");
    PublishStatus(w_, plan_id_, msg::PLANNER_PROBING, "", metrics_);
  }

  // What the planner does next depends on what the camera sees from where
  // the arm is now: wait (briefly) for a partial mesh built from a camera
  // frame taken after the executor reported reaching the knot.
  void WaitForFreshView() {
    const std::int64_t reached_ns = services::NowNanoseconds();
    // Before the first snapshot nothing is known: wait longer for it.
    const double give_up =
        services::MonotonicSeconds() +
        (received_.valid ? fresh_view_wait_s_ : perception_timeout_s_);
    while (!services::StopRequested() &&
           services::MonotonicSeconds() < give_up) {
      msg::PartialMesh m;
      if (!w_.mesh.Take(&m, 0.05)) continue;
      if (!Apply(m)) continue;
      try {
        if (services::FromTimeMsg(m.header().stamp()) >= reached_ns) return;
      } catch (const services::CodecError& e) {
        Log(std::string("partial mesh with a bad stamp: ") + e.what());
      }
    }
  }

  bool Apply(const msg::PartialMesh& m) {
    if (m.is_delta() && !received_.valid) {
      // A late joiner's first sample is often a delta: the next snapshot
      // (every couple of seconds) starts the mesh.
      if (!waiting_logged_) Log("waiting for a snapshot of the partial mesh");
      waiting_logged_ = true;
      return false;
    }
    try {
      services::ApplyMeshMsg(m, &received_);
      last_mesh_s_ = services::MonotonicSeconds();
      mesh_changed_ = true;
      return true;
    } catch (const services::CodecError& e) {
      Log(std::string("dropped a partial mesh: ") + e.what());
      return false;
    }
  }

  // Visibility only grows within a plan: a restarted perception service
  // starts from nothing, but what was seen stays seen.
  void SetVisibility(planner::TargetUpdate* update) {
    if (!received_.valid || received_.mesh_W.num_vertices() !=
                                scene_.target.mesh_W.num_vertices()) {
      return;
    }
    known_visible_.resize(received_.mesh_W.visible.size(), 0);
    for (size_t v = 0; v < known_visible_.size(); ++v) {
      known_visible_[v] = known_visible_[v] || received_.mesh_W.visible[v];
    }
    update->has_visibility = true;
    update->visible = known_visible_;
  }

  void TakeMesh(planner::TargetUpdate* update) {
    msg::PartialMesh m;
    while (w_.mesh.Take(&m)) Apply(m);
    const bool changed = mesh_changed_;
    mesh_changed_ = false;
    if (!changed || !mesh_visibility_ || !received_.valid) return;
    if (received_.mesh_W.num_vertices() ==
        scene_.target.mesh_W.num_vertices()) {
      SetVisibility(update);
    } else if (received_.mesh_W.num_triangles() > 0) {
      update->has_mesh = true;
      update->mesh_W = received_.mesh_W;
    }
  }

  const Wiring& w_;
  const planner::Scene& scene_;
  std::uint64_t plan_id_;
  int lookahead_;
  bool mesh_visibility_;
  planner::PlanMetrics metrics_;
  planner::Configuration previous_;
  double total_s_ = 0.0;
  std::int64_t checks_ = 0;
  long reached_ = -1;
  long rejected_at_start_ = -1;
  std::string failure_;
  double last_heard_ = services::MonotonicSeconds();
  services::ReceivedMesh received_;
  std::vector<std::uint8_t> known_visible_;
  std::vector<double> overhead_s_, camera_wait_s_;
  double last_mesh_s_ = services::MonotonicSeconds();
  bool mesh_changed_ = false;  // Applied since the planner last looked.
  bool waiting_logged_ = false;
  double perception_timeout_s_;
  double fresh_view_wait_s_ = 0.3;  // A few camera frames at 15 Hz.
};

}  // namespace

int main(int argc, char** argv) {
  std::string out_path, world_path, png_path;
  int lookahead = 1;
  bool mesh_visibility = true, once = false;
  double perception_timeout_s = 5.0;
  services::NodeOptions node_options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--world" && i + 1 < argc) {
      world_path = argv[++i];
    } else if (a == "--png" && i + 1 < argc) {
      png_path = argv[++i];
    } else if (a == "--lookahead" && i + 1 < argc) {
      lookahead = std::atoi(argv[++i]);
      if (lookahead < 0) return Log("--lookahead must be >= 0"), 2;
    } else if (a == "--visibility" && i + 1 < argc) {
      const std::string v = argv[++i];
      if (v != "all" && v != "mesh") return Log("--visibility: all or mesh"), 2;
      mesh_visibility = v == "mesh";
    } else if (a == "--perception-timeout" && i + 1 < argc) {
      perception_timeout_s = std::atof(argv[++i]);
      if (!(perception_timeout_s > 0.0)) {
        return Log("--perception-timeout must be > 0"), 2;
      }
    } else if (a == "--once") {
      once = true;
    } else if (std::string error; services::ParseNodeOption(
                   &i, argc, argv, &node_options, &error)) {
      if (!error.empty()) return Log(error), 2;
    } else {
      Log("unknown argument " + a + " (see --help)");
      return 2;
    }
  }

  services::InstallStopSignals();
  try {
    services::Node node("tendril-planner", node_options);
    Wiring w{node.MakeWriter<msg::KnotConfigurationPubSubType>(
                 services::topics::kKnots, "knot_writer"),
             node.MakeWriter<msg::PlannerStatusPubSubType>(
                 services::topics::kPlannerStatus, "latched_writer"),
             node.MakeReader<msg::ExecutorStatusPubSubType>(
                 services::topics::kExecutorStatus, "latched_reader"),
             node.MakeReader<msg::PartialMeshPubSubType>(
                 services::topics::kPartialMesh, "mesh_reader")};
    auto requests = node.MakeReader<msg::GraspRequestPubSubType>(
        services::topics::kGraspRequest, "request_reader");
    PublishStatus(w, 0, msg::PLANNER_IDLE, "waiting for a grasp request", {});
    Log("waiting for grasp requests");
    while (!services::StopRequested()) {
      msg::GraspRequest req;
      if (!requests.Take(&req, 0.2)) continue;
      Log("request " + std::to_string(req.plan_id()) + ": scene " +
          req.scene());
      planner::Scene scene;
      planner::PlannerOptions options;
      try {
        scene = planner::LoadScene(req.scene());
        options = planner::PlannerOptions::FromScene(scene);
        if (!req.strategy().empty()) {
          const auto s = planner::ParseVertexStrategy(req.strategy());
          if (!s)
            throw std::invalid_argument("unknown strategy " + req.strategy());
          options.strategy = *s;
        }
        if (req.seed() != 0) options.seed = req.seed();
      } catch (const std::exception& e) {
        Log(std::string("request rejected: ") + e.what());
        PublishStatus(w, req.plan_id(), msg::PLANNER_FAILED, e.what(), {});
        continue;
      }
      if (mesh_visibility) {
        scene.target.mesh_W.visible.assign(scene.target.mesh_W.num_vertices(),
                                           0);
      } else {
        scene.target.mesh_W.SetAllVisible();
      }
      DdsObserver observer(w, scene, req.plan_id(), lookahead, mesh_visibility,
                           perception_timeout_s);
      const planner::PlanResult r =
          planner::PlanGrasp({scene}, options, &observer);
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
      } catch (const std::exception& e) {
        Log(e.what());
      }
      PublishStatus(w, req.plan_id(), state, message, r.metrics);
      Log(std::string("plan ") + std::to_string(req.plan_id()) + ": " +
          planner::PlanStatusName(r.status) + ", " +
          std::to_string(r.metrics.knots) + " knots, planning " +
          std::to_string(r.metrics.planning_time_per_knot_ms) + " ms/knot");
      Log(observer.TimingSummary());
      if (once) break;
    }
    Log("stopping");
  } catch (const std::exception& e) {
    Log(e.what());
    return 1;
  }
  return 0;
}
