#pragma once

#include <string>
#include <vector>

#include "tendril/model/arm_model.h"
#include "tendril/model/step_sizes.h"

namespace tendril::planner {

/// Wraps an angle into (−π, π].
double WrapAngle(double a);

/// True when every section of C is within its limits (and κ s < 2π).
///
/// When `why` is given and C is outside, it receives a sentence naming the
/// first offending section (1-based) and variable.
bool WithinLimits(const ArmModel& arm, const Configuration& C,
                  std::string* why = nullptr);

/// The configuration nearest to C inside the limits (each variable clamped;
/// κ then reduced so that κ s < 2π).
Configuration Clamp(const ArmModel& arm, const Configuration& C);

/// The straight line in configuration space: (1−u)·A + u·B, u ∈ [0, 1].
///
/// φ is interpolated along the shorter way round. Throws
/// std::invalid_argument when A and B differ in size.
Configuration Interpolate(const Configuration& A, const Configuration& B,
                          double u);

/// l(A, B) = Σ_i |p_i(B) − p_i(A)|, the paper's path metric.
double ConfigurationDistance(const ArmModel& arm, const Configuration& A,
                             const Configuration& B);

/// The largest change of any variable from A to B in step units (φ the
/// shorter way round): 1 means "one knot apart". Throws
/// std::invalid_argument when A and B differ in size.
double StepDistance(const Configuration& A, const Configuration& B,
                    const StepSizes& step);

/// StepDistance(A, B, step) when that is below `bound`; otherwise some value
/// ≥ bound, returned as soon as one variable reaches it (a nearest-neighbour
/// search skips most of each far candidate). A and B must have equal sizes
/// (unchecked: it is the inner loop of such searches).
double StepDistanceBelow(const Configuration& A, const Configuration& B,
                         const StepSizes& step, double bound);

/// The sum of ConfigurationDistance over successive configurations.
double PathLength(const ArmModel& arm, const std::vector<Configuration>& path);

}  // namespace tendril::planner
