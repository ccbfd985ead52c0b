#include "tendril/model/vertex_strategy.h"

namespace tendril::planner {

const char* VertexStrategyName(VertexStrategy strategy) {
  switch (strategy) {
    case VertexStrategy::kFarthest:
      return "farthest";
    case VertexStrategy::kNearest:
      return "nearest";
    case VertexStrategy::kRandom:
      return "random";
  }
  return "unknown";
}

std::optional<VertexStrategy> ParseVertexStrategy(const std::string& name) {
  if (name == "farthest") return VertexStrategy::kFarthest;
  if (name == "nearest") return VertexStrategy::kNearest;
  if (name == "random") return VertexStrategy::kRandom;
  return std::nullopt;
}

}  // namespace tendril::planner
