#include "tendril/planner/prepared_scene.h"

#include <future>
#include <optional>

namespace tendril::planner {

PreparedScene PrepareScene(const Scene& scene,
                           const PrepareSceneRequest& request) {
  const TriangleMesh* mesh = &scene.target.mesh_W;
  // Without flags the target is all visible, as PlanGrasp takes it; the
  // checker reads them too (contacts_on_visible_only).
  std::optional<Scene> visible;
  if (mesh->visible.size() != mesh->vertices.size()) {
    visible.emplace(scene);
    visible->target.mesh_W.SetAllVisible();
    mesh = &visible->target.mesh_W;
  }
  const Scene& s = visible ? *visible : scene;
  PreparedScene prepared;
  auto build_checker = [&s, &request] {
    return std::make_shared<const FeasibilityChecker>(s, request.feasibility);
  };
  if (!request.parallel) {
    prepared.checker = build_checker();
    prepared.cross_sections = std::make_shared<const CrossSectionMesh>(*mesh);
    prepared.normals = std::make_shared<const SurfaceNormals>(*mesh);
    return prepared;
  }
  // The three read the scene only; each builds its own structures.
  std::future<std::shared_ptr<const FeasibilityChecker>> checker =
      std::async(std::launch::async, build_checker);
  try {
    prepared.cross_sections = std::make_shared<const CrossSectionMesh>(*mesh);
    prepared.normals = std::make_shared<const SurfaceNormals>(*mesh);
  } catch (...) {
    checker.get();  // Its error first, as the serial order would give.
    throw;
  }
  prepared.checker = checker.get();
  return prepared;
}

bool SameFeasibilityOptions(const FeasibilityOptions& a,
                            const FeasibilityOptions& b) {
  return a.resolution == b.resolution && a.tip_zone_radii == b.tip_zone_radii &&
         a.tip_zone_fraction == b.tip_zone_fraction &&
         a.contact_piece_length == b.contact_piece_length &&
         a.contact_cluster_length == b.contact_cluster_length &&
         a.use_fcl_for_primitives == b.use_fcl_for_primitives &&
         a.contacts_on_visible_only == b.contacts_on_visible_only;
}

}  // namespace tendril::planner
