#include "tendril/perception_service/fused_blocks.h"

#include <vector>

namespace tendril::perception_service {

services::MeshBlockData FusedBlock(const perception::FusionPerception& fusion,
                                   int id) {
  const perception::fusion::IncrementalMesher& mesher = fusion.mesher();
  const perception::fusion::MeshBlock& b = mesher.block(id);
  services::MeshBlockData d;
  d.block_id = static_cast<std::uint32_t>(id);
  d.vertices_W = b.vertices_W;
  d.observations = b.observations;
  for (std::uint32_t local : b.vertex_ids) {
    d.edge_ids.push_back(mesher.EdgeId(id, local));
  }
  for (const auto& t : b.triangles) d.triangles.emplace_back(t[0], t[1], t[2]);
  return d;
}

msg::MeshBlocks FusedDelta(const perception::FusionPerception& fusion,
                           std::uint64_t sequence_number) {
  std::vector<services::MeshBlockData> changed;
  for (int id : fusion.last_changed_blocks()) {
    changed.push_back(FusedBlock(fusion, id));
  }
  return services::ToMeshBlocksDelta(
      changed, static_cast<std::uint32_t>(fusion.mesher().num_blocks()),
      sequence_number);
}

}  // namespace tendril::perception_service
