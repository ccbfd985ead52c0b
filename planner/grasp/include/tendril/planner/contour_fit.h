#pragma once

#include <string>

#include "tendril/geometry/cross_section.h"
#include "tendril/model/arm_model.h"
#include "tendril/model/configuration.h"

namespace tendril::planner {

/// Options of FitArmToContour.
struct ContourFitRequest {
  /// The gap each section's surface should keep to the contour (metres):
  /// below d_contact, so the fitted sections touch.
  double gap = 0.002;
  /// No sample of a fitted arc comes closer to the contour, in the plane,
  /// than w_i + clearance (a guard: the 3-D check decides).
  double clearance = 0.001;
  /// The contour is resampled, and arcs are sampled, this finely (metres).
  double spacing = 0.004;
  /// Aim only at seen parts of the contour (both ends of a cut edge seen).
  bool seen_only = true;
  /// The first section laid along the contour (0-based): the sections
  /// before it keep their configuration, the polyline is a cut in this
  /// section's plane, and the planar chain starts at its base.
  int first_section = 0;
};

/// What FitArmToContour found.
struct ContourFitResult {
  /// The arm laid along the contour in the first fitted section's plane:
  /// that section's φ and every earlier section as in the current
  /// configuration, every later φ = 0 (one plane, one bending side);
  /// lengths and curvatures within the limits.
  Configuration C;
  /// The sections that end on the contour's offset (the others hold their
  /// current curvature and length, or the nearest the chain allows).
  int sections_on_contour = 0;
  /// Arc length of the contour the fitted sections follow (metres).
  double contour_followed = 0.0;
  std::string message;
};

/// Lays the arm along `polyline` (a cut of the target in the plane of
/// section request.first_section, section 1's P_1 by default, at C_current)
/// from that section's base: section by section, each arc
/// starts where the previous ends, tangent to it, and ends at the farthest
/// point ahead on the contour's offset by w_i + gap that it reaches within
/// its limits without coming closer than w_i + clearance to the contour in
/// the plane. Sections whose start is too far from the contour, or that
/// find nothing (seen) ahead, keep their current curvature and length.
///
/// A pure function of its inputs; a planar estimate that the caller checks
/// in 3-D. Throws std::invalid_argument when C_current does not match the
/// arm, the polyline has fewer than 2 vertices or first_section is not a
/// section of the arm.
ContourFitResult FitArmToContour(const ArmModel& arm,
                                 const Configuration& C_current,
                                 const CrossSectionPolyline& polyline,
                                 const ContourFitRequest& request = {});

}  // namespace tendril::planner
