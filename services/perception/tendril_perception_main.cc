// tendril-perception: a plugin host. Takes the tip camera's depth frames,
// its camera info and the arm state, hands each frame (with the camera pose
// from the arm state of the same stamp) to a perception plugin found by
// name, and publishes the partial mesh of the target: a snapshot now and
// then (so late joiners catch up) and deltas in between.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <string>

#include "sensor_msgs/msg/CameraInfoPubSubTypes.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"
#include "tendril/model/io/scene_loader.h"
#include "tendril/model/kinematics.h"
#include "tendril/msg/ArmPubSubTypes.h"
#include "tendril/msg/PartialMeshPubSubTypes.h"
#include "tendril/perception/perception_plugin.h"
#include "tendril/services/codec.h"
#include "tendril/services/node.h"
#include "tendril/services/topics.h"

namespace {

using namespace tendril;

constexpr const char* kUsage =
    R"(usage: tendril-perception --scene SCENE [options]

Fuses rt/tendril/tip_camera/depth (+ camera_info) and rt/tendril/arm/state
into the target's partial mesh on rt/tendril/perception/mesh.

options:
  --scene FILE          the scene (arm, and the target for model plugins)
  --plugin NAME         perception plugin (default model); --list-plugins
  --snapshot-period S   publish a whole snapshot every S seconds (2)
  --local               keep DDS traffic on this machine
  --domain N            DDS domain id
  -h, --help
)";

void Log(const std::string& text) {
  std::fprintf(stderr, "tendril-perception: %s\n", text.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path, plugin_name = "model";
  double snapshot_period = 2.0;
  services::NodeOptions node_options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--list-plugins") {
      for (const auto& n : perception::PerceptionPluginRegistry::Names()) {
        std::printf("%s\n", n.c_str());
      }
      return 0;
    } else if (a == "--scene" && i + 1 < argc) {
      scene_path = argv[++i];
    } else if (a == "--plugin" && i + 1 < argc) {
      plugin_name = argv[++i];
    } else if (a == "--snapshot-period" && i + 1 < argc) {
      snapshot_period = std::atof(argv[++i]);
      if (!(snapshot_period > 0)) return Log("bad --snapshot-period"), 2;
    } else if (std::string error; services::ParseNodeOption(
                   &i, argc, argv, &node_options, &error)) {
      if (!error.empty()) return Log(error), 2;
    } else {
      Log("unknown argument " + a + " (see --help)");
      return 2;
    }
  }
  if (scene_path.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  planner::Scene scene;
  try {
    scene = planner::LoadScene(scene_path);
  } catch (const std::exception& e) {
    Log(e.what());
    return 2;
  }
  std::unique_ptr<perception::PerceptionPlugin> plugin =
      perception::PerceptionPluginRegistry::Create(plugin_name);
  if (!plugin) {
    Log("no plugin named " + plugin_name + " (see --list-plugins)");
    return 2;
  }
  // Nothing is seen before the camera has looked.
  scene.target.mesh_W.visible.assign(scene.target.mesh_W.num_vertices(), 0);
  plugin->Reset(scene);

  services::InstallStopSignals();
  try {
    services::Node node("tendril-perception", node_options);
    auto depth = node.MakeReader<sensor_msgs::msg::ImagePubSubType>(
        services::topics::kTipDepth, "sensor_reader");
    auto info = node.MakeReader<sensor_msgs::msg::CameraInfoPubSubType>(
        services::topics::kTipCameraInfo, "sensor_reader");
    auto states = node.MakeReader<msg::ArmStatePubSubType>(
        services::topics::kArmState, "sensor_reader");
    auto mesh_writer = node.MakeWriter<msg::PartialMeshPubSubType>(
        services::topics::kPartialMesh, "latched_writer");
    Log("plugin " + plugin_name + " on scene " + scene.name);

    struct PastState {
      std::int64_t stamp_ns;
      planner::Configuration C;
      double insertion;
    };
    std::deque<PastState> history;
    sensor_msgs::msg::CameraInfo camera;
    bool have_camera = false;
    // Stamped with the newest camera frame folded in (publish time before
    // any frame): a reader learns how fresh the view behind the mesh is.
    std::int64_t newest_frame_ns = 0;
    auto publish = [&mesh_writer, &newest_frame_ns](msg::PartialMesh m) {
      m.header().stamp(services::ToTimeMsg(
          newest_frame_ns > 0 ? newest_frame_ns : services::NowNanoseconds()));
      mesh_writer.Write(m);
    };
    std::uint64_t version = 1;
    planner::TriangleMesh published = plugin->mesh();  // Last snapshot.
    std::uint64_t published_version = version;
    publish(
        services::ToSnapshotMsg(published, plugin->observations(), version));
    double next_snapshot = services::MonotonicSeconds() + snapshot_period;
    long frames = 0, dropped = 0;
    while (!services::StopRequested()) {
      msg::ArmState st;
      while (states.Take(&st)) {
        try {
          if (!std::isfinite(st.insertion()) || st.insertion() < 0.0) {
            throw services::CodecError("insertion " +
                                       std::to_string(st.insertion()) +
                                       " is not a finite distance >= 0");
          }
          history.push_back({services::FromTimeMsg(st.header().stamp()),
                             services::FromMsg(st.measured(), scene.arm),
                             st.insertion()});
          if (history.size() > 400) history.pop_front();
        } catch (const services::CodecError& e) {
          Log(std::string("dropped an arm state: ") + e.what());
        }
      }
      sensor_msgs::msg::CameraInfo ci;
      while (info.Take(&ci)) {
        if (ci.k()[0] > 0 && ci.k()[4] > 0) {
          camera = ci;
          have_camera = true;
        } else {
          Log("dropped camera info with no focal length");
        }
      }
      sensor_msgs::msg::Image image;
      if (!depth.Take(&image, 0.05)) continue;
      if (!have_camera || history.empty()) continue;
      try {
        if (image.encoding() != "32FC1" || image.step() != 4 * image.width() ||
            image.data().size() != size_t(image.step()) * image.height()) {
          throw std::invalid_argument("depth is not a packed 32FC1 image");
        }
        const std::int64_t stamp =
            services::FromTimeMsg(image.header().stamp());
        auto best = history.begin();
        for (auto it = history.begin(); it != history.end(); ++it) {
          if (std::llabs(it->stamp_ns - stamp) <
              std::llabs(best->stamp_ns - stamp)) {
            best = it;
          }
        }
        perception::SensorFrame f;
        f.width = image.width();
        f.height = image.height();
        f.depth.resize(size_t(f.width) * f.height);
        std::memcpy(f.depth.data(), image.data().data(), 4 * f.depth.size());
        f.fx = camera.k()[0];
        f.fy = camera.k()[4];
        f.cx = camera.k()[2];
        f.cy = camera.k()[5];
        f.arm = best->C;
        f.X_WC = planner::ComputeFrames(
                     planner::InsertedArm(scene.arm, best->insertion), f.arm)
                     .X_WF.back();
        f.stamp_ns = stamp;
        ++frames;
        plugin->OnFrame(f);
        newest_frame_ns = std::max(newest_frame_ns, stamp);
        // A delta for every frame, empty when nothing changed, so that the
        // planner knows the camera has looked from where the arm now is.
        // Cumulative since the last snapshot: the topic keeps the newest
        // sample only, so a delta must not depend on the one before.
        ++version;
        publish(services::ToDeltaMsg(published, plugin->mesh(),
                                     plugin->observations(), published_version,
                                     version));
      } catch (const std::exception& e) {
        ++dropped;
        Log(std::string("dropped a depth frame: ") + e.what());
      }
      if (services::MonotonicSeconds() >= next_snapshot) {
        next_snapshot += snapshot_period;
        ++version;
        publish(services::ToSnapshotMsg(plugin->mesh(), plugin->observations(),
                                        version));
        published = plugin->mesh();
        published_version = version;
      }
    }
    Log("stopping after " + std::to_string(frames) + " frames (" +
        std::to_string(dropped) + " dropped)");
  } catch (const std::exception& e) {
    Log(e.what());
    return 1;
  }
  return 0;
}
