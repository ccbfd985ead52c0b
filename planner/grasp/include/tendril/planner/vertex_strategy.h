#pragma once

#include <optional>
#include <random>
#include <string>
#include <vector>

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

/// The order in which to try the candidates 0 … m−1 (0 = v_1, the nearest).
///
/// Farthest tries m−1 down to 0 and nearest 0 up to m−1, so the first
/// reachable vertex tried is the farthest (resp. nearest) reachable one.
/// Random draws uniformly among the candidates not yet tried, i.e. a uniform
/// random permutation from `rng`, so the first reachable one found is a
/// uniformly random reachable vertex. rng is used only by kRandom and must
/// then be non-null (std::invalid_argument otherwise).
std::vector<int> CandidateOrder(VertexStrategy strategy, int m,
                                std::mt19937_64* rng);

}  // namespace tendril::planner
