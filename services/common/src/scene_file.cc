#include "tendril/services/scene_file.h"

#include <exception>

#include "tendril/model/io/scene_loader.h"
#include "tendril/services/log.h"

namespace tendril::services {

std::optional<planner::Scene> LoadSceneOrLog(const std::string& path) {
  try {
    return planner::LoadScene(path);
  } catch (const std::exception& e) {
    Log(e.what());
    return std::nullopt;
  }
}

}  // namespace tendril::services
