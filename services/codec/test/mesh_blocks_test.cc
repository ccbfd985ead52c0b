#include "tendril/services/mesh_blocks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "tendril/services/codec.h"

namespace tendril::services {
namespace {

constexpr std::uint32_t kNumBlocks = 8;

// A block holding a fan of `n` triangles around a centre vertex, in the
// plane z = block_id; the rim vertices' edge ids are 1000·block + k, except
// that the first rim vertex's edge id is `shared_edge` when given (a vertex
// on the border with another block, at the same position there).
MeshBlockData Fan(std::uint32_t block_id, int n, std::uint32_t observations,
                  std::uint64_t shared_edge = 0) {
  MeshBlockData b;
  b.block_id = block_id;
  b.edge_ids.push_back(1000 * block_id + 999);
  b.vertices_W.push_back({double(block_id), 0.0, double(block_id)});
  b.observations.push_back(observations);
  for (int k = 0; k <= n; ++k) {
    const bool shared = k == 0 && shared_edge != 0;
    b.edge_ids.push_back(shared ? shared_edge : 1000 * block_id + k);
    // Positions travel as float: keep them exact in float.
    b.vertices_W.push_back(
        shared ? Eigen::Vector3d(0.5, 0.5, 0.5)
               : Eigen::Vector3d(float(block_id + std::cos(k)),
                                 float(std::sin(k)), float(block_id)));
    b.observations.push_back(k % 2 == 0 ? observations : 0);
  }
  for (int k = 0; k < n; ++k) b.triangles.emplace_back(0, k + 1, k + 2);
  return b;
}

// The triangles of a mesh as sorted triples of positions (independent of
// vertex order), sorted.
using Corner = std::array<double, 3>;
std::vector<std::array<Corner, 3>> TriangleSet(const planner::TriangleMesh& m) {
  std::vector<std::array<Corner, 3>> out;
  for (const Eigen::Vector3i& t : m.triangles) {
    std::array<Corner, 3> tri;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d& p = m.vertices[t[j]];
      tri[j] = {p.x(), p.y(), p.z()};
    }
    std::sort(tri.begin(), tri.end());
    out.push_back(tri);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The same triangles, straight from blocks (no welding involved).
std::vector<std::array<Corner, 3>> TriangleSet(
    const std::vector<MeshBlockData>& blocks) {
  planner::TriangleMesh m;
  for (const MeshBlockData& b : blocks) {
    const int base = int(m.vertices.size());
    m.vertices.insert(m.vertices.end(), b.vertices_W.begin(),
                      b.vertices_W.end());
    for (const Eigen::Vector3i& t : b.triangles) {
      m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
  }
  return TriangleSet(m);
}

// A publisher's blocks in the order it would send them.
struct Publisher {
  std::map<std::uint32_t, MeshBlockData> blocks;
  std::uint64_t sequence = 0;
  std::uint64_t snapshot_id = 0;

  msg::MeshBlocks Delta(const std::vector<MeshBlockData>& changed) {
    for (const MeshBlockData& b : changed) {
      if (b.triangles.empty()) {
        blocks.erase(b.block_id);
      } else {
        blocks[b.block_id] = b;
      }
    }
    return ToMeshBlocksDelta(changed, kNumBlocks, ++sequence);
  }
  std::vector<msg::MeshBlocks> Snapshot(int max_vertices_per_part) {
    std::vector<msg::MeshBlocks> parts = ToMeshBlocksSnapshot(
        All(), kNumBlocks, ++snapshot_id, sequence + 1, max_vertices_per_part);
    sequence += parts.size();
    return parts;
  }
  std::vector<MeshBlockData> All() const {
    std::vector<MeshBlockData> all;
    for (const auto& [id, b] : blocks) all.push_back(b);
    return all;
  }
};

MeshBlockData Deleted(std::uint32_t id) {
  MeshBlockData b;
  b.block_id = id;
  return b;
}

TEST(MeshBlockAssemblerTest, WeldsVerticesSharedByBlocks) {
  MeshBlockAssembler a;
  Publisher p;
  ASSERT_TRUE(a.Apply(p.Delta({Fan(1, 3, 2, 77), Fan(2, 2, 1, 77)})));
  const planner::TriangleMesh& m = a.mesh();
  // Block 1: centre + 4 rim, block 2: centre + 3 rim; one rim shared.
  EXPECT_EQ(m.num_vertices(), 5 + 4 - 1);
  EXPECT_EQ(m.num_triangles(), 5);
  EXPECT_EQ(TriangleSet(m), TriangleSet(p.All()));
  // Visible = observed at least once, per vertex.
  ASSERT_EQ(a.observations().size(), m.vertices.size());
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_EQ(m.visible[v] != 0, a.observations()[v] > 0) << v;
  }
  EXPECT_FALSE(a.complete());  // Deltas only: no whole snapshot yet.
}

TEST(MeshBlockAssemblerTest, EmptyBlockDeletes) {
  MeshBlockAssembler a;
  Publisher p;
  a.Apply(p.Delta({Fan(1, 3, 2), Fan(4, 2, 1)}));
  a.Apply(p.Delta({Deleted(1)}));
  EXPECT_EQ(a.block(1), nullptr);
  EXPECT_EQ(a.mesh().num_triangles(), 2);
  EXPECT_EQ(TriangleSet(a.mesh()), TriangleSet({Fan(4, 2, 1)}));
}

TEST(MeshBlockAssemblerTest, LateJoinerGetsTheWholeMeshFromASnapshot) {
  Publisher p;
  MeshBlockAssembler early;
  for (const msg::MeshBlocks& m : p.Snapshot(10)) early.Apply(m);
  early.Apply(p.Delta({Fan(0, 4, 1), Fan(3, 5, 2)}));
  early.Apply(p.Delta({Fan(3, 6, 3), Fan(5, 2, 1)}));
  early.Apply(p.Delta({Fan(6, 3, 1), Deleted(0)}));
  const std::vector<msg::MeshBlocks> snapshot = p.Snapshot(10);
  ASSERT_GT(snapshot.size(), 1u);  // Split into parts of <= 10 vertices.
  for (const msg::MeshBlocks& m : snapshot) {
    EXPECT_TRUE(m.is_snapshot());
    EXPECT_EQ(m.parts(), snapshot.size());
    early.Apply(m);
  }
  // The late joiner starts at the snapshot (its first part).
  MeshBlockAssembler late;
  for (size_t k = 0; k < snapshot.size(); ++k) {
    EXPECT_FALSE(late.complete());
    ASSERT_TRUE(late.Apply(snapshot[k]));
  }
  EXPECT_TRUE(late.complete());
  const auto truth = TriangleSet(p.All());
  EXPECT_EQ(TriangleSet(late.mesh()), truth);
  EXPECT_EQ(TriangleSet(early.mesh()), truth);
  // The same blocks give the same mesh, vertex for vertex.
  EXPECT_EQ(late.mesh().vertices, early.mesh().vertices);
  EXPECT_EQ(late.mesh().triangles, early.mesh().triangles);
  EXPECT_EQ(late.observations(), early.observations());
}

TEST(MeshBlockAssemblerTest, TheNextSnapshotRepairsADroppedDelta) {
  Publisher p;
  MeshBlockAssembler a;
  for (const msg::MeshBlocks& m : p.Snapshot(1000)) a.Apply(m);
  a.Apply(p.Delta({Fan(1, 3, 1), Fan(2, 3, 1)}));
  // Lost on the way: block 1 deleted, block 2 remeshed, block 7 new.
  p.Delta({Deleted(1), Fan(2, 5, 4), Fan(7, 2, 2)});
  a.Apply(p.Delta({Fan(3, 2, 1)}));
  EXPECT_EQ(a.lost(), 1u);
  const auto truth_now = TriangleSet(p.All());
  EXPECT_NE(TriangleSet(a.mesh()), truth_now);  // Stale: 1 still there.
  EXPECT_NE(a.block(1), nullptr);
  const std::vector<msg::MeshBlocks> snapshot = p.Snapshot(8);
  ASSERT_GT(snapshot.size(), 1u);
  for (size_t k = 0; k + 1 < snapshot.size(); ++k) a.Apply(snapshot[k]);
  // Until the last part, nothing the snapshot lacks is deleted.
  EXPECT_NE(a.block(1), nullptr);
  a.Apply(snapshot.back());
  EXPECT_EQ(a.block(1), nullptr);
  EXPECT_EQ(TriangleSet(a.mesh()), truth_now);
  ASSERT_NE(a.block(2), nullptr);
  EXPECT_EQ(a.block(2)->triangles.size(), 5u);
}

TEST(MeshBlockAssemblerTest, ALossMakesTheMeshInconsistentUntilALaterSnapshot) {
  Publisher p;
  MeshBlockAssembler a;
  for (const msg::MeshBlocks& m : p.Snapshot(1000)) a.Apply(m);
  a.Apply(p.Delta({Fan(1, 3, 1), Fan(2, 3, 1)}));
  EXPECT_TRUE(a.consistent());
  // The surface moves from block 1 into block 4 over two frames: the delta
  // that brings block 4 is lost, the one that deletes block 1 comes. The
  // assembled mesh now has neither: a hole.
  p.Delta({Fan(4, 3, 1)});
  a.Apply(p.Delta({Deleted(1)}));
  EXPECT_EQ(a.lost(), 1u);
  EXPECT_TRUE(a.complete());
  EXPECT_FALSE(a.consistent());
  EXPECT_EQ(a.block(4), nullptr);
  // A snapshot whose first part came before another loss repairs nothing
  // the later loss took: still inconsistent when it is whole.
  std::vector<msg::MeshBlocks> s1 = p.Snapshot(5);
  ASSERT_GT(s1.size(), 1u);
  a.Apply(s1[0]);
  p.sequence = s1[0].sequence_number();
  p.Delta({Fan(5, 2, 1)});  // Lost between the parts.
  for (size_t k = 1; k < s1.size(); ++k) {
    s1[k].sequence_number(++p.sequence);
    a.Apply(s1[k]);
  }
  EXPECT_EQ(a.lost(), 2u);
  EXPECT_FALSE(a.consistent());
  EXPECT_EQ(a.block(5), nullptr);
  // The next snapshot, begun after the last loss, makes it whole and
  // consistent: exactly the publisher's blocks.
  for (const msg::MeshBlocks& m : p.Snapshot(5)) a.Apply(m);
  EXPECT_TRUE(a.consistent());
  EXPECT_EQ(TriangleSet(a.mesh()), TriangleSet(p.All()));
  ASSERT_NE(a.block(5), nullptr);
  // A loss just before a snapshot's first part is repaired by it.
  p.Delta({Fan(6, 2, 1)});
  for (const msg::MeshBlocks& m : p.Snapshot(5)) a.Apply(m);
  EXPECT_EQ(a.lost(), 3u);
  EXPECT_TRUE(a.consistent());
  EXPECT_EQ(TriangleSet(a.mesh()), TriangleSet(p.All()));
}

TEST(MeshBlockAssemblerTest, DeltasBetweenSnapshotPartsSurviveItsCompletion) {
  Publisher p;
  MeshBlockAssembler a;
  a.Apply(p.Delta({Fan(1, 3, 1), Fan(2, 3, 1), Fan(3, 3, 1)}));
  std::vector<msg::MeshBlocks> snapshot = p.Snapshot(5);
  ASSERT_EQ(snapshot.size(), 3u);
  a.Apply(snapshot[0]);
  // Between parts: block 6 appears (after the snapshot's block list was
  // made) and block 2 (in a later part) is deleted.
  p.sequence = snapshot[0].sequence_number();
  a.Apply(p.Delta({Fan(6, 2, 1), Deleted(2)}));
  // Part 1 holds block 2; it is sent as block 2 is when it goes: empty.
  ASSERT_EQ(snapshot[1].blocks().size(), 1u);
  ASSERT_EQ(snapshot[1].blocks()[0].block_id(), 2u);
  snapshot[1].blocks()[0] = ToMsg(Deleted(2));
  // Sequence numbers are given as parts go out.
  snapshot[1].sequence_number(++p.sequence);
  snapshot[2].sequence_number(++p.sequence);
  a.Apply(snapshot[1]);
  a.Apply(snapshot[2]);
  EXPECT_TRUE(a.complete());
  EXPECT_NE(a.block(6), nullptr);
  EXPECT_EQ(a.block(2), nullptr);
  EXPECT_EQ(TriangleSet(a.mesh()), TriangleSet(p.All()));
}

TEST(MeshBlockAssemblerTest, OldDeltasAreIgnoredAndARestartStartsOver) {
  Publisher p;
  MeshBlockAssembler a;
  for (const msg::MeshBlocks& m : p.Snapshot(1000)) a.Apply(m);
  const msg::MeshBlocks d1 = p.Delta({Fan(1, 3, 1)});
  const msg::MeshBlocks d2 = p.Delta({Fan(1, 4, 1)});
  ASSERT_TRUE(a.Apply(d2));
  EXPECT_FALSE(a.Apply(d1));  // Older: ignored.
  EXPECT_EQ(a.block(1)->triangles.size(), 4u);
  // A restarted publisher: its sequence starts over with a snapshot.
  Publisher q;
  q.Delta({Fan(5, 2, 1)});  // Before the reader saw it: folded in.
  q.sequence = 0;
  const std::vector<msg::MeshBlocks> s = q.Snapshot(1000);
  ASSERT_TRUE(a.Apply(s[0]));
  EXPECT_EQ(a.block(1), nullptr);
  EXPECT_EQ(TriangleSet(a.mesh()), TriangleSet(q.All()));
  EXPECT_TRUE(a.complete());
}

TEST(MeshBlockAssemblerTest, BadMessagesAreRefusedAndChangeNothing) {
  Publisher p;
  MeshBlockAssembler a;
  for (const msg::MeshBlocks& m : p.Snapshot(1000)) a.Apply(m);
  a.Apply(p.Delta({Fan(1, 3, 1)}));
  const auto before = TriangleSet(a.mesh());
  const std::uint64_t version = a.version();
  auto expect_refused = [&](msg::MeshBlocks m, const std::string& words) {
    try {
      a.Apply(m);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const CodecError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos)
          << e.what();
    }
    EXPECT_EQ(TriangleSet(a.mesh()), before);
    EXPECT_EQ(a.version(), version);
  };
  msg::MeshBlocks m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.blocks()[0].triangles()[5] = 99;
  expect_refused(m, "indexes past");
  m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.blocks()[0].positions()[7] = std::numeric_limits<float>::quiet_NaN();
  expect_refused(m, "not finite");
  m = ToMeshBlocksDelta({Fan(9, 3, 1)}, kNumBlocks, 10);
  expect_refused(m, "out of range");
  m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.blocks()[0].edge_ids()[2] = m.blocks()[0].edge_ids()[1];
  expect_refused(m, "twice");
  m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.blocks()[0].observations().pop_back();
  expect_refused(m, "observation counts");
  m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.blocks()[0].triangles().pop_back();
  expect_refused(m, "not a multiple of 3");
  m = ToMeshBlocksDelta({Fan(2, 3, 1)}, kNumBlocks, 10);
  m.part(1);
  expect_refused(m, "part 1 of 1");
}

TEST(MeshBlocksCodecTest, SnapshotOfNothingIsOneEmptyPart) {
  const std::vector<msg::MeshBlocks> s =
      ToMeshBlocksSnapshot({Deleted(3)}, kNumBlocks, 1, 5, 100);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_TRUE(s[0].blocks().empty());
  EXPECT_EQ(s[0].sequence_number(), 5u);
  MeshBlockAssembler a;
  a.Apply(s[0]);
  EXPECT_TRUE(a.complete());
  EXPECT_EQ(a.mesh().num_triangles(), 0);
}

TEST(OctomapCodecTest, RoundTripAndRefusals) {
  const std::string data("\x01\x00\xff tree", 8);
  octomap_msgs::msg::Octomap m = ToOctomapMsg(data, 0.015, 1'500'000'000);
  EXPECT_TRUE(m.binary());
  EXPECT_EQ(m.id(), "OcTree");
  EXPECT_EQ(FromTimeMsg(m.header().stamp()), 1'500'000'000);
  EXPECT_EQ(FromOctomapMsg(m), data);
  octomap_msgs::msg::Octomap bad = m;
  bad.binary(false);
  EXPECT_THROW(FromOctomapMsg(bad), CodecError);
  bad = m;
  bad.id("ColorOcTree");
  EXPECT_THROW(FromOctomapMsg(bad), CodecError);
  bad = m;
  bad.resolution(0.0);
  EXPECT_THROW(FromOctomapMsg(bad), CodecError);
}

}  // namespace
}  // namespace tendril::services
