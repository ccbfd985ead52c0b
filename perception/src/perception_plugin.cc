#include "tendril/perception/perception_plugin.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#include "tendril/perception/model_perception.h"
#ifdef TENDRIL_HAVE_FUSION
#include "tendril/perception/fusion_perception.h"
#endif

namespace tendril::perception {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, PerceptionPluginRegistry::Factory> factories;
};

Registry& TheRegistry() {
  // The built-in plugins register themselves on first use.
  static Registry* registry = [] {
    auto* r = new Registry;
    r->factories["model"] = [] { return std::make_unique<ModelPerception>(); };
#ifdef TENDRIL_HAVE_FUSION
    r->factories["fusion"] = [] {
      return std::make_unique<FusionPerception>();
    };
#endif
    return r;
  }();
  return *registry;
}

}  // namespace

bool PerceptionPluginRegistry::Register(const std::string& name,
                                        Factory factory) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.factories.emplace(name, std::move(factory)).second;
}

std::unique_ptr<PerceptionPlugin> PerceptionPluginRegistry::Create(
    const std::string& name) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.factories.find(name);
  return it == r.factories.end() ? nullptr : it->second();
}

std::vector<std::string> PerceptionPluginRegistry::Names() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : r.factories) names.push_back(name);
  return names;
}

void ValidateFrame(const SensorFrame& f) {
  if (f.width <= 0 || f.height <= 0) {
    throw std::invalid_argument("frame size must be positive");
  }
  const size_t n = size_t(f.width) * size_t(f.height);
  if (f.depth.size() != n) {
    throw std::invalid_argument("depth has " + std::to_string(f.depth.size()) +
                                " pixels, the frame " + std::to_string(n));
  }
  if (!f.rgb.empty() && f.rgb.size() != 3 * n) {
    throw std::invalid_argument("colour image does not match the frame size");
  }
  if (!(f.fx > 0) || !(f.fy > 0) || !std::isfinite(f.cx) ||
      !std::isfinite(f.cy)) {
    throw std::invalid_argument("camera intrinsics are not usable");
  }
  if (!f.X_WC.matrix().allFinite()) {
    throw std::invalid_argument("camera pose is not finite");
  }
}

}  // namespace tendril::perception
