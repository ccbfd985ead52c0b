// tendril-perception: a plugin host. Takes the tip camera's depth frames,
// its camera info and the arm state, hands each frame (with the camera pose
// from the arm state of the same stamp) to a perception plugin found by
// name, and publishes the partial mesh of the target: a snapshot now and
// then (so late joiners catch up) and deltas in between.

#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "octomap_msgs/msg/OctomapPubSubTypes.h"
#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/MeshBlocksPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/perception/perception_plugin.h"
#if TENDRIL_HAVE_FUSION
#include "tendril/perception/fusion_perception.h"
#endif
#include "tendril/perception_service/frame_feed.h"
#if TENDRIL_HAVE_FUSION
#include "tendril/perception_service/fused_blocks.h"
#endif
#include "tendril/services/arg_parser.h"
#include "tendril/services/codec.h"
#include "tendril/services/log.h"
#include "tendril/services/mesh_blocks.h"
#include "tendril/services/node.h"
#include "tendril/services/scene_file.h"
#include "tendril/services/supervision.h"

namespace {

using namespace tendril;
namespace topics = services::topics;
using services::Log;

constexpr const char* kUsage =
    R"(usage: tendril-perception --scene SCENE [options]

Fuses rt/tendril/tip_camera/depth (+ camera_info) and rt/tendril/arm/state
into the target's partial mesh on rt/tendril/perception/mesh. With
--plugin fusion (a task scene: the target unknown but for its region) the
fused mesh goes per block on rt/tendril/perception/mesh_blocks (a delta per
frame, a snapshot in parts every --snapshot-period) and the obstacle map as
octomap_msgs/Octomap on rt/tendril/perception/octomap.

options:
  --scene FILE          the scene (arm, and the target for model plugins)
  --plugin NAME         perception plugin (default model)
  --list-plugins        print the plugins' names and exit
  --snapshot-period S   publish a whole snapshot every S seconds (2)
  --octomap-period S    fusion: publish the obstacle map at most every S
                        seconds, when it changed (0.25)
  --local               keep DDS traffic on this machine
  --domain N            DDS domain id
  --profile NAME        participant profile (default TENDRIL_PARTICIPANT)
  --security DIR        DDS Security files of deploy/pki.sh (TENDRIL_SECURITY)
  --identity NAME       whose files in DIR (default: this service's)
  -h, --help
)";

// Snapshot parts of the fused mesh sent per turn of the loop.
constexpr size_t kPartsAtOnce = 4;

// The DDS side of perception: depth, camera info and arm state in;
// FrameAssembler and the plugin; the partial mesh out.
#if TENDRIL_HAVE_FUSION
// The fusion plugin's side of the service: its mesh per block (a delta per
// frame, a snapshot in parts) and its obstacle map as an octomap.
class FusionPublisher {
 public:
  FusionPublisher(services::Node* node,
                  const perception::FusionPerception* fusion)
      : fusion_(fusion),
        blocks_(
            node->MakeWriter<msg::MeshBlocksPubSubType>(topics::kMeshBlocks)),
        octomap_(node->MakeWriter<octomap_msgs::msg::OctomapPubSubType>(
            topics::kOctomap)) {}

  // The blocks the last frame changed (none: still a message, so that the
  // planner knows the camera has looked from where the arm now is).
  void PublishDelta(std::int64_t stamp_ns, std::uint32_t frames) {
    msg::MeshBlocks m = perception_service::FusedDelta(*fusion_, ++sequence_);
    Stamp(&m, stamp_ns, frames);
    blocks_.Write(m);
  }
  // Starts a snapshot of every block that holds a surface now, in parts
  // of at most kVerticesPerPart vertices; SendSnapshotParts sends them.
  // False (nothing started) while the last one is still going out.
  bool StartSnapshot() {
    if (next_part_ < parts_.size()) return false;
    parts_.assign(1, {});
    int in_part = 0;
    const perception::fusion::IncrementalMesher& mesher = fusion_->mesher();
    for (int id = 0; id < mesher.num_blocks(); ++id) {
      const int n = int(mesher.block(id).vertices_W.size());
      if (mesher.block(id).empty()) continue;
      if (in_part > 0 && in_part + n > kVerticesPerPart) {
        parts_.emplace_back();
        in_part = 0;
      }
      parts_.back().push_back(id);
      in_part += n;
    }
    next_part_ = 0;
    ++snapshot_id_;
    return true;
  }
  // Sends up to max_parts parts of the snapshot under way, each block as
  // it is now (a delta between two parts is never undone by a later one).
  void SendSnapshotParts(std::int64_t stamp_ns, std::uint32_t frames,
                         size_t max_parts) {
    for (size_t sent = 0; sent < max_parts && next_part_ < parts_.size();
         ++sent, ++next_part_) {
      msg::MeshBlocks m;
      m.sequence_number(++sequence_);
      m.is_snapshot(true);
      m.snapshot_id(snapshot_id_);
      m.part(static_cast<std::uint32_t>(next_part_));
      m.parts(static_cast<std::uint32_t>(parts_.size()));
      m.num_blocks(NumBlocks());
      for (int id : parts_[next_part_]) {
        m.blocks().push_back(
            services::ToMsg(perception_service::FusedBlock(*fusion_, id)));
      }
      Stamp(&m, stamp_ns, frames);
      blocks_.Write(m);
    }
  }

  // The map, when it changed since the last one published (or never was).
  void PublishOctomap(std::int64_t stamp_ns) {
    std::string data = fusion_->obstacle_map().BinaryData();
    if (published_octomap_ && data == octomap_data_) return;
    octomap_.Write(services::ToOctomapMsg(
        data, fusion_->obstacle_map().options().resolution, stamp_ns));
    octomap_data_ = std::move(data);
    published_octomap_ = true;
  }

 private:
  // About 130 kB of CDR a part.
  static constexpr int kVerticesPerPart = 2000;

  std::uint32_t NumBlocks() const {
    return static_cast<std::uint32_t>(fusion_->mesher().num_blocks());
  }
  static void Stamp(msg::MeshBlocks* m, std::int64_t stamp_ns,
                    std::uint32_t frames) {
    m->header().stamp(services::ToTimeMsg(stamp_ns));
    m->header().frame_id("world");
    m->frames(frames);
  }

  const perception::FusionPerception* fusion_;
  services::Writer<msg::MeshBlocks> blocks_;
  services::Writer<octomap_msgs::msg::Octomap> octomap_;
  std::uint64_t sequence_ = 0;
  std::uint64_t snapshot_id_ = 0;
  std::vector<std::vector<int>> parts_;  // Block ids of each part.
  size_t next_part_ = 0;
  std::string octomap_data_;
  bool published_octomap_ = false;
};
#else
class FusionPublisher {};
#endif

int Run(const planner::Scene& scene, perception::PerceptionPlugin* plugin,
        double snapshot_period, double octomap_period,
        const services::NodeOptions& node_options) {
  services::Node node("tendril-perception", node_options);
  auto depth =
      node.MakeReader<sensor_msgs::msg::ImagePubSubType>(topics::kTipDepth);
  auto info = node.MakeReader<sensor_msgs::msg::CameraInfoPubSubType>(
      topics::kTipCameraInfo);
  auto color =
      node.MakeReader<sensor_msgs::msg::ImagePubSubType>(topics::kTipColor);
  auto states =
      node.MakeReader<msg::ArmStatePubSubType>(topics::kArmStateHistory);
  auto mesh_writer =
      node.MakeWriter<msg::PartialMeshPubSubType>(topics::kPartialMesh);
  Log("plugin " + plugin->name() + " on scene " + scene.name);
  perception_service::FrameFeed feed(scene, plugin);
  // The fused mesh is large (10^5 vertices over the region) and changes a
  // few blocks a frame: it goes per block, not on the vertex-indexed topic.
  std::unique_ptr<FusionPublisher> fused;
#if TENDRIL_HAVE_FUSION
  if (auto* f = dynamic_cast<perception::FusionPerception*>(plugin)) {
    fused = std::make_unique<FusionPublisher>(&node, f);
    Log("publishing the fused mesh per block and the obstacle map");
  }
#else
  (void)octomap_period;
#endif
  auto stamp_now = [&feed] {
    return feed.newest_frame_ns() > 0 ? feed.newest_frame_ns()
                                      : services::NowNanoseconds();
  };
  // Stamped with the newest camera frame folded in (publish time before
  // any frame), with the count of frames folded in: a reader learns how
  // fresh the view behind the mesh is, and a replay which frames made it.
  auto publish = [&mesh_writer, &feed](msg::PartialMesh m) {
    m.header().stamp(services::ToTimeMsg(feed.newest_frame_ns() > 0
                                             ? feed.newest_frame_ns()
                                             : services::NowNanoseconds()));
    m.frames(feed.frames());
    mesh_writer.Write(m);
  };
  std::uint64_t version = 1;
  planner::TriangleMesh published = plugin->mesh();  // Last snapshot.
  std::uint64_t published_version = version;
  double next_octomap = services::MonotonicSeconds();
  if (fused) {
#if TENDRIL_HAVE_FUSION
    fused->StartSnapshot();
    fused->SendSnapshotParts(stamp_now(), feed.frames(), kPartsAtOnce);
    // The map of no frame is stamped 0 (before every frame): a replay
    // then knows it for the empty map. A publish time would fall among the
    // stamps of frames that arrive after it.
    fused->PublishOctomap(feed.newest_frame_ns());
#endif
  } else {
    publish(
        services::ToSnapshotMsg(published, plugin->observations(), version));
  }
  double next_snapshot = services::MonotonicSeconds() + snapshot_period;
  long dropped = 0, unplaced = 0, without_state = 0;
  double fold_s = 0.0, publish_s = 0.0;  // Time folding and publishing.
  services::NotifyReady("fusing depth frames");
  while (!services::StopRequested()) {
    services::NotifyAlive();
    // Colour images too: a frame waits for the one of its stamp when the
    // plugin segments by colour (FrameFeed::Decide).
    auto take_states = [&states, &color, &feed](double timeout_s) {
      msg::ArmState st;
      bool any = false;
      while (states.Take(&st, any ? 0.0 : timeout_s)) {
        any = true;
        try {
          feed.OnArmState(st);
        } catch (const std::exception& e) {  // CodecError or bad values.
          Log(std::string("dropped an arm state: ") + e.what());
        }
      }
      sensor_msgs::msg::Image c;
      while (color.Take(&c)) {
        try {
          feed.OnColor(c);
        } catch (const std::exception& e) {  // CodecError or bad layout.
          Log(std::string("dropped a colour image: ") + e.what());
        }
      }
    };
    take_states(0.0);
    sensor_msgs::msg::CameraInfo ci;
    while (info.Take(&ci)) {
      try {
        feed.OnCameraInfo(ci);
      } catch (const std::exception& e) {
        Log(std::string("dropped camera info: ") + e.what());
      }
    }
#if TENDRIL_HAVE_FUSION
    if (fused && services::MonotonicSeconds() >= next_octomap) {
      next_octomap = services::MonotonicSeconds() + octomap_period;
      fused->PublishOctomap(feed.newest_frame_ns());
    }
    if (fused && services::MonotonicSeconds() >= next_snapshot &&
        fused->StartSnapshot()) {
      next_snapshot = services::MonotonicSeconds() + snapshot_period;
    }
    if (fused) {
      // A few parts between frames, so a snapshot (10^5 vertices over the
      // region, mostly the surface closing over unseen space) never holds
      // up the fusion of frames.
      const double t_pub = services::MonotonicSeconds();
      fused->SendSnapshotParts(stamp_now(), feed.frames(), kPartsAtOnce);
      publish_s += services::MonotonicSeconds() - t_pub;
    }
#endif
    sensor_msgs::msg::Image image;
    // Short waits, so arm states are drained often too.
    if (!depth.Take(&image, 0.01)) continue;
    if (!feed.ready()) {  // Nothing to place the frame with yet.
      if (++unplaced == 30) {
        Log("30 depth frames came before any camera info and arm state: "
            "waiting for them");
      }
      continue;
    }
    // Fold a frame only once its arm state is final (FrameFeed::Decide): a
    // state stamped at or after it has come and the nearest is within the
    // tolerance. The simulator stamps a frame with the state it rendered,
    // which comes on another topic and may arrive just after the frame:
    // wait for it (up to 0.1 s). A frame whose own state never came (the
    // state reader matched after the depth reader, or the state was lost)
    // is not folded, so lockstep replay, which has every state, places
    // each frame it folds with the same state as here.
    try {
      const std::int64_t stamp = services::FromTimeMsg(image.header().stamp());
      const double until = services::MonotonicSeconds() + 0.1;
      auto decision = feed.Decide(stamp);
      while (decision == perception_service::FrameFeed::Decision::kWait &&
             services::MonotonicSeconds() < until &&
             !services::StopRequested()) {
        take_states(0.005);
        decision = feed.Decide(stamp);
      }
      using Decision = perception_service::FrameFeed::Decision;
      if (decision != Decision::kFold) {
        ++without_state;
        Log("dropped a depth frame stamped " + std::to_string(stamp) +
            " ns, not folded: " +
            (decision == Decision::kDropNoColor
                 ? std::string("its colour image never came (a later one did)")
             : decision == Decision::kWait
                 ? std::string("no arm state stamped at or after it, or no "
                               "colour image of its stamp, within 0.1 s")
                 : "no arm state within " +
                       std::to_string(
                           perception_service::FrameFeed::kStateToleranceNs /
                           1'000'000) +
                       " ms of its stamp (its own never came)"));
        continue;
      }
    } catch (const services::CodecError&) {
      // A bad stamp: OnDepth below refuses the frame.
    }
    try {
      const double t_fold = services::MonotonicSeconds();
      feed.OnDepth(image);
      fold_s += services::MonotonicSeconds() - t_fold;
      // A delta for every frame, empty when nothing changed, so that the
      // planner knows the camera has looked from where the arm now is.
      // Cumulative since the last snapshot: the topic keeps the newest
      // sample only, so a delta must not depend on the one before.
      if (fused) {
#if TENDRIL_HAVE_FUSION
        const double t_pub = services::MonotonicSeconds();
        fused->PublishDelta(stamp_now(), feed.frames());
        publish_s += services::MonotonicSeconds() - t_pub;
#endif
      } else {
        ++version;
        publish(services::ToDeltaMsg(published, plugin->mesh(),
                                     plugin->observations(), published_version,
                                     version));
      }
    } catch (const std::exception& e) {
      ++dropped;
      Log(std::string("dropped a depth frame: ") + e.what());
    }
    if (!fused && services::MonotonicSeconds() >= next_snapshot) {
      next_snapshot += snapshot_period;
      ++version;
      publish(services::ToSnapshotMsg(plugin->mesh(), plugin->observations(),
                                      version));
      published = plugin->mesh();
      published_version = version;
    }
  }
  Log("stopping after " + std::to_string(feed.frames()) + " frames (" +
      std::to_string(dropped) + " dropped, " + std::to_string(without_state) +
      " not folded for want of their arm state or colour image); " +
      std::to_string(fold_s) + " s folding frames, " +
      std::to_string(publish_s) + " s publishing");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  services::SetLogProgram("tendril-perception");
  std::string scene_path, plugin_name = "model";
  double snapshot_period = 2.0, octomap_period = 0.25;
  bool list_plugins = false;
  services::NodeArgs node_args;
  services::ArgParser args("tendril-perception", kUsage);
  args.Text("--scene", &scene_path);
  args.Text("--plugin", &plugin_name);
  args.Number("--snapshot-period", &snapshot_period, 0.01, 3600.0);
  args.Number("--octomap-period", &octomap_period, 0.01, 3600.0);
  args.Flag("--list-plugins", &list_plugins);
  node_args.AddTo(&args);
  if (auto code = args.ParseOrExitCode(argc, argv)) return *code;
  if (list_plugins) {
    for (const auto& n : perception::PerceptionPluginRegistry::Names()) {
      std::printf("%s\n", n.c_str());
    }
    return 0;
  }
  if (scene_path.empty()) {
    Log("--scene is required (see --help)");
    return 2;
  }
  std::optional<planner::Scene> scene = services::LoadSceneOrLog(scene_path);
  if (!scene) return 2;
  std::unique_ptr<perception::PerceptionPlugin> plugin =
      perception::PerceptionPluginRegistry::Create(plugin_name);
  if (!plugin) {
    Log("no plugin named " + plugin_name + " (see --list-plugins)");
    return 2;
  }
  // Nothing is seen before the camera has looked.
  scene->target.mesh_W.visible.assign(scene->target.mesh_W.num_vertices(), 0);
  plugin->Reset(*scene);
  services::InstallStopSignals();
  try {
    return Run(*scene, plugin.get(), snapshot_period, octomap_period,
               node_args.options());
  } catch (const std::exception& e) {
    Log(e.what());
    return 1;
  }
}
