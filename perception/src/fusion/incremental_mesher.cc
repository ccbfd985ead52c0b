#include "tendril/perception/fusion/incremental_mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace tendril::perception::fusion {
namespace {

constexpr int B = TsdfVolume::kBlock;
constexpr int kSide = B + 1;  // Lower edge ends of a block's cubes: 0..8.
constexpr int kLocalIds = kSide * kSide * kSide * 7;

// The six tetrahedra of the Kuhn split: corner c has offset
// (c & 1, c >> 1 & 1, c >> 2 & 1); each tetrahedron walks 0 -> 7 adding one
// axis at a time, so any two of its corners are nested (one's bits hold the
// other's) and every edge goes from a corner to a superset corner.
constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                             {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

Eigen::Vector3i Offset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

// Index of a point of a block's 9^3 neighbourhood.
int Cell(const Eigen::Vector3i& l) {
  return (l.z() * kSide + l.y()) * kSide + l.x();
}

}  // namespace

IncrementalMesher::IncrementalMesher(const TsdfVolume& volume,
                                     const MesherOptions& options)
    : volume_(volume), options_(options), blocks_(size_t(volume.num_blocks())) {
  if (!std::isfinite(options.frontier_unseen_value) ||
      options.frontier_unseen_value > -1.0f) {
    throw std::invalid_argument(
        "mesher: frontier_unseen_value must be finite and <= -1");
  }
  if (!(options.min_measured_weight >= 0.0f) ||
      !std::isfinite(options.min_measured_weight)) {
    throw std::invalid_argument(
        "mesher: min_measured_weight must be finite and >= 0");
  }
  input_versions_.resize(blocks_.size());
  for (int id = 0; id < volume.num_blocks(); ++id) {
    blocks_[id].block_id = id;
    MeshBlockAt(id, &blocks_[id]);
    input_versions_[id] = InputVersions(id);
  }
  block_triangles_.resize(blocks_.size());
  block_vertex_global_.resize(blocks_.size());
  std::vector<int> all(blocks_.size());
  for (size_t id = 0; id < all.size(); ++id) all[id] = int(id);
  Merge(all);
}

void IncrementalMesher::MeshBlockAt(int id, MeshBlock* out) const {
  out->block_id = id;
  out->vertex_ids.clear();
  out->vertices_W.clear();
  out->triangles.clear();
  out->observations.clear();
  const Eigen::Vector3i dims = volume_.dims();
  const Eigen::Vector3i g0 = B * volume_.BlockCoords(id);
  thread_local std::vector<int> slot_storage(kLocalIds, -1);
  std::vector<int>& slot = slot_storage;
  thread_local std::vector<int> used_storage;
  std::vector<int>& used = used_storage;
  used.clear();
  // The values, states and observation counts of the block's cubes'
  // corners: its voxels and the first layer of the blocks above it (outside
  // the grid: the border's +1, kOutside).
  constexpr int kCells = kSide * kSide * kSide;
  thread_local std::vector<float> value_storage(kCells);
  thread_local std::vector<VoxelState> state_storage(kCells);
  thread_local std::vector<std::uint16_t> obs_storage(kCells);
  thread_local std::vector<float> weight_storage(kCells);
  float* weight = weight_storage.data();
  float* value = value_storage.data();
  VoxelState* state = state_storage.data();
  std::uint16_t* obs = obs_storage.data();
  const Eigen::Vector3i b0 = volume_.BlockCoords(id);
  bool any_inside = false, any_outside = false;
  for (int z = 0; z < kSide; ++z) {
    for (int y = 0; y < kSide; ++y) {
      for (int x = 0; x < kSide; ++x) {
        const int cell = Cell({x, y, z});
        const Eigen::Vector3i g = g0 + Eigen::Vector3i(x, y, z);
        if (!(g.array() < dims.array()).all()) {
          value[cell] = 1.0f;
          state[cell] = VoxelState::kOutside;
          obs[cell] = 0;
          weight[cell] = 0.0f;
          any_outside = true;
          continue;
        }
        const TsdfVolume::Block& blk = volume_.block(
            volume_.BlockId(b0.x() + x / B, b0.y() + y / B, b0.z() + z / B));
        const TsdfVoxel& v = blk[((z % B) * B + (y % B)) * B + (x % B)];
        // As TsdfVolume::Value.
        const float f = v.state == VoxelState::kUnseen    ? -1.0f
                        : v.state == VoxelState::kOutside ? 1.0f
                                                          : v.sdf;
        value[cell] = f;
        state[cell] = v.state;
        obs[cell] = v.observations;
        weight[cell] = v.weight;
        (f < 0 ? any_inside : any_outside) = true;
      }
    }
  }
  // No sign change among the corners: no cube holds surface.
  if (!any_inside || !any_outside) return;
  // The vertex on the edge from corner ci to its superset corner cj of the
  // cube whose lowest voxel is g (local l).
  auto vertex = [&](const Eigen::Vector3i& g, const Eigen::Vector3i& l, int ci,
                    int cj, const float* f) {
    const Eigen::Vector3i a = l + Offset(ci);
    const int code = ci ^ cj;
    const int local = ((a.z() * kSide + a.y()) * kSide + a.x()) * 7 + code - 1;
    if (slot[local] >= 0) return slot[local];
    const Eigen::Vector3i ga = g + Offset(ci);
    const Eigen::Vector3i gb = g + Offset(cj);
    const Eigen::Vector3d pa = volume_.Center(ga.x(), ga.y(), ga.z());
    const Eigen::Vector3d pb = volume_.Center(gb.x(), gb.y(), gb.z());
    const int ca = Cell(a), cb = Cell(l + Offset(cj));
    const VoxelState sa = state[ca], sb = state[cb];
    // A frontier edge (seen to unseen; not the region's border): the vertex
    // goes next to the seen voxel (MesherOptions::frontier_unseen_value).
    double fa = f[ci], fb = f[cj];
    auto seen = [](VoxelState s) {
      return s == VoxelState::kEmpty || s == VoxelState::kNearSurface;
    };
    if (sa == VoxelState::kUnseen && seen(sb)) {
      fa = options_.frontier_unseen_value;
    } else if (sb == VoxelState::kUnseen && seen(sa)) {
      fb = options_.frontier_unseen_value;
    }
    const double t = fa / (fa - fb);
    const bool measured =
        sa == VoxelState::kNearSurface && sb == VoxelState::kNearSurface &&
        std::min(weight[ca], weight[cb]) >= options_.min_measured_weight;
    slot[local] = int(out->vertices_W.size());
    used.push_back(local);
    out->vertex_ids.push_back(std::uint32_t(local));
    out->vertices_W.push_back(pa + t * (pb - pa));
    out->observations.push_back(measured ? std::min(obs[ca], obs[cb]) : 0);
    return slot[local];
  };
  float f[8];
  Eigen::Vector3d p[8];
  for (int lz = 0; lz < B; ++lz) {
    for (int ly = 0; ly < B; ++ly) {
      for (int lx = 0; lx < B; ++lx) {
        const Eigen::Vector3i l(lx, ly, lz);
        const Eigen::Vector3i g = g0 + l;
        if (g.x() + 1 >= dims.x() || g.y() + 1 >= dims.y() ||
            g.z() + 1 >= dims.z()) {
          continue;
        }
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          f[c] = value[Cell(l + Offset(c))];
          inside += f[c] < 0;
        }
        if (inside == 0 || inside == 8) continue;
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3i gc = g + Offset(c);
          p[c] = volume_.Center(gc.x(), gc.y(), gc.z());
        }
        for (const auto& tet : kTets) {
          int in[4], outc[4], ni = 0, no = 0;
          for (int c : tet) (f[c] < 0 ? in[ni++] : outc[no++]) = c;
          if (ni == 0 || no == 0) continue;
          auto edge = [&](int x, int y) {
            return x < y ? vertex(g, l, x, y, f) : vertex(g, l, y, x, f);
          };
          Eigen::Vector3d dir = Eigen::Vector3d::Zero();
          for (int k = 0; k < no; ++k) dir += p[outc[k]] / no;
          for (int k = 0; k < ni; ++k) dir -= p[in[k]] / ni;
          auto emit = [&](int a, int b, int c) {
            const Eigen::Vector3d n =
                (out->vertices_W[b] - out->vertices_W[a])
                    .cross(out->vertices_W[c] - out->vertices_W[a]);
            if (n.dot(dir) < 0) std::swap(b, c);
            out->triangles.push_back({a, b, c});
          };
          if (ni == 1 || no == 1) {
            const int lone = ni == 1 ? in[0] : outc[0];
            const int* others = ni == 1 ? outc : in;
            emit(edge(lone, others[0]), edge(lone, others[1]),
                 edge(lone, others[2]));
          } else {  // Two in, two out: a quad.
            const int a = edge(in[0], outc[0]), b = edge(in[0], outc[1]);
            const int c = edge(in[1], outc[1]), d = edge(in[1], outc[0]);
            emit(a, b, c);
            emit(a, c, d);
          }
        }
      }
    }
  }
  for (int local : used) slot[local] = -1;
}

std::array<std::uint32_t, 8> IncrementalMesher::InputVersions(int id) const {
  std::array<std::uint32_t, 8> v{};
  const Eigen::Vector3i b = volume_.BlockCoords(id);
  const Eigen::Vector3i bd = volume_.block_dims();
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3i n = b + Offset(c);
    if ((n.array() >= bd.array()).any()) continue;  // Beyond: constant +1.
    v[c] = volume_.version(volume_.BlockId(n.x(), n.y(), n.z()), c);
  }
  return v;
}

std::vector<int> IncrementalMesher::Update(
    const std::vector<int>& changed_blocks) {
  // A voxel is read by the cubes of its block and of the blocks below it.
  std::vector<int> dirty;
  const Eigen::Vector3i bd = volume_.block_dims();
  for (int id : changed_blocks) {
    const Eigen::Vector3i b = volume_.BlockCoords(id);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3i n = b - Offset(c);
      if ((n.array() < 0).any() || (n.array() >= bd.array()).any()) continue;
      dirty.push_back(volume_.BlockId(n.x(), n.y(), n.z()));
    }
  }
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::vector<int> remeshed;
  MeshBlock fresh;
  for (int id : dirty) {
    // Unchanged inputs would give the mesh it has.
    const std::array<std::uint32_t, 8> versions = InputVersions(id);
    if (versions == input_versions_[id]) continue;
    input_versions_[id] = versions;
    MeshBlockAt(id, &fresh);
    MeshBlock& old = blocks_[id];
    if (fresh.vertex_ids != old.vertex_ids ||
        fresh.triangles != old.triangles ||
        fresh.observations != old.observations ||
        fresh.vertices_W != old.vertices_W) {
      // The global indices of the block's old vertices, by local id: the
      // same local id is the same grid edge, so the same global vertex.
      thread_local std::vector<int> known(kLocalIds, -1);
      const std::vector<int>& old_global = block_vertex_global_[id];
      for (size_t v = 0; v < old.vertex_ids.size(); ++v) {
        known[old.vertex_ids[v]] = old_global[v];
      }
      std::swap(old, fresh);
      MergeBlock(id, known.data());
      for (std::uint32_t local : fresh.vertex_ids) known[local] = -1;
      remeshed.push_back(id);
    }
  }
  return remeshed;
}

std::uint64_t IncrementalMesher::EdgeId(int block_id,
                                        std::uint32_t local_id) const {
  const Eigen::Vector3i dims = volume_.dims();
  const Eigen::Vector3i g0 = B * volume_.BlockCoords(block_id);
  const int code = int(local_id % 7) + 1;
  const int cell = int(local_id / 7);
  const Eigen::Vector3i g =
      g0 + Eigen::Vector3i(cell % kSide, (cell / kSide) % kSide,
                           cell / (kSide * kSide));
  return ((std::uint64_t(g.z()) * dims.y() + g.y()) * dims.x() + g.x()) * 8 +
         code;
}

int IncrementalMesher::FindOrAdd(std::uint64_t key, int next, bool* added) {
  if (2 * (index_size_ + 1) > index_keys_.size()) {
    // Grow to keep the load at most one half.
    std::vector<std::uint64_t> keys(
        std::max<std::size_t>(1024, 2 * index_keys_.size()), 0);
    std::vector<int> values(keys.size(), 0);
    const std::size_t mask = keys.size() - 1;
    for (std::size_t i = 0; i < index_keys_.size(); ++i) {
      if (index_keys_[i] == 0) continue;
      std::size_t h = (index_keys_[i] * 0x9E3779B97F4A7C15ull) >> 20 & mask;
      while (keys[h] != 0) h = (h + 1) & mask;
      keys[h] = index_keys_[i];
      values[h] = index_values_[i];
    }
    index_keys_.swap(keys);
    index_values_.swap(values);
  }
  const std::size_t mask = index_keys_.size() - 1;
  std::size_t h = (key * 0x9E3779B97F4A7C15ull) >> 20 & mask;
  while (true) {
    if (index_keys_[h] == key) {
      *added = false;
      return index_values_[h];
    }
    if (index_keys_[h] == 0) break;
    h = (h + 1) & mask;
  }
  index_keys_[h] = key;
  index_values_[h] = next;
  ++index_size_;
  *added = true;
  return next;
}

void IncrementalMesher::Merge(const std::vector<int>& remeshed) {
  for (int id : remeshed) MergeBlock(id, nullptr);
}

void IncrementalMesher::MergeBlock(int id, const int* known) {
  const MeshBlock& block = blocks_[id];
  std::vector<int>& index = block_vertex_global_[id];
  index.resize(block.vertices_W.size());
  for (size_t v = 0; v < block.vertices_W.size(); ++v) {
    int gi = known != nullptr ? known[block.vertex_ids[v]] : -1;
    if (gi < 0) {
      const std::uint64_t key = EdgeId(id, block.vertex_ids[v]);
      bool added = false;
      gi = FindOrAdd(key, int(mesh_.vertices.size()), &added);
      if (added) {
        mesh_.vertices.push_back(block.vertices_W[v]);
        mesh_.visible.push_back(0);
        observations_.push_back(0);
      }
    }
    index[v] = gi;
    mesh_.vertices[gi] = block.vertices_W[v];
    observations_[gi] = block.observations[v];
    mesh_.visible[gi] = block.observations[v] > 0;
  }
  std::vector<Eigen::Vector3i>& tris = block_triangles_[id];
  tris.clear();
  for (const auto& t : block.triangles) {
    tris.emplace_back(index[t[0]], index[t[1]], index[t[2]]);
  }
  triangles_stale_ = true;
}

const planner::TriangleMesh& IncrementalMesher::mesh() const {
  if (triangles_stale_) {
    size_t total = 0;
    for (const auto& tris : block_triangles_) total += tris.size();
    mesh_.triangles.clear();
    mesh_.triangles.reserve(total);
    for (const auto& tris : block_triangles_) {
      mesh_.triangles.insert(mesh_.triangles.end(), tris.begin(), tris.end());
    }
    triangles_stale_ = false;
  }
  return mesh_;
}

}  // namespace tendril::perception::fusion
