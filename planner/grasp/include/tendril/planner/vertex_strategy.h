#pragma once

#include <random>
#include <vector>

#include "tendril/model/vertex_strategy.h"

namespace tendril::planner {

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
