#pragma once

#include "tendril/model/triangle_mesh.h"

namespace tendril::perception {

/// How far a fused mesh's observed vertices lie from the true surface.
struct FusedMeshAccuracy {
  int observed = 0;       ///< Vertices counted (visible, and live if asked).
  int within = 0;         ///< Of those, within the tolerance of the true mesh.
  double median_m = 0.0;  ///< Median distance (0 when none).
  double p95_m = 0.0;     ///< 95th percentile distance (0 when none).
  /// within / observed (0 when nothing was counted).
  double fraction() const {
    return observed > 0 ? double(within) / observed : 0.0;
  }
};

/// The exact distance of every vertex of `fused` with visible[v] != 0 (an
/// observed vertex) to the nearest triangle of `truth`, summarised: the
/// issue-9 acceptance counts the observed vertices within `tolerance`
/// (3 mm). With `live_only` a vertex counts only when some triangle of
/// `fused` uses it (the plugin's merged mesh keeps dead vertices of edges
/// that no longer carry the surface; the planner's copy has none).
/// Distances beyond 5 cm are reported as 5 cm (they count as outside any
/// tolerance below that). Throws std::invalid_argument when `truth` has no
/// triangles, `fused.visible` does not match its vertices, or the
/// tolerance is not positive.
FusedMeshAccuracy MeasureFusedMeshAccuracy(const planner::TriangleMesh& fused,
                                           const planner::TriangleMesh& truth,
                                           double tolerance = 0.003,
                                           bool live_only = false);

}  // namespace tendril::perception
