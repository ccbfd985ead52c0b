#include "tendril/replay/lockstep_replay.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tendril/planner/plan_result_json.h"
#include "tendril/services/codec.h"

namespace tendril::replay {
namespace {

const std::string kSource = TENDRIL_SOURCE_DIR;
const std::string kRecording = kSource + "/tests/data/teapot_u_grasp.mcap";
const std::string kScene = kSource + "/tests/data/teapot_u_camera80.yaml";

// The committed recording (tests/data/make_replay_recording.sh), read
// once for every test.
const RecordedRun& Committed() {
  static const RecordedRun run = LoadRecordedRun(kRecording);
  return run;
}

TEST(LoadRecordedRunTest, DecodesTheInputsAndTheLiveKnots) {
  const RecordedRun& run = Committed();
  EXPECT_EQ(run.request.msg.strategy(), "nearest");
  ASSERT_GT(run.knots.size(), 10u);
  for (std::size_t k = 0; k < run.knots.size(); ++k) {
    EXPECT_EQ(run.knots[k].msg.index(), k);  // Every knot, in order.
    EXPECT_EQ(run.knots[k].msg.plan_id(), run.request.msg.plan_id());
  }
  EXPECT_FALSE(run.knots[0].msg.view().updated());  // C0: planned blind.
  ASSERT_GT(run.depth.size(), 100u);
  EXPECT_FALSE(run.camera_info.empty());
  ASSERT_GT(run.states.size(), 1000u);
  // The stamps read from the payloads' first bytes are the decoded ones.
  for (std::size_t i = 0; i < run.states.size(); i += 97) {
    msg::ArmState st;
    ASSERT_TRUE(DecodeArmState(run.states[i], &st));
    EXPECT_EQ(run.states[i].stamp_ns,
              services::FromTimeMsg(st.header().stamp()));
    if (i > 0) {
      EXPECT_LE(run.states[i - 1].stamp_ns, run.states[i].stamp_ns);
    }
  }
  EXPECT_TRUE(run.undecodable.empty());
}

TEST(ReplayLockstepTest, ReproducesTheLiveKnotsAndIsDeterministic) {
  ReplayOptions options;
  options.scene_path = kScene;
  const ReplayResult a = ReplayLockstep(Committed(), options);
  EXPECT_TRUE(a.problems.empty()) << a.problems.front();
  EXPECT_TRUE(a.comparison.equal);
  EXPECT_EQ(a.comparison.replayed, a.comparison.recorded);
  EXPECT_LE(a.comparison.max_difference, 1e-9);
  EXPECT_EQ(a.frames_without_own_state, 0u);
  EXPECT_GT(a.frames_folded, 0u);
  EXPECT_LE(a.frames_folded, a.frames_recorded);
  // The live plan's final metrics, as its last knot carries them.
  EXPECT_EQ(static_cast<std::uint32_t>(a.plan.metrics.knots),
            Committed().knots.back().msg.metrics().knots());
  const ReplayResult b = ReplayLockstep(Committed(), options);
  ASSERT_EQ(a.plan.knots.size(), b.plan.knots.size());
  for (std::size_t k = 0; k < a.plan.knots.size(); ++k) {
    EXPECT_EQ(a.plan.knots[k].C, b.plan.knots[k].C) << "knot " << k;
  }
  EXPECT_EQ(a.plan.force_closure.epsilon, b.plan.force_closure.epsilon);
}

// The live perception service loses a best-effort depth frame now and then
// that the recorder has: the frames recorded between two consecutive fold
// counts are passed over, not folded (folding them shifted every later
// view: the divergence of issue 10).
TEST(ReplayLockstepTest, FramesTheLiveServiceLostAreNotFolded) {
  ReplayOptions options;
  options.scene_path = kScene;
  const ReplayResult plain = ReplayLockstep(Committed(), options);
  ASSERT_TRUE(plain.comparison.equal);
  RecordedRun run = Committed();
  // Right after the frame of a knot in the middle of the plan, a frame the
  // live service never had: a copy seeing everything at half the depth.
  const msg::KnotView& view = run.knots[run.knots.size() / 2].msg.view();
  ASSERT_TRUE(view.updated());
  const std::int64_t at = services::FromTimeMsg(view.frame_stamp());
  std::size_t i = 0;
  while (i < run.depth.size() &&
         services::FromTimeMsg(run.depth[i].msg.header().stamp()) != at) {
    ++i;
  }
  ASSERT_LT(i + 1, run.depth.size());
  const std::int64_t next =
      services::FromTimeMsg(run.depth[i + 1].msg.header().stamp());
  Logged<sensor_msgs::msg::Image> lost = run.depth[i];
  lost.msg.header().stamp(services::ToTimeMsg(at + (next - at) / 2));
  std::vector<float> depth(lost.msg.data().size() / 4);
  std::memcpy(depth.data(), lost.msg.data().data(), 4 * depth.size());
  for (float& d : depth) d *= 0.5f;
  std::memcpy(lost.msg.data().data(), depth.data(), 4 * depth.size());
  run.depth.insert(run.depth.begin() + i + 1, lost);
  const ReplayResult r = ReplayLockstep(run, options);
  EXPECT_TRUE(r.problems.empty()) << r.problems.front();
  EXPECT_TRUE(r.comparison.equal);
  EXPECT_EQ(r.frames_folded, plain.frames_folded);
  EXPECT_EQ(r.frames_recorded, plain.frames_recorded + 1);
}

// The stamp of the frame a knot in the middle of the plan was planned on
// (one the live service folded).
std::int64_t MiddleFrameStamp(const RecordedRun& run) {
  const msg::KnotView& view = run.knots[run.knots.size() / 2].msg.view();
  EXPECT_TRUE(view.updated());
  return services::FromTimeMsg(view.frame_stamp());
}

// Moves a recorded arm state's stamp (RawMessage and CDR header, little
// endian) by `delta_ns`.
void Restamp(RawMessage* raw, std::int64_t delta_ns) {
  ASSERT_EQ(raw->cdr[1], 1);  // Little-endian encapsulation.
  const std::int64_t t = raw->stamp_ns + delta_ns;
  const std::uint32_t sec = static_cast<std::uint32_t>(t / 1'000'000'000);
  const std::uint32_t nsec = static_cast<std::uint32_t>(t % 1'000'000'000);
  std::memcpy(raw->cdr.data() + 4, &sec, 4);
  std::memcpy(raw->cdr.data() + 8, &nsec, 4);
  raw->stamp_ns = t;
}

std::size_t StateAt(const RecordedRun& run, std::int64_t t) {
  for (std::size_t i = 0; i < run.states.size(); ++i) {
    if (run.states[i].stamp_ns == t) return i;
  }
  ADD_FAILURE() << "no arm state stamped " << t;
  return 0;
}

// Replay places a frame as the live service's rule does
// (FrameFeed::Decide): with the nearest arm state, which may come after
// the frame. A frame's own state moved 2 ms later (within the tolerance)
// is still the nearest and still places the frame: the same plan.
TEST(ReplayLockstepTest, AFramesStateJustAfterItPlacesIt) {
  ReplayOptions options;
  options.scene_path = kScene;
  RecordedRun run = Committed();
  const std::int64_t t = MiddleFrameStamp(run);
  Restamp(&run.states[StateAt(run, t)], 2'000'000);
  const ReplayResult r = ReplayLockstep(run, options);
  EXPECT_TRUE(r.problems.empty()) << r.problems.front();
  EXPECT_TRUE(r.comparison.equal);
  EXPECT_EQ(r.frames_without_own_state, 0u);
}

// A folded frame whose arm state the recording lacks (none within the
// tolerance: the live service, which folds only with one, had it) is
// counted: its replayed pose may differ from the live one.
TEST(ReplayLockstepTest, AFoldedFrameWithoutItsStateInTheRecordingIsCounted) {
  ReplayOptions options;
  options.scene_path = kScene;
  RecordedRun run = Committed();
  const std::int64_t t = MiddleFrameStamp(run);
  run.states.erase(run.states.begin() + StateAt(run, t));
  const ReplayResult r = ReplayLockstep(run, options);
  EXPECT_EQ(r.frames_without_own_state, 1u);
}

TEST(ReplayLockstepTest, AnUnknownPluginOrSceneIsAReplayError) {
  ReplayOptions options;
  options.scene_path = kScene;
  options.plugin = "no_such_plugin";
  EXPECT_THROW(ReplayLockstep(Committed(), options), ReplayError);
  options.plugin = "model";
  options.scene_path = "/nonexistent/scene.yaml";
  EXPECT_THROW(ReplayLockstep(Committed(), options), ReplayError);
}

TEST(ReplayLockstepTest, ATaskSceneWithTheModelPluginIsRefusedNamingWhy) {
  // A task scene was planned live from the fused mesh: replaying it with
  // the model plugin (whose mesh is the scene's target, which a task scene
  // does not have) is refused with the reason, not planned on no target.
  ReplayOptions options;
  options.scene_path = kSource + "/deploy/scenes/pairs/teapot_u.task.yaml";
  options.plugin = "model";
  try {
    ReplayLockstep(Committed(), options);
    ADD_FAILURE() << "a task scene was replayed with the model plugin";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("is a task scene (target unknown)"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--plugin fusion"), std::string::npos)
        << e.what();
  }
}

TEST(ReplayLockstepTest, ATaskSceneRecordingWithoutItsInputsIsRefused) {
  // The committed recording is of a world scene: it has no colour images
  // (the model plugin needs none), which the fusion plugin of a task scene
  // segments by, and its knot 0 names no fused mesh (C0 was planned on the
  // scene's target). Refused before planning, naming the file and the
  // missing topic.
  ReplayOptions options;
  options.scene_path = kSource + "/deploy/scenes/pairs/teapot_u.task.yaml";
  try {
    ReplayLockstep(Committed(), options);
    ADD_FAILURE() << "planned a task scene with no colour and no fused view";
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("teapot_u_grasp.mcap"), std::string::npos) << what;
    EXPECT_NE(what.find("no colour image on /tendril/tip_camera/color"),
              std::string::npos)
        << what;
  }
}

TEST(CompareKnotsTest, FindsTheFirstKnotThatDiffers) {
  const auto& recorded = Committed().knots;
  std::vector<planner::PlannedKnot> replayed(recorded.size());
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    for (const auto& s : recorded[k].msg.configuration().sections()) {
      planner::SectionConfig c;
      c.length = s.length();
      c.curvature = s.curvature();
      c.phi = s.phi();
      replayed[k].C.push_back(c);
    }
  }
  KnotComparison same = CompareKnots(recorded, replayed);
  EXPECT_TRUE(same.equal);
  EXPECT_EQ(same.max_difference, 0.0);
  replayed[7].C[1].curvature += 2e-9;
  KnotComparison off = CompareKnots(recorded, replayed);
  EXPECT_FALSE(off.equal);
  EXPECT_EQ(off.first_different, 7);
  EXPECT_NEAR(off.max_difference, 2e-9, 1e-12);
  replayed[7].C[1].curvature -= 2e-9;
  replayed.pop_back();
  KnotComparison shorter = CompareKnots(recorded, replayed);
  EXPECT_FALSE(shorter.equal);
  EXPECT_EQ(shorter.first_different, static_cast<int>(replayed.size()));
}

TEST(LoadRecordedRunTest, ABadFileIsAReplayErrorNamingTheOffset) {
  EXPECT_THROW(LoadRecordedRun("/nonexistent.mcap"), ReplayError);
  std::ifstream in(kRecording, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  const std::string cut = testing::TempDir() + "/replay_cut.mcap";
  std::ofstream(cut, std::ios::binary).write(bytes.data(), bytes.size() / 2);
  try {
    LoadRecordedRun(cut);
    ADD_FAILURE() << "a truncated file was read";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("offset"), std::string::npos)
        << e.what();
  }
  std::remove(cut.c_str());
}

}  // namespace
}  // namespace tendril::replay
