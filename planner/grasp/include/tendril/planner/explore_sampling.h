#pragma once

#include <cstdint>
#include <random>

#include "tendril/model/arm_model.h"
#include "tendril/model/step_sizes.h"

namespace tendril::planner {

/// Samples drawn, and those that gave a feasible configuration, for the
/// exploring phase's two sources: around the fits of the seen contour and
/// around the best node so far (docs/planner.md, "Explore for closure").
struct ExploreYields {
  std::int64_t fit_drawn = 0;
  std::int64_t fit_feasible = 0;
  std::int64_t best_drawn = 0;
  std::int64_t best_feasible = 0;
};

/// The share of the next samples to draw around the fits: the fits' yield
/// over the sum of both sources' yields, each counted with one feasible
/// and one infeasible sample assumed (so 0.5 before any sample), clamped
/// to [min_share, 0.5]. A fit deep in the clutter yields almost nothing,
/// and its samples go round the best node instead.
double ExploreFitShare(const ExploreYields& yields, double min_share);

/// `centre` with sections first..last (0-based, inclusive) moved and the
/// others kept: each moved length and curvature by a draw of `gauss` times
/// its step, φ by half a step times a draw, in section order (length,
/// curvature, φ), from `rng`. Throws std::invalid_argument when the range
/// is empty or outside centre.
Configuration PerturbSections(const Configuration& centre, int first, int last,
                              const StepSizes& step,
                              std::normal_distribution<double>* gauss,
                              std::mt19937_64* rng);

}  // namespace tendril::planner
