#pragma once

namespace tendril::planner {

/// The largest change of one section's length, curvature and direction in
/// one move (scene `planner.step`): Algorithm 2's steps and Algorithm 3's
/// repair steps. Every field has a default; all must be > 0.
struct StepSizes {
  double length = 0.005;    ///< Largest |Δs|, metres.
  double curvature = 0.25;  ///< Largest |Δκ|, 1/metres.
  double phi = 0.05;        ///< Largest |Δφ|, radians.
};

}  // namespace tendril::planner
