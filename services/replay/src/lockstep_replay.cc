#include "tendril/replay/lockstep_replay.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "tendril/perception/fused_mesh_accuracy.h"
#include "tendril/perception/perception_plugin.h"
#include "tendril/perception_service/frame_feed.h"
#include "tendril/planner_service/plan_session.h"
#include "tendril/services/codec.h"
#include "tendril/services/mesh_blocks.h"
#if TENDRIL_HAVE_FUSION
#include "tendril/perception/fusion_perception.h"
#include "tendril/perception_service/fused_blocks.h"
#endif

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
  ~FrameFolder() { StopAhead(); }
  FrameFolder(const FrameFolder&) = delete;
  FrameFolder& operator=(const FrameFolder&) = delete;

  // Starts folding on a thread of its own, in the same order, until
  // `limit_frames` are in and the newest is stamped `limit_ns` or later
  // (what the recorded views and maps need; the same frames whoever waits
  // for them, so the result does not depend on the thread's pace) or the
  // recording runs out. From then on FoldUpTo and FoldUpToStamp wait for
  // the thread; on_folded runs on it. At most kFramesAhead frames past
  // what was last asked for are folded before it waits (the deltas and
  // maps waiting to be taken stay bounded).
  void StartAhead(std::uint32_t limit_frames, std::int64_t limit_ns) {
    limit_frames_ = limit_frames;
    limit_ns_ = limit_ns;
    folded_ = feed_->frames();
    newest_ns_ = feed_->newest_frame_ns();
    ahead_ = true;
    thread_ = std::thread([this] { AheadLoop(); });
  }
  // Waits until the thread has folded up to its limit, then joins it; its
  // problems join the others. Safe to call twice.
  void FinishAhead() {
    if (!thread_.joinable()) return;
    thread_.join();
    for (const std::string& p : ahead_problems_) Problem(p);
    ahead_problems_.clear();
  }
  // Stops the thread at the next frame and joins it (after an exception).
  void StopAhead() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  // The planner's wall time waiting for frames not yet folded, s.
  double wait_s() const { return wait_s_; }

  // Folds, in stamp order, the frames the live service folded until as
  // many are in as the live view had (`frames`); notes a problem when the
  // recording runs out of them first, or when the newest one is not the
  // view's frame (`stamp_ns`). By count, not by stamp: a view of no frame
  // is stamped with its publish time, and frames stamped before it were
  // still folded after it.
  // A fused target's views are checked by FusedTarget::ApplyUpTo, and its
  // frames may be folded ahead of a view (for an obstacle map).
  void FoldUpTo(std::int64_t stamp_ns, std::uint32_t frames) {
    if (ahead_) {
      const std::uint32_t folded = WaitAhead(frames, INT64_MIN);
      if (folded < frames) {
        Problem("the view stamped " + std::to_string(stamp_ns) + " ns had " +
                std::to_string(frames) + " frames live, " +
                std::to_string(folded) +
                " here (the recording lacks frames the live service folded)");
      }
      return;
    }
    while (feed_->frames() < frames && FoldNext()) {
    }
    if (on_folded_ && feed_->frames() >= frames) return;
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

  // Folds the frames the live service folded until the newest is stamped
  // `stamp_ns` or later; false when the recording runs out first.
  bool FoldUpToStamp(std::int64_t stamp_ns) {
    if (ahead_) {
      WaitAhead(0, stamp_ns);
      std::lock_guard<std::mutex> lock(mutex_);
      return newest_ns_ >= stamp_ns;
    }
    while (feed_->newest_frame_ns() < stamp_ns) {
      if (!FoldNext()) return false;
    }
    return true;
  }

  // Called after each frame folded in.
  void set_on_folded(std::function<void()> f) { on_folded_ = std::move(f); }

  std::uint32_t without_own_state() const { return without_own_state_; }
  // Wall time spent folding frames (the plugin and the fused deltas), s.
  double fusion_s() const { return fusion_s_; }

 private:
  void Problem(const std::string& what) {
    if (on_folding_thread_) {
      // The folding thread's, kept apart until it is joined.
      if (ahead_problems_.size() < kMaxProblems) {
        ahead_problems_.push_back(what);
      }
      return;
    }
    if (problems_->size() < kMaxProblems) problems_->push_back(what);
  }

  // Asks the folding thread for `frames` frames and a newest stamp of at
  // least `stamp_ns`, and waits until it has them or has stopped; returns
  // the frames folded.
  std::uint32_t WaitAhead(std::uint32_t frames, std::int64_t stamp_ns) {
    std::unique_lock<std::mutex> lock(mutex_);
    wanted_frames_ = std::max(wanted_frames_, frames);
    wanted_ns_ = std::max(wanted_ns_, stamp_ns);
    cv_.notify_all();
    const auto t0 = std::chrono::steady_clock::now();
    cv_.wait(lock, [&] {
      return done_ || (folded_ >= frames && newest_ns_ >= stamp_ns);
    });
    wait_s_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
    return folded_;
  }

  // The folding thread: one frame at a time, never more than kFramesAhead
  // past what was asked for, until the limit or the recording's end.
  void AheadLoop() {
    on_folding_thread_ = true;
    try {
      for (;;) {
        {
          std::unique_lock<std::mutex> lock(mutex_);
          cv_.wait(lock, [&] {
            return stop_ || folded_ < wanted_frames_ + kFramesAhead ||
                   newest_ns_ < wanted_ns_;
          });
          if (stop_) break;
          if (folded_ >= std::max(limit_frames_, wanted_frames_) &&
              newest_ns_ >= std::max(limit_ns_, wanted_ns_)) {
            break;
          }
        }
        const bool more = FoldNext();
        {
          std::lock_guard<std::mutex> lock(mutex_);
          folded_ = feed_->frames();
          newest_ns_ = feed_->newest_frame_ns();
        }
        cv_.notify_all();
        if (!more) break;
      }
    } catch (const std::exception& e) {
      Problem(std::string("folding the frames stopped: ") + e.what());
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
  }

  // Folds the next recorded frame the live service folded; false when none
  // is left.
  bool FoldNext() {
    while (next_ < run_.depth.size()) {
      const std::size_t i = next_++;
      if (!take_[i]) continue;
      const std::int64_t t = StampOf(run_.depth[i].msg.header());
      FeedInputsUpTo(t);
      // Live, the frame was folded only with its arm state final
      // (FrameFeed::Decide); the same rule here says whether the recording
      // has that state.
      const bool own =
          feed_->Decide(t) == perception_service::FrameFeed::Decision::kFold;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        feed_->OnDepth(run_.depth[i].msg);
        if (!own) ++without_own_state_;
        if (on_folded_) on_folded_();
        fusion_s_ +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
                .count();
      } catch (const std::exception& e) {
        Problem("frame stamped " + std::to_string(t) +
                " ns, which the live service folded, does not fold here: " +
                e.what());
      }
      return true;
    }
    return false;
  }

  // Hands the feed every camera info stamped up to t and the arm states
  // that can be nearest t: the newest stamped up to t and the first after
  // it (of the states the live service had when it folded the frame, the
  // nearest is one of these two; with the simulator's stamps, the frame's
  // own). A state that does not decode or fit is passed over for the next
  // one out, as the live service drops it.
  void FeedInputsUpTo(std::int64_t t) {
    FeedCameraInfoUpTo(t);
    FeedColorUpTo(t);
    FeedStateUpTo(t);
  }
  // The colour images stamped up to t, for a plugin that uses colour (the
  // frame's own among them when it was recorded).
  void FeedColorUpTo(std::int64_t t) {
    const bool wanted = feed_->plugin().uses_color();
    while (next_color_ < run_.color.size() &&
           run_.color[next_color_].stamp_ns <= t) {
      sensor_msgs::msg::Image image;
      if (wanted && DecodeImage(run_.color[next_color_], &image)) {
        try {
          feed_->OnColor(image);
        } catch (const std::exception&) {
          // Dropped, as the live service drops it.
        }
      }
      ++next_color_;
    }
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
  // frame count; so do a fused target's mesh-block messages) add anchors,
  // as they do where more frames were recorded before the first anchor than
  // it counts (frames before perception was ready, or frames it lost: the
  // knots' views alone cannot tell which). Between two anchors the recorded
  // frames fill the gap when their number fits, and none do between
  // consecutive counts (frames the live service lost); before the first,
  // the latest ones do (frames before perception was ready were never
  // taken); after the last, every one.
  void MarkFolded() {
    std::map<std::uint32_t, std::int64_t> anchors = KnotAnchors();
    std::vector<std::string> notes;
    bool ambiguous = false;
    // A fused target's views are sparse (a hand-over every 5-20 knots):
    // between two of them a frame perception lost and one the recording
    // lacks can leave the count fitting with the wrong frames, so its
    // mesh-block messages (cheap: see AddMeshBlockAnchors) always count.
    if (!Mark(anchors, &notes, &ambiguous) || ambiguous ||
        !run_.mesh_blocks.empty()) {
      for (const RawMessage& raw : run_.meshes) {
        msg::PartialMesh m;
        if (raw.stamp_ns >= 0 && DecodePartialMesh(raw, &m) && m.frames() > 0) {
          anchors.emplace(m.frames(), raw.stamp_ns);  // The knots' win.
        }
      }
      AddMeshBlockAnchors(&anchors);
      notes.clear();
      Mark(anchors, &notes, &ambiguous);
      if (ambiguous && !anchors.empty()) {
        notes.push_back(
            "the recording holds more frames before the live service's "
            "frame " +
            std::to_string(anchors.begin()->first) +
            " than it had folded, and nothing says which it folded (the "
            "recorder started after perception): the latest are taken");
      }
    }
    for (const std::string& n : notes) Problem(n);
  }

  // A fused target's mesh-block messages: each is stamped with the newest
  // frame folded and ends with the frame count (its last member, a uint32
  // at the end of the payload), which is read there rather than by
  // decoding 10^5-vertex snapshots; checked against a decoded message
  // first (else every message is decoded).
  void AddMeshBlockAnchors(std::map<std::uint32_t, std::int64_t>* anchors) {
    // Checked on the last message, which has folded frames (a count of 0
    // could be read from any zero bytes); LoadRecordedRun checked it when it
    // kept no payloads.
    bool peek = !run_.mesh_block_payloads;
    if (!peek && !run_.mesh_blocks.empty()) {
      msg::MeshBlocks m;
      peek = DecodeMeshBlocks(run_.mesh_blocks.back().cdr, &m) &&
             m.frames() > 0 &&
             run_.mesh_blocks.back().trailing_u32 == m.frames();
    }
    for (const RawMessage& raw : run_.mesh_blocks) {
      if (raw.stamp_ns < 0) continue;
      std::int64_t frames = -1;
      if (peek) {
        frames = raw.trailing_u32;
      } else {
        msg::MeshBlocks m;
        if (DecodeMeshBlocks(raw.cdr, &m)) frames = m.frames();
      }
      if (frames > 0) {
        anchors->emplace(static_cast<std::uint32_t>(frames), raw.stamp_ns);
      }
    }
  }

  // Marks take_ from the anchors; false (with notes) where they and the
  // recorded frames disagree; `ambiguous` when more frames were recorded
  // before the first anchor than it counts.
  bool Mark(const std::map<std::uint32_t, std::int64_t>& anchors,
            std::vector<std::string>* notes, bool* ambiguous) {
    *ambiguous = false;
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
        *ambiguous = true;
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
  std::size_t next_ = 0, next_info_ = 0, next_color_ = 0;
  std::optional<std::size_t> fed_state_;
  std::uint32_t without_own_state_ = 0;
  double fusion_s_ = 0.0;
  std::function<void()> on_folded_;

  // Folding ahead (StartAhead): mutex_ guards what the two threads share.
  static constexpr std::uint32_t kFramesAhead = 256;
  static inline thread_local bool on_folding_thread_ = false;
  bool ahead_ = false;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint32_t folded_ = 0, wanted_frames_ = 0, limit_frames_ = 0;
  std::int64_t newest_ns_ = INT64_MIN, wanted_ns_ = INT64_MIN,
               limit_ns_ = INT64_MIN;
  bool done_ = false, stop_ = false;
  std::vector<std::string> ahead_problems_;  // The thread's, until joined.
  double wait_s_ = 0.0;
};

// How many vertices and triangles differ between two meshes (positions,
// visibility, indices); all of them when their sizes differ.
std::size_t MeshDifference(const planner::TriangleMesh& a,
                           const planner::TriangleMesh& b) {
  if (a.num_vertices() != b.num_vertices() ||
      a.num_triangles() != b.num_triangles() ||
      a.visible.size() != b.visible.size()) {
    return std::max(a.num_vertices(), b.num_vertices()) +
           std::max(a.num_triangles(), b.num_triangles());
  }
  std::size_t d = 0;
  for (std::size_t v = 0; v < a.vertices.size(); ++v) {
    d += a.vertices[v] != b.vertices[v] || a.visible[v] != b.visible[v];
  }
  for (std::size_t t = 0; t < a.triangles.size(); ++t) {
    d += a.triangles[t] != b.triangles[t];
  }
  return d;
}

// The frame counts the recorded views of the plan name (the knots' and
// the final status's): where the live planner was handed a mesh.
std::set<std::uint32_t> ViewFrames(const RecordedRun& run) {
  std::set<std::uint32_t> frames;
  for (const auto& k : run.knots) {
    if (k.msg.view().updated()) frames.insert(k.msg.view().frames());
  }
  if (run.final_status && run.final_status->msg.view().updated()) {
    frames.insert(run.final_status->msg.view().frames());
  }
  return frames;
}

// The stamps of the obstacle maps the recorded knots were planned on, and
// of the one the final status names: a map taken after the last knot (the
// planner searched on and emitted no knot) is served after that knot too.
std::set<std::int64_t> MapStamps(const RecordedRun& run) {
  std::set<std::int64_t> stamps;
  auto add = [&](const msg::KnotView& view) {
    if (!view.map_updated()) return;
    try {
      stamps.insert(services::FromTimeMsg(view.map_stamp()));
    } catch (const services::CodecError&) {
    }
  };
  for (const auto& k : run.knots) add(k.msg.view());
  if (run.final_status) add(run.final_status->msg.view());
  return stamps;
}

// A task scene's fused target in a replay: at each view's frame count the
// fusion plugin's blocks changed since the view before (as FusedDelta
// encodes a frame's for tendril-perception to publish), applied to a
// MeshBlockAssembler as the live planner applied the per-frame messages;
// and the obstacle map as it was after each frame a recorded knot's map
// names. Without the fusion plugin in the build it is never made.
class FusedTarget {
 public:
#if TENDRIL_HAVE_FUSION
  // `handovers`: the frame counts of the recorded views (the only ones a
  // mesh is handed over at).
  FusedTarget(const perception::FusionPerception* fusion,
              const perception_service::FrameFeed* feed,
              std::set<std::int64_t> map_stamps,
              std::set<std::uint32_t> handovers,
              std::vector<std::string>* problems)
      : fusion_(fusion),
        feed_(feed),
        map_stamps_(std::move(map_stamps)),
        handovers_(std::move(handovers)),
        problems_(problems) {
    // tendril-perception starts with a snapshot of what is fused (nothing).
    std::vector<services::MeshBlockData> blocks;
    for (int id = 0; id < fusion_->mesher().num_blocks(); ++id) {
      if (!fusion_->mesher().block(id).empty()) {
        blocks.push_back(perception_service::FusedBlock(*fusion_, id));
      }
    }
    for (const msg::MeshBlocks& part : services::ToMeshBlocksSnapshot(
             blocks, NumBlocks(), 1, sequence_ + 1, 2000)) {
      assembler_.Apply(part);
      ++sequence_;
    }
    initial_map_ = fusion_->obstacle_map().BinaryData();
  }

  // After each frame folded (on the thread that folds): at a hand-over,
  // the delta of the blocks changed since the one before, and the map if a
  // knot names it. Live, perception sent a delta per frame and the planner
  // applied them all; a delta carries whole blocks, so the latest of each
  // block since the last hand-over assembles the same mesh, for a
  // fraction of the encoding.
  void OnFolded() {
    const std::int64_t newest = feed_->newest_frame_ns();
    const std::vector<int>& changed = fusion_->last_changed_blocks();
    changed_.insert(changed.begin(), changed.end());
    std::optional<msg::MeshBlocks> m;
    if (handovers_.count(feed_->frames()) != 0) {
      std::vector<services::MeshBlockData> blocks;
      blocks.reserve(changed_.size());
      for (int id : changed_) {
        blocks.push_back(perception_service::FusedBlock(*fusion_, id));
      }
      changed_.clear();
      m = services::ToMeshBlocksDelta(blocks, NumBlocks(), ++sequence_);
      m->header().stamp(services::ToTimeMsg(newest));
      m->header().frame_id("world");
      m->frames(feed_->frames());
    }
    std::optional<std::string> map;
    if (map_stamps_.count(newest) != 0) {
      map = fusion_->obstacle_map().BinaryData();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (m) deltas_.push_back(std::move(*m));
    folded_ns_.push_back(newest);
    if (!first_frame_ns_) first_frame_ns_ = newest;
    if (map) maps_[newest] = std::move(*map);
  }

  // Applies the deltas of the frames folded up to `frames`; notes a problem
  // when the newest of them is not the view's frame (`stamp_ns`).
  void ApplyUpTo(std::uint32_t frames, std::int64_t stamp_ns) {
    std::vector<msg::MeshBlocks> due;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (!deltas_.empty() && deltas_.front().frames() <= frames) {
        due.push_back(std::move(deltas_.front()));
        deltas_.pop_front();
      }
    }
    for (const msg::MeshBlocks& delta : due) {
      try {
        assembler_.Apply(delta);
      } catch (const services::CodecError& e) {
        Problem(std::string("a replayed mesh-block delta does not apply: ") +
                e.what());
      }
      applied_frames_ = delta.frames();
      applied_ns_ = services::FromTimeMsg(delta.header().stamp());
    }
    if (frames > 0 && (applied_frames_ != frames || applied_ns_ != stamp_ns)) {
      Problem("the view of " + std::to_string(frames) +
              " frames ends with the frame stamped " +
              std::to_string(stamp_ns) + " ns live, frame " +
              std::to_string(applied_frames_) + " stamped " +
              std::to_string(applied_ns_) + " ns here");
    }
  }

  // The obstacle map's bytes (OcTree::writeBinaryData) as they were when
  // the newest frame folded was stamped `stamp_ns` (before the first frame:
  // the empty map perception starts with); nullopt when no folded frame
  // has that stamp.
  std::optional<std::string> MapAt(std::int64_t stamp_ns) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = maps_.find(stamp_ns);
    if (it != maps_.end()) return it->second;
    if (!first_frame_ns_ || stamp_ns < *first_frame_ns_) return initial_map_;
    return std::nullopt;
  }
  double resolution() const {
    return fusion_->obstacle_map().options().resolution;
  }
  const services::MeshBlockAssembler& assembler() const { return assembler_; }
  // The newest stamp after each folded frame (frame n at n - 1).
  std::vector<std::int64_t> folded_ns() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return folded_ns_;
  }

 private:
  std::uint32_t NumBlocks() const {
    return static_cast<std::uint32_t>(fusion_->mesher().num_blocks());
  }
  void Problem(const std::string& what) {
    if (problems_->size() < kMaxProblems) problems_->push_back(what);
  }

  const perception::FusionPerception* fusion_;
  const perception_service::FrameFeed* feed_;
  std::set<std::int64_t> map_stamps_;
  std::set<std::uint32_t> handovers_;
  std::set<int> changed_;  // Blocks changed since the last hand-over.
  std::vector<std::string>* problems_;
  std::uint64_t sequence_ = 0;
  // Guards what the folding thread hands over: deltas_, folded_ns_,
  // first_frame_ns_ and maps_.
  mutable std::mutex mutex_;
  std::deque<msg::MeshBlocks> deltas_;  // Folded, not yet applied.
  std::uint32_t applied_frames_ = 0;
  std::int64_t applied_ns_ = 0;
  std::optional<std::int64_t> first_frame_ns_;
  std::vector<std::int64_t> folded_ns_;
  std::map<std::int64_t, std::string> maps_;
  std::string initial_map_;
#else
  void OnFolded() {}
  void ApplyUpTo(std::uint32_t, std::int64_t) {}
  std::optional<std::string> MapAt(std::int64_t) const { return std::nullopt; }
  double resolution() const { return 0.0; }
  const services::MeshBlockAssembler& assembler() const { return assembler_; }
  std::vector<std::int64_t> folded_ns() const { return {}; }

 private:
#endif
  services::MeshBlockAssembler assembler_;
};

// The recorded view of knot k as the session's KnotView.
planner_service::KnotView ViewOf(const msg::KnotView& v) {
  planner_service::KnotView view;
  view.updated = v.updated();
  view.frames = v.frames();
  view.map_updated = v.map_updated();
  try {
    view.frame_stamp_ns = services::FromTimeMsg(v.frame_stamp());
    view.map_stamp_ns = services::FromTimeMsg(v.map_stamp());
  } catch (const services::CodecError&) {
    view.frame_stamp_ns = view.map_stamp_ns = -1;
  }
  return view;
}

std::string Describe(const planner_service::KnotView& v) {
  std::string s = v.updated ? "mesh of frame " + std::to_string(v.frames) +
                                  " stamped " +
                                  std::to_string(v.frame_stamp_ns) + " ns"
                            : "no new mesh";
  if (v.map_updated) {
    s += ", map stamped " + std::to_string(v.map_stamp_ns) + " ns";
  }
  return s;
}

bool SameView(const planner_service::KnotView& a,
              const planner_service::KnotView& b) {
  return a.updated == b.updated && a.map_updated == b.map_updated &&
         (!a.updated ||
          (a.frames == b.frames && a.frame_stamp_ns == b.frame_stamp_ns)) &&
         (!a.map_updated || a.map_stamp_ns == b.map_stamp_ns);
}

// The plan session's outside world in a replay: knots are collected, the
// executor reaches each knot at once, and before each knot the mesh of
// exactly the recorded view is handed over (with a fused target, also the
// recorded obstacle map, and a sample that changes nothing at the other
// knots, as the live planner got a delta per frame). The clock is virtual:
// it follows the recorded knot times and advances by each empty wait.
class ReplayLink : public planner_service::SessionLink {
 public:
  // `fused`: a task scene's fused target, or nullptr.
  ReplayLink(const RecordedRun& run, FrameFolder* folder,
             const perception::PerceptionPlugin* plugin, FusedTarget* fused,
             std::vector<std::string>* problems,
             std::vector<std::string>* trace, const ReplayOptions& options,
             const planner::Scene* scene)
      : run_(run),
        scene_(scene),
        folder_(folder),
        plugin_(plugin),
        fused_(fused),
        problems_(problems),
        trace_(trace),
        options_(options) {
    // The first fused mesh is knot 0's view (PlanSession::Plan waits for
    // it before planning C0).
    if (fused_ != nullptr && !run_.knots.empty()) {
      const planner_service::KnotView v = ViewOf(run_.knots[0].msg.view());
      if (v.updated) pending_ = v;
    }
  }

  void PublishKnot(const planner::PlannedKnot& knot,
                   const planner::PlanMetrics&,
                   const planner_service::KnotView& view) override {
    const std::size_t k = static_cast<std::size_t>(knot.index);
    if (options_.on_knot) {
      const std::uint64_t log_time =
          run_.knots.empty()
              ? 0
              : run_.knots[std::min(k, run_.knots.size() - 1)].log_time;
      const planner::TriangleMesh* mesh = nullptr;
      if (served_since_knot_) {
        mesh =
            fused_ != nullptr ? &fused_->assembler().mesh() : &received_.mesh_W;
      }
      options_.on_knot(*scene_, knot, mesh, log_time);
    }
    // The session planned this knot on `view`: the live planner's, or the
    // replay has parted from the live run.
    if (k < run_.knots.size()) {
      const planner_service::KnotView live = ViewOf(run_.knots[k].msg.view());
      if (!SameView(live, view) && ++views_differ_ <= 3) {
        Problem("knot " + std::to_string(k) + " was planned on " +
                Describe(view) + " here, on " + Describe(live) + " live");
      }
    }
    served_since_knot_ = false;
    fresh_served_ = false;
    reached_ = knot.index;
    pending_.reset();
    pending_map_.reset();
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
    // After the last knot, the view the final status names.
    const msg::KnotView* next =
        i + 1 < run_.knots.size() ? &run_.knots[i + 1].msg.view()
        : run_.final_status       ? &run_.final_status->msg.view()
                                  : nullptr;
    if (next != nullptr) {
      const planner_service::KnotView v = ViewOf(*next);
      if (v.frame_stamp_ns < 0) {
        Problem("knot " + std::to_string(i + 1) + "'s view has a bad stamp");
      } else {
        if (v.updated) pending_ = v;
        if (v.map_updated) pending_map_ = v.map_stamp_ns;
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
    if (!pending_ && fused_ != nullptr && !fresh_served_ && reached_ >= 0) {
      // Live, a delta came after every frame, also the frames that did not
      // change the mesh: the view is fresh, and the mesh as it was.
      fresh_served_ = true;
      return planner_service::MeshSample{true, served_ns_, served_frames_,
                                         false};
    }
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
    served_frames_ = v.frames;
    folder_->FoldUpTo(v.frame_stamp_ns, v.frames);
    if (fused_ != nullptr) {
      fused_->ApplyUpTo(v.frames, v.frame_stamp_ns);
      if (trace_ != nullptr) TraceFused(v);
      served_since_knot_ = true;
      fresh_served_ = true;
      return planner_service::MeshSample{true, v.frame_stamp_ns, v.frames,
                                         true};
    }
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
    if (fused_ != nullptr) {
      return fused_->assembler().consistent() ? &fused_->assembler().mesh()
                                              : nullptr;
    }
    return received_.valid ? &received_.mesh_W : nullptr;
  }
  std::uint64_t NumObserved() const override {
    return fused_ != nullptr ? fused_->assembler().num_observed()
                             : SessionLink::NumObserved();
  }
  // The obstacle map the recorded view of the next knot names, as the
  // replayed fusion had it after the frame of its stamp.
  std::optional<planner_service::ObstacleMap> TakeObstacles() override {
    if (fused_ == nullptr || !pending_map_) return std::nullopt;
    const std::int64_t stamp = *pending_map_;
    pending_map_.reset();
    folder_->FoldUpToStamp(stamp);
    const std::optional<std::string> data = fused_->MapAt(stamp);
    if (!data) {
      Problem("after knot " + std::to_string(reached_) +
              " the live planner took the obstacle map stamped " +
              std::to_string(stamp) +
              " ns, which no frame the replay folded has");
      return std::nullopt;
    }
    try {
      planner_service::ObstacleMap map;
      map.geometry = planner_service::ObstacleGeometryFromBinary(
          *data, fused_->resolution());
      map.stamp_ns = stamp;
      if (trace_ != nullptr) {
        trace_->push_back("before knot " + std::to_string(reached_ + 1) +
                          ": obstacle map stamped " + std::to_string(stamp) +
                          " ns, " + std::to_string(data->size()) + " bytes");
      }
      return map;
    } catch (const std::exception& e) {
      Problem("the replayed obstacle map stamped " + std::to_string(stamp) +
              " ns does not read: " + e.what());
      return std::nullopt;
    }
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

  // A fused trace line: the view, the replayed mesh, and how it compares
  // with the live one the recorded mesh-block messages assemble up to that
  // frame (in the writer's order, as the planner took them).
  void TraceFused(const planner_service::KnotView& v) {
    while (next_blocks_ < run_.mesh_blocks.size()) {
      msg::MeshBlocks m;
      if (DecodeMeshBlocks(run_.mesh_blocks[next_blocks_].cdr, &m) &&
          m.frames() > v.frames) {
        break;
      }
      ++next_blocks_;
      try {
        recorded_blocks_.Apply(m);
        recorded_frames_ = m.frames();
        if (!m.is_snapshot() && m.frames() > 0) {
          live_frame_ns_[m.frames()] =
              services::FromTimeMsg(m.header().stamp());
        }
      } catch (const services::CodecError&) {
      }
    }
    // The first folded frame whose stamp is not the live one's.
    const std::vector<std::int64_t> folded = fused_->folded_ns();
    for (const auto& [n, stamp] : live_frame_ns_) {
      if (n == 0 || n > folded.size() || n <= frames_checked_) continue;
      frames_checked_ = n;
      if (folded[n - 1] != stamp && !frame_mismatch_told_) {
        frame_mismatch_told_ = true;
        trace_->push_back("frame " + std::to_string(n) + " folded here is " +
                          std::to_string(folded[n - 1]) + " ns, live " +
                          std::to_string(stamp) + " ns");
      }
    }
    const planner::TriangleMesh& mine = fused_->assembler().mesh();
    std::string live = "no recorded mesh blocks";
    if (recorded_blocks_.consistent()) {
      const planner::TriangleMesh& theirs = recorded_blocks_.mesh();
      live = "the recorded mesh blocks of frame " +
             std::to_string(recorded_frames_) + " (" +
             std::to_string(theirs.num_vertices()) + " vertices, " +
             std::to_string(recorded_blocks_.num_observed()) +
             " observed) differ in " +
             std::to_string(MeshDifference(mine, theirs));
    } else if (recorded_blocks_.complete()) {
      live = "the recorded mesh blocks are not whole (lost messages)";
    }
    trace_->push_back(
        "before knot " + std::to_string(reached_ + 1) + ": view of frame " +
        std::to_string(v.frames) + " stamped " +
        std::to_string(v.frame_stamp_ns) + " ns, fused mesh " +
        std::to_string(mine.num_vertices()) + " vertices (" +
        std::to_string(fused_->assembler().num_observed()) + " observed), " +
        std::to_string(mine.num_triangles()) + " triangles; " + live);
    if (options_.true_target_W != nullptr) {
      const perception::FusedMeshAccuracy a =
          perception::MeasureFusedMeshAccuracy(mine, *options_.true_target_W,
                                               0.003, /*live_only=*/true);
      char text[160];
      std::snprintf(text, sizeof text,
                    ": against the truth %d of %d observed within 3 mm "
                    "(%.2f %%), p95 %.2f mm",
                    a.within, a.observed, 100.0 * a.fraction(), 1e3 * a.p95_m);
      trace_->push_back("before knot " + std::to_string(reached_ + 1) + text);
    }
  }

  const RecordedRun& run_;
  const planner::Scene* scene_;
  FrameFolder* folder_;
  const perception::PerceptionPlugin* plugin_;
  FusedTarget* fused_;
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
  std::optional<std::int64_t> pending_map_;  // The next knot's map stamp.
  bool fresh_served_ = false;  // A sample was taken since the last knot.
  std::uint32_t served_frames_ = 0;
  int views_differ_ = 0;
  services::MeshBlockAssembler recorded_blocks_;  // For the fused trace.
  std::size_t next_blocks_ = 0;
  std::map<std::uint32_t, std::int64_t> live_frame_ns_;  // From the deltas.
  std::uint32_t frames_checked_ = 0;
  bool frame_mismatch_told_ = false;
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
  // A task scene (target unknown) was planned live from the fused mesh
  // perception assembled per block (PlanSession's fused target).
  const bool fused = prepared.scene.target.unknown.has_value();
  if (fused && options.trace && !run.mesh_block_payloads) {
    throw ReplayError(run.file +
                      ": a trace compares the fused mesh with the recorded "
                      "mesh blocks, which were loaded without their payloads "
                      "(LoadOptions::mesh_block_payloads)");
  }
  const std::string plugin_name =
      options.plugin.empty() ? (fused ? "fusion" : "model") : options.plugin;
  if (fused && plugin_name != "fusion") {
    throw ReplayError("scene " + scene_path +
                      " is a task scene (target unknown): its live planner "
                      "planned from perception's fused mesh; replay it with "
                      "--plugin fusion, not " +
                      plugin_name);
  }
  std::unique_ptr<perception::PerceptionPlugin> plugin =
      perception::PerceptionPluginRegistry::Create(plugin_name);
  if (!plugin) {
    throw ReplayError("no perception plugin named " + plugin_name);
  }
  // As tendril-perception: nothing is seen before the camera has looked.
  plugin->Reset(prepared.scene);
  if (plugin->uses_color() && run.color.empty()) {
    throw ReplayError(run.file +
                      ": no colour image on /tendril/tip_camera/color, and "
                      "plugin " +
                      plugin_name +
                      " segments the target by colour (the live service "
                      "folded every depth image with its colour image)");
  }
  perception_service::FrameFeed feed(prepared.scene, plugin.get());
  FrameFolder folder(run, &feed, &result.problems);
  std::unique_ptr<FusedTarget> target;
  if (fused) {
#if TENDRIL_HAVE_FUSION
    const auto* fusion =
        dynamic_cast<const perception::FusionPerception*>(plugin.get());
    if (fusion == nullptr) {
      throw ReplayError("plugin " + plugin_name + " does not fuse a mesh");
    }
    std::set<std::int64_t> map_stamps = MapStamps(run);
    const std::int64_t last_map_ns =
        map_stamps.empty() ? INT64_MIN : *map_stamps.rbegin();
    std::set<std::uint32_t> handovers = ViewFrames(run);
    const std::uint32_t last_view_frames =
        handovers.empty() ? 0 : *handovers.rbegin();
    target =
        std::make_unique<FusedTarget>(fusion, &feed, std::move(map_stamps),
                                      std::move(handovers), &result.problems);
    folder.set_on_folded([&target] { target->OnFolded(); });
    if (options.fold_ahead) {
      folder.StartAhead(last_view_frames, last_map_ns);
      result.folded_ahead = true;
    }
#else
    throw ReplayError("scene " + scene_path +
                      " is a task scene, and this build has no fusion "
                      "plugin to replay it with");
#endif
  }
  // The folding thread stops before the target it folds into goes, also
  // when planning throws.
  struct StopFolding {
    FrameFolder* folder;
    ~StopFolding() { folder->StopAhead(); }
  } stop_folding{&folder};
  ReplayLink link(run, &folder, plugin.get(), target.get(), &result.problems,
                  options.trace ? &result.trace : nullptr, options,
                  &prepared.scene);
  planner_service::SessionOptions session_options;
  session_options.mesh_visibility = true;
  session_options.fused_target = fused;
  planner_service::PlanSession session(prepared.scene, session_options, &link);
  std::optional<planner::PlanResult> planned =
      session.Plan(&prepared.scene, prepared.options, 30.0);
  folder.FinishAhead();
  if (!planned) {
    throw ReplayError(run.file +
                      ": the recorded knot 0 names no fused mesh to start "
                      "from (no knots, or a recording of another kind)");
  }
  result.plan = std::move(*planned);
  if (run.final_status && result.plan.knots.size() == run.knots.size()) {
    // What the plan ended on: the live planner's last view, or the replay
    // has parted from it.
    const planner_service::KnotView live = ViewOf(run.final_status->msg.view());
    if (!SameView(live, session.next_view())) {
      result.problems.push_back("the plan ended on " +
                                Describe(session.next_view()) + " here, on " +
                                Describe(live) + " live");
    }
  }
  result.scene = prepared.scene;
  result.strategy = planner::VertexStrategyName(prepared.options.strategy);
  result.seed = prepared.options.seed;
  result.comparison = CompareKnots(run.knots, result.plan.knots);
  result.frames_folded = feed.frames();
  result.frames_recorded = static_cast<std::uint32_t>(run.depth.size());
  result.frames_without_own_state = folder.without_own_state();
  result.fusion_s = folder.fusion_s();
  result.fusion_wait_s = folder.wait_s();
  if (!run.knots.empty() && run.knots.back().log_time > run.request.log_time) {
    result.recorded_span_s =
        1e-9 *
        static_cast<double>(run.knots.back().log_time - run.request.log_time);
  }
  return result;
}

}  // namespace tendril::replay
