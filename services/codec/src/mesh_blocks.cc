#include "tendril/services/mesh_blocks.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>
#include <utility>

#include "tendril/services/codec.h"

namespace tendril::services {
namespace {

[[noreturn]] void Fail(const std::string& what) { throw CodecError(what); }

msg::Vector3 ToVector3(const Eigen::Vector3d& v) {
  msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

// A block message as MeshBlockData, every field checked.
MeshBlockData FromMsg(const msg::MeshBlock& m, std::uint32_t num_blocks) {
  const std::string where = "block " + std::to_string(m.block_id());
  if (m.block_id() >= num_blocks) {
    Fail(where + ": id out of range (the volume has " +
         std::to_string(num_blocks) + " blocks)");
  }
  MeshBlockData b;
  b.block_id = m.block_id();
  std::unordered_set<std::uint64_t> ids;
  for (size_t k = 0; k < m.vertices().size(); ++k) {
    const msg::BlockVertex& v = m.vertices()[k];
    const Eigen::Vector3d p(v.position().x(), v.position().y(),
                            v.position().z());
    if (!p.allFinite()) {
      Fail(where + ": vertices[" + std::to_string(k) +
           "].position is not finite");
    }
    if (!ids.insert(v.edge_id()).second) {
      Fail(where + ": edge id " + std::to_string(v.edge_id()) + " twice");
    }
    b.edge_ids.push_back(v.edge_id());
    b.vertices_W.push_back(p);
    b.observations.push_back(v.observations());
  }
  const std::uint32_t nv = static_cast<std::uint32_t>(b.vertices_W.size());
  for (size_t k = 0; k < m.triangles().size(); ++k) {
    const msg::MeshTriangle& t = m.triangles()[k];
    if (t.a() >= nv || t.b() >= nv || t.c() >= nv) {
      Fail(where + ": triangles[" + std::to_string(k) +
           "] indexes past its " + std::to_string(nv) + " vertices");
    }
    b.triangles.emplace_back(int(t.a()), int(t.b()), int(t.c()));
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
  m.vertices().reserve(block.vertices_W.size());
  for (size_t v = 0; v < block.vertices_W.size(); ++v) {
    msg::BlockVertex bv;
    bv.edge_id(block.edge_ids[v]);
    bv.position(ToVector3(block.vertices_W[v]));
    bv.observations(block.observations[v]);
    m.vertices().push_back(bv);
  }
  m.triangles().reserve(block.triangles.size());
  for (const Eigen::Vector3i& t : block.triangles) {
    msg::MeshTriangle mt;
    mt.a(std::uint32_t(t[0]));
    mt.b(std::uint32_t(t[1]));
    mt.c(std::uint32_t(t[2]));
    m.triangles().push_back(mt);
  }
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
  }
  any_ = true;
  newest_sequence_ = m.sequence_number();
  if (m.is_snapshot() && (!collecting_ || m.snapshot_id() != snapshot_id_ ||
                          parts_seen_.size() != m.parts())) {
    collecting_ = true;
    snapshot_id_ = m.snapshot_id();
    parts_seen_.assign(m.parts(), false);
    snapshot_blocks_.clear();
  }
  for (MeshBlockData& b : incoming) {
    const std::uint32_t id = b.block_id;
    if (m.is_snapshot()) snapshot_blocks_.push_back(id);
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
        if (std::binary_search(snapshot_blocks_.begin(),
                               snapshot_blocks_.end(), it->first)) {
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
  std::stable_sort(refs.begin(), refs.end(), [](const Ref& a, const Ref& b) {
    return a.edge < b.edge;
  });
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
          i = int(std::lower_bound(edges.begin(), edges.end(),
                                   b.edge_ids[t[j]]) -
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
