#pragma once

#include <optional>
#include <string>

namespace tendril::planner {

/// How Algorithm 2 chooses the target vertex among v_1 … v_m (paper §III.B).
enum class VertexStrategy {
  kFarthest,  ///< (1) the farthest visible, reachable vertex.
  kNearest,   ///< (2) the nearest visible, reachable vertex.
  kRandom,    ///< (3) a random reachable vertex between v_1 and v_m.
};

/// "farthest", "nearest" or "random".
const char* VertexStrategyName(VertexStrategy strategy);

/// The strategy named `name`, or nullopt for any other text.
std::optional<VertexStrategy> ParseVertexStrategy(const std::string& name);

}  // namespace tendril::planner
