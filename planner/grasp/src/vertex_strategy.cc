#include "tendril/planner/vertex_strategy.h"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>

namespace tendril::planner {

std::vector<int> CandidateOrder(VertexStrategy strategy, int m,
                                std::mt19937_64* rng) {
  std::vector<int> order(std::max(m, 0));
  std::iota(order.begin(), order.end(), 0);
  switch (strategy) {
    case VertexStrategy::kNearest:
      break;
    case VertexStrategy::kFarthest:
      std::reverse(order.begin(), order.end());
      break;
    case VertexStrategy::kRandom:
      if (rng == nullptr) {
        throw std::invalid_argument("CandidateOrder: kRandom needs an rng");
      }
      // Fisher–Yates with unbiased draws of our own: std::shuffle and the
      // standard distributions are implementation-defined, and a seed must
      // give the same plan with every standard library.
      for (int k = m - 1; k > 0; --k) {
        const std::uint64_t bound = static_cast<std::uint64_t>(k) + 1;
        const std::uint64_t limit = UINT64_MAX - UINT64_MAX % bound;
        std::uint64_t draw;
        do {
          draw = (*rng)();
        } while (draw >= limit);
        std::swap(order[k], order[draw % bound]);
      }
      break;
  }
  return order;
}

}  // namespace tendril::planner
