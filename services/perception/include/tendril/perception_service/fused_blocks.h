#pragma once

#include <cstdint>

#include "tendril/msg/MeshBlocks.h"
#include "tendril/perception/fusion_perception.h"
#include "tendril/services/mesh_blocks.h"

namespace tendril::perception_service {

/// Block `id` of the fusion plugin's mesh as it travels on
/// rt/tendril/perception/mesh_blocks: its vertices with their volume-wide
/// edge ids and observation counts, and its triangles.
services::MeshBlockData FusedBlock(const perception::FusionPerception& fusion,
                                   int id);

/// The delta of the frame the fusion plugin folded last: the blocks it
/// changed (an empty one deletes), unstamped. tendril-perception publishes
/// it after each frame; lockstep replay applies it as the live planner did.
msg::MeshBlocks FusedDelta(const perception::FusionPerception& fusion,
                           std::uint64_t sequence_number);

}  // namespace tendril::perception_service
