#pragma once

#include <memory>

#include "tendril/geometry/cross_section.h"
#include "tendril/geometry/feasibility_checker.h"
#include "tendril/geometry/surface_normals.h"
#include "tendril/model/scene.h"

namespace tendril::planner {

/// What PlanGrasp builds from a scene before it plans: the feasibility
/// checker (the target's and the obstacles' hierarchies), the target's
/// cross-section mesh and its surface normals.
///
/// Built once by PrepareScene, it may be handed to any number of plans of
/// that scene (GraspProblem::prepared), so none of them builds it again: at
/// 300k triangles the build costs about as much as a whole plan. Each member
/// is immutable and shared; a plan copies the checker (cheap: it shares the
/// hierarchies) and the cross-section mesh only when the target's
/// visibility changes under it. A null member is built by the plan.
///
/// The members must have been built from the scene they are handed with
/// (its target mesh, with visibility flags as PrepareScene sets them, and
/// its obstacles) and the checker with the plan's
/// PlannerOptions::feasibility. PlanGrasp checks what it cheaply can (vertex
/// counts, sections, options) and fails with a message otherwise; it cannot
/// tell two meshes of the same size apart.
struct PreparedScene {
  std::shared_ptr<const FeasibilityChecker> checker;
  std::shared_ptr<const CrossSectionMesh> cross_sections;
  std::shared_ptr<const SurfaceNormals> normals;
};

/// Options of PrepareScene; every field has a default.
struct PrepareSceneRequest {
  /// The checker's options: must be the plan's PlannerOptions::feasibility.
  FeasibilityOptions feasibility;
  /// Builds the checker on a second thread while the calling thread builds
  /// the cross-section mesh and the normals: the same objects, in about the
  /// time of the longest of them on a machine with a core to spare. (A plan
  /// builds what it is not handed on its own thread only.)
  bool parallel = true;
};

/// Builds every member of PreparedScene for `scene`. A target without
/// per-vertex visibility flags (their count differs from the vertices') is
/// taken as all visible, as PlanGrasp takes it.
///
/// Throws std::invalid_argument as FeasibilityChecker, CrossSectionMesh and
/// SurfaceNormals throw on a malformed scene (with `parallel`, the
/// checker's error when both fail).
PreparedScene PrepareScene(const Scene& scene,
                           const PrepareSceneRequest& request = {});

/// True when two FeasibilityOptions are equal field for field.
bool SameFeasibilityOptions(const FeasibilityOptions& a,
                            const FeasibilityOptions& b);

}  // namespace tendril::planner
