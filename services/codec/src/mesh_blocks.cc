#include "tendril/services/mesh_blocks.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tendril/services/codec.h"

namespace tendril::services {
namespace {

[[noreturn]] void Fail(const std::string& what) { throw CodecError(what); }

// A block message as MeshBlockData, every field checked.
MeshBlockData FromMsg(const msg::MeshBlock& m, std::uint32_t num_blocks) {
  const std::string where = "block " + std::to_string(m.block_id());
  if (m.block_id() >= num_blocks) {
    Fail(where + ": id out of range (the volume has " +
         std::to_string(num_blocks) + " blocks)");
  }
  const size_t nv = m.edge_ids().size();
  if (m.positions().size() != 3 * nv || m.observations().size() != nv) {
    Fail(where + ": " + std::to_string(nv) + " edge ids but " +
         std::to_string(m.positions().size()) + " position values and " +
         std::to_string(m.observations().size()) + " observation counts");
  }
  if (m.triangles().size() % 3 != 0) {
    Fail(where + ": " + std::to_string(m.triangles().size()) +
         " triangle indices, not a multiple of 3");
  }
  MeshBlockData b;
  b.block_id = m.block_id();
  b.edge_ids = m.edge_ids();
  b.observations = m.observations();
  std::vector<std::uint64_t> sorted = b.edge_ids;
  std::sort(sorted.begin(), sorted.end());
  const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
  if (twice != sorted.end()) {
    Fail(where + ": edge id " + std::to_string(*twice) + " twice");
  }
  b.vertices_W.reserve(nv);
  for (size_t k = 0; k < nv; ++k) {
    const Eigen::Vector3d p(m.positions()[3 * k], m.positions()[3 * k + 1],
                            m.positions()[3 * k + 2]);
    if (!p.allFinite()) {
      Fail(where + ": vertex " + std::to_string(k) +
           "'s position is not finite");
    }
    b.vertices_W.push_back(p);
  }
  b.triangles.reserve(m.triangles().size() / 3);
  for (size_t k = 0; k < m.triangles().size(); k += 3) {
    const std::uint32_t a = m.triangles()[k], c = m.triangles()[k + 1],
                        d = m.triangles()[k + 2];
    if (a >= nv || c >= nv || d >= nv) {
      Fail(where + ": triangle " + std::to_string(k / 3) +
           " indexes past its " + std::to_string(nv) + " vertices");
    }
    b.triangles.emplace_back(int(a), int(c), int(d));
  }
  return b;
}

std::uint64_t NumObserved(const MeshBlockData& b) {
  std::uint64_t n = 0;
  for (std::uint32_t c : b.observations) n += c > 0;
  return n;
}

}  // namespace

msg::MeshBlock ToMsg(const MeshBlockData& block) {
  msg::MeshBlock m;
  m.block_id(block.block_id);
  m.edge_ids(block.edge_ids);
  m.observations(block.observations);
  std::vector<float> positions;
  positions.reserve(3 * block.vertices_W.size());
  for (const Eigen::Vector3d& p : block.vertices_W) {
    positions.push_back(static_cast<float>(p.x()));
    positions.push_back(static_cast<float>(p.y()));
    positions.push_back(static_cast<float>(p.z()));
  }
  m.positions(std::move(positions));
  std::vector<std::uint32_t> triangles;
  triangles.reserve(3 * block.triangles.size());
  for (const Eigen::Vector3i& t : block.triangles) {
    for (int j = 0; j < 3; ++j) triangles.push_back(std::uint32_t(t[j]));
  }
  m.triangles(std::move(triangles));
  return m;
}

msg::MeshBlocks ToMeshBlocksDelta(const std::vector<MeshBlockData>& changed,
                                  std::uint32_t num_blocks,
                                  std::uint64_t sequence_number) {
  msg::MeshBlocks m;
  m.sequence_number(sequence_number);
  m.is_snapshot(false);
  m.part(0);
  m.parts(1);
  m.num_blocks(num_blocks);
  for (const MeshBlockData& b : changed) m.blocks().push_back(ToMsg(b));
  return m;
}

std::vector<msg::MeshBlocks> ToMeshBlocksSnapshot(
    const std::vector<MeshBlockData>& blocks, std::uint32_t num_blocks,
    std::uint64_t snapshot_id, std::uint64_t first_sequence,
    int max_vertices_per_part) {
  std::vector<msg::MeshBlocks> parts(1);
  int in_part = 0;
  for (const MeshBlockData& b : blocks) {
    if (b.triangles.empty()) continue;
    const int n = int(b.vertices_W.size());
    if (in_part > 0 && in_part + n > max_vertices_per_part) {
      parts.emplace_back();
      in_part = 0;
    }
    parts.back().blocks().push_back(ToMsg(b));
    in_part += n;
  }
  for (size_t k = 0; k < parts.size(); ++k) {
    parts[k].sequence_number(first_sequence + k);
    parts[k].is_snapshot(true);
    parts[k].snapshot_id(snapshot_id);
    parts[k].part(std::uint32_t(k));
    parts[k].parts(std::uint32_t(parts.size()));
    parts[k].num_blocks(num_blocks);
  }
  return parts;
}

bool MeshBlockAssembler::Apply(const msg::MeshBlocks& m) {
  if (m.parts() == 0 || m.part() >= m.parts()) {
    Fail("part " + std::to_string(m.part()) + " of " +
         std::to_string(m.parts()) + " parts");
  }
  std::vector<MeshBlockData> incoming;
  incoming.reserve(m.blocks().size());
  for (const msg::MeshBlock& b : m.blocks()) {
    incoming.push_back(FromMsg(b, m.num_blocks()));
  }
  const bool restart = any_ && m.sequence_number() <= newest_sequence_;
  if (restart && !m.is_snapshot()) return false;  // Old or duplicate delta.
  if (restart) {
    // The publisher started over (a restarted perception service).
    *this = MeshBlockAssembler{};
  }
  if (any_ && m.sequence_number() > newest_sequence_ + 1) {
    lost_ += m.sequence_number() - newest_sequence_ - 1;
    loss_sequence_ = m.sequence_number();
    consistent_ = false;
  }
  any_ = true;
  newest_sequence_ = m.sequence_number();
  if (m.is_snapshot() && (!collecting_ || m.snapshot_id() != snapshot_id_ ||
                          parts_seen_.size() != m.parts())) {
    collecting_ = true;
    snapshot_id_ = m.snapshot_id();
    parts_seen_.assign(m.parts(), false);
    snapshot_blocks_.clear();
    snapshot_first_sequence_ = m.sequence_number();
  }
  for (MeshBlockData& b : incoming) {
    const std::uint32_t id = b.block_id;
    // While a snapshot is collected, blocks a delta brings are as current
    // as its parts: the completion keeps them too.
    if (m.is_snapshot() || collecting_) snapshot_blocks_.push_back(id);
    auto it = blocks_.find(id);
    if (it != blocks_.end()) {
      num_observed_ -= NumObserved(it->second);
      blocks_.erase(it);
    }
    if (!b.triangles.empty()) {
      num_observed_ += NumObserved(b);
      blocks_.emplace(id, std::move(b));
    }
    ++version_;
    stale_ = true;
  }
  if (m.is_snapshot()) {
    parts_seen_[m.part()] = true;
    if (std::all_of(parts_seen_.begin(), parts_seen_.end(),
                    [](bool seen) { return seen; })) {
      // Whole: what it did not carry is gone (a lost delta's deletion).
      std::sort(snapshot_blocks_.begin(), snapshot_blocks_.end());
      for (auto it = blocks_.begin(); it != blocks_.end();) {
        if (std::binary_search(snapshot_blocks_.begin(), snapshot_blocks_.end(),
                               it->first)) {
          ++it;
          continue;
        }
        num_observed_ -= NumObserved(it->second);
        it = blocks_.erase(it);
        ++version_;
        stale_ = true;
      }
      complete_ = true;
      collecting_ = false;
      // What was lost before its first part, the snapshot has repaired.
      if (snapshot_first_sequence_ >= loss_sequence_) consistent_ = true;
    }
  }
  return true;
}

const MeshBlockData* MeshBlockAssembler::block(std::uint32_t id) const {
  auto it = blocks_.find(id);
  return it == blocks_.end() ? nullptr : &it->second;
}

const planner::TriangleMesh& MeshBlockAssembler::mesh() const {
  if (stale_) Rebuild();
  return mesh_;
}

const std::vector<std::uint32_t>& MeshBlockAssembler::observations() const {
  if (stale_) Rebuild();
  return observations_;
}

void MeshBlockAssembler::Rebuild() const {
  // Every used vertex as (edge id, block, index in block); the first block
  // (lowest id) holding an edge gives its position and count.
  struct Ref {
    std::uint64_t edge;
    const MeshBlockData* block;
    int v;
  };
  std::vector<Ref> refs;
  for (const auto& [id, b] : blocks_) {
    std::vector<char> used(b.vertices_W.size(), 0);
    for (const Eigen::Vector3i& t : b.triangles) {
      used[t[0]] = used[t[1]] = used[t[2]] = 1;
    }
    for (size_t v = 0; v < used.size(); ++v) {
      if (used[v]) refs.push_back({b.edge_ids[v], &b, int(v)});
    }
  }
  std::stable_sort(refs.begin(), refs.end(),
                   [](const Ref& a, const Ref& b) { return a.edge < b.edge; });
  mesh_ = {};
  observations_.clear();
  std::vector<std::uint64_t> edges;
  for (const Ref& r : refs) {
    if (!edges.empty() && edges.back() == r.edge) continue;
    edges.push_back(r.edge);
    mesh_.vertices.push_back(r.block->vertices_W[r.v]);
    const std::uint32_t count = r.block->observations[r.v];
    mesh_.visible.push_back(count > 0 ? 1 : 0);
    observations_.push_back(count);
  }
  for (const auto& [id, b] : blocks_) {
    std::vector<int> index(b.vertices_W.size(), -1);
    for (const Eigen::Vector3i& t : b.triangles) {
      Eigen::Vector3i u;
      for (int j = 0; j < 3; ++j) {
        int& i = index[t[j]];
        if (i < 0) {
          i = int(
              std::lower_bound(edges.begin(), edges.end(), b.edge_ids[t[j]]) -
              edges.begin());
        }
        u[j] = i;
      }
      mesh_.triangles.push_back(u);
    }
  }
  stale_ = false;
}

octomap_msgs::msg::Octomap ToOctomapMsg(const std::string& binary_data,
                                        double resolution,
                                        std::int64_t stamp_ns) {
  octomap_msgs::msg::Octomap m;
  m.header().stamp(ToTimeMsg(stamp_ns));
  m.header().frame_id("world");
  m.binary(true);
  m.id("OcTree");
  m.resolution(resolution);
  m.data().assign(binary_data.begin(), binary_data.end());
  return m;
}

std::string FromOctomapMsg(const octomap_msgs::msg::Octomap& m) {
  if (!m.binary()) Fail("octomap is not binary (only binary is read)");
  if (m.id() != "OcTree") Fail("octomap id '" + m.id() + "' is not OcTree");
  if (!std::isfinite(m.resolution()) || m.resolution() <= 0.0) {
    Fail("octomap resolution " + std::to_string(m.resolution()) +
         " is not positive and finite");
  }
  return std::string(m.data().begin(), m.data().end());
}

}  // namespace tendril::services
