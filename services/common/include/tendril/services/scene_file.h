#pragma once

#include <optional>
#include <string>

#include "tendril/model/scene.h"

namespace tendril::services {

/// Loads a scene file for a service: the scene, or nullopt after logging
/// the loader's reason (file, line, key), for main() to exit 2 with.
std::optional<planner::Scene> LoadSceneOrLog(const std::string& path);

}  // namespace tendril::services
