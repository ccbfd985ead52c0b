#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "tendril/model/triangle_mesh.h"
#include "tendril/perception/fusion/tsdf_volume.h"

namespace tendril::perception::fusion {

/// The surface inside one TSDF block: the cubes whose lowest voxel lies in
/// the block. A vertex sits on a grid edge; its id is stable within the
/// block (the edge's lower voxel in the block's 9^3 neighbourhood and the
/// edge's direction), so a block that is remeshed keeps the ids of vertices
/// on the same edges. An empty block (no triangles) is a deleted one.
struct MeshBlock {
  int block_id = -1;
  std::vector<std::uint32_t> vertex_ids;      ///< Stable id per vertex.
  std::vector<Eigen::Vector3d> vertices_W;    ///< Positions in W.
  std::vector<std::array<int, 3>> triangles;  ///< Into vertices_W.
  /// Frames that observed each vertex: the smaller count of its edge's two
  /// voxels when both are kNearSurface (a measured surface), else 0 (the
  /// unseen frontier).
  std::vector<std::uint32_t> observations;
  bool empty() const { return triangles.empty(); }
};

/// Options of IncrementalMesher; every field has a default.
struct MesherOptions {
  /// On an edge between a seen voxel (empty or near a surface) and an unseen
  /// one, the unseen end's value for placing the vertex (the TSDF's -1
  /// elsewhere; only positions change, never which cubes hold surface).
  /// What lies beyond the seen voxel's centre is not known, so the vertex
  /// should sit next to it: with -9 an empty voxel's (+1) vertex lies a
  /// tenth of the edge from its centre; with -1 it lay half-way, so the
  /// unseen frontier claimed up to half a voxel (2 mm) of unobserved space
  /// as free. <= -1; -1 gives the plain TSDF crossing.
  float frontier_unseen_value = -9.0f;
  /// A vertex counts as measured (observation count > 0, "observed" for
  /// the planner) only when both voxels of its edge are near a surface and
  /// carry at least this accumulated weight: a single sample at the
  /// incidence weight's floor (0.2, a grazing ray), or from a pixel wider
  /// than the voxel (its weight scaled down), is not a measurement to lay a
  /// contact on (docs/perception.md, "Wide pixels at grazing angles").
  /// >= 0; 0: any near-surface pair.
  float min_measured_weight = 0.25f;
};

/// Marching cubes over a TsdfVolume, run on changed blocks only. Each cube is
/// split into six tetrahedra along its main diagonal (the Kuhn split, the
/// same in every cube), which needs no case table, has no ambiguous cases
/// and gives a watertight surface; vertices lie on the cube's 3 axis edges,
/// 3 face diagonals and its body diagonal. Triangles face the free side.
class IncrementalMesher {
 public:
  /// Meshes every block of `volume` (which must outlive the mesher). Throws
  /// std::invalid_argument when options.frontier_unseen_value > -1 or is
  /// not finite, or min_measured_weight is negative or not finite.
  explicit IncrementalMesher(const TsdfVolume& volume,
                             const MesherOptions& options = {});

  /// Remeshes the blocks whose voxels changed (ids from
  /// TsdfVolume::Integrate) and the blocks whose cubes read those voxels;
  /// returns the ids of the blocks whose mesh changed, ascending.
  std::vector<int> Update(const std::vector<int>& changed_blocks);

  /// The mesh of block `id` (empty when it holds no surface).
  const MeshBlock& block(int id) const { return blocks_[id]; }
  int num_blocks() const { return int(blocks_.size()); }
  /// The volume-wide id of vertex `local_id` (a MeshBlock::vertex_ids entry)
  /// of block `block_id`: its grid edge, the same in every block that holds
  /// the edge and stable for the volume's life (for welding blocks that
  /// travel apart, e.g. per-block DDS deltas).
  std::uint64_t EdgeId(int block_id, std::uint32_t local_id) const;

  /// The merged mesh in W, vertices welded across blocks. Vertex indices are
  /// stable for the mesher's life: a vertex is the surface's crossing of one
  /// grid edge, and its index is assigned when that edge first carries the
  /// surface. An edge that no longer does keeps its vertex (last position,
  /// counts kept) but no triangle uses it. `visible` is 1 for vertices on a
  /// measured surface (observations >= 1). Both only grow per vertex.
  /// The triangle list is assembled from the blocks on the first call after
  /// an Update that changed something (not thread-safe against Update).
  const planner::TriangleMesh& mesh() const;
  const std::vector<std::uint32_t>& observations() const {
    return observations_;
  }

 private:
  void MeshBlockAt(int id, MeshBlock* out) const;
  void Merge(const std::vector<int>& remeshed);
  // Merges block `id`; `known` (may be null) gives the global index of a
  // local vertex id, -1 where the edge index must be asked.
  void MergeBlock(int id, const int* known);
  // The global index of edge `key` (never 0), `next` when it is new.
  int FindOrAdd(std::uint64_t key, int next, bool* added);

  const TsdfVolume& volume_;
  MesherOptions options_;
  std::vector<MeshBlock> blocks_;
  // Per block, the volume's versions of the voxels its cubes read (its own
  // and its upper neighbours' faces) when it was last meshed: a dirty
  // block whose inputs did not change keeps its mesh without remeshing.
  std::vector<std::array<std::uint32_t, 8>> input_versions_;
  std::array<std::uint32_t, 8> InputVersions(int id) const;
  // Edge key -> global vertex index: open addressing, linear probing, keys
  // never removed (0: an empty slot; edge keys are >= 1).
  std::vector<std::uint64_t> index_keys_;
  std::vector<int> index_values_;
  std::size_t index_size_ = 0;
  std::vector<std::vector<Eigen::Vector3i>> block_triangles_;  // Global ids.
  std::vector<std::vector<int>> block_vertex_global_;  // Per block vertex.
  mutable planner::TriangleMesh mesh_;
  mutable bool triangles_stale_ = true;
  std::vector<std::uint32_t> observations_;
};

}  // namespace tendril::perception::fusion
