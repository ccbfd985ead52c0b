#include "tendril/replay/lockstep_replay.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <optional>

#include "tendril/perception/perception_plugin.h"
#include "tendril/perception_service/frame_feed.h"
#include "tendril/planner_service/plan_session.h"
#include "tendril/services/codec.h"

namespace tendril::replay {

namespace {

constexpr std::size_t kMaxProblems = 20;

std::int64_t StampOf(const std_msgs::msg::Header& h) {
  try {
    return services::FromTimeMsg(h.stamp());
  } catch (const services::CodecError&) {
    return -1;
  }
}

// The recorded depth frames, which of them the live perception service
// folded in, and folding them in order into the plugin through FrameFeed
// (with the camera info and arm states recorded up to each frame's stamp).
class FrameFolder {
 public:
  FrameFolder(const RecordedRun& run, perception_service::FrameFeed* feed,
              std::vector<std::string>* problems)
      : run_(run), feed_(feed), problems_(problems) {
    MarkFolded();
  }

  // Folds, in stamp order, the frames the live service folded until as
  // many are in as the live view had (`frames`); notes a problem when the
  // recording runs out of them first, or when the newest one is not the
  // view's frame (`stamp_ns`). By count, not by stamp: a view of no frame
  // is stamped with its publish time, and frames stamped before it were
  // still folded after it.
  void FoldUpTo(std::int64_t stamp_ns, std::uint32_t frames) {
    while (feed_->frames() < frames && next_ < run_.depth.size()) {
      const std::size_t i = next_++;
      if (!take_[i]) continue;
      const std::int64_t t = StampOf(run_.depth[i].msg.header());
      FeedInputsUpTo(t);
      // Live, the frame was folded only with its arm state final
      // (FrameFeed::Decide); the same rule here says whether the recording
      // has that state.
      const bool own =
          feed_->Decide(t) == perception_service::FrameFeed::Decision::kFold;
      try {
        feed_->OnDepth(run_.depth[i].msg);
        if (!own) ++without_own_state_;
      } catch (const std::exception& e) {
        Problem("frame stamped " + std::to_string(t) +
                " ns, which the live service folded, does not fold here: " +
                e.what());
      }
    }
    if (feed_->frames() != frames) {
      Problem("the view stamped " + std::to_string(stamp_ns) + " ns had " +
              std::to_string(frames) + " frames live, " +
              std::to_string(feed_->frames()) +
              " here (the recording lacks frames the live service folded)");
    } else if (frames > 0 && feed_->newest_frame_ns() != stamp_ns) {
      Problem("the view of " + std::to_string(frames) +
              " frames ends with the frame stamped " +
              std::to_string(stamp_ns) + " ns live, " +
              std::to_string(feed_->newest_frame_ns()) + " ns here");
    }
  }

  std::uint32_t without_own_state() const { return without_own_state_; }

 private:
  void Problem(const std::string& what) {
    if (problems_->size() < kMaxProblems) problems_->push_back(what);
  }

  // Hands the feed every camera info stamped up to t and the arm states
  // that can be nearest t: the newest stamped up to t and the first after
  // it (of the states the live service had when it folded the frame, the
  // nearest is one of these two; with the simulator's stamps, the frame's
  // own). A state that does not decode or fit is passed over for the next
  // one out, as the live service drops it.
  void FeedInputsUpTo(std::int64_t t) {
    FeedCameraInfoUpTo(t);
    FeedStateUpTo(t);
  }
  void FeedCameraInfoUpTo(std::int64_t t) {
    while (next_info_ < run_.camera_info.size() &&
           StampOf(run_.camera_info[next_info_].msg.header()) <= t) {
      try {
        feed_->OnCameraInfo(run_.camera_info[next_info_].msg);
      } catch (const std::exception&) {
        // Dropped, as the live service drops it.
      }
      ++next_info_;
    }
  }
  void FeedStateUpTo(std::int64_t t) {
    auto after = std::upper_bound(
        run_.states.begin(), run_.states.end(), t,
        [](std::int64_t v, const RawMessage& s) { return v < s.stamp_ns; });
    // The newest state stamped up to t.
    for (auto it = after; it != run_.states.begin();) {
      --it;
      if (Feed(it - run_.states.begin()) != Fed::kRefused) break;
      if (after - it >= 20) break;
    }
    // The first one after t.
    for (auto it = after; it != run_.states.end() && it - after < 20; ++it) {
      if (Feed(it - run_.states.begin()) != Fed::kRefused) break;
    }
  }
  enum class Fed { kFed, kAlready, kRefused };
  // Hands the feed recorded state i unless it (or a later one) is in.
  Fed Feed(std::size_t i) {
    if (fed_state_ && *fed_state_ >= i) return Fed::kAlready;
    msg::ArmState st;
    if (!DecodeArmState(run_.states[i], &st)) return Fed::kRefused;
    try {
      feed_->OnArmState(st);
    } catch (const std::exception&) {
      return Fed::kRefused;
    }
    fed_state_ = i;
    return Fed::kFed;
  }

 private:
  // The anchors the knots' views give: "the m-th folded frame is stamped
  // s".
  std::map<std::uint32_t, std::int64_t> KnotAnchors() const {
    std::map<std::uint32_t, std::int64_t> anchors;
    for (const auto& k : run_.knots) {
      const msg::KnotView& v = k.msg.view();
      if (!v.updated() || v.frames() == 0) continue;
      try {
        anchors[v.frames()] = services::FromTimeMsg(v.frame_stamp());
      } catch (const services::CodecError&) {
      }
    }
    return anchors;
  }

  // Which recorded frames the live service folded. From the knots' views
  // first; where the recorded frames between two of them do not fit their
  // count, the partial mesh messages (each names its newest frame and the
  // frame count) add anchors. Between two anchors the recorded frames fill
  // the gap when their number fits, and none do between consecutive counts
  // (frames the live service lost); before the first, the latest ones do
  // (frames before perception was ready were never taken); after the last,
  // every one.
  void MarkFolded() {
    std::map<std::uint32_t, std::int64_t> anchors = KnotAnchors();
    std::vector<std::string> notes;
    if (!Mark(anchors, &notes)) {
      for (const RawMessage& raw : run_.meshes) {
        msg::PartialMesh m;
        if (raw.stamp_ns >= 0 && DecodePartialMesh(raw, &m) && m.frames() > 0) {
          anchors.emplace(m.frames(), raw.stamp_ns);  // The knots' win.
        }
      }
      notes.clear();
      Mark(anchors, &notes);
    }
    for (const std::string& n : notes) Problem(n);
  }

  // Marks take_ from the anchors; false (with notes) where they and the
  // recorded frames disagree.
  bool Mark(const std::map<std::uint32_t, std::int64_t>& anchors,
            std::vector<std::string>* notes) {
    const std::size_t n = run_.depth.size();
    std::vector<std::int64_t> stamps(n);
    for (std::size_t i = 0; i < n; ++i) {
      stamps[i] = StampOf(run_.depth[i].msg.header());
    }
    take_.assign(n, anchors.empty());
    std::uint32_t prev_count = 0;
    std::size_t from = 0;  // First frame after the previous anchor.
    for (const auto& [count, stamp] : anchors) {
      const auto at = std::lower_bound(stamps.begin(), stamps.end(), stamp);
      const std::size_t j = at - stamps.begin();
      const bool present = at != stamps.end() && *at == stamp;
      if (!present) {
        notes->push_back("the recording lacks the frame stamped " +
                         std::to_string(stamp) + " ns, frame " +
                         std::to_string(count) + " the live service folded");
      }
      const std::size_t between = j >= from ? j - from : 0;
      const std::size_t needed = count - prev_count - 1;
      if (between == needed) {
        for (std::size_t i = from; i < j; ++i) take_[i] = true;
      } else if (needed == 0) {
        // Consecutive folds: the frames recorded between them never reached
        // the live service (best-effort frames it lost, the recorder not).
      } else if (prev_count == 0 && between > needed) {
        for (std::size_t i = j - needed; i < j; ++i) take_[i] = true;
      } else {
        notes->push_back("between frames " + std::to_string(prev_count) +
                         " and " + std::to_string(count) +
                         " the live service folded " + std::to_string(needed) +
                         " frames, the recording has " +
                         std::to_string(between));
        for (std::size_t i = from; i < j; ++i) take_[i] = true;
      }
      if (present) take_[j] = true;
      from = present ? j + 1 : j;
      prev_count = count;
    }
    for (std::size_t i = from; i < n; ++i) take_[i] = true;
    return notes->empty();
  }

  const RecordedRun& run_;
  perception_service::FrameFeed* feed_;
  std::vector<std::string>* problems_;
  std::vector<bool> take_;
  std::size_t next_ = 0, next_info_ = 0;
  std::optional<std::size_t> fed_state_;
  std::uint32_t without_own_state_ = 0;
};

// The plan session's outside world in a replay: knots are collected, the
// executor reaches each knot at once, and before each knot the mesh of
// exactly the recorded view is handed over. The clock is virtual: it
// follows the recorded knot times and advances by each empty wait.
class ReplayLink : public planner_service::SessionLink {
 public:
  ReplayLink(const RecordedRun& run, FrameFolder* folder,
             const perception::PerceptionPlugin* plugin,
             std::vector<std::string>* problems,
             std::vector<std::string>* trace, const ReplayOptions& options,
             const planner::Scene* scene)
      : run_(run),
        scene_(scene),
        folder_(folder),
        plugin_(plugin),
        problems_(problems),
        trace_(trace),
        options_(options) {}

  void PublishKnot(const planner::PlannedKnot& knot,
                   const planner::PlanMetrics&,
                   const planner_service::KnotView&) override {
    if (options_.on_knot) {
      const std::size_t k = static_cast<std::size_t>(knot.index);
      const std::uint64_t log_time =
          run_.knots.empty()
              ? 0
              : run_.knots[std::min(k, run_.knots.size() - 1)].log_time;
      options_.on_knot(*scene_, knot,
                       served_since_knot_ ? &received_.mesh_W : nullptr,
                       log_time);
    }
    served_since_knot_ = false;
    reached_ = knot.index;
    pending_.reset();
    waited_s_ = 0.0;
    const std::size_t i = static_cast<std::size_t>(knot.index);
    if (i >= run_.knots.size()) {
      Problem("the replayed plan goes on past the " +
              std::to_string(run_.knots.size()) +
              " recorded knots: no view recorded for knot " +
              std::to_string(knot.index));
      stop_ = true;
      return;
    }
    now_s_ =
        std::max(now_s_, 1e-9 * (static_cast<double>(run_.knots[i].log_time) -
                                 static_cast<double>(run_.knots[0].log_time)));
    if (i + 1 < run_.knots.size()) {
      const msg::KnotView& v = run_.knots[i + 1].msg.view();
      if (v.updated()) {
        try {
          pending_ = planner_service::KnotView{
              true, services::FromTimeMsg(v.frame_stamp()), v.frames()};
        } catch (const services::CodecError& e) {
          Problem("knot " + std::to_string(i + 1) + "'s view: " + e.what());
        }
      }
    }
  }
  void PublishStatus(planner_service::SessionState, const std::string&,
                     const planner::PlanMetrics&) override {}
  std::optional<planner_service::ExecutorProgress> TakeExecutorStatus(
      double) override {
    return planner_service::ExecutorProgress{
        static_cast<std::uint32_t>(std::max<long>(reached_, 0)), 0, ""};
  }
  std::optional<planner_service::MeshSample> TakeMesh(
      double timeout_s) override {
    if (!pending_) {
      now_s_ += timeout_s;
      waited_s_ += timeout_s;
      if (waited_s_ > 60.0 && !stop_) {
        Problem("after knot " + std::to_string(reached_) +
                " the plan waits for a view the recording does not have");
        stop_ = true;
      }
      return std::nullopt;
    }
    const planner_service::KnotView v = *pending_;
    pending_.reset();
    served_ns_ = v.frame_stamp_ns;
    folder_->FoldUpTo(v.frame_stamp_ns, v.frames);
    if (trace_ != nullptr) Trace(v);
    // The plugin's mesh as the live planner rebuilt it from the messages
    // (positions as doubles and flags: the messages lose nothing). Not
    // through the message types: each generated constructor registers its
    // type objects again, which made serving 97 % of the replay's time.
    received_.mesh_W = plugin_->mesh();
    received_.observations = plugin_->observations();
    received_.valid = true;
    served_since_knot_ = true;
    return planner_service::MeshSample{true, v.frame_stamp_ns, v.frames};
  }
  const planner::TriangleMesh* mesh() const override {
    return received_.valid ? &received_.mesh_W : nullptr;
  }
  double MonotonicSeconds() override { return now_s_; }
  std::int64_t NowNanoseconds() override {
    return pending_ ? pending_->frame_stamp_ns : served_ns_;
  }
  bool StopRequested() override { return stop_; }
  void Log(const std::string&) override {}

 private:
  void Problem(const std::string& what) {
    if (problems_->size() < kMaxProblems) problems_->push_back(what);
  }

  // A trace line: the view, and how the replayed mesh compares with the
  // live one the recorded partial mesh messages rebuild up to that frame.
  void Trace(const planner_service::KnotView& v) {
    if (mesh_order_.empty()) {
      // In the order perception published them (log time): by stamp, the
      // first snapshot (stamped with its publish time, before any frame)
      // can come after the deltas of frames folded just after it.
      for (std::size_t i = 0; i < run_.meshes.size(); ++i) {
        mesh_order_.push_back(i);
      }
      std::stable_sort(mesh_order_.begin(), mesh_order_.end(),
                       [this](std::size_t a, std::size_t b) {
                         return run_.meshes[a].log_time <
                                run_.meshes[b].log_time;
                       });
    }
    while (next_mesh_ < mesh_order_.size()) {
      msg::PartialMesh m;
      if (DecodePartialMesh(run_.meshes[mesh_order_[next_mesh_]], &m) &&
          m.frames() > v.frames) {
        break;
      }
      ++next_mesh_;
      try {
        if (m.is_delta() && !recorded_.valid) continue;
        services::ApplyMeshMsg(m, &recorded_);
        recorded_frames_ = m.frames();
      } catch (const services::CodecError&) {
      }
    }
    const planner::TriangleMesh& mine = plugin_->mesh();
    int seen = 0, differ = 0;
    for (std::size_t i = 0; i < mine.visible.size(); ++i) {
      seen += mine.visible[i];
      if (recorded_.valid && i < recorded_.mesh_W.visible.size() &&
          recorded_.mesh_W.visible[i] != mine.visible[i]) {
        ++differ;
      }
    }
    trace_->push_back("before knot " + std::to_string(reached_ + 1) +
                      ": view of frame " + std::to_string(v.frames) +
                      " stamped " + std::to_string(v.frame_stamp_ns) + " ns, " +
                      std::to_string(seen) +
                      " vertices seen; the recorded mesh of frame " +
                      std::to_string(recorded_frames_) + " differs in " +
                      std::to_string(differ));
  }

  const RecordedRun& run_;
  const planner::Scene* scene_;
  FrameFolder* folder_;
  const perception::PerceptionPlugin* plugin_;
  std::vector<std::string>* problems_;
  std::vector<std::string>* trace_;
  const ReplayOptions& options_;
  services::ReceivedMesh received_;
  bool served_since_knot_ = false;       // A view was handed over since a knot.
  services::ReceivedMesh recorded_;      // From the recording, for the trace.
  std::vector<std::size_t> mesh_order_;  // Of run_.meshes, by log time.
  std::size_t next_mesh_ = 0;
  std::uint32_t recorded_frames_ = 0;
  std::optional<planner_service::KnotView> pending_;
  std::int64_t served_ns_ = 0;
  long reached_ = -1;
  double now_s_ = 0.0, waited_s_ = 0.0;
  bool stop_ = false;
};

}  // namespace

KnotComparison CompareKnots(
    const std::vector<Logged<msg::KnotConfiguration>>& recorded,
    const std::vector<planner::PlannedKnot>& replayed, double tolerance) {
  KnotComparison c;
  c.recorded = static_cast<int>(recorded.size());
  c.replayed = static_cast<int>(replayed.size());
  const std::size_t n = std::min(recorded.size(), replayed.size());
  for (std::size_t k = 0; k < n; ++k) {
    const auto& sections = recorded[k].msg.configuration().sections();
    const planner::Configuration& C = replayed[k].C;
    double d = sections.size() == C.size() ? 0.0 : INFINITY;
    for (std::size_t i = 0; i < std::min(sections.size(), C.size()); ++i) {
      d = std::max({d, std::abs(sections[i].length() - C[i].length),
                    std::abs(sections[i].curvature() - C[i].curvature),
                    std::abs(sections[i].phi() - C[i].phi)});
    }
    if (std::isnan(d)) d = INFINITY;
    c.max_difference = std::max(c.max_difference, d);
    if (d > tolerance && c.first_different < 0) {
      c.first_different = static_cast<int>(k);
    }
  }
  if (c.first_different < 0 && recorded.size() != replayed.size()) {
    c.first_different = static_cast<int>(n);
  }
  c.equal = c.first_different < 0;
  return c;
}

ReplayResult ReplayLockstep(const RecordedRun& run,
                            const ReplayOptions& options) {
  ReplayResult result;
  const std::string scene_path =
      options.scene_path.empty() ? run.request.msg.scene() : options.scene_path;
  planner_service::PreparedPlan prepared;
  try {
    prepared = planner_service::PreparePlan(
        scene_path, run.request.msg.strategy(), run.request.msg.seed(), true);
  } catch (const std::exception& e) {
    throw ReplayError("scene " + scene_path + ": " + e.what());
  }
  if (prepared.scene.target.unknown.has_value()) {
    // The live planner plans a task scene from the fused mesh it assembles
    // from perception's mesh blocks (PlanSession's fused target); lockstep
    // replay does not rebuild that path yet, and would plan on no target.
    throw ReplayError("scene " + scene_path +
                      " is a task scene (target unknown): lockstep replay "
                      "of a plan from a fused mesh is not supported yet; "
                      "replay recordings of world scenes");
  }
  std::unique_ptr<perception::PerceptionPlugin> plugin =
      perception::PerceptionPluginRegistry::Create(options.plugin);
  if (!plugin) {
    throw ReplayError("no perception plugin named " + options.plugin);
  }
  // As tendril-perception: nothing is seen before the camera has looked.
  plugin->Reset(prepared.scene);
  perception_service::FrameFeed feed(prepared.scene, plugin.get());
  FrameFolder folder(run, &feed, &result.problems);
  ReplayLink link(run, &folder, plugin.get(), &result.problems,
                  options.trace ? &result.trace : nullptr, options,
                  &prepared.scene);
  planner_service::SessionOptions session_options;
  session_options.mesh_visibility = true;
  planner_service::PlanSession session(prepared.scene, session_options, &link);
  result.plan =
      planner::PlanGrasp({prepared.scene}, prepared.options, &session);
  result.scene = prepared.scene;
  result.strategy = planner::VertexStrategyName(prepared.options.strategy);
  result.seed = prepared.options.seed;
  result.comparison = CompareKnots(run.knots, result.plan.knots);
  result.frames_folded = feed.frames();
  result.frames_recorded = static_cast<std::uint32_t>(run.depth.size());
  result.frames_without_own_state = folder.without_own_state();
  if (!run.knots.empty() && run.knots.back().log_time > run.request.log_time) {
    result.recorded_span_s =
        1e-9 *
        static_cast<double>(run.knots.back().log_time - run.request.log_time);
  }
  return result;
}

}  // namespace tendril::replay
