#include "tendril/planner/explore_sampling.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace tendril::planner {

double ExploreFitShare(const ExploreYields& yields, double min_share) {
  const double fit = (yields.fit_feasible + 1.0) / (yields.fit_drawn + 2.0);
  const double best = (yields.best_feasible + 1.0) / (yields.best_drawn + 2.0);
  return std::clamp(fit / (fit + best), std::min(min_share, 0.5), 0.5);
}

Configuration PerturbSections(const Configuration& centre, int first, int last,
                              const StepSizes& step,
                              std::normal_distribution<double>* gauss,
                              std::mt19937_64* rng) {
  if (first < 0 || last < first || last >= static_cast<int>(centre.size())) {
    throw std::invalid_argument(
        "PerturbSections: sections " + std::to_string(first) + ".." +
        std::to_string(last) + " of a configuration of " +
        std::to_string(centre.size()));
  }
  Configuration q = centre;
  for (int i = first; i <= last; ++i) {
    SectionConfig& sec = q[i];
    sec.length += (*gauss)(*rng) * step.length;
    sec.curvature += (*gauss)(*rng) * step.curvature;
    sec.phi += (*gauss)(*rng) * 0.5 * step.phi;
  }
  return q;
}

}  // namespace tendril::planner
